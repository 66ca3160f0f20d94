//! Property tests (proptest) of the solver invariants on random cars and random tracks:
//! the physical checks of [`crate::invariants`] on cars and tracks far from the shipped
//! ones, plus what only holds between laps — a standing start starts at rest, the lap
//! time is the sum of the elements' times, and more grip or less mass is never slower
//! (less mass: without drag, or with the aerodynamics scaled with it; see below).

use crate::invariants::assert_physical_for;
use lapsim::car::CarSpec;
use lapsim::lap::Lap;
use lapsim::solver::{SolverOptions, Start};
use lapsim::track::generate::{Piece, TrackSpec, Turn};
use lapsim::track::source::{build, Geometry, Processing, TrackSource};
use lapsim::track::Track;
use lapsim::RunOptions;
use nalgebra::Point2;
use proptest::prelude::*;
use std::f64::consts::TAU;

/// Cases per property: enough to meet odd cars and shapes, few enough that the suite
/// stays fast (each case solves one to three laps of a few hundred metres).
const CASES: u32 = 128;

/// A car with every value drawn from a physical range around a Formula SAE car: light
/// to heavy, little to much grip, lift to heavy downforce, 5 to 120 kW, a flat or a
/// falling torque curve.
fn car() -> impl Strategy<Value = CarSpec> {
    car_with_cla(-0.5..5.0)
}

/// [`car`] with the downforce coefficient in `cla_m2`.
fn car_with_cla(cla_m2: std::ops::Range<f64>) -> impl Strategy<Value = CarSpec> {
    (
        (150.0..600.0, 0.8..2.0, cla_m2, 0.5..2.5f64),
        (5.0..120.0, 3000.0..20000.0, 2.0..8.0, 0.2..0.3f64),
        (50.0..300.0, 0.2..1.0, 0.8..1.0f64, any::<bool>()),
    )
        .prop_map(
            |(
                (mass_kg, mu, cla_m2, cda_m2),
                (power_kw, max_rpm, gear_ratio, radius_m),
                (torque_nm, falloff, efficiency, falling),
            )| {
                let mut car = crate::common::my20();
                car.name = "random".into();
                car.mass_kg = mass_kg;
                car.tire.mu = Some(mu);
                car.tire.radius_m = radius_m;
                car.aero.cla_m2 = cla_m2;
                car.aero.cda_m2 = cda_m2;
                car.powertrain.max_power_kw = power_kw;
                car.powertrain.max_rpm = max_rpm;
                car.powertrain.gear_ratio = Some(gear_ratio);
                car.powertrain.efficiency = efficiency;
                car.powertrain.torque_curve_nm = if falling {
                    vec![
                        [0.0, torque_nm],
                        [0.5 * max_rpm, torque_nm],
                        [max_rpm, falloff * torque_nm],
                    ]
                } else {
                    vec![[0.0, torque_nm], [max_rpm, torque_nm]]
                };
                car.validate().expect("the ranges make valid cars");
                car
            },
        )
}

/// One generated piece: a straight, an arc or a half-sine turn.
fn piece() -> impl Strategy<Value = Piece> {
    let turn = prop_oneof![Just(Turn::Left), Just(Turn::Right)];
    prop_oneof![
        (3.0..60.0f64).prop_map(|length_m| Piece::Straight { length_m }),
        (4.5..40.0f64, 10.0..180.0f64, turn.clone()).prop_map(|(radius_m, angle_deg, turn)| {
            Piece::Arc {
                radius_m,
                angle_deg,
                turn,
            }
        }),
        // Tightest radius 2·length/(π·angle): at least about 4.5 m.
        (5.0..30.0f64, 10.0..120.0f64, turn).prop_map(|(a, angle_deg, turn)| Piece::Sine {
            length_m: a + 7.1 * angle_deg.to_radians(),
            angle_deg,
            turn,
        }),
    ]
}

/// An open track of 3–10 random pieces.
fn pieces_track() -> impl Strategy<Value = Track> {
    prop::collection::vec(piece(), 3..10).prop_map(|piece| {
        let spec = TrackSpec {
            name: "random pieces".into(),
            closed: false,
            piece,
            points_m: None,
        };
        spec.validate().expect("the ranges make valid pieces");
        Track::from_points(&spec.name, &spec.points(0.5).unwrap(), false).unwrap()
    })
}

