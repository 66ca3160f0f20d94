//! Track stage: an ordered centre line in metres turned into constant-radius elements
//! (thesis §2.6.3, eq. 2.4–2.7; MODEL.md §2–3).
//!
//! Every track source (generated pieces here; images, GPS logs and surveyed lines from
//! [`crate::input`]) ends as a list of points; [`Track::from_points`] is the one place
//! that checks them and measures each element's length and radius.

pub mod arcfit;
pub mod bends;
mod curvature;
pub mod estimate;
pub mod generate;
pub mod gps;
pub mod raster;
pub mod resample;
mod road;
pub mod sectors;
pub mod smooth;
pub mod source;
pub mod surface;

use crate::error::{Error, Result};
use nalgebra::{Point2, Vector2};
pub use road::Road;

/// Largest number of elements a track may have (memory guard: 5 million elements is a
/// 2 500 km track at 0.5 m).
pub const MAX_ELEMENTS: usize = 5_000_000;

/// Largest coordinate accepted, m (10 000 km: any track on Earth, in any local frame).
pub const MAX_COORDINATE_M: f64 = 1.0e7;

/// |curvature| below this (a radius above 10⁹ m) is a straight: it absorbs the rounding
/// noise of collinear points so that straights report `R = ∞`.
pub(crate) const STRAIGHT_CURVATURE_1PM: f64 = 1e-9;

/// One distance step: a piece of track of constant radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    /// Length, m (eq. 2.7).
    pub length_m: f64,
    /// Signed curvature 1/R, 1/m: positive turns left, 0 on a straight.
    pub curvature_1pm: f64,
    /// Distance from the start line to the element's end, m.
    pub end_distance_m: f64,
    /// Position of the element's end, m (plan view).
    pub end: Point2<f64>,
    /// The road under it: grade, banking, grip, height and sector ([`Road::FLAT`] on a
    /// level track).
    pub road: Road,
}

impl Element {
    /// Turn radius, m (`f64::INFINITY` on a straight).
    pub fn radius_m(&self) -> f64 {
        if self.curvature_1pm == 0.0 {
            f64::INFINITY
        } else {
            1.0 / self.curvature_1pm.abs()
        }
    }
}

/// A track ready for simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Display name.
    pub name: String,
    /// A circuit: the last element ends where the first begins.
    pub closed: bool,
    /// Where the first element begins, m.
    pub start: Point2<f64>,
    /// The elements in driving order.
    pub elements: Vec<Element>,
}

