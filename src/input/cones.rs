//! Input edge: cone maps as Formula Student driverless teams publish them (MODEL.md §2):
//! a CSV with a colour tag per cone, e.g. EUFS `tag,x,y,direction,...` (blue, yellow,
//! orange, big_orange, car_start) or EPFL `cone_type,X,Y,Z,...` (blue, yellow,
//! big_orange, small_orange), in metres. Blue cones are the left boundary, yellow the
//! right; the centre line is the midpoints between them, from the start (the car's start
//! pose, else the big orange cones).

use super::xy_csv::Table;
use super::ImportOptions;
use crate::error::{Error, Result};
use crate::track::source::{Geometry, TrackSource};
use nalgebra::{Point2, Vector2};
use std::path::Path;

const TAG: [&str; 6] = ["tag", "cone_type", "type", "color", "colour", "cone"];
const X: [&str; 3] = ["x", "x_m", "x [m]"];
const Y: [&str; 3] = ["y", "y_m", "y [m]"];

/// Spacing of the boundary samples the centre line is built from, m.
const SAMPLE_M: f64 = 0.5;
/// How far along the right boundary its match may move on per left sample, m.
const MATCH_AHEAD_M: f64 = 30.0;
/// Longest boundary a cone map may have, m: a driverless course is under 2 km; this
/// catches a mistyped coordinate before its samples are allocated.
pub const MAX_BOUNDARY_M: f64 = 100_000.0;
/// Sharpest turn between consecutive cones of one boundary, degrees.
const MAX_CONE_TURN_DEG: f64 = 100.0;

/// What a cone marks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConeKind {
    /// Blue: left boundary.
    Left,
    /// Yellow: right boundary.
    Right,
    /// Big orange: start/finish (and timing) line.
    BigOrange,
    /// Small orange: entry and exit lanes.
    Orange,
    /// The car's start pose (EUFS).
    CarStart,
}

impl ConeKind {
    fn parse(tag: &str) -> Option<ConeKind> {
        match tag.to_ascii_lowercase().as_str() {
            "blue" | "left" => Some(ConeKind::Left),
            "yellow" | "right" => Some(ConeKind::Right),
            "big_orange" | "orange_big" | "large_orange" => Some(ConeKind::BigOrange),
            "orange" | "small_orange" | "orange_small" => Some(ConeKind::Orange),
            "car_start" => Some(ConeKind::CarStart),
            _ => None,
        }
    }
}

/// One boundary in driving order.
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// Cone positions in order, m.
    pub cones: Vec<Point2<f64>>,
    /// Whether the chain came back to its first cone.
    pub closed: bool,
    /// Cones of this colour left out (too far from the chain: outliers, lanes).
    pub unused: usize,
}

impl Boundary {
    /// Length along the cones, m (back to the first on a closed boundary).
    pub fn length_m(&self) -> f64 {
        crate::track::resample::length_m(&self.cones, self.closed)
    }
}

/// Read a cone map and return its centre line.
pub fn load(path: &Path, opts: &ImportOptions) -> Result<TrackSource> {
    from_table(Table::read(path)?, opts)
}

/// [`load`] from the file's bytes; `path` names the file in messages and the track.
pub fn parse(path: &Path, bytes: &[u8], opts: &ImportOptions) -> Result<TrackSource> {
    from_table(Table::parse(path, bytes)?, opts)
}

