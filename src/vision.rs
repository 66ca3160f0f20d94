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
    let k = |i: usize| track.elements[i].curvature_1pm.abs();
    let k_max = seg.elements().map(k).fold(0.0, f64::max);
    if k_max == 0.0 {
        return None;
    }
    let is_max = |i: &usize| k(*i) >= k_max * (1.0 - TIE);
    let first = seg.elements().find(is_max)?;
    let last = (first..=seg.last)
        .take_while(is_max)
        .last()
        .unwrap_or(first);
    Some((first + last) / 2)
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