impl Track {
    /// Build elements from ordered points (m). An open track of N points has N − 1
    /// elements; a closed one has N, the last joining the last point to the first (do not
    /// repeat the first point). Consecutive duplicate points are merged. Refuses
    /// non-finite coordinates, fewer than two distinct points (three on a circuit), zero
    /// length, and a line that turns back on itself (more than 90° between two elements).
    ///
    /// An element's curvature is its own turning over its length (MODEL.md §3): the
    /// heading at each point is the tangent of the circle through it and its neighbours,
    /// the element turns by the heading change between its two ends, and its length is that
    /// of the arc through its ends with that turning. On a circle every element has its
    /// radius; across a join an element takes the mean, and the turning of the whole line
    /// is kept, so a corner is neither shortened nor moved.
    pub fn from_points(name: &str, points: &[Point2<f64>], closed: bool) -> Result<Track> {
        let fail = |message: String| Error::Track {
            source_name: name.to_string(),
            message,
        };
        if let Some(i) = points
            .iter()
            .position(|p| !p.x.is_finite() || !p.y.is_finite())
        {
            return Err(fail(format!(
                "point {} is not a finite number ({}, {})",
                i + 1,
                points[i].x,
                points[i].y
            )));
        }
        if let Some(i) = points
            .iter()
            .position(|p| p.x.abs().max(p.y.abs()) > MAX_COORDINATE_M)
        {
            return Err(fail(format!(
                "point {} ({}, {}) is more than {MAX_COORDINATE_M} m from the origin",
                i + 1,
                points[i].x,
                points[i].y
            )));
        }
        let mut pts: Vec<Point2<f64>> = Vec::with_capacity(points.len());
        for &p in points {
            if pts
                .last()
                .is_none_or(|q: &Point2<f64>| (p - q).norm() > 1e-9)
            {
                pts.push(p);
            }
        }
        if closed && pts.len() > 1 && (pts[0] - pts[pts.len() - 1]).norm() <= 1e-9 {
            pts.pop();
        }
        let needed = if closed { 3 } else { 2 };
        if pts.len() < needed {
            return Err(fail(format!(
                "a{} track needs at least {needed} distinct points, this one has {}{}",
                if closed { " closed" } else { "n open" },
                pts.len(),
                if pts.len() <= 1 { " (zero length)" } else { "" }
            )));
        }
        let n_el = if closed { pts.len() } else { pts.len() - 1 };
        if n_el > MAX_ELEMENTS {
            return Err(fail(format!(
                "{n_el} elements is more than the limit of {MAX_ELEMENTS}"
            )));
        }
        let at = |i: usize| pts[i % pts.len()];
        // Curvature of the circle through each node and its neighbours (MODEL.md §3); an
        // open line's end nodes take the circle through the three points nearest them.
        let n_pts = pts.len();
        let node_curvature: Vec<f64> = (0..n_pts)
            .map(|j| {
                if closed {
                    curvature(at(j + n_pts - 1), at(j), at(j + 1))
                } else if n_pts < 3 {
                    0.0
                } else {
                    let m = j.clamp(1, n_pts - 2);
                    curvature(pts[m - 1], pts[m], pts[m + 1])
                }
            })
            .collect();
        let mut elements = Vec::with_capacity(n_el);
        let mut distance_m = 0.0;
        for e in 0..n_el {
            let (a, b) = (at(e), at(e + 1));
            let chord_m = (b - a).norm();
            // The element's own turning (MODEL.md §3): the heading change between the
            // tangents at its two nodes, each the tangent of that node's circle.
            let turn = half_turn(node_curvature[e], chord_m)
                + half_turn(node_curvature[(e + 1) % n_pts], chord_m);
            let (length_m, curvature_1pm) = arc_through(chord_m, turn);
            distance_m += length_m;
            elements.push(Element {
                length_m,
                curvature_1pm,
                end_distance_m: distance_m,
                end: b,
                road: Road::FLAT,
            });
        }
        let track = Track {
            name: name.to_string(),
            closed,
            start: pts[0],
            elements: sharpen_joins(elements),
        };
        track.check_no_fold().map_err(fail)?;
        Ok(track)
    }

    /// The points the elements join: the start, then each element's end (on a circuit
    /// the last end is the start again, and is left out).
    pub fn points(&self) -> Vec<Point2<f64>> {
        let mut points = Vec::with_capacity(self.elements.len() + 1);
        points.push(self.start);
        points.extend(self.elements.iter().map(|e| e.end));
        if self.closed {
            points.pop();
        }
        points
    }

    /// Whether every element lies on the plane ([`Road::is_flat`]): no grade, banking,
    /// vertical curvature or grip factor anywhere.
    pub fn is_flat(&self) -> bool {
        // Branch-free (every solve asks): the common answer is yes.
        self.elements
            .iter()
            .fold(true, |flat, e| flat & e.road.is_flat_bits())
    }

    /// Total length, m.
    pub fn length_m(&self) -> f64 {
        self.elements.last().map_or(0.0, |e| e.end_distance_m)
    }

    /// The most laps of this track [`Track::laps`] makes: [`MAX_ELEMENTS`] in all.
    pub fn max_laps(&self) -> usize {
        MAX_ELEMENTS / self.elements.len().max(1)
    }

