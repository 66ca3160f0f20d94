//! Input edge: reads car and track files and returns domain values. The only place, with
//! [`crate::output`], that touches the file system.
//!
//! Track sources all end as a [`crate::track::Track`] through [`tracks::load`], which
//! dispatches on the file's extension (and a CSV's header) and merges flags with the
//! track's sidecar file.

pub mod car_toml;
pub mod channel_csv;
pub mod cones;
pub mod events_toml;
pub mod gps_csv;
pub mod log_csv;
pub mod overrides;
pub mod png_map;
pub mod profile_csv;
pub mod segments_csv;
pub mod sidecar;
pub(crate) mod text;
pub mod tir;
pub mod track_toml;
pub mod tracks;
pub mod xy_csv;

use crate::error::{Error, Result};
use std::path::Path;

pub use car_toml::{load_car, load_car_with};
pub use tracks::{load_track, GpsOptions, MapOptions, Scale, TrackOptions};

/// What a CSV track importer may be told beyond the file itself.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ImportOptions {
    /// Latitude column of a GPS log, by name (case-insensitive) or 1-based number.
    pub lat_col: Option<String>,
    /// Longitude column of a GPS log, by name or 1-based number.
    pub lon_col: Option<String>,
    /// Which lap of a GPS log, from 1; `None` takes the first complete lap.
    pub lap: Option<usize>,
    /// Force a circuit (`Some(true)`) or an open course; `None` lets the file decide.
    pub closed: Option<bool>,
}

/// The kind of track a CSV (or tab-separated `.txt`) file holds, from its header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CsvKind {
    /// Latitude/longitude log ([`gps_csv`]).
    Gps,
    /// x, y in metres ([`xy_csv`]).
    Xy,
    /// Distance–curvature profile ([`profile_csv`]).
    Curvature,
    /// Straight/left/right segment table ([`segments_csv`]).
    Segments,
    /// Cone map with colour tags ([`cones`]).
    Cones,
    /// A log without positions: time, speed and a yaw rate or lateral acceleration
    /// ([`channel_csv`]).
    Channels,
}

/// Tell from a CSV's header which importer reads it. Headerless two-column files are a
/// curvature profile when the second column is a plausible curvature (|κ| ≤ 1 1/m) and
/// the first increases; coordinates in degrees spanning under half a degree are GPS
/// (their column order is not guessed: [`ImportOptions`] names it); anything else x, y.
pub fn sniff_csv(path: &Path) -> Result<CsvKind> {
    sniff_table(&xy_csv::Table::read(path)?)
}

/// [`sniff_csv`] of a table already read.
pub(crate) fn sniff_table(table: &xy_csv::Table) -> Result<CsvKind> {
    let path = table.path.as_path();
    let lower = table.lower();
    let has = |names: &[&str]| names.iter().any(|n| lower.iter().any(|h| h == n));
    let contains = |word: &str| lower.iter().any(|h| h.contains(word));
    if table.header.is_some() {
        let kind = if has(&["tag", "cone_type", "color", "colour"]) {
            Some(CsvKind::Cones)
        } else if has(&["type", "segment", "kind", "section"]) && contains("length") {
            Some(CsvKind::Segments)
        } else if contains("curvature") || has(&["kappa"]) {
            Some(CsvKind::Curvature)
        } else if gps_csv::has_coordinates(&lower) {
            Some(CsvKind::Gps)
        } else if has(&["x", "x_m"]) && has(&["y", "y_m"]) {
            Some(CsvKind::Xy)
        } else if channel_csv::is_channel_log(&lower) {
            Some(CsvKind::Channels)
        } else if let Some((c, _, _)) = channel_csv::speed_column(&lower) {
            return Err(Error::Parse {
                path: path.into(),
                line: Some(1),
                message: channel_csv::no_channel_message(table, c),
            });
        } else {
            None
        };
        return kind.ok_or_else(|| Error::Parse {
            path: path.into(),
            line: Some(1),
            message: format!(
                "not a track table: expected latitude/longitude (GPS), x,y (m), distance_m,curvature_1pm, type,length_m,radius_m or tag,x,y (cones); the file has {}",
                table.columns_list()
            ),
        });
    }
    let rows: Vec<(f64, f64)> = table
        .rows
        .iter()
        .take(200)
        .filter_map(|r| {
            Some((
                r.cells.first()?.parse().ok()?,
                r.cells.get(1)?.parse().ok()?,
            ))
        })
        .collect();
    if rows.len() < 3 {
        return Err(Error::Parse {
            path: path.into(),
            line: None,
            message: "no header and fewer than 3 rows of two numbers: not a track table".into(),
        });
    }
    let increasing = rows.windows(2).all(|w| w[1].0 > w[0].0);
    let small = rows.iter().all(|r| r.1.abs() <= 1.0);
    // One track's fixes span well under half a degree; a line in metres spans more.
    let span = |f: fn(&(f64, f64)) -> f64| {
        let v = rows.iter().map(f);
        v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
    };
    let degrees = rows
        .iter()
        .all(|r| r.0.abs() <= 180.0 && r.1.abs() <= 180.0)
        && span(|r| r.0) < 0.5
        && span(|r| r.1) < 0.5;
    Ok(if increasing && small {
        CsvKind::Curvature
    } else if degrees {
        CsvKind::Gps
    } else {
        CsvKind::Xy
    })
}

/// Read a regression check file (`lapsim check`).
pub fn load_check(path: &Path) -> Result<(crate::check::CheckFile, String)> {
    let text = text::read_text(path)?;
    let file: crate::check::CheckFile = text::parse_toml(path, &text)?;
    for (i, case) in file.case.iter().enumerate() {
        let bad = |key: &str, message: String| {
            let bad = crate::car::InvalidKey {
                key: format!("case[{}].{key}", i + 1),
                message,
            };
            text::invalid(path, &text, bad)
        };
        let tol = case.tolerance_pct;
        if !(tol.is_finite() && tol > 0.0) {
            return Err(bad("tolerance_pct", format!("must be > 0 (got {tol})")));
        }
        if let Some(Err(message)) = case.element_length_m.map(crate::check_element_length) {
            return Err(bad("element_length_m", message));
        }
        if let Some(t) = case.lap_time_s.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(bad(
                "lap_time_s",
                format!("must be a lap time above 0 s (got {t}); leave it out on a new case"),
            ));
        }
        let range = crate::solver::TOLERANCE_RANGE_MPS;
        if let Some(t) = case
            .tolerance_mps
            .filter(|t| !(t.is_finite() && range.contains(t)))
        {
            return Err(bad(
                "tolerance_mps",
                format!("must be between 1e-9 and 1 m/s (got {t})"),
            ));
        }
        for (key, p) in [("car", &case.car), ("track", &case.track)] {
            if p.as_os_str().is_empty() {
                return Err(bad(key, "must name a file".into()));
            }
        }
    }
    if file.case.is_empty() {
        return Err(Error::Parse {
            path: path.into(),
            line: None,
            message: "has no [[case]] tables".into(),
        });
    }
    Ok((file, text))
}
