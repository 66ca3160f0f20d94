//! Input edge: GPS logs as CSV (MODEL.md §2; thesis §2.6.2). Latitude/longitude columns
//! are found by name (`lat`, `GPS.Lat`, `gps_latitude_deg`, `lat (deg)`, ...), in degrees
//! or the loggers' integer 1e-7 degrees; optional time and speed columns, with units from
//! their names, become the lap's [`SpeedLog`]. Rows without a fix and standstill samples
//! are dropped, and the log is split into laps ([`crate::track::gps`]).

use super::xy_csv::{Row, Table};
use super::ImportOptions;
use crate::error::{Error, Result};
use crate::logged::SpeedLog;
use crate::track::gps::{self, LapSplit, LatLon, GATE_HALF_WIDTH_M};
use crate::track::source::{
    ChannelKind, CurvatureChannel, Geometry, RoadSample, SurfaceSource, TrackSource,
};
use nalgebra::Point2;
use std::path::{Path, PathBuf};

/// Altitude column names, best first (lower case; `(ft)` or `_ft` in feet, else metres).
const ALTITUDE: [&str; 18] = [
    "alt",
    "altitude",
    "gps altitude",
    "height_m",
    "alt_m",
    "altitude_m",
    "elevation",
    "elevation_m",
    "z_m",
    "alt (m)",
    "altitude (m)",
    "altitude [m]",
    "gps altitude (m)",
    "gps altitude [m]",
    "gps_altitude_m",
    "alt_ft",
    "altitude (ft)",
    "gps altitude (ft)",
];

/// Latitude column names, best first (lower case).
const LAT: [&str; 10] = [
    "lat",
    "latitude",
    "gps_latitude_deg",
    "gps.lat",
    "lat (deg)",
    "lat_deg",
    "latitude_deg",
    "gps_lat",
    "latitude (deg)",
    "gps latitude",
];
/// Words that make a column with `lat`/`long` in its name an acceleration, not a
/// coordinate (`g_lat`, `a_long_mps2`, `lat acc`).
const ACCELERATION_WORDS: [&str; 9] = [
    "g", "a", "acc", "accel", "lateral", "latacc", "gyro", "mps2", "ms2",
];

/// Longitude column names, best first (lower case).
const LON: [&str; 14] = [
    "lon",
    "lng",
    "long",
    "longitude",
    "gps_longitude_deg",
    "gps.lng",
    "gps.lon",
    "lon (deg)",
    "lon_deg",
    "lng_deg",
    "longitude_deg",
    "gps_lon",
    "longitude (deg)",
    "gps longitude",
];

/// How a time column is written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum TimeFormat {
    /// A number in a unit: this many seconds per unit.
    Number(f64),
    /// ISO 8601 date-time (or a number of seconds).
    Iso,
}

/// Time column names, best first, and their format.
const TIME: [(&str, TimeFormat); 17] = [
    ("time_s", TimeFormat::Number(1.0)),
    ("time (s)", TimeFormat::Number(1.0)),
    ("time [s]", TimeFormat::Number(1.0)),
    ("time [sec]", TimeFormat::Number(1.0)),
    ("timestamp_s", TimeFormat::Number(1.0)),
    ("timestamp(ms)", TimeFormat::Number(1e-3)),
    ("timestamp (ms)", TimeFormat::Number(1e-3)),
    ("timestamp_ms", TimeFormat::Number(1e-3)),
    ("time_ms", TimeFormat::Number(1e-3)),
    ("utc (ms)", TimeFormat::Number(1e-3)),
    ("utc_ms", TimeFormat::Number(1e-3)),
    ("gps_millis", TimeFormat::Number(1e-3)),
    ("millis", TimeFormat::Number(1e-3)),
    ("unixtime", TimeFormat::Iso),
    ("timestamp", TimeFormat::Iso),
    ("utc", TimeFormat::Iso),
    ("time", TimeFormat::Iso),
];

const MPH_MPS: f64 = 0.44704;
pub(crate) const KMH_MPS: f64 = 1.0 / 3.6;

/// Speed column names, best first: factor to m/s and why that unit.
const SPEED: [(&str, f64, &str); 18] = [
    ("gps_speed_mps", 1.0, "m/s, from its name"),
    ("speed_mps", 1.0, "m/s, from its name"),
    ("speed (m/s)", 1.0, "m/s, from its name"),
    ("speed [m/s]", 1.0, "m/s, from its name"),
    ("v_mps", 1.0, "m/s, from its name"),
    ("gps_speed_kph", KMH_MPS, "km/h, from its name"),
    ("speed_kph", KMH_MPS, "km/h, from its name"),
    ("speed_kmh", KMH_MPS, "km/h, from its name"),
    ("speed (km/h)", KMH_MPS, "km/h, from its name"),
    ("speed [km/h]", KMH_MPS, "km/h, from its name"),
    ("gps_speed [km/h]", KMH_MPS, "km/h, from its name"),
    ("speed_mph", MPH_MPS, "mph, from its name"),
    ("mph", MPH_MPS, "mph, from its name"),
    ("kph", KMH_MPS, "km/h, from its name"),
    (
        "ground_speed",
        MPH_MPS,
        "mph, assumed (the WSU logger's ground_speed is about 2.2 times the speed from positions)",
    ),
    ("speed", 1.0, "m/s, assumed (its name has no unit)"),
    ("gps_speed", 1.0, "m/s, assumed (its name has no unit)"),
    ("gps speed", 1.0, "m/s, assumed (its name has no unit)"),
];