    /// `laps` laps of this circuit driven one after another, as one open track: the
    /// endurance run (its first lap from a standing start, braking for a corner after the
    /// line done before it, as on the real course). Refuses an open track, no laps, and
    /// more than [`MAX_ELEMENTS`] elements.
    pub fn laps(&self, laps: usize) -> Result<Track> {
        let fail = |message: String| Error::Track {
            source_name: self.name.clone(),
            message,
        };
        if !self.closed {
            return Err(fail(
                "laps need a circuit: this track is an open course".into(),
            ));
        }
        if laps == 0 || laps > self.max_laps() {
            return Err(fail(format!(
                "{laps} laps of {} elements: expected 1 to {} laps",
                self.elements.len(),
                self.max_laps()
            )));
        }
        let lap_m = self.length_m();
        let elements = (0..laps)
            .flat_map(|k| {
                self.elements.iter().map(move |e| Element {
                    end_distance_m: e.end_distance_m + k as f64 * lap_m,
                    ..*e
                })
            })
            .collect();
        Ok(Track {
            name: format!("{} ({laps} laps)", self.name),
            closed: false,
            start: self.start,
            elements,
        })
    }

    /// The same line in elements about twice as long: each pair of elements merged into
    /// one with their length and their turning (and their mean road), except where the
    /// curvature jumps between them (a join of pieces, kept where it is: merging across it
    /// would smear it) or the road does (a sector line, a grip patch's edge). Solving
    /// this and the track itself estimates the lap time's discretisation error
    /// (Richardson), with no second import and the geometry unchanged.
    pub fn coarsened(&self) -> Track {
        let mut elements = Vec::with_capacity(self.elements.len() / 2 + 1);
        let mut i = 0;
        while i < self.elements.len() {
            let a = self.elements[i];
            match self.elements.get(i + 1) {
                Some(b)
                    if !curvature_jumps(a.curvature_1pm, b.curvature_1pm)
                        && a.road.joins(&b.road) =>
                {
                    let length_m = a.length_m + b.length_m;
                    let turn = a.curvature_1pm * a.length_m + b.curvature_1pm * b.length_m;
                    elements.push(Element {
                        length_m,
                        curvature_1pm: turn / length_m,
                        end_distance_m: b.end_distance_m,
                        end: b.end,
                        road: a.road.merged(a.length_m, &b.road, b.length_m),
                    });
                    i += 2;
                }
                _ => {
                    elements.push(a);
                    i += 1;
                }
            }
        }
        Track {
            name: self.name.clone(),
            closed: self.closed,
            start: self.start,
            elements,
        }
    }

    /// Where element `e` begins.
    pub fn element_start(&self, e: usize) -> Point2<f64> {
        if e == 0 {
            self.start
        } else {
            self.elements[e - 1].end
        }
    }

    fn direction(&self, e: usize) -> Vector2<f64> {
        (self.elements[e].end - self.element_start(e)) / self.elements[e].length_m
    }

    pub(crate) fn check_no_fold(&self) -> std::result::Result<(), String> {
        let n = self.elements.len();
        let joints = if self.closed { n } else { n - 1 };
        for j in 0..joints {
            let (d0, d1) = (self.direction(j), self.direction((j + 1) % n));
            if d0.dot(&d1) < 0.0 {
                let angle_deg = d0.dot(&d1).clamp(-1.0, 1.0).acos().to_degrees();
                return Err(format!(
                    "the line turns back on itself by {angle_deg:.0}° at {:.2} m (x = {:.2} m, y = {:.2} m); \
                     a track may not turn more than 90° between two elements",
                    self.elements[j].end_distance_m, self.elements[j].end.x, self.elements[j].end.y
                ));
            }
        }
        Ok(())
    }
}

/// The heading change between a chord of length `chord_m` and the tangent at either end
/// of a circle of curvature `curvature_1pm` through both ends, rad (signed as the
/// curvature). A circle tighter than the chord allows turns by a quarter.
fn half_turn(curvature_1pm: f64, chord_m: f64) -> f64 {
    (0.5 * curvature_1pm * chord_m).clamp(-1.0, 1.0).asin()
}

