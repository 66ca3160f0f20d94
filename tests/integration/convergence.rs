//! Numerical settings move the answer only as much as they should.

use crate::common::{my20, rel, shipped, shipped_at};
use lapsim::solver::SolverOptions;
use lapsim::RunOptions;

fn lap_time(track: &lapsim::track::Track, tolerance_mps: f64) -> (f64, f64) {
    let opts = RunOptions {
        solver: SolverOptions {
            tolerance_mps,
            start: lapsim::solver::Start::Standing,
        },
        ..Default::default()
    };
    let s = lapsim::simulate(&my20(), track, &opts).unwrap().summary;
    (s.lap_time_s, s.mean_speed_mps)
}

#[test]
fn the_tolerance_moves_the_lap_time_less_than_it_allows() {
    for name in ["autocross", "skidpad", "slalom"] {
        let track = shipped(name);
        let (coarse, v_mean) = lap_time(&track, 0.1);
        let (fine, _) = lap_time(&track, 0.0001);
        // A speed error below 0.1 m/s everywhere changes the time by less than 0.1/v_mean.
        let allowed = 0.1 / v_mean;
        assert!(rel(coarse, fine) < allowed, "{name}: {coarse} vs {fine} s");
        // And the default is as good as the finest, for any practical purpose.
        let (default, _) = lap_time(&track, lapsim::solver::DEFAULT_TOLERANCE_MPS);
        assert!(rel(default, fine) < 1e-4, "{name}: {default} vs {fine} s");
    }
}

#[test]
fn halving_the_element_length_moves_the_lap_time_less_than_half_a_percent() {
    for name in ["autocross", "u_turn_variable", "slalom", "acceleration"] {
        let (t1, _) = lap_time(&shipped_at(name, 0.5), 1e-3);
        let (t2, _) = lap_time(&shipped_at(name, 0.25), 1e-3);
        assert!(
            rel(t1, t2) < 5e-3,
            "{name}: {t1} s at 0.5 m, {t2} s at 0.25 m"
        );
    }
}
