use lapsim::car::CarSpec;
use lapsim::input::{load_car, load_track, TrackOptions};
use lapsim::track::generate::{Piece, TrackSpec, Turn};
use lapsim::track::Track;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The generated tracks shipped in `tracks/`.
pub const SHIPPED_TRACKS: [&str; 8] = [
    "acceleration",
    "top_speed",
    "skidpad",
    "u_turn",
    "u_turn_variable",
    "slalom",
    "autocross",
    "oval",
];

pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The default run options with a flying start on a circuit, a standing one on an open
/// course.
pub fn run_options(closed: bool) -> lapsim::RunOptions {
    lapsim::RunOptions {
        solver: lapsim::solver::SolverOptions {
            start: if closed {
                lapsim::solver::Start::Flying
            } else {
                lapsim::solver::Start::Standing
            },
            ..lapsim::solver::SolverOptions::default()
        },
        ..lapsim::RunOptions::default()
    }
}

pub fn my20() -> CarSpec {
    load_car(&repo("cars/my20.toml")).unwrap()
}

pub fn shipped(name: &str) -> Track {
    shipped_at(name, 0.5)
}

pub fn shipped_at(name: &str, element_length_m: f64) -> Track {
    load_track(
        &repo(&format!("tracks/{name}.toml")),
        &TrackOptions {
            element_length_m,
            ..TrackOptions::default()
        },
    )
    .unwrap()
}

/// SplitMix64: a small deterministic generator, so tests need no extra crates.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// A random open track of mixed straights and arcs, radii 4.5–25 m.
pub fn random_track(rng: &mut Rng) -> Track {
    let pieces = (0..8 + rng.below(8))
        .map(|_| {
            if rng.below(3) == 0 {
                Piece::Straight {
                    length_m: rng.range(3.0, 60.0),
                }
            } else {
                Piece::Arc {
                    radius_m: rng.range(4.5, 25.0),
                    angle_deg: rng.range(10.0, 180.0),
                    turn: if rng.below(2) == 0 {
                        Turn::Left
                    } else {
                        Turn::Right
                    },
                }
            }
        })
        .collect();
    let spec = TrackSpec {
        name: "random".into(),
        closed: false,
        piece: pieces,
        points_m: None,
    };
    spec.validate().unwrap();
    Track::from_points("random", &spec.points(0.5).unwrap(), false).unwrap()
}

/// Run the `lapsim` binary from the repository folder.
pub fn lapsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lapsim"))
        .args(args)
        .current_dir(repo(""))
        .output()
        .unwrap()
}

/// A fresh empty folder for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A file of the shared real-data folder (`../shared/data`). Only tests marked
/// `#[ignore = "needs ../shared/data"]` call this (`.ci/run` runs them where the folder
/// exists); a missing file fails the test, it never passes by skipping.
pub fn shared_data(rel_path: &str) -> PathBuf {
    let p = repo("../shared/data").join(rel_path);
    assert!(
        p.exists(),
        "{} not found: this test needs ../shared/data",
        p.display()
    );
    p
}

/// Which road terms [`random_roads`] combines on one stretch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoadMix {
    /// Grade, grip and either banking or vertical curvature on each stretch, never both
    /// (where the two meet, the library and the tests' derivation differ: road_physics.rs).
    BankOrDip,
    /// Every term on every stretch.
    All,
}

/// Random roads along `track` (issue 17): stretches of 10–60 m, each with a grade of
/// ±8 %, a bank of ±10°, a vertical curvature of ±1/200 m and a grip factor of 0.7–1.1
/// (`mix` says whether the bank and the vertical curvature meet). Heights follow the grade
/// (z_end = Σ length · sin θ); each stretch is its own sector. No element is left flat.
pub fn random_roads(rng: &mut Rng, track: &mut Track, mix: RoadMix) {
    let (mut left_m, mut z_m, mut sector) = (0.0, 0.0, 0u32);
    let mut road = lapsim::track::Road::FLAT;
    let mut grade = 0.0;
    for e in &mut track.elements {
        if left_m <= 0.0 {
            left_m = rng.range(10.0, 60.0);
            grade = rng.range(-0.08, 0.08).atan();
            let mut bank = rng.range(-10.0, 10.0).to_radians();
            let mut kv = rng.range(-1.0, 1.0) / 200.0;
            if mix == RoadMix::BankOrDip {
                if rng.below(2) == 0 {
                    bank = 0.0
                } else {
                    kv = 0.0
                }
            }
            road = lapsim::track::Road::new(grade, bank, kv, rng.range(0.7, 1.1));
            sector += 1;
        }
        left_m -= e.length_m;
        z_m += e.length_m * grade.sin();
        e.road = road.at(z_m, sector - 1);
    }
}
