//! Physical invariants of every solved profile (MODEL.md §5): continuity, the friction
//! circle, the rpm cap, and the shapes the thesis checks by eye (§3.3.2).

use crate::common::{my20, random_track, shipped, Rng, SHIPPED_TRACKS};
use crate::envelope::Physics;
use lapsim::car::CarSpec;
use lapsim::lap::Lap;
use lapsim::solver::{Mode, SolverOptions, Start};
use lapsim::track::Track;
use lapsim::vehicle::{PointMass, VehicleModel};
use lapsim::RunOptions;

fn solve(track: &Track, start: Start) -> Lap {
    let opts = RunOptions {
        solver: SolverOptions {
            start,
            ..Default::default()
        },
        ..Default::default()
    };
    lapsim::simulate(&my20(), track, &opts).unwrap()
}

/// Every check that must hold on any lap of `spec`. The bounds come from the test's own
/// physics ([`Physics`], written out from the car file in envelope.rs), not from the
/// `PointMass` the solver used.
pub fn assert_physical_for(spec: &CarSpec, name: &str, track: &Track, lap: &Lap) {
    let car = Physics::new(spec);
    let cap = car.v_max;
    let tol = 1e-3;
    for w in lap.elements.windows(2) {
        assert_eq!(
            w[0].v_out_mps, w[1].v_in_mps,
            "{name}: continuity at element {}",
            w[1].element
        );
    }
    if track.closed {
        let (first, last) = (lap.elements[0], *lap.elements.last().unwrap());
        if first.v_in_mps > 0.0 {
            assert!(
                (first.v_in_mps - last.v_out_mps).abs() < tol,
                "{name}: periodic lap"
            );
        }
    }
    for r in &lap.elements {
        assert!(
            r.v_in_mps <= cap + 1e-9 && r.v_out_mps <= cap + 1e-9,
            "{name}: rpm cap at {}",
            r.element
        );
        // Tyre forces inside the friction circle: longitudinal m·a + drag, lateral m·v²/R.
        let lateral = car.m * r.a_lat_mps2;
        let used = r.force_n.hypot(lateral);
        let grip = car.grip(r.v_ave_mps);
        assert!(
            used <= grip * (1.0 + 1e-3) + 1.0,
            "{name}: element {} uses {used} N of {grip} N",
            r.element
        );
        // Never faster than the steady apex speed of the element's radius.
        let k = 1.0 / r.radius_m;
        let v_apex = car.limit(k);
        assert!(
            r.v_ave_mps <= v_apex + tol,
            "{name}: element {} at {} > apex {v_apex}",
            r.element,
            r.v_ave_mps
        );
        // Reported power never above the car's (issue 15 defect 5: it read 80.0005 kW),
        // up to the rounding of P·η / v · v / η.
        let p_max = spec.powertrain.max_power_kw;
        assert!(
            r.power_kw <= p_max * (1.0 + 1e-12),
            "{name}: power {} kW",
            r.power_kw
        );
        // The tyre force never exceeds what motor and grip give, nor what the brakes can.
        let slack = 1e-3 * grip + 1.0;
        let drive = car.drive(r.v_ave_mps, k);
        let brake = car.spare_grip(r.v_ave_mps, k);
        assert!(
            r.force_n <= drive + slack,
            "{name}: element {} drives {} N of {drive} N",
            r.element,
            r.force_n
        );
        assert!(
            -r.force_n <= brake + slack,
            "{name}: element {} brakes {} N of {brake} N",
            r.element,
            -r.force_n
        );
    }
}

fn assert_physical(name: &str, track: &Track, lap: &Lap) {
    assert_physical_for(&my20(), name, track, lap)
}

#[test]
fn every_shipped_track_gives_a_physical_profile() {
    for name in SHIPPED_TRACKS {
        let track = shipped(name);
        for start in [Start::Standing, Start::Flying] {
            assert_physical(name, &track, &solve(&track, start));
        }
    }
}