/// A smooth random circuit through the build path a surveyed line takes: a radius
/// r(θ) = R (1 + Σ a_k cos(kθ + φ_k)) around a centre, sampled at 5–20 m, resampled
/// to 0.5 m elements (with some smoothing, sometimes).
fn loop_track() -> impl Strategy<Value = Track> {
    (
        40.0..150.0f64,
        prop::collection::vec((0.0..0.08f64, 0.0..TAU), 1..4),
        5.0..20.0f64,
        prop_oneof![Just(0.0), 0.5..3.0f64],
    )
        .prop_map(|(r_m, harmonics, spacing_m, smoothing_m)| {
            let n = ((TAU * r_m / spacing_m).ceil() as usize).max(12);
            let points = (0..n)
                .map(|i| {
                    let th = TAU * i as f64 / n as f64;
                    let wobble: f64 = harmonics
                        .iter()
                        .enumerate()
                        .map(|(k, &(a, phase))| a * ((k + 2) as f64 * th + phase).cos())
                        .sum();
                    let r = r_m * (1.0 + wobble);
                    Point2::new(r * th.cos(), r * th.sin())
                })
                .collect();
            let source = TrackSource {
                name: "random loop".into(),
                geometry: Geometry::Points(points),
                closed: Some(true),
                log: None,
                notes: Vec::new(),
                position_noise_m: None,
                surface: None,
            };
            let processing = Processing {
                element_length_m: 0.5,
                smoothing: lapsim::track::source::Smoothing::Gaussian {
                    sigma_m: smoothing_m,
                },
                closed: None,
            };
            build(source, &processing)
                .expect("a smooth loop builds")
                .track
        })
}

/// Either kind of random track.
fn track() -> impl Strategy<Value = Track> {
    prop_oneof![pieces_track(), loop_track()]
}

fn solve(car: &CarSpec, track: &Track, start: Start, tolerance_mps: f64) -> Lap {
    let opts = RunOptions {
        solver: SolverOptions {
            start,
            tolerance_mps,
        },
        ..Default::default()
    };
    lapsim::simulate(car, track, &opts)
        .unwrap_or_else(|e| panic!("a valid car on a valid track: {e}\n{car:?}"))
}

/// Start modes to try: standing always; flying too on a circuit (periodic) and on an
/// open course (the car crosses the line at the best speed it can hold there).
const STARTS: [Start; 2] = [Start::Standing, Start::Flying];

/// Tight enough that comparing two laps measures the car, not the step remainder.
const FINE_MPS: f64 = 1e-6;

