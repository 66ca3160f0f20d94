//! Numerical settings move the answer only as much as they should.

use crate::common::{my20, rel, repo, shipped, Rng, SHIPPED_TRACKS};
use lapsim::solver::{SolverOptions, Start};
use lapsim::track::generate::{Piece, TrackSpec, Turn};
use lapsim::track::{Element, Track};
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

/// The exact lap of a generated track, computed apart from lapsim's element builder:
/// the test envelope (tests/integration/envelope.rs) on elements of at most 2 cm cut at
/// the pieces' joins, each carrying the curvature its piece has there, written out here
/// from the pieces' definitions (an arc's 1/R; a sine turn's κ_max sin(πs/L) averaged
/// over the element in closed form).
fn exact_lap_s(spec: &TrackSpec, car: &lapsim::car::CarSpec, start: Start) -> f64 {
    const FINE_M: f64 = 0.02;
    let mut elements = Vec::new();
    let mut end_m = 0.0;
    for piece in &spec.piece {
        let (length_m, kappa_mean): (f64, Box<dyn Fn(f64, f64) -> f64>) = match *piece {
            Piece::Straight { length_m } => (length_m, Box::new(|_, _| 0.0)),
            Piece::Arc {
                radius_m,
                angle_deg,
                turn,
            } => {
                let sign = if turn == Turn::Left { 1.0 } else { -1.0 };
                (
                    radius_m * angle_deg.to_radians(),
                    Box::new(move |_, _| sign / radius_m),
                )
            }
            Piece::Sine {
                length_m,
                angle_deg,
                turn,
            } => {
                let sign = if turn == Turn::Left { 1.0 } else { -1.0 };
                let k_max = std::f64::consts::PI * angle_deg.to_radians() / (2.0 * length_m);
                let w = std::f64::consts::PI / length_m;
                (
                    length_m,
                    Box::new(move |a: f64, b: f64| {
                        sign * k_max * ((w * a).cos() - (w * b).cos()) / (w * (b - a))
                    }),
                )
            }
        };
        let n = (length_m / FINE_M).ceil() as usize;
        for k in 0..n {
            let (a, b) = (
                k as f64 * length_m / n as f64,
                (k + 1) as f64 * length_m / n as f64,
            );
            end_m += b - a;
            elements.push(Element {
                length_m: b - a,
                curvature_1pm: kappa_mean(a, b),
                end_distance_m: end_m,
                end: nalgebra::Point2::origin(),
                road: lapsim::track::Road::FLAT,
            });
        }
    }
    let track = Track {
        name: spec.name.clone(),
        closed: spec.closed,
        start: nalgebra::Point2::origin(),
        elements,
    };
    crate::envelope::lap_time(&crate::envelope::envelope_nodes(car, &track, start), &track)
}

/// The default lap (0.5 m elements, default tolerance) and its estimated error.
fn default_lap(track: &Track, start: Start) -> (f64, f64) {
    let opts = RunOptions {
        solver: SolverOptions {
            start,
            ..Default::default()
        },
        ..Default::default()
    };
    let lap = lapsim::simulate(&my20(), track, &opts).unwrap();
    let vehicle = lapsim::vehicle::PointMass::new(&my20());
    let error_s = lapsim::lap_time_error_s(&vehicle, track, &opts, &lap).unwrap();
    (lap.summary.lap_time_s, error_s)
}

/// Within 0.05 % of the exact lap (MODEL.md §3), and the estimated error brackets the
/// true one.
fn assert_converged(label: &str, spec: &TrackSpec, track: &Track) {
    assert_near_exact(label, spec, track, true);
}

/// Within 0.05 % of the exact lap; and when `bracketed` (the elements hold the exact
/// geometry, so all the error is discretisation) the estimated error covers the true one.
fn assert_near_exact(label: &str, spec: &TrackSpec, track: &Track, bracketed: bool) {
    let start = if spec.closed {
        Start::Flying
    } else {
        Start::Standing
    };
    let exact = exact_lap_s(spec, &my20(), start);
    let (t, error_s) = default_lap(track, start);
    assert!(
        rel(t, exact) < 5e-4,
        "{label}: {t} s at 0.5 m, exact {exact} s ({:+.3} %)",
        100.0 * (t / exact - 1.0)
    );
    assert!(
        !bracketed || (t - exact).abs() <= error_s,
        "{label}: estimated error {error_s} s, true {} s",
        t - exact
    );
}

fn spec_of(name: &str) -> TrackSpec {
    let text = std::fs::read_to_string(repo(&format!("tracks/{name}.toml"))).unwrap();
    toml::from_str(&text).unwrap()
}

#[test]
fn every_shipped_generated_track_is_within_0_05_percent_of_its_exact_lap() {
    for name in SHIPPED_TRACKS.iter().copied().chain(["fsae_endurance"]) {
        assert_converged(name, &spec_of(name), &shipped(name));
    }
}

fn random_turn(rng: &mut Rng) -> Turn {
    if rng.below(2) == 0 {
        Turn::Left
    } else {
        Turn::Right
    }
}

