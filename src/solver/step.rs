//! One distance step (thesis eq. 2.11–2.16): the speed at the far end of an element from
//! the speed at the near end, with the force evaluated at the element's average speed.
//!
//! The step is implicit in v_ave = (v_in + v_out)/2, so it is iterated until the change
//! is below the tolerance (thesis §2.6.5, "remainder"). A fixed point converges in two
//! or three rounds for ordinary elements; where it does not (very tight turns near the
//! grip limit, where the force changes steeply with speed) a bracketed bisection takes over.

/// Rounds of fixed-point iteration before falling back to bisection.
const FIXED_POINT_ROUNDS: u32 = 12;

/// Counts of work done, for profiling and tests.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepStats {
    /// Steps taken.
    pub steps: u64,
    /// Force evaluations over all steps.
    pub evaluations: u64,
    /// Steps that needed the bisection fallback.
    pub bisections: u64,
}

/// Solve `x = √(max(v_known² + 2·d·accel((v_known + x)/2), 0))` for `x`, the speed at the
/// other end of an element of length `d` (m), where `accel(v_ave)` is the acceleration
/// in the direction of the step (m/s²): the forward step passes a⁺, the backward step a⁻.
pub fn solve(
    v_known: f64,
    d: f64,
    tol: f64,
    stats: &mut StepStats,
    accel: impl Fn(f64) -> f64,
) -> f64 {
    stats.steps += 1;
    let v2 = v_known * v_known;
    let next = |x: f64, stats: &mut StepStats| {
        stats.evaluations += 1;
        (v2 + 2.0 * d * accel(0.5 * (v_known + x))).max(0.0).sqrt()
    };
    let mut x = next(v_known, stats);
    for _ in 0..FIXED_POINT_ROUNDS {
        let x_new = next(x, stats);
        if (x_new - x).abs() < tol {
            return x_new;
        }
        x = x_new;
    }
    stats.bisections += 1;
    bisect(v_known, tol, stats, next)
}

/// Root of `g(x) = next(x) − x` by bisection: `g(0) ≥ 0` always, and `g` turns negative
/// for large `x` because the acceleration is bounded for any real car.
fn bisect(
    v_known: f64,
    tol: f64,
    stats: &mut StepStats,
    next: impl Fn(f64, &mut StepStats) -> f64,
) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, v_known.max(1.0));
    for _ in 0..200 {
        if next(hi, stats) < hi {
            break;
        }
        lo = hi;
        hi *= 2.0;
    }
    while hi - lo > 0.01 * tol {
        let mid = 0.5 * (lo + hi);
        if next(mid, stats) >= mid {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_acceleration_matches_the_kinematic_formula() {
        let mut s = StepStats::default();
        let v = solve(10.0, 0.5, 1e-9, &mut s, |_| 4.0);
        assert!((v - (100.0_f64 + 4.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn a_speed_dependent_force_is_solved_at_the_average_speed() {
        let mut s = StepStats::default();
        let accel = |v: f64| 10.0 - 0.01 * v * v;
        let x = solve(20.0, 2.0, 1e-12, &mut s, accel);
        let residual = x - (400.0 + 2.0 * 2.0 * accel(0.5 * (20.0 + x))).sqrt();
        assert!(residual.abs() < 1e-10, "{residual}");
    }

    #[test]
    fn a_steep_force_falls_back_to_bisection_and_still_solves() {
        let mut s = StepStats::default();
        // Slope far beyond what a fixed point can contract.
        let accel = |v: f64| 500.0 * (3.0 - v);
        let x = solve(1.0, 0.5, 1e-9, &mut s, accel);
        let residual = x * x - (1.0 + 2.0 * 0.5 * accel(0.5 * (1.0 + x))).max(0.0);
        assert!(residual.abs() < 1e-6, "{residual}");
        assert_eq!(s.bisections, 1);
    }
}
