//! The axle model's equations, evaluated exactly (MODEL.md §8): loads with longitudinal
//! and lateral transfer, load-sensitive tyre potentials, combined slip per axle, and the
//! implicit limits they make (the accelerations whose load transfer is their own, the
//! lateral limit). Slow (iterations); the g-g-v table is built from it once per car.

use crate::car::axle::AxleTire;
use crate::car::{AxleSpec, BrakeBias, Driven, TireModel};

/// Iterations of the implicit solves (bisection is the fallback; the secant converges
/// in a handful).
const MAX_ITERATIONS: usize = 60;

/// The car's numbers the equations use, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Equations {
    pub(super) mass_kg: f64,
    pub(super) weight_n: f64,
    /// ½ρ CdA, N/(m/s)².
    pub(super) k_drag: f64,
    /// ½ρ ClA, N/(m/s)².
    pub(super) k_lift: f64,
    pub(super) spec: AxleSpec,
}

/// What the road does to the loads (README: the road), in the road's plane: gravity into the
/// road, the normal force its curvature adds at the CoG, gravity's pull along it, and the
/// grip factor. [`Equations::flat`] is the plane's, with which every load is computed
/// exactly as without it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// m g cos θ cos φ, N.
    pub weight_n: f64,
    /// m (κ sin φ + κ_v cos φ), N/(m/s)²: the turn on a bank and the vertical curvature press
    /// the car into the road at its CoG (split between the axles as its weight).
    pub k_normal: f64,
    /// g sin θ, m/s²: the grade's pull, carried by the tyres and pitching the car as an
    /// acceleration does.
    pub a_x_gravity: f64,
    /// The factor on every tyre's μ.
    pub grip_factor: f64,
}

impl Ground {
    /// m g sin θ, N.
    #[inline]
    pub fn grade_n(&self, mass_kg: f64) -> f64 {
        mass_kg * self.a_x_gravity
    }
}

/// Both axles' state at one (v, a_x, a_y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleForces {
    /// Front and rear normal loads, N.
    pub fz_n: [f64; 2],
    /// Longitudinal force each axle has left after its lateral share, N.
    pub fx_avail_n: [f64; 2],
    /// Whether each axle carries its lateral share.
    pub lateral_ok: [bool; 2],
}

impl AxleTire {
    /// Peak μ_x, μ_y of one wheel at load `fz_n` (each floored at 0).
    #[inline]
    fn mu(&self, fz_n: f64) -> (f64, f64) {
        let (x, y) = match self.model {
            TireModel::Constant { mu } => (mu, mu),
            TireModel::Linear {
                mu_x,
                mu_y,
                fz0_n,
                dmu_x_dfz_1pn,
                dmu_y_dfz_1pn,
            } => (
                mu_x + dmu_x_dfz_1pn * (fz_n - fz0_n),
                mu_y + dmu_y_dfz_1pn * (fz_n - fz0_n),
            ),
            TireModel::MagicFormula { peak, grip_scale } => {
                let dfz = (fz_n - peak.fnomin_n) / peak.fnomin_n;
                (
                    (peak.pdx1 + peak.pdx2 * dfz) * peak.lmux * grip_scale,
                    (peak.pdy1 + peak.pdy2 * dfz) * peak.lmuy * grip_scale,
                )
            }
        };
        (x.max(0.0), y.max(0.0))
    }

    /// An axle's potentials (F_x,pot, F_y,pot), N, at axle load `fz_n` with lateral
    /// transfer `transfer_n` (clipped to half the load: a lifted inner wheel carries 0
    /// and the outer the whole axle).
    #[inline]
    fn potentials(&self, fz_n: f64, transfer_n: f64) -> (f64, f64) {
        let half = 0.5 * fz_n;
        let d = transfer_n.abs().min(half);
        let (outer, inner) = (half + d, half - d);
        let (xo, yo) = self.mu(outer);
        let (xi, yi) = self.mu(inner);
        (xo * outer + xi * inner, yo * outer + yi * inner)
    }

    /// Longitudinal force left after `fy_n` laterally: F_x,pot (1 − (|F_y|/F_y,pot)^e)^(1/e),
    /// and whether the axle carries `fy_n` at all.
    #[inline]
    fn available(&self, fx_pot: f64, fy_pot: f64, fy_n: f64) -> (f64, bool) {
        let fy = fy_n.abs();
        if fy == 0.0 {
            return (fx_pot, true);
        }
        if fy_pot <= 0.0 || fy > fy_pot {
            return (0.0, false);
        }
        let ratio = fy / fy_pot;
        let e = self.friction_exponent;
        let bracket = if e == 2.0 {
            (1.0 - ratio * ratio).max(0.0).sqrt()
        } else {
            (1.0 - ratio.powf(e)).max(0.0).powf(1.0 / e)
        };
        (fx_pot * bracket, true)
    }
}