/// [`load`] from a table already read.
pub(crate) fn from_table(table: Table, opts: &ImportOptions) -> Result<TrackSource> {
    let path_buf = table.path.clone();
    let path = path_buf.as_path();
    let tag_col = table
        .column(&TAG)
        .ok_or_else(|| table.missing("cone colour column", &TAG))?;
    let x_col = table
        .column(&X)
        .ok_or_else(|| table.missing("x column", &X))?;
    let y_col = table
        .column(&Y)
        .ok_or_else(|| table.missing("y column", &Y))?;
    let (mut left, mut right, mut big, mut orange, mut car) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), None);
    let mut other = 0usize;
    for row in &table.rows {
        let Some(kind) = row.cells.get(tag_col).and_then(|t| ConeKind::parse(t)) else {
            other += 1;
            continue;
        };
        let p = Point2::new(
            table.coordinate_m(row, x_col)?,
            table.coordinate_m(row, y_col)?,
        );
        match kind {
            ConeKind::Left => left.push(p),
            ConeKind::Right => right.push(p),
            ConeKind::BigOrange => big.push(p),
            ConeKind::Orange => orange.push(p),
            ConeKind::CarStart => car = car.or(Some(p)),
        }
    }
    if left.len() < 2 || right.len() < 2 {
        return Err(Error::Parse {
            path: path.into(),
            line: None,
            message: format!(
                "has {} blue (left) and {} yellow (right) cones in column {}; a centre line needs at least 2 of each",
                left.len(),
                right.len(),
                table.column_name(tag_col)
            ),
        });
    }
    let mut notes = Vec::new();
    let mean = |ps: &[Point2<f64>]| {
        Point2::from(ps.iter().map(|p| p.coords).sum::<Vector2<f64>>() / ps.len() as f64)
    };
    let start = if let Some(c) = car {
        notes.push("start at the car's start pose".into());
        c
    } else if !big.is_empty() {
        let gate = start_gate(&big);
        notes.push(start_note("big orange", big.len(), gate.len()));
        mean(&gate)
    } else if !orange.is_empty() {
        let gate = start_gate(&orange);
        notes.push(start_note("orange", orange.len(), gate.len()));
        mean(&gate)
    } else {
        notes.push(
            "no start marked (no car_start or orange cones): start at the first blue cone".into(),
        );
        left[0]
    };
    let (lb, boundary) = centre_line(&left, &right, start).map_err(|message| Error::Parse {
        path: path.into(),
        line: None,
        message,
    })?;
    notes.push(format!(
        "{} blue (left) cones ordered into {} boundary of {:.1} m, {} yellow (right) into {} one of {:.1} m{}",
        boundary.0.cones.len(),
        if boundary.0.closed { "a closed" } else { "an open" },
        boundary.0.length_m(),
        boundary.1.cones.len(),
        if boundary.1.closed { "a closed" } else { "an open" },
        boundary.1.length_m(),
        match boundary.0.unused + boundary.1.unused + other {
            0 => String::new(),
            1 => "; 1 cone not used (off the boundaries, or another tag)".to_string(),
            n => format!("; {n} cones not used (off the boundaries, or other tags)"),
        }
    ));
    Ok(TrackSource {
        name: table.name(),
        geometry: Geometry::Points(lb),
        closed: opts.closed,
        log: None,
        notes,
        position_noise_m: None,
        surface: None,
    })
}

/// A centre line and the (left, right) boundaries it lies between.
pub type CentreLine = (Vec<Point2<f64>>, (Boundary, Boundary));

/// The centre line between blue (`left`) and yellow (`right`) cones, from `start`, and
/// the two ordered boundaries. A boundary longer than [`MAX_BOUNDARY_M`] is refused
/// before it is sampled (each metre takes two samples).
pub fn centre_line(
    left: &[Point2<f64>],
    right: &[Point2<f64>],
    start: Point2<f64>,
) -> std::result::Result<CentreLine, String> {
    let nearest = |ps: &[Point2<f64>], p: Point2<f64>| {
        ps.iter()
            .copied()
            .min_by(|a, b| (a - p).norm().total_cmp(&(b - p).norm()))
            .unwrap_or(p)
    };
    // Driving direction: blue on the left, so forward is the right-to-left vector turned
    // a quarter turn clockwise.
    let across = nearest(left, start) - nearest(right, start);
    let forward = Vector2::new(across.y, -across.x)
        .try_normalize(1e-12)
        .unwrap_or_else(|| Vector2::new(1.0, 0.0));
    let l = order_boundary(left, start, forward);
    let r = order_boundary(right, start, forward);
    for (b, colour) in [(&l, "blue (left)"), (&r, "yellow (right)")] {
        let length_m = b.length_m();
        if length_m > MAX_BOUNDARY_M {
            return Err(format!(
                "the {colour} cones make a boundary {length_m:.3e} m long, over the limit of {MAX_BOUNDARY_M} m: check the coordinates (metres?)"
            ));
        }
    }
    let ls = densify(&l.cones, l.closed, SAMPLE_M);
    let rs = densify(&r.cones, r.closed, SAMPLE_M);
    let ahead = (MATCH_AHEAD_M / SAMPLE_M).ceil() as usize;
    let (nr, mut j) = (rs.len(), 0usize);
    // The first match: the nearest right sample anywhere.
    if let Some((k, _)) = rs
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - ls[0]).norm().total_cmp(&(b.1 - ls[0]).norm()))
    {
        j = k;
    }
    let mut centre: Vec<Point2<f64>> = Vec::with_capacity(ls.len());
    for p in &ls {
        // Move the match on (never back) to the nearest right sample within reach.
        let reach = if r.closed {
            ahead.min(nr - 1)
        } else {
            ahead.min(nr - 1 - j)
        };
        let mut best = (j, (rs[j % nr] - p).norm());
        for step in 1..=reach {
            let d = (rs[(j + step) % nr] - p).norm();
            if d < best.1 {
                best = (j + step, d);
            }
        }
        j = if r.closed { best.0 % nr } else { best.0 };
        let m = Point2::from(0.5 * (p.coords + rs[j].coords));
        if centre
            .last()
            .is_none_or(|q| (m - q).norm() >= crate::track::gps::STANDSTILL_STEP_M)
        {
            centre.push(m);
        }
    }
    Ok((centre, (l, r)))
}