/// The columns a GPS log is read from.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Columns {
    lat: usize,
    lon: usize,
    time: Option<(usize, TimeFormat)>,
    /// Column, factor to m/s, why that unit.
    speed: Option<(usize, f64, &'static str)>,
    /// A curvature channel (yaw rate or lateral acceleration).
    channel: Option<ChannelColumn>,
}

/// A yaw-rate or lateral-acceleration column and its unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChannelColumn {
    pub(crate) column: usize,
    pub(crate) kind: ChannelKind,
    /// Factor to SI (rad/s, m/s²).
    pub(crate) factor: f64,
    /// The unit's name, and whether the header gave it.
    pub(crate) unit: &'static str,
    pub(crate) unit_given: bool,
}

/// Standard gravity, m/s² (lateral acceleration logged in g).
pub(crate) const G_MPS2: f64 = 9.806_65;

/// The curvature channel of a lower-case header: a yaw rate (`yaw rate`, `yaw_rate`,
/// `yaw velocity`, `gyro z`, `gps_gyro`, `angular_rate_z`, `turn rate`) first, else a
/// lateral acceleration (`lateral acc`, `g force lat`, `gps latacc`, `g_lat`, `accel_y`,
/// `ay`). Units from the name (`deg/s`, `rad/s`, `[g]`, `m/s^2`, ...); without one a yaw
/// rate is taken as deg/s and an acceleration as g, and the other unit is tried against
/// the GPS path.
pub(crate) fn channel_column(lower: &[String]) -> Option<ChannelColumn> {
    let words = |h: &str| -> Vec<String> {
        h.split(|c: char| !c.is_alphanumeric())
            .filter(|w| !w.is_empty())
            .map(str::to_string)
            .collect()
    };
    let has = |w: &[String], x: &str| w.iter().any(|v| v == x);
    let yaw = |h: &str| -> Option<u8> {
        let w = words(h);
        if has(&w, "angle") || has(&w, "heading") {
            return None;
        }
        if has(&w, "yaw") || w.iter().any(|v| v.starts_with("yawrate")) {
            Some(0)
        } else if (has(&w, "gyro") && (has(&w, "z") || w.len() == 1 || has(&w, "gps")))
            || w.iter().any(|v| v == "gyroz" || v == "gyro_z")
        {
            Some(1)
        } else if has(&w, "angular") && has(&w, "z") {
            Some(2)
        } else if has(&w, "turn") && has(&w, "rate") {
            Some(3)
        } else {
            None
        }
    };
    let lateral = |h: &str| -> Option<u8> {
        let w = words(h);
        if ["latacc", "lateral", "glat", "latg", "lat_acc"]
            .iter()
            .any(|x| has(&w, x))
        {
            Some(0)
        } else if has(&w, "lat")
            && ["acc", "accel", "g", "force", "acceleration"]
                .iter()
                .any(|x| has(&w, x))
        {
            Some(1)
        } else if (has(&w, "ay") || has(&w, "a_y"))
            || (["acc", "accel", "acceleration"].iter().any(|x| has(&w, x)) && has(&w, "y"))
        {
            Some(2)
        } else {
            None
        }
    };
    let best = |f: &dyn Fn(&str) -> Option<u8>| -> Option<usize> {
        (0..lower.len())
            .filter_map(|i| f(&lower[i]).map(|r| (r, i)))
            .min()
            .map(|(_, i)| i)
    };
    let unit_of = |h: &str| -> Option<(f64, &'static str)> {
        let w = words(h);
        if h.contains("deg/s")
            || h.contains("°/s")
            || has(&w, "degps")
            || has(&w, "dps")
            || h.contains("deg_s")
        {
            Some((std::f64::consts::PI / 180.0, "deg/s"))
        } else if h.contains("rad/s") || has(&w, "radps") || h.contains("rad_s") {
            Some((1.0, "rad/s"))
        } else if h.contains("m/s^2")
            || h.contains("m/s2")
            || h.contains("m/s²")
            || has(&w, "mps2")
            || has(&w, "ms2")
            || h.contains("m/s/s")
        {
            Some((1.0, "m/s²"))
        } else if has(&w, "g") && !h.contains("deg") {
            Some((G_MPS2, "g"))
        } else {
            None
        }
    };
    if let Some(i) = best(&yaw) {
        let (factor, unit, given) = match unit_of(&lower[i]) {
            Some((f, u)) if u.contains("/s") && !u.contains('²') => (f, u, true),
            _ => (std::f64::consts::PI / 180.0, "deg/s", false),
        };
        return Some(ChannelColumn {
            column: i,
            kind: ChannelKind::YawRate,
            factor,
            unit,
            unit_given: given,
        });
    }
    let i = best(&lateral)?;
    let (factor, unit, given) = match unit_of(&lower[i]) {
        Some((f, u)) if u == "g" || u == "m/s²" => (f, u, true),
        _ => (G_MPS2, "g", false),
    };
    Some(ChannelColumn {
        column: i,
        kind: ChannelKind::Lateral,
        factor,
        unit,
        unit_given: given,
    })
}

/// One row with a fix.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sample {
    line: usize,
    fix: LatLon,
    time_s: Option<f64>,
    speed_mps: Option<f64>,
    /// The curvature channel, SI.
    channel: Option<f64>,
    /// Height, bank, grip and sector, where the log has them.
    road: RoadSample,
}

/// Read a GPS log: fixes projected to metres, rows without a fix, glitches and standstill
/// dropped, and the laps found.
pub fn read(path: &Path, opts: &ImportOptions) -> Result<GpsLog> {
    read_table(Table::read(path)?, opts)
}