impl Equations {
    /// The level road: the car's weight into it, no curvature, no grade, full grip.
    #[inline]
    pub fn flat(&self) -> Ground {
        Ground {
            weight_n: self.weight_n,
            k_normal: 0.0,
            a_x_gravity: 0.0,
            grip_factor: 1.0,
        }
    }

    /// The ground under an element of `road` turning at `curvature_1pm` (signed).
    pub fn ground(&self, road: &crate::track::Road, curvature_1pm: f64) -> Ground {
        Ground {
            weight_n: self.weight_n * road.normal_gravity(),
            k_normal: self.mass_kg * road.normal_curvature_1pm(curvature_1pm),
            a_x_gravity: self.weight_n / self.mass_kg * road.sin_grade(),
            grip_factor: road.grip_factor(),
        }
    }

    /// The in-plane lateral acceleration the tyres give on `road` at speed² `v2` turning
    /// at `curvature_1pm` (signed): v² (κ cos φ − κ_v sin φ) − g cos θ sin φ, m/s².
    #[inline]
    pub fn lateral_on(&self, road: &crate::track::Road, v2: f64, curvature_1pm: f64) -> f64 {
        v2 * road.lateral_curvature_1pm(curvature_1pm)
            - self.weight_n / self.mass_kg * road.lateral_gravity()
    }

    /// Aerodynamic drag at speed² `v2`, N.
    #[inline]
    pub fn drag_n(&self, v2: f64) -> f64 {
        self.k_drag * v2
    }

    /// Rolling resistance at speed² `v2`, N: C_rr (m g + k_L v²).
    #[inline]
    pub fn rolling_n(&self, v2: f64) -> f64 {
        self.rolling_on(v2, &self.flat())
    }

    /// Rolling resistance on `g`, N: C_rr times the whole normal load.
    #[inline]
    pub fn rolling_on(&self, v2: f64, g: &Ground) -> f64 {
        self.spec.rolling_resistance * (g.weight_n + self.k_lift * v2 + g.k_normal * v2).max(0.0)
    }

    /// Front and rear axle loads at speed² `v2` and forward acceleration `a_x`, N (each
    /// floored at 0).
    #[inline]
    pub fn axle_loads_n(&self, v2: f64, a_x: f64) -> [f64; 2] {
        self.axle_loads_on(v2, a_x, &self.flat())
    }

    /// [`Equations::axle_loads_n`] on `g`: its weight and curvature split as the weight,
    /// the grade pitching the car as m g sin θ at the CoG.
    #[inline]
    pub fn axle_loads_on(&self, v2: f64, a_x: f64, g: &Ground) -> [f64; 2] {
        let s = &self.spec;
        let pitch = (self.mass_kg * (a_x + g.a_x_gravity) * s.cg_height_m
            + self.drag_n(v2) * s.drag_height_m)
            / s.wheelbase_m;
        let down = self.k_lift * v2;
        let pressed = g.k_normal * v2;
        let front = s.front_weight_fraction * g.weight_n
            + s.front_downforce_fraction * down
            + s.front_weight_fraction * pressed;
        let rear = (1.0 - s.front_weight_fraction) * g.weight_n
            + (1.0 - s.front_downforce_fraction) * down
            + (1.0 - s.front_weight_fraction) * pressed;
        [(front - pitch).max(0.0), (rear + pitch).max(0.0)]
    }

    /// Both axles at (v², a_x, a_y).
    #[inline]
    pub fn forces(&self, v2: f64, a_x: f64, a_y: f64) -> AxleForces {
        self.forces_on(v2, a_x, a_y, &self.flat())
    }