/// The element that turns by `turn` rad across a chord of `chord_m`: the length of the
/// circular arc through its ends with that turning, m, and its curvature (the turning over
/// that length), 1/m; 0 below the straight threshold.
fn arc_through(chord_m: f64, turn: f64) -> (f64, f64) {
    let half = 0.5 * turn;
    let length_m = if half.abs() < 1e-6 {
        chord_m * (1.0 + half * half / 6.0)
    } else {
        chord_m * half / half.sin()
    };
    let k = turn / length_m;
    (
        length_m,
        if k.abs() < STRAIGHT_CURVATURE_1PM {
            0.0
        } else {
            k
        },
    )
}

/// A join of two constant curvatures that falls between a line's points (a straight into
/// an arc) is spread by the tangent rule over the one to three elements around it, with
/// the right total turning; but a spread corner is faster than a sharp one (the friction
/// circle is concave in curvature), by 0.3–0.8 % on piece tracks given as points at 0.5 m.
/// Where elements of one curvature on each side (two at least) frame such a spread
/// (at most three elements whose curvatures lie between the two), the spread is put back
/// into one join: two elements, one of each curvature, with the spread's length and
/// turning, the join where that turning places it. Lines without such plateaus (noisy,
/// or of smoothly changing curvature) are left as they are.
fn sharpen_joins(elements: Vec<Element>) -> Vec<Element> {
    let n = elements.len();
    let k = |i: usize| elements[i].curvature_1pm;
    let same = |a: f64, b: f64| (a - b).abs() <= 0.01 * a.abs().max(b.abs()) + 1e-4;
    // Elements i and i + 1 have one curvature.
    let flat = |i: usize| i + 1 < n && same(k(i), k(i + 1));
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    'walk: while i < n {
        if i >= 2 && flat(i - 2) && !flat(i - 1) {
            let (from, k1) = (i, k(i - 1));
            for j in from..(from + 3).min(n) {
                if j + 2 >= n || !flat(j + 1) || flat(j) {
                    continue;
                }
                let k2 = k(j + 1);
                let (lo, hi) = (k1.min(k2), k1.max(k2));
                let slack = 0.02 * (hi - lo);
                if !curvature_jumps(k1, k2)
                    || !(from..=j).all(|m| (lo - slack..=hi + slack).contains(&k(m)))
                {
                    continue;
                }
                let run = &elements[from..=j];
                let length_m: f64 = run.iter().map(|e| e.length_m).sum();
                let turn: f64 = run.iter().map(|e| e.curvature_1pm * e.length_m).sum();
                let first_m = ((turn - k2 * length_m) / (k1 - k2)).clamp(0.0, length_m);
                let start_m = elements[from - 1].end_distance_m;
                // The join's position: along the run's chords, at its share of the length.
                let mut before = elements[from - 1].end;
                let mut walked_m = 0.0;
                let mut join = run[run.len() - 1].end;
                for e in run {
                    if walked_m + e.length_m >= first_m {
                        let t = (first_m - walked_m) / e.length_m;
                        join = before + (e.end - before) * t;
                        break;
                    }
                    walked_m += e.length_m;
                    before = e.end;
                }
                let last = run[run.len() - 1];
                let (first, second) = (first_m > 1e-3 * length_m, first_m < 0.999 * length_m);
                if first {
                    out.push(Element {
                        length_m: if second { first_m } else { length_m },
                        curvature_1pm: k1,
                        end_distance_m: start_m + if second { first_m } else { length_m },
                        end: if second { join } else { last.end },
                        road: run[0].road,
                    });
                }
                if second {
                    out.push(Element {
                        length_m: if first { length_m - first_m } else { length_m },
                        curvature_1pm: k2,
                        ..last
                    });
                }
                i = j + 1;
                continue 'walk;
            }
        }
        out.push(elements[i]);
        i += 1;
    }
    out
}

