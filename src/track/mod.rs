//! Track stage: an ordered centre line in metres turned into constant-radius elements
//! (thesis §2.6.3, eq. 2.4–2.7; MODEL.md §2–3).
//!
//! Every track source (generated pieces here; images, GPS logs and surveyed lines from
//! [`crate::input`]) ends as a list of points; [`Track::from_points`] is the one place
//! that checks them and measures each element's length and radius.

mod curvature;
pub mod estimate;
pub mod generate;
pub mod gps;
pub mod raster;
pub mod resample;
pub mod smooth;
pub mod source;

use crate::error::{Error, Result};
use nalgebra::{Point2, Vector2};

/// Largest number of elements a track may have (memory guard: 5 million elements is a
/// 2 500 km track at 0.5 m).
pub const MAX_ELEMENTS: usize = 5_000_000;

/// Largest coordinate accepted, m (10 000 km: any track on Earth, in any local frame).
pub const MAX_COORDINATE_M: f64 = 1.0e7;

/// |curvature| below this (a radius above 10⁹ m) is a straight: it absorbs the rounding
/// noise of collinear points so that straights report `R = ∞`.
const STRAIGHT_CURVATURE_1PM: f64 = 1e-9;

/// One distance step: a piece of track of constant radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    /// Length, m (eq. 2.7).
    pub length_m: f64,
    /// Signed curvature 1/R, 1/m: positive turns left, 0 on a straight.
    pub curvature_1pm: f64,
    /// Distance from the start line to the element's end, m.
    pub end_distance_m: f64,
    /// Position of the element's end, m.
    pub end: Point2<f64>,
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
        let mut elements = Vec::with_capacity(n_el);
        let mut distance_m = 0.0;
        for e in 0..n_el {
            let (a, b) = (at(e), at(e + 1));
            let length_m = (b - a).norm();
            distance_m += length_m;
            // Radius at the element's end point (MODEL.md §3); an open track's last
            // element has no point after it and takes the radius at its start.
            let curvature_1pm = if closed || e + 2 < pts.len() {
                curvature(a, b, at(e + 2))
            } else if e >= 1 {
                curvature(at(e - 1), a, b)
            } else {
                0.0
            };
            elements.push(Element {
                length_m,
                curvature_1pm,
                end_distance_m: distance_m,
                end: b,
            });
        }
        let track = Track {
            name: name.to_string(),
            closed,
            start: pts[0],
            elements,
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

    fn check_no_fold(&self) -> std::result::Result<(), String> {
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
        let chord = 2.0 * 20.0 * (std::f64::consts::PI / 251.0).sin();
        assert!((t.length_m() - 251.0 * chord).abs() < 1e-9);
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
