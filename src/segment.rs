//! Segmenter stage (thesis §2.6.3; MODEL.md §3): cut the elements into segments of one
//! turn each, straights on their own.
//!
//! An element is straight when its radius is above a dead band, else a left or right
//! turn by the sign of its curvature. Runs shorter than a minimum length are absorbed by
//! their neighbour so that noise does not cut a straight into pieces, and a long run in
//! one direction is also cut where its radius peaks between two tighter parts, so each
//! segment holds one apex (the thesis' future work). Where the cuts fall changes only
//! how the solver walks the lap, never the speeds it finds.

use crate::track::Track;

/// What kind of stretch a segment is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentKind {
    /// Radius above the dead band throughout.
    Straight,
    /// A left turn.
    Left,
    /// A right turn.
    Right,
}

impl SegmentKind {
    /// Lower-case name, as written in outputs.
    pub fn name(self) -> &'static str {
        match self {
            SegmentKind::Straight => "straight",
            SegmentKind::Left => "left",
            SegmentKind::Right => "right",
        }
    }
}

/// A run of consecutive elements solved together.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Segment {
    /// First element (index into the track).
    pub first: usize,
    /// Last element, inclusive.
    pub last: usize,
    /// Straight or the turn's direction.
    pub kind: SegmentKind,
    /// The apex element, set by driver vision ([`crate::vision`]); `None` on a straight.
    pub apex: Option<usize>,
}

impl Segment {
    /// The element indices of this segment.
    pub fn elements(&self) -> std::ops::RangeInclusive<usize> {
        self.first..=self.last
    }
}

/// Options of the segmenter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentOptions {
    /// Elements with a radius above this are straight, m (the dead band).
    pub straight_radius_m: f64,
    /// Runs shorter than this are absorbed by the run before them, m.
    pub min_segment_m: f64,
    /// A turn is cut in two where its curvature falls below 1/`split_ratio` of the peaks
    /// on both sides.
    pub split_ratio: f64,
}

impl Default for SegmentOptions {
    fn default() -> Self {
        SegmentOptions {
            straight_radius_m: 500.0,
            min_segment_m: 2.0,
            split_ratio: 2.0,
        }
    }
}

#[inline]
fn kind_of(curvature_1pm: f64, opts: &SegmentOptions) -> SegmentKind {
    if curvature_1pm.abs() * opts.straight_radius_m < 1.0 {
        SegmentKind::Straight
    } else if curvature_1pm > 0.0 {
        SegmentKind::Left
    } else {
        SegmentKind::Right
    }
}

/// How many of `els` from the first are of `kind` (as `kind_of` decides; one loop per
/// kind).
fn run_length(els: &[crate::track::Element], kind: SegmentKind, opts: &SegmentOptions) -> usize {
    // `kind` a constant in each arm, so each loop tests only what tells it apart.
    let run = |kind: SegmentKind| {
        els.iter()
            .position(|e| kind_of(e.curvature_1pm, opts) != kind)
            .unwrap_or(els.len())
    };
    match kind {
        SegmentKind::Straight => run(SegmentKind::Straight),
        SegmentKind::Left => run(SegmentKind::Left),
        SegmentKind::Right => run(SegmentKind::Right),
    }
}

/// Cut a track into segments (apexes unset). Every element belongs to exactly one
/// segment, in order.
pub fn split(track: &Track, opts: &SegmentOptions) -> Vec<Segment> {
    let els = &track.elements;
    let length = |s: &Segment| {
        els[s.last].end_distance_m - els[s.first].end_distance_m + els[s.first].length_m
    };
    // One pass: each run of one kind is absorbed into the segment before it when short
    // (the first segment into the run after it), and a segment, once the next one has
    // begun, is final and cut at its radius peaks while its elements are still in cache.
    let mut out = Vec::new();
    let finish = |seg: Segment, out: &mut Vec<Segment>| {
        if seg.kind == SegmentKind::Straight {
            out.push(seg);
        } else {
            split_at_radius_peaks(track, seg, opts, out);
        }
    };
    let mut open: Option<Segment> = None;
    let mut segments = 0;
    let mut first = 0;
    while let Some(head) = els.get(first) {
        let kind = kind_of(head.curvature_1pm, opts);
        let len = 1 + run_length(&els[first + 1..], kind, opts);
        let run = Segment {
            first,
            last: first + len - 1,
            kind,
            apex: None,
        };
        first += len;
        let only_one = segments == 1;
        match open.as_mut() {
            Some(prev) if length(&run) < opts.min_segment_m || prev.kind == run.kind => {
                prev.last = run.last
            }
            Some(prev) if only_one && length(prev) < opts.min_segment_m => {
                *prev = Segment {
                    first: prev.first,
                    ..run
                }
            }
            _ => {
                if let Some(done) = open.replace(run) {
                    finish(done, &mut out);
                }
                segments += 1;
            }
        }
    }
    if let Some(done) = open {
        finish(done, &mut out);
    }
    out
}

