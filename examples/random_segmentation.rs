//! The thesis' fig. 2-8 experiment: cut the same track into segments at random places a
//! thousand times and compare the lap times with the segmenter's own cut.
//!
//! In the thesis the lap time moved with the cut (its solver let the car shed speed by
//! "negative acceleration"); here it must not. Run with
//! `cargo run --release --example random_segmentation [TRACK.toml]`.

use lapsim::input::{load_car, load_track, TrackOptions};
use lapsim::segment::{Segment, SegmentKind};
use lapsim::solver::{self, SolverOptions};
use lapsim::vehicle::PointMass;
use lapsim::{vision, RunOptions};
use std::path::Path;

/// SplitMix64, enough randomness for cut points.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) % n as u64) as usize
    }
}

fn main() -> lapsim::Result<()> {
    let track_file = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "tracks/autocross.toml".into());
    let car = load_car(Path::new("cars/my20.toml"))?;
    let track = load_track(Path::new(&track_file), &TrackOptions::default())?;
    let computed = lapsim::simulate(&car, &track, &RunOptions::default())?;
    let vehicle = PointMass::new(&car);
    let n = track.elements.len();
    let mut rng = Rng(2020);
    let mut times = Vec::with_capacity(1000);
    for _ in 0..1000 {
        let mut cuts: Vec<usize> = (0..1 + rng.below(80))
            .map(|_| 1 + rng.below(n - 1))
            .collect();
        cuts.sort_unstable();
        cuts.dedup();
        let bounds: Vec<usize> = std::iter::once(0)
            .chain(cuts)
            .chain(std::iter::once(n))
            .collect();
        let segments: Vec<Segment> = bounds
            .windows(2)
            .map(|w| {
                let mut s = Segment {
                    first: w[0],
                    last: w[1] - 1,
                    kind: SegmentKind::Left,
                    apex: None,
                };
                s.apex = vision::tightest(&track, &s);
                s
            })
            .collect();
        let profile = solver::solve(&track, &segments, &vehicle, &SolverOptions::default())?;
        let t: f64 = (0..n)
            .map(|e| 2.0 * track.elements[e].length_m / (profile.v_mps[e] + profile.v_mps[e + 1]))
            .sum();
        times.push(t);
    }
    let t0 = computed.summary.lap_time_s;
    let (lo, hi) = times
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &t| (a.min(t), b.max(t)));
    println!("{} on {}: {} elements", car.name, track.name, n);
    println!(
        "segmenter's cut ({} segments): {t0:.4} s",
        computed.summary.segments
    );
    println!("1000 random cuts:               {lo:.4} – {hi:.4} s");
    println!(
        "largest difference:             {:.5} %",
        100.0 * (hi - t0).abs().max((lo - t0).abs()) / t0
    );
    Ok(())
}
