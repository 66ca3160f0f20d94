//! The thesis' validation cases with the shipped car (MODEL.md §6, thesis §3.3).

use crate::common::{my20, rel, shipped};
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
    let lap = run("acceleration");
    assert!(
        rel(lap.summary.lap_time_s, 3.76) < 0.01,
        "{}",
        lap.summary.lap_time_s
    );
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
