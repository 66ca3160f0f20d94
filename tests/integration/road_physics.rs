//! The road under the car (issue 17), checked independently of the library's force code:
//! closed forms derived by hand (grade, banking, crest and dip, grip patches), invariants
//! of laps on 3-D tracks (the friction circle in the road's plane, continuity, energy),
//! the axle model against the single mass on a road, and a flat road spelled out.
//!
//! Conventions (the brief of issue 17): grade θ positive uphill; bank φ positive where the
//! road falls to the driver's left (a left turn, positive curvature, is banked into);
//! vertical curvature κ_v positive in a dip; the grip factor f scales μ. The derivation of
//! the forces in the road's plane is written out at `crate::envelope::Physics::plane`.

use crate::axle_envelope::car as car_file;
use crate::common::{my20, random_roads, random_track, rel, shipped, Rng, RoadMix};
use crate::envelope::{bisect, lap_time, Ground, Physics};
use lapsim::car::CarSpec;
use lapsim::lap::Lap;
use lapsim::solver::{SolverOptions, Start};
use lapsim::track::generate::{Piece, TrackSpec, Turn};
use lapsim::track::{Road, Track};
use lapsim::vehicle::{AxleModel, PointMass, VehicleModel};
use lapsim::RunOptions;
use nalgebra::Point2;

/// The shipped car without aerodynamics.
fn no_aero() -> CarSpec {
    let mut car = my20();
    (car.aero.cda_m2, car.aero.cla_m2) = (0.0, 0.0);
    car
}

/// An open track of generated pieces at `element_m`.
fn build(pieces: Vec<Piece>, element_m: f64) -> Track {
    let spec = TrackSpec {
        name: "t".into(),
        closed: false,
        piece: pieces,
        points_m: None,
    };
    spec.validate().unwrap();
    spec.track(element_m).unwrap()
}

/// A closed circle of radius `r_m`, driven counter-clockwise (a left turn) when `left`.
fn circle(r_m: f64, left: bool) -> Track {
    let n = (2.0 * std::f64::consts::PI * r_m / 0.5).round() as usize;
    let side = if left { 1.0 } else { -1.0 };
    let points: Vec<Point2<f64>> = (0..n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            Point2::new(r_m * a.cos(), side * r_m * a.sin())
        })
        .collect();
    let track = Track::from_points("circle", &points, true).unwrap();
    for e in &track.elements {
        assert!(
            (e.curvature_1pm * r_m - side).abs() < 1e-6,
            "{}",
            e.curvature_1pm
        );
    }
    track
}

/// Give every element `i` the road (grade θ, bank φ, κ_v, grip) of `road(i)`, heights
/// following the grade.
fn pave(track: &mut Track, road: impl Fn(usize) -> (f64, f64, f64, f64)) {
    let mut z_m = 0.0;
    for (i, e) in track.elements.iter_mut().enumerate() {
        let (grade, bank, kv, grip) = road(i);
        z_m += e.length_m * grade.sin();
        e.road = Road::new(grade, bank, kv, grip).at(z_m, 0);
    }
}

fn opts(start: Start, tolerance_mps: f64) -> RunOptions {
    RunOptions {
        solver: SolverOptions {
            start,
            tolerance_mps,
        },
        ..Default::default()
    }
}

fn run(car: &CarSpec, track: &Track, start: Start, tolerance_mps: f64) -> Lap {
    lapsim::simulate(car, track, &opts(start, tolerance_mps)).unwrap()
}

/// Node speeds (n + 1) of a lap.
fn nodes(lap: &Lap) -> Vec<f64> {
    let mut v: Vec<f64> = lap.elements.iter().map(|e| e.v_in_mps).collect();
    v.push(lap.elements.last().unwrap().v_out_mps);
    v
}

/// The motor's force at the tyres from the car file, N: T G η / r_t up to the power,
/// P η / v beyond (the shipped car's flat torque curve).
fn motor_force_n(car: &CarSpec, v: f64) -> f64 {
    let p = &car.powertrain;
    assert!(p.torque_curve_nm.iter().all(|t| t[1] == 200.0));
    let torque_n = 200.0 * p.gear_ratio.unwrap() * p.efficiency / car.tire.radius_m;
    torque_n.min(p.max_power_kw * 1000.0 * p.efficiency / v)
}

/// ½ ρ CdA and ½ ρ ClA from the car file.
fn k_drag_lift(car: &CarSpec) -> (f64, f64) {
    let half_rho = 0.5 * car.aero.air_density_kgpm3;
    (half_rho * car.aero.cda_m2, half_rho * car.aero.cla_m2)
}

fn rpm_cap_mps(car: &CarSpec) -> f64 {
    let p = &car.powertrain;
    p.max_rpm / 60.0 * 2.0 * std::f64::consts::PI * car.tire.radius_m / p.gear_ratio.unwrap()
}

// 1. Grade ------------------------------------------------------------------------------

#[test]
fn on_a_constant_grade_full_throttle_loses_exactly_g_sin_theta() {
    // The tyres push along the road; gravity's share along it is m g sin θ, so at the
    // same speed full throttle gives a_x = a_flat(v) − g sin θ while the motor (not the
    // grip, which falls with cos θ) limits. The shipped car is motor-limited from rest:
    // 200 N·m · 3.933 · 0.99 / 0.2286 m = 3407 N < μ m g cos θ = 3644 N at 8 %.
    let car = my20();
    let (m, g, mu) = (car.mass_kg, car.gravity_mps2, car.tire.mu.unwrap());
    let (kd, kl) = k_drag_lift(&car);
    let theta = 0.08f64.atan();
    let cap = rpm_cap_mps(&car);
    let a_flat = |v: f64| (motor_force_n(&car, v) - kd * v * v) / m;
    let straight = build(vec![Piece::Straight { length_m: 150.0 }], 0.5);
    let mut uphill = straight.clone();
    pave(&mut uphill, |_| (theta, 0.0, 0.0, 1.0));
    for (label, track, sin_theta) in [("flat", &straight, 0.0), ("8 %", &uphill, theta.sin())] {
        let lap = run(&car, track, Start::Standing, 1e-9);
        let mut checked = 0;
        for r in lap.elements.iter().filter(|r| r.v_out_mps < cap - 1e-6) {
            let v = r.v_ave_mps;
            let grip = mu * (m * g * (1.0 - sin_theta * sin_theta).sqrt() + kl * v * v);
            assert!(motor_force_n(&car, v) < grip, "{label}: traction-limited");
            let exact = a_flat(v) - g * sin_theta;
            assert!(
                (r.a_long_mps2 - exact).abs() < 1e-5,
                "{label} element {}: a = {} m/s², hand {exact} m/s²",
                r.element,
                r.a_long_mps2
            );
            checked += 1;
        }
        assert!(checked > 100, "{label}: {checked}");
    }
    // The model's full-throttle force at the same speed, flat against uphill and downhill.
    let pm = PointMass::new(&car);
    for grade_pct in [-8.0f64, 3.0, 8.0] {
        let road = Road::new((grade_pct / 100.0).atan(), 0.0, 0.0, 1.0);
        for v in [1.0, 10.0, 20.0, 30.0] {
            let loss = pm.accel_force_n(v, 0.0, &Road::FLAT) - pm.accel_force_n(v, 0.0, &road);
            let exact = m * g * (grade_pct / 100.0).atan().sin();
            assert!(
                (loss - exact).abs() < 1e-9 * m * g,
                "{grade_pct} % at {v}: {loss} N vs {exact} N"
            );
        }
    }
}

