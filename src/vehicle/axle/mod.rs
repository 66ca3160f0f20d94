//! The axle model (MODEL.md §8; the thesis' first future work, §4.1): four wheel loads
//! from load transfer, load-sensitive tyres per axle with combined slip, a driven axle,
//! gears, a brake bias, rotating inertia and rolling resistance. Quasi-steady: the car is
//! in equilibrium at every element for the (v, a_x, a_y) it drives.
//!
//! Its limits are implicit (the loads depend on the accelerations), so they are solved
//! once per car into a g-g-v table ([`table::GgvTable`]) that the solver interpolates;
//! the motor's force (per gear) and the resistances are evaluated exactly.

mod physics;
mod table;

pub use physics::{AxleForces, Equations};
pub use table::{GgvTable, LATERAL_COLUMNS, SPEED_ROWS};

use super::{Gearbox, Limit, VehicleModel};
use crate::car::{BrakeBias, CarSpec};
use crate::track::Road;
pub use physics::Ground;

/// Headroom of the table above the car's rpm-limited top speed.
const TABLE_HEADROOM: f64 = 1.02;
/// Highest speed tabulated, m/s (a car capped higher holds the last row above it).
const TABLE_MAX_MPS: f64 = 150.0;

/// A car solved with the axle model.
#[derive(Debug, Clone, PartialEq)]
pub struct AxleModel {
    eq: Equations,
    table: GgvTable,
    gearbox: Gearbox,
    /// m + J / r², kg: the mass the motor accelerates.
    drive_mass_kg: f64,
    /// J / r², kg.
    rotating_mass_kg: f64,
    inv_mass: f64,
    shift_time_s: f64,
    /// The speed above which the motor cannot cover drag and rolling on a straight, m/s
    /// (∞ when it can up to the rpm limit): no turn is held faster.
    motor_top_mps: f64,
}

impl AxleModel {
    /// Build the model (and its g-g-v table) of a valid car whose `.tir` files are read.
    pub fn new(car: &CarSpec) -> AxleModel {
        Self::with_spec(car, car.axle_spec())
    }

    /// [`AxleModel::new`] with the car's axle parameters already resolved.
    pub(crate) fn with_spec(car: &CarSpec, spec: crate::car::AxleSpec) -> AxleModel {
        let half_rho = 0.5 * car.aero.air_density_kgpm3;
        let gearbox = Gearbox::new(&car.powertrain, car.tire.radius_m);
        let r = car.tire.radius_m;
        let rotating_mass_kg = spec.rotating_inertia_kgm2 / (r * r);
        let shift_time_s = spec.gearing.shift_time_s;
        let eq = Equations {
            mass_kg: car.mass_kg,
            weight_n: car.mass_kg * car.gravity_mps2,
            k_drag: half_rho * car.aero.cda_m2,
            k_lift: half_rho * car.aero.cla_m2,
            spec,
        };
        let top = (gearbox.speed_cap_mps() * TABLE_HEADROOM).min(TABLE_MAX_MPS);
        let table = GgvTable::build(&eq, top);
        let motor_top_mps = motor_top_mps(&eq, &gearbox);
        AxleModel {
            motor_top_mps,
            table,
            gearbox,
            drive_mass_kg: car.mass_kg + rotating_mass_kg,
            rotating_mass_kg,
            inv_mass: 1.0 / car.mass_kg,
            shift_time_s,
            eq,
        }
    }

    /// This car with another powertrain of the same gearing (tyre radius
    /// `tire_radius_m`): another power limit keeps the g-g-v table, which holds the tyres'
    /// limits only.
    pub fn with_powertrain(&self, spec: &crate::car::PowertrainSpec, tire_radius_m: f64) -> Self {
        let gearbox = Gearbox::new(spec, tire_radius_m);
        AxleModel {
            motor_top_mps: motor_top_mps(&self.eq, &gearbox),
            gearbox,
            ..self.clone()
        }
    }

    /// The exact equations (slow: for tests and the g-g-v output).
    pub fn equations(&self) -> &Equations {
        &self.eq
    }

    /// The interpolated table.
    pub fn table(&self) -> &GgvTable {
        &self.table
    }

