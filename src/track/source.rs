//! Track stage, the common end of every source (MODEL.md §2; thesis §2.6.2): what an
//! importer found (points in metres, or a curvature profile), then closure, Gaussian
//! smoothing and uniform resampling, and finally [`Track`] elements.
//!
//! Importers ([`crate::input`]) read files and build a [`TrackSource`]; [`build`] is the
//! one pure path from there to a track, so every source is smoothed, resampled and
//! checked the same way.

use super::resample::{length_m, resample_spline};
use super::smooth::gaussian;
use super::surface::{distances_along, steps_from_samples, Surface, SurfaceFit};
use super::Track;
use crate::error::{Error, Result};
use crate::logged::SpeedLog;
use nalgebra::Point2;

/// The shape an importer found.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// An ordered centre line in metres (x east, y north). A closed line does not
    /// repeat its first point (a repeated one is dropped).
    Points(Vec<Point2<f64>>),
    /// A circuit logged several times: the laps in driving order, each an ordered line
    /// (not repeating its first point). The first is the one built (its start and
    /// direction are kept); the others are further measurements of the same line.
    Laps(Vec<Vec<Point2<f64>>>),
    /// A distance–curvature profile, as other simulators export it: the curvature at
    /// each distance (signed, left positive, 1/m), distances increasing from 0.
    Curvature {
        /// Distance of each sample from the start, m.
        distance_m: Vec<f64>,
        /// Signed curvature at each sample, 1/m.
        curvature_1pm: Vec<f64>,
        /// Length of the whole line, m (on a circuit, one step past the last sample).
        length_m: f64,
    },
    /// A log whose logger measured curvature itself (speed and yaw rate or lateral
    /// acceleration): the passes as in [`Geometry::Laps`] (one for an open course), and the
    /// channel at each of their samples. `--smoothing auto` builds the track from the
    /// channel along the distance the speed gives ([`super::gps::channel_profile`]); an
    /// explicit `--smoothing M` uses the positions as [`Geometry::Laps`] would.
    Logged {
        /// Passes of the line (the first is the one built), each an ordered line; none for a
        /// log without positions (its track is the channel's curvature profile alone).
        laps: Vec<Vec<Point2<f64>>>,
        /// The channel at their samples.
        channel: CurvatureChannel,
    },
}

/// Which channel a logger measured curvature with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelKind {
    /// Yaw rate r, rad/s: κ = r / v.
    YawRate,
    /// Lateral acceleration a_y, m/s²: κ = a_y / v².
    Lateral,
}

/// A logged curvature channel and the speed beside it, per pass of the line (the same
/// samples as the positions of [`Geometry::Logged`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CurvatureChannel {
    /// Which channel.
    pub kind: ChannelKind,
    /// What it was read from, for the notes (`yaw rate \`Yaw Rate\` (deg/s, from its
    /// name) over speed \`GPS Speed\``).
    pub from: String,
    /// Whether the channel's unit was read from its name; else it was assumed, and the
    /// other candidate (`alternative`) is tried against the GPS path.
    pub unit_given: bool,
    /// The other plausible unit: the factor from the assumed SI value to it, and its name.
    pub alternative: Option<(f64, &'static str)>,
    /// Per pass, the channel at each sample in SI (rad/s or m/s²; left positive as logged,
    /// the sign is checked against the path).
    pub value: Vec<Vec<f64>>,
    /// Per pass, the logged speed at each sample, m/s.
    pub speed_mps: Vec<Vec<f64>>,
    /// Per pass, the time of each sample, s.
    pub time_s: Vec<Vec<f64>>,
    /// Per pass, its lap number in the log (consecutive numbers are consecutive laps).
    pub lap_number: Vec<usize>,
}

impl CurvatureChannel {
    /// The same channel driven the other way (each pass's samples in reverse order, as
    /// its points are reversed): the curvature changes sign, time runs back from the end.
    pub fn reversed(&mut self) {
        for k in 0..self.value.len() {
            self.value[k].reverse();
            for v in self.value[k].iter_mut() {
                *v = -*v;
            }
            self.speed_mps[k].reverse();
            let t = &mut self.time_s[k];
            let end = t.last().copied().unwrap_or(0.0);
            t.reverse();
            for x in t.iter_mut() {
                *x = end - *x;
            }
        }
    }
}

/// What an importer read from a track file, before smoothing and resampling.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSource {
    /// Display name (usually the file name).
    pub name: String,
    /// The shape.
    pub geometry: Geometry,
    /// Whether the file says (or its importer knows) that the track is a circuit;
    /// `None` leaves it to [`detect_closed`].
    pub closed: Option<bool>,
    /// Logged speed along the line, where the source has it (GPS logs).
    pub log: Option<SpeedLog>,
    /// What the importer assumed or dropped, one line each, for the user to read.
    pub notes: Vec<String>,
    /// The importer's estimate of the standard deviation of its points' position error,
    /// m (a course map's from its scale and line, a log's from its accuracy column);
    /// `None` leaves it to the geometry estimator.
    pub position_noise_m: Option<f64>,
    /// What lies along the line (heights, bank, grip, sectors), where the source has it;
    /// `None`: a level road at the tyres' grip, one sector.
    pub surface: Option<SurfaceSource>,
}

/// One sample of what lies along the line, at a point of a source's line (an absent
/// channel is `None`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RoadSample {
    /// Where it was taken (the source's point), m.
    pub at: Point2<f64>,
    /// Height, m.
    pub z_m: Option<f64>,
    /// Bank, degrees (positive where the road falls to the left).
    pub bank_deg: Option<f64>,
    /// Factor on μ.
    pub grip_factor: Option<f64>,
    /// Sector, from 0.
    pub sector: Option<u32>,
}

/// What a source says lies along its line.
#[derive(Debug, Clone, PartialEq)]
pub enum SurfaceSource {
    /// Samples at points of the line, per pass (a log's laps; one for other lines): each
    /// is placed on the built line where it lies ([`distances_along`]). Heights come from
    /// every pass; bank, grip and sectors from the first.
    Points(Vec<Vec<RoadSample>>),
    /// Already by plan-view distance (curvature profiles, segment tables, generated
    /// tracks).
    Distance(Surface),
}