#[test]
fn a_drag_free_car_climbs_an_eight_percent_grade_as_the_closed_forms_say() {
    // No aero, no rpm cap: m v dv/dx = F − w with w = m g sin θ. Torque-limited (F
    // constant): v² = 2 (F/m − g sin θ) x. Power-limited (F = P/v) from v_c = P/F at x_c:
    //     x − x_c = m ∫ v² dv / (P − w v) = m [G(v) − G(v_c)],
    //     G(v) = −(P² ln y − 2 P y + y²/2) / w³,   y = P − w v
    // (substitute y: v = (P − y)/w, dv = −dy/w).
    let mut car = no_aero();
    car.powertrain.max_rpm = 20_000.0;
    let theta = 0.08f64.atan();
    let mut track = build(vec![Piece::Straight { length_m: 250.0 }], 0.5);
    pave(&mut track, |_| (theta, 0.0, 0.0, 1.0));
    let lap = run(&car, &track, Start::Standing, 1e-9);
    let (m, g) = (car.mass_kg, car.gravity_mps2);
    let p = &car.powertrain;
    let force_n = 200.0 * p.gear_ratio.unwrap() * p.efficiency / car.tire.radius_m;
    let power_w = p.max_power_kw * 1000.0 * p.efficiency;
    let w = m * g * theta.sin();
    let a = (force_n - w) / m;
    let v_c = power_w / force_n;
    let x_c = v_c * v_c / (2.0 * a);
    let big_g = |v: f64| {
        let y = power_w - w * v;
        -(power_w * power_w * y.ln() - 2.0 * power_w * y + 0.5 * y * y) / (w * w * w)
    };
    let x_of = |v: f64| {
        if v <= v_c {
            v * v / (2.0 * a)
        } else {
            x_c + m * (big_g(v) - big_g(v_c))
        }
    };
    for r in &lap.elements {
        let x = r.distance_m;
        // Invert x(v) (increasing) by bisection.
        let exact = bisect(0.0, power_w / w * (1.0 - 1e-12), |v| x_of(v) <= x);
        let allowed = if (x - x_c).abs() < 1.0 { 2e-3 } else { 1e-4 };
        assert!(
            rel(r.v_out_mps, exact) < allowed,
            "x = {x}: {} vs {exact}",
            r.v_out_mps
        );
    }
}

#[test]
fn on_a_long_grade_the_car_settles_where_power_meets_drag_plus_the_grade() {
    // Top speed on a grade: P η / v = k_D v² + m g sin θ (below the rpm cap), solved here
    // by bisection; the solver's plateau at the end of a 3 km climb, and the speed a
    // flying start holds on it, must be that speed. The flat road's plateau is faster.
    let mut high_rpm = my20();
    high_rpm.powertrain.max_rpm = 20_000.0;
    let mut low_power = my20();
    low_power.powertrain.max_power_kw = 20.0;
    for (label, car, grade_pct) in [
        ("my20 at 20 000 rpm", high_rpm, 5.0),
        ("my20 at 20 kW", low_power, 8.0),
    ] {
        let (m, g) = (car.mass_kg, car.gravity_mps2);
        let (kd, _) = k_drag_lift(&car);
        let power_w = car.powertrain.max_power_kw * 1000.0 * car.powertrain.efficiency;
        let top = |sin_theta: f64| {
            bisect(1.0, 200.0, |v| {
                power_w / v >= kd * v * v + m * g * sin_theta
            })
        };
        let theta = (grade_pct / 100.0f64).atan();
        let exact = top(theta.sin());
        assert!(exact < rpm_cap_mps(&car) - 0.5, "{label}: {exact}");
        let mut track = build(vec![Piece::Straight { length_m: 3000.0 }], 0.5);
        pave(&mut track, |_| (theta, 0.0, 0.0, 1.0));
        let standing = run(&car, &track, Start::Standing, 1e-9);
        let end = standing.elements.last().unwrap().v_out_mps;
        assert!(
            rel(end, exact) < 1e-6,
            "{label}: plateau {end} vs {exact} m/s"
        );
        let flying = run(&car, &track, Start::Flying, 1e-9);
        for r in &flying.elements {
            assert!(
                rel(r.v_in_mps, exact) < 1e-6,
                "{label} flying, element {}: {} vs {exact} m/s",
                r.element,
                r.v_in_mps
            );
        }
        let flat = top(0.0).min(rpm_cap_mps(&car));
        assert!(end < flat - 1.0, "{label}: {end} vs flat {flat}");
    }
}

#[test]
fn braking_on_a_grade_is_mu_g_cos_theta_plus_g_sin_theta() {
    // No aero: full braking is (μ m g cos θ + m g sin θ) / m, more uphill, less downhill,
    // so back from the turn v² = v_end² + 2 g (μ cos θ + sin θ) s.
    let car = no_aero();
    let (mu, g) = (car.tire.mu.unwrap(), car.gravity_mps2);
    let pieces = vec![
        Piece::Straight { length_m: 150.0 },
        Piece::Arc {
            radius_m: 10.0,
            angle_deg: 90.0,
            turn: Turn::Left,
        },
        Piece::Straight { length_m: 10.0 },
    ];
    let plane = build(pieces, 0.5);
    let first_turn = plane
        .elements
        .iter()
        .position(|e| e.curvature_1pm != 0.0)
        .unwrap();
    for grade_pct in [-8.0f64, 8.0] {
        let theta = (grade_pct / 100.0).atan();
        let mut track = plane.clone();
        pave(&mut track, |i| {
            (if i < first_turn { theta } else { 0.0 }, 0.0, 0.0, 1.0)
        });
        let lap = run(&car, &track, Start::Standing, 1e-9);
        let v = nodes(&lap);
        let decel = g * (mu * theta.cos() + theta.sin());
        let s_end = track.elements[first_turn - 1].end_distance_m;
        let mut j = first_turn;
        while j > 0 && v[j - 1] > v[j] {
            j -= 1;
        }
        assert!(
            first_turn - j > 40,
            "{grade_pct} %: {} braking nodes",
            first_turn - j
        );
        for i in j + 1..first_turn {
            let s = s_end - track.elements[i - 1].end_distance_m;
            let exact = (v[first_turn] * v[first_turn] + 2.0 * decel * s).sqrt();
            assert!(
                rel(v[i], exact) < 1e-9,
                "{grade_pct} %, {s} m before the turn: {} vs {exact} m/s",
                v[i]
            );
        }
    }
}