    /// Drag plus rolling resistance at `v_mps`, N.
    #[inline]
    fn resist_n(&self, v_mps: f64) -> f64 {
        self.eq.resist_n(v_mps * v_mps)
    }

    /// Drag, rolling resistance and the grade's pull on `road` (turning at `curvature_1pm`)
    /// at `v_mps`, and the ground there, N.
    #[inline]
    fn resist_on(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> (f64, Ground) {
        let v2 = v_mps * v_mps;
        let g = self.eq.ground(road, curvature_1pm);
        let resist = self.eq.drag_n(v2) + self.eq.rolling_on(v2, &g) + g.grade_n(self.eq.mass_kg);
        (resist, g)
    }

    /// Full-throttle acceleration's two branches on a road that is not flat, solved from
    /// the equations (the table holds the plane only): traction and motor, m/s².
    fn drive_branches_on(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> (f64, f64) {
        let v2 = v_mps * v_mps;
        let (resist, g) = self.resist_on(v_mps, curvature_1pm, road);
        let a_y = self.eq.lateral_on(road, v2, curvature_1pm);
        let traction = self.eq.traction_accel_on(v2, a_y, None, &g);
        let motor = (self.gearbox.drive_force_n(v_mps) - resist) / self.drive_mass_kg;
        (traction, motor)
    }

    /// The apex speed on a road that is not flat (README: the road): the first speed,
    /// bracketed and bisected, at which the car no longer holds the turn with a_x = 0 (both
    /// axles their in-plane lateral share, the driven axle(s) or the brakes the drag,
    /// rolling and grade); ∞ when it holds up to the rpm limit, 0 where it does not hold
    /// at walking pace.
    fn road_apex_mps(&self, curvature_1pm: f64, road: &Road) -> f64 {
        let g = self.eq.ground(road, curvature_1pm);
        // Grip only: the motor's top speed on a level road is no limit where a descent
        // carries the car beyond it (the forward steps slow it where it cannot hold).
        let holds = |v: f64| {
            let v2 = v * v;
            self.eq
                .holds_on(v2, self.eq.lateral_on(road, v2, curvature_1pm), &g)
        };
        let cap = self.gearbox.speed_cap_mps();
        let bisect = |mut lo: f64, mut hi: f64| {
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if holds(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
                if hi - lo <= 1e-12 * hi {
                    break;
                }
            }
            lo
        };
        const WALK_MPS: f64 = 0.25;
        const STEP: f64 = 1.25;
        if holds(WALK_MPS) {
            // Held from standstill up to one speed: bracket it from the plane's apex speed
            // for this turn, which a road moves by a few per cent (a third of the holds a
            // scan from walking pace takes).
            let guess = self
                .table
                .apex_speed_mps(curvature_1pm)
                .min(self.motor_top_mps);
            let guess = guess.clamp(WALK_MPS, cap);
            let (mut lo, mut hi) = (guess, guess);
            if holds(guess) {
                loop {
                    if lo >= cap {
                        return f64::INFINITY;
                    }
                    hi = (lo * STEP).min(cap);
                    if !holds(hi) {
                        break;
                    }
                    lo = hi;
                }
            } else {
                lo = (hi / STEP).max(WALK_MPS);
                while !holds(lo) {
                    hi = lo;
                    lo = (lo / STEP).max(WALK_MPS);
                }
            }
            return bisect(lo, hi);
        }
        // Not held at walking pace: the car slides off this road (a bank or grade steeper
        // than the grip), an element it cannot drive (as the single mass has it).
        0.0
    }

    /// Full-throttle acceleration's two branches at (v, a_y): traction and motor, m/s².
    #[inline(always)]
    fn drive_branches(&self, v_mps: f64, a_y: f64) -> (f64, f64) {
        let resist = self.resist_n(v_mps);
        let traction = (self.table.traction_n(v_mps, a_y) - resist) * self.inv_mass;
        let motor = (self.gearbox.drive_force_n(v_mps) - resist) / self.drive_mass_kg;
        (traction, motor)
    }
}

/// The speed above which the motor cannot cover drag and rolling on a straight, m/s (∞
/// when it can up to the rpm limit), by bisection.
fn motor_top_mps(eq: &Equations, gearbox: &Gearbox) -> f64 {
    let surplus = |v: f64| gearbox.drive_force_n(v) - eq.resist_n(v * v);
    let cap = gearbox.speed_cap_mps();
    if surplus(cap) >= 0.0 {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (0.0, cap);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if surplus(mid) >= 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

impl VehicleModel for AxleModel {
    #[inline]
    fn mass_kg(&self) -> f64 {
        self.eq.mass_kg
    }

    #[inline]
    fn drag_n(&self, v_mps: f64) -> f64 {
        self.eq.drag_n(v_mps * v_mps)
    }

    fn grip_n(&self, v_mps: f64) -> f64 {
        // The friction circle's radius has no single meaning here: the straight-line
        // braking force the tyres give (without drag and rolling).
        self.table.brake_n(v_mps, 0.0)
    }

    #[inline]
    fn grade_force_n(&self, road: &Road) -> f64 {
        if road.sin_grade() == 0.0 {
            0.0
        } else {
            self.eq.weight_n * road.sin_grade()
        }
    }

    #[inline(always)]
    fn accel_force_n(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> f64 {
        let (traction, motor) = if road.is_flat() {
            self.drive_branches(v_mps, v_mps * v_mps * curvature_1pm)
        } else {
            self.drive_branches_on(v_mps, curvature_1pm, road)
        };
        self.eq.mass_kg * traction.min(motor)
    }

    #[inline(always)]
    fn brake_force_n(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> f64 {
        if road.is_flat() {
            return self.table.brake_n(v_mps, v_mps * v_mps * curvature_1pm) + self.resist_n(v_mps);
        }
        let v2 = v_mps * v_mps;
        let g = self.eq.ground(road, curvature_1pm);
        let a_y = self.eq.lateral_on(road, v2, curvature_1pm);
        -self.eq.mass_kg * self.eq.brake_accel_on(v2, a_y, None, &g)
    }

    fn apex_speed_mps(&self, curvature_1pm: f64, road: &Road) -> f64 {
        if road.is_flat() {
            self.table.apex_speed_mps(curvature_1pm)
        } else {
            self.road_apex_mps(curvature_1pm, road)
        }
    }

    /// On a level track no speed above the motor's top speed on a straight is reached, so
    /// no turn is held faster.
    fn plane_apex_mps(&self, curvature_1pm: f64) -> f64 {
        self.table
            .apex_speed_mps(curvature_1pm)
            .min(self.motor_top_mps)
    }

    #[inline]
    fn speed_cap_mps(&self) -> f64 {
        self.gearbox.speed_cap_mps()
    }

    fn motor_power_w(&self, v_mps: f64, tyre_force_n: f64) -> f64 {
        let wheel_w = (tyre_force_n * v_mps)
            .max(0.0)
            .min(self.gearbox.wheel_power_w());
        wheel_w / self.gearbox.efficiency()
    }

    /// The force at the wheels for `a_long_mps2`: m a + drag + rolling, and when driving
    /// the rotating parts' J/r² a too (the motor spins them up; the brakes slow them).
    #[inline]
    fn tyre_force_n(&self, v_mps: f64, a_long_mps2: f64, curvature_1pm: f64, road: &Road) -> f64 {
        let resist = if road.is_flat() {
            self.resist_n(v_mps)
        } else {
            self.resist_on(v_mps, curvature_1pm, road).0
        };
        let base = self.eq.mass_kg * a_long_mps2 + resist;
        // Only a driving motor spins the rotating parts up (a car coasting faster down a
        // descent is sped up by gravity through the tyres).
        let inertia = if a_long_mps2 > 0.0 && base > 0.0 {
            self.rotating_mass_kg * a_long_mps2
        } else {
            0.0
        };
        base + inertia
    }

    fn coast_force_n(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> f64 {
        if road.is_flat() {
            -self.resist_n(v_mps)
        } else {
            -self.resist_on(v_mps, curvature_1pm, road).0
        }
    }

    fn upshift_speeds_mps(&self) -> &[f64] {
        self.gearbox.upshift_speeds_mps()
    }

    fn shift_time_s(&self) -> f64 {
        self.shift_time_s
    }

    fn lateral_limit_mps2(&self, v_mps: f64) -> f64 {
        self.table.lateral_limit_mps2(v_mps)
    }

    fn drive_limit(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> Limit {
        let (traction, motor) = if road.is_flat() {
            self.drive_branches(v_mps, v_mps * v_mps * curvature_1pm)
        } else {
            self.drive_branches_on(v_mps, curvature_1pm, road)
        };
        if traction < motor {
            Limit::Traction
        } else {
            Limit::Power
        }
    }

    fn brake_limit(&self, _v_mps: f64, _curvature_1pm: f64, _road: &Road) -> Limit {
        match self.eq.spec.brake_bias {
            BrakeBias::Ideal => Limit::Grip,
            BrakeBias::Front(_) => Limit::Brake,
        }
    }

    fn gear_and_rpm(&self, v_mps: f64) -> (usize, f64) {
        self.gearbox.gear_and_rpm(v_mps)
    }

    fn held_gear_and_rpm(&self, v_mps: f64, band: usize) -> (usize, f64) {
        self.gearbox.band_gear_and_rpm(v_mps, band)
    }

    fn axle_loads_n(&self, v_mps: f64, a_x_mps2: f64, a_y_mps2: f64, road: &Road) -> (f64, f64) {
        let v2 = v_mps * v_mps;
        let [front, rear] = if road.is_flat() {
            self.eq.axle_loads_n(v2, a_x_mps2)
        } else {
            let curvature_1pm = if v2 > 0.0 { a_y_mps2 / v2 } else { 0.0 };
            self.eq
                .axle_loads_on(v2, a_x_mps2, &self.eq.ground(road, curvature_1pm))
        };
        (front, rear)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::Road;
    use crate::vehicle::PointMass;

    /// my20 with a neutral axle key set: the axle model's machinery on a car that is a
    /// single mass.
    fn neutral() -> CarSpec {
        let mut car = crate::car::my20();
        car.chassis = Some(crate::car::ChassisSpec {
            cg_height_m: Some(0.0),
            ..Default::default()
        });
        car
    }

    /// On a car that is a single mass the table reproduces the closed forms within its
    /// interpolation: across a row the ellipse is exact in u², between rows the squared
    /// forces grow as (μ(m g + k_L v²))², quadratic in v² where the rows are linear
    /// (measured 2.0e-5 relative on my20 with 65 rows, about 0.3 mm/s at 30 m/s), and
    /// a_y,lim is linear in v² but for drag.
    #[test]
    fn on_a_single_mass_car_the_table_is_the_closed_form() {
        let car = neutral();
        let axle = AxleModel::new(&car);
        let point = PointMass::new(&car);
        let mut worst = [0.0_f64; 3];
        for i in 1..60 {
            let v = 0.55 * i as f64;
            for r in [4.5, 7.0, 12.0, 30.0, 80.0, 1e9] {
                let k = 1.0 / r;
                if v > point.element_cap_mps(k, &crate::track::Road::FLAT) {
                    continue;
                }
                let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1.0);
                worst[0] = worst[0].max(rel(
                    axle.accel_force_n(v, k, &crate::track::Road::FLAT),
                    point.accel_force_n(v, k, &crate::track::Road::FLAT),
                ));
                worst[1] = worst[1].max(rel(
                    axle.brake_force_n(v, k, &crate::track::Road::FLAT),
                    point.brake_force_n(v, k, &crate::track::Road::FLAT),
                ));
            }
        }
        for r in [4.5, 7.0, 9.125, 12.0, 30.0, 80.0] {
            let (a, p) = (
                axle.element_cap_mps(1.0 / r, &crate::track::Road::FLAT),
                point.element_cap_mps(1.0 / r, &crate::track::Road::FLAT),
            );
            worst[2] = worst[2].max((a - p).abs() / p);
        }
        assert!(worst[0] < 3e-5 && worst[1] < 3e-5, "{worst:?}");
        assert!(worst[2] < 1e-5, "{worst:?}");
    }

    /// An FSAE-like rear-drive car with load transfer, load-sensitive tyres of another
    /// exponent at the front, aero balance forward and a fixed brake bias.
    pub(crate) fn rwd() -> CarSpec {
        let mut car = crate::car::my20();
        car.chassis = Some(crate::car::ChassisSpec {
            wheelbase_m: Some(1.55),
            cg_height_m: Some(0.3),
            front_weight_fraction: Some(0.46),
            track_front_m: Some(1.22),
            track_rear_m: Some(1.18),
            roll_stiffness_front_fraction: Some(0.55),
        });
        car.aero.front_downforce_fraction = Some(0.42);
        car.aero.drag_height_m = Some(0.5);
        car.tire.mu = None;
        car.tire.model = Some(crate::car::TireModelKind::Linear);
        (car.tire.mu_x, car.tire.mu_y, car.tire.fz0_n) = (Some(1.5), Some(1.6), Some(700.0));
        (car.tire.dmu_x_dfz_1pn, car.tire.dmu_y_dfz_1pn) = (Some(-2.0e-4), Some(-2.5e-4));
        car.tire.front = Some(crate::car::AxleTireSpec {
            friction_exponent: Some(1.7),
            ..Default::default()
        });
        car.powertrain.driven = Some(crate::car::Driven::Rear);
        car.powertrain.rolling_resistance = Some(0.015);
        car.powertrain.rotating_inertia_kgm2 = Some(0.8);
        car.brakes = Some(crate::car::BrakesSpec {
            bias_front: Some(0.62),
            bias: None,
        });
        car
    }

    /// The table against the exact equations off its grid, on a car whose forces are
    /// nothing like an ellipse in u²: traction within 6e-5 of the straight-line force
    /// (measured 3.7e-5); braking within 6e-4 (measured 3.6e-4), its largest gap near the
    /// lateral limit where the fixed bias hands the limit from one axle to the other (a
    /// kink between two columns); the lateral limit within 1e-5.
    #[test]
    fn the_table_interpolates_the_exact_limits_closely() {
        let axle = AxleModel::new(&rwd());
        let eq = axle.equations();
        let t = axle.table();
        let (mut worst_t, mut worst_b, mut worst_lat) = (0.0_f64, 0.0_f64, 0.0_f64);
        for i in 0..40 {
            let v = 0.37 + 0.83 * i as f64;
            let v2 = v * v;
            let lim = eq.lateral_limit_mps2(v2);
            worst_lat = worst_lat.max((t.lateral_limit_mps2(v) - lim).abs() / lim);
            let scale_t = eq.traction_accel_mps2(v2, 0.0) * eq.mass_kg;
            let scale_b = -eq.brake_accel_mps2(v2, 0.0) * eq.mass_kg;
            for j in 0..23 {
                let a_y = lim * (0.013 + 0.043 * j as f64).min(0.999);
                let resist = eq.resist_n(v2);
                let exact_t = (eq.mass_kg * eq.traction_accel_mps2(v2, a_y) + resist).max(0.0);
                let exact_b = (-eq.mass_kg * eq.brake_accel_mps2(v2, a_y) - resist).max(0.0);
                let (tt, bb) = t.forces_n(v, a_y);
                worst_t = worst_t.max((tt - exact_t).abs() / scale_t);
                worst_b = worst_b.max((bb - exact_b).abs() / scale_b);
            }
        }
        assert!(
            worst_t < 6e-5 && worst_b < 6e-4 && worst_lat < 1e-5,
            "traction {worst_t:e}, brake {worst_b:e}, lateral {worst_lat:e}"
        );
    }

    /// Roads of every kind: a climb, a descent, banked into and off-camber, a crest, a dip,
    /// a grip patch, and all at once.
    fn roads() -> Vec<Road> {
        let deg = f64::to_radians;
        vec![
            Road::new(0.06f64.atan(), 0.0, 0.0, 1.0),
            Road::new(-0.08f64.atan(), 0.0, 0.0, 1.0),
            Road::new(0.0, deg(8.0), 0.0, 1.0),
            Road::new(0.0, deg(-8.0), 0.0, 1.0),
            Road::new(0.0, 0.0, -1.0 / 150.0, 1.0),
            Road::new(0.0, 0.0, 1.0 / 150.0, 1.0),
            Road::new(0.0, 0.0, 0.0, 0.7),
            Road::new(0.04f64.atan(), deg(5.0), -1.0 / 300.0, 0.9),
        ]
    }

    #[test]
    fn on_a_road_a_single_mass_car_solved_from_the_equations_is_the_closed_form() {
        let (axle, point) = (AxleModel::new(&neutral()), PointMass::new(&neutral()));
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1.0);
        for road in roads() {
            for r in [6.0, 15.0, 40.0, -9.0, f64::INFINITY] {
                let k = 1.0 / r;
                let (va, vp) = (
                    axle.element_cap_mps(k, &road),
                    point.element_cap_mps(k, &road),
                );
                assert!(
                    (va.is_infinite() && vp.is_infinite()) || rel(va, vp) < 1e-9,
                    "R={r} {road:?}: cap {va} vs {vp}"
                );
                for v in [3.0, 9.0, 14.0, 21.0] {
                    if v >= vp.min(point.speed_cap_mps()) {
                        continue;
                    }
                    let (fa, fp) = (
                        axle.accel_force_n(v, k, &road),
                        point.accel_force_n(v, k, &road),
                    );
                    assert!(
                        rel(fa, fp) < 1e-9,
                        "R={r} v={v} {road:?}: drive {fa} vs {fp}"
                    );
                    let (ba, bp) = (
                        axle.brake_force_n(v, k, &road),
                        point.brake_force_n(v, k, &road),
                    );
                    assert!(
                        rel(ba, bp) < 1e-9,
                        "R={r} v={v} {road:?}: brake {ba} vs {bp}"
                    );
                    let (ca, cp) = (
                        axle.coast_force_n(v, k, &road),
                        point.coast_force_n(v, k, &road),
                    );
                    assert!(rel(ca, cp) < 1e-12, "v={v} {road:?}: coast {ca} vs {cp}");
                }
            }
        }
    }

    #[test]
    fn a_nearly_flat_road_solved_from_the_equations_agrees_with_the_table() {
        // The exact path and the table's interpolation of the plane, within the table's
        // accuracy (the_table_interpolates_the_exact_limits_closely).
        let axle = AxleModel::new(&rwd());
        let road = Road::new(1e-12, 0.0, 0.0, 1.0);
        assert!(!road.is_flat());
        let flat = Road::FLAT;
        for r in [8.0, 20.0, 60.0] {
            let k = 1.0 / r;
            let (a, b) = (
                axle.element_cap_mps(k, &road),
                axle.element_cap_mps(k, &flat),
            );
            assert!((a - b).abs() < 1e-4 * b, "R={r}: {a} vs {b}");
            for v in [5.0, 10.0] {
                if v >= b {
                    continue;
                }
                let scale = axle.brake_force_n(v, 0.0, &flat);
                let (x, y) = (
                    axle.accel_force_n(v, k, &road),
                    axle.accel_force_n(v, k, &flat),
                );
                assert!((x - y).abs() < 6e-4 * scale, "R={r} v={v}: {x} vs {y}");
                let (x, y) = (
                    axle.brake_force_n(v, k, &road),
                    axle.brake_force_n(v, k, &flat),
                );
                assert!((x - y).abs() < 6e-4 * scale, "R={r} v={v}: {x} vs {y}");
            }
        }
    }

    #[test]
    fn a_climb_moves_load_to_the_rear_as_an_acceleration_of_g_sin_theta_does() {
        // Standing on a 10 % grade: the rear axle gains m g sin θ h / l (pitch), and both
        // lose to cos θ.
        let car = rwd();
        let axle = AxleModel::new(&car);
        let theta = 0.1f64.atan();
        let road = Road::new(theta, 0.0, 0.0, 1.0);
        let (m, g) = (car.mass_kg, car.gravity_mps2);
        let (h, l, wf) = (0.3, 1.55, 0.46);
        let (front, rear) = axle.axle_loads_n(0.0, 0.0, 0.0, &road);
        let pitch = m * g * theta.sin() * h / l;
        let w = m * g * theta.cos();
        assert!((front - (wf * w - pitch)).abs() < 1e-9 * w, "{front}");
        assert!((rear - ((1.0 - wf) * w + pitch)).abs() < 1e-9 * w, "{rear}");
    }
}
