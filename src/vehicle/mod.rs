//! Vehicle model stage: the forces the solver may use, behind one trait (thesis §2.1,
//! objective 2; MODEL.md §1).
//!
//! The solver is generic over [`VehicleModel`] and never sees a concrete car, so a
//! load-sensitive tyre or a bicycle model drops in as a new file here without touching
//! the solver. [`PointMass`] is the thesis' single-mass model.

pub mod accumulator;
pub mod axle;
pub mod electric;
mod gears;
mod point_mass;
mod powertrain;

pub use axle::AxleModel;
pub use gears::Gearbox;
pub use point_mass::PointMass;
pub use powertrain::Powertrain;

use crate::car::CarSpec;
use crate::track::Road;

/// The model a car is solved with: the single mass when it is one
/// ([`crate::car::AxleSpec::is_single_mass`]), the axle model otherwise.
#[derive(Debug, Clone, PartialEq)]
pub enum Vehicle {
    /// The thesis' single mass (closed forms, the fast path).
    PointMass(PointMass),
    /// The axle model (a g-g-v table).
    Axle(Box<AxleModel>),
}

impl Vehicle {
    /// The model of a valid car (its `.tir` files read). A car with an accumulator is
    /// built at its pack's power limit at the initial state of charge
    /// ([`electric::Electric::motor_power_limit_kw`]; a stint lowers it as the pack
    /// empties).
    pub fn new(car: &CarSpec) -> Vehicle {
        if let Some(e) = electric::Electric::of(car) {
            let kw = e.motor_power_limit_kw(e.pack().initial_soc());
            if kw != car.powertrain.max_power_kw {
                let mut capped = car.clone();
                capped.powertrain.max_power_kw = kw;
                return Self::build(&capped);
            }
        }
        Self::build(car)
    }

    fn build(car: &CarSpec) -> Vehicle {
        let spec = car.axle_spec();
        if spec.is_single_mass() {
            Vehicle::PointMass(PointMass::with_spec(car, &spec))
        } else {
            Vehicle::Axle(Box::new(AxleModel::with_spec(car, spec)))
        }
    }

    /// The same car with the motor's power limit at `max_power_kw` (a battery's state of
    /// charge, an energy strategy's cap), without rebuilding what does not depend on it
    /// (the axle model's g-g-v table).
    pub fn with_max_power_kw(&self, car: &CarSpec, max_power_kw: f64) -> Vehicle {
        let mut powertrain = car.powertrain.clone();
        powertrain.max_power_kw = max_power_kw;
        match self {
            Vehicle::PointMass(p) => {
                Vehicle::PointMass(p.with_powertrain(&powertrain, car.tire.radius_m))
            }
            Vehicle::Axle(a) => {
                Vehicle::Axle(Box::new(a.with_powertrain(&powertrain, car.tire.radius_m)))
            }
        }
    }

    /// Which model [`Vehicle::new`] would build for `car`, without building it.
    pub fn name_for(car: &CarSpec) -> &'static str {
        if car.axle_spec().is_single_mass() {
            "single_mass"
        } else {
            "axle"
        }
    }

    /// Which model: `"single_mass"` or `"axle"`.
    pub fn name(&self) -> &'static str {
        match self {
            Vehicle::PointMass(_) => "single_mass",
            Vehicle::Axle(_) => "axle",
        }
    }
}

/// Run `$body` with `$v` bound to the concrete model inside a [`Vehicle`], so that hot
/// loops are compiled for each model rather than dispatching on every force.
#[macro_export]
macro_rules! with_vehicle {
    ($vehicle:expr, |$v:ident| $body:expr) => {
        match $vehicle {
            $crate::vehicle::Vehicle::PointMass($v) => $body,
            $crate::vehicle::Vehicle::Axle($v) => {
                let $v: &$crate::vehicle::AxleModel = $v;
                $body
            }
        }
    };
}

/// What the solver needs to know about a car. Speeds in m/s, forces in N; `curvature_1pm`
/// is 1/R in 1/m, positive turning left (0 on a straight; its sign matters only on a banked
/// road). `road` is the element's [`Road`]: its grade, banking, vertical curvature and grip
/// (README: the road); on [`Road::FLAT`] every force is the plane's.
pub trait VehicleModel {
    /// Mass with driver, kg.
    fn mass_kg(&self) -> f64;

