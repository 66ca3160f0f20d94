//! Lift-and-coast (issue 18; beyond the thesis, whose driver is always at the limit): an
//! energy strategy applied after the four modes. Before each braking point the driver
//! lifts and coasts (−drag − rolling, no drive) instead of driving on to brake late, and
//! brakes where the coast meets the braking curve. Only lowers speeds, so the profile stays drivable. A coast never reaches past its braking
//! zone: one that would arrive at the corner slower than its apex speed (losing time and
//! then spending the energy again to drive back up) is shortened until it meets the
//! braking curve.
//!
//! How far to coast: lifting L before a braking point at speed v saves the drive energy
//! m (a_d + a_c) L and costs, to first order in L, the time
//! Δt = (a_d + a_c)(a_b + a_d) L² / (2 v³ (a_b − a_c)) (the speed deficit is a triangle
//! over the coast and the later braking point), with a_d the full-throttle and a_c the
//! coasting acceleration and a_b the braking one at v. Every braking point trades time
//! for energy at the same marginal price r (s per J) when
//! L = r · m · v³ · (a_b − a_c) / (a_b + a_d): the fast braking points coast longest.

use super::{step, Mode, Profile};
use crate::track::Track;
use crate::vehicle::VehicleModel;

/// Times a coast that overshoots its corner is halved before the braking point is left
/// as it is.
const MAX_HALVINGS: usize = 12;

/// Lift-and-coast at a marginal price of time per energy saved.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LiftAndCoast {
    /// Seconds of lap time the last metre of each coast costs per kJ of drive energy it
    /// saves at the wheels (0: no coasting).
    pub price_s_per_kj: f64,
}

/// Apply `plan` to a solved `profile` of `track`: coast before every braking point.
/// Returns the metres coasted.
pub fn lift_and_coast<V: VehicleModel + ?Sized>(
    track: &Track,
    vehicle: &V,
    tolerance_mps: f64,
    profile: &mut Profile,
    plan: LiftAndCoast,
) -> f64 {
    let price_s_per_j = plan.price_s_per_kj / 1000.0;
    let n = track.elements.len();
    if price_s_per_j <= 0.0 || n == 0 {
        return 0.0;
    }
    let m = vehicle.mass_kg();
    let inv_m = 1.0 / m;
    let v = &mut profile.v_mps;
    let brakes: Vec<bool> = (0..n)
        .map(|e| super::brakes(vehicle, inv_m, v[e], v[e + 1], &track.elements[e]))
        .collect();
    let mut stats = step::StepStats::default();
    let mut coasted_m = 0.0;
    let mut a_guess = 0.0;
    let mut changed: Vec<(usize, f64, Mode)> = Vec::new();
    for p in 1..n {
        if !brakes[p] || brakes[p - 1] {
            continue;
        }
        // The braking point p: how far to coast before it.
        let vp = v[p];
        let (k, road) = (track.elements[p].curvature_1pm, &track.elements[p].road);
        let a_d = (vehicle.accel_force_n(vp, 0.0, road) * inv_m).max(0.0);
        let a_c = -vehicle.coast_force_n(vp, k, road) * inv_m;
        let a_b = vehicle.brake_force_n(vp, k, road) * inv_m;
        if a_b <= a_c {
            continue;
        }
        let want_m = price_s_per_j * m * vp * vp * vp * (a_b - a_c) / (a_b + a_d);
        // Lift where that distance begins, back over driven elements only; a coast that
        // would reach the corner slower than its apex speed (and have to drive again after
        // it) coasts half as far, and so on.
        let mut want_m = want_m;
        for _ in 0..MAX_HALVINGS {
            let mut j = p;
            let mut back_m = 0.0;
            while j > 0 && back_m < want_m && !brakes[j - 1] && profile.mode[j - 1] == Mode::Forward
            {
                j -= 1;
                back_m += track.elements[j].length_m;
            }
            if j == p {
                break;
            }
            // Coast from node j until the coast meets the profile.
            changed.clear();
            let mut met = false;
            for e in j..n {
                let el = &track.elements[e];
                if e >= p && !brakes[e] && profile.mode[e] == Mode::Forward {
                    break;
                }
                let coast = |x: f64| vehicle.coast_force_n(x, el.curvature_1pm, &el.road) * inv_m;
                let (reach, a) =
                    step::solve(v[e], el.length_m, a_guess, tolerance_mps, &mut stats, coast);
                a_guess = a;
                if reach >= v[e + 1] {
                    met = true;
                    break;
                }
                changed.push((e, v[e + 1], profile.mode[e]));
                v[e + 1] = reach;
                profile.mode[e] = Mode::Coast;
            }
            if met {
                coasted_m += changed
                    .iter()
                    .map(|&(e, _, _)| track.elements[e].length_m)
                    .sum::<f64>();
                break;
            }
            for &(e, old_v, old_mode) in changed.iter().rev() {
                v[e + 1] = old_v;
                profile.mode[e] = old_mode;
            }
            want_m = 0.5 * back_m;
        }
    }
    profile.stats.step.steps += stats.steps;
    profile.stats.step.evaluations += stats.evaluations;
    profile.stats.step.bisections += stats.bisections;
    coasted_m
}
