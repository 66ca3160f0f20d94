//! Driver vision stage (thesis §2.6.4; MODEL.md §4): in each turn segment the apex is the
//! element of least radius, where the car is in pure lateral acceleration. Straights have
//! no apex and are driven forward from their entry speed.

use crate::segment::{Segment, SegmentKind};
use crate::track::Track;

/// Set each turn segment's apex to its tightest element (the first, on a tie).
pub fn mark_apexes(track: &Track, segments: &mut [Segment]) {
    for seg in segments {
        seg.apex = match seg.kind {
            SegmentKind::Straight => None,
            SegmentKind::Left | SegmentKind::Right => tightest(track, seg),
        };
    }
}

/// Radii within this relative difference are a tie (rounding noise on a constant arc).
const TIE: f64 = 1e-6;

/// The element of greatest |curvature| in a segment, whatever its kind; `None` if all are
/// straight. On a run of (near-)equal radii — a constant-radius turn — the middle of the
/// first such run, the turn's geometric apex (any element of the run gives the same speeds).
pub fn tightest(track: &Track, seg: &Segment) -> Option<usize> {
    // One pass: the first run of (near-)maximal curvature, restarted by a tighter element.
    let (mut k_max, mut first, mut last) = (0.0_f64, 0, 0);
    let mut in_run = false;
    for i in seg.elements() {
        let k = track.elements[i].curvature_1pm.abs();
        if k > k_max * (1.0 + TIE) {
            (k_max, first, last, in_run) = (k, i, i, true);
        } else if in_run && k >= k_max * (1.0 - TIE) {
            last = i;
        } else {
            in_run = false;
        }
    }
    (k_max > 0.0).then_some((first + last) / 2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    #[test]
    fn the_apex_is_the_smallest_radius_element() {
        // A polyline whose middle corner is the sharpest.
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(2.0, 0.1),
            Point2::new(3.0, 0.5),
            Point2::new(4.0, 0.7),
            Point2::new(5.0, 0.8),
        ];
        let t = Track::from_points("t", &pts, false).unwrap();
        let mut segs = [Segment {
            first: 0,
            last: 4,
            kind: SegmentKind::Left,
            apex: None,
        }];
        mark_apexes(&t, &mut segs);
        let apex = segs[0].apex.unwrap();
        let k_apex = t.elements[apex].curvature_1pm;
        assert!(t.elements.iter().all(|e| e.curvature_1pm <= k_apex));
    }
}