#[test]
fn other_cars_give_physical_profiles_too() {
    let mut weak = my20();
    weak.powertrain.max_power_kw = 5.0;
    weak.powertrain.torque_curve_nm = vec![[0.0, 120.0], [3000.0, 200.0], [5500.0, 60.0]];
    let mut heavy_lift = my20();
    (heavy_lift.mass_kg, heavy_lift.aero.cla_m2) = (600.0, -0.5);
    let mut grippy = my20();
    (grippy.tire.mu, grippy.aero.cla_m2) = (Some(2.0), 6.0);
    for (car_name, car) in [
        ("weak", weak),
        ("heavy lift", heavy_lift),
        ("grippy", grippy),
    ] {
        for name in SHIPPED_TRACKS {
            let track = shipped(name);
            for start in [Start::Standing, Start::Flying] {
                let opts = RunOptions {
                    solver: SolverOptions {
                        start,
                        ..Default::default()
                    },
                    ..Default::default()
                };
                let lap = lapsim::simulate(&car, &track, &opts).unwrap();
                assert_physical_for(
                    &car,
                    &format!("{car_name} on {name} {start:?}"),
                    &track,
                    &lap,
                );
            }
        }
    }
}

#[test]
fn random_tracks_give_physical_profiles() {
    let mut rng = Rng::new(7);
    for i in 0..30 {
        let track = random_track(&mut rng);
        assert_physical(
            &format!("random {i}"),
            &track,
            &solve(&track, Start::Standing),
        );
    }
}

#[test]
fn the_constant_radius_u_turn_holds_one_speed_through_the_turn() {
    let track = shipped("u_turn");
    let lap = solve(&track, Start::Standing);
    let turn: Vec<_> = lap
        .elements
        .iter()
        .filter(|r| (r.radius_m - 9.125).abs() < 1e-6)
        .collect();
    let v = PointMass::new(&my20()).apex_speed_mps(1.0 / 9.125, &lapsim::track::Road::FLAT);
    for r in &turn {
        assert!(
            (r.v_in_mps - v).abs() < 1e-3 && (r.v_out_mps - v).abs() < 1e-3,
            "element {}",
            r.element
        );
    }
    assert_eq!(
        lap.elements
            .iter()
            .filter(|r| r.mode == Mode::Start)
            .count(),
        1
    );
}

#[test]
fn braking_into_the_turn_is_steeper_than_accelerating_out() {
    let lap = solve(&shipped("u_turn"), Start::Standing);
    let apex = lap
        .elements
        .iter()
        .position(|r| r.mode == Mode::Start)
        .unwrap();
    let band = |r: &&lapsim::lap::ElementResult| (13.0..20.0).contains(&r.v_ave_mps);
    let braking: Vec<f64> = lap.elements[..apex]
        .iter()
        .filter(|r| matches!(r.mode, Mode::Backward | Mode::BackwardOnly))
        .filter(band)
        .map(|r| -r.a_long_mps2)
        .collect();
    let accelerating: Vec<f64> = lap.elements[apex..]
        .iter()
        .filter(|r| r.mode == Mode::Forward)
        .filter(band)
        .map(|r| r.a_long_mps2)
        .collect();
    assert!(!braking.is_empty() && !accelerating.is_empty());
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(braking.iter().all(|&a| a > 0.0) && accelerating.iter().all(|&a| a > 0.0));
    assert!(
        mean(&braking) > 1.2 * mean(&accelerating),
        "{} vs {}",
        mean(&braking),
        mean(&accelerating)
    );
    // Braking is done with every mode that brakes: backward or backward-only.
    assert!(lap.elements[..apex]
        .iter()
        .any(|r| matches!(r.mode, Mode::Backward | Mode::BackwardOnly)));
}

#[test]
fn the_variable_radius_turn_is_slowest_at_its_tightest_point() {
    let lap = solve(&shipped("u_turn_variable"), Start::Standing);
    let in_turn = lap.elements.iter().filter(|r| r.radius_m < 100.0);
    let slowest = in_turn
        .min_by(|a, b| a.v_ave_mps.total_cmp(&b.v_ave_mps))
        .unwrap();
    let tightest = lap
        .elements
        .iter()
        .min_by(|a, b| a.radius_m.total_cmp(&b.radius_m))
        .unwrap();
    assert!(
        (slowest.distance_m - tightest.distance_m).abs() <= 1.0,
        "{} vs {}",
        slowest.distance_m,
        tightest.distance_m
    );
}

