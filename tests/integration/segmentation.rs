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
fn a_thousand_random_segmentations_give_the_same_lap_time() {
    let car = PointMass::new(&my20());
    let mut rng = Rng::new(288);
    for (name, start, cases) in [
        ("autocross", Start::Standing, 1000),
        ("oval", Start::Flying, 200),
    ] {
        let track = shipped(name);
        let computed = lapsim::simulate(
            &my20(),
            &track,
            &RunOptions {
                solver: SolverOptions {
                    start,
                    ..Default::default()
                },
                ..Default::default()
            },
        )
        .unwrap()
        .summary
        .lap_time_s;
        let opts = SolverOptions {
            start,
            ..Default::default()
        };
        let mut worst = 0.0_f64;
        for _ in 0..cases {
            let segs = random_segments(&track, &mut rng);
            let profile = solver::solve(&track, &segs, &car, &opts).unwrap();
            let t: f64 = track
                .elements
                .iter()
                .enumerate()
                .map(|(e, el)| 2.0 * el.length_m / (profile.v_mps[e] + profile.v_mps[e + 1]))
                .sum();
            worst = worst.max(rel(t, computed));
        }
        assert!(
            worst < 5e-4,
            "{name}: a random segmentation moved the lap time by {:.4} %",
            worst * 100.0
        );
    }
}