/// [`read`] from a table already read.
pub(crate) fn read_table(table: Table, opts: &ImportOptions) -> Result<GpsLog> {
    let path_buf = table.path.clone();
    let path = path_buf.as_path();
    let name = table.name();
    let cols = columns(&table, opts)?;
    let mut notes = Vec::new();
    let parse_error = |line: Option<usize>, message: String| Error::Parse {
        path: path.into(),
        line,
        message,
    };

    // Rows with a fix; the rest counted.
    let needed = cols.lat.max(cols.lon) + 1;
    let mut raw: Vec<(usize, f64, f64, &Row)> = Vec::with_capacity(table.rows.len());
    let (mut no_fix, mut first_no_fix) = (0usize, None::<(usize, String)>);
    for row in &table.rows {
        if row.cells.len() < needed {
            return Err(parse_error(
                Some(row.line),
                format!(
                    "the row has {} cells; latitude and longitude are columns {} and {}",
                    row.cells.len(),
                    cols.lat + 1,
                    cols.lon + 1
                ),
            ));
        }
        let num = |c: usize| row.cells[c].parse::<f64>().ok().filter(|v| v.is_finite());
        match (num(cols.lat), num(cols.lon)) {
            (Some(lat), Some(lon)) if lat != 0.0 || lon != 0.0 => {
                raw.push((row.line, lat, lon, row));
            }
            _ => {
                no_fix += 1;
                if first_no_fix.is_none() {
                    first_no_fix = Some((
                        row.line,
                        format!("`{}`, `{}`", row.cells[cols.lat], row.cells[cols.lon]),
                    ));
                }
            }
        }
    }
    let lat_name = table.column_name(cols.lat);
    let lon_name = table.column_name(cols.lon);
    if raw.is_empty() {
        return Err(parse_error(
            None,
            format!(
                "no row has a GPS fix: latitude {lat_name} and longitude {lon_name} are empty, 0/0 or not numbers in all {} rows",
                table.rows.len()
            ),
        ));
    }
    // Degrees or integer 1e-7 degrees, by magnitude.
    let e7 = raw.iter().any(|r| r.1.abs() > 90.0 || r.2.abs() > 180.0);
    let scale = if e7 { 1e-7 } else { 1.0 };
    notes.push(if e7 {
        format!("latitude {lat_name} and longitude {lon_name} read as integer 1e-7 degrees (values beyond ±90°)")
    } else {
        format!("latitude {lat_name} and longitude {lon_name} read as degrees")
    });
    let road_cols = {
        let mut c = table.road_columns(&ALTITUDE, false);
        // Only the road's bank: a logger's `bank` is the car's roll.
        c.bank_deg = table.column(&["bank_deg"]);
        c
    };
    let mut labels = super::xy_csv::SectorLabels::default();
    let mut no_altitude = 0usize;
    let mut samples: Vec<Sample> = Vec::with_capacity(raw.len());
    let mut repeated = 0usize;
    for &(line, lat, lon, row) in &raw {
        let fix = LatLon {
            lat_deg: lat * scale,
            lon_deg: lon * scale,
        };
        if fix.lat_deg.abs() > 90.0 || fix.lon_deg.abs() > 180.0 {
            no_fix += 1;
            if first_no_fix.as_ref().is_none_or(|f| f.0 > line) {
                first_no_fix = Some((line, format!("{lat}, {lon} out of range")));
            }
            continue;
        }
        // A logger that writes faster than its GPS repeats the fix: keep the first.
        if samples.last().is_some_and(|s| s.fix == fix) {
            repeated += 1;
            continue;
        }
        let time_s = cols
            .time
            .and_then(|(c, f)| row.cells.get(c).and_then(|v| parse_time(v, f)));
        let speed_mps = cols.speed.and_then(|(c, factor, _)| {
            row.cells
                .get(c)
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .map(|v| v * factor)
        });
        let channel = cols.channel.and_then(|c| {
            row.cells
                .get(c.column)
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .map(|v| v * c.factor)
        });
        let road = if road_cols.any() {
            // A fix without its altitude (an empty cell) has no height.
            let mut cols = road_cols;
            if let Some((c, _)) = cols.z {
                if row.cells.get(c).is_none_or(|v| v.is_empty()) {
                    cols.z = None;
                    no_altitude += 1;
                }
            }
            table.road_sample(row, &cols, &mut labels, Point2::origin())?
        } else {
            RoadSample::default()
        };
        samples.push(Sample {
            line,
            fix,
            time_s,
            speed_mps,
            channel,
            road,
        });
    }
    if repeated > 0 {
        notes.push(format!(
            "{repeated} row{} repeat the fix before {} (the logger writes faster than its GPS updates): dropped ({} fixes left)",
            if repeated == 1 { "" } else { "s" },
            if repeated == 1 { "it" } else { "them" },
            samples.len()
        ));
    }
    if let Some((line, what)) = &first_no_fix {
        notes.push(format!(
            "{no_fix} row{} without a GPS fix dropped (empty, 0/0, not a number or out of range; the first is line {line}: {what})",
            if no_fix == 1 { "" } else { "s" }
        ));
    }

    // Time, if every fix has one and it increases.
    let mut time_s: Option<Vec<f64>> = samples.iter().map(|s| s.time_s).collect();
    if let (Some((c, _)), Some(t)) = (cols.time, &time_s) {
        if t.windows(2).any(|w| w[1] <= w[0]) {
            notes.push(format!(
                "time column {} does not increase from fix to fix: not used",
                table.column_name(c)
            ));
            time_s = None;
        } else {
            notes.push(format!("time from column {}", table.column_name(c)));
        }
    } else if let Some((c, _)) = cols.time {
        notes.push(format!(
            "time column {} is not a time in every row: not used",
            table.column_name(c)
        ));
    }
    if let Some((c, f)) = road_cols.z {
        notes.push(format!(
            "heights from column {} in {}{}",
            table.column_name(c),
            if f == 1.0 { "m" } else { "ft" },
            if no_altitude > 0 {
                format!(" ({no_altitude} fixes without one)")
            } else {
                String::new()
            }
        ));
    }
    let points = gps::project(&samples.iter().map(|s| s.fix).collect::<Vec<_>>());
    let mut speed_mps: Option<Vec<f64>> = match cols.speed {
        Some((c, _, why)) => {
            let speed: Option<Vec<f64>> = samples.iter().map(|s| s.speed_mps).collect();
            if speed.is_some() {
                notes.push(format!(
                    "speed from column {} in {why}",
                    table.column_name(c)
                ));
            } else {
                notes.push(format!(
                    "speed column {} is not a number in every row: not used",
                    table.column_name(c)
                ));
            }
            speed
        }
        None => None,
    };
    // A curvature channel needs a logged speed and a time (the distance is ∫ v dt).
    let channel: Option<(ChannelColumn, String, Vec<f64>)> = match cols.channel {
        Some(c) => {
            let what = match c.kind {
                ChannelKind::YawRate => "yaw rate",
                ChannelKind::Lateral => "lateral acceleration",
            };
            let values: Option<Vec<f64>> = samples.iter().map(|s| s.channel).collect();
            let speed_name = cols.speed.map(|(sc, _, _)| table.column_name(sc));
            match (values, speed_mps.is_some(), time_s.is_some()) {
                (Some(v), true, true) => Some((
                    c,
                    format!(
                        "{what} {} ({}, {}) over speed {}",
                        table.column_name(c.column),
                        c.unit,
                        if c.unit_given {
                            "from its name"
                        } else {
                            "assumed"
                        },
                        speed_name.unwrap_or_default()
                    ),
                    v,
                )),
                (None, _, _) => {
                    notes.push(format!(
                        "{what} column {} is not a number in every fix: not used",
                        table.column_name(c.column)
                    ));
                    None
                }
                _ => {
                    notes.push(format!(
                        "{what} column {} not used: curvature from it needs a logged speed and a time",
                        table.column_name(c.column)
                    ));
                    None
                }
            }
        }
        None => None,
    };
    if speed_mps.is_none() {
        if let Some(t) = &time_s {
            notes.push("no speed column: speed derived from positions and time".into());
            speed_mps = Some(gps::speed_from_positions(&points, t));
        }
    }

    // Glitches, then standstill.
    let run = gps::longest_clean_run(&points, time_s.as_deref());
    if run.len() < points.len() {
        notes.push(format!(
            "{} fix{} dropped around a jump in position (the log keeps lines {}–{})",
            points.len() - run.len(),
            if points.len() - run.len() == 1 {
                ""
            } else {
                "es"
            },
            samples[run.start].line,
            samples[run.end - 1].line
        ));
    }
    let keep: Vec<usize> = gps::moving(
        &points[run.clone()],
        speed_mps.as_ref().map(|v| &v[run.clone()]),
    )
    .into_iter()
    .map(|i| i + run.start)
    .collect();
    let dropped = run.len() - keep.len();
    if dropped > 0 {
        notes.push(format!(
            "{dropped} standstill sample{} dropped ({}within {} m of the last kept)",
            if dropped == 1 { "" } else { "s" },
            if speed_mps.is_some() {
                format!("under {} m/s, or ", gps::STANDSTILL_SPEED_MPS)
            } else {
                String::new()
            },
            gps::STANDSTILL_STEP_M
        ));
    }
    if keep.len() < 3 {
        return Err(parse_error(
            None,
            format!(
                "has {} usable GPS fix{} after dropping rows without a fix and standstill samples; a track needs at least 3",
                keep.len(),
                if keep.len() == 1 { "" } else { "es" }
            ),
        ));
    }

    let moving_pts: Vec<Point2<f64>> = keep.iter().map(|&i| points[i]).collect();
    // Laps are found on the line with its noise calmed: noise larger than the spacing
    // makes the raw polyline zigzag, far longer than the line, and its lengths and gate
    // crossings unreliable. The laps' samples are the raw ones.
    let split = match crate::track::estimate::noise_from_points(&[&moving_pts]) {
        Some(noise_m) if noise_m > 0.2 => gps::split_laps(
            &crate::track::estimate::calmed(&moving_pts, noise_m),
            GATE_HALF_WIDTH_M,
        ),
        _ => gps::split_laps(&moving_pts, GATE_HALF_WIDTH_M),
    };
    Ok(GpsLog {
        name,
        path: path.into(),
        lines: keep.iter().map(|&i| samples[i].line).collect(),
        channel: channel.map(|(c, from, v)| LoggedChannel {
            kind: c.kind,
            from,
            unit_given: c.unit_given,
            alternative: alternative(c),
            value: keep.iter().map(|&i| v[i]).collect(),
        }),
        speed_mps: speed_mps.map(|v| keep.iter().map(|&i| v[i]).collect()),
        time_s: time_s.map(|t| keep.iter().map(|&i| t[i]).collect()),
        road: road_cols.any().then(|| {
            keep.iter()
                .map(|&i| RoadSample {
                    at: points[i],
                    ..samples[i].road
                })
                .collect()
        }),
        points_m: moving_pts,
        split,
        notes,
    })
}