/// Random pieces with lengths at any millimetre, so that the joins fall anywhere on a
/// 0.5 m grid; `sine` adds variable-radius turns.
fn random_spec(rng: &mut Rng, name: String, sine: bool) -> TrackSpec {
    let pieces = (0..6 + rng.below(8))
        .map(|_| match rng.below(4) {
            0 => Piece::Straight {
                length_m: rng.range(2.0, 60.0),
            },
            1 if sine => Piece::Sine {
                length_m: rng.range(8.0, 40.0),
                angle_deg: rng.range(20.0, 150.0),
                turn: random_turn(rng),
            },
            1 => Piece::Straight {
                length_m: rng.range(2.0, 60.0),
            },
            _ => Piece::Arc {
                radius_m: rng.range(4.5, 25.0),
                angle_deg: rng.range(10.0, 180.0),
                turn: random_turn(rng),
            },
        })
        .collect();
    let spec = TrackSpec {
        name,
        closed: false,
        piece: pieces,
        points_m: None,
    };
    spec.validate().unwrap();
    spec
}

#[test]
fn random_piece_tracks_with_joins_anywhere_are_within_0_05_percent_of_their_exact_lap() {
    let mut rng = Rng::new(14);
    for i in 0..16 {
        let spec = random_spec(&mut rng, format!("random {i}"), true);
        assert_converged(&spec.name, &spec, &spec.track(0.5).unwrap());
    }
}

#[test]
fn piece_tracks_given_as_points_put_their_joins_back_and_are_within_0_05_percent() {
    // The pieces' line as points every 0.5 m, as a surveyed line or `points_m` gives it:
    // no joins known, each spread by the tangent rule over the elements around it and put
    // back where the turning says; the same line as an x/y table through the importer.
    let dir = crate::common::temp_dir("convergence_points");
    let mut rng = Rng::new(16);
    for i in 0..8 {
        let spec = random_spec(&mut rng, format!("points {i}"), false);
        let points = spec.points(0.5).unwrap();
        // Where a join lies between points is geometry the element length does not
        // change: not bracketed by the discretisation error.
        let track = Track::from_points(&spec.name, &points, false).unwrap();
        assert_near_exact(&spec.name, &spec, &track, false);
        let csv: String = std::iter::once("x_m,y_m\n".to_string())
            .chain(points.iter().map(|p| format!("{},{}\n", p.x, p.y)))
            .collect();
        let path = dir.join(format!("points_{i}.csv"));
        std::fs::write(&path, csv).unwrap();
        let o = lapsim::input::TrackOptions {
            smoothing_m: Some(0.0),
            closed: Some(false),
            ..Default::default()
        };
        let imported = lapsim::input::load_track(&path, &o).unwrap();
        assert_near_exact(
            &format!("{} (x/y table)", spec.name),
            &spec,
            &imported,
            false,
        );
    }
}

#[test]
fn segment_tables_are_cut_at_their_joins_and_within_0_05_percent_of_their_exact_lap() {
    // The same pieces written as an OptimumLap-style segment table and imported: its
    // joins are breaks in the curvature profile, and elements are cut there.
    let dir = crate::common::temp_dir("convergence_segments");
    let mut rng = Rng::new(15);
    for i in 0..8 {
        let spec = random_spec(&mut rng, format!("segments {i}"), false);
        let mut csv = String::from("type,length_m,radius_m\n");
        for piece in &spec.piece {
            csv += &match *piece {
                Piece::Straight { length_m } => format!("straight,{length_m},\n"),
                Piece::Arc {
                    radius_m,
                    angle_deg,
                    turn,
                } => format!(
                    "{},{},{radius_m}\n",
                    if turn == Turn::Left { "left" } else { "right" },
                    radius_m * angle_deg.to_radians()
                ),
                Piece::Sine { .. } => unreachable!("no sine turns in a segment table"),
            };
        }
        let path = dir.join(format!("segments_{i}.csv"));
        std::fs::write(&path, csv).unwrap();
        let track = lapsim::input::load_track(&path, &Default::default()).unwrap();
        assert!(!track.closed);
        assert_converged(&spec.name, &spec, &track);
    }
}

#[test]
fn lines_of_continuous_curvature_converge_without_joins_and_within_their_estimate() {
    // Sources with no joins to cut at: the sine turn's line given as points (elements take
    // the turning between their points' tangents), and a smooth curvature profile
    // (elements take its mean). Each at 0.5 m is within 0.05 % of itself at 0.05 m, and
    // its estimated error covers the difference.
    let spec = spec_of("u_turn_variable");
    let points = |h: f64| Track::from_points("sine", &spec.points(h).unwrap(), false).unwrap();
    let s: Vec<f64> = (0..=400).map(|i| i as f64).collect();
    let k: Vec<f64> = s
        .iter()
        .map(|&x| 0.12 * (x / 23.0).sin() * (x / 61.0).cos())
        .collect();
    let profile = |h: f64| Track::from_curvature("profile", &s, &k, 400.0, false, h).unwrap();
    let cases: [(&str, &dyn Fn(f64) -> Track); 2] =
        [("sine points", &points), ("profile", &profile)];
    for (label, at) in cases {
        let (t, error_s) = default_lap(&at(0.5), Start::Standing);
        let (fine, _) = default_lap(&at(0.05), Start::Standing);
        assert!(
            rel(t, fine) < 5e-4,
            "{label}: {t} s at 0.5 m, {fine} s at 0.05 m"
        );
        assert!(
            (t - fine).abs() <= error_s,
            "{label}: {t} s at 0.5 m, {fine} s at 0.05 m, estimated error {error_s} s"
        );
    }
}
