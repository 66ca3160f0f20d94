//! The road physics (issue 17) where its terms combine: a bank with vertical curvature, and
//! the axle model on a descent. Both were wrong in the first version of the road physics
//! (a banked dip 3.1 % slow; a downhill apex that ignored the braking it needs), found by
//! these independent derivations.

use crate::common::{my20, RoadMix};
use crate::road_physics::axle_against_single_mass;
use lapsim::solver::{SolverOptions, Start};
use lapsim::track::{Road, Track};
use lapsim::RunOptions;
use nalgebra::Point2;

/// Where banking and vertical curvature meet. The path's acceleration at a_x = 0 is
/// v² (k h + κ_v u) (h horizontal to the left, u the upward normal of the tangent in the
/// vertical plane, κ_v = dθ/ds); the banked road's normal n = sin φ h + cos φ u and lateral
/// l = cos φ h − sin φ u give
///     N   = m g cos θ cos φ + m v² (k sin φ + κ_v cos φ) + k_L v²
///     F_y = m v² (k cos φ − κ_v sin φ) − m g cos θ sin φ.
/// (The first version had κ_v where this has κ_v cos φ, and no −κ_v sin φ in F_y.)
#[test]
fn the_envelope_agrees_where_banking_and_vertical_curvature_meet() {
    crate::envelope::assert_agree_in_three_dimensions(RoadMix::All);
}