impl SurfaceSource {
    /// The same road driven the other way along a line of plan length `length_m`.
    pub fn reversed(&self, length_m: f64) -> SurfaceSource {
        match self {
            SurfaceSource::Points(passes) => SurfaceSource::Points(
                passes
                    .iter()
                    .map(|p| {
                        p.iter()
                            .rev()
                            .map(|r| RoadSample {
                                bank_deg: r.bank_deg.map(|b| -b),
                                ..*r
                            })
                            .collect()
                    })
                    .collect(),
            ),
            SurfaceSource::Distance(s) => SurfaceSource::Distance(s.reversed(length_m)),
        }
    }

    /// The surface along `track` (the built line).
    pub fn along(&self, track: &Track) -> Surface {
        match self {
            SurfaceSource::Distance(s) => s.clone(),
            SurfaceSource::Points(passes) => {
                let mut surface = Surface::default();
                for (k, pass) in passes.iter().enumerate() {
                    let at: Vec<Point2<f64>> = pass.iter().map(|r| r.at).collect();
                    let s = distances_along(track, &at);
                    let placed: Vec<(f64, &RoadSample)> = s
                        .iter()
                        .zip(pass)
                        .filter_map(|(s, r)| s.map(|s| (s, r)))
                        .collect();
                    surface.heights.push(
                        placed
                            .iter()
                            .filter_map(|(s, r)| r.z_m.map(|z| (*s, z)))
                            .collect(),
                    );
                    if k == 0 {
                        surface.bank_deg = placed
                            .iter()
                            .filter_map(|(s, r)| r.bank_deg.map(|b| (*s, b)))
                            .collect();
                        let grip: Vec<(f64, f64)> = placed
                            .iter()
                            .filter_map(|(s, r)| r.grip_factor.map(|g| (*s, g)))
                            .collect();
                        surface.grip = steps_from_samples(&grip);
                        let sectors: Vec<(f64, u32)> = placed
                            .iter()
                            .filter_map(|(s, r)| r.sector.map(|g| (*s, g)))
                            .collect();
                        surface.sectors = steps_from_samples(&sectors);
                    }
                }
                surface
            }
        }
    }
}

/// How to turn a [`TrackSource`] into elements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Processing {
    /// Element length to resample to, m.
    pub element_length_m: f64,
    /// How to take the noise out of the points.
    pub smoothing: Smoothing,
    /// Force closed (`Some(true)`) or open; `None` keeps the source's or detects it.
    pub closed: Option<bool>,
}

/// How a line's noise is taken out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Smoothing {
    /// The geometry estimator ([`super::estimate`]): noise from the source or the
    /// points, a fit that keeps corners, every lap of a log. Exact sources (generated
    /// tracks, curvature and segment tables) are used as they are.
    Auto,
    /// A Gaussian window along the line of this standard deviation, m (0: none).
    Gaussian {
        /// Standard deviation along the line, m.
        sigma_m: f64,
    },
}

impl Smoothing {
    /// The Gaussian width, m: 0 for none and for auto.
    pub fn gaussian_m(self) -> f64 {
        match self {
            Smoothing::Auto => 0.0,
            Smoothing::Gaussian { sigma_m } => sigma_m,
        }
    }
}

impl std::fmt::Display for Smoothing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Smoothing::Auto => write!(f, "auto"),
            Smoothing::Gaussian { sigma_m } if sigma_m > 0.0 => write!(f, "Gaussian {sigma_m} m"),
            Smoothing::Gaussian { .. } => write!(f, "none"),
        }
    }
}

/// The geometry error bar is this many times the lap-time change between the fit and the
/// fit at √2 times its bandwidth (calibrated on the 152 driven generated logs of
/// `tests/integration/geometry.rs`'s sweep: the true error over that change is under 3.5
/// in 90 % of them).
pub const GEOMETRY_ERROR_FACTOR: f64 = 3.5;

/// The least geometry error bar, as a share of the lap time: a line rebuilt from points
/// (resampled, its elements' curvature measured, its steps put back) is never exact; clean
/// x/y lines every 0.5–2 m come out 0.02–1 % from their pieces, and where the fit and its
/// wider twin agree (a clean log at 20–25 Hz) the change alone says 0.00–0.3 % against true
/// errors of up to 0.5 %. With this floor the bar covers 152 of the 160 driven logs of the
/// sweep (95 %; 147 of 155, and 137 without the floor, before no log was refused).
pub const GEOMETRY_ERROR_FLOOR: f64 = 0.005;

/// The least geometry error bar for curvature from a logged channel, as a share of the
/// lap time: its kernel is a fraction of the samples' spacing, so the wider kernel barely
/// moves the lap, while the generated logs of `tests/integration/geometry.rs`
/// (`channel_accuracy_sweep`) come out up to 0.95 % off at 10–25 Hz (and up to 4 % on
/// 5 Hz circuits, which this does not cover).
pub const CHANNEL_ERROR_FLOOR: f64 = 0.01;

/// A course map's error-bar twin is its line under a further Gaussian of this many times
/// the extraction's blur (1.12 times the blur in all): the blur is known, so a small
/// change of it shows how much the lap hangs on it.
pub const MAP_TWIN_BLUR: f64 = 0.5;

/// A course map's geometry error bar is this many times the lap-time change to its twin
/// (calibrated on the 302 maps of `examples/map_accuracy.rs`, with the floor: it covers
/// the true error on 281, 257 of the 266 that do not cross themselves at 25°, and is
/// under 1 % on 171 of the 216 maps at ≤ 0.2 m/px within 0.5 %).
pub const MAP_ERROR_FACTOR: f64 = 3.0;

/// The least geometry error bar of a course map, as a share of the lap time.
pub const MAP_ERROR_FLOOR: f64 = 0.005;

/// What the geometry estimator chose, and the track at the wide end of its plausible range.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryFit {
    /// Position noise used (per axis), m.
    pub noise_m: f64,
    /// Whether the source gave it (else it was estimated from the points).
    pub noise_from_source: bool,
    /// Bandwidth of the fit, m.
    pub bandwidth_m: f64,
    /// Passes of the line (laps) fitted together.
    pub passes: usize,
    /// The track fitted at √2 times the bandwidth, or a course map's line at
    /// [`MAP_TWIN_BLUR`] more blur (for the geometry error bar); `None` where it could
    /// not be built.
    pub wider: Option<Track>,
    /// Where the curvature came from when a logged channel gave it (`yaw rate \`Yaw
    /// Rate\` (deg/s, from its name) over speed \`GPS Speed\``); `None`: the points.
    pub curvature_from: Option<String>,
    /// The least error bar, as a share of the lap time: [`GEOMETRY_ERROR_FLOOR`] for a
    /// fit of positions, [`CHANNEL_ERROR_FLOOR`] for curvature from a channel,
    /// [`MAP_ERROR_FLOOR`] for a course map.
    pub error_floor: f64,
    /// The error bar over the lap-time change to the wider track:
    /// [`GEOMETRY_ERROR_FACTOR`], or [`MAP_ERROR_FACTOR`] for a course map.
    pub error_factor: f64,
}

