//! Logged speed as CSV (`--log FILE`): a distance column and a speed column, found by
//! name, with units from the name: `distance_m` (or `distance`, `dist_m`); `speed_mps`,
//! `speed_kph` / `speed_kmh`, `speed_mph` (or `speed`, taken as m/s); optionally `time_s`.
//! Rows without a number in distance or speed are skipped; a row that cannot be read
//! names its line. The file is read by the same table reader as the track tables
//! (comma, tab or semicolon; a byte-order mark skipped). A GPS log with a speed column is read through [`super::gps_csv`]: its
//! speed against the distance along its own path.

use crate::error::{Error, Result};
use crate::logged::SpeedLog;
use std::path::Path;

const DISTANCE: [&str; 4] = ["distance_m", "distance", "dist_m", "s_m"];
/// Speed column names, best first, and their factor to m/s (`v_out_mps`: lapsim's own
/// `velocity.csv`, whose `distance_m` is where each element ends, so an earlier run can be
/// compared with this one).
const SPEED: [(&str, f64); 9] = [
    ("speed_mps", 1.0),
    ("v_mps", 1.0),
    ("speed", 1.0),
    ("speed_kph", 1.0 / 3.6),
    ("speed_kmh", 1.0 / 3.6),
    ("speed_km/h", 1.0 / 3.6),
    ("speed_mph", 0.44704),
    ("v_kph", 1.0 / 3.6),
    ("v_out_mps", 1.0),
];
const TIME: [&str; 2] = ["time_s", "time"];
/// Fastest logged speed believed, m/s (720 km/h): above it the unit is wrong.
const MAX_SPEED_MPS: f64 = 200.0;

/// Read a logged-speed CSV.
pub fn load(path: &Path) -> Result<SpeedLog> {
    // A GPS log (latitude/longitude and a speed column) is a logged lap too: its speed
    // against the distance along its own path, of its first complete lap.
    let table = super::xy_csv::Table::read(path)?;
    // So is a log without positions (time, speed and a curvature channel), where it has no
    // distance column of its own.
    let kind = super::sniff_table(&table);
    let has_distance = table.lower().iter().any(|h| DISTANCE.contains(&h.as_str()));
    let channels = matches!(kind, Ok(super::CsvKind::Channels)) && !has_distance;
    if matches!(kind, Ok(super::CsvKind::Gps)) || channels {
        let source = if matches!(kind, Ok(super::CsvKind::Gps)) {
            super::gps_csv::from_table(table, &super::ImportOptions::default())?
        } else {
            super::channel_csv::from_table(table, &super::ImportOptions::default())?
        };
        return source.log.ok_or_else(|| Error::Parse {
            path: path.into(),
            line: Some(1),
            message: "is a GPS log without a speed column: nothing to compare with".into(),
        });
    }
    let fail = |line: Option<usize>, message: String| Error::Parse {
        path: path.into(),
        line,
        message,
    };
    let header = table.lower();
    let find = |names: &[&str]| header.iter().position(|h| names.contains(&h.as_str()));
    let d_col = find(&DISTANCE).ok_or_else(|| {
        fail(
            Some(1),
            format!(
                "no distance column (expected one of {}; found {})",
                DISTANCE.join(", "),
                table.columns_list()
            ),
        )
    })?;
    let (s_col, factor) = SPEED
        .iter()
        .find_map(|&(name, f)| header.iter().position(|h| h == name).map(|i| (i, f)))
        .or_else(|| super::gps_csv::speed_column(&header).map(|(i, f, _)| (i, f)))
        .ok_or_else(|| {
            let names: Vec<&str> = SPEED.iter().map(|s| s.0).collect();
            fail(
                Some(1),
                format!(
                    "no speed column (expected one of {}; found {})",
                    names.join(", "),
                    table.columns_list()
                ),
            )
        })?;
    let t_col = find(&TIME);
    let (mut distance, mut speed, mut time) = (Vec::new(), Vec::new(), Vec::new());
    for row in &table.rows {
        let num = |col: usize| {
            row.cells
                .get(col)
                .and_then(|f| f.parse::<f64>().ok())
                .filter(|v| v.is_finite())
        };
        let (Some(d), Some(v)) = (num(d_col), num(s_col)) else {
            continue;
        };
        if distance.last().is_some_and(|&last| d < last) {
            return Err(fail(
                Some(row.line),
                format!(
                    "distance goes backwards ({d} m after {} m)",
                    distance[distance.len() - 1]
                ),
            ));
        }
        let mps = v * factor;
        if !(0.0..=MAX_SPEED_MPS).contains(&mps) {
            return Err(fail(
                Some(row.line),
                format!(
                    "column {}: expected a speed between 0 and {MAX_SPEED_MPS} m/s, found `{}`",
                    table.column_name(s_col),
                    row.cells[s_col]
                ),
            ));
        }
        let t = t_col.and_then(num);
        if let (Some(t), Some(Some(last))) = (t, time.last()) {
            if t < *last {
                return Err(fail(
                    Some(row.line),
                    format!("time goes backwards ({t} s after {last} s)"),
                ));
            }
        }
        distance.push(d);
        speed.push(mps);
        time.push(t);
    }
    if distance.len() < 2 {
        return Err(fail(
            None,
            "has fewer than two rows with a distance and a speed".into(),
        ));
    }
    if speed.iter().all(|&v| v == 0.0) {
        return Err(fail(
            None,
            "the logged speed is 0 m/s in every row: the car never moves, so the log has no lap time".into(),
        ));
    }
    if distance[distance.len() - 1] <= distance[0] {
        return Err(fail(
            None,
            format!(
                "the distance does not advance (every row is at {} m): expected distance along the lap",
                distance[0]
            ),
        ));
    }
    let time = time.iter().copied().collect::<Option<Vec<f64>>>();
    Ok(SpeedLog::new(
        path.display().to_string(),
        distance,
        speed,
        time,
    ))
}
