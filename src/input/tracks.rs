//! Input edge: one seam for every track source. [`load`] picks the importer by the
//! file's extension (and, for CSV, by its header), merges flags with the file's sidecar,
//! and hands what the importer found to the pure build path
//! ([`crate::track::source::build`]: closure, smoothing, resampling, elements).

use super::{
    channel_csv, cones, gps_csv, png_map, profile_csv, segments_csv, sidecar, sniff_table,
    track_toml, xy_csv, CsvKind, ImportOptions,
};
use crate::error::{Error, Result};
use crate::track::smooth::MAX_SMOOTHING_M;
use crate::track::source::{self, Built, Processing, Smoothing, TrackSource};
use crate::track::Track;
use nalgebra::Point2;
use std::path::Path;

/// How a course map's pixels become metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// Metres per pixel.
    MetresPerPixel(f64),
    /// Scale so that the centre line has this length, m.
    TrackLength(f64),
}

impl Scale {
    /// Metres per pixel, checked: above 0, at most 100.
    pub fn metres_per_pixel(m: f64) -> std::result::Result<Scale, String> {
        if m.is_finite() && m > 0.0 && m <= 100.0 {
            Ok(Scale::MetresPerPixel(m))
        } else {
            Err(format!(
                "must be above 0 and at most 100 m per pixel (got {m})"
            ))
        }
    }

    /// A centre-line length, checked: 1 m to 1000 km.
    pub fn track_length(l: f64) -> std::result::Result<Scale, String> {
        if l.is_finite() && (1.0..=1.0e6).contains(&l) {
            Ok(Scale::TrackLength(l))
        } else {
            Err(format!("must be between 1 m and 1000 km (got {l})"))
        }
    }
}

/// A colour tolerance, checked: an RGB distance, 0 to 442 (black to white).
pub fn check_color_tolerance(t: f64) -> std::result::Result<f64, String> {
    if t.is_finite() && (0.0..=442.0).contains(&t) {
        Ok(t)
    } else {
        Err(format!(
            "must be between 0 and 442 (an RGB distance; got {t})"
        ))
    }
}

/// Settings of course-map import; `None` leaves the sidecar's (or the default).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MapOptions {
    /// The line's colour.
    pub track_color: Option<[u8; 3]>,
    /// RGB distance counted as the line's colour.
    pub color_tolerance: Option<f64>,
    /// Pixels to metres.
    pub scale: Option<Scale>,
    /// Start at the centre-line point nearest this pixel (x right, y down).
    pub start_px: Option<[f64; 2]>,
}

/// Settings of GPS-log import; `None` leaves the sidecar's (or the default).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GpsOptions {
    /// Latitude column's name.
    pub lat_col: Option<String>,
    /// Longitude column's name.
    pub lon_col: Option<String>,
    /// Which lap, from 1 (default: the first complete one).
    pub lap: Option<usize>,
}

/// How to turn a track file into elements. Flags fill these; `None` leaves the sidecar's
/// setting or the source's own.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackOptions {
    /// Element length to sample or resample to, m.
    pub element_length_m: f64,
    /// Gaussian smoothing width, m (0 for none); `None` leaves the sidecar's, else the
    /// geometry estimator's choice (`--smoothing auto`).
    pub smoothing_m: Option<f64>,
    /// A circuit or an open course, where the source cannot tell.
    pub closed: Option<bool>,
    /// Drive the line the other way.
    pub reverse: Option<bool>,
    /// Course maps.
    pub map: MapOptions,
    /// GPS logs.
    pub gps: GpsOptions,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            element_length_m: crate::DEFAULT_ELEMENT_LENGTH_M,
            smoothing_m: None,
            closed: None,
            reverse: None,
            map: MapOptions::default(),
            gps: GpsOptions::default(),
        }
    }
}

/// A course map as it was read, for plots of the extraction.
#[derive(Debug, Clone, PartialEq)]
pub struct MapImage {
    /// Width, px.
    pub width: usize,
    /// Height, px.
    pub height: usize,
    /// RGBA8 pixels, row-major, y down.
    pub rgba: Vec<u8>,
    /// The extracted centre line, px (x right, y down).
    pub points_px: Vec<Point2<f64>>,
    /// Metres per pixel used.
    pub m_per_px: f64,
}