/// A step between a line's points longer than this leaves a tight corner without points,
/// m: where most of the line is in such steps, a fold of its fit is put down to that.
const SPARSE_STEP_M: f64 = 5.0;

/// A built track and what was noticed on the way.
#[derive(Debug, Clone, PartialEq)]
pub struct Built {
    /// The track.
    pub track: Track,
    /// The points it was built from (smoothed and resampled), m.
    pub points_m: Vec<Point2<f64>>,
    /// The importer's notes, then the builder's.
    pub notes: Vec<String>,
    /// Logged speed, carried through from the source.
    pub log: Option<SpeedLog>,
    /// What the geometry estimator chose (`None` when it did not run).
    pub fit: Option<GeometryFit>,
    /// What the heights' fit chose and the road it found (`None`: the source has no third
    /// dimension, and the track is level).
    pub surface: Option<SurfaceFit>,
}

/// `track` (and the geometry fit's wider twin) with the road `surface` describes; the
/// fit's line in the notes.
pub fn with_surface(
    track: Track,
    surface: Option<&SurfaceSource>,
    fit: &mut Option<GeometryFit>,
    notes: &mut Vec<String>,
) -> Result<(Track, Option<SurfaceFit>)> {
    let Some(source) = surface else {
        return Ok((track, None));
    };
    let fail = |message: String| Error::Track {
        source_name: track.name.clone(),
        message,
    };
    let (built, found) = track.with_surface(&source.along(&track)).map_err(fail)?;
    if let Some(f) = fit.as_mut() {
        f.wider = f
            .wider
            .take()
            .and_then(|w| w.with_surface(&source.along(&w)).ok().map(|x| x.0));
    }
    if let Some(found) = &found {
        notes.push(found.note());
    }
    Ok((built, found))
}

/// A line is a circuit when it ends where it began: the gap between its last and first
/// points is no more than three of its typical (median) steps and under 5 % of its length.
pub fn detect_closed(points: &[Point2<f64>]) -> bool {
    match closing_gap(points) {
        Some((gap, median)) => gap <= 3.0 * median && gap < 0.05 * length_m(points, false),
        None => false,
    }
}

/// Whether a line ends where it began to within about one of its steps (1.5 median steps):
/// its last point is its first's neighbour.
pub fn closes_within_a_step(points: &[Point2<f64>]) -> bool {
    closing_gap(points).is_some_and(|(gap, median)| gap <= 1.5 * median)
}

/// The gap from a line's last point back to its first, and its median step, m (`None`
/// for fewer than four points).
fn closing_gap(points: &[Point2<f64>]) -> Option<(f64, f64)> {
    if points.len() < 4 {
        return None;
    }
    let mut steps: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    steps.sort_by(f64::total_cmp);
    let gap = (points[points.len() - 1] - points[0]).norm();
    Some((gap, steps[steps.len() / 2]))
}

/// A logged lap rarely closes cleanly: it runs a few metres past its start, or its first
/// samples are where the car pulled away, off the line it later drives. Joined as they
/// are, the ends make a false hairpin. So the circuit is joined where its last 5 % and
/// its first 5 % meet best: the shortest chord that runs within 30° of the heading at
/// both of its ends; the points beyond are dropped (with a note).
fn trim_overlap(points: &mut Vec<Point2<f64>>, notes: &mut Vec<String>) -> f64 {
    const MAX_POINTS: usize = 400;
    let n = points.len();
    if n < 12 {
        return 0.0;
    }
    let total_m = length_m(points, false);
    let reach_m = 0.05 * total_m;
    let mut ends = Vec::new(); // indices near the end, last first
    let mut run = 0.0;
    let mut i = n - 1;
    while i > n / 2 && run <= reach_m && ends.len() < MAX_POINTS {
        ends.push(i);
        run += (points[i] - points[i - 1]).norm();
        i -= 1;
    }
    let mut starts = Vec::new();
    let mut run = 0.0;
    let mut j = 0;
    while j < n / 2 && run <= reach_m && starts.len() < MAX_POINTS {
        starts.push(j);
        run += (points[j + 1] - points[j]).norm();
        j += 1;
    }
    // Heading over about 3 m: arriving at an end point, leaving a start point.
    let heading = |k: usize, back: bool| -> Option<nalgebra::Vector2<f64>> {
        let mut m = k;
        loop {
            let next = if back { m.checked_sub(1)? } else { m + 1 };
            if next >= n {
                return None;
            }
            m = next;
            let d = if back {
                points[k] - points[m]
            } else {
                points[m] - points[k]
            };
            if d.norm() >= 3.0 {
                return Some(d / d.norm());
            }
        }
    };
    let cos_max = 30f64.to_radians().cos();
    let direct = (points[0] - points[n - 1]).norm();
    let mut best: Option<(f64, usize, usize)> = None;
    for &e in &ends {
        let Some(he) = heading(e, true) else { continue };
        for &s0 in &starts {
            let chord = points[s0] - points[e];
            let d = chord.norm();
            if d < 1e-9 || best.is_some_and(|(bd, _, _)| d >= bd) {
                continue;
            }
            let Some(hs) = heading(s0, false) else {
                continue;
            };
            let c = chord / d;
            if c.dot(&he) >= cos_max && c.dot(&hs) >= cos_max {
                best = Some((d, e, s0));
            }
        }
    }
    let Some((d, e, s0)) = best else { return 0.0 };
    if e == n - 1 && s0 == 0 {
        return 0.0;
    }
    // Only when the join is no worse a gap than the ends as they are.
    if d > direct.max(1.0) * 1.5 {
        return 0.0;
    }
    let cut_end_m = length_m(&points[e..], false).abs();
    let cut_start_m = length_m(&points[..=s0], false).abs();
    notes.push(format!(
        "joined the circuit {d:.1} m across: dropped {cut_start_m:.1} m at the start and {cut_end_m:.1} m at the end, where the log does not close"
    ));
    points.truncate(e + 1);
    points.drain(..s0);
    cut_start_m
}

