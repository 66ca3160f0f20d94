//! The thesis' fig. 2-8 experiment, done right: cut the same track at random places a
//! thousand times; the lap time must not move (the thesis' moved by seconds).

use crate::common::{my20, rel, shipped, Rng};
use lapsim::segment::{Segment, SegmentKind};
use lapsim::solver::{self, SolverOptions, Start};
use lapsim::track::Track;
use lapsim::vehicle::PointMass;
use lapsim::{vision, RunOptions};

/// Random cut points; each segment's apex is its tightest element, as driver vision sees it.
pub fn random_segments(track: &Track, rng: &mut Rng) -> Vec<Segment> {
    let n = track.elements.len();
    let mut cuts: Vec<usize> = (0..1 + rng.below(80))
        .map(|_| 1 + rng.below(n - 1))
        .collect();
    cuts.sort_unstable();
    cuts.dedup();
    let mut bounds = vec![0];
    bounds.extend(cuts);
    bounds.push(n);
    bounds
        .windows(2)
        .map(|w| {
            let mut seg = Segment {
                first: w[0],
                last: w[1] - 1,
                kind: SegmentKind::Left,
                apex: None,
            };
            seg.apex = vision::tightest(track, &seg);
            seg
        })
        .collect()
}

#[test]
fn a_thousand_random_segmentations_give_the_same_lap() {
    let car = PointMass::new(&my20());
    let mut rng = Rng::new(288);
    for (name, start, cases) in [
        ("autocross", Start::Standing, 1000),
        ("oval", Start::Flying, 200),
    ] {
        let track = shipped(name);
        let opts = SolverOptions {
            start,
            ..Default::default()
        };
        let run_opts = RunOptions {
            solver: opts,
            ..Default::default()
        };
        let computed = lapsim::simulate(&my20(), &track, &run_opts).unwrap();
        let reference = solver::solve(&track, &computed.segments, &car, &opts)
            .unwrap()
            .v_mps;
        let (mut worst_time, mut worst_speed) = (0.0_f64, 0.0_f64);
        for _ in 0..cases {
            let segs = random_segments(&track, &mut rng);
            let profile = solver::solve(&track, &segs, &car, &opts).unwrap();
            let t: f64 = track
                .elements
                .iter()
                .enumerate()
                .map(|(e, el)| 2.0 * el.length_m / (profile.v_mps[e] + profile.v_mps[e + 1]))
                .sum();
            worst_time = worst_time.max(rel(t, computed.summary.lap_time_s));
            let speed = profile
                .v_mps
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            worst_speed = worst_speed.max(speed);
        }
        assert!(
            worst_time < 5e-4,
            "{name}: a random segmentation moved the lap time by {:.4} %",
            worst_time * 100.0
        );
        // Not just the lap time: every node, to within the step tolerance.
        assert!(
            worst_speed < opts.tolerance_mps,
            "{name}: a node moved by {worst_speed} m/s"
        );
    }
}
