//! Vehicle model stage: the forces the solver may use, behind one trait (thesis §2.1,
//! objective 2; MODEL.md §1).
//!
//! The solver is generic over [`VehicleModel`] and never sees a concrete car, so a
//! load-sensitive tyre or a bicycle model drops in as a new file here without touching
//! the solver. [`PointMass`] is the thesis' single-mass model.

mod point_mass;
mod powertrain;

pub use point_mass::PointMass;
pub use powertrain::Powertrain;

/// What the solver needs to know about a car. Speeds in m/s, forces in N; `curvature_1pm`
/// is 1/R in 1/m, its sign ignored (0 on a straight).
pub trait VehicleModel {
    /// Mass with driver, kg.
    fn mass_kg(&self) -> f64;

    /// Aerodynamic drag at speed `v_mps`, N.
    fn drag_n(&self, v_mps: f64) -> f64;

    /// Total tyre grip (radius of the friction circle) at speed `v_mps`, N.
    fn grip_n(&self, v_mps: f64) -> f64;

    /// Net longitudinal force at full throttle: the drive force the tyres and motor can
    /// both give, minus drag, N. Negative where drag outgrows the drive.
    fn accel_force_n(&self, v_mps: f64, curvature_1pm: f64) -> f64;

    /// Largest decelerating force: the tyres' grip left after turning plus drag, N (≥ 0).
    fn brake_force_n(&self, v_mps: f64, curvature_1pm: f64) -> f64;

    /// Steady speed on a turn of this curvature with all grip used laterally except what
    /// balances drag ("start mode"); `f64::INFINITY` where grip grows faster than needed.
    fn apex_speed_mps(&self, curvature_1pm: f64) -> f64;

    /// The speed the car can never exceed (motor rpm limit), m/s.
    fn speed_cap_mps(&self) -> f64;

    /// Power drawn at the motor, W, when the tyres push with `tyre_force_n` at `v_mps`
    /// (0 when braking or coasting: no regeneration).
    fn motor_power_w(&self, v_mps: f64, tyre_force_n: f64) -> f64;

    /// Longitudinal tyre force for an acceleration `a_long_mps2` at `v_mps`: m·a + drag, N
    /// (positive drives, negative brakes).
    fn tyre_force_n(&self, v_mps: f64, a_long_mps2: f64) -> f64 {
        self.mass_kg() * a_long_mps2 + self.drag_n(v_mps)
    }

    /// Speed limit of an element of this curvature: the lower of the apex speed and the cap.
    fn element_cap_mps(&self, curvature_1pm: f64) -> f64 {
        self.apex_speed_mps(curvature_1pm).min(self.speed_cap_mps())
    }
}