/// A circle climbing (or descending) at a constant grade θ: a helix, as in a car park.
/// Drawn as a plan circle; the closed forms use the elements' own curvature k.
fn helix(r_m: f64, theta: f64) -> Track {
    let mut track = circle(r_m, true);
    pave(&mut track, |_| (theta, 0.0, 0.0, 1.0));
    track
}

#[test]
fn a_helix_is_driven_where_the_grip_covers_the_turn_and_the_grade() {
    // No aero, no drag: holding a_x = 0 on a grade takes F_x = m g sin θ from the tyres
    // (drive uphill, braking downhill), so (μ m g cos θ)² = (m k v²)² + (m g sin θ)²:
    //     v² = g √(μ² cos² θ − sin² θ) / k,
    // the same up and down (0.1 % under the μ g cos θ / k of the turn alone at 8 %).
    let car = no_aero();
    let (mu, g) = (car.tire.mu.unwrap(), car.gravity_mps2);
    for grade_pct in [-8.0f64, 8.0] {
        let theta = (grade_pct / 100.0).atan();
        let track = helix(20.0, theta);
        let k = track.elements[0].curvature_1pm;
        let (s, c) = theta.sin_cos();
        let exact = (g * (mu * mu * c * c - s * s).sqrt() / k).sqrt();
        let lap = run(&car, &track, Start::Flying, 1e-9);
        assert_steady(&format!("helix at {grade_pct} %"), &lap, exact, 1e-9);
        assert!(exact < (mu * g * c / k).sqrt() * (1.0 - 5e-4));
    }
    // The axle model (forced, neutral keys) climbing it: the same closed form.
    let mut neutral = car_file("tests/data/axle_my20_neutral.toml");
    (neutral.aero.cda_m2, neutral.aero.cla_m2) = (0.0, 0.0);
    let axle = AxleModel::new(&neutral);
    let theta = 0.08f64.atan();
    let track = helix(20.0, theta);
    let k = track.elements[0].curvature_1pm;
    let (s, c) = theta.sin_cos();
    let exact = (g * (mu * mu * c * c - s * s).sqrt() / k).sqrt();
    let lap = lapsim::simulate_with(&axle, &track, &opts(Start::Flying, 1e-9)).unwrap();
    assert_steady("axle model up the helix", &lap, exact, 1e-6);
}

// 2. Banking -----------------------------------------------------------------------------

/// Steady speed on a circle of curvature k (signed) banked by φ, no drag: the in-plane
/// balance (derived at `Physics::plane`) with F_x = 0 and |F_y| = μ N:
/// m v² k cos φ − m g sin φ = ±μ (m g cos φ + m v² k sin φ).
/// Banked into the turn (k φ > 0): v² = g R (sin φ + μ cos φ) / (cos φ − μ sin φ);
/// off-camber (k φ < 0): v² = g R (μ cos φ − sin φ) / (cos φ + μ sin φ), with |φ|.
fn banked_closed_form(mu: f64, g: f64, k: f64, phi: f64) -> f64 {
    let r = 1.0 / k.abs();
    let (s, c) = phi.abs().sin_cos();
    let v2 = if k * phi >= 0.0 {
        g * r * (s + mu * c) / (c - mu * s)
    } else {
        g * r * (mu * c - s) / (c + mu * s)
    };
    v2.sqrt()
}

/// Every element of a flying lap on `track` at the speed `exact`, to `tol` relative.
fn assert_steady(label: &str, lap: &Lap, exact: f64, tol: f64) {
    for r in &lap.elements {
        assert!(
            rel(r.v_ave_mps, exact) < tol,
            "{label}: element {} at {} m/s, hand {exact} m/s",
            r.element,
            r.v_ave_mps
        );
    }
}

#[test]
fn a_banked_circle_is_driven_at_the_hand_derived_speed_and_off_camber_is_slower() {
    let car = no_aero();
    let (mu, g) = (car.tire.mu.unwrap(), car.gravity_mps2);
    let (r, phi) = (20.0, 10f64.to_radians());
    let flat = (mu * g * r).sqrt();
    let mut speeds = Vec::new();
    for (label, left, bank) in [
        ("left turn, banked into", true, phi),
        ("right turn, off-camber", false, phi),
        ("left turn, off-camber", true, -phi),
        ("right turn, banked into", false, -phi),
    ] {
        let mut track = circle(r, left);
        pave(&mut track, |_| (0.0, bank, 0.0, 1.0));
        let k = track.elements[0].curvature_1pm;
        let exact = banked_closed_form(mu, g, k, bank);
        let lap = run(&car, &track, Start::Flying, 1e-9);
        assert_steady(label, &lap, exact, 1e-9);
        speeds.push(exact);
    }
    // 10° into a 20 m turn: 19.38 m/s against 15.96 m/s flat and 13.39 m/s off-camber.
    assert!(
        speeds[0] > flat + 2.0 && speeds[1] < flat - 1.5,
        "{speeds:?} vs {flat}"
    );
    // The mirror image drives the same.
    assert!(rel(speeds[0], speeds[3]) < 1e-12 && rel(speeds[1], speeds[2]) < 1e-12);
}

