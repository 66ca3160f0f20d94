//! The thesis' validation cases with the shipped car (MODEL.md §6, thesis §3.3).

use crate::common::{my20, rel, shipped};
use crate::envelope::Physics;
use lapsim::lap::Lap;
use lapsim::RunOptions;

fn run(track: &str) -> Lap {
    lapsim::simulate(&my20(), &shipped(track), &RunOptions::default()).unwrap()
}

#[test]
fn skidpad_steady_speed_is_11_185_mps() {
    let lap = run("skidpad");
    let circle: Vec<_> = lap
        .elements
        .iter()
        .filter(|r| (r.radius_m - 9.125).abs() < 1e-6)
        .collect();
    assert!(circle.len() > 100);
    for r in circle {
        assert!(
            rel(r.v_ave_mps, 11.185) < 0.002,
            "element {}: {} m/s",
            r.element,
            r.v_ave_mps
        );
    }
}

#[test]
fn top_speed_on_1000_m_is_33_48_mps() {
    let lap = run("top_speed");
    assert!(
        rel(lap.summary.max_speed_mps, 33.48) < 0.003,
        "{}",
        lap.summary.max_speed_mps
    );
    // Reached well before the end and held (the rpm limit, not drag).
    let last = lap.elements.last().unwrap();
    assert!(rel(last.v_out_mps, 33.48) < 0.003);
}

#[test]
fn acceleration_75_m_takes_3_76_s() {
    let t = run("acceleration").summary.lap_time_s;
    // The thesis' 3.76 s, to the rounding it is quoted with.
    assert!((t - 3.76).abs() <= 0.005, "{t}");
    // And the standing 75 m of the test's own physics (envelope.rs), integrated in time
    // by RK4 at 10 µs: apart by the solver's half-metre steps and 1e-3 m/s tolerance only.
    let car = Physics::new(&my20());
    let accel = |v: f64| {
        if v >= car.v_max {
            0.0
        } else {
            (car.drive(v, 0.0) - car.kd * v * v) / car.m
        }
    };
    let (dt, mut time, mut x, mut v) = (1e-5, 0.0f64, 0.0f64, 0.0f64);
    while x < 75.0 {
        let (k1v, k1x) = (accel(v), v);
        let (k2v, k2x) = (accel(v + 0.5 * dt * k1v), v + 0.5 * dt * k1v);
        let (k3v, k3x) = (accel(v + 0.5 * dt * k2v), v + 0.5 * dt * k2v);
        let (k4v, k4x) = (accel(v + dt * k3v), v + dt * k3v);
        let x_next = x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        if x_next >= 75.0 {
            time += dt * (75.0 - x) / (x_next - x);
            break;
        }
        v = (v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)).min(car.v_max);
        (x, time) = (x_next, time + dt);
    }
    // Achieved: 1.6e-5.
    assert!(rel(t, time) < 1e-4, "{t} s, RK4 {time} s");
}

#[test]
fn the_circle_takes_its_length_over_the_steady_speed() {
    // 2π · 9.125 m at 11.185 m/s is 5.126 s (the thesis' MY18 did the circle in 5.36 s).
    let lap = run("skidpad");
    let track = shipped("skidpad");
    let circle_s: f64 = lap
        .elements
        .iter()
        .filter(|r| (r.radius_m - 9.125).abs() < 1e-6)
        .map(|r| track.elements[r.element].length_m / r.v_ave_mps)
        .sum();
    let circle_m: f64 = track
        .elements
        .iter()
        .filter(|e| (e.radius_m() - 9.125).abs() < 1e-6)
        .map(|e| e.length_m)
        .sum();
    // All but the two or three elements that straddle the circle's ends.
    assert!(
        rel(circle_m, 2.0 * std::f64::consts::PI * 9.125) < 0.03,
        "{circle_m}"
    );
    assert!(rel(circle_s, circle_m / 11.185) < 0.002, "{circle_s} s");
}