/// Read a GPS log and return its selected lap (or the whole path, if it never comes back
/// through its start and no lap was asked for).
pub fn load(path: &Path, opts: &ImportOptions) -> Result<TrackSource> {
    from_table(Table::read(path)?, opts)
}

/// [`load`] from the file's bytes; `path` names the file in messages and the track.
pub fn parse(path: &Path, bytes: &[u8], opts: &ImportOptions) -> Result<TrackSource> {
    from_table(Table::parse(path, bytes)?, opts)
}

/// [`load`] from a table already read.
pub(crate) fn from_table(table: Table, opts: &ImportOptions) -> Result<TrackSource> {
    read_table(table, opts)?.lap_source(opts)
}

/// A GPS log after projection and clean-up: the moving samples and the laps in them.
#[derive(Debug, Clone, PartialEq)]
pub struct GpsLog {
    /// Display name (the file name).
    pub name: String,
    /// The file.
    pub path: PathBuf,
    /// Moving samples in local metres (x east, y north from the first fix).
    pub points_m: Vec<Point2<f64>>,
    /// 1-based file line of each sample.
    pub lines: Vec<usize>,
    /// Speed at each sample (logged, or derived from positions and time), m/s.
    pub speed_mps: Option<Vec<f64>>,
    /// Time of each sample, s.
    pub time_s: Option<Vec<f64>>,
    /// A curvature channel (yaw rate or lateral acceleration) at each sample, where the
    /// log has one beside a logged speed and a time.
    pub channel: Option<LoggedChannel>,
    /// The laps.
    pub split: LapSplit,
    /// What was assumed and dropped so far.
    pub notes: Vec<String>,
    /// Height, bank, grip and sector at each moving sample, where the log has them.
    pub road: Option<Vec<RoadSample>>,
}