#[test]
fn with_aero_a_banked_circle_is_driven_where_the_friction_circle_closes() {
    // The shipped car: N = m g cos φ + (m k sin φ + k_L) v², F_y = m k cos φ v² − m g sin φ,
    // and F_x = k_D v² (drag held at a_x = 0); the steady speed is where
    // μ N = √(F_y² + F_x²), found here by bisection from standstill.
    let car = my20();
    let (m, g, mu) = (car.mass_kg, car.gravity_mps2, car.tire.mu.unwrap());
    let (kd, kl) = k_drag_lift(&car);
    let (r, phi) = (20.0, 10f64.to_radians());
    let mut into_turn = 0.0;
    for (label, left) in [("banked into", true), ("off-camber", false)] {
        let mut track = circle(r, left);
        pave(&mut track, |_| (0.0, phi, 0.0, 1.0));
        let k = track.elements[0].curvature_1pm;
        let holds = |v: f64| {
            let v2 = v * v;
            let n = m * g * phi.cos() + (m * k * phi.sin() + kl) * v2;
            let fy = m * k * phi.cos() * v2 - m * g * phi.sin();
            fy.hypot(kd * v2) <= mu * n
        };
        let exact = bisect(0.0, 30.0, holds);
        let lap = run(&car, &track, Start::Flying, 1e-9);
        assert_steady(label, &lap, exact, 1e-9);
        if left {
            into_turn = exact;
        } else {
            assert!(exact < into_turn - 2.0, "{exact} vs {into_turn}");
        }
    }
}

// 3. Vertical curvature ------------------------------------------------------------------

#[test]
fn a_crest_unloads_the_tyres_by_v_squared_kappa_v_over_g() {
    // N = m (g + v² κ_v) + k_L v²: at 15 m/s over κ_v = −1/100 m the car without aero
    // weighs 225/100/9.8 = 22.96 % less.
    let crest = Road::new(0.0, 0.0, -0.01, 1.0);
    let car = no_aero();
    let (m, g) = (car.mass_kg, car.gravity_mps2);
    let (front, rear) = PointMass::new(&car).axle_loads_n(15.0, 0.0, 0.0, &crest);
    let fall = 1.0 - (front + rear) / (m * g);
    assert!((fall - 0.229_591_836_734_7).abs() < 1e-9, "{fall}");
    // On a lap of the shipped car over a crest, every element's load is that of its speed.
    let car = my20();
    let (_, kl) = k_drag_lift(&car);
    let kv = -1.0 / 200.0;
    let mut track = build(vec![Piece::Straight { length_m: 200.0 }], 0.5);
    pave(&mut track, |i| {
        (0.0, 0.0, if i >= 100 { kv } else { 0.0 }, 1.0)
    });
    let lap = run(&car, &track, Start::Standing, 1e-6);
    for r in &lap.elements[100..] {
        let v2 = r.v_ave_mps * r.v_ave_mps;
        let exact = car.mass_kg * (g + v2 * kv) + kl * v2;
        let load = r.fz_front_n + r.fz_rear_n;
        assert!(
            rel(load, exact) < 1e-9,
            "element {}: {load} N vs {exact} N",
            r.element
        );
    }
}

#[test]
fn braking_over_a_crest_takes_the_longer_distance_the_closed_form_gives() {
    // No aero, no drag: braking is μ N / m = μ (g + κ_v v²). With w = v² and s the distance
    // back from the end of the braking zone, dw/ds = 2 μ (g + κ_v w), so
    //     g + κ_v w(s) = (g + κ_v w_end) e^{2 μ κ_v s},
    // and the distance from v1 down to v2 is ln((g + κ_v v1²)/(g + κ_v v2²)) / (2 μ κ_v)
    // (flat: (v1² − v2²)/(2 μ g)). Over κ_v = −1/200 m from 25 m/s to the 11.29 m/s of a
    // flat 10 m turn: 24.4 m against 19.5 m on the flat.
    let car = no_aero();
    let (mu, g) = (car.tire.mu.unwrap(), car.gravity_mps2);
    let kv = -1.0 / 200.0;
    let pieces = vec![
        Piece::Straight { length_m: 200.0 },
        Piece::Arc {
            radius_m: 10.0,
            angle_deg: 90.0,
            turn: Turn::Right,
        },
        Piece::Straight { length_m: 10.0 },
    ];
    let flat = build(pieces, 0.25);
    let first_turn = flat
        .elements
        .iter()
        .position(|e| e.curvature_1pm != 0.0)
        .unwrap();
    let mut crest = flat.clone();
    pave(&mut crest, |i| {
        (0.0, 0.0, if i < first_turn { kv } else { 0.0 }, 1.0)
    });
    let distance_from = |kv: f64, v1: f64, v2: f64| {
        if kv == 0.0 {
            (v1 * v1 - v2 * v2) / (2.0 * mu * g)
        } else {
            ((g + kv * v1 * v1) / (g + kv * v2 * v2)).ln() / (2.0 * mu * kv)
        }
    };
    let mut braking_m = Vec::new();
    for (label, track, kv) in [("flat", &flat, 0.0), ("crest", &crest, kv)] {
        let lap = run(&car, track, Start::Standing, 1e-9);
        let v = nodes(&lap);
        let s_end = track.elements[first_turn - 1].end_distance_m;
        let v_end = v[first_turn];
        // The braking zone: back from the turn while the speed rises.
        let mut j = first_turn;
        while j > 0 && v[j - 1] > v[j] {
            j -= 1;
        }
        assert!(v[j] > 25.0, "{label}: braking from {}", v[j]);
        // Node j is where full throttle meets the braking curve (or the rpm cap): from
        // the next node on the car brakes.
        for (i, &v_i) in v.iter().enumerate().take(first_turn).skip(j + 1) {
            // i ≥ 1: node i is where element i − 1 ends.
            let s = s_end - track.elements[i - 1].end_distance_m;
            let exact = if kv == 0.0 {
                (v_end * v_end + 2.0 * mu * g * s).sqrt()
            } else {
                (((g + kv * v_end * v_end) * (2.0 * mu * kv * s).exp() - g) / kv).sqrt()
            };
            assert!(
                rel(v_i, exact) < 1e-4,
                "{label}, {s} m before the turn: {v_i} vs {exact} m/s"
            );
        }
        // Where the profile passes 25 m/s (linear between nodes).
        let i = (j..first_turn).rev().find(|&i| v[i] >= 25.0).unwrap();
        let (s0, s1) = (
            track.elements[i - 1].end_distance_m,
            track.elements[i].end_distance_m,
        );
        let s25 = s0 + (v[i] - 25.0) / (v[i] - v[i + 1]) * (s1 - s0);
        let measured = s_end - s25;
        let exact = distance_from(kv, 25.0, v_end);
        assert!(
            (measured - exact).abs() < 0.02,
            "{label}: {measured} m vs {exact} m"
        );
        braking_m.push((measured, exact));
    }
    let ratio = braking_m[1].0 / braking_m[0].0;
    let exact = braking_m[1].1 / braking_m[0].1;
    assert!(
        (ratio - exact).abs() < 2e-3 && ratio > 1.15,
        "{ratio} vs {exact}"
    );
}