    /// Both axles at (v², a_x, a_y) on `g` (a_y in the road's plane).
    #[inline]
    pub fn forces_on(&self, v2: f64, a_x: f64, a_y: f64, g: &Ground) -> AxleForces {
        let s = &self.spec;
        let fz = self.axle_loads_on(v2, a_x, g);
        let m_ay_h = self.mass_kg * a_y * s.cg_height_m;
        let transfer = [
            s.roll_stiffness_front_fraction * m_ay_h / s.track_front_m,
            (1.0 - s.roll_stiffness_front_fraction) * m_ay_h / s.track_rear_m,
        ];
        let share = [
            s.front_weight_fraction * self.mass_kg * a_y,
            (1.0 - s.front_weight_fraction) * self.mass_kg * a_y,
        ];
        let tires = [&s.tire_front, &s.tire_rear];
        let mut out = AxleForces {
            fz_n: fz,
            fx_avail_n: [0.0; 2],
            lateral_ok: [true; 2],
        };
        for i in 0..2 {
            let (fx_pot, fy_pot) = tires[i].potentials(fz[i], transfer[i]);
            let (fx_pot, fy_pot) = (fx_pot * g.grip_factor, fy_pot * g.grip_factor);
            let (avail, ok) = tires[i].available(fx_pot, fy_pot, share[i]);
            out.fx_avail_n[i] = avail;
            out.lateral_ok[i] = ok;
        }
        out
    }

    /// Drive force the driven axle(s) can put down at (v², a_x, a_y), N.
    #[inline]
    pub fn traction_n(&self, v2: f64, a_x: f64, a_y: f64) -> f64 {
        self.driven_n(&self.forces(v2, a_x, a_y))
    }

    /// What the driven axle(s) of `f` have left for drive, N.
    #[inline]
    fn driven_n(&self, f: &AxleForces) -> f64 {
        match self.spec.driven {
            Driven::All => f.fx_avail_n[0] + f.fx_avail_n[1],
            Driven::Front => f.fx_avail_n[0],
            Driven::Rear => f.fx_avail_n[1],
        }
    }

    /// Drag plus rolling resistance at speed² `v2`, N.
    #[inline]
    pub fn resist_n(&self, v2: f64) -> f64 {
        self.drag_n(v2) + self.rolling_n(v2)
    }

    /// Brake force both axles give with the bias at (v², a_x, a_y), N.
    #[inline]
    pub fn brake_n(&self, v2: f64, a_x: f64, a_y: f64) -> f64 {
        let [front, rear] = self.forces(v2, a_x, a_y).fx_avail_n;
        bias_split(self.spec.brake_bias, front, rear)
    }

    /// The traction-limited acceleration at (v², a_y): the a with m a + D + R equal to
    /// the traction at the loads a moves (its own load transfer), m/s² (negative where
    /// the tyres cannot cover drag and rolling). Where the transfer has several such a
    /// (an axle's lateral share overtaking its potential as load leaves it), the first
    /// one reached from a = 0: what the driver finds by pressing harder.
    pub fn traction_accel_mps2(&self, v2: f64, a_y: f64) -> f64 {
        self.traction_accel_near_mps2(v2, a_y, None)
    }

    /// [`Equations::traction_accel_mps2`] starting from `guess` (a neighbouring
    /// solution: the table's previous column), which saves most of the iterations.
    pub fn traction_accel_near_mps2(&self, v2: f64, a_y: f64, guess: Option<f64>) -> f64 {
        self.traction_accel_on(v2, a_y, guess, &self.flat())
    }

    /// [`Equations::traction_accel_near_mps2`] on `g`: the tyres also carry the grade.
    pub fn traction_accel_on(&self, v2: f64, a_y: f64, guess: Option<f64>, g: &Ground) -> f64 {
        let resist = self.drag_n(v2) + self.rolling_on(v2, g) + g.grade_n(self.mass_kg);
        let m = self.mass_kg;
        let surplus = |a: f64| self.driven_n(&self.forces_on(v2, a, a_y, g)) - resist - m * a;
        match guess {
            Some(g) if g > 0.0 => first_root_near(surplus, m, g),
            _ if surplus(0.0) >= 0.0 => first_root(surplus, m),
            _ => -first_root(|x| -surplus(-x), m),
        }
    }

    /// The braking acceleration at (v², a_y): −(F_brake + D + R)/m at the loads it moves,
    /// m/s² (≤ 0); the first such deceleration reached from 0, as for traction.
    pub fn brake_accel_mps2(&self, v2: f64, a_y: f64) -> f64 {
        self.brake_accel_near_mps2(v2, a_y, None)
    }

    /// [`Equations::brake_accel_mps2`] starting from `guess` (≤ 0, a neighbouring
    /// solution).
    pub fn brake_accel_near_mps2(&self, v2: f64, a_y: f64, guess: Option<f64>) -> f64 {
        self.brake_accel_on(v2, a_y, guess, &self.flat())
    }