/// A curvature channel of a GPS log, at each moving sample.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedChannel {
    /// Yaw rate or lateral acceleration.
    pub kind: ChannelKind,
    /// What it is read from, for the notes.
    pub from: String,
    /// Whether the unit was in the column's name.
    pub unit_given: bool,
    /// The other plausible unit (factor from the assumed SI value, name).
    pub alternative: Option<(f64, &'static str)>,
    /// The channel, SI (rad/s or m/s²).
    pub value: Vec<f64>,
}

/// The other unit an unnamed channel could be in: rad/s for a yaw rate assumed in deg/s,
/// m/s² for an acceleration assumed in g.
pub(crate) fn alternative(c: ChannelColumn) -> Option<(f64, &'static str)> {
    match (c.unit_given, c.kind) {
        (true, _) => None,
        (false, ChannelKind::YawRate) => Some((180.0 / std::f64::consts::PI, "rad/s")),
        (false, ChannelKind::Lateral) => Some((1.0 / G_MPS2, "m/s²")),
    }
}

impl GpsLog {
    /// The lap `opts.lap` (default: the first complete one) as a closed track source with
    /// its speed log; without any lap, the whole path as one course (unless a lap or a
    /// circuit was asked for).
    pub fn lap_source(self, opts: &ImportOptions) -> Result<TrackSource> {
        let GpsLog {
            name,
            path,
            points_m,
            lines,
            speed_mps,
            time_s,
            channel,
            split,
            mut notes,
            road,
        } = self;
        let fail = |message: String| Error::Track {
            source_name: path.display().to_string(),
            message,
        };
        let mut others: Vec<Vec<Point2<f64>>> = Vec::new();
        // (lap number, first sample, one past the last) of the other complete laps.
        let mut other_spans: Vec<(usize, usize, usize)> = Vec::new();
        let (range, closed) = if split.laps.is_empty() {
            if opts.lap.is_some() || opts.closed == Some(true) {
                return Err(fail(format!(
                    "no complete lap: the path never comes back within {GATE_HALF_WIDTH_M} m of its start{}",
                    opts.lap.map_or(String::new(), |l| format!(" (lap {l} was asked for)"))
                )));
            }
            notes.push(format!(
                "no complete lap: the path never comes back within {GATE_HALF_WIDTH_M} m of its start; imported as one course ({:.1} m), a circuit if it ends where it began",
                gps::path_length_m(&points_m)
            ));
            (0..points_m.len(), opts.closed)
        } else {
            let complete = split.complete();
            let lengths: Vec<f64> = split.laps.iter().map(|l| l.length_m).collect();
            let list = lap_list(&lengths, &complete);
            notes.push(format!(
                "{} lap{} found (start gate {:.1} m after the first moving sample, line {}): {}",
                split.laps.len(),
                if split.laps.len() == 1 { "" } else { "s" },
                split.gate_distance_m,
                split.gate.map_or(0, |g| lines[g.index]),
                list
            ));
            let chosen = match opts.lap {
                Some(n) if n >= 1 && n <= split.laps.len() => n - 1,
                Some(n) => {
                    return Err(fail(format!(
                        "lap {n} was asked for, but the log has {} lap{} (1 to {})",
                        split.laps.len(),
                        if split.laps.len() == 1 { "" } else { "s" },
                        split.laps.len()
                    )))
                }
                None => complete.first().copied().unwrap_or(0),
            };
            let lap = split.laps[chosen];
            notes.push(format!(
                "lap {} selected: {:.1} m, lines {}–{}{}",
                chosen + 1,
                lap.length_m,
                lines[lap.start],
                lines[lap.end - 1],
                if complete.contains(&chosen) {
                    ""
                } else {
                    "; it is INCOMPLETE (its length is far from the other laps'): the circuit it makes is not the one driven"
                }
            ));
            // Every other complete lap is another measurement of the same line.
            if complete.contains(&chosen) {
                others = complete
                    .iter()
                    .filter(|&&i| i != chosen)
                    .map(|&i| points_m[split.laps[i].start..split.laps[i].end].to_vec())
                    .collect();
                other_spans = complete
                    .iter()
                    .filter(|&&i| i != chosen)
                    .map(|&i| (i + 1, split.laps[i].start, split.laps[i].end))
                    .collect();
            }
            (lap.start..lap.end, Some(opts.closed.unwrap_or(true)))
        };
        let lap_pts = points_m[range.clone()].to_vec();
        let lap_number = split
            .laps
            .iter()
            .position(|l| l.start == range.start)
            .map_or(1, |i| i + 1);
        let speed_v = if channel.is_some() {
            speed_mps.clone()
        } else {
            None
        };
        let log = speed_mps.map(|v| {
            let mut distance_m = Vec::with_capacity(range.len());
            let mut d = 0.0;
            for (j, p) in lap_pts.iter().enumerate() {
                if j > 0 {
                    d += (p - lap_pts[j - 1]).norm();
                }
                distance_m.push(d);
            }
            let time = time_s.as_ref().map(|t| {
                let t0 = t[range.start];
                t[range.clone()].iter().map(|x| x - t0).collect()
            });
            SpeedLog::new(
                path.display().to_string(),
                distance_m,
                v[range.clone()].to_vec(),
                time,
            )
        });
        let geometry = match (channel, &time_s, &speed_v) {
            (Some(ch), Some(t), Some(v)) => {
                // Each pass with the next lap's first fix (a circuit's lap runs to it).
                let mut spans = vec![(lap_number, range.start, range.end)];
                if closed == Some(true) {
                    spans.extend(other_spans.iter().copied());
                }
                let end = |e: usize| {
                    if closed == Some(true) && e < points_m.len() {
                        e + 1
                    } else {
                        e
                    }
                };
                if spans.len() > 1 {
                    notes.push(format!(
                        "{} laps fitted together as measurements of one line (lap {} gives the start and direction)",
                        spans.len(),
                        lap_number
                    ));
                }
                let laps = spans
                    .iter()
                    .map(|&(_, a, b)| points_m[a..end(b)].to_vec())
                    .collect();
                let pick = |x: &[f64]| -> Vec<Vec<f64>> {
                    spans
                        .iter()
                        .map(|&(_, a, b)| x[a..end(b)].to_vec())
                        .collect()
                };
                Geometry::Logged {
                    laps,
                    channel: CurvatureChannel {
                        kind: ch.kind,
                        from: ch.from.clone(),
                        unit_given: ch.unit_given,
                        alternative: ch.alternative,
                        value: pick(&ch.value),
                        speed_mps: pick(v),
                        time_s: pick(t),
                        lap_number: spans.iter().map(|s| s.0).collect(),
                    },
                }
            }
            _ if others.is_empty() || closed == Some(false) => Geometry::Points(lap_pts),
            _ => {
                notes.push(format!(
                    "{} laps fitted together as measurements of one line (lap {} gives the start and direction)",
                    others.len() + 1,
                    lap_number
                ));
                let mut laps = vec![lap_pts];
                laps.extend(others);
                Geometry::Laps(laps)
            }
        };
        // The road, from every pass of the line the geometry uses.
        let surface = road.map(|r| {
            let mut passes = vec![r[range.clone()].to_vec()];
            if closed == Some(true) {
                for &(_, a, b) in &other_spans {
                    passes.push(r[a..b].to_vec());
                }
            }
            SurfaceSource::Points(passes)
        });
        Ok(TrackSource {
            name,
            geometry,
            closed,
            log,
            notes,
            position_noise_m: None,
            surface,
        })
    }
}