#[test]
fn a_dip_loads_the_tyres_and_a_crest_unloads_them_on_a_circle() {
    // No aero, on a flat-banked circle of curvature k: m k v² = μ m (g + κ_v v²), so
    // v² = μ g / (k − μ κ_v): faster in a dip (κ_v > 0), slower over a crest.
    let car = no_aero();
    let (mu, g) = (car.tire.mu.unwrap(), car.gravity_mps2);
    let mut speeds = Vec::new();
    for kv in [-0.01, 0.0, 0.01] {
        let mut track = circle(20.0, true);
        pave(&mut track, |_| (0.0, 0.0, kv, 1.0));
        let k = track.elements[0].curvature_1pm;
        let exact = (mu * g / (k - mu * kv)).sqrt();
        let lap = run(&car, &track, Start::Flying, 1e-9);
        assert_steady(&format!("κ_v = {kv}"), &lap, exact, 1e-9);
        speeds.push(exact);
    }
    // 14.22, 15.96 and 18.56 m/s.
    assert!(
        speeds[0] < speeds[1] - 1.5 && speeds[2] > speeds[1] + 2.0,
        "{speeds:?}"
    );
}

// 4. Grip --------------------------------------------------------------------------------

#[test]
fn a_grip_patch_on_a_circle_scales_the_apex_speed_as_the_closed_forms_say() {
    // A third of a 15 m circle at grip factor f, the rest at 1. No aero: v² = μ f g R,
    // so the patch is √f times as fast. With aero (MODEL.md §1's closed form with μ f):
    // v² = μ f m g / (√((m k)² + k_D²) − μ f k_L), which is not √f.
    for (label, car) in [("no aero", no_aero()), ("my20", my20())] {
        let (m, g, mu) = (car.mass_kg, car.gravity_mps2, car.tire.mu.unwrap());
        let (kd, kl) = k_drag_lift(&car);
        let mut reference = 0.0;
        for f in [1.0, 0.8, 0.5] {
            let mut track = circle(15.0, true);
            let n = track.elements.len();
            pave(&mut track, |i| {
                (
                    0.0,
                    0.0,
                    0.0,
                    if (n / 3..2 * n / 3).contains(&i) {
                        f
                    } else {
                        1.0
                    },
                )
            });
            let k = track.elements[0].curvature_1pm;
            let exact = (mu * f * m * g / ((m * k).hypot(kd) - mu * f * kl)).sqrt();
            let lap = run(&car, &track, Start::Flying, 1e-9);
            for r in &lap.elements[n / 3..2 * n / 3] {
                assert!(
                    rel(r.v_ave_mps, exact) < 1e-9,
                    "{label} f = {f}: element {} at {} vs {exact} m/s",
                    r.element,
                    r.v_ave_mps
                );
            }
            // Away from the patch the car is at the full-grip speed.
            if f == 1.0 {
                reference = exact;
            } else {
                let far = &lap.elements[n - 5];
                assert!(rel(far.v_ave_mps, reference) < 1e-9, "{label} f = {f}");
                let ratio = exact / reference;
                if kd == 0.0 {
                    assert!((ratio - f.sqrt()).abs() < 1e-12, "{ratio}");
                } else {
                    // Downforce helps the wet patch less than the grip it lost.
                    assert!(
                        ratio < f.sqrt() - 1e-3,
                        "{label}: {ratio} vs √f {}",
                        f.sqrt()
                    );
                }
            }
        }
    }
}

// 5. Invariants on 3-D tracks -----------------------------------------------------------

/// The friction circle in the road's plane at every element, from the test's own
/// physics: F_x = m a + k_D v² + m g sin θ and (N, F_y) of `Physics::plane`, at v_ave;
/// |(F_x, F_y)| ≤ μ f N, no element faster than its limit nor driving harder than the
/// motor, the power never above the car's, speeds continuous.
fn assert_grip_kept(label: &str, car: &CarSpec, track: &Track, lap: &Lap) {
    let p = Physics::new(car);
    for w in lap.elements.windows(2) {
        assert_eq!(w[0].v_out_mps, w[1].v_in_mps, "{label}: continuity");
    }
    for (r, e) in lap.elements.iter().zip(&track.elements) {
        let gr = Ground::of(&e.road);
        let v = r.v_ave_mps;
        let fx = p.m * r.a_long_mps2 + p.kd * v * v + p.grade_n(&gr);
        let (_, fy) = p.plane(v, e.curvature_1pm, &gr);
        let grip = p.grip_on(v, e.curvature_1pm, &gr);
        assert!(
            fx.hypot(fy) <= grip * (1.0 + 1e-3) + 1.0,
            "{label}: element {} uses {} N of {grip} N",
            r.element,
            fx.hypot(fy)
        );
        assert!(
            r.power_kw <= car.powertrain.max_power_kw * (1.0 + 1e-12),
            "{label}: element {} draws {} kW",
            r.element,
            r.power_kw
        );
        let limit = p.limit_on(e.curvature_1pm, &gr);
        assert!(
            v <= limit + 1e-3,
            "{label}: element {} at {v} > limit {limit}",
            r.element
        );
        assert!(
            fx <= p.motor(v) + 1e-3 * grip + 1.0,
            "{label}: element {} drives {fx} N of the motor's {} N",
            r.element,
            p.motor(v)
        );
    }
}

#[test]
fn laps_on_three_dimensional_tracks_keep_to_the_friction_circle_in_the_road_plane() {
    let mut rng = Rng::new(1701);
    for (car_name, car) in [("my20", my20()), ("no aero", no_aero())] {
        for i in 0..10 {
            let mut track = random_track(&mut rng);
            random_roads(&mut rng, &mut track, RoadMix::BankOrDip);
            let start = if i % 2 == 0 {
                Start::Standing
            } else {
                Start::Flying
            };
            let lap = run(&car, &track, start, 1e-3);
            assert_grip_kept(&format!("{car_name}, track {i}"), &car, &track, &lap);
        }
        let mut oval = shipped("oval");
        random_roads(&mut rng, &mut oval, RoadMix::BankOrDip);
        let lap = run(&car, &oval, Start::Flying, 1e-3);
        assert_grip_kept(&format!("{car_name}, oval"), &car, &oval, &lap);
    }
}