/// A circuit closed across a gap much wider than its steps (forced by `--closed`) gets a
/// straight there: say so.
fn gap_note(points: &[Point2<f64>], notes: &mut Vec<String>) {
    let Some((gap, median)) = closing_gap(points) else {
        return;
    };
    if gap > 5.0 * median && gap > 2.0 {
        notes.push(format!(
            "closed across a {gap:.1} m gap between the line's last and first points (a straight there)"
        ));
    }
}

/// Checked, de-duplicated points: a non-finite or far-off point is refused.
fn clean(points: Vec<Point2<f64>>, fail: &dyn Fn(String) -> Error) -> Result<Vec<Point2<f64>>> {
    if let Some((i, q)) = points.iter().enumerate().find(|(_, q)| {
        !(q.x.is_finite() && q.y.is_finite()) || q.x.abs().max(q.y.abs()) > super::MAX_COORDINATE_M
    }) {
        return Err(fail(format!(
            "point {} of the source ({}, {}) is not a number or is more than {} m from the origin",
            i + 1,
            q.x,
            q.y,
            super::MAX_COORDINATE_M
        )));
    }
    // Repeated points (common in exports and logs) have no direction: merged.
    let mut unique: Vec<Point2<f64>> = Vec::with_capacity(points.len());
    for q in points {
        if unique.last().is_none_or(|u| (q - u).norm() > 1e-9) {
            unique.push(q);
        }
    }
    Ok(unique)
}

/// A track built from curvature (which starts at the origin heading east) laid on the
/// fixes it was logged with, for plots and `track.csv`: the rigid motion that best fits
/// its positions at the fixes' distances `distance_m` to the fixes (least squares), then
/// the positions moved by the fixes' remaining offset smoothed over 20 m along the line
/// (the heading integrated from a channel drifts; the fixes do not). The elements'
/// curvature and lengths, all the solver uses, are unchanged.
fn laid_on_fixes(t: Track, fixes: &[Point2<f64>], distance_m: &[f64]) -> Track {
    const DRIFT_SIGMA_M: f64 = 20.0;
    let n = fixes.len().min(distance_m.len());
    let total = t.length_m();
    if n < 3 || total.is_nan() || total <= 0.0 {
        return t;
    }
    let ends: Vec<f64> = t.elements.iter().map(|e| e.end_distance_m).collect();
    let at = |x: f64| -> Point2<f64> {
        let x = if t.closed {
            x.rem_euclid(total)
        } else {
            x.clamp(0.0, total)
        };
        let k = ends.partition_point(|&e| e < x).min(ends.len() - 1);
        let (a, s0) = if k == 0 {
            (t.start, 0.0)
        } else {
            (t.elements[k - 1].end, ends[k - 1])
        };
        let e = &t.elements[k];
        let f = ((x - s0) / e.length_m.max(1e-12)).clamp(0.0, 1.0);
        a + (e.end - a) * f
    };
    let own: Vec<Point2<f64>> = distance_m[..n].iter().map(|&x| at(x)).collect();
    let centre = |q: &[Point2<f64>]| {
        q.iter()
            .fold(nalgebra::Vector2::zeros(), |s, p| s + p.coords)
            / q.len() as f64
    };
    let (ca, cb) = (centre(&own), centre(&fixes[..n]));
    let (mut sc, mut ss) = (0.0, 0.0);
    for (a, b) in own.iter().zip(fixes) {
        let (a, b) = (a.coords - ca, b.coords - cb);
        sc += a.x * b.x + a.y * b.y;
        ss += a.x * b.y - a.y * b.x;
    }
    let angle = ss.atan2(sc);
    let (c, s) = (angle.cos(), angle.sin());
    let rigid = |q: Point2<f64>| -> Point2<f64> {
        let r = q.coords - ca;
        Point2::from(cb + nalgebra::Vector2::new(c * r.x - s * r.y, s * r.x + c * r.y))
    };
    // The fixes' offset from the moved line, smoothed along it.
    let offset: Vec<nalgebra::Vector2<f64>> = (0..n).map(|i| fixes[i] - rigid(own[i])).collect();
    let reach_m = 3.0 * DRIFT_SIGMA_M;
    let drift = |x: f64| -> nalgebra::Vector2<f64> {
        let lo = distance_m[..n].partition_point(|&d| d < x - reach_m);
        let hi = distance_m[..n].partition_point(|&d| d <= x + reach_m);
        let (mut sum, mut w) = (nalgebra::Vector2::zeros(), 0.0);
        for i in lo..hi {
            let z = (distance_m[i] - x) / DRIFT_SIGMA_M;
            let k = (-0.5 * z * z).exp();
            sum += offset[i] * k;
            w += k;
        }
        if w > 0.0 {
            sum / w
        } else {
            nalgebra::Vector2::zeros()
        }
    };
    let moved = |q: Point2<f64>, x: f64| rigid(q) + drift(x);
    Track {
        name: t.name.clone(),
        closed: t.closed,
        start: moved(t.start, 0.0),
        elements: t
            .elements
            .iter()
            .map(|e| super::Element {
                end: moved(e.end, e.end_distance_m),
                ..*e
            })
            .collect(),
    }
}

/// A fitted line under a Gaussian of `sigma_m` (none at 0), resampled to the elements and
/// built: the steps a fit that folds (or its wider twin) is smoothed by until it holds.
fn smoothed_build(
    name: &str,
    line: &[Point2<f64>],
    closed: bool,
    sigma_m: f64,
    element_length_m: f64,
) -> (Vec<Point2<f64>>, Result<Track>) {
    let line = if sigma_m > 0.0 {
        gaussian(line, closed, sigma_m, element_length_m)
    } else {
        line.to_vec()
    };
    let again = resample_spline(&line, closed, element_length_m);
    let t = Track::from_points(name, &again, closed);
    (again, t)
}

/// The Gaussians, in bandwidths, that a fit which folds is mended with, in turn, on its
/// wider twin (the wider fit itself, then smoothed by one and two bandwidths).
const MEND_BANDWIDTHS: [f64; 3] = [0.0, 1.0, 2.0];