impl MapImage {
    /// A point in metres (y up) as a pixel (y down).
    pub fn to_px(&self, p: Point2<f64>) -> Point2<f64> {
        Point2::new(
            p.x / self.m_per_px,
            self.height as f64 - p.y / self.m_per_px,
        )
    }
}

/// A track file read and built, with what it was built from.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    /// What the importer found, before smoothing and resampling (metres).
    pub source: TrackSource,
    /// How it was processed.
    pub processing: Processing,
    /// The result.
    pub built: Built,
    /// The course map, for an image source.
    pub map: Option<MapImage>,
}

/// Load a track file and build its elements; see [`load`] for the notes and the rest.
pub fn load_track(path: &Path, opts: &TrackOptions) -> Result<Track> {
    Ok(load(path, opts)?.built.track)
}

/// Load a track file, choosing the source by extension: `.png` course maps, `.toml`
/// generated tracks, `.csv`/`.txt` tables (by their header: GPS logs, x/y centre lines,
/// curvature profiles, segment tables, cone maps).
pub fn load(path: &Path, opts: &TrackOptions) -> Result<Loaded> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("png") {
        refuse_flags(&map_flags(opts), "course maps (.png)")?;
    }
    if !matches!(ext.as_deref(), Some("csv" | "txt" | "tsv")) {
        refuse_flags(&gps_flags(opts), "GPS logs")?;
    }
    match ext.as_deref() {
        Some("toml") => load_generated(path, opts),
        Some("png") => {
            let side = sidecar::read(path)?;
            png_map::load(path, opts, &side)
        }
        Some("csv" | "txt" | "tsv") => load_table(path, opts),
        other => Err(Error::Parse {
            path: path.to_path_buf(),
            line: None,
            message: format!(
                "unsupported track format {}: lapsim reads course maps (.png), generated tracks (.toml) and tables (.csv, .txt: GPS logs, x/y centre lines, curvature profiles, segment tables, cone maps)",
                other.map_or("(no extension)".to_string(), |e| format!("`.{e}`"))
            ),
        }),
    }
}

/// A generated track: used as sampled from its exact geometry, unless it is to be
/// smoothed, reversed or closed differently, when it goes through the common build.
fn load_generated(path: &Path, opts: &TrackOptions) -> Result<Loaded> {
    let generated = track_toml::load_generated(path, opts).map_err(|e| sidecar_hint(path, e))?;
    let track = generated.track;
    let points = track.points();
    let mut source = TrackSource {
        name: track.name.clone(),
        geometry: source::Geometry::Points(points.clone()),
        closed: Some(track.closed),
        log: None,
        notes: Vec::new(),
        position_noise_m: None,
        surface: generated.surface.map(source::SurfaceSource::Distance),
    };
    let mut processing = processing(opts, &sidecar::Found::default())?;
    // Exact geometry: auto has nothing to take out.
    if processing.smoothing == Smoothing::Auto {
        processing.smoothing = Smoothing::Gaussian { sigma_m: 0.0 };
    }
    let reverse = opts.reverse.unwrap_or(false);
    if processing.smoothing.gaussian_m() == 0.0
        && !reverse
        && processing.closed.is_none_or(|c| c == track.closed)
    {
        // Sampled from exact geometry: used as it is.
        return Ok(Loaded {
            source,
            processing,
            built: Built {
                track,
                points_m: points,
                notes: generated.fit.iter().map(|f| f.note()).collect(),
                log: None,
                fit: None,
                surface: generated.fit,
            },
            map: None,
        });
    }
    if reverse {
        source = reversed(source);
    }
    built_from(path, source, processing)
}