    /// Aerodynamic drag at speed `v_mps`, N.
    fn drag_n(&self, v_mps: f64) -> f64;

    /// Total tyre grip (radius of the friction circle) at speed `v_mps`, N.
    fn grip_n(&self, v_mps: f64) -> f64;

    /// Net longitudinal force at full throttle: the drive force the tyres and motor can
    /// both give, minus drag and the grade's pull (m g sin θ), N. Negative where they
    /// outgrow the drive.
    fn accel_force_n(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> f64;

    /// Largest decelerating force: the tyres' grip left after turning plus drag and the
    /// grade's pull, N (≥ 0: a slope steeper than the grip can hold is not modelled).
    fn brake_force_n(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> f64;

    /// Steady speed on a turn of this curvature with all grip used laterally except what
    /// balances drag and the grade ("start mode"); `f64::INFINITY` where grip grows faster
    /// than needed.
    fn apex_speed_mps(&self, curvature_1pm: f64, road: &Road) -> f64;

    /// The speed the car can never exceed (motor rpm limit), m/s.
    fn speed_cap_mps(&self) -> f64;

    /// Power drawn at the motor, W, when the tyres push with `tyre_force_n` at `v_mps`
    /// (0 when braking or coasting: no regeneration), never above the motor's limit: a
    /// step is solved to its tolerance only, so node speeds can imply a little more drive
    /// than the car has (they read 80.0005 kW on an 80 kW car).
    fn motor_power_w(&self, v_mps: f64, tyre_force_n: f64) -> f64;

    /// Longitudinal tyre force for an acceleration `a_long_mps2` at `v_mps` on `road`
    /// turning at `curvature_1pm` (the axle model's rolling resistance grows with a banked
    /// turn's load): m·a + drag + m g sin θ, N (positive drives, negative brakes).
    #[inline]
    fn tyre_force_n(&self, v_mps: f64, a_long_mps2: f64, _curvature_1pm: f64, road: &Road) -> f64 {
        self.mass_kg() * a_long_mps2 + self.drag_n(v_mps) + self.grade_force_n(road)
    }

    /// The grade's pull against the car, m g sin θ, N (negative downhill).
    fn grade_force_n(&self, road: &Road) -> f64;

    /// The apex speed of a turn on a track that is level everywhere ([`OnPlane`]): the
    /// flat road's, or lower where no speed above it can be reached on a level road (the
    /// axle model: where its motor can no longer cover drag and rolling). On a track with
    /// grades a descent can carry the car beyond that, so elements there use
    /// [`VehicleModel::apex_speed_mps`].
    #[inline]
    fn plane_apex_mps(&self, curvature_1pm: f64) -> f64 {
        self.apex_speed_mps(curvature_1pm, &Road::FLAT)
    }

    /// Speed limit of an element of this curvature: the lower of the apex speed and the cap.
    #[inline]
    fn element_cap_mps(&self, curvature_1pm: f64, road: &Road) -> f64 {
        self.apex_speed_mps(curvature_1pm, road)
            .min(self.speed_cap_mps())
    }

    /// Net longitudinal force with no drive and no brake (coasting, and during a gear
    /// shift): −(drag + rolling resistance + the grade's pull), N.
    #[inline]
    fn coast_force_n(&self, v_mps: f64, _curvature_1pm: f64, road: &Road) -> f64 {
        -self.drag_n(v_mps) - self.grade_force_n(road)
    }

    /// Road speeds at which the best gear changes up (m/s, increasing), where an
    /// accelerating car loses [`VehicleModel::shift_time_s`] of drive. Empty: one gear.
    fn upshift_speeds_mps(&self) -> &[f64] {
        &[]
    }

    /// Time without drive at each upshift, s.
    fn shift_time_s(&self) -> f64 {
        0.0
    }

    /// Largest lateral acceleration the car can hold at `v_mps` with a_x = 0 (grip only,
    /// drag balanced by the drive), m/s².
    fn lateral_limit_mps2(&self, v_mps: f64) -> f64;

    /// Highest and lowest longitudinal acceleration at `v_mps` while turning at
    /// `a_y_mps2` (the g-g-v envelope), m/s²: (full throttle, full braking; the second
    /// negative).
    fn accel_limits_mps2(&self, v_mps: f64, a_y_mps2: f64) -> (f64, f64) {
        let k = if v_mps > 0.0 {
            a_y_mps2.abs() / (v_mps * v_mps)
        } else {
            0.0
        };
        let inv_m = 1.0 / self.mass_kg();
        (
            self.accel_force_n(v_mps, k, &Road::FLAT) * inv_m,
            -self.brake_force_n(v_mps, k, &Road::FLAT) * inv_m,
        )
    }

    /// What limits full throttle at `v_mps` on `curvature_1pm`: the tyres of the driven
    /// axle(s) ([`Limit::Traction`]) or the motor ([`Limit::Power`]).
    fn drive_limit(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> Limit;

    /// What limits full braking: every axle at its grip ([`Limit::Grip`]) or the fixed
    /// bias, one axle at its limit first ([`Limit::Brake`]).
    fn brake_limit(&self, _v_mps: f64, _curvature_1pm: f64, _road: &Road) -> Limit {
        Limit::Grip
    }

    /// The gear (1 = first) and the motor speed (rpm) at road speed `v_mps`.
    fn gear_and_rpm(&self, v_mps: f64) -> (usize, f64);

    /// The gear (1 = first) and motor rpm at `v_mps` in the `band`-th gear of the best-gear
    /// sequence (what the shift pass holds: [`crate::solver::Profile::held_gear`]).
    fn held_gear_and_rpm(&self, v_mps: f64, _band: usize) -> (usize, f64) {
        self.gear_and_rpm(v_mps)
    }

    /// Normal loads on the front and rear axle at `v_mps` with accelerations `a_x_mps2`
    /// (forward) and `a_y_mps2` (horizontal, v²κ) on `road`, N.
    fn axle_loads_n(&self, v_mps: f64, a_x_mps2: f64, a_y_mps2: f64, road: &Road) -> (f64, f64);

    /// The car's state on an element driven at average speed `v_ave_mps` with
    /// acceleration `a_long_mps2` on `curvature_1pm` and `road` (the axle model's columns of
    /// `velocity.csv`). Full throttle (within 0.1 % of the drive force) is limited by
    /// traction or power, full braking by grip or the bias, drive at the coasting force
    /// on a car with gears by the shift (`power`: the powertrain gives nothing); a speed
    /// held at the rpm limit is `rpm`, anything else is held by a turn (`corner`).
    fn operating(
        &self,
        v_ave_mps: f64,
        a_long_mps2: f64,
        curvature_1pm: f64,
        road: &Road,
    ) -> Operating {
        let m = self.mass_kg();
        let (v, k) = (v_ave_mps, curvature_1pm);
        let needed_n = m * a_long_mps2;
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-3 * (a.abs().max(b.abs()) + m * 1e-2);
        let limit = if a_long_mps2 > 0.0 && near(needed_n, self.accel_force_n(v, k, road)) {
            self.drive_limit(v, k, road)
        } else if a_long_mps2 < 0.0 && near(-needed_n, self.brake_force_n(v, k, road)) {
            self.brake_limit(v, k, road)
        } else if !self.upshift_speeds_mps().is_empty()
            && a_long_mps2 < 0.0
            && near(needed_n, self.coast_force_n(v, k, road))
        {
            Limit::Power
        } else if v >= self.speed_cap_mps() * (1.0 - 1e-6) {
            Limit::Rpm
        } else {
            Limit::Corner
        };
        let (gear, motor_rpm) = self.gear_and_rpm(v);
        let (fz_front_n, fz_rear_n) = self.axle_loads_n(v, a_long_mps2, v * v * k, road);
        Operating {
            gear,
            motor_rpm,
            limit,
            fz_front_n,
            fz_rear_n,
        }
    }
}

/// What limits the car on an element (`velocity.csv` column `limit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// Braking with every axle at its grip.
    Grip,
    /// Full throttle limited by the driven tyres.
    Traction,
    /// Full throttle limited by the motor's torque or power (or no drive in a shift).
    Power,
    /// Held at the motor's rpm limit.
    Rpm,
    /// Braking limited by a fixed brake bias: one axle at its limit, the other not.
    Brake,
    /// Held by a turn: at or below its cornering limit.
    Corner,
}

impl Limit {
    /// Name as written in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Limit::Grip => "grip",
            Limit::Traction => "traction",
            Limit::Power => "power",
            Limit::Rpm => "rpm",
            Limit::Brake => "brake",
            Limit::Corner => "corner",
        }
    }
}

