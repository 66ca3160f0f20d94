//! A vehicle model written outside the crate: the solver only sees the
//! `VehicleModel` trait. This one is a "grip factor" wrapper, the hand-tuned knob teams
//! use to bring a simulation down to what their driver does, around the point-mass model.
//!
//! `cargo run --release --example custom_vehicle`

use lapsim::input::{load_car, load_track, TrackOptions};
use lapsim::track::Road;
use lapsim::vehicle::{Limit, PointMass, VehicleModel};
use lapsim::RunOptions;
use std::path::Path;

/// The point-mass car with its tyre grip scaled by `factor`.
struct GripScaled {
    inner: PointMass,
    factor: f64,
    /// The same car with scaled μ, to borrow its closed-form apex speed.
    scaled: PointMass,
}

impl VehicleModel for GripScaled {
    fn mass_kg(&self) -> f64 {
        self.inner.mass_kg()
    }
    fn drag_n(&self, v: f64) -> f64 {
        self.inner.drag_n(v)
    }
    fn grip_n(&self, v: f64) -> f64 {
        self.factor * self.inner.grip_n(v)
    }
    fn accel_force_n(&self, v: f64, k: f64, road: &Road) -> f64 {
        self.scaled.accel_force_n(v, k, road)
    }
    fn brake_force_n(&self, v: f64, k: f64, road: &Road) -> f64 {
        self.scaled.brake_force_n(v, k, road)
    }
    fn apex_speed_mps(&self, k: f64, road: &Road) -> f64 {
        self.scaled.apex_speed_mps(k, road)
    }
    fn grade_force_n(&self, road: &Road) -> f64 {
        self.inner.grade_force_n(road)
    }
    fn speed_cap_mps(&self) -> f64 {
        self.inner.speed_cap_mps()
    }
    fn motor_power_w(&self, v: f64, f: f64) -> f64 {
        self.inner.motor_power_w(v, f)
    }
    fn lateral_limit_mps2(&self, v: f64) -> f64 {
        self.scaled.lateral_limit_mps2(v)
    }
    fn drive_limit(&self, v: f64, k: f64, road: &Road) -> Limit {
        self.scaled.drive_limit(v, k, road)
    }
    fn gear_and_rpm(&self, v: f64) -> (usize, f64) {
        self.inner.gear_and_rpm(v)
    }
    fn axle_loads_n(&self, v: f64, a_x: f64, a_y: f64, road: &Road) -> (f64, f64) {
        self.inner.axle_loads_n(v, a_x, a_y, road)
    }
}

fn main() -> lapsim::Result<()> {
    let car = load_car(Path::new("cars/my20.toml"))?;
    let track = load_track(Path::new("tracks/autocross.toml"), &TrackOptions::default())?;
    println!("grip factor   lap time");
    for factor in [1.0, 0.95, 0.9, 0.85] {
        let mut scaled_car = car.clone();
        scaled_car.tire.mu = scaled_car.tire.mu.map(|mu| mu * factor);
        let model = GripScaled {
            inner: PointMass::new(&car),
            factor,
            scaled: PointMass::new(&scaled_car),
        };
        let lap = lapsim::simulate_with(&model, &track, &RunOptions::default())?;
        println!("{factor:>11.2}   {:.3} s", lap.summary.lap_time_s);
    }
    Ok(())
}
