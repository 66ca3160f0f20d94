//! Input edge: distance–curvature profiles as other simulators export them (MODEL.md §2,
//! §3): `distance_m,curvature_1pm` with signed curvature (left positive), or a headerless
//! two-column table such as OpenLapSim's `MichiganEndurance2014.txt` (distance in m,
//! curvature in 1/m, tab-separated). Returned as [`Geometry::Curvature`]; the elements
//! come from the curvature itself ([`crate::track::Track::from_curvature`]).

use super::xy_csv::Table;
use super::ImportOptions;
use crate::error::{Error, Result};
use crate::track::source::{Geometry, SurfaceSource, TrackSource};
use crate::track::surface::{steps_from_samples, Surface};
use crate::track::MAX_ELEMENTS;
use std::path::Path;

const DISTANCE: [&str; 6] = [
    "distance_m",
    "distance",
    "s_m",
    "s",
    "dist_m",
    "distance [m]",
];
const CURVATURE: [&str; 5] = [
    "curvature_1pm",
    "curvature",
    "kappa",
    "kappa_radpm",
    "curvature [1/m]",
];

/// Column names of heights in curvature tables, m.
const ELEVATION: [&str; 6] = [
    "elevation_m",
    "elevation",
    "z_m",
    "height_m",
    "elevation [m]",
    "z",
];

/// A profile closes on itself when its heading turns by ±360° within this, rad, and
/// its end lands within [`CLOSING_FRACTION`] of its length from its start.
const CLOSING_TURN_RAD: f64 = 0.2;
/// See [`CLOSING_TURN_RAD`].
const CLOSING_FRACTION: f64 = 0.02;

/// Longest profile or segment table accepted, m: [`MAX_ELEMENTS`] elements at the longest
/// element length (50 m, `--element-length`). Nothing longer can become a track, so it is
/// refused before any loop walks it.
pub(crate) const MAX_LENGTH_M: f64 = MAX_ELEMENTS as f64 * 50.0;

/// Most integration steps [`closes_on_itself`] takes over the whole profile (beyond one
/// per row): its steps are 1 m, or longer on a profile over this many metres.
const CLOSING_STEPS: f64 = 1.0e5;

/// Read a curvature profile. It is a circuit when `opts.closed` says so or when its
/// curvature closes the line (a full turn that ends where it began); a circuit's length is
/// one typical step past its last sample ("the last row is one step before the line").
pub fn load(path: &Path, opts: &ImportOptions) -> Result<TrackSource> {
    from_table(Table::read(path)?, opts)
}

/// [`load`] from a table already read.
pub(crate) fn from_table(table: Table, opts: &ImportOptions) -> Result<TrackSource> {
    let path_buf = table.path.clone();
    let path = path_buf.as_path();
    let mut notes = Vec::new();
    let (d_col, k_col) = match &table.header {
        Some(_) => (
            table
                .column(&DISTANCE)
                .ok_or_else(|| table.missing("distance column", &DISTANCE))?,
            table
                .column(&CURVATURE)
                .ok_or_else(|| table.missing("curvature column", &CURVATURE))?,
        ),
        None => {
            notes
                .push("no header: columns 1 and 2 read as distance (m) and curvature (1/m)".into());
            (0, 1)
        }
    };
    let (mut distance_m, mut curvature_1pm) = (Vec::new(), Vec::new());
    let road = table.road_columns(&ELEVATION, false);
    let mut labels = super::xy_csv::SectorLabels::default();
    let mut samples = Vec::new();
    for row in &table.rows {
        let d = table.number(row, d_col)?;
        if road.any() {
            samples.push((
                d,
                table.road_sample(row, &road, &mut labels, nalgebra::Point2::origin())?,
            ));
        }
        let k = table.number(row, k_col)?;
        if let Some(&last) = distance_m.last() {
            if d <= last {
                return Err(Error::Parse {
                    path: path.into(),
                    line: Some(row.line),
                    message: format!(
                        "column {}: distance must increase ({d} m after {last} m)",
                        table.column_name(d_col)
                    ),
                });
            }
        } else if d < 0.0 {
            return Err(table.bad_cell(row, d_col, "a distance of at least 0 m"));
        }
        if k.is_nan() || k.abs() > 1.0 {
            return Err(table.bad_cell(
                row,
                k_col,
                "a curvature of at most 1 1/m in size (a 1 m radius; no car turns tighter)",
            ));
        }
        distance_m.push(d);
        curvature_1pm.push(k);
    }
    if distance_m.len() < 3 {
        return Err(Error::Parse {
            path: path.into(),
            line: None,
            message: format!(
                "has {} profile rows; a profile needs at least 3",
                distance_m.len()
            ),
        });
    }
    if curvature_1pm.iter().all(|&k| k >= 0.0) {
        notes.push(
            "curvature is never negative: probably |curvature|, so every turn is drawn as a left turn (lap time is unaffected)"
                .into(),
        );
    }
    let last_m = distance_m[distance_m.len() - 1];
    let mut steps: Vec<f64> = distance_m.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let lengths = Lengths {
        open_m: last_m,
        circuit_m: last_m + steps[steps.len() / 2],
    };
    check_length(path, None, lengths.open_m)?;
    let surface = road.any().then(|| {
        let pick =
            |f: &dyn Fn(&crate::track::source::RoadSample) -> Option<f64>| -> Vec<(f64, f64)> {
                samples
                    .iter()
                    .filter_map(|(d, r)| f(r).map(|v| (*d, v)))
                    .collect()
            };
        let sectors: Vec<(f64, u32)> = samples
            .iter()
            .filter_map(|(d, r)| r.sector.map(|k| (*d, k)))
            .collect();
        let heights = pick(&|r| r.z_m);
        SurfaceSource::Distance(Surface {
            heights: if heights.is_empty() {
                Vec::new()
            } else {
                vec![heights]
            },
            bank_deg: pick(&|r| r.bank_deg),
            grip: steps_from_samples(&pick(&|r| r.grip_factor)),
            sectors: steps_from_samples(&sectors),
            // A curvature table's heights may be measured: their noise is estimated.
            heights_exact: false,
        })
    });
    Ok(profile_source(
        table.name(),
        distance_m,
        curvature_1pm,
        lengths,
        opts.closed,
        notes,
        surface,
    ))
}

