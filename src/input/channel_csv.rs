//! Input edge: logs without positions (issue 13, item 3), what a MoTeC or AiM logger
//! without GPS exports: a time, a speed (`GPS Speed`, `Speed`, `Ground Speed`, `Wheel
//! Speed`, in km/h or m/s) and a yaw rate (`Yaw Rate`, deg/s) or a lateral acceleration
//! (`Lateral Acc`, `G Force Lat`, g). The track is the log's curvature profile: κ = r / v
//! or a_y / v² along the distance ∫ v dt, built by the same path as a GPS log's channel
//! ([`Geometry::Logged`] without passes of positions; [`crate::track::gps::channel_profile`]).
//! Units come from the columns' names as for a GPS log; where a name has none they are
//! decided from the values' size (there is no GPS path to check them against), with a note.

use super::gps_csv::{self, ChannelColumn, TimeFormat, G_MPS2, KMH_MPS};
use super::xy_csv::Table;
use super::ImportOptions;
use crate::error::{Error, Result};
use crate::logged::SpeedLog;
use crate::track::gps::{COMPLETE_LAP_TOLERANCE, STANDSTILL_SPEED_MPS};
use crate::track::source::{ChannelKind, CurvatureChannel, Geometry, TrackSource};

/// A speed without a unit in its name above this (its 99th percentile) is km/h, else m/s:
/// 40 m/s is 144 km/h, beyond a Formula Student car, and 40 km/h is slower than any lap.
pub const SPEED_UNIT_SPLIT: f64 = 40.0;

const MPH_MPS: f64 = 0.44704;

/// The lateral acceleration a car's turning is judged against when a channel's unit is not
/// in its name, m/s² (1.5 g): the unit whose 99th-percentile r·v (or a_y) is nearer to it,
/// by ratio, is taken. The candidates differ by 57.3 (deg/s, rad/s) or 9.81 (g, m/s²), so
/// the split lies at 0.2 g for a yaw rate in deg/s and 4.8 g for an acceleration in g.
pub const TYPICAL_LATERAL_MPS2: f64 = 15.0;

/// The columns a log without positions is read from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Columns {
    time: Option<(usize, TimeFormat)>,
    /// Column, factor to m/s (`None`: decide from the values), why that unit.
    speed: (usize, Option<f64>, &'static str),
    channel: Option<ChannelColumn>,
}

/// The speed column of a lower-case header: one [`gps_csv::speed_column`] knows (whose unit
/// is its name's, or an assumption where its name has none), else a name with the word
/// `speed` in it (`Ground Speed`, `Vehicle Speed`, `Wheel Speed FL`), a car's speed before
/// a wheel's, whose unit is decided from its values. Engine, motor and wind speeds are not.
pub(crate) fn speed_column(lower: &[String]) -> Option<(usize, Option<f64>, &'static str)> {
    if let Some((i, f, why)) = gps_csv::speed_column(lower) {
        // A name without a unit: decided from the values here (no GPS path).
        return Some((i, (!why.contains("assumed")).then_some(f), why));
    }
    let words = |h: &str| -> Vec<String> {
        h.split(|c: char| !c.is_alphanumeric())
            .filter(|w| !w.is_empty())
            .map(str::to_string)
            .collect()
    };
    (0..lower.len())
        .filter_map(|i| {
            let w = words(&lower[i]);
            let has = |x: &str| w.iter().any(|v| v == x);
            if !has("speed")
                || [
                    "engine", "motor", "wind", "vertical", "rpm", "fan", "pump", "shaft", "target",
                ]
                .iter()
                .any(|x| has(x))
            {
                return None;
            }
            let rank = if has("wheel") { 1 } else { 0 };
            Some((rank, i))
        })
        .min()
        .map(|(_, i)| (i, None, "decided from its values"))
}

/// Whether a lower-case header is a log without positions (a speed and a curvature channel;
/// the caller has found no coordinates).
pub(crate) fn is_channel_log(lower: &[String]) -> bool {
    speed_column(lower).is_some() && gps_csv::channel_column(lower).is_some()
}