/// Lap time of the same track with a modified car must not rise by more than this.
const MONOTONE_REL: f64 = 1e-6;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(CASES))]

    /// Finite, non-negative speeds; continuity at every node (segment joins included);
    /// the friction circle, the motor's power and force, the brakes, the rpm cap and the
    /// apex speed never exceeded; a periodic flying lap on a circuit. Solved finely: the
    /// checks' slack (0.1 % of grip + 1 N) is narrower than what the default 1 mm/s step
    /// remainder means in force for a heavy car near its top speed (m·v·Δv/d, ~15 N).
    #[test]
    fn random_cars_on_random_tracks_give_physical_profiles(car in car(), track in track()) {
        for start in STARTS {
            let lap = solve(&car, &track, start, FINE_MPS);
            for r in &lap.elements {
                for v in [r.v_in_mps, r.v_ave_mps, r.v_out_mps] {
                    prop_assert!(v.is_finite() && v >= 0.0, "element {}: {v} m/s", r.element);
                }
            }
            assert_physical_for(&car, &format!("{start:?}"), &track, &lap);
        }
    }

    /// A standing start is at rest at the line, and every element's time is the time of
    /// constant acceleration `a_long` from its entry speed over its length: the reported
    /// time step dt, acceleration and speeds satisfy L = v_in·dt + ½·a·dt² and
    /// v_out = v_in + a·dt (kinematics, not the sum `length / v_ave` the code forms). The
    /// lap time is the last element's clock.
    #[test]
    fn a_standing_start_is_at_rest_and_the_lap_time_is_the_sum_of_element_times(
        car in car(),
        track in track(),
    ) {
        for start in STARTS {
            let lap = solve(&car, &track, start, lapsim::solver::DEFAULT_TOLERANCE_MPS);
            if start == Start::Standing {
                prop_assert_eq!(lap.elements[0].v_in_mps, 0.0);
            }
            let mut clock_s = 0.0;
            for (r, e) in lap.elements.iter().zip(&track.elements) {
                let dt = r.time_s - clock_s;
                clock_s = r.time_s;
                prop_assert!(dt > 0.0, "element {}: dt {dt} s", r.element);
                let (v0, a) = (r.v_in_mps, r.a_long_mps2);
                let covered = v0 * dt + 0.5 * a * dt * dt;
                prop_assert!(
                    (covered - e.length_m).abs() <= 1e-9 * e.length_m,
                    "element {}: {covered} m covered in {dt} s, length {} m", r.element, e.length_m
                );
                let v1 = v0 + a * dt;
                prop_assert!(
                    (v1 - r.v_out_mps).abs() <= 1e-9 * r.v_out_mps.max(1.0),
                    "element {}: v_in + a·dt = {v1}, v_out {}", r.element, r.v_out_mps
                );
            }
            let t = lap.summary.lap_time_s;
            prop_assert!(t.is_finite() && t > 0.0);
            prop_assert_eq!(t, clock_s);
        }
    }

    /// More grip (μ up by 1–30 %) is never slower.
    #[test]
    fn more_grip_is_never_slower(car in car(), track in track(), more in 1.01..1.3f64) {
        let mut grippier = car.clone();
        grippier.tire.mu = grippier.tire.mu.map(|m| m * more);
        assert_never_slower(&car, &grippier, &track, &format!("μ × {more}"))?;
    }

    /// Less mass (down by 1–30 %) is never slower for a car without drag, with
    /// downforce or none. (With drag it can be: holding a corner takes a tyre force equal
    /// to the drag, which is a larger share of a lighter car's grip, so its steady
    /// cornering speed is lower. On a near-circle of R = 40 m a 150 kg car with CdA 0.5
    /// and no downforce laps in 14.216 s, at 105 kg in 14.238 s. With lift, a lighter car
    /// loses a larger share of its weight to it.)
    #[test]
    fn less_mass_is_never_slower_without_drag(
        car in car_with_cla(0.0..5.0),
        track in track(),
        less in 0.7..0.99f64,
    ) {
        let mut car = car;
        car.aero.cda_m2 = 0.0;
        let mut lighter = car.clone();
        lighter.mass_kg *= less;
        assert_never_slower(&car, &lighter, &track, &format!("mass × {less}"))?;
    }

    /// Less mass with the same aerodynamics per kilogram (CdA and ClA scaled with it:
    /// the same drag, downforce or lift per unit mass, and the motor's force over less
    /// mass) is never slower, drag and lift included.
    #[test]
    fn less_mass_with_the_same_aero_per_kilogram_is_never_slower(
        car in car(),
        track in track(),
        less in 0.7..0.99f64,
    ) {
        let mut lighter = car.clone();
        lighter.mass_kg *= less;
        lighter.aero.cda_m2 *= less;
        lighter.aero.cla_m2 *= less;
        assert_never_slower(&car, &lighter, &track, &format!("mass and aero × {less}"))?;
    }
}

/// `better` laps `track` no slower than `base`, from either start, within
/// [`MONOTONE_REL`].
fn assert_never_slower(
    base: &CarSpec,
    better: &CarSpec,
    track: &Track,
    what: &str,
) -> Result<(), TestCaseError> {
    for start in STARTS {
        let t0 = solve(base, track, start, FINE_MPS).summary.lap_time_s;
        let t1 = solve(better, track, start, FINE_MPS).summary.lap_time_s;
        prop_assert!(
            t1 <= t0 * (1.0 + MONOTONE_REL),
            "{start:?}: {what}: {t1} s vs {t0} s"
        );
    }
    Ok(())
}