/// The car's state on an element beyond its speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Operating {
    /// Gear, 1 = first.
    pub gear: usize,
    /// Motor (engine) speed, rpm.
    pub motor_rpm: f64,
    /// What limits the car.
    pub limit: Limit,
    /// Normal load on the front axle, N.
    pub fz_front_n: f64,
    /// Normal load on the rear axle, N.
    pub fz_rear_n: f64,
}

/// Every method by the model inside (a branch per call: for convenience, not hot loops;
/// those use [`with_vehicle!`]).
impl VehicleModel for Vehicle {
    #[inline]
    fn mass_kg(&self) -> f64 {
        with_vehicle!(self, |v| v.mass_kg())
    }
    #[inline]
    fn drag_n(&self, v_mps: f64) -> f64 {
        with_vehicle!(self, |v| v.drag_n(v_mps))
    }
    #[inline]
    fn grip_n(&self, v_mps: f64) -> f64 {
        with_vehicle!(self, |v| v.grip_n(v_mps))
    }
    #[inline]
    fn accel_force_n(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> f64 {
        with_vehicle!(self, |v| v.accel_force_n(v_mps, curvature_1pm, road))
    }
    #[inline]
    fn brake_force_n(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> f64 {
        with_vehicle!(self, |v| v.brake_force_n(v_mps, curvature_1pm, road))
    }
    #[inline]
    fn apex_speed_mps(&self, curvature_1pm: f64, road: &Road) -> f64 {
        with_vehicle!(self, |v| v.apex_speed_mps(curvature_1pm, road))
    }
    #[inline]
    fn grade_force_n(&self, road: &Road) -> f64 {
        with_vehicle!(self, |v| v.grade_force_n(road))
    }
    #[inline]
    fn speed_cap_mps(&self) -> f64 {
        with_vehicle!(self, |v| v.speed_cap_mps())
    }
    #[inline]
    fn element_cap_mps(&self, curvature_1pm: f64, road: &Road) -> f64 {
        with_vehicle!(self, |v| v.element_cap_mps(curvature_1pm, road))
    }
    #[inline]
    fn plane_apex_mps(&self, curvature_1pm: f64) -> f64 {
        with_vehicle!(self, |v| v.plane_apex_mps(curvature_1pm))
    }
    #[inline]
    fn motor_power_w(&self, v_mps: f64, tyre_force_n: f64) -> f64 {
        with_vehicle!(self, |v| v.motor_power_w(v_mps, tyre_force_n))
    }
    #[inline]
    fn tyre_force_n(&self, v_mps: f64, a_long_mps2: f64, curvature_1pm: f64, road: &Road) -> f64 {
        with_vehicle!(self, |v| v.tyre_force_n(
            v_mps,
            a_long_mps2,
            curvature_1pm,
            road
        ))
    }
    #[inline]
    fn coast_force_n(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> f64 {
        with_vehicle!(self, |v| v.coast_force_n(v_mps, curvature_1pm, road))
    }
    #[inline]
    fn upshift_speeds_mps(&self) -> &[f64] {
        with_vehicle!(self, |v| v.upshift_speeds_mps())
    }
    #[inline]
    fn shift_time_s(&self) -> f64 {
        with_vehicle!(self, |v| v.shift_time_s())
    }
    #[inline]
    fn lateral_limit_mps2(&self, v_mps: f64) -> f64 {
        with_vehicle!(self, |v| v.lateral_limit_mps2(v_mps))
    }
    #[inline]
    fn accel_limits_mps2(&self, v_mps: f64, a_y_mps2: f64) -> (f64, f64) {
        with_vehicle!(self, |v| v.accel_limits_mps2(v_mps, a_y_mps2))
    }
    #[inline]
    fn drive_limit(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> Limit {
        with_vehicle!(self, |v| v.drive_limit(v_mps, curvature_1pm, road))
    }
    #[inline]
    fn brake_limit(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> Limit {
        with_vehicle!(self, |v| v.brake_limit(v_mps, curvature_1pm, road))
    }
    #[inline]
    fn gear_and_rpm(&self, v_mps: f64) -> (usize, f64) {
        with_vehicle!(self, |v| v.gear_and_rpm(v_mps))
    }
    #[inline]
    fn held_gear_and_rpm(&self, v_mps: f64, band: usize) -> (usize, f64) {
        with_vehicle!(self, |v| v.held_gear_and_rpm(v_mps, band))
    }
    #[inline]
    fn axle_loads_n(&self, v_mps: f64, a_x_mps2: f64, a_y_mps2: f64, road: &Road) -> (f64, f64) {
        with_vehicle!(self, |v| v.axle_loads_n(v_mps, a_x_mps2, a_y_mps2, road))
    }
    #[inline]
    fn operating(
        &self,
        v_ave_mps: f64,
        a_long_mps2: f64,
        curvature_1pm: f64,
        road: &Road,
    ) -> Operating {
        with_vehicle!(self, |v| v.operating(
            v_ave_mps,
            a_long_mps2,
            curvature_1pm,
            road
        ))
    }
}

/// `V` on a level track: every method with the road taken as [`Road::FLAT`] whatever it is
/// given. The solver drives a flat track through it, so that the models' flat paths are
/// compiled with the road known (its trigonometry folded away): a flat track costs what it
/// cost before roads existed.
pub struct OnPlane<'a, V: ?Sized>(pub &'a V);

impl<V: VehicleModel + ?Sized> VehicleModel for OnPlane<'_, V> {
    #[inline(always)]
    fn mass_kg(&self) -> f64 {
        self.0.mass_kg()
    }
    #[inline(always)]
    fn drag_n(&self, v_mps: f64) -> f64 {
        self.0.drag_n(v_mps)
    }
    #[inline(always)]
    fn grip_n(&self, v_mps: f64) -> f64 {
        self.0.grip_n(v_mps)
    }
    #[inline(always)]
    fn accel_force_n(&self, v_mps: f64, curvature_1pm: f64, _road: &Road) -> f64 {
        self.0.accel_force_n(v_mps, curvature_1pm, &Road::FLAT)
    }
    #[inline(always)]
    fn brake_force_n(&self, v_mps: f64, curvature_1pm: f64, _road: &Road) -> f64 {
        self.0.brake_force_n(v_mps, curvature_1pm, &Road::FLAT)
    }
    #[inline(always)]
    fn apex_speed_mps(&self, curvature_1pm: f64, _road: &Road) -> f64 {
        self.0.plane_apex_mps(curvature_1pm)
    }
    #[inline(always)]
    fn plane_apex_mps(&self, curvature_1pm: f64) -> f64 {
        self.0.plane_apex_mps(curvature_1pm)
    }
    #[inline(always)]
    fn grade_force_n(&self, _road: &Road) -> f64 {
        0.0
    }
    #[inline(always)]
    fn speed_cap_mps(&self) -> f64 {
        self.0.speed_cap_mps()
    }
    #[inline(always)]
    fn motor_power_w(&self, v_mps: f64, tyre_force_n: f64) -> f64 {
        self.0.motor_power_w(v_mps, tyre_force_n)
    }
    #[inline(always)]
    fn tyre_force_n(&self, v_mps: f64, a_long_mps2: f64, curvature_1pm: f64, _road: &Road) -> f64 {
        self.0
            .tyre_force_n(v_mps, a_long_mps2, curvature_1pm, &Road::FLAT)
    }
    #[inline(always)]
    fn element_cap_mps(&self, curvature_1pm: f64, _road: &Road) -> f64 {
        self.0
            .plane_apex_mps(curvature_1pm)
            .min(self.0.speed_cap_mps())
    }
    #[inline(always)]
    fn coast_force_n(&self, v_mps: f64, curvature_1pm: f64, _road: &Road) -> f64 {
        self.0.coast_force_n(v_mps, curvature_1pm, &Road::FLAT)
    }
    #[inline(always)]
    fn upshift_speeds_mps(&self) -> &[f64] {
        self.0.upshift_speeds_mps()
    }
    #[inline(always)]
    fn shift_time_s(&self) -> f64 {
        self.0.shift_time_s()
    }
    #[inline(always)]
    fn lateral_limit_mps2(&self, v_mps: f64) -> f64 {
        self.0.lateral_limit_mps2(v_mps)
    }
    #[inline(always)]
    fn accel_limits_mps2(&self, v_mps: f64, a_y_mps2: f64) -> (f64, f64) {
        self.0.accel_limits_mps2(v_mps, a_y_mps2)
    }
    #[inline(always)]
    fn drive_limit(&self, v_mps: f64, curvature_1pm: f64, _road: &Road) -> Limit {
        self.0.drive_limit(v_mps, curvature_1pm, &Road::FLAT)
    }
    #[inline(always)]
    fn brake_limit(&self, v_mps: f64, curvature_1pm: f64, _road: &Road) -> Limit {
        self.0.brake_limit(v_mps, curvature_1pm, &Road::FLAT)
    }
    #[inline(always)]
    fn gear_and_rpm(&self, v_mps: f64) -> (usize, f64) {
        self.0.gear_and_rpm(v_mps)
    }
    #[inline(always)]
    fn held_gear_and_rpm(&self, v_mps: f64, band: usize) -> (usize, f64) {
        self.0.held_gear_and_rpm(v_mps, band)
    }
    #[inline(always)]
    fn axle_loads_n(&self, v_mps: f64, a_x_mps2: f64, a_y_mps2: f64, _road: &Road) -> (f64, f64) {
        self.0.axle_loads_n(v_mps, a_x_mps2, a_y_mps2, &Road::FLAT)
    }
    fn operating(
        &self,
        v_ave_mps: f64,
        a_long_mps2: f64,
        curvature_1pm: f64,
        _road: &Road,
    ) -> Operating {
        self.0
            .operating(v_ave_mps, a_long_mps2, curvature_1pm, &Road::FLAT)
    }
}

/// The apex speed of a single mass on a road (README: the road), m/s: with u = v², the
/// highest u reached from standstill at which (A + B u)² ≥ (C u − D)² + (E u + F)² — the grip
/// circle μ N = A + B u holding the turn's lateral force C u − D and the drag plus the
/// grade's pull E u + F at a_x = 0. `f64::INFINITY` where it holds at every speed; 0 where
/// it does not hold at standstill (a bank or grade steeper than the grip: the car slides
/// off, an element it cannot drive).
pub(crate) fn first_infeasible_speed(a: f64, b: f64, c: f64, d: f64, e: f64, f: f64) -> f64 {
    let qa = b * b - c * c - e * e;
    let qb = 2.0 * (a * b + c * d - e * f);
    let qc = a * a - d * d - f * f;
    // The normal load A + B u vanishes at u0 (a crest that lifts the car): no grip beyond.
    let lift_u = if b < 0.0 { -a / b } else { f64::INFINITY };
    let disc = qb * qb - 4.0 * qa * qc;
    // The real roots of qa u² + qb u + qc, ascending, by the stable formula.
    let roots = || -> Option<(f64, f64)> {
        if disc < 0.0 {
            return None;
        }
        if qa == 0.0 {
            return (qb != 0.0).then(|| {
                let r = -qc / qb;
                (r, r)
            });
        }
        let q = -0.5 * (qb + qb.signum() * disc.sqrt());
        let (r1, r2) = if q == 0.0 {
            (0.0, 0.0)
        } else {
            (q / qa, qc / q)
        };
        Some((r1.min(r2), r1.max(r2)))
    };
    if qc < 0.0 {
        // Not held at standstill: the car slides off this road, whatever it might hold at
        // speed (it would have to arrive faster than it can stay): the element cannot be
        // driven.
        return 0.0;
    }
    let speed = |u: f64| u.max(0.0).sqrt();
    match roots() {
        // Holds from standstill to the first root at which it stops holding.
        Some((_, r2)) if qa < 0.0 => speed(r2.min(lift_u)),
        Some((r1, _)) if qa > 0.0 && r1 > 0.0 => speed(r1.min(lift_u)),
        Some((r, _)) if qa == 0.0 && qb < 0.0 => speed(r.min(lift_u)),
        _ if lift_u.is_finite() => speed(lift_u),
        _ => f64::INFINITY,
    }
}