/// Find the latitude, longitude, time and speed columns.
fn columns(table: &Table, opts: &ImportOptions) -> Result<Columns> {
    let lower = table.lower();
    let by_option = |given: &str, what: &str| -> Result<usize> {
        let g = given.trim().to_lowercase();
        if let Some(i) = lower.iter().position(|h| *h == g) {
            return Ok(i);
        }
        match g.trim_start_matches('#').parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n - 1),
            _ => Err(Error::Parse {
                path: table.path.clone(),
                line: Some(1),
                message: format!(
                    "no {what} column `{given}` (give a column name or a 1-based number; the file has {})",
                    table.columns_list()
                ),
            }),
        }
    };
    let headerless = || Error::Parse {
        path: table.path.clone(),
        line: Some(1),
        message: format!(
            "no header: give the latitude and longitude columns by number (the file has {})",
            table.columns_list()
        ),
    };
    let lat = match &opts.lat_col {
        Some(c) => by_option(c, "latitude")?,
        None if table.header.is_none() => return Err(headerless()),
        None => latitude_column(&lower).ok_or_else(|| table.missing("latitude column", &LAT))?,
    };
    let lon = match &opts.lon_col {
        Some(c) => by_option(c, "longitude")?,
        None if table.header.is_none() => return Err(headerless()),
        None => longitude_column(&lower).ok_or_else(|| table.missing("longitude column", &LON))?,
    };
    let time = time_column(&lower);
    let speed = speed_column(&lower);
    let channel = channel_column(&lower).filter(|c| c.column != lat && c.column != lon);
    Ok(Columns {
        lat,
        lon,
        time,
        speed,
        channel,
    })
}