    /// [`Equations::brake_accel_near_mps2`] on `g`: the grade helps uphill.
    pub fn brake_accel_on(&self, v2: f64, a_y: f64, guess: Option<f64>, g: &Ground) -> f64 {
        let resist = self.drag_n(v2) + self.rolling_on(v2, g) + g.grade_n(self.mass_kg);
        let m = self.mass_kg;
        let bias = self.spec.brake_bias;
        let h = |x: f64| {
            let [front, rear] = self.forces_on(v2, -x, a_y, g).fx_avail_n;
            bias_split(bias, front, rear) + resist - m * x
        };
        match guess {
            Some(g) if g < 0.0 => -first_root_near(h, m, -g),
            _ => -first_root(h, m),
        }
    }

    /// Whether at speed² `v2` the car holds lateral acceleration `a_y` with a_x = 0: both
    /// axles carry their share and the driven axle(s) still cover drag and rolling.
    pub fn holds(&self, v2: f64, a_y: f64) -> bool {
        self.holds_on(v2, a_y, &self.flat())
    }

    /// [`Equations::holds`] on `g`: the driven axle(s) also cover the grade, and where a
    /// descent pulls harder than drag and rolling hold back, the brakes (by the bias) hold
    /// the rest.
    pub fn holds_on(&self, v2: f64, a_y: f64, g: &Ground) -> bool {
        let f = self.forces_on(v2, 0.0, a_y, g);
        if !(f.lateral_ok[0] && f.lateral_ok[1]) {
            return false;
        }
        let need = self.drag_n(v2) + self.rolling_on(v2, g) + g.grade_n(self.mass_kg);
        if need >= 0.0 {
            self.driven_n(&f) >= need
        } else {
            bias_split(self.spec.brake_bias, f.fx_avail_n[0], f.fx_avail_n[1]) >= -need
        }
    }