/// The estimator's fit of `lines` (the first pass first) at `--smoothing auto`, with its
/// notes:
/// - laps that lie much further apart than the noise within each (over
///   [`super::estimate::PASSES_APART`] times, about the first lap's own fit) are not
///   measurements of one line: the first is fitted alone — where it can be: a first lap
///   too sparse for its noise, whose fit folds even as the build would mend it (its wider
///   fit, then that under a Gaussian of one and two bandwidths, at `element_length_m`), is
///   no line to measure the others against, and they are fitted together;
/// - where the points were followed ([`super::estimate::SparsePoints`]), a stretch where
///   the car would corner harder than any car at its logged `speeds` is a jump of the GPS,
///   not a corner: it is fitted without its points (stretches padded by `pad_m`), and
///   where the line still asks too much the fit's bandwidth is held at its usual floor.
fn auto_estimate(
    mut lines: Vec<&[Point2<f64>]>,
    closed: bool,
    noise_m: Option<f64>,
    speeds: Option<&super::estimate::LoggedSpeed>,
    pad_m: f64,
    element_length_m: f64,
    notes: &mut Vec<String>,
) -> Option<super::estimate::Estimate> {
    use super::estimate::{estimate, estimate_with, SparsePoints, Unreliable};
    let mut first_alone = None;
    if lines.len() > 1 && noise_m.is_none() {
        if let Some(one) = estimate(&lines[..1], closed, None) {
            let scatter_m = super::estimate::scatter_about_m(&one.points_m, closed, &lines[1..])
                .filter(|&x| x > super::estimate::PASSES_APART * one.noise_m);
            // (A first lap too sparse for its noise to be fitted alone — its fit folds,
            // and so do the lines the build would mend it with — is no line to measure
            // the others against: 5 Hz at σ 2 m put them "76 m" about it, and alone it
            // could not be built.)
            let holds = |line: &[Point2<f64>], sigma_m: f64| {
                smoothed_build("first lap", line, closed, sigma_m, element_length_m)
                    .1
                    .is_ok()
            };
            let first_holds = || {
                holds(&one.points_m, 0.0)
                    || MEND_BANDWIDTHS
                        .into_iter()
                        .any(|k| holds(&one.wider_m, k * one.bandwidth_m))
            };
            match scatter_m {
                Some(scatter_m) if !first_holds() => notes.push(format!(
                    "smoothing auto: the other {} laps lie {scatter_m:.2} m about the first, whose own fit folds (too few points for their noise): the laps are fitted together",
                    lines.len() - 1,
                )),
                Some(scatter_m) => {
                    notes.push(format!(
                    "smoothing auto: the other {} laps lie {scatter_m:.2} m about the first (a robust standard deviation), {:.0} times the noise within it ({:.2} m): they are not measurements of one line, and the first is fitted alone",
                    lines.len() - 1,
                    scatter_m / one.noise_m,
                    one.noise_m
                ));
                    lines.truncate(1);
                    first_alone = Some(one);
                }
                None => {}
            }
        }
    }
    // (The first lap alone was fitted just now.)
    let e = first_alone.or_else(|| estimate(&lines, closed, noise_m))?;
    if !e.followed {
        return Some(e);
    }
    let Some(speeds) = speeds else {
        notes.push("smoothing auto: the points are far apart for their noise and followed unchecked: the source has no speed or time to tell a jump of the GPS from a corner".into());
        return Some(e);
    };
    let implausible =
        |line: &[Point2<f64>]| super::estimate::implausible(line, closed, speeds, pad_m);
    let found = implausible(&e.points_m);
    let Some(worst) = found
        .iter()
        .max_by(|a, b| a.lateral_mps2.total_cmp(&b.lateral_mps2))
    else {
        return Some(e);
    };
    let spans: Vec<(f64, f64)> = found.iter().map(|f| f.span_m).collect();
    let total_m = spans.iter().map(|s| s.1 - s.0).sum::<f64>();
    let told = format!(
        "smoothing auto: the points are far apart for their noise and followed, but through {} the line would turn the car harder than any car (up to {:.1} g, {:.0} m from the start at the logged {:.1} m/s): a jump of the GPS",
        if spans.len() == 1 {
            format!("a stretch of {total_m:.0} m")
        } else {
            format!("{} stretches ({total_m:.0} m in all)", spans.len())
        },
        worst.lateral_mps2 / super::estimate::STANDARD_GRAVITY_MPS2,
        worst.at_m,
        worst.speed_mps
    );
    let unreliable = Unreliable {
        line_m: &e.points_m,
        spans_m: &spans,
    };
    let bridged = estimate_with(
        &lines,
        closed,
        noise_m,
        SparsePoints::Follow,
        Some(unreliable),
    )
    .filter(|b| implausible(&b.points_m).is_empty());
    match bridged {
        Some(b) => {
            notes.push(format!(
                "{told}; {} fitted without {} points",
                if spans.len() == 1 {
                    "that stretch is"
                } else {
                    "those stretches are"
                },
                if spans.len() == 1 { "its" } else { "their" }
            ));
            Some(b)
        }
        None => {
            notes.push(format!(
                "{told}; without their points it still would: the fit's bandwidth is held at no less than {} spacings of the points",
                super::estimate::SPACING_FLOOR
            ));
            estimate_with(&lines, closed, noise_m, SparsePoints::Hold, None)
        }
    }
}