/// The time column of a lower-case header, by name, and how it is written.
pub(crate) fn time_column(lower: &[String]) -> Option<(usize, TimeFormat)> {
    TIME.iter()
        .find_map(|&(n, f)| lower.iter().position(|h| h == n).map(|i| (i, f)))
}

/// The speed column of a header (lower case): a known name, else a name with `speed` and a
/// unit in it (`speed (mph)`, `GPS Speed [km/h]`). Returns the column, the factor to m/s
/// and why that unit.
pub(crate) fn speed_column(lower: &[String]) -> Option<(usize, f64, &'static str)> {
    SPEED
        .iter()
        .find_map(|&(n, f, why)| lower.iter().position(|h| h == n).map(|i| (i, f, why)))
        .or_else(|| {
            lower.iter().enumerate().find_map(|(i, h)| {
                if !h.contains("speed") || h.contains("vertical") || h.contains("wind") {
                    return None;
                }
                let (f, why) = if h.contains("km/h") || h.contains("kph") || h.contains("kmh") {
                    (KMH_MPS, "km/h, from its name")
                } else if h.contains("mph") {
                    (MPH_MPS, "mph, from its name")
                } else if h.contains("m/s") || h.contains("mps") {
                    (1.0, "m/s, from its name")
                } else {
                    return None;
                };
                Some((i, f, why))
            })
        })
}

/// A coordinate column: one of `exact`, else a name with one of the `tokens` as a word
/// (`GPS Lat [deg]`), but not an acceleration (`g_lat`, `lat acc`).
/// The latitude column of a lower-case header, by name.
fn latitude_column(lower: &[String]) -> Option<usize> {
    find_coordinate(lower, &LAT, &["lat", "latitude"])
}

/// The longitude column of a lower-case header, by name.
fn longitude_column(lower: &[String]) -> Option<usize> {
    find_coordinate(lower, &LON, &["lon", "lng", "long", "longitude"])
}

/// Whether a lower-case header has both coordinate columns (what makes a table a GPS log):
/// `a_lat_mps2` and `a_long_mps2`, lapsim's own accelerations, are not coordinates.
pub(crate) fn has_coordinates(lower: &[String]) -> bool {
    latitude_column(lower).is_some() && longitude_column(lower).is_some()
}

fn find_coordinate(lower: &[String], exact: &[&str], tokens: &[&str]) -> Option<usize> {
    exact
        .iter()
        .find_map(|n| lower.iter().position(|h| h == n))
        .or_else(|| {
            lower.iter().position(|h| {
                let words: Vec<&str> = h
                    .split(|c: char| !c.is_alphanumeric())
                    .filter(|w| !w.is_empty())
                    .collect();
                words.iter().any(|w| tokens.contains(w))
                    && !words.iter().any(|w| ACCELERATION_WORDS.contains(w))
            })
        })
}

/// A time cell in seconds.
pub(crate) fn parse_time(cell: &str, format: TimeFormat) -> Option<f64> {
    match format {
        TimeFormat::Number(factor) => cell.parse::<f64>().ok().map(|v| v * factor),
        TimeFormat::Iso => cell.parse::<f64>().ok().or_else(|| parse_iso8601_s(cell)),
    }
    .filter(|v| v.is_finite())
}

/// `YYYY-MM-DD[T ]HH:MM:SS[.fff][Z|±HH:MM]` as seconds since 1970 (UTC).
fn parse_iso8601_s(text: &str) -> Option<f64> {
    let text = text.trim();
    let (date, rest) = text.split_at_checked(10)?;
    let mut d = date.split('-');
    let (y, m, day): (i64, i64, i64) = (
        d.next()?.parse().ok()?,
        d.next()?.parse().ok()?,
        d.next()?.parse().ok()?,
    );
    if !(1..=12).contains(&m) || !(1..=31).contains(&day) {
        return None;
    }
    let rest = rest.strip_prefix(['T', ' '])?;
    let (clock, offset_s) = if let Some(c) = rest.strip_suffix('Z') {
        (c, 0.0)
    } else if let Some(i) = rest.rfind(['+', '-']).filter(|&i| i >= 8) {
        let (c, o) = rest.split_at(i);
        let sign = if o.starts_with('-') { -1.0 } else { 1.0 };
        let (oh, om) = o[1..].split_once(':').unwrap_or((&o[1..], "0"));
        (
            c,
            sign * (oh.parse::<f64>().ok()? * 3600.0 + om.parse::<f64>().ok()? * 60.0),
        )
    } else {
        (rest, 0.0)
    };
    let mut c = clock.split(':');
    let (hh, mm, ss): (f64, f64, f64) = (
        c.next()?.parse().ok()?,
        c.next()?.parse().ok()?,
        c.next().unwrap_or("0").parse().ok()?,
    );
    // Days from the civil date (Howard Hinnant's algorithm).
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468;
    Some(days as f64 * 86_400.0 + hh * 3600.0 + mm * 60.0 + ss - offset_s)
}

/// Most laps listed one by one in the import note; a longer log (a day's running) is
/// summarised: its first laps, its last, and the spread of their lengths.
const LISTED_LAPS: usize = 12;