/// Two neighbouring curvatures, 1/m, differ by more than a quarter of the larger (and by
/// more than a 1 km radius's): a break in the line, not its smooth change.
pub(crate) fn curvature_jumps(a_1pm: f64, b_1pm: f64) -> bool {
    (a_1pm - b_1pm).abs() > 0.25 * a_1pm.abs().max(b_1pm.abs()) + 1e-3
}

/// Signed curvature of the circle through three points, 1/m (left positive).
///
/// This is the thesis' R = a / (2 sin(180° − A_B)) (eq. 2.4–2.6) written without the
/// arccos: κ = 2 (AB × BC) / (|AB| |BC| |AC|); collinear points give 0.
pub fn curvature(a: Point2<f64>, b: Point2<f64>, c: Point2<f64>) -> f64 {
    let (ab, bc, ac) = (b - a, c - b, c - a);
    let cross = ab.x * bc.y - ab.y * bc.x;
    let denominator = ab.norm() * bc.norm() * ac.norm();
    if denominator == 0.0 {
        return 0.0;
    }
    let k = 2.0 * cross / denominator;
    if k.abs() < STRAIGHT_CURVATURE_1PM {
        0.0
    } else {
        k
    }
}

/// `n` points evenly around a circle of radius `r` about the origin (for tests).
#[cfg(test)]
pub(crate) fn circle(r: f64, n: usize) -> Vec<Point2<f64>> {
    (0..n)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / n as f64;
            Point2::new(r * t.cos(), r * t.sin())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_points_on_a_circle_give_its_radius_and_turn_direction() {
        let p = circle(9.125, 100);
        assert!((1.0 / curvature(p[0], p[1], p[2]) - 9.125).abs() < 1e-9);
        assert!(
            (1.0 / curvature(p[2], p[1], p[0]) + 9.125).abs() < 1e-9,
            "clockwise is negative"
        );
        let s = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(2.0, 0.0),
        ];
        assert_eq!(curvature(s[0], s[1], s[2]), 0.0);
    }

    #[test]
    fn a_closed_circle_has_one_element_per_point_all_of_its_radius() {
        let t = Track::from_points("c", &circle(20.0, 251), true).unwrap();
        assert_eq!(t.elements.len(), 251);
        for e in &t.elements {
            assert!((e.radius_m() - 20.0).abs() < 1e-9);
        }
        // Each element is the arc between its points, so the lap is the circle's length.
        assert!((t.length_m() - std::f64::consts::TAU * 20.0).abs() < 1e-9);
    }

    #[test]
    fn an_open_line_has_one_element_fewer_than_points_and_infinite_radius() {
        let pts: Vec<_> = (0..11).map(|i| Point2::new(i as f64 * 0.5, 0.0)).collect();
        let t = Track::from_points("s", &pts, false).unwrap();
        assert_eq!(t.elements.len(), 10);
        assert!(t.elements.iter().all(|e| e.radius_m().is_infinite()));
        assert!((t.length_m() - 5.0).abs() < 1e-12);
    }

    #[test]
    fn degenerate_point_lists_are_refused() {
        let one = [Point2::new(1.0, 2.0)];
        let err = Track::from_points("t", &one, false)
            .unwrap_err()
            .to_string();
        assert!(err.contains("at least 2 distinct points"), "{err}");
        let same = [Point2::new(1.0, 2.0); 5];
        let err = Track::from_points("t", &same, false)
            .unwrap_err()
            .to_string();
        assert!(err.contains("zero length"), "{err}");
        let nan = [Point2::new(0.0, 0.0), Point2::new(f64::NAN, 1.0)];
        assert!(Track::from_points("t", &nan, false).is_err());
        let fold = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(0.2, 0.1),
        ];
        let err = Track::from_points("t", &fold, false)
            .unwrap_err()
            .to_string();
        assert!(err.contains("turns back on itself"), "{err}");
    }
}
