//! The independent envelope of the axle model (`axle_physics.rs`: its own equations from
//! MODEL.md §8, every implicit value solved exactly) against `lapsim::simulate`, node by
//! node within 2 mm/s, on the shipped tracks and on random ones; and the envelope itself
//! reduced to the single-mass envelope on a neutral car (the two test solvers agree, so a
//! gap to the library is the library's).

use crate::axle_physics::AxleCar;
use crate::common::{my20, random_track, repo, shipped, Rng, SHIPPED_TRACKS};
use crate::envelope::{envelope_nodes, envelope_nodes_for, lap_time};
use lapsim::car::CarSpec;
use lapsim::input::load_car;
use lapsim::solver::{SolverOptions, Start};
use lapsim::track::Track;
use lapsim::RunOptions;

/// Node agreement the issue asks for, m/s: two solver step tolerances (1 mm/s each).
pub const NODE_TOL_MPS: f64 = 2e-3;

/// A car file of the repository, read and validated as `lapsim` reads it.
pub fn car(rel: &str) -> CarSpec {
    load_car(&repo(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// Node speeds (n + 1) of the library's lap: what `lapsim run` solves.
pub fn solver_nodes(car: &CarSpec, track: &Track, start: Start) -> Vec<f64> {
    let opts = RunOptions {
        solver: SolverOptions {
            start,
            ..Default::default()
        },
        ..Default::default()
    };
    let lap = lapsim::simulate(car, track, &opts).unwrap();
    let mut v: Vec<f64> = lap.elements.iter().map(|e| e.v_in_mps).collect();
    v.push(lap.elements.last().unwrap().v_out_mps);
    v
}

/// The largest node difference and where.
pub fn worst_gap(a: &[f64], b: &[f64]) -> (f64, usize) {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .enumerate()
        .fold((0.0, 0), |(w, at), (j, (x, y))| {
            if (x - y).abs() > w {
                ((x - y).abs(), j)
            } else {
                (w, at)
            }
        })
}

/// How the library's lap compares with the axle envelope: the largest node gap (m/s),
/// where, and the lap times.
pub struct Gap {
    pub label: String,
    pub worst_mps: f64,
    pub node: usize,
    pub ours: Vec<f64>,
    pub theirs: Vec<f64>,
    car: CarSpec,
}

impl Gap {
    fn new(label: String, car: &CarSpec, track: &Track, start: Start) -> Gap {
        let ours = solver_nodes(car, track, start);
        let theirs = envelope_nodes_for(&AxleCar::new(car), track, start);
        let (worst_mps, node) = worst_gap(&ours, &theirs);
        Gap {
            label,
            worst_mps,
            node,
            ours,
            theirs,
            car: car.clone(),
        }
    }
    /// The gap, the node, both speeds; then where it starts (the first node off by more
    /// than half the tolerance) and, on the elements before and after it and the worst
    /// node, each limit as the library's model (`AxleModel`, through `VehicleModel`) and
    /// the envelope give it at the envelope's average speed.
    fn describe(&self, track: &Track) -> String {
        use lapsim::vehicle::VehicleModel;
        let mut out = format!(
            "{}: {:.2e} m/s at node {}: solver {:.6}, envelope {:.6} m/s; lap {:.5} vs {:.5} s",
            self.label,
            self.worst_mps,
            self.node,
            self.ours[self.node],
            self.theirs[self.node],
            lap_time(&self.ours, track),
            lap_time(&self.theirs, track)
        );
        let first = (0..self.ours.len())
            .find(|&j| (self.ours[j] - self.theirs[j]).abs() > 0.5 * NODE_TOL_MPS)
            .unwrap_or(self.node);
        let lib = lapsim::vehicle::AxleModel::new(&self.car);
        let env = AxleCar::new(&self.car);
        let m = self.car.mass_kg;
        out += &format!(
            "\n  from node {first}: solver {:.6}, envelope {:.6} m/s",
            self.ours[first], self.theirs[first]
        );
        let last = track.elements.len() - 1;
        let mut near: Vec<usize> = [first.saturating_sub(1), first, self.node.saturating_sub(1)]
            .into_iter()
            .chain([self.node])
            .map(|e| e.min(last))
            .collect();
        near.dedup();
        for e in near {
            let k = track.elements[e].curvature_1pm;
            let v = 0.5 * (self.theirs[e] + self.theirs[e + 1]);
            out += &format!(
                "\n  element {e} (curvature {k:.5} 1/m) at v_ave {v:.5} m/s: apex {:.6} vs {:.6} \
                 m/s, a_max {:.6} vs {:.6}, a_min {:.6} vs {:.6} m/s² (library vs envelope); \
                 library gear {:?}",
                lib.element_cap_mps(k, &lapsim::track::Road::FLAT),
                env.apex(k),
                lib.accel_force_n(v, k, &lapsim::track::Road::FLAT) / m,
                env.accel_at(v, v * v * k.abs()),
                -lib.brake_force_n(v, k, &lapsim::track::Road::FLAT) / m,
                env.brake_at(v, v * v * k.abs()),
                lib.gear_and_rpm(v),
            );
        }
        out
    }
}

/// Every case agrees within [`NODE_TOL_MPS`] at every node and on lap time to 0.1 %;
/// the failures listed together.
fn assert_all_agree(cases: Vec<(Gap, Track)>) {
    assert_all_within(cases, NODE_TOL_MPS, 1e-3)
}

/// Every case agrees within `node_mps` at every node and on lap time to `lap_rel`.
fn assert_all_within(cases: Vec<(Gap, Track)>, node_mps: f64, lap_rel: f64) {
    let ok = |g: &Gap, t: &Track| {
        g.worst_mps < node_mps
            && crate::common::rel(lap_time(&g.ours, t), lap_time(&g.theirs, t)) < lap_rel
    };
    let bad: Vec<String> = cases
        .iter()
        .filter(|(g, t)| !ok(g, t))
        .map(|(g, t)| g.describe(t))
        .collect();
    assert!(
        bad.is_empty(),
        "{} cases disagree:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

/// The cars of the 2 mm/s agreement tests, the three shipped cars: the thesis car (solved
/// by the library as the single mass, by the envelope with the axle equations) and the two
/// shipped axle cars (rear drive, linear tyres, fixed bias, inertia, rolling; the engine
/// car with six gears and a shift time).
fn axle_cars() -> Vec<(&'static str, CarSpec)> {
    vec![
        ("my20", my20()),
        ("ev_rwd", car("cars/ev_rwd.toml")),
        ("ice_4cyl", car("cars/ice_4cyl.toml")),
    ]
}

/// Two harder test cars: an engine car with ideal brakes and another torque curve, and
/// the shipped EV on magic-formula front tyres (the shipped .tir), exponent 1.8, all-wheel
/// drive and a bias behind the ideal split. On both the load transfer near an axle's
/// lateral saturation has several equilibria (the traction balance has three roots at
/// some states: 0.10, 0.26 and 1.66 m/s²), and "the first one reached from a = 0" jumps
/// as a_y grows. The table holds the exact first root at its grid points but interpolates
/// across such a jump, so a node driven at that state can differ by more than the 2 mm/s
/// of the shipped cars: measured at most 6.0 mm/s (test 600 cc, random track 6), and the
/// lap times within 2e-5.
fn harder_cars() -> Vec<(&'static str, CarSpec)> {
    vec![
        ("test 600 cc", car("tests/data/axle_ice_4cyl.toml")),
        ("magic formula AWD", car("tests/data/axle_ev_mf_front.toml")),
    ]
}

/// Node gap the harder cars are held to, m/s (their worst, 6.0 mm/s, with a margin).
const HARDER_NODE_TOL_MPS: f64 = 1e-2;

#[test]
fn the_envelope_agrees_on_cars_with_several_load_transfer_equilibria_within_a_centimetre_a_second()
{
    let mut cases = Vec::new();
    let mut rng = Rng::new(1616);
    for (car_name, car) in harder_cars() {
        for name in SHIPPED_TRACKS {
            let track = shipped(name);
            for start in [Start::Standing, Start::Flying] {
                let label = format!("{car_name} on {name} {start:?}");
                cases.push((Gap::new(label, &car, &track, start), track.clone()));
            }
        }
        for i in 0..6 {
            let track = random_track(&mut rng);
            let start = if i % 2 == 0 {
                Start::Standing
            } else {
                Start::Flying
            };
            let label = format!("{car_name}, random track {i} {start:?}");
            cases.push((Gap::new(label, &car, &track, start), track));
        }
    }
    assert_all_within(cases, HARDER_NODE_TOL_MPS, 1e-4);
}

#[test]
fn the_axle_envelope_is_the_single_mass_envelope_on_a_neutral_car() {
    // Both test solvers, on the car written with neutral axle keys: the axle equations
    // (four wheels, shares, bracket, fixed points, scanned apex) collapse to the friction
    // circle. A check of this file, independent of the library.
    let neutral = car("tests/data/axle_my20_neutral_front.toml");
    for name in ["skidpad", "u_turn_variable", "slalom", "oval"] {
        let track = shipped(name);
        for start in [Start::Standing, Start::Flying] {
            let single = envelope_nodes(&my20(), &track, start);
            let axle = envelope_nodes_for(&AxleCar::new(&neutral), &track, start);
            let (gap, at) = worst_gap(&single, &axle);
            assert!(
                gap < 1e-6,
                "{name} {start:?}: node {at}: single mass {} m/s, axle {} m/s",
                single[at],
                axle[at]
            );
        }
    }
}

#[test]
fn the_axle_envelope_agrees_with_the_solver_on_every_shipped_track() {
    let mut cases = Vec::new();
    for (car_name, car) in axle_cars() {
        for name in SHIPPED_TRACKS {
            let track = shipped(name);
            for start in [Start::Standing, Start::Flying] {
                let label = format!("{car_name} on {name} {start:?}");
                cases.push((Gap::new(label, &car, &track, start), track.clone()));
            }
        }
    }
    assert_all_agree(cases);
}

#[test]
fn the_axle_envelope_agrees_with_the_solver_on_random_tracks() {
    // The axle cars only: the single mass has its own 40 random tracks (envelope.rs).
    let cars: Vec<_> = axle_cars().into_iter().skip(1).collect();
    let mut rng = Rng::new(1616);
    let mut cases = Vec::new();
    for i in 0..12 {
        let track = random_track(&mut rng);
        let (car_name, car) = &cars[i % cars.len()];
        let start = if i % 2 == 0 {
            Start::Standing
        } else {
            Start::Flying
        };
        let label = format!("{car_name}, random track {i} {start:?}");
        cases.push((Gap::new(label, car, &track, start), track));
    }
    assert_all_agree(cases);
}