/// A table: its kind from its header, then its importer, the sidecar's settings under the
/// flags.
fn load_table(path: &Path, opts: &TrackOptions) -> Result<Loaded> {
    let side = sidecar::read(path)?;
    let s = &side.sidecar;
    for (key, set) in [
        ("track_color", s.track_color.is_some()),
        ("color_tolerance", s.color_tolerance.is_some()),
        ("scale_m_per_px", s.scale_m_per_px.is_some()),
        ("track_length_m", s.track_length_m.is_some()),
        ("start_px", s.start_px.is_some()),
    ] {
        if set {
            return Err(side.bad(key, "applies to course maps (.png) only".into()));
        }
    }
    let processing = processing(opts, &side)?;
    let import = ImportOptions {
        lat_col: opts.gps.lat_col.clone().or_else(|| s.lat_col.clone()),
        lon_col: opts.gps.lon_col.clone().or_else(|| s.lon_col.clone()),
        lap: opts.gps.lap.or(s.lap),
        closed: processing.closed,
    };
    let table = xy_csv::Table::read(path)?;
    let kind = sniff_table(&table)?;
    if kind == CsvKind::Channels {
        // A log without positions has laps only by its lap column; no coordinates.
        let coordinates: Vec<&'static str> = gps_flags(opts)
            .into_iter()
            .filter(|&f| f != "lap")
            .collect();
        refuse_flags(&coordinates, "GPS logs")?;
    } else if kind != CsvKind::Gps {
        refuse_flags(&gps_flags(opts), "GPS logs")?;
    }
    let mut processing = processing;
    let mut default_note = None;
    if kind == CsvKind::Cones && opts.smoothing_m.is_none() && s.smoothing_m.is_none() {
        // Midpoints between discrete cones are a polygon: unsmoothed, every cone pair is
        // a corner.
        processing.smoothing = Smoothing::Gaussian {
            sigma_m: CONE_SMOOTHING_M,
        };
        default_note = Some(format!(
            "cone map: smoothed by {CONE_SMOOTHING_M} m by default (--smoothing to change, 0 for none)"
        ));
    }
    let mut source = match kind {
        CsvKind::Gps => gps_csv::from_table(table, &import)?,
        CsvKind::Xy => xy_csv::from_table(table, &import)?,
        CsvKind::Curvature => profile_csv::from_table(table, &import)?,
        CsvKind::Segments => segments_csv::from_table(table, &import)?,
        CsvKind::Cones => cones::from_table(table, &import)?,
        CsvKind::Channels => channel_csv::from_table(table, &import)?,
    };
    if let Some(name) = &s.name {
        source.name = name.clone();
    }
    source.notes.splice(0..0, side.note());
    source.notes.extend(default_note);
    if opts.reverse.or(s.reverse).unwrap_or(false) {
        source = reversed(source);
    }
    built_from(path, source, processing)
}

/// Build `source` as `processing` says, keeping both beside the result.
fn built_from(path: &Path, source: TrackSource, processing: Processing) -> Result<Loaded> {
    let built = source::build(source.clone(), &processing).map_err(|e| named(path, e))?;
    Ok(Loaded {
        source,
        processing,
        built,
        map: None,
    })
}

/// Default smoothing of a cone map's centre line, m.
pub const CONE_SMOOTHING_M: f64 = 2.0;

/// The course-map flags that were given.
fn map_flags(opts: &TrackOptions) -> Vec<&'static str> {
    let m = &opts.map;
    [
        ("track-color", m.track_color.is_some()),
        ("color-tolerance", m.color_tolerance.is_some()),
        (
            match m.scale {
                Some(Scale::TrackLength(_)) => "track-length",
                _ => "scale",
            },
            m.scale.is_some(),
        ),
        ("start-px", m.start_px.is_some()),
    ]
    .into_iter()
    .filter_map(|(f, set)| set.then_some(f))
    .collect()
}

/// The GPS-log flags that were given.
fn gps_flags(opts: &TrackOptions) -> Vec<&'static str> {
    let g = &opts.gps;
    [
        ("lat-col", g.lat_col.is_some()),
        ("lon-col", g.lon_col.is_some()),
        ("lap", g.lap.is_some()),
    ]
    .into_iter()
    .filter_map(|(f, set)| set.then_some(f))
    .collect()
}