/// A track from a logged channel's curvature profile: elements from the curvature (its
/// steps put back, as for a fitted line), laid on the first pass's fixes
/// ([`laid_on_fixes`]); the same at the kernel's wide end for the geometry error bar.
fn logged_track(
    name: &str,
    first: &[Point2<f64>],
    profile: &super::gps::ChannelProfile,
    channel: &CurvatureChannel,
    closed: bool,
    p: &Processing,
) -> Result<(Track, GeometryFit)> {
    let noise_m = super::estimate::noise_from_points(&[first]).unwrap_or(0.0);
    // The first pass's distance from its speed: where each fix lies along the profile.
    let (t, v) = (&channel.time_s[0], &channel.speed_mps[0]);
    let mut d = vec![0.0; first.len().min(t.len()).min(v.len())];
    for i in 1..d.len() {
        d[i] = d[i - 1] + 0.5 * (v[i] + v[i - 1]) * (t[i] - t[i - 1]);
    }
    let place = |t: Track| -> Track { laid_on_fixes(t, first, &d) };
    let blur_m = profile.bandwidth_m;
    let make = |k: &[f64], blur_m: f64| -> Result<Track> {
        let t = Track::from_curvature(
            name,
            &profile.distance_m,
            k,
            profile.length_m,
            closed,
            p.element_length_m,
        )?;
        // The elements built from the profile spread a step of curvature over one of
        // them, whatever the kernel's width: the steps are put back from that.
        let blur_m = blur_m.max(p.element_length_m);
        Ok(place(super::estimate::straights_and_arcs(
            &t,
            blur_m,
            blur_m,
            super::estimate::LEAST_RUN_FLOOR_1PM2,
            None,
        )))
    };
    let track = make(&profile.curvature_1pm, blur_m)?;
    let wider = make(&profile.wider_1pm, super::estimate::RANGE_FACTOR * blur_m).ok();
    Ok((
        track,
        GeometryFit {
            noise_m,
            noise_from_source: false,
            bandwidth_m: blur_m,
            passes: profile.passes,
            wider,
            curvature_from: Some(channel.from.clone()),
            error_floor: CHANNEL_ERROR_FLOOR,
            error_factor: GEOMETRY_ERROR_FACTOR,
        },
    ))
}

/// A log's distances (along its own fixes, from its first; the first `from_m` of them
/// dropped by the circuit's join) laid on the built line: each of `fixes` (the points the
/// line was built from, in order) is projected on the line
/// ([`super::surface::distances_along`]), and each logged distance takes the projected
/// distance of where it lies among them (one metre along the fixes is one along the line
/// beyond them). Never decreasing. A noisy log's polyline is longer than the line it
/// measures — σ 0.3 m at 25 Hz with a standstill at each end: 559 m of fixes on a 264 m
/// course — and its speeds read against their own distance drift off the line's.
fn on_the_line_m(
    distance_m: &[f64],
    fixes: &[Point2<f64>],
    from_m: f64,
    track: &Track,
) -> Vec<f64> {
    let total_m = track.length_m();
    if fixes.len() < 2 || track.elements.is_empty() || total_m.is_nan() || total_m <= 0.0 {
        return distance_m.to_vec();
    }
    let closed = track.closed;
    let n = fixes.len();
    // A circuit's distance runs on past its length rather than back to 0 (its first fix,
    // at the start, at 0, not at the length); a fix beyond an open line's end is at it.
    let mut along: Vec<f64> = Vec::with_capacity(n);
    let mut turns = 0.0;
    for (i, d) in super::surface::distances_along(track, fixes)
        .into_iter()
        .enumerate()
    {
        let s_m = d.unwrap_or(if 2 * i < n { 0.0 } else { total_m });
        match along.last().copied() {
            None if closed && s_m > 0.5 * total_m => turns -= total_m,
            Some(prev) if closed && s_m + turns < prev - 0.5 * total_m => turns += total_m,
            _ => {}
        }
        along.push((s_m + turns).max(along.last().copied().unwrap_or(f64::NEG_INFINITY)));
    }
    // Where each fix lies along the fixes themselves, as the log counts.
    let mut own_m = Vec::with_capacity(fixes.len());
    own_m.push(from_m);
    for w in fixes.windows(2) {
        own_m.push(own_m.last().copied().unwrap_or(from_m) + (w[1] - w[0]).norm());
    }
    let mut out: Vec<f64> = distance_m
        .iter()
        .map(|&d| {
            let k = own_m.partition_point(|&x| x <= d);
            if k == 0 {
                along[0] - (own_m[0] - d)
            } else if k >= n {
                along[n - 1] + (d - own_m[n - 1])
            } else {
                let f = (d - own_m[k - 1]) / (own_m[k] - own_m[k - 1]).max(1e-12);
                along[k - 1] + f * (along[k] - along[k - 1])
            }
        })
        .collect();
    for i in 1..out.len() {
        out[i] = out[i].max(out[i - 1]);
    }
    out
}