/// Cut a one-direction run where |curvature| dips below 1/split_ratio of the peaks on
/// both sides; each part at least `min_segment_m` long.
fn split_at_radius_peaks(
    track: &Track,
    seg: Segment,
    opts: &SegmentOptions,
    out: &mut Vec<Segment>,
) {
    let els = &track.elements;
    let start_of = |i: usize| els[i].end_distance_m - els[i].length_m;
    let mut first = seg.first;
    let mut peak = els[first].curvature_1pm.abs();
    // The lowest |curvature| since the last peak: element and value.
    let mut valley: Option<(usize, f64)> = None;
    for (i, el) in (seg.first + 1..).zip(&els[seg.first + 1..=seg.last]) {
        let k = el.curvature_1pm.abs();
        match valley {
            None if k >= peak => peak = k,
            None => valley = Some((i, k)),
            Some((_, k_v)) if k < k_v => valley = Some((i, k)),
            Some((v, k_v)) => {
                let deep = k >= opts.split_ratio * k_v && peak >= opts.split_ratio * k_v;
                let long_enough = deep
                    && start_of(v) - start_of(first) >= opts.min_segment_m
                    && els[seg.last].end_distance_m - start_of(v) >= opts.min_segment_m;
                if long_enough {
                    out.push(Segment {
                        first,
                        last: v - 1,
                        ..seg
                    });
                    first = v;
                    peak = k;
                    valley = None;
                }
            }
        }
    }
    out.push(Segment { first, ..seg });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::generate::TrackSpec;

    fn track(pieces: &str) -> Track {
        let spec: TrackSpec = toml::from_str(&format!("name = \"t\"\n{pieces}")).unwrap();
        spec.track(0.5).unwrap()
    }

    const STRAIGHT: &str = "[[piece]]\nkind = \"straight\"\nlength_m = 30.0\n";

    fn arc(r: f64, turn: &str) -> String {
        format!("[[piece]]\nkind = \"arc\"\nradius_m = {r}\nangle_deg = 90.0\nturn = \"{turn}\"\n")
    }

    #[test]
    fn straight_turn_straight_is_three_segments() {
        let t = track(&format!("{STRAIGHT}{}{STRAIGHT}", arc(9.125, "left")));
        let kinds: Vec<_> = split(&t, &SegmentOptions::default())
            .iter()
            .map(|s| s.kind)
            .collect();
        assert_eq!(
            kinds,
            [
                SegmentKind::Straight,
                SegmentKind::Left,
                SegmentKind::Straight
            ]
        );
    }

    #[test]
    fn segments_cover_every_element_once_in_order() {
        let t = track(&format!(
            "{STRAIGHT}{}{}{}{STRAIGHT}",
            arc(9.0, "left"),
            arc(15.0, "right"),
            arc(12.0, "left")
        ));
        let segs = split(&t, &SegmentOptions::default());
        assert_eq!(segs[0].first, 0);
        assert_eq!(segs.last().unwrap().last, t.elements.len() - 1);
        for w in segs.windows(2) {
            assert_eq!(w[0].last + 1, w[1].first);
        }
        assert_eq!(segs.len(), 5);
    }

    #[test]
    fn a_same_direction_turn_with_a_wide_middle_is_cut_at_the_widest_point() {
        let t = track(&format!(
            "{STRAIGHT}{}{}{}{STRAIGHT}",
            arc(9.0, "left"),
            arc(40.0, "left"),
            arc(9.0, "left")
        ));
        let segs = split(&t, &SegmentOptions::default());
        let lefts: Vec<_> = segs
            .iter()
            .filter(|s| s.kind == SegmentKind::Left)
            .collect();
        assert_eq!(lefts.len(), 2, "{segs:?}");
        let cut = t.elements[lefts[1].first].end_distance_m;
        let wide = 30.0 + 9.0 * std::f64::consts::FRAC_PI_2;
        assert!(
            cut > wide && cut < wide + 40.0 * std::f64::consts::FRAC_PI_2 + 1.0,
            "{cut}"
        );
    }
}