/// A flag that does not apply to this kind of track is refused, not silently ignored.
fn refuse_flags(flags: &[&'static str], applies_to: &str) -> Result<()> {
    match flags.first() {
        Some(&flag) => Err(Error::Usage {
            flag,
            message: format!("applies to {applies_to} only, not to this track"),
        }),
        None => Ok(()),
    }
}

/// The processing settings from flags, then the sidecar, then the defaults; checked.
pub fn processing(opts: &TrackOptions, side: &sidecar::Found) -> Result<Processing> {
    let gaussian = |sigma_m| Smoothing::Gaussian { sigma_m };
    let smoothing = match (opts.smoothing_m, side.sidecar.smoothing_m) {
        (Some(s), _) => gaussian(check_smoothing(s).map_err(|message| Error::Usage {
            flag: "smoothing",
            message,
        })?),
        (None, Some(s)) => gaussian(check_smoothing(s).map_err(|m| side.bad("smoothing_m", m))?),
        (None, None) => Smoothing::Auto,
    };
    Ok(Processing {
        element_length_m: opts.element_length_m,
        smoothing,
        closed: opts.closed.or(side.sidecar.closed),
    })
}

fn check_smoothing(s: f64) -> std::result::Result<f64, String> {
    if s.is_finite() && (0.0..=MAX_SMOOTHING_M).contains(&s) {
        Ok(s)
    } else {
        Err(format!(
            "must be between 0 and {MAX_SMOOTHING_M} m (got {s})"
        ))
    }
}

/// The same line driven the other way: a circuit keeps its start point.
pub fn reversed(mut source: TrackSource) -> TrackSource {
    if let Some(surface) = &source.surface {
        let length_m = match &source.geometry {
            source::Geometry::Points(p) => crate::track::resample::length_m(
                p,
                source.closed == Some(true) || source::detect_closed(p),
            ),
            source::Geometry::Curvature { length_m, .. } => *length_m,
            // Samples at points are placed where they lie: the length does not matter.
            _ => 0.0,
        };
        source.surface = Some(surface.reversed(length_m));
    }
    // A circuit's line keeps its first point: the gap from its last point back to it.
    let mut closing_m = None;
    match &mut source.geometry {
        source::Geometry::Points(p) => {
            // (A log's circuit that does not close — it runs on past its start, or pulls
            // away off the line — is reversed as it is, and joined as any: turned to keep
            // its first point, its first step would be the gap.)
            if source.closed == Some(true) || source::closes_within_a_step(p) {
                closing_m = p.first().zip(p.last()).map(|(a, b)| (a - b).norm());
                p.reverse();
                p.rotate_right(1);
            } else {
                p.reverse();
            }
        }
        source::Geometry::Laps(laps) => {
            closing_m = laps
                .first()
                .and_then(|p| p.first().zip(p.last()))
                .map(|(a, b)| (a - b).norm());
            for p in laps.iter_mut() {
                p.reverse();
                p.rotate_right(1);
            }
        }
        source::Geometry::Logged { laps, channel } => {
            for p in laps.iter_mut() {
                p.reverse();
            }
            channel.reversed();
        }
        source::Geometry::Curvature {
            distance_m,
            curvature_1pm,
            length_m,
        } => {
            let l = *length_m;
            let d: Vec<f64> = distance_m.iter().rev().map(|d| l - d).collect();
            let k: Vec<f64> = curvature_1pm.iter().rev().map(|k| -k).collect();
            // A profile starts at 0: on a circuit (whose last sample is short of its
            // length) the sample at 0, now at the full length, moves to the front.
            let (d, k) = if d.last() == Some(&l) && d.len() > 1 && d[0] > 0.0 {
                let mut d2 = vec![0.0];
                d2.extend(&d[..d.len() - 1]);
                let mut k2 = vec![k[k.len() - 1]];
                k2.extend(&k[..k.len() - 1]);
                (d2, k2)
            } else {
                (d, k)
            };
            *distance_m = d;
            *curvature_1pm = k;
        }
    }
    // The logged speeds stay where they were logged along the line.
    source.log = source.log.as_ref().map(|log| log.reversed(closing_m));
    source.notes.push("driven in reverse".into());
    source
}

/// A sidecar passed as the track: point at the map it belongs to. It is one when the
/// track TOML does not parse, a map of the same name stands beside it, and the file
/// parses as a [`sidecar::Sidecar`] with at least one setting.
fn sidecar_hint(path: &Path, e: Error) -> Error {
    let png = path.with_extension("png");
    let is_sidecar = || {
        super::text::read_text(path)
            .ok()
            .and_then(|t| toml::from_str::<sidecar::Sidecar>(&t).ok())
            .is_some_and(|s| s != sidecar::Sidecar::default())
    };
    match e {
        Error::Parse { .. } | Error::ParseAt { .. } if png.is_file() && is_sidecar() => {
            Error::Parse {
                path: path.to_path_buf(),
                line: None,
                message: format!(
                    "is the sidecar of the course map {}: pass --track {}",
                    png.display(),
                    png.display()
                ),
            }
        }
        other => other,
    }
}

/// Name a track error by the file it came from.
pub fn named(path: &Path, e: Error) -> Error {
    match e {
        Error::Track { message, .. } => Error::Track {
            source_name: path.display().to_string(),
            message,
        },
        other => other,
    }
}
