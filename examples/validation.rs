//! The thesis' validation cases (§3.3) with the shipped car, beside the thesis' numbers and
//! the competition results it compared with:
//! `cargo run --release --example validation`.

use lapsim::input::{load_car, load_track, TrackOptions};
use lapsim::RunOptions;
use std::path::Path;

fn main() -> lapsim::Result<()> {
    let car = load_car(Path::new("cars/my20.toml"))?;
    let run = |track: &str| -> lapsim::Result<lapsim::lap::Lap> {
        let t = load_track(
            Path::new(&format!("tracks/{track}.toml")),
            &TrackOptions::default(),
        )?;
        lapsim::simulate(&car, &t, &RunOptions::default())
    };
    let accel = run("acceleration")?;
    println!("75 m acceleration, standing start");
    println!(
        "  lapsim {:.4} s   thesis 3.7483 s   MY18 at competition 4.121 s",
        accel.summary.lap_time_s
    );

    let top = run("top_speed")?;
    println!("1000 m straight, top speed");
    println!(
        "  lapsim {:.2} m/s   thesis 33.4 m/s   car's logged 33.5–35.8 m/s",
        top.summary.max_speed_mps
    );

    let skid = run("skidpad")?;
    let circle: Vec<f64> = skid
        .elements
        .iter()
        .filter(|r| (r.radius_m - 9.125).abs() < 1e-6)
        .map(|r| r.v_ave_mps)
        .collect();
    let v = circle.iter().sum::<f64>() / circle.len() as f64;
    println!("skidpad circle, R = 9.125 m");
    println!(
        "  lapsim {v:.3} m/s ({:.3} s a lap)   thesis 11.18 m/s   MY18 5.36 s → 10.70 m/s",
        2.0 * std::f64::consts::PI * 9.125 / v
    );

    let u = run("u_turn")?;
    let turn: Vec<f64> = u
        .elements
        .iter()
        .filter(|r| (r.radius_m - 9.125).abs() < 1e-6)
        .map(|r| r.v_ave_mps)
        .collect();
    let (lo, hi) = turn
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &x| (a.min(x), b.max(x)));
    println!("constant-radius U turn: one speed through the turn");
    println!(
        "  lapsim {lo:.4} – {hi:.4} m/s over {} elements",
        turn.len()
    );

    let uv = run("u_turn_variable")?;
    let slowest = uv
        .elements
        .iter()
        .filter(|r| r.radius_m < 100.0)
        .min_by(|a, b| a.v_ave_mps.total_cmp(&b.v_ave_mps));
    let tightest = uv
        .elements
        .iter()
        .min_by(|a, b| a.radius_m.total_cmp(&b.radius_m));
    if let (Some(s), Some(t)) = (slowest, tightest) {
        println!("variable-radius U turn: slowest where tightest");
        println!(
            "  slowest {:.2} m/s at {:.1} m, tightest R = {:.2} m at {:.1} m",
            s.v_ave_mps, s.distance_m, t.radius_m, t.distance_m
        );
    }
    Ok(())
}