#[test]
fn a_flying_lap_of_a_circuit_is_faster_than_a_standing_one() {
    let track = shipped("oval");
    let flying = solve(&track, Start::Flying).summary.lap_time_s;
    let standing = solve(&track, Start::Standing).summary.lap_time_s;
    assert!(flying < standing, "{flying} vs {standing}");
}

/// A figure eight (lobes of R 10 m, straights crossing at 70°), its start `before_m`
/// ahead of the first lobe, on the straight that leads into it.
fn figure_eight_from(before_m: f64) -> Track {
    use lapsim::track::generate::{Piece, TrackSpec, Turn};
    let half = 10.0 / 35f64.to_radians().tan();
    let lobe = |turn| Piece::Arc {
        radius_m: 10.0,
        angle_deg: 250.0,
        turn,
    };
    let straight = |length_m| Piece::Straight { length_m };
    let mut piece = Vec::new();
    if before_m > 0.0 {
        piece.push(straight(before_m));
    }
    piece.extend([
        lobe(Turn::Right),
        straight(2.0 * half),
        lobe(Turn::Left),
        straight(2.0 * half - before_m),
    ]);
    let spec = TrackSpec {
        name: "figure eight".into(),
        closed: true,
        piece,
        points_m: None,
    };
    spec.validate().unwrap();
    Track::from_points("figure eight", &spec.points(0.5).unwrap(), true).unwrap()
}

#[test]
fn a_standing_lap_of_a_circuit_crosses_the_line_no_faster_than_the_lap_can_go_on() {
    // A lap of a circuit goes on past the line, so from a standstill it is nowhere faster
    // than the flying lap (the fastest profile that can go on lapping) at the same place,
    // however near the line the first corner is. Capping the line by the first element
    // alone broke this when the start was 0.1 m before the corner: the lap crossed the
    // line at 26.9 m/s into an R 10 m lobe taken at 11.8 m/s, 0.21 s (1.9 %) faster than
    // the same lap started at the corner's entry.
    for before_m in [0.0, 0.1, 0.25, 0.5, 3.0] {
        let track = figure_eight_from(before_m);
        let standing = solve(&track, Start::Standing);
        let flying = solve(&track, Start::Flying);
        let name = format!("figure eight started {before_m} m before the lobe");
        assert_physical(&name, &track, &standing);
        for (s, f) in standing.elements.iter().zip(&flying.elements) {
            assert!(
                s.v_out_mps <= f.v_out_mps + 1e-3,
                "{name}: element {} leaves at {:.3} m/s, the flying lap at {:.3} m/s",
                s.element,
                s.v_out_mps,
                f.v_out_mps
            );
        }
    }
}

#[test]
fn a_lap_of_a_circuit_entered_too_fast_starts_no_faster_than_the_corner_before_the_line() {
    // A stint's lap begins where the last one ended, coming out of the circuit's last
    // element: an entry speed beyond what that element allows is cut to it (the car cannot
    // have been faster there), as on the element after the line. The bound is the test's
    // own steady-corner limit (envelope.rs), not the solver's.
    use lapsim::prepared::Prepared;
    use lapsim::vehicle::Vehicle;
    let spec = my20();
    let car = Physics::new(&spec);
    for track in [
        shipped("oval"),
        figure_eight_from(0.0),
        figure_eight_from(3.0),
    ] {
        let last = track.elements.last().unwrap().curvature_1pm;
        let first = track.elements[0].curvature_1pm;
        let bound = car.limit(last).min(car.limit(first));
        let opts = RunOptions::default();
        let prepared = Prepared::new(&track, opts);
        let lap = prepared
            .lap_with(
                &mut lapsim::solver::Workspace::new(),
                &Vehicle::new(&spec),
                Some(100.0),
                None,
            )
            .unwrap();
        let v0 = lap.elements[0].v_in_mps;
        assert!(
            v0 <= bound + 1e-3,
            "{}: entered at 100 m/s, starts at {v0:.3} m/s, limit {bound:.3} m/s",
            track.name
        );
        assert_physical(&track.name, &track, &lap);
    }
}