/// Read a log without positions as an open course (a circuit with `opts.closed`).
pub(crate) fn from_table(table: Table, opts: &ImportOptions) -> Result<TrackSource> {
    let path = table.path.clone();
    let header = table.lower();
    // A units row under the header (MoTeC and AiM exports: `s`, `km/h`, `deg/s`): every
    // cell that is not empty is not a number. Its units are read as part of the names.
    let units: Option<Vec<String>> = table
        .rows
        .first()
        .filter(|r| {
            r.cells.iter().any(|c| !c.is_empty())
                && r.cells
                    .iter()
                    .all(|c| c.is_empty() || (c.parse::<f64>().is_err() && c.len() <= 16))
        })
        .map(|r| r.cells.iter().map(|c| c.to_lowercase()).collect());
    let lower: Vec<String> = match &units {
        Some(u) => header
            .iter()
            .enumerate()
            .map(|(i, h)| match u.get(i).filter(|c| !c.is_empty()) {
                Some(unit) => format!("{h} [{unit}]"),
                None => h.clone(),
            })
            .collect(),
        None => header.clone(),
    };
    let parse_error = |line: Option<usize>, message: String| Error::Parse {
        path: path.clone(),
        line,
        message,
    };
    let speed = speed_column(&lower).ok_or_else(|| {
        parse_error(
            Some(1),
            format!("no speed column ({})", table.columns_list()),
        )
    })?;
    // The time by its name; a units row may say it is in milliseconds.
    let time = gps_csv::time_column(&header).map(|(c, f)| {
        match units.as_ref().and_then(|u| u.get(c)).map(String::as_str) {
            Some("ms" | "msec") => (c, TimeFormat::Number(1e-3)),
            Some("s" | "sec") => (c, TimeFormat::Number(1.0)),
            _ => (c, f),
        }
    });
    let cols = Columns {
        time,
        speed,
        channel: gps_csv::channel_column(&lower).filter(|c| c.column != speed.0),
    };
    let Some(ch) = cols.channel else {
        return Err(parse_error(Some(1), no_channel_message(&table, speed.0)));
    };
    let Some((tc, tf)) = cols.time else {
        return Err(parse_error(
            Some(1),
            format!(
                "a log without positions needs a time column beside its speed {} (the distance is ∫ v dt; expected `Time`, `time_s`, `Time [s]`, `timestamp_ms`, ...); the file has {}",
                table.column_name(speed.0),
                table.columns_list()
            ),
        ));
    };
    let (sc, ch_col) = (speed.0, ch.column);
    // A lateral acceleration beside a yaw rate, both with their units named: a_y = r v
    // tells a speed's unit where its name has none.
    let cross = (speed.1.is_none() && ch.kind == ChannelKind::YawRate && ch.unit_given)
        .then(|| {
            let mut others = lower.clone();
            others[ch_col].clear();
            gps_csv::channel_column(&others)
        })
        .flatten()
        .filter(|c| c.kind == ChannelKind::Lateral && c.unit_given && c.column != sc);
    let mut notes = Vec::new();
    if let (Some(_), Some(row)) = (&units, table.rows.first()) {
        notes.push(format!(
            "units from the row under the header (line {})",
            row.line
        ));
    }

    // Rows with a time, a speed and the channel; time increasing.
    let mut rows: Vec<(usize, f64, f64, f64)> = Vec::with_capacity(table.rows.len());
    // The logger's lap number at each row, where the log has one.
    let lap_col = lap_column(&header);
    let mut lap_of: Vec<Option<i64>> = Vec::new();
    // The cross-check's lateral acceleration at each row, SI.
    let mut lateral: Vec<Option<f64>> = Vec::new();
    let (mut bad, mut first_bad, mut back) = (0usize, None::<usize>, 0usize);
    for row in table.rows.iter().skip(usize::from(units.is_some())) {
        let num = |c: usize| {
            row.cells
                .get(c)
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
        };
        let t = row.cells.get(tc).and_then(|v| gps_csv::parse_time(v, tf));
        match (t, num(sc), num(ch_col)) {
            (Some(t), Some(v), Some(c)) => {
                if rows.last().is_some_and(|r| t <= r.1) {
                    back += 1;
                    continue;
                }
                rows.push((row.line, t, v, c));
                lateral.push(cross.and_then(|x| num(x.column).map(|a| a * x.factor)));
                lap_of.push(lap_col.and_then(num).map(|l| l.round() as i64));
            }
            _ => {
                bad += 1;
                first_bad.get_or_insert(row.line);
            }
        }
    }
    if let Some(line) = first_bad {
        notes.push(format!(
            "{bad} row{} without a number in the time, speed or channel column dropped (the first is line {line})",
            if bad == 1 { "" } else { "s" }
        ));
    }
    if back > 0 {
        notes.push(format!(
            "{back} row{} whose time does not increase dropped",
            if back == 1 { "" } else { "s" }
        ));
    }

    // The speed's unit.
    let p99 = |x: &mut Vec<f64>| -> f64 {
        if x.is_empty() {
            return 0.0;
        }
        x.sort_by(f64::total_cmp);
        x[((x.len() - 1) as f64 * 0.99).round() as usize]
    };
    let (speed_factor, speed_unit) = match speed.1 {
        Some(f) => (f, speed.2.to_string()),
        None => {
            let top = p99(&mut rows.iter().map(|r| r.2.abs()).collect());
            // a_y against r times the speed's values: the factor to m/s.
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (r, a) in rows.iter().zip(&lateral) {
                if let Some(a) = a {
                    let x = r.3 * ch.factor * r.2;
                    sxy += x * a;
                    sxx += x * x;
                }
            }
            let fitted = (sxx > 0.0 && sxy > 0.0).then(|| sxy / sxx);
            if let (Some(q), Some(x)) = (fitted, cross) {
                let (f, unit) = [(1.0, "m/s"), (KMH_MPS, "km/h"), (MPH_MPS, "mph")]
                    .into_iter()
                    .min_by(|a, b| (q / a.0).ln().abs().total_cmp(&(q / b.0).ln().abs()))
                    .expect("candidates");
                (
                    f,
                    format!(
                        "{unit}, from the lateral acceleration {} against the yaw rate times the speed (a_y = r v: {q:.3} m/s per unit; its name has no unit)",
                        table.column_name(x.column)
                    ),
                )
            } else if top > SPEED_UNIT_SPLIT {
                (
                    KMH_MPS,
                    format!("km/h, from its values (its name has no unit; its 99th percentile, {top:.1}, would be {:.0} km/h in m/s)", top * 3.6),
                )
            } else {
                (
                    1.0,
                    format!("m/s, from its values (its name has no unit; its 99th percentile, {top:.1}, would be {:.1} m/s in km/h)", top / 3.6),
                )
            }
        }
    };
    notes.push(format!(
        "speed from column {} in {speed_unit}",
        table.column_name(sc)
    ));
    let v_all: Vec<f64> = rows.iter().map(|r| r.2 * speed_factor).collect();

    // Distance over every row, then standstill dropped: the time between the moving rows
    // either side of a stop is set to keep the distance (a trapezoid over the stop).
    let mut dist = vec![0.0; rows.len()];
    for i in 1..rows.len() {
        dist[i] = dist[i - 1] + 0.5 * (v_all[i] + v_all[i - 1]) * (rows[i].1 - rows[i - 1].1);
    }
    let keep: Vec<usize> = (0..rows.len())
        .filter(|&i| v_all[i] >= STANDSTILL_SPEED_MPS)
        .collect();
    let dropped = rows.len() - keep.len();
    if dropped > 0 {
        notes.push(format!(
            "{dropped} standstill row{} dropped (under {STANDSTILL_SPEED_MPS} m/s: no curvature there)",
            if dropped == 1 { "" } else { "s" }
        ));
    }
    if keep.len() < 4 {
        return Err(parse_error(
            None,
            format!(
                "has {} row{} with a time, a speed and the channel while moving; a track needs at least 4",
                keep.len(),
                if keep.len() == 1 { "" } else { "s" }
            ),
        ));
    }
    let mut time_s = vec![0.0; keep.len()];
    let mut distance_m = vec![0.0; keep.len()];
    for j in 1..keep.len() {
        let (a, b) = (keep[j - 1], keep[j]);
        let step_m = dist[b] - dist[a];
        distance_m[j] = distance_m[j - 1] + step_m;
        time_s[j] = time_s[j - 1]
            + if b == a + 1 {
                rows[b].1 - rows[a].1
            } else {
                step_m / (0.5 * (v_all[a] + v_all[b]))
            };
    }
    let speed_mps: Vec<f64> = keep.iter().map(|&i| v_all[i]).collect();
    let raw: Vec<f64> = keep.iter().map(|&i| rows[i].3).collect();

    // The channel's unit: its name's, else the one whose turning is a car's.
    let (what, si_name) = match ch.kind {
        ChannelKind::YawRate => ("yaw rate", "r·v"),
        ChannelKind::Lateral => ("lateral acceleration", "a_y"),
    };
    let (factor, unit, how) = if ch.unit_given {
        (ch.factor, ch.unit, "from its name".to_string())
    } else {
        let (alt_factor, alt_unit) =
            gps_csv::alternative(ch).expect("a unit not given has an alternative");
        let lateral = |f: f64| -> f64 {
            p99(&mut raw
                .iter()
                .zip(&speed_mps)
                .map(|(c, v)| match ch.kind {
                    ChannelKind::YawRate => (c * f * v).abs(),
                    ChannelKind::Lateral => (c * f).abs(),
                })
                .collect())
        };
        let (assumed, other) = (lateral(ch.factor), lateral(ch.factor * alt_factor));
        let off = |a: f64| (a / TYPICAL_LATERAL_MPS2).ln().abs();
        let shown = |a: f64| format!("{a:.1} m/s² ({:.2} g)", a / G_MPS2);
        if assumed > 0.0 && off(other) < off(assumed) {
            (
                ch.factor * alt_factor,
                alt_unit,
                format!(
                    "from its values (its name has no unit; in {alt_unit} its {si_name} reaches {} at the 99th percentile, in {} {})",
                    shown(other),
                    ch.unit,
                    shown(assumed)
                ),
            )
        } else {
            (
                ch.factor,
                ch.unit,
                format!(
                    "from its values (its name has no unit; in {} its {si_name} reaches {} at the 99th percentile, in {alt_unit} {})",
                    ch.unit,
                    shown(assumed),
                    shown(other)
                ),
            )
        }
    };
    let value: Vec<f64> = raw.iter().map(|c| c * factor).collect();
    let channel_name = table.column_name(ch_col);
    let speed_name = table.column_name(sc);
    notes.push(format!(
        "{what} from column {channel_name} in {unit}, {how}"
    ));
    // The laps, where the logger numbers them: the first and last stretches are the out-
    // and in-laps; the rest are complete where their length is the others'.
    let laps: Vec<(i64, std::ops::Range<usize>)> = match lap_col {
        Some(_) => {
            let mut out: Vec<(i64, std::ops::Range<usize>)> = Vec::new();
            for (j, &i) in keep.iter().enumerate() {
                let Some(l) = lap_of[i] else { continue };
                match out.last_mut() {
                    Some((n, r)) if *n == l => r.end = j + 1,
                    _ => out.push((l, j..j + 1)),
                }
            }
            // A number held for fewer than a few samples is a glitch of the column, not a
            // lap: its rows join the lap before (and a lap split by it is one again).
            let mut merged: Vec<(i64, std::ops::Range<usize>)> = Vec::new();
            for (n, r) in out {
                let glitch = r.len() < MIN_LAP_SAMPLES;
                match merged.last_mut() {
                    Some((m, q)) if glitch || *m == n => q.end = r.end,
                    _ => merged.push((n, r)),
                }
            }
            merged
        }
        None => Vec::new(),
    };
    // A lap runs from its first sample to the next lap's first (which its pass keeps, so
    // that the pass spans the whole lap, not one sample interval less).
    let spans: Vec<std::ops::Range<usize>> = (0..laps.len())
        .map(|k| match laps.get(k + 1) {
            Some((_, next)) => laps[k].1.start..next.start + 1,
            None => laps[k].1.clone(),
        })
        .collect();
    let lap_length = |r: &std::ops::Range<usize>| distance_m[r.end - 1] - distance_m[r.start];
    let complete: Vec<usize> = if laps.len() >= 3 {
        let inner: Vec<f64> = spans[1..laps.len() - 1].iter().map(lap_length).collect();
        let mut sorted = inner.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        (1..laps.len() - 1)
            .filter(|&k| (inner[k - 1] - median).abs() <= COMPLETE_LAP_TOLERANCE * median)
            .collect()
    } else {
        Vec::new()
    };
    let chosen: Option<usize> = match (opts.lap, lap_col) {
        (Some(n), Some(c)) => match (0..laps.len())
            .filter(|&k| laps[k].0 == n as i64)
            .min_by_key(|k| !complete.contains(k))
        {
            Some(k) => Some(k),
            None => {
                return Err(parse_error(
                    None,
                    format!(
                        "lap {n} was asked for, but the lap column {} numbers {}",
                        table.column_name(c),
                        if laps.is_empty() {
                            "no lap".to_string()
                        } else {
                            format!(
                                "laps {} to {}",
                                laps[0].0,
                                laps[laps.len() - 1].0
                            )
                        }
                    ),
                ))
            }
        },
        (Some(n), None) => {
            return Err(parse_error(
                Some(1),
                format!(
                    "lap {n} was asked for, but a log without positions is split into laps only by a lap-number column (`Lap`, `Lap Number`, ...); the file has {}",
                    table.columns_list()
                ),
            ))
        }
        (None, _) => complete.first().copied(),
    };
    let slice = |r: &std::ops::Range<usize>| -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let (d0, t0) = (distance_m[r.start], time_s[r.start]);
        (
            value[r.clone()].to_vec(),
            speed_mps[r.clone()].to_vec(),
            time_s[r.clone()].iter().map(|t| t - t0).collect(),
            distance_m[r.clone()].iter().map(|d| d - d0).collect(),
        )
    };
    let (passes, lap_numbers, closed, log_part) = match (chosen, lap_col) {
        (Some(k), Some(c)) => {
            let list: Vec<String> = laps
                .iter()
                .enumerate()
                .map(|(j, (n, _))| {
                    format!(
                        "{n}: {:.1} m{}",
                        lap_length(&spans[j]),
                        if complete.contains(&j) {
                            ""
                        } else if j == 0 {
                            " (out-lap)"
                        } else if j + 1 == laps.len() {
                            " (in-lap)"
                        } else {
                            " (not complete)"
                        }
                    )
                })
                .collect();
            notes.push(format!(
                "{} laps numbered by column {}: {}",
                laps.len(),
                table.column_name(c),
                list.join(", ")
            ));
            // The chosen lap first (its start is the track's), then every other
            // complete lap: more measurements of one line.
            let mut order = vec![k];
            if complete.contains(&k) {
                order.extend(complete.iter().copied().filter(|&j| j != k));
            }
            notes.push(format!(
                "lap {} selected{}",
                laps[k].0,
                if complete.contains(&k) {
                    format!(
                        ", {} complete lap{} fitted together",
                        order.len(),
                        if order.len() == 1 { "" } else { "s" }
                    )
                } else {
                    "; it is INCOMPLETE (an out- or in-lap, or its length is far from the others'): an open course unless --closed, and not the circuit driven".to_string()
                }
            ));
            let passes: Vec<_> = order.iter().map(|&j| slice(&spans[j])).collect();
            // Consecutive stretches are consecutive laps, whatever the logger's numbers
            // (a session reset repeats them).
            let numbers = order.iter().map(|&j| j + 1).collect();
            let first = slice(&spans[k]);
            // A complete lap is a circuit; an out- or in-lap asked for is an open course
            // unless --closed says otherwise.
            let closed = opts.closed.or(Some(complete.contains(&k)));
            (passes, numbers, closed, Some(first))
        }
        _ => {
            if let (Some(c), true) = (lap_col, !laps.is_empty()) {
                notes.push(format!(
                    "lap column {} numbers {} stretch{}, no complete lap between an out-lap and an in-lap: the log is one pass",
                    table.column_name(c),
                    laps.len(),
                    if laps.len() == 1 { "" } else { "es" }
                ));
            }
            let whole = 0..keep.len();
            (vec![slice(&whole)], vec![1], opts.closed, None)
        }
    };
    let length_m = passes[0].3[passes[0].3.len() - 1];
    notes.push(format!(
        "no positions in the log: the track is the curvature profile of its {what} {channel_name} over speed {speed_name}, {length_m:.1} m long (∫ v dt), {}; positive to the left as logged (no path to check the sign against)",
        if closed == Some(true) {
            "closed as a circuit"
        } else {
            "an open course (--closed for a circuit)"
        }
    ));
    let from = format!(
        "{what} {channel_name} ({unit}, {}) over speed {speed_name}",
        if ch.unit_given {
            "from its name"
        } else {
            "from its values"
        }
    );
    let log = match log_part {
        Some((_, v, t, d)) => SpeedLog::new(path.display().to_string(), d, v, Some(t)),
        None => SpeedLog::new(
            path.display().to_string(),
            distance_m,
            speed_mps,
            Some(time_s),
        ),
    };
    let mut channel = CurvatureChannel {
        kind: ch.kind,
        from,
        unit_given: true,
        alternative: None,
        value: Vec::new(),
        speed_mps: Vec::new(),
        time_s: Vec::new(),
        lap_number: lap_numbers,
    };
    for (v, sp, t, _) in passes {
        channel.value.push(v);
        channel.speed_mps.push(sp);
        channel.time_s.push(t);
    }
    Ok(TrackSource {
        name: table.name(),
        geometry: Geometry::Logged {
            laps: Vec::new(),
            channel,
        },
        closed,
        log: Some(log),
        notes,
        position_noise_m: None,
        surface: None,
    })
}