    /// Largest lateral acceleration held at speed² `v2` with a_x = 0, m/s² (0 where even
    /// a straight cannot be held: the tyres cannot cover drag and rolling). By bisection
    /// up to an upper bound the potentials give.
    pub fn lateral_limit_mps2(&self, v2: f64) -> f64 {
        if !self.holds(v2, 0.0) {
            return 0.0;
        }
        // Upper bound: the largest μ of either tyre at any plausible load times the whole
        // normal load, doubled for safety; grown until it fails.
        let normal = (self.weight_n + self.k_lift * v2).max(0.0);
        let mut hi = 4.0 * normal / self.mass_kg + 1.0;
        let mut grow = 0;
        while self.holds(v2, hi) && grow < 40 {
            hi *= 2.0;
            grow += 1;
        }
        let mut lo = 0.0;
        for _ in 0..MAX_ITERATIONS {
            let mid = 0.5 * (lo + hi);
            if self.holds(v2, mid) {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-12 * hi {
                break;
            }
        }
        lo
    }
}

/// The brake force of axles with `front` and `rear` available, N: both used when ideal; a
/// fixed front share β locks the first axle to reach its limit.
#[inline]
pub fn bias_split(bias: BrakeBias, front: f64, rear: f64) -> f64 {
    match bias {
        BrakeBias::Ideal => front + rear,
        BrakeBias::Front(beta) => {
            let by_front = if beta > 0.0 {
                front / beta
            } else {
                f64::INFINITY
            };
            let by_rear = if beta < 1.0 {
                rear / (1.0 - beta)
            } else {
                f64::INFINITY
            };
            by_front.min(by_rear)
        }
    }
}

/// The first root x ≥ 0 of `h` (h(0) ≥ 0, h falling by about `slope` per unit of x where
/// it is smooth): while h stays positive, steps of h/slope (the force balance's fixed
/// point) or the secant where it reaches further; once the root is bracketed, regula
/// falsi with the Illinois halving. The steps assume h does not fall much faster than
/// `slope` before the root, so a later root beyond a dip of h is not taken.
fn first_root(h: impl Fn(f64) -> f64, slope: f64) -> f64 {
    let h0 = h(0.0);
    if h0 <= 0.0 {
        return 0.0;
    }
    first_root_from(h, slope, 0.0, h0)
}

/// [`first_root`] continued from `guess` > 0, the root of a neighbouring problem: the
/// secant from the guess and its force-balance step (which contracts from either side),
/// settling most in three evaluations. Falls back to [`first_root`] from 0 where an
/// iterate leaves x > 0 or the secant does not settle.
fn first_root_near(h: impl Fn(f64) -> f64, slope: f64, guess: f64) -> f64 {
    let (mut x0, mut h0) = (guess, h(guess));
    if h0.abs() <= slope * root_tol(x0) {
        return x0;
    }
    let mut x1 = x0 + h0 / slope;
    for _ in 0..8 {
        if !(x1 > 0.0 && x1.is_finite()) {
            break;
        }
        let h1 = h(x1);
        if h1.abs() <= slope * root_tol(x1) {
            return x1;
        }
        let x2 = if h1 != h0 {
            x1 - h1 * (x1 - x0) / (h1 - h0)
        } else {
            x1 + h1 / slope
        };
        (x0, h0, x1) = (x1, h1, x2);
    }
    first_root(h, slope)
}

/// Tolerance of the roots, relative: far below the table's interpolation (1e-5 and more).
fn root_tol(x: f64) -> f64 {
    1e-9 * (1.0 + x.abs())
}

/// [`first_root`] marching on from `a` where h(a) = `fa` > 0.
fn first_root_from(h: impl Fn(f64) -> f64, slope: f64, mut a: f64, mut fa: f64) -> f64 {
    let mut b = a + fa / slope;
    let mut fb = h(b);
    let mut marched = 0;
    while fb > 0.0 {
        if fb <= slope * root_tol(b) {
            return b;
        }
        let fixed = b + fb / slope;
        let secant = if fb < fa {
            b - fb * (b - a) / (fb - fa)
        } else {
            fixed
        };
        let next = secant.max(fixed);
        (a, fa) = (b, fb);
        if (next - b).abs() <= root_tol(b) || marched >= MAX_ITERATIONS {
            return next;
        }
        b = next;
        fb = h(b);
        marched += 1;
    }
    if fb >= -slope * root_tol(b) {
        return b;
    }
    illinois(&h, slope, (a, fa), (b, fb))
}

/// Regula falsi with the Illinois halving on [a, b], h(a) = `fa` > 0 > h(b) = `fb`.
/// It stops where |h| / `slope` (the error in x) is within the tolerance.
fn illinois(
    h: &impl Fn(f64) -> f64,
    slope: f64,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
) -> f64 {
    let mut side = 0_i8;
    let mut c_prev = f64::NAN;
    for _ in 0..MAX_ITERATIONS {
        let c = (a * fb - b * fa) / (fb - fa);
        let c = if c > a && c < b { c } else { 0.5 * (a + b) };
        let fc = h(c);
        if fc.abs() <= slope * root_tol(c) {
            return c;
        }
        if fc < 0.0 {
            (b, fb) = (c, fc);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else if fc > 0.0 {
            (a, fa) = (c, fc);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            return c;
        }
        if (c - c_prev).abs() <= root_tol(c) || b - a <= root_tol(c) {
            return c;
        }
        c_prev = c;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_root_is_found_not_a_later_one() {
        // h = 3 − 0.6 x: the force balance's fixed point, 5.
        let a = first_root(|x| 3.0 - 0.6 * x, 1.0);
        assert!((a - 5.0).abs() < 1e-9, "{a}");
        // Roots at 1 and 3 (and h > 0 again beyond): the first, where the steps do not
        // overshoot it (h falls by about `slope` per unit there).
        let b = first_root(|x| (x - 1.0) * (x - 3.0), 4.0);
        assert!((b - 1.0).abs() < 1e-9, "{b}");
        // A steep drop just before the fixed-point step would land.
        let c = first_root(
            |x| {
                if x < 2.0 {
                    10.0 - x
                } else {
                    8.0 - 50.0 * (x - 2.0)
                }
            },
            1.0,
        );
        assert!((c - 2.16).abs() < 1e-9, "{c}");
    }

    #[test]
    fn a_fixed_bias_locks_the_axle_that_reaches_its_limit_first() {
        // 60 % front bias with 600 N front and 600 N rear available: the rear can take
        // 600/0.4 = 1500 N of total, the front only 600/0.6 = 1000 N.
        assert!((bias_split(BrakeBias::Front(0.6), 600.0, 600.0) - 1000.0).abs() < 1e-12);
        assert_eq!(bias_split(BrakeBias::Ideal, 600.0, 500.0), 1100.0);
        assert_eq!(bias_split(BrakeBias::Front(1.0), 600.0, 500.0), 600.0);
        assert_eq!(bias_split(BrakeBias::Front(0.0), 600.0, 500.0), 500.0);
    }
}