/// Work done on the car over a lap from the test's own physics: drag Σ k_D v_ave² d, the
/// climb m g Σ d sin θ and the kinetic energy gained, J.
fn work_j(car: &CarSpec, track: &Track, lap: &Lap) -> (f64, f64, f64) {
    let (kd, _) = k_drag_lift(car);
    let (m, g) = (car.mass_kg, car.gravity_mps2);
    let drag: f64 = lap
        .elements
        .iter()
        .zip(&track.elements)
        .map(|(r, e)| kd * r.v_ave_mps * r.v_ave_mps * e.length_m)
        .sum();
    let climb: f64 = track
        .elements
        .iter()
        .map(|e| m * g * e.length_m * e.road.grade_rad().sin())
        .sum();
    let (v0, v1) = (
        lap.elements[0].v_in_mps,
        lap.elements.last().unwrap().v_out_mps,
    );
    (drag, climb, 0.5 * m * (v1 * v1 - v0 * v0))
}

#[test]
fn the_motor_pays_for_drag_climb_and_speed_on_a_road() {
    // The motor gives η of its energy to the tyres; over the lap the tyres' work is the
    // kinetic energy gained, drag's work, the climb m g Δz and what the brakes burn (≥ 0):
    // η E ≥ ΔKE + W_drag + m g Δz.
    let car = my20();
    let eta = car.powertrain.efficiency;
    // A closed circuit with hills: θ(s) = A sin(2π s / L), κ_v = dθ/ds, banked 8° into
    // its turns; Σ d sin θ vanishes around the lap.
    let mut oval = shipped("oval");
    let length_m = oval.length_m();
    let amp = 0.06f64.atan();
    let omega = 2.0 * std::f64::consts::PI / length_m;
    let mids: Vec<f64> = oval
        .elements
        .iter()
        .map(|e| e.end_distance_m - 0.5 * e.length_m)
        .collect();
    let turns: Vec<f64> = oval.elements.iter().map(|e| e.curvature_1pm).collect();
    pave(&mut oval, |i| {
        let s = mids[i];
        let bank = 8f64.to_radians() * turns[i].signum();
        (
            amp * (omega * s).sin(),
            bank,
            amp * omega * (omega * s).cos(),
            1.0,
        )
    });
    // An open course climbing at 5 % throughout, from rest.
    let mut hill = build(
        vec![
            Piece::Straight { length_m: 100.0 },
            Piece::Arc {
                radius_m: 20.0,
                angle_deg: 90.0,
                turn: Turn::Left,
            },
            Piece::Straight { length_m: 150.0 },
            Piece::Arc {
                radius_m: 15.0,
                angle_deg: 90.0,
                turn: Turn::Right,
            },
            Piece::Straight { length_m: 100.0 },
        ],
        0.5,
    );
    pave(&mut hill, |_| (0.05f64.atan(), 0.0, 0.0, 1.0));
    for (label, track, start) in [
        ("hilly oval, flying", &oval, Start::Flying),
        ("5 % climb, standing", &hill, Start::Standing),
    ] {
        let lap = run(&car, track, start, 1e-3);
        let (drag, climb, kinetic) = work_j(&car, track, &lap);
        let energy_j = lap.summary.energy_kwh * 3.6e6;
        if track.closed {
            assert!(climb.abs() < 1e-6 * drag && kinetic.abs() < 1e-6 * drag);
        } else {
            let dz = track.elements.last().unwrap().road.z_end_m;
            assert!(rel(climb, car.mass_kg * car.gravity_mps2 * dz) < 1e-12);
            assert!(
                climb > 0.1 * drag,
                "{label}: climb {climb} J, drag {drag} J"
            );
        }
        let needed = kinetic + drag + climb;
        assert!(
            eta * energy_j >= needed * (1.0 - 1e-6),
            "{label}: η E = {} J < {needed} J (drag {drag}, climb {climb}, kinetic {kinetic})",
            eta * energy_j
        );
    }
}

// 6. The axle model on a road -----------------------------------------------------------

/// The axle model forced on the neutral car against the single mass on random 3-D tracks
/// (every term on every element, so no element is flat and every one is solved from the
/// axle model's equations), from both starts: the worst node gap (relative, with where)
/// and the worst lap-time gap (relative). `uphill` keeps every grade's size and makes it
/// climb.
pub fn axle_against_single_mass(uphill: bool) -> ((f64, String), (f64, String)) {
    let neutral = AxleModel::new(&car_file("tests/data/axle_my20_neutral.toml"));
    let single = PointMass::new(&my20());
    let mut rng = Rng::new(4242);
    let (mut node, mut lap) = ((0.0, String::new()), (0.0, String::new()));
    for i in 0..6 {
        let mut track = if i == 5 {
            shipped("oval")
        } else {
            random_track(&mut rng)
        };
        random_roads(&mut rng, &mut track, RoadMix::All);
        if uphill {
            for e in &mut track.elements {
                let r = e.road;
                e.road = Road::new(
                    r.grade_rad().abs(),
                    r.bank_rad(),
                    r.vertical_curvature_1pm(),
                    r.grip_factor(),
                )
                .at(r.z_end_m, r.sector);
            }
        }
        for start in [Start::Standing, Start::Flying] {
            let o = opts(start, 1e-6);
            let a = lapsim::simulate_with(&neutral, &track, &o).unwrap();
            let b = lapsim::simulate_with(&single, &track, &o).unwrap();
            let (va, vb) = (nodes(&a), nodes(&b));
            for (j, (x, y)) in va.iter().zip(&vb).enumerate() {
                let gap = (x - y).abs() / y.max(1.0);
                if gap > node.0 {
                    node = (gap, format!("track {i} {start:?} node {j}: {x} vs {y} m/s"));
                }
            }
            let (ta, tb) = (lap_time(&va, &track), lap_time(&vb, &track));
            if rel(ta, tb) > lap.0 {
                lap = (rel(ta, tb), format!("track {i} {start:?}: {ta} vs {tb} s"));
            }
        }
    }
    (node, lap)
}

#[test]
fn neutral_axle_keys_lap_an_uphill_three_dimensional_track_as_the_single_mass() {
    // Uphill only: on a downhill apex the axle model does not yet count the braking the
    // tyres need to hold a_x = 0 (road_pending.rs has the downhill case).
    // They agree to 2e-12 (the issue asks ~1e-6).
    let (node, lap) = axle_against_single_mass(true);
    assert!(node.0 < 1e-9, "{}", node.1);
    assert!(lap.0 < 1e-9, "{}", lap.1);
}