/// The laps of a log for the import note, "1: 627.8 m, 2: 627.8 m (incomplete)".
fn lap_list(lengths_m: &[f64], complete: &[usize]) -> String {
    let item = |i: usize| {
        format!(
            "{}: {:.1} m{}",
            i + 1,
            lengths_m[i],
            if complete.contains(&i) {
                ""
            } else {
                " (incomplete)"
            }
        )
    };
    let n = lengths_m.len();
    if n <= LISTED_LAPS {
        return (0..n).map(item).collect::<Vec<_>>().join(", ");
    }
    // The spread of the complete laps' lengths (an out-lap or in-lap is partial and short).
    let spread: Vec<f64> = if complete.is_empty() {
        lengths_m.to_vec()
    } else {
        complete.iter().map(|&i| lengths_m[i]).collect()
    };
    let (lo, hi) = spread
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &l| {
            (a.min(l), b.max(l))
        });
    format!(
        "{}, … {} (complete laps {} of {n}, {} {lo:.1}–{hi:.1} m; --lap N picks one)",
        (0..3).map(item).collect::<Vec<_>>().join(", "),
        item(n - 1),
        complete.len(),
        if complete.is_empty() {
            "lengths"
        } else {
            "their lengths"
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_day_of_laps_is_summarised_not_listed() {
        let few = lap_list(&[627.8, 627.9, 300.0], &[0, 1]);
        assert_eq!(few, "1: 627.8 m, 2: 627.9 m, 3: 300.0 m (incomplete)");
        let mut day: Vec<f64> = (0..249).map(|i| 620.0 + f64::from(i % 7)).collect();
        day[248] = 100.0;
        let complete: Vec<usize> = (0..248).collect();
        let note = lap_list(&day, &complete);
        assert_eq!(
            note,
            "1: 620.0 m, 2: 621.0 m, 3: 622.0 m, … 249: 100.0 m (incomplete) \
             (complete laps 248 of 249, their lengths 620.0–626.0 m; --lap N picks one)"
        );
    }

    #[test]
    fn iso_times_are_seconds_since_1970() {
        assert_eq!(parse_iso8601_s("1970-01-01T00:00:00.000Z"), Some(0.0));
        assert_eq!(parse_iso8601_s("2000-03-01T00:00:01Z"), Some(951_868_801.0));
        assert_eq!(
            parse_iso8601_s("2000-03-01T01:00:01+01:00"),
            Some(951_868_801.0)
        );
        assert_eq!(
            parse_iso8601_s("2026-05-02T02:41:15.500Z").map(|t| t % 60.0),
            Some(15.5)
        );
        assert_eq!(parse_iso8601_s("not a time"), None);
    }

    #[test]
    fn coordinate_columns_are_found_by_name_but_not_lateral_g() {
        let h = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let lower = h(&["g_lat", "gps lat [deg]", "gps lon [deg]"]);
        assert_eq!(find_coordinate(&lower, &LAT, &["lat", "latitude"]), Some(1));
        let lower = h(&["utc (ms)", "lat (deg)", "lon (deg)", "g_lat"]);
        assert_eq!(find_coordinate(&lower, &LAT, &["lat", "latitude"]), Some(1));
        assert_eq!(find_coordinate(&lower, &LON, &["lon"]), Some(2));
        assert_eq!(
            find_coordinate(&h(&["g_lat", "lateral"]), &LAT, &["lat"]),
            None
        );
        // lapsim's own velocity.csv: accelerations, not coordinates.
        let own = h(&["distance_m", "a_long_mps2", "a_lat_mps2", "v_out_mps"]);
        assert!(!has_coordinates(&own));
        assert!(has_coordinates(&h(&[
            "time",
            "gps lat [deg]",
            "gps long [deg]"
        ])));
    }

    #[test]
    fn curvature_channels_are_found_by_the_names_loggers_export() {
        let find = |names: &[&str]| {
            let lower: Vec<String> = names.iter().map(|s| s.to_lowercase()).collect();
            channel_column(&lower).map(|c| (c.column, c.kind, c.unit, c.unit_given))
        };
        use ChannelKind::{Lateral, YawRate};
        let deg = "deg/s";
        assert_eq!(
            find(&["Time", "GPS Speed", "Yaw Rate"]),
            Some((2, YawRate, deg, false))
        );
        assert_eq!(
            find(&["lat", "lon", "Lateral Acc [g]", "Yaw Rate [rad/s]"]),
            Some((3, YawRate, "rad/s", true))
        );
        assert_eq!(
            find(&["lat", "lon", "G Force Lat"]),
            Some((2, Lateral, "g", true))
        );
        assert_eq!(
            find(&["GPS_LatAcc", "GPS_Heading"]),
            Some((0, Lateral, "g", false))
        );
        assert_eq!(
            find(&["accel_x_mps2", "accel_y_mps2", "angular_rate_z_degps"]),
            Some((2, YawRate, deg, true))
        );
        assert_eq!(
            find(&["accel x (m/s²)", "accel y (m/s²)"]),
            Some((1, Lateral, "m/s²", true))
        );
        assert_eq!(
            find(&["gyro x (deg/s)", "gyro z (deg/s)", "turn rate (deg/s)"]),
            Some((1, YawRate, deg, true))
        );
        assert_eq!(
            find(&["Lateral Acceleration (m/s^2)"]),
            Some((0, Lateral, "m/s²", true))
        );
        // Coordinates, headings and other axes are not curvature channels.
        assert_eq!(
            find(&[
                "lat (deg)",
                "gps_latitude_deg",
                "heading (deg)",
                "accel x",
                "yaw angle"
            ]),
            None
        );
    }
}
