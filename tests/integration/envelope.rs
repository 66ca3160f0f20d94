//! A second solver, written only for the tests: the plain global forward/backward
//! envelope on the same elements, with the car's physics written out again from the car
//! file (not through the library's vehicle model) and every implicit step and apex speed
//! solved by bisection. It shares nothing with the segment solver but the geometry.

use crate::common::{my20, random_track, rel, shipped, Rng, SHIPPED_TRACKS};
use lapsim::car::CarSpec;
use lapsim::solver::{SolverOptions, Start};
use lapsim::track::Track;
use lapsim::RunOptions;

struct Physics {
    m: f64,
    g: f64,
    mu: f64,
    kd: f64,
    kl: f64,
    torque_force_n: f64,
    wheel_power_w: f64,
    v_max: f64,
}

impl Physics {
    fn new(car: &CarSpec) -> Self {
        let p = &car.powertrain;
        // The shipped car's torque curve is flat.
        assert!(p
            .torque_curve_nm
            .iter()
            .all(|t| t[1] == p.torque_curve_nm[0][1]));
        Physics {
            m: car.mass_kg,
            g: car.gravity_mps2,
            mu: car.tire.mu,
            kd: 0.5 * car.aero.air_density_kgpm3 * car.aero.cda_m2,
            kl: 0.5 * car.aero.air_density_kgpm3 * car.aero.cla_m2,
            torque_force_n: p.torque_curve_nm[0][1] * p.gear_ratio * p.efficiency
                / car.tire.radius_m,
            wheel_power_w: p.max_power_kw * 1000.0 * p.efficiency,
            v_max: p.max_rpm / 60.0 * 2.0 * std::f64::consts::PI * car.tire.radius_m / p.gear_ratio,
        }
    }
    fn spare_grip(&self, v: f64, k: f64) -> f64 {
        let t = self.mu * (self.m * self.g + self.kl * v * v);
        let c = self.m * v * v * k.abs();
        (t * t - c * c).max(0.0).sqrt()
    }
    fn accel(&self, v: f64, k: f64) -> f64 {
        let motor = if v > 0.0 {
            self.torque_force_n.min(self.wheel_power_w / v)
        } else {
            self.torque_force_n
        };
        (self.spare_grip(v, k).min(motor) - self.kd * v * v) / self.m
    }
    fn decel(&self, v: f64, k: f64) -> f64 {
        (self.spare_grip(v, k) + self.kd * v * v) / self.m
    }
    /// Highest steady speed on curvature k, by bisection on the force balance.
    fn limit(&self, k: f64) -> f64 {
        let holds = |v: f64| {
            let t = self.mu * (self.m * self.g + self.kl * v * v);
            (self.m * v * v * k.abs()).hypot(self.kd * v * v) <= t
        };
        if holds(self.v_max) {
            return self.v_max;
        }
        let (mut lo, mut hi) = (0.0, self.v_max);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if holds(mid) {
                lo = mid
            } else {
                hi = mid
            }
        }
        lo
    }
}

/// x with x² = v² + 2 d a((v + x)/2), by bisection.
fn step(v: f64, d: f64, a: impl Fn(f64) -> f64) -> f64 {
    let f = |x: f64| (v * v + 2.0 * d * a(0.5 * (v + x))).max(0.0).sqrt() - x;
    let (mut lo, mut hi) = (0.0, v + 50.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) >= 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

/// Node speeds of the greatest profile over `curv`/`len` elements, from `v0` at the
/// first node, open at the end.
fn envelope_nodes(p: &Physics, curv: &[f64], len: &[f64], v0: f64) -> Vec<f64> {
    let n = curv.len();
    let lim: Vec<f64> = curv.iter().map(|&k| p.limit(k)).collect();
    let node = |j: usize| {
        let a = if j > 0 { lim[j - 1] } else { f64::INFINITY };
        let b = if j < n { lim[j] } else { f64::INFINITY };
        a.min(b)
    };
    let mut fwd = vec![v0.min(node(0))];
    for e in 0..n {
        fwd.push(step(fwd[e], len[e], |v| p.accel(v, curv[e])).min(node(e + 1)));
    }
    let mut bwd = vec![node(n); n + 1];
    for e in (0..n).rev() {
        bwd[e] = step(bwd[e + 1], len[e], |v| p.decel(v, curv[e])).min(node(e));
    }
    fwd.iter().zip(&bwd).map(|(a, b)| a.min(*b)).collect()
}

fn time(nodes: &[f64], len: &[f64]) -> f64 {
    len.iter()
        .enumerate()
        .map(|(e, d)| d / (0.5 * (nodes[e] + nodes[e + 1])))
        .sum()
}

/// Lap time by the envelope: open tracks from the start speed; a flying lap on a circuit
/// as the middle of three laps driven in a row.
pub fn envelope_lap_time(car: &CarSpec, track: &Track, start: Start) -> f64 {
    let p = Physics::new(car);
    let curv: Vec<f64> = track.elements.iter().map(|e| e.curvature_1pm).collect();
    let len: Vec<f64> = track.elements.iter().map(|e| e.length_m).collect();
    match (start, track.closed) {
        (Start::Standing, _) => time(&envelope_nodes(&p, &curv, &len, 0.0), &len),
        (Start::Flying, false) => time(&envelope_nodes(&p, &curv, &len, f64::INFINITY), &len),
        (Start::Flying, true) => {
            let n = curv.len();
            let c3: Vec<f64> = curv.iter().cycle().take(3 * n).copied().collect();
            let l3: Vec<f64> = len.iter().cycle().take(3 * n).copied().collect();
            let nodes = envelope_nodes(&p, &c3, &l3, 0.0);
            time(&nodes[n..=2 * n], &len)
        }
    }
}

fn solver_lap_time(car: &CarSpec, track: &Track, start: Start) -> f64 {
    let opts = RunOptions {
        solver: SolverOptions {
            start,
            ..Default::default()
        },
        ..Default::default()
    };
    lapsim::simulate(car, track, &opts)
        .unwrap()
        .summary
        .lap_time_s
}

#[test]
fn the_envelope_agrees_with_the_segment_solver_on_every_shipped_track() {
    let car = my20();
    for name in SHIPPED_TRACKS {
        let track = shipped(name);
        for start in [Start::Standing, Start::Flying] {
            let ours = solver_lap_time(&car, &track, start);
            let theirs = envelope_lap_time(&car, &track, start);
            assert!(
                rel(ours, theirs) < 1e-3,
                "{name} {start:?}: solver {ours} s, envelope {theirs} s"
            );
        }
    }
}

#[test]
fn the_envelope_agrees_with_the_segment_solver_on_random_tracks() {
    let car = my20();
    let mut rng = Rng::new(2020);
    for i in 0..40 {
        let track = random_track(&mut rng);
        let start = if i % 2 == 0 {
            Start::Standing
        } else {
            Start::Flying
        };
        let ours = solver_lap_time(&car, &track, start);
        let theirs = envelope_lap_time(&car, &track, start);
        assert!(
            rel(ours, theirs) < 1e-3,
            "random track {i}: solver {ours} s, envelope {theirs} s"
        );
    }
}