#[test]
fn a_rear_driven_car_climbing_a_steep_grade_carries_more_load_on_the_rear() {
    // Moments about the rear contact patch in the road's frame: gravity's share into the
    // road m g cos θ at the CoG, and the backward pull of gravity along the road
    // m g sin θ at CoG height h, like the inertia m a_x:
    //     F_zr = (1 − w_f) m g cos θ + (1 − a_b) k_L v² + (m (a_x + g sin θ) h + F_D h_D) / l
    //     F_zf = w_f m g cos θ + a_b k_L v² − (m (a_x + g sin θ) h + F_D h_D) / l
    // so at the same v and a_x the grade moves m g sin θ h / l to the rear (and the
    // cos θ takes a little off both).
    let car = car_file("tests/data/axle_ev_rwd.toml");
    let ch = car.chassis.clone().unwrap();
    let (m, g) = (car.mass_kg, car.gravity_mps2);
    let (l, h, wf) = (
        ch.wheelbase_m.unwrap(),
        ch.cg_height_m.unwrap(),
        ch.front_weight_fraction.unwrap(),
    );
    let (kd, kl) = k_drag_lift(&car);
    let (ab, hd) = (
        car.aero.front_downforce_fraction.unwrap(),
        car.aero.drag_height_m.unwrap(),
    );
    let loads = |v: f64, a_x: f64, theta: f64| {
        let transfer = (m * (a_x + g * theta.sin()) * h + kd * v * v * hd) / l;
        (
            wf * m * g * theta.cos() + ab * kl * v * v - transfer,
            (1.0 - wf) * m * g * theta.cos() + (1.0 - ab) * kl * v * v + transfer,
        )
    };
    let axle = AxleModel::new(&car);
    let theta = 0.15f64.atan();
    let road = Road::new(theta, 0.0, 0.0, 1.0);
    for (v, a_x) in [(5.0, 4.0), (15.0, 2.0), (25.0, 0.0)] {
        let (f, r) = axle.axle_loads_n(v, a_x, 0.0, &road);
        let (ef, er) = loads(v, a_x, theta);
        assert!(
            (f - ef).abs() < 1e-9 * m * g && (r - er).abs() < 1e-9 * m * g,
            "v {v} a_x {a_x}: ({f}, {r}) N vs ({ef}, {er}) N"
        );
        let (_, r_flat) = axle.axle_loads_n(v, a_x, 0.0, &Road::FLAT);
        let moved = m * g * theta.sin() * h / l + (1.0 - wf) * m * g * (theta.cos() - 1.0);
        assert!(((r - r_flat) - moved).abs() < 1e-9 * m * g);
        assert!(r > r_flat + 50.0, "{r} vs {r_flat}");
    }
    // And on a lap up a 15 % straight, every element's loads are those of its v and a_x.
    let mut track = build(vec![Piece::Straight { length_m: 150.0 }], 0.5);
    pave(&mut track, |_| (theta, 0.0, 0.0, 1.0));
    let lap = run(&car, &track, Start::Standing, 1e-6);
    for r in &lap.elements {
        let (ef, er) = loads(r.v_ave_mps, r.a_long_mps2, theta);
        assert!(
            (r.fz_front_n - ef).abs() < 1e-6 * m * g && (r.fz_rear_n - er).abs() < 1e-6 * m * g,
            "element {}: ({}, {}) N vs ({ef}, {er}) N",
            r.element,
            r.fz_front_n,
            r.fz_rear_n
        );
    }
}

#[test]
fn the_axle_model_corners_on_a_banked_circle_and_in_a_dip_as_each_axle_allows() {
    // The test EV (rear drive, linear tyres, load transfer) without aero or rolling, on a
    // circle of curvature k with bank φ and vertical curvature κ_v (never both), a_x = 0.
    // Every force acts at the CoG, so the normal force N and the in-plane lateral force
    // F_y = m a (Physics::plane) split as on the plane:
    //     N = m g cos φ + m v² (k sin φ + κ_v),   a = k v² cos φ − g sin φ,
    //     W_f = w_f N, W_r = (1 − w_f) N,   ΔF_i = c_i a (F_y at CoG height h:
    //     c_f = λ m h / t_f, c_r = (1 − λ) m h / t_r),
    // each axle's lateral potential b W_i + d (W_i²/2 + 2 ΔF_i²) (μ_y = b + d F per
    // wheel, as in axle_closed_forms.rs) must carry its share s_i m |a| (s_f = w_f), with
    // no wheel lifted. The corner speed is the first v from rest where an axle cannot,
    // found by bisection; no drive is needed (no drag, no rolling, no grade).
    let mut car = car_file("tests/data/axle_ev_rwd.toml");
    (car.aero.cda_m2, car.aero.cla_m2) = (0.0, 0.0);
    car.powertrain.rolling_resistance = Some(0.0);
    let ch = car.chassis.clone().unwrap();
    let (m, g) = (car.mass_kg, car.gravity_mps2);
    let (h, wf) = (ch.cg_height_m.unwrap(), ch.front_weight_fraction.unwrap());
    let lam = ch.roll_stiffness_front_fraction.unwrap();
    let (tf, tr) = (ch.track_front_m.unwrap(), ch.track_rear_m.unwrap());
    let t = &car.tire;
    let (mu_y, fz0, d) = (t.mu_y.unwrap(), t.fz0_n.unwrap(), t.dmu_y_dfz_1pn.unwrap());
    let b = mu_y - d * fz0;
    let r_m = 20.0;
    let mut speeds = Vec::new();
    for (label, left, phi, kv) in [
        ("flat", true, 0.0, 0.0),
        ("banked into", true, 10f64.to_radians(), 0.0),
        ("off-camber", false, 10f64.to_radians(), 0.0),
        ("dip", true, 0.0, 0.01),
        ("crest", true, 0.0, -0.01),
    ] {
        let mut track = circle(r_m, left);
        pave(&mut track, |_| (0.0, phi, kv, 1.0));
        let k = track.elements[0].curvature_1pm;
        let holds = |v: f64| {
            let v2 = v * v;
            let n = m * g * phi.cos() + m * v2 * (k * phi.sin() + kv);
            let a = k * v2 * phi.cos() - g * phi.sin();
            [(wf, lam * m * h / tf), (1.0 - wf, (1.0 - lam) * m * h / tr)]
                .iter()
                .all(|&(share, c)| {
                    let w = share * n;
                    let dz = c * a;
                    let potential = b * w + d * (0.5 * w * w + 2.0 * dz * dz);
                    dz.abs() <= 0.5 * w && share * m * a.abs() <= potential
                })
        };
        let mut v = 0.0;
        while holds(v + 0.05) {
            v += 0.05;
        }
        let exact = bisect(v, v + 0.05, holds);
        let axle = AxleModel::new(&car);
        let lap = lapsim::simulate_with(&axle, &track, &opts(Start::Flying, 1e-9)).unwrap();
        assert_steady(&format!("axle car, {label}"), &lap, exact, 1e-6);
        speeds.push(exact);
    }
    assert!(
        speeds[1] > speeds[0]
            && speeds[2] < speeds[0]
            && speeds[3] > speeds[0]
            && speeds[4] < speeds[0],
        "{speeds:?}"
    );
}