/// Order one boundary's cones by chaining from the cone nearest `start` in the direction
/// `forward`: each next cone is the nearest one ahead (within [`MAX_CONE_TURN_DEG`]),
/// with sharper turns counted as farther, up to four typical spacings away. The chain is
/// closed when, with no cone left ahead, it comes back to its first cone.
pub fn order_boundary(
    cones: &[Point2<f64>],
    start: Point2<f64>,
    forward: Vector2<f64>,
) -> Boundary {
    let n = cones.len();
    let mut spacing: Vec<f64> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&k| k != i)
                .map(|k| (cones[k] - cones[i]).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .filter(|d| d.is_finite())
        .collect();
    spacing.sort_by(f64::total_cmp);
    let max_gap_m = 4.0
        * spacing
            .get(spacing.len() / 2)
            .copied()
            .unwrap_or(5.0)
            .max(0.5);
    let Some(first) = (0..n).min_by(|&a, &b| {
        (cones[a] - start)
            .norm()
            .total_cmp(&(cones[b] - start).norm())
    }) else {
        return Boundary {
            cones: Vec::new(),
            closed: false,
            unused: 0,
        };
    };
    let min_cos = MAX_CONE_TURN_DEG.to_radians().cos();
    let mut used = vec![false; n];
    used[first] = true;
    let mut order = vec![first];
    let mut dir = forward;
    let mut closed = false;
    loop {
        let cur = cones[order[order.len() - 1]];
        // The nearest acceptable cone ahead; back to the first only when none is left.
        let acceptable = |k: usize| {
            let v = cones[k] - cur;
            let d = v.norm();
            let cos = if d > 0.0 { v.dot(&dir) / d } else { -1.0 };
            (d > 0.0 && d <= max_gap_m && cos >= min_cos).then_some(d * (1.0 + 2.0 * (1.0 - cos)))
        };
        let best = (0..n)
            .filter(|&k| !used[k])
            .filter_map(|k| acceptable(k).map(|score| (k, score)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .or_else(|| {
                (order.len() >= 3)
                    .then(|| acceptable(first).map(|score| (first, score)))
                    .flatten()
            });
        let Some((k, _)) = best else { break };
        if k == first {
            closed = true;
            break;
        }
        dir = (cones[k] - cur).normalize();
        used[k] = true;
        order.push(k);
    }
    if !closed && order.len() >= 4 {
        closed = (cones[order[order.len() - 1]] - cones[first]).norm() <= max_gap_m;
    }
    Boundary {
        unused: n - order.len(),
        cones: order.into_iter().map(|i| cones[i]).collect(),
        closed,
    }
}

/// Points every `step_m` along a polyline (closed: back to the first point).
fn densify(points: &[Point2<f64>], closed: bool, step_m: f64) -> Vec<Point2<f64>> {
    let mut out = Vec::new();
    let n = points.len();
    let segments = if closed { n } else { n.saturating_sub(1) };
    for i in 0..segments {
        let (a, b) = (points[i], points[(i + 1) % n]);
        let parts = ((b - a).norm() / step_m).ceil().max(1.0) as usize;
        for p in 0..parts {
            out.push(a + (b - a) * (p as f64 / parts as f64));
        }
    }
    if !closed || n == 1 {
        if let Some(&last) = points.last() {
            out.push(last);
        }
    }
    out
}

/// The orange cones of the start gate. Straight-line maps (acceleration) mark both the
/// start and the finish gate in orange: when the cones fall into groups more than 20 m
/// apart, the start is the group nearest the map's origin (where driverless maps put the
/// car).
fn start_gate(cones: &[Point2<f64>]) -> Vec<Point2<f64>> {
    let mut groups: Vec<Vec<Point2<f64>>> = Vec::new();
    for &c in cones {
        match groups
            .iter_mut()
            .find(|g| g.iter().any(|q| (q - c).norm() <= 20.0))
        {
            Some(g) => g.push(c),
            None => groups.push(vec![c]),
        }
    }
    let centre =
        |g: &Vec<Point2<f64>>| g.iter().map(|p| p.coords).sum::<Vector2<f64>>() / g.len() as f64;
    groups
        .into_iter()
        .min_by(|a, b| centre(a).norm().total_cmp(&centre(b).norm()))
        .unwrap_or_default()
}

fn start_note(kind: &str, all: usize, gate: usize) -> String {
    if gate == all {
        format!("start at the {all} {kind} cones")
    } else {
        format!("start at the {gate} {kind} cones nearest the map's origin (of {all} in separate gates)")
    }
}