/// A left turn banked into by φ = 10° in a dip (κ_v = +1/100 m), R = 20 m, no aero, no
/// drag: |F_y| = μ N with the forces above gives
///     v² = g (sin φ + μ cos φ) / (k cos φ − κ_v sin φ − μ (k sin φ + κ_v cos φ))
/// = 24.67 m/s (without the κ_v terms of φ it would be 23.90 m/s).
#[test]
fn a_banked_dip_is_driven_at_the_speed_its_geometry_gives() {
    let mut car = my20();
    (car.aero.cda_m2, car.aero.cla_m2) = (0.0, 0.0);
    let (mu, g) = (car.tire.mu.unwrap(), car.gravity_mps2);
    let (r, phi, kv) = (20.0, 10f64.to_radians(), 0.01);
    let n = (2.0 * std::f64::consts::PI * r / 0.5).round() as usize;
    let points: Vec<Point2<f64>> = (0..n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            Point2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    let mut track = Track::from_points("banked dip", &points, true).unwrap();
    for e in &mut track.elements {
        e.road = Road::new(0.0, phi, kv, 1.0);
    }
    let k = track.elements[0].curvature_1pm;
    let (s, c) = phi.sin_cos();
    let exact = (g * (s + mu * c) / (k * c - kv * s - mu * (k * s + kv * c))).sqrt();
    let opts = RunOptions {
        solver: SolverOptions {
            start: Start::Flying,
            tolerance_mps: 1e-9,
        },
        ..Default::default()
    };
    let lap = lapsim::simulate(&car, &track, &opts).unwrap();
    let v = lap.elements[0].v_ave_mps;
    assert!(
        crate::common::rel(v, exact) < 1e-6,
        "{v} m/s vs {exact} m/s"
    );
}

/// The axle model's apex on a road that is not flat (`road_apex_mps`, `holds_on`): on a
/// downhill where gravity's pull outgrows drag, holding a_x = 0 needs the tyres to brake,
/// which takes grip the lateral force then cannot have. The single mass counts it
/// ((E u + F)² in its apex); so must the axle model (the first version asked the driven
/// axle for drive only, and let the car hold a speed it cannot).
#[test]
fn the_axle_model_holds_a_downhill_apex_as_the_single_mass_does() {
    let (node, lap) = axle_against_single_mass(false);
    assert!(node.0 < 1e-6, "{}", node.1);
    assert!(lap.0 < 1e-6, "{}", lap.1);
}

/// The same on a closed form: a no-aero axle car (neutral keys) descending a helix of
/// R = 20 m at 8 % must brake m g sin θ while turning, so
/// v² = g √(μ² cos² θ − sin² θ) / k, as it is climbing (road_physics.rs checks the climb).
#[test]
fn the_axle_model_descends_a_helix_at_the_closed_form_speed() {
    let mut neutral = crate::axle_envelope::car("tests/data/axle_my20_neutral.toml");
    (neutral.aero.cda_m2, neutral.aero.cla_m2) = (0.0, 0.0);
    let axle = lapsim::vehicle::AxleModel::new(&neutral);
    let (mu, g) = (neutral.tire.mu.unwrap(), neutral.gravity_mps2);
    let theta = -0.08f64.atan();
    let r = 20.0;
    let n = (2.0 * std::f64::consts::PI * r / 0.5).round() as usize;
    let points: Vec<Point2<f64>> = (0..n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            Point2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    let mut track = Track::from_points("helix", &points, true).unwrap();
    for e in &mut track.elements {
        e.road = Road::new(theta, 0.0, 0.0, 1.0);
    }
    let k = track.elements[0].curvature_1pm;
    let (s, c) = theta.sin_cos();
    let exact = (g * (mu * mu * c * c - s * s).sqrt() / k).sqrt();
    let opts = RunOptions {
        solver: SolverOptions {
            start: Start::Flying,
            tolerance_mps: 1e-9,
        },
        ..Default::default()
    };
    let lap = lapsim::simulate_with(&axle, &track, &opts).unwrap();
    let v = lap.elements[0].v_ave_mps;
    assert!(
        crate::common::rel(v, exact) < 1e-6,
        "{v} m/s vs {exact} m/s"
    );
}

/// An open straight: 400 m down at `down`, then 400 m up at `up` (grades as tan θ).
fn valley(down: f64, up: f64) -> Track {
    let n = 1600;
    let points: Vec<Point2<f64>> = (0..=n).map(|i| Point2::new(0.5 * i as f64, 0.0)).collect();
    let mut track = Track::from_points("valley", &points, false).unwrap();
    for e in &mut track.elements {
        let grade = if e.end_distance_m <= 400.0 { down } else { up };
        e.road = Road::new(grade.atan(), 0.0, 0.0, 1.0);
    }
    track
}

/// A descent carries an axle-model car beyond the speed its motor holds on the level; on
/// the climb after it gravity and drag slow it, and nothing in a straight open course asks
/// it to brake. (The first version capped every element at the motor's level top speed:
/// `ev_rwd` braked at 8 kN from 43.0 to 39.1 m/s at the foot of a 15 % climb.)
#[test]
fn an_axle_car_never_brakes_on_a_straight_valley() {
    for (file, down, up) in [
        ("cars/ev_rwd.toml", -0.05, 0.15),
        ("cars/ev_rwd.toml", -0.10, 0.0),
        ("cars/ice_4cyl.toml", -0.05, 0.15),
    ] {
        let car = crate::axle_envelope::car(file);
        let opts = RunOptions {
            solver: SolverOptions {
                start: Start::Standing,
                ..SolverOptions::default()
            },
            ..RunOptions::default()
        };
        let lap = lapsim::simulate(&car, &valley(down, up), &opts).unwrap();
        let braking: Vec<_> = lap
            .elements
            .iter()
            .filter(|r| {
                matches!(
                    r.limit,
                    lapsim::vehicle::Limit::Grip | lapsim::vehicle::Limit::Brake
                )
            })
            .map(|r| (r.distance_m, r.v_in_mps, r.v_out_mps))
            .collect();
        assert!(
            braking.is_empty(),
            "{file} {down}/{up}: brakes at {:?}",
            &braking[..braking.len().min(3)]
        );
        let fastest = lap.elements.iter().map(|r| r.v_out_mps).fold(0.0, f64::max);
        let top = lap.elements[799].v_out_mps;
        assert!(
            (fastest - top).abs() < 1e-9 * top || up == 0.0,
            "{file}: fastest {fastest} at the foot {top}"
        );
    }
}

/// A road the car cannot stand on (a 40° bank at half grip: tan 40° = 0.84 > 0.65) is an
/// element it cannot drive, in both models alike, and the run says so rather than driving
/// a speed it cannot hold.
#[test]
fn a_road_steeper_than_the_grip_is_refused_by_both_models() {
    let neutral = crate::axle_envelope::car("tests/data/axle_my20_neutral.toml");
    let road = Road::new(0.0, 40f64.to_radians(), 0.0, 0.5);
    let point = lapsim::vehicle::PointMass::new(&my20());
    let axle = lapsim::vehicle::AxleModel::new(&neutral);
    use lapsim::vehicle::VehicleModel;
    for k in [0.0, 1.0 / 30.0, -1.0 / 30.0] {
        assert_eq!(point.apex_speed_mps(k, &road), 0.0, "k={k}");
        assert_eq!(axle.apex_speed_mps(k, &road), 0.0, "k={k}");
    }
    let mut track = valley(0.0, 0.0);
    for e in &mut track.elements[800..820] {
        e.road = road;
    }
    let err = lapsim::simulate(&my20(), &track, &RunOptions::default()).unwrap_err();
    assert!(err.to_string().contains("steeper"), "{err}");
}

/// On a descent the axle model's rotating parts are spun up by gravity through the tyres,
/// not by the motor: a car coasting faster downhill draws no power.
#[test]
fn coasting_faster_down_a_descent_draws_no_motor_power() {
    use lapsim::vehicle::VehicleModel;
    let car = crate::axle_envelope::car("cars/ev_rwd.toml");
    let axle = lapsim::vehicle::AxleModel::new(&car);
    let road = Road::new(-0.15f64.atan(), 0.0, 0.0, 1.0);
    let v = 12.0;
    let a = axle.coast_force_n(v, 0.0, &road) / car.mass_kg;
    assert!(a > 0.0, "{a}");
    let force = axle.tyre_force_n(v, a, 0.0, &road);
    assert!(force.abs() < 1e-9 * car.mass_kg, "{force}");
    assert_eq!(axle.motor_power_w(v, force), 0.0);
}

/// A banked turn presses the car into the road by m v² κ sin φ, and the axle model's
/// rolling resistance (C_rr times the whole normal load) grows by C_rr m v² κ sin φ with
/// it, in coasting as in the energy books.
#[test]
fn a_banked_turn_adds_its_load_to_the_rolling_resistance() {
    use lapsim::vehicle::VehicleModel;
    let car = crate::axle_envelope::car("cars/ev_rwd.toml");
    let c_rr = car.powertrain.rolling_resistance.unwrap();
    let axle = lapsim::vehicle::AxleModel::new(&car);
    let phi = 10f64.to_radians();
    let road = Road::new(0.0, phi, 0.0, 1.0);
    let (v, k) = (15.0, 1.0 / 20.0);
    let extra = c_rr * car.mass_kg * v * v * k * phi.sin();
    let turning = axle.coast_force_n(v, k, &road);
    let straight = axle.coast_force_n(v, 0.0, &road);
    assert!(
        ((straight - turning) - extra).abs() < 1e-9 * extra,
        "{turning} {straight} {extra}"
    );
    let a = 0.5;
    let (t, s) = (
        axle.tyre_force_n(v, a, k, &road),
        axle.tyre_force_n(v, a, 0.0, &road),
    );
    assert!(((t - s) - extra).abs() < 1e-9 * extra, "{t} {s} {extra}");
}