/// Refuse a course longer than [`MAX_LENGTH_M`] (before anything walks it); `line` is
/// the row that takes it over, when one does.
pub(crate) fn check_length(path: &Path, line: Option<usize>, length_m: f64) -> Result<()> {
    if length_m <= MAX_LENGTH_M {
        return Ok(());
    }
    Err(Error::Parse {
        path: path.into(),
        line,
        message: format!(
            "the course is {length_m:.3e} m long, over the limit of {MAX_LENGTH_M:.1e} m ({MAX_ELEMENTS} elements of at most 50 m): check the distances (metres?)"
        ),
    })
}

/// The length of a profile as an open course and as a circuit, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Lengths {
    /// Open: to the last sample (or the end of the last segment).
    pub open_m: f64,
    /// Closed: where the line comes back to the first sample.
    pub circuit_m: f64,
}

/// A curvature profile as a [`TrackSource`], closed as `closed` says or as
/// [`closes_on_itself`] finds.
pub(crate) fn profile_source(
    name: String,
    distance_m: Vec<f64>,
    curvature_1pm: Vec<f64>,
    lengths: Lengths,
    closed: Option<bool>,
    mut notes: Vec<String>,
    surface: Option<SurfaceSource>,
) -> TrackSource {
    let unsigned = curvature_1pm.iter().all(|&k| k >= 0.0);
    let closed = closed.unwrap_or_else(|| {
        let found = closes_on_itself(&distance_m, &curvature_1pm, lengths.circuit_m);
        if unsigned && !found {
            notes.push(
                "with unsigned curvature it cannot be told whether the line closes: an open course (--closed for a circuit)".into(),
            );
            return false;
        }
        notes.push(if found {
            "the curvature closes the line (a full turn back to the start): a circuit".into()
        } else {
            "the curvature does not close the line: an open course".into()
        });
        found
    });
    let length_m = if closed {
        lengths.circuit_m
    } else {
        lengths.open_m
    };
    TrackSource {
        name,
        geometry: Geometry::Curvature {
            distance_m,
            curvature_1pm,
            length_m,
        },
        closed: Some(closed),
        log: None,
        notes,
        position_noise_m: None,
        surface,
    }
}

/// Whether a profile (linear between samples, the last joining the first at
/// `length_m`) turns through ±360° and ends near where it began. Steps of 1 m, longer on
/// a profile over [`CLOSING_STEPS`] m, so the work is bounded by the row count plus
/// [`CLOSING_STEPS`] whatever the distances say.
pub(crate) fn closes_on_itself(distance_m: &[f64], curvature_1pm: &[f64], length_m: f64) -> bool {
    let (mut x, mut y, mut heading) = (0.0f64, 0.0f64, 0.0f64);
    let n = distance_m.len();
    let total = length_m - distance_m[0];
    if !(total.is_finite() && total > 0.0) {
        return false;
    }
    let max_step_m = (total / CLOSING_STEPS).max(1.0);
    for i in 0..n {
        let (s0, k0) = (distance_m[i], curvature_1pm[i]);
        let (s1, k1) = if i + 1 < n {
            (distance_m[i + 1], curvature_1pm[i + 1])
        } else {
            (length_m, curvature_1pm[0])
        };
        // Sub-steps of at most `max_step_m`: midpoint rule on the heading.
        let parts = ((s1 - s0) / max_step_m).ceil().max(1.0) as usize;
        let ds = (s1 - s0) / parts as f64;
        for p in 0..parts {
            let t = (p as f64 + 0.5) / parts as f64;
            let k = k0 + t * (k1 - k0);
            let mid = heading + 0.5 * k * ds;
            x += ds * mid.cos();
            y += ds * mid.sin();
            heading += k * ds;
        }
    }
    (heading.abs() - std::f64::consts::TAU).abs() < CLOSING_TURN_RAD
        && x.hypot(y) < CLOSING_FRACTION * total
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// A circle closes at any size, also where the steps are longer than 1 m (a profile
    /// over [`CLOSING_STEPS`] m); a straight and a half circle do not.
    #[test]
    fn circles_close_at_any_size_and_arcs_do_not() {
        for r in [10.0, 1.0e3, 1.0e6, 3.0e7] {
            let length = TAU * r;
            let d = [0.0, length / 3.0, 2.0 * length / 3.0];
            let k = [1.0 / r; 3];
            assert!(closes_on_itself(&d, &k, length), "r = {r}");
            let half = [0.0, length / 6.0, length / 3.0];
            assert!(!closes_on_itself(&half, &k, length / 2.0), "half, r = {r}");
            assert!(!closes_on_itself(&d, &[0.0; 3], length), "straight {r}");
        }
    }
}