/// Smooth, resample and build the track (MODEL.md §2).
pub fn build(source: TrackSource, p: &Processing) -> Result<Built> {
    let TrackSource {
        name,
        geometry,
        closed,
        mut log,
        mut notes,
        position_noise_m,
        surface,
    } = source;
    let fail = |message: String| Error::Track {
        source_name: name.clone(),
        message,
    };
    let mut fit = None;
    let geometry = match geometry {
        Geometry::Logged { laps, channel } => {
            // No positions (a logger without GPS): the channel is all there is.
            let positions = !laps.is_empty();
            let closed = p.closed.or(closed).unwrap_or(laps.len() > 1);
            if !positions && p.smoothing != Smoothing::Auto {
                notes.push(format!(
                    "--smoothing {} does not apply: the log has no positions (its curvature is from the {})",
                    p.smoothing, channel.from
                ));
            }
            if p.smoothing == Smoothing::Auto || !positions {
                match super::gps::channel_profile(&laps, &channel, closed) {
                    Ok(profile) => {
                        notes.extend(profile.notes.iter().cloned());
                        let first = laps.first().map_or(&[][..], |l| l.as_slice());
                        let built = logged_track(&name, first, &profile, &channel, closed, p)?;
                        let mut out_notes = notes;
                        if let Some(note) = super::smooth::spike_note(&built.0, 0.0) {
                            out_notes.push(note);
                        }
                        let points_m = built.0.points();
                        let mut fit = Some(built.1);
                        let (track, surface) =
                            with_surface(built.0, surface.as_ref(), &mut fit, &mut out_notes)?;
                        return Ok(Built {
                            track,
                            points_m,
                            notes: out_notes,
                            log,
                            fit,
                            surface,
                        });
                    }
                    Err(why) if !positions => return Err(fail(why)),
                    Err(why) => notes.push(format!("{why}: curvature from the positions instead")),
                }
            } else {
                notes.push(format!(
                    "the {} is not used: --smoothing {} asks for the positions",
                    channel.from, p.smoothing
                ));
            }
            // The positions, as any log's: a circuit's passes end on the next lap's first
            // fix, which a line of points does not repeat.
            let mut laps = laps;
            if closed {
                for l in laps.iter_mut() {
                    l.pop();
                }
            }
            if laps.len() == 1 {
                Geometry::Points(laps.remove(0))
            } else {
                Geometry::Laps(laps)
            }
        }
        other => other,
    };
    let (track, points) = match geometry {
        Geometry::Points(_) | Geometry::Laps(_) => {
            let (points, others) = match geometry {
                Geometry::Laps(mut laps) if !laps.is_empty() => {
                    let first = laps.remove(0);
                    (first, laps)
                }
                Geometry::Points(points) => (points, Vec::new()),
                _ => (Vec::new(), Vec::new()),
            };
            let mut points = clean(points, &fail)?;
            let others = others
                .into_iter()
                .map(|l| clean(l, &fail))
                .collect::<Result<Vec<_>>>()?;
            let closed = p
                .closed
                .or(closed)
                .or(if others.is_empty() { None } else { Some(true) })
                .unwrap_or_else(|| detect_closed(&points));
            if closed && points.len() > 1 && (points[0] - points[points.len() - 1]).norm() < 1e-9 {
                points.pop();
            }
            // How far into the log its first point now is (a speed log's distances start
            // at its first fix).
            let mut dropped_start_m = 0.0;
            if closed && others.is_empty() {
                dropped_start_m = trim_overlap(&mut points, &mut notes);
                gap_note(&points, &mut notes);
            }
            // Three points make one radius: fewer is not a track to import.
            if points.len() < 3 {
                return Err(fail(format!(
                    "the track has {} distinct point{} after import; it needs at least 3",
                    points.len(),
                    if points.len() == 1 { "" } else { "s" },
                )));
            }
            let total_m = length_m(&points, closed);
            if !(total_m.is_finite() && total_m > 0.0) {
                return Err(fail("the track has no length".into()));
            }
            let count = total_m / p.element_length_m;
            if count > super::MAX_ELEMENTS as f64 {
                return Err(fail(format!(
                    "{total_m:.0} m at {} m per element is more than the limit of {} elements",
                    p.element_length_m,
                    super::MAX_ELEMENTS
                )));
            }
            // The share of the line's length in steps longer than a corner needs between
            // its points, and the widest, for a fold's error: a GPS that updates seldom
            // (or freezes, then jumps) leaves its corners without points.
            let (mut sparse_m, mut total_step_m, mut widest_m) = (0.0, 0.0, 0.0f64);
            for w in points.windows(2) {
                let d = (w[1] - w[0]).norm();
                total_step_m += d;
                widest_m = widest_m.max(d);
                if d > SPARSE_STEP_M {
                    sparse_m += d;
                }
            }
            let sparse_share = sparse_m / total_step_m.max(1e-9);
            let mut noise_note = None;
            let mut blur_m = None;
            let mut refit: Option<(Vec<Point2<f64>>, f64)> = None;
            // A fit whose bends between straights are refitted to the points: its noise
            // and the passes it used (thinned as the estimator thins them).
            let mut bends_on: Option<(f64, Vec<Vec<Point2<f64>>>)> = None;
            // The fixes the log's speeds were logged at, to lay those speeds on the built
            // line's distance (a noisy log's polyline is longer than its line).
            let fixes = log.as_ref().map(|_| (points.clone(), dropped_start_m));
            let smoothed = match p.smoothing {
                Smoothing::Auto => {
                    let mut lines: Vec<&[Point2<f64>]> = vec![&points];
                    lines.extend(others.iter().map(|l| l.as_slice()));
                    let speeds = log.as_ref().map(|log| super::estimate::LoggedSpeed {
                        distance_m: &log.distance_m,
                        speed_mps: &log.speed_mps,
                        from_m: dropped_start_m,
                        length_m: length_m(&points, false),
                    });
                    // Jumps are padded by two fixes of the first pass either side.
                    let pad_m = 2.0 * super::estimate::sample_spacing_m(&points, closed);
                    let estimate = auto_estimate(
                        lines,
                        closed,
                        position_noise_m,
                        speeds.as_ref(),
                        pad_m,
                        p.element_length_m,
                        &mut notes,
                    );
                    match estimate {
                        Some(e) => {
                            notes.push(e.note());
                            // The wider fit; where it folds (noise its wider bandwidth
                            // still leaves, somewhere), the same under a Gaussian of one,
                            // two or three bandwidths, as for a fit that folds (below).
                            let wider = (0..=3).find_map(|j| {
                                let sigma_m = f64::from(j) * e.bandwidth_m;
                                let line = &e.wider_m;
                                smoothed_build(&name, line, closed, sigma_m, p.element_length_m)
                                    .1
                                    .ok()
                            });
                            // Straights and arcs up to GPS-grade noise (σ ≤ 0.5 m); on
                            // noisier logs they were measured to make circuits' laps
                            // faster (README), so those are left as fitted.
                            let sharpen = e.noise_m <= super::estimate::SHARPEN_MAX_NOISE_M;
                            let wider = wider.map(|t| {
                                if sharpen {
                                    let blur_m = super::estimate::RANGE_FACTOR * e.bandwidth_m;
                                    super::estimate::straights_and_arcs(
                                        &t,
                                        blur_m,
                                        blur_m,
                                        e.run_floor_1pm2(blur_m),
                                        e.wander_tolerance_m(blur_m),
                                    )
                                } else {
                                    t
                                }
                            });
                            if sharpen {
                                // (The passes the fit used: the first alone where the
                                // laps lie apart.)
                                let used =
                                    std::iter::once(&points).chain(others.iter()).take(e.passes);
                                let count: usize = used.clone().map(Vec::len).sum();
                                let every = count.div_ceil(super::estimate::MAX_SAMPLES).max(1);
                                bends_on = Some((
                                    e.noise_m,
                                    used.map(|l| l.iter().step_by(every).copied().collect())
                                        .collect(),
                                ));
                                blur_m = Some((
                                    e.bandwidth_m,
                                    e.run_floor_1pm2(e.bandwidth_m),
                                    e.wander_tolerance_m(e.bandwidth_m),
                                ));
                            }
                            refit = Some((e.wider_m.clone(), e.bandwidth_m));
                            fit = Some(GeometryFit {
                                noise_m: e.noise_m,
                                noise_from_source: e.noise_from
                                    == super::estimate::NoiseFrom::Source,
                                bandwidth_m: e.bandwidth_m,
                                passes: e.passes,
                                wider,
                                curvature_from: None,
                                error_floor: GEOMETRY_ERROR_FLOOR,
                                error_factor: GEOMETRY_ERROR_FACTOR,
                            });
                            e.points_m
                        }
                        None => {
                            notes.push(
                                "smoothing auto: no measurable position noise, the points are used as they are"
                                    .into(),
                            );
                            // The spline through clean points spreads a step of
                            // curvature over about one spacing of them.
                            blur_m = Some((
                                super::estimate::sample_spacing_m(&points, closed)
                                    .max(super::estimate::MIN_BLUR_M),
                                super::estimate::LEAST_RUN_FLOOR_1PM2,
                                None,
                            ));
                            points
                        }
                    }
                }
                Smoothing::Gaussian { sigma_m } => {
                    if sigma_m > 0.0 {
                        let mut lines: Vec<&[Point2<f64>]> = vec![&points];
                        lines.extend(others.iter().map(|l| l.as_slice()));
                        noise_note = super::estimate::noise_from_points(&lines)
                            .or(position_noise_m)
                            .map(|n| (n, sigma_m));
                        gaussian(&points, closed, sigma_m, p.element_length_m)
                    } else {
                        noise_note = super::estimate::noise_from_points(&[&points])
                            .or(position_noise_m)
                            .map(|n| (n, 0.0));
                        points
                    }
                }
            };
            let mut resampled = resample_spline(&smoothed, closed, p.element_length_m);
            let mut built = Track::from_points(&name, &resampled, closed);
            // A fit that folds (noise the bandwidth did not calm, somewhere) is not the end
            // of a drivable log: the fit at the wide end of the plausible range is smoother.
            if let (Err(Error::Track { message, .. }), Some((wide, h))) = (&built, &refit) {
                let message = message.clone();
                // The wider fit, then that with a Gaussian of one and two bandwidths
                // (which rounds the corner the fit overshot). The error bar's twin is the
                // next line of that chain (one bandwidth smoother, or two or three where
                // that folds), its steps put back as the used line's are: how much further
                // smoothing moves the lap.
                let chain =
                    |sigma_m: f64| smoothed_build(&name, wide, closed, sigma_m, p.element_length_m);
                for (k, sigma_m) in MEND_BANDWIDTHS.map(|k| k * h).into_iter().enumerate() {
                    let (again, t) = chain(sigma_m);
                    if let Ok(t) = t {
                        // (Further still where that folds too.)
                        let twin = (1..=3)
                            .find_map(|j| {
                                let further_m = f64::from(j) * h;
                                chain(sigma_m + further_m).1.ok().map(|w| (w, further_m))
                            })
                            .map(|(w, further_m)| {
                                let w = match blur_m {
                                    Some((b, floor, within)) => {
                                        super::estimate::straights_and_arcs(&w, b, b, floor, within)
                                    }
                                    None => w,
                                };
                                (w, further_m)
                            });
                        notes.push(format!(
                            "smoothing auto: the fit {message}; the fit at {:.2} times the bandwidth{} is used instead ({})",
                            super::estimate::RANGE_FACTOR,
                            if k > 0 {
                                format!(", smoothed by a {sigma_m:.1} m Gaussian,")
                            } else {
                                String::new()
                            },
                            match &twin {
                                Some((_, further_m)) => format!("its geometry error bar from the same smoothed by a further {further_m:.1} m"),
                                None => "no geometry error bar".to_string(),
                            }
                        ));
                        if let Some(f) = fit.as_mut() {
                            f.wider = twin.map(|(w, _)| w);
                        }
                        resampled = again;
                        built = Ok(t);
                        break;
                    }
                }
            }
            let track = built.map_err(|e| match e {
                // The fold was made by noise the smoothing asked for does not remove:
                // say so (the flag to change is the command's to name).
                Error::Track {
                    source_name,
                    message,
                } => match noise_note {
                    Some((noise_m, sigma_m)) if noise_m > 0.05 && sigma_m < 4.0 * noise_m => {
                        Error::Track {
                            source_name,
                            message: format!(
                                "{message}; the points are noisy (about {noise_m:.2} m), more than {} removes: leave the smoothing at auto",
                                if sigma_m > 0.0 {
                                    format!("a {sigma_m} m Gaussian")
                                } else {
                                    "no smoothing".to_string()
                                }
                            ),
                        }
                    }
                    _ if p.smoothing == Smoothing::Auto && sparse_share > 0.5 => Error::Track {
                        source_name,
                        message: format!(
                            "{message}; {:.0} % of the line is in steps of more than {SPARSE_STEP_M} m between points (the widest {widest_m:.0} m), too far apart to follow its corners: points every 1–3 m (a GPS at 5–20 Hz), or a log's yaw-rate or lateral-acceleration channel, give the geometry",
                            100.0 * sparse_share
                        ),
                    },
                    _ => Error::Track {
                        source_name,
                        message,
                    },
                },
                other => other,
            })?;
            let track = match blur_m {
                Some((b, floor, within)) => {
                    super::estimate::straights_and_arcs(&track, b, b, floor, within)
                }
                None => track,
            };
            let track = match bends_on {
                Some((noise_m, bend_passes)) => {
                    let passes: Vec<&[Point2<f64>]> =
                        bend_passes.iter().map(Vec::as_slice).collect();
                    // (A noise of the place, a logger's rounding, is the same on every
                    // lap.)
                    let alike = super::estimate::of_the_place(noise_m);
                    let (track, refitted) =
                        super::bends::refit_bends(&track, &passes, noise_m, alike);
                    notes.extend(refitted.note());
                    track
                }
                None => track,
            };
            if let (Some(log), Some((fixes, from_m))) = (log.as_mut(), fixes) {
                log.distance_m = on_the_line_m(&log.distance_m, &fixes, from_m, &track);
            }
            (track, resampled)
        }
        Geometry::Logged { .. } => unreachable!("turned into points above"),
        Geometry::Curvature {
            distance_m,
            curvature_1pm,
            length_m,
        } => {
            let closed = p.closed.or(closed).unwrap_or(false);
            let track = Track::from_curvature(
                &name,
                &distance_m,
                &curvature_1pm,
                length_m,
                closed,
                p.element_length_m,
            )?;
            let points = track.points();
            (track, points)
        }
    };
    if let Some(note) = super::smooth::spike_note(&track, p.smoothing.gaussian_m()) {
        notes.push(note);
    }
    let (track, surface) = with_surface(track, surface.as_ref(), &mut fit, &mut notes)?;
    Ok(Built {
        track,
        points_m: points,
        notes,
        log,
        fit,
        surface,
    })
}
