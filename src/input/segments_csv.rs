//! Input edge: segment tables as OptimumLap / OpenTRACK "shape data" list them (MODEL.md
//! §2): `type,length_m,radius_m` rows, type straight / left / right (case-insensitive),
//! turned into an exact piecewise-constant curvature profile.

use super::profile_csv::{check_length, profile_source, Lengths};
use super::xy_csv::Table;
use super::ImportOptions;
use crate::error::{Error, Result};
use crate::track::source::{SurfaceSource, TrackSource};
use crate::track::surface::Surface;
use std::path::Path;

const TYPE: [&str; 4] = ["type", "segment", "kind", "section"];
const LENGTH: [&str; 5] = [
    "length_m",
    "length",
    "section length",
    "section length [m]",
    "section_length_m",
];
const RADIUS: [&str; 5] = [
    "radius_m",
    "radius",
    "corner radius",
    "corner radius [m]",
    "corner_radius_m",
];

/// How far inside each segment end its two samples sit, m (at most a quarter of the
/// segment): [`crate::track::Track::from_curvature`] interpolates linearly between
/// samples, so the step from one curvature to the next happens within 2 mm.
const EDGE_M: f64 = 1e-3;

/// The kind of one segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentKind {
    /// No curvature.
    Straight,
    /// Constant radius, turning left (positive curvature).
    Left,
    /// Constant radius, turning right.
    Right,
}

/// Read a segment table. Closure: `opts.closed`, else whether the segments close the line.
pub fn load(path: &Path, opts: &ImportOptions) -> Result<TrackSource> {
    from_table(Table::read(path)?, opts)
}

/// [`load`] from a table already read.
pub(crate) fn from_table(table: Table, opts: &ImportOptions) -> Result<TrackSource> {
    let path_buf = table.path.clone();
    let path = path_buf.as_path();
    if table.header.is_none() {
        return Err(Error::Parse {
            path: path.into(),
            line: Some(1),
            message: "no header: expected columns type,length_m,radius_m".into(),
        });
    }
    let type_col = table
        .column(&TYPE)
        .ok_or_else(|| table.missing("segment type column", &TYPE))?;
    let length_col = table
        .column(&LENGTH)
        .ok_or_else(|| table.missing("length column", &LENGTH))?;
    let radius_col = table.column(&RADIUS);
    let (mut distance_m, mut curvature_1pm) = (Vec::new(), Vec::new());
    let mut start_m = 0.0;
    let road = table.road_columns(&[], true);
    let mut labels = super::xy_csv::SectorLabels::default();
    let mut surface = Surface {
        heights_exact: true,
        ..Surface::default()
    };
    let mut heights = vec![(0.0, 0.0)];
    for row in &table.rows {
        let kind = match row.cells.get(type_col).map(|c| c.to_ascii_lowercase()) {
            Some(t) if t == "straight" => SegmentKind::Straight,
            Some(t) if t == "left" => SegmentKind::Left,
            Some(t) if t == "right" => SegmentKind::Right,
            _ => return Err(table.bad_cell(row, type_col, "straight, left or right")),
        };
        let length = table.number(row, length_col)?;
        if length <= 0.0 {
            return Err(table.bad_cell(row, length_col, "a length above 0 m"));
        }
        let curvature = match kind {
            SegmentKind::Straight => 0.0,
            SegmentKind::Left | SegmentKind::Right => {
                let Some(col) = radius_col else {
                    return Err(table.missing("radius column (needed by turns)", &RADIUS));
                };
                let r = table.number(row, col)?;
                if r <= 0.0 {
                    return Err(table.bad_cell(row, col, "a radius above 0 m"));
                }
                if kind == SegmentKind::Left {
                    1.0 / r
                } else {
                    -1.0 / r
                }
            }
        };
        check_length(path, Some(row.line), start_m + length)?;
        let edge = EDGE_M.min(0.25 * length);
        if road.any() {
            let r = table.road_sample(row, &road, &mut labels, nalgebra::Point2::origin())?;
            if let Some(c) = road.grade_pct {
                let z0 = heights[heights.len() - 1].1;
                heights.push((
                    start_m + length,
                    z0 + table.grade_pct(row, c)? / 100.0 * length,
                ));
            }
            if let Some(b) = r.bank_deg {
                // On a turn, positive banks into it.
                let b = if kind == SegmentKind::Right { -b } else { b };
                surface
                    .bank_deg
                    .extend([(start_m + edge, b), (start_m + length - edge, b)]);
            }
            if let Some(g) = r.grip_factor {
                surface.grip.push((start_m, g));
            }
            if let Some(k) = r.sector {
                surface.sectors.push((start_m, k));
            }
        }
        distance_m.extend([start_m + edge, start_m + length - edge]);
        curvature_1pm.extend([curvature, curvature]);
        start_m += length;
    }
    if distance_m.len() < 2 {
        return Err(Error::Parse {
            path: path.into(),
            line: None,
            message: "has no segments".into(),
        });
    }
    let lengths = Lengths {
        open_m: start_m,
        circuit_m: start_m,
    };
    if heights.len() > 1 {
        surface.heights = vec![heights];
    }
    Ok(profile_source(
        table.name(),
        distance_m,
        curvature_1pm,
        lengths,
        opts.closed,
        Vec::new(),
        road.any().then_some(SurfaceSource::Distance(surface)),
    ))
}
