//! A second solver, written only for the tests: the plain global forward/backward
//! envelope on the same elements, with the car's physics written out again from the car
//! file (not through the library's vehicle model) and every implicit step, apex speed and
//! holding speed solved by bisection. On a circuit the envelope is taken around the ring,
//! sweeping until nothing changes. It shares nothing with the segment solver but the
//! geometry, and is compared node by node.
//!
//! On a road (issue 17) the single mass's physics is derived here again, in the road's
//! plane (see [`Physics::plane`]): the grade, the banking, the vertical curvature and the
//! grip factor are read from each element as data; every force is written out below.

use crate::common::{my20, random_roads, random_track, rel, shipped, Rng, RoadMix, SHIPPED_TRACKS};
use lapsim::car::CarSpec;
use lapsim::solver::{SolverOptions, Start};
use lapsim::track::{Road, Track};
use lapsim::RunOptions;

/// The road under an element as the tests' physics reads it: the element's grade θ (rad,
/// positive uphill), bank φ (rad, positive where the road falls to the driver's left),
/// vertical curvature κ_v (1/m, positive in a dip) and grip factor f. Only the numbers are
/// taken from the library's [`Road`]; the forces they make are derived in [`Physics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    pub grade_rad: f64,
    pub bank_rad: f64,
    pub kv_1pm: f64,
    pub grip: f64,
}

impl Ground {
    /// Level, unbanked, full grip.
    pub const FLAT: Ground = Ground {
        grade_rad: 0.0,
        bank_rad: 0.0,
        kv_1pm: 0.0,
        grip: 1.0,
    };
    pub fn of(road: &Road) -> Ground {
        Ground {
            grade_rad: road.grade_rad(),
            bank_rad: road.bank_rad(),
            kv_1pm: road.vertical_curvature_1pm(),
            grip: road.grip_factor(),
        }
    }
    pub fn is_flat(&self) -> bool {
        *self == Ground::FLAT
    }
    fn key(&self) -> [u64; 4] {
        [
            self.grade_rad.to_bits(),
            self.bank_rad.to_bits(),
            self.kv_1pm.to_bits(),
            self.grip.to_bits(),
        ]
    }
}

/// The car's physics written out again from the car file (also used by invariants.rs to
/// bound the solver's forces independently of the library's vehicle model).
pub struct Physics {
    pub m: f64,
    pub g: f64,
    pub mu: f64,
    pub kd: f64,
    pub kl: f64,
    /// The torque curve as (road speed m/s, drive force at the tyre N), linear between
    /// points and held beyond them.
    torque_force: Vec<(f64, f64)>,
    wheel_power_w: f64,
    pub v_max: f64,
}

