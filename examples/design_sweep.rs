//! The thesis' §3.5.2 sweeps: lap time and energy on the autocross against mass, aero
//! (CdA and ClA scaled together) and motor power, the curves a team reads "what is a
//! kilogram worth" from. `cargo run --release --example design_sweep`.

use lapsim::car::Override;
use lapsim::input::{load_car, load_track, TrackOptions};
use lapsim::prepared::{CaseResult, Prepared};
use lapsim::solver::Workspace;
use lapsim::RunOptions;
use std::path::Path;

fn set(key: &str, value: f64) -> Override {
    Override::number(key, value).expect("a car parameter")
}

fn main() -> lapsim::Result<()> {
    let car = load_car(Path::new("cars/my20.toml"))?;
    let track = load_track(Path::new("tracks/autocross.toml"), &TrackOptions::default())?;
    let course = Prepared::new(&track, RunOptions::default());
    let mut ws = Workspace::new();
    let mut run = |case: &[Override]| -> lapsim::Result<CaseResult> {
        course.case(&mut ws, &car.with(case)?)
    };

    println!("mass [kg]   lap [s]   energy [kWh]");
    for m in (230..=330).step_by(20) {
        let s = run(&[set("mass_kg", m as f64)])?;
        println!("{m:>9} {:>9.3} {:>14.4}", s.lap_time_s, s.energy_kwh);
    }
    println!("\naero scale (CdA and ClA)   lap [s]   energy [kWh]");
    for k in [0.0, 0.5, 1.0, 1.5, 2.0] {
        let case = [
            set("aero.cda_m2", k * car.aero.cda_m2),
            set("aero.cla_m2", k * car.aero.cla_m2),
        ];
        let s = run(&case)?;
        println!("{k:>26.1} {:>9.3} {:>14.4}", s.lap_time_s, s.energy_kwh);
    }
    println!("\npower [kW]   lap [s]   energy [kWh]");
    for p in (40..=100).step_by(10) {
        let s = run(&[set("powertrain.max_power_kw", p as f64)])?;
        println!("{p:>10} {:>9.3} {:>14.4}", s.lap_time_s, s.energy_kwh);
    }
    Ok(())
}