#[test]
fn a_crest_sharp_enough_to_lift_the_car_caps_its_speed_at_root_g_over_kappa_v() {
    // No aero: N = m (g + κ_v v²) vanishes at v² = g / |κ_v| (22.14 m/s over a 50 m
    // crest); with no grip there the car can neither turn, brake nor drive, and with no
    // drag it holds that speed. Before the crest it brakes on the flat at μ g.
    let car = no_aero();
    let (mu, g) = (car.tire.mu.unwrap(), car.gravity_mps2);
    let kv = -1.0 / 50.0;
    let mut track = build(vec![Piece::Straight { length_m: 250.0 }], 0.5);
    let on_crest = |i: usize| (300..360).contains(&i);
    pave(&mut track, |i| {
        (0.0, 0.0, if on_crest(i) { kv } else { 0.0 }, 1.0)
    });
    let lap = run(&car, &track, Start::Standing, 1e-9);
    let lift = (g / -kv).sqrt();
    for r in lap.elements.iter().filter(|r| on_crest(r.element)) {
        assert!(
            rel(r.v_ave_mps, lift) < 1e-9,
            "element {}: {} vs {lift} m/s",
            r.element,
            r.v_ave_mps
        );
    }
    let v = nodes(&lap);
    let s_crest = track.elements[299].end_distance_m;
    for (j, &v_j) in v.iter().enumerate().take(300).skip(270) {
        let s = s_crest - track.elements[j - 1].end_distance_m;
        let exact = (lift * lift + 2.0 * mu * g * s).sqrt();
        assert!(rel(v_j, exact) < 1e-9, "{s} m before: {v_j} vs {exact}");
    }
}

#[test]
fn a_rear_driven_launch_up_a_grade_is_traction_limited_with_its_load_transfer() {
    // Constant μ, no aero, no rolling. The rear tyres give μ F_zr = m a + m g sin θ with
    //     F_zr = (1 − w_f) m g cos θ + m (a + g sin θ) h / l,
    // so  a + g sin θ = μ (1 − w_f) g cos θ / (1 − μ h / l): the tyres push as hard as on
    // the flat but for cos θ (the load the grade moves back is the load the car's own
    // acceleration would have moved), and the grade takes its whole g sin θ:
    // a = a_flat cos θ − g sin θ. From rest v = √(2 a s) at every node until power binds
    // (η P = m (a + g sin θ) v).
    let mut c = car_file("tests/data/axle_ev_rwd.toml");
    (c.aero.cda_m2, c.aero.cla_m2) = (0.0, 0.0);
    c.powertrain.rolling_resistance = Some(0.0);
    c.tire.model = Some(lapsim::car::TireModelKind::Constant);
    c.tire.mu = Some(1.4);
    c.powertrain.torque_curve_nm = vec![[0.0, 400.0], [6500.0, 400.0]];
    let ch = c.chassis.clone().unwrap();
    let (mu, g, m) = (1.4, c.gravity_mps2, c.mass_kg);
    let (h, l, wf) = (
        ch.cg_height_m.unwrap(),
        ch.wheelbase_m.unwrap(),
        ch.front_weight_fraction.unwrap(),
    );
    let p = &c.powertrain;
    let motor_force = 400.0 * p.gear_ratio.unwrap() * p.efficiency / c.tire.radius_m;
    for grade_pct in [0.0f64, 10.0, 20.0] {
        let theta = (grade_pct / 100.0).atan();
        let tyres = mu * (1.0 - wf) * g * theta.cos() / (1.0 - mu * h / l);
        let a = tyres - g * theta.sin();
        // The motor (even through the rotating inertia) could push harder: the tyres limit.
        let inertia = p.rotating_inertia_kgm2.unwrap() / (c.tire.radius_m * c.tire.radius_m);
        assert!((motor_force - m * g * theta.sin()) / (m + inertia) > 1.2 * a);
        let v_power = p.max_power_kw * 1000.0 * p.efficiency / (m * tyres);
        let mut track = build(vec![Piece::Straight { length_m: 75.0 }], 0.5);
        pave(&mut track, |_| (theta, 0.0, 0.0, 1.0));
        let lap = lapsim::simulate_with(&AxleModel::new(&c), &track, &opts(Start::Standing, 1e-9))
            .unwrap();
        let mut checked = 0;
        for r in &lap.elements {
            let exact = (2.0 * a * r.distance_m).sqrt();
            if exact > 0.9 * v_power {
                break;
            }
            assert!(
                rel(r.v_out_mps, exact) < 1e-6,
                "{grade_pct} %: {} m: {} vs {exact} m/s (a = {a} m/s²)",
                r.distance_m,
                r.v_out_mps
            );
            checked += 1;
        }
        assert!(checked > 30, "{grade_pct} %: {checked}");
    }
}

// 7. A flat road spelled out ------------------------------------------------------------

#[test]
fn a_flat_road_spelled_out_gives_the_plane_lap() {
    let cars = [
        ("my20", my20()),
        ("rwd axle car", car_file("tests/data/axle_ev_rwd.toml")),
    ];
    for (car_name, car) in &cars {
        for name in ["autocross", "oval", "skidpad", "slalom"] {
            let plane = shipped(name);
            let mut spelled = plane.clone();
            let n = spelled.elements.len();
            for (i, e) in spelled.elements.iter_mut().enumerate() {
                e.road = Road::new(0.0, 0.0, 0.0, 1.0).at(0.0, (4 * i / n) as u32);
            }
            for start in [Start::Standing, Start::Flying] {
                let o = RunOptions {
                    solver: SolverOptions {
                        start,
                        ..Default::default()
                    },
                    ..Default::default()
                };
                let a = lapsim::simulate(car, &plane, &o).unwrap();
                let b = lapsim::simulate(car, &spelled, &o).unwrap();
                let (ta, tb) = (a.summary.lap_time_s, b.summary.lap_time_s);
                assert!(
                    rel(tb, ta) <= 1e-12,
                    "{car_name} on {name} {start:?}: {tb} vs {ta} s"
                );
                for (j, (x, y)) in nodes(&a).iter().zip(&nodes(&b)).enumerate() {
                    assert!(
                        (y - x).abs() <= 1e-12 * x.max(1.0),
                        "{car_name} on {name} {start:?} node {j}: {y} vs {x} m/s"
                    );
                }
            }
        }
    }
}