pub fn bisect(mut lo: f64, mut hi: f64, holds: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

impl Physics {
    pub fn new(car: &CarSpec) -> Self {
        let p = &car.powertrain;
        let rpm_to_mps =
            2.0 * std::f64::consts::PI * car.tire.radius_m / (60.0 * p.gear_ratio.unwrap());
        Physics {
            m: car.mass_kg,
            g: car.gravity_mps2,
            mu: car.tire.mu.unwrap(),
            kd: 0.5 * car.aero.air_density_kgpm3 * car.aero.cda_m2,
            kl: 0.5 * car.aero.air_density_kgpm3 * car.aero.cla_m2,
            torque_force: p
                .torque_curve_nm
                .iter()
                .map(|t| {
                    (
                        t[0] * rpm_to_mps,
                        t[1] * p.gear_ratio.unwrap() * p.efficiency / car.tire.radius_m,
                    )
                })
                .collect(),
            wheel_power_w: p.max_power_kw * 1000.0 * p.efficiency,
            v_max: p.max_rpm / 60.0 * 2.0 * std::f64::consts::PI * car.tire.radius_m
                / p.gear_ratio.unwrap(),
        }
    }
    /// The friction circle's radius at v, N.
    pub fn grip(&self, v: f64) -> f64 {
        self.mu * (self.m * self.g + self.kl * v * v)
    }
    /// The torque curve's drive force at v, N.
    fn torque_force_n(&self, v: f64) -> f64 {
        let c = &self.torque_force;
        let i = c.iter().position(|p| p.0 >= v).unwrap_or(c.len());
        if i == 0 {
            c[0].1
        } else if i == c.len() {
            c[c.len() - 1].1
        } else {
            let (a, b) = (c[i - 1], c[i]);
            a.1 + (v - a.0) / (b.0 - a.0) * (b.1 - a.1)
        }
    }
    /// Grip left for driving or braking after turning on curvature k at v, N.
    pub fn spare_grip(&self, v: f64, k: f64) -> f64 {
        let t = self.grip(v);
        let c = self.m * v * v * k.abs();
        (t * t - c * c).max(0.0).sqrt()
    }
    /// The motor's drive force at the tyres at v, N: the torque curve or the power, the
    /// lower.
    pub fn motor(&self, v: f64) -> f64 {
        if v > 0.0 {
            self.torque_force_n(v).min(self.wheel_power_w / v)
        } else {
            self.torque_force_n(v)
        }
    }
    /// The tyre force at full throttle (before drag), N: grip left or motor, the lower.
    pub fn drive(&self, v: f64, k: f64) -> f64 {
        self.spare_grip(v, k).min(self.motor(v))
    }
    fn accel(&self, v: f64, k: f64) -> f64 {
        (self.drive(v, k) - self.kd * v * v) / self.m
    }
    fn decel(&self, v: f64, k: f64) -> f64 {
        (self.spare_grip(v, k) + self.kd * v * v) / self.m
    }
    /// The tyres' normal load N and lateral force F_y (positive toward the left, in the
    /// road's plane) at speed v on horizontal curvature k (signed, positive left) on `gr`,
    /// N. Derivation (not the library's): the car follows a path whose unit tangent t is
    /// inclined by θ; with h the horizontal unit vector to the left and u = the unit normal
    /// to t in the vertical plane (upward), the path's acceleration at a_x = 0 is
    /// v² (k h + κ_v u) — k is the horizontal curvature per road length (v² k horizontal),
    /// κ_v = dθ/ds. The road is banked by rotating about t: its normal n = sin φ h + cos φ u
    /// and its in-plane lateral l = cos φ h − sin φ u (a positive φ lowers the left).
    /// Gravity −g ẑ with ẑ = sin θ t + cos θ u. Newton along n and l (downforce k_L v² along
    /// −n on the tyres):
    ///     N   = m g cos θ cos φ + m v² (k sin φ + κ_v cos φ) + k_L v²
    ///     F_y = m v² (k cos φ − κ_v sin φ) − m g cos θ sin φ
    /// and along t the tyres push F_x = m a_x + drag + m g sin θ.
    pub fn plane(&self, v: f64, k: f64, gr: &Ground) -> (f64, f64) {
        let ct = gr.grade_rad.cos();
        let (sp, cp) = gr.bank_rad.sin_cos();
        let v2 = v * v;
        let n = self.m * self.g * ct * cp + self.m * v2 * (k * sp + gr.kv_1pm * cp) + self.kl * v2;
        let fy = self.m * v2 * (k * cp - gr.kv_1pm * sp) - self.m * self.g * ct * sp;
        (n, fy)
    }
    /// Gravity's pull against the car along the road, m g sin θ, N.
    pub fn grade_n(&self, gr: &Ground) -> f64 {
        self.m * self.g * gr.grade_rad.sin()
    }
    /// The friction circle's radius on a road, μ f N (0 where the car lifts), N.
    pub fn grip_on(&self, v: f64, k: f64, gr: &Ground) -> f64 {
        self.mu * gr.grip * self.plane(v, k, gr).0.max(0.0)
    }
    /// Grip left for driving or braking on a road after the lateral force, N.
    pub fn spare_grip_on(&self, v: f64, k: f64, gr: &Ground) -> f64 {
        let t = self.grip_on(v, k, gr);
        let fy = self.plane(v, k, gr).1;
        (t * t - fy * fy).max(0.0).sqrt()
    }
    /// The tyre force at full throttle on a road (before drag and grade), N.
    pub fn drive_on(&self, v: f64, k: f64, gr: &Ground) -> f64 {
        self.spare_grip_on(v, k, gr).min(self.motor(v))
    }
    fn accel_road(&self, v: f64, k: f64, gr: &Ground) -> f64 {
        (self.drive_on(v, k, gr) - self.kd * v * v - self.grade_n(gr)) / self.m
    }
    fn decel_road(&self, v: f64, k: f64, gr: &Ground) -> f64 {
        (self.spare_grip_on(v, k, gr) + self.kd * v * v + self.grade_n(gr)) / self.m
    }
    /// Whether speed v can be held on a road (a_x = 0): the grip circle covers the lateral
    /// force and drag plus the grade's pull.
    pub fn holds_on(&self, v: f64, k: f64, gr: &Ground) -> bool {
        let (n, fy) = self.plane(v, k, gr);
        n >= 0.0 && fy.hypot(self.kd * v * v + self.grade_n(gr)) <= self.mu * gr.grip * n
    }
    /// Highest steady speed on curvature k on a road: the first speed, from standstill up,
    /// that cannot be held (scanned in 0.05 m/s steps, then bisected), or the rpm cap.
    pub fn limit_on(&self, k: f64, gr: &Ground) -> f64 {
        if gr.is_flat() {
            return self.limit(k);
        }
        let step = 0.05;
        let mut v = 0.0;
        while v < self.v_max {
            let next = (v + step).min(self.v_max);
            if !self.holds_on(next, k, gr) {
                return bisect(v, next, |x| self.holds_on(x, k, gr));
            }
            v = next;
        }
        self.v_max
    }
    /// Highest steady speed on curvature k, by bisection on the force balance.
    pub fn limit(&self, k: f64) -> f64 {
        let holds = |v: f64| {
            let t = self.mu * (self.m * self.g + self.kl * v * v);
            (self.m * v * v * k.abs()).hypot(self.kd * v * v) <= t
        };
        if holds(self.v_max) {
            self.v_max
        } else {
            bisect(0.0, self.v_max, holds)
        }
    }
}

/// What the envelope needs of a car (the single mass here, the axle model in
/// `axle_physics.rs`): its limits at a speed and curvature, written out independently.
pub trait EnvelopeCar {
    /// Acceleration at full throttle at `v` on curvature `k`, m/s² (negative where drag
    /// outgrows the drive).
    fn accel(&self, v: f64, k: f64) -> f64;
    /// Deceleration at full braking, m/s² (positive).
    fn decel(&self, v: f64, k: f64) -> f64;
    /// Speed limit of an element of curvature `k` (apex speed, speed cap), m/s.
    fn limit(&self, k: f64) -> f64;
    /// [`EnvelopeCar::accel`] on a road (a car that knows only the plane refuses others).
    fn accel_on(&self, v: f64, k: f64, gr: &Ground) -> f64 {
        assert!(
            gr.is_flat(),
            "this envelope car is only driven on flat roads"
        );
        self.accel(v, k)
    }
    /// [`EnvelopeCar::decel`] on a road.
    fn decel_on(&self, v: f64, k: f64, gr: &Ground) -> f64 {
        assert!(
            gr.is_flat(),
            "this envelope car is only driven on flat roads"
        );
        self.decel(v, k)
    }
    /// [`EnvelopeCar::limit`] on a road.
    fn limit_on(&self, k: f64, gr: &Ground) -> f64 {
        assert!(
            gr.is_flat(),
            "this envelope car is only driven on flat roads"
        );
        self.limit(k)
    }
    /// The distance step: x with x² = v² + 2 d a((v + x)/2).
    fn step(&self, v: f64, d: f64, a: impl Fn(f64) -> f64) -> f64 {
        step(v, d, a)
    }
    /// Highest speed full throttle holds on curvature k on a road.
    fn holding(&self, k: f64, gr: &Ground) -> f64 {
        let lim = self.limit_on(k, gr);
        if self.accel_on(lim, k, gr) >= 0.0 {
            lim
        } else {
            bisect(0.0, lim, |v| self.accel_on(v, k, gr) >= 0.0)
        }
    }
    /// Changes made after the envelope (the axle model's gear shifts); none here.
    fn after(&self, _lap: &Lap, _nodes: &mut [f64]) {}
}

impl EnvelopeCar for Physics {
    fn accel(&self, v: f64, k: f64) -> f64 {
        Physics::accel(self, v, k)
    }
    fn decel(&self, v: f64, k: f64) -> f64 {
        Physics::decel(self, v, k)
    }
    fn limit(&self, k: f64) -> f64 {
        Physics::limit(self, k)
    }
    fn accel_on(&self, v: f64, k: f64, gr: &Ground) -> f64 {
        if gr.is_flat() {
            Physics::accel(self, v, k)
        } else {
            self.accel_road(v, k, gr)
        }
    }
    fn decel_on(&self, v: f64, k: f64, gr: &Ground) -> f64 {
        if gr.is_flat() {
            Physics::decel(self, v, k)
        } else {
            self.decel_road(v, k, gr)
        }
    }
    fn limit_on(&self, k: f64, gr: &Ground) -> f64 {
        Physics::limit_on(self, k, gr)
    }
}

/// x with x² = v² + 2 d a((v + x)/2), by bisection.
pub fn step(v: f64, d: f64, a: impl Fn(f64) -> f64) -> f64 {
    bisect(0.0, v + 50.0, |x| {
        (v * v + 2.0 * d * a(0.5 * (v + x))).max(0.0).sqrt() >= x
    })
}

/// The elements as the envelope sees them.
pub struct Lap {
    /// Curvature of each element, 1/m.
    pub curv: Vec<f64>,
    /// Length of each element, m.
    pub len: Vec<f64>,
    /// The road under each element.
    pub ground: Vec<Ground>,
    /// Speed limit of each node (n + 1 nodes).
    pub cap: Vec<f64>,
}

impl Lap {
    fn new(p: &impl EnvelopeCar, track: &Track) -> Lap {
        let curv: Vec<f64> = track.elements.iter().map(|e| e.curvature_1pm).collect();
        let len: Vec<f64> = track.elements.iter().map(|e| e.length_m).collect();
        let ground: Vec<Ground> = track.elements.iter().map(|e| Ground::of(&e.road)).collect();
        // One limit per distinct curvature and road (an arc's elements share theirs); on a
        // flat road the sign of the curvature does not matter.
        let mut known = std::collections::HashMap::new();
        let lim: Vec<f64> = curv
            .iter()
            .zip(&ground)
            .map(|(&k, gr)| {
                let kk = if gr.is_flat() { k.abs() } else { k };
                *known
                    .entry((kk.to_bits(), gr.key()))
                    .or_insert_with(|| p.limit_on(k, gr))
            })
            .collect();
        let n = lim.len();
        let mut cap: Vec<f64> = (0..=n)
            .map(|j| {
                let before = if j > 0 { lim[j - 1] } else { f64::INFINITY };
                before.min(*lim.get(j).unwrap_or(&f64::INFINITY))
            })
            .collect();
        if track.closed {
            let wrap = cap[0].min(cap[n]);
            (cap[0], cap[n]) = (wrap, wrap);
        }
        Lap {
            curv,
            len,
            ground,
            cap,
        }
    }

    fn open(&self, p: &impl EnvelopeCar, v0: f64) -> Vec<f64> {
        let n = self.len.len();
        let mut fwd = vec![v0.min(self.cap[0])];
        for e in 0..n {
            fwd.push(
                p.step(fwd[e], self.len[e], |v| {
                    p.accel_on(v, self.curv[e], &self.ground[e])
                })
                .min(self.cap[e + 1]),
            );
        }
        let mut bwd = self.cap.clone();
        for e in (0..n).rev() {
            bwd[e] = p
                .step(bwd[e + 1], self.len[e], |v| {
                    p.decel_on(v, self.curv[e], &self.ground[e])
                })
                .min(self.cap[e]);
        }
        fwd.iter().zip(&bwd).map(|(a, b)| a.min(*b)).collect()
    }

    /// Forward and backward envelopes around the ring, each swept until it settles.
    fn ring(&self, p: &impl EnvelopeCar) -> Vec<f64> {
        let n = self.len.len();
        let (mut fwd, mut bwd) = (self.cap[..n].to_vec(), self.cap[..n].to_vec());
        for _ in 0..5000 {
            let mut change = 0.0_f64;
            for e in 0..n {
                let to = (e + 1) % n;
                let cand = p
                    .step(fwd[e], self.len[e], |v| {
                        p.accel_on(v, self.curv[e], &self.ground[e])
                    })
                    .min(self.cap[to]);
                change = change.max(fwd[to] - cand);
                fwd[to] = fwd[to].min(cand);
            }
            for e in (0..n).rev() {
                let from = (e + 1) % n;
                let cand = p
                    .step(bwd[from], self.len[e], |v| {
                        p.decel_on(v, self.curv[e], &self.ground[e])
                    })
                    .min(self.cap[e]);
                change = change.max(bwd[e] - cand);
                bwd[e] = bwd[e].min(cand);
            }
            if change < 1e-9 {
                break;
            }
        }
        let mut v: Vec<f64> = fwd.iter().zip(&bwd).map(|(a, b)| a.min(*b)).collect();
        v.push(v[0]);
        v
    }
}

/// Node speeds by the envelope for a start mode.
pub fn envelope_nodes(car: &CarSpec, track: &Track, start: Start) -> Vec<f64> {
    envelope_nodes_for(&Physics::new(car), track, start)
}

/// Node speeds by the envelope for any [`EnvelopeCar`], its [`EnvelopeCar::after`] applied.
pub fn envelope_nodes_for(p: &impl EnvelopeCar, track: &Track, start: Start) -> Vec<f64> {
    let lap = Lap::new(p, track);
    let mut nodes = match (start, track.closed) {
        (Start::Standing, _) => lap.open(p, 0.0),
        (Start::Flying, false) => lap.open(p, p.holding(lap.curv[0], &lap.ground[0])),
        (Start::Flying, true) => lap.ring(p),
    };
    p.after(&lap, &mut nodes);
    nodes
}

pub fn lap_time(nodes: &[f64], track: &Track) -> f64 {
    track
        .elements
        .iter()
        .enumerate()
        .map(|(e, el)| 2.0 * el.length_m / (nodes[e] + nodes[e + 1]))
        .sum()
}

/// Solver and envelope agree at every node within 2 tolerances, and on lap time to 0.1 %.
fn assert_agree(label: &str, car: &CarSpec, track: &Track, start: Start) {
    let opts = RunOptions {
        solver: SolverOptions {
            start,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut segments = lapsim::segment::split(track, &opts.segment);
    lapsim::vision::mark_apexes(track, &mut segments);
    let vehicle = lapsim::vehicle::PointMass::new(car);
    let ours = lapsim::solver::solve(track, &segments, &vehicle, &opts.solver)
        .unwrap()
        .v_mps;
    let theirs = envelope_nodes(car, track, start);
    let (worst, at) =
        ours.iter()
            .zip(&theirs)
            .enumerate()
            .fold((0.0, 0), |(w, at), (j, (a, b))| {
                if (a - b).abs() > w {
                    ((a - b).abs(), j)
                } else {
                    (w, at)
                }
            });
    assert!(
        worst < 2e-3,
        "{label} {start:?}: node {at} solver {} m/s, envelope {} m/s",
        ours[at],
        theirs[at]
    );
    let (t_ours, t_theirs) = (lap_time(&ours, track), lap_time(&theirs, track));
    assert!(
        rel(t_ours, t_theirs) < 1e-3,
        "{label} {start:?}: {t_ours} vs {t_theirs} s"
    );
}

/// The shipped car and four that stress other limits.
fn test_cars() -> Vec<(&'static str, CarSpec)> {
    let mut low_power = my20();
    low_power.powertrain.max_power_kw = 2.0;
    let mut heavy = my20();
    heavy.mass_kg = 3000.0;
    let mut no_aero = my20();
    (no_aero.aero.cda_m2, no_aero.aero.cla_m2) = (0.0, 0.0);
    let mut lifting = my20();
    lifting.aero.cla_m2 = -1.0;
    vec![
        ("my20", my20()),
        ("2 kW", low_power),
        ("3000 kg", heavy),
        ("no aero", no_aero),
        ("lift", lifting),
    ]
}

#[test]
fn the_envelope_agrees_with_the_segment_solver_on_every_shipped_track_and_car() {
    for (car_name, car) in test_cars() {
        for name in SHIPPED_TRACKS {
            let track = shipped(name);
            for start in [Start::Standing, Start::Flying] {
                assert_agree(&format!("{car_name} on {name}"), &car, &track, start);
            }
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
        assert_agree(&format!("random track {i}"), &car, &track, start);
    }
}

/// Random 3-D tracks (issue 17): open random tracks and the shipped circuits, with roads
/// of random grade (±8 %), bank (±10°), vertical curvature (±1/200 m) and grip (0.7–1.1)
/// by stretches of 10–60 m; the single mass on them, from both starts, within the same
/// tolerance as on the plane. `mix` says whether bank and vertical curvature meet.
pub fn assert_agree_in_three_dimensions(mix: RoadMix) {
    let mut no_aero = my20();
    (no_aero.aero.cda_m2, no_aero.aero.cla_m2) = (0.0, 0.0);
    let mut low_power = my20();
    low_power.powertrain.max_power_kw = 10.0;
    for (seed, (car_name, car)) in [
        (17, ("my20", my20())),
        (1717, ("no aero", no_aero)),
        (2026, ("10 kW", low_power)),
    ] {
        let mut rng = Rng::new(seed);
        for i in 0..8 {
            let mut track = random_track(&mut rng);
            random_roads(&mut rng, &mut track, mix);
            assert!(track.elements.iter().all(|e| !e.road.is_flat()));
            let start = if i % 2 == 0 {
                Start::Standing
            } else {
                Start::Flying
            };
            assert_agree(
                &format!("{car_name}, seed {seed}, 3-D random track {i}"),
                &car,
                &track,
                start,
            );
        }
        for name in ["oval", "autocross"] {
            let mut track = shipped(name);
            random_roads(&mut rng, &mut track, mix);
            for start in [Start::Standing, Start::Flying] {
                assert_agree(
                    &format!("{car_name}, seed {seed}, 3-D {name}"),
                    &car,
                    &track,
                    start,
                );
            }
        }
    }
}

#[test]
fn the_envelope_agrees_with_the_segment_solver_on_random_three_dimensional_tracks() {
    assert_agree_in_three_dimensions(RoadMix::BankOrDip);
}

/// Solver and envelope agree on imported tracks (three of the stress cars), flying on a
/// circuit and from rest on an open course.
fn assert_agree_imported(tracks: &[(&str, Track)]) {
    for (label, track) in tracks {
        let start = if track.closed {
            Start::Flying
        } else {
            Start::Standing
        };
        for (car_name, car) in test_cars().into_iter().take(3) {
            assert_agree(&format!("{label}, {car_name}"), &car, track, start);
        }
    }
}

#[test]
fn the_envelope_agrees_on_the_shipped_course_map() {
    // Imported lines have what generated ones lack: pixel noise in the radius and
    // spline-resampled steps.
    let opts = lapsim::input::TrackOptions::default();
    let map = lapsim::input::load_track(&crate::common::repo("tracks/fsae_autocross.png"), &opts)
        .unwrap();
    assert_agree_imported(&[("course map", map)]);
}

#[test]
#[ignore = "needs ../shared/data"]
fn the_envelope_agrees_on_real_imported_tracks() {
    // GPS noise in the radius, curvature profiles built without points, cone maps.
    let tracks: Vec<(&str, Track)> = [
        (
            "Terps GPS lap",
            "terps-racing-ev-lapsim/analysis/data/lap/first_lap.csv",
            Some(2.0),
        ),
        ("Spielberg profile", "peer-profiles/Spielberg_5m.csv", None),
        (
            "EPFL cone map",
            "epfl-track-database/data/track_1/track_1_cones.csv",
            None,
        ),
    ]
    .into_iter()
    .map(|(label, rel, smoothing)| {
        let o = lapsim::input::TrackOptions {
            smoothing_m: smoothing,
            ..Default::default()
        };
        let path = crate::common::shared_data(rel);
        (label, lapsim::input::load_track(&path, &o).unwrap())
    })
    .collect();
    assert_agree_imported(&tracks);
}