/// The column of the logger's lap number (`Lap`, `Lap Number`, `lap_no`, `Lap #`), by
/// its name without spaces and underscores; not a lap time or distance, nor a column
/// with a unit (`Lap [s]`).
fn lap_column(lower: &[String]) -> Option<usize> {
    lower.iter().position(|h| {
        let mut parts = h.splitn(2, ['[', '(']);
        let mut next = || -> String {
            parts
                .next()
                .unwrap_or("")
                .chars()
                .filter(|c| c.is_alphanumeric())
                .collect()
        };
        let (name, unit) = (next(), next());
        matches!(
            name.as_str(),
            "lap" | "lapnumber" | "lapno" | "lapnum" | "lapcount" | "lapindex" | "laps"
        ) && matches!(unit.as_str(), "" | "no" | "number" | "n")
    })
}

/// Fewest samples a lap number must hold to be a lap (fewer: a glitch of the column).
const MIN_LAP_SAMPLES: usize = 5;

/// A header with a speed but neither positions nor a curvature channel: what was found and
/// what is needed.
pub(crate) fn no_channel_message(table: &Table, speed_col: usize) -> String {
    format!(
        "a log with a speed ({}) but no positions needs a curvature channel: a yaw rate (`Yaw Rate`, deg/s or rad/s) or a lateral acceleration (`Lateral Acc`, `G Force Lat`, g or m/s²), with a time; or latitude/longitude (GPS) or x,y (m) columns. The file has {}",
        table.column_name(speed_col),
        table.columns_list()
    )
}
