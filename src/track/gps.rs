//! Track stage, GPS logs (MODEL.md §2; thesis §2.6.2): latitude/longitude fixes to local
//! metres, standstill samples dropped, and the path split into laps where it comes back
//! through the start. Pure: the CSV reading is [`crate::input::gps_csv`].
//!
//! The projection is the equirectangular one about the first fix,
//! x = R_e (λ − λ₀) cos φ₀, y = R_e (φ − φ₀), not the thesis' eq. 2.2–2.3 (which has π/360
//! and no cos φ₀, so its east–west distances are wrong by a factor of 2 cos φ₀).

use super::source::{ChannelKind, CurvatureChannel};
use nalgebra::{Point2, Vector2};

/// Mean Earth radius, m.
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;

/// Consecutive kept samples closer than this are one standstill sample, m: they would
/// make zero-length elements.
pub const STANDSTILL_STEP_M: f64 = 0.05;

/// Below this speed the car is standing (or creeping in the paddock), m/s. GPS positions
/// of a parked car wander by metres, so where speed is known it, not distance, decides.
pub const STANDSTILL_SPEED_MPS: f64 = 0.5;

/// A step between two fixes faster than this is a glitch (a fix before lock, a jump), m/s.
pub const MAX_SPEED_MPS: f64 = 150.0;

/// A step shorter than this is never a glitch, m: at 25 Hz, white noise of σ = 2 m makes
/// steps of 5 m between fixes 0.04 s apart (125 m/s), and a glitch is a jump of tens of
/// metres.
pub const MIN_GLITCH_M: f64 = 15.0;

/// Without time, a single step longer than this is a glitch, m.
pub const MAX_STEP_M: f64 = 100.0;

/// Half width of the start gate: the path must come back within this of the start, m.
pub const GATE_HALF_WIDTH_M: f64 = 10.0;

/// A lap is complete when its length is within this fraction of the median lap's.
pub const COMPLETE_LAP_TOLERANCE: f64 = 0.05;

/// One GNSS fix, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatLon {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
}

/// Equirectangular projection about the first fix: x east, y north, m. Longitude
/// differences wrap at ±180°, so a track on the antimeridian stays in one piece.
pub fn project(fixes: &[LatLon]) -> Vec<Point2<f64>> {
    let Some(first) = fixes.first() else {
        return Vec::new();
    };
    let cos_lat0 = first.lat_deg.to_radians().cos();
    fixes
        .iter()
        .map(|f| {
            let dlon_deg = (f.lon_deg - first.lon_deg + 540.0).rem_euclid(360.0) - 180.0;
            Point2::new(
                EARTH_RADIUS_M * dlon_deg.to_radians() * cos_lat0,
                EARTH_RADIUS_M * (f.lat_deg - first.lat_deg).to_radians(),
            )
        })
        .collect()
}

/// Speed from positions and time, m/s: the distance over about one second centred on
/// each sample (less across a gap in the log). Samples with no usable neighbour get 0.
pub fn speed_from_positions(points: &[Point2<f64>], time_s: &[f64]) -> Vec<f64> {
    const HALF_WINDOW_S: f64 = 0.5;
    const GAP_S: f64 = 2.0;
    let n = points.len().min(time_s.len());
    (0..n)
        .map(|i| {
            let mut a = i;
            while a > 0
                && time_s[i] - time_s[a - 1] <= HALF_WINDOW_S
                && time_s[a] - time_s[a - 1] < GAP_S
            {
                a -= 1;
            }
            let mut b = i;
            while b + 1 < n
                && time_s[b + 1] - time_s[i] <= HALF_WINDOW_S
                && time_s[b + 1] - time_s[b] < GAP_S
            {
                b += 1;
            }
            let dt = time_s[b] - time_s[a];
            if dt > 0.0 {
                (points[b] - points[a]).norm() / dt
            } else {
                0.0
            }
        })
        .collect()
}

/// Indices of the samples to keep: not standing (speed at least
/// [`STANDSTILL_SPEED_MPS`] where speed is known) and at least [`STANDSTILL_STEP_M`]
/// from the last kept sample.
pub fn moving(points: &[Point2<f64>], speed_mps: Option<&[f64]>) -> Vec<usize> {
    let mut kept: Vec<usize> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        if speed_mps.is_some_and(|v| v.get(i).is_none_or(|&v| v < STANDSTILL_SPEED_MPS)) {
            continue;
        }
        if kept
            .last()
            .is_none_or(|&k| (p - points[k]).norm() >= STANDSTILL_STEP_M)
        {
            kept.push(i);
        }
    }
    kept
}

/// The longest run of samples without a glitch (a step faster than [`MAX_SPEED_MPS`] and
/// longer than [`MIN_GLITCH_M`],
/// or longer than [`MAX_STEP_M`] without time), as an index range. `time_s` must
/// increase strictly (pass `None` otherwise).
pub fn longest_clean_run(points: &[Point2<f64>], time_s: Option<&[f64]>) -> std::ops::Range<usize> {
    let mut best = 0..points.len().min(1);
    let mut start = 0;
    for i in 1..=points.len() {
        let jump = i < points.len() && {
            let step_m = (points[i] - points[i - 1]).norm();
            match time_s {
                Some(t) => step_m > MIN_GLITCH_M && step_m > MAX_SPEED_MPS * (t[i] - t[i - 1]),
                None => step_m > MAX_STEP_M,
            }
        };
        if i == points.len() || jump {
            if i - start > best.len() {
                best = start..i;
            }
            start = i;
        }
    }
    best
}

/// Length of an open polyline, m.
pub fn path_length_m(points: &[Point2<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The start gate: a line through a point of the path, perpendicular to the heading there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gate {
    /// Index of the path point the gate stands on.
    pub index: usize,
    /// Where it stands, m.
    pub at: Point2<f64>,
    /// Unit heading of the path there.
    pub heading: Vector2<f64>,
    /// Half its width, m.
    pub half_width_m: f64,
}

/// One lap: `points[start..end]`, a closed line (the last point joins the first).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LapSpan {
    /// First point (on or just past the gate).
    pub start: usize,
    /// One past the last point (the next lap's first).
    pub end: usize,
    /// Length of the closed lap, m.
    pub length_m: f64,
}

/// Laps found in a path.
#[derive(Debug, Clone, PartialEq)]
pub struct LapSplit {
    /// The gate the laps start and end at; `None` if the path has no heading at all.
    pub gate: Option<Gate>,
    /// Distance along the path from its first point to the gate, m (an out-lap dropped).
    pub gate_distance_m: f64,
    /// The laps in driving order (empty when the path never comes back).
    pub laps: Vec<LapSpan>,
}

impl LapSplit {
    /// Indices (into `laps`) of the complete laps: within [`COMPLETE_LAP_TOLERANCE`] of
    /// the median lap length (laps through the pits or cut short are not).
    pub fn complete(&self) -> Vec<usize> {
        if self.laps.is_empty() {
            return Vec::new();
        }
        let mut lengths: Vec<f64> = self.laps.iter().map(|l| l.length_m).collect();
        lengths.sort_by(f64::total_cmp);
        let median_m = lengths[(lengths.len() - 1) / 2];
        (0..self.laps.len())
            .filter(|&i| {
                (self.laps[i].length_m - median_m).abs() <= COMPLETE_LAP_TOLERANCE * median_m
            })
            .collect()
    }
}

/// The gate at path point `index`: heading towards the first point at least 2 m on.
fn gate_at(points: &[Point2<f64>], index: usize, half_width_m: f64) -> Option<Gate> {
    const HEADING_BASE_M: f64 = 2.0;
    let at = points[index];
    let ahead = points[index + 1..]
        .iter()
        .find(|p| (*p - at).norm() >= HEADING_BASE_M)?;
    Some(Gate {
        index,
        at,
        heading: (ahead - at).normalize(),
        half_width_m,
    })
}

/// Indices where the path crosses the gate forwards (the first point past it), after the
/// gate's own point. Hysteresis: a crossing only counts once the path has been more than
/// two gate widths away since the last one, so GPS jitter at the line counts once.
///
/// Only the segments [`SegmentGrid::near`] returns are looked at: a segment it leaves out
/// starts more than two gate widths from the gate (so it arms it) and cannot cross it,
/// which gives the same crossings as a walk over every segment.
fn crossings(points: &[Point2<f64>], gate: &Gate, grid: &SegmentGrid) -> Vec<usize> {
    let normal = Vector2::new(-gate.heading.y, gate.heading.x);
    let along = |p: &Point2<f64>| (p - gate.at).dot(&gate.heading);
    let mut armed = false;
    let mut out = Vec::new();
    let mut next = gate.index;
    for (first, end) in grid.near(gate.at, 2.0 * gate.half_width_m, gate.index) {
        if first > next {
            armed = true; // a segment left out in between started far from the gate
        }
        for i in first..end {
            let (a, b) = (points[i], points[i + 1]);
            if (a - gate.at).norm() > 2.0 * gate.half_width_m {
                armed = true;
            }
            let (sa, sb) = (along(&a), along(&b));
            if armed && sa < 0.0 && sb >= 0.0 {
                let f = -sa / (sb - sa);
                let cross = a + f * (b - a);
                if (cross - gate.at).dot(&normal).abs() <= gate.half_width_m {
                    out.push(i + 1);
                    armed = false;
                }
            }
        }
        next = end;
    }
    out
}

/// The path's segments (`i` joins points `i` and `i + 1`) filed by the square cells their
/// bounding boxes touch, as runs of consecutive indices, so the segments near a point are
/// found without a walk over the whole path. Segments whose boxes span more than
/// [`SegmentGrid::MAX_SPAN`] cells a side (glitch-length steps) are kept in one list
/// every query returns.
struct SegmentGrid {
    cell_m: f64,
    cells: std::collections::HashMap<(i64, i64), Vec<(usize, usize)>>,
    long: Vec<(usize, usize)>,
    segments: usize,
}

impl SegmentGrid {
    const MAX_SPAN: i64 = 4;

    /// Cells of at least `min_cell_m`, and twice the median step (a sparse log's steps
    /// stay within a few cells).
    fn new(points: &[Point2<f64>], min_cell_m: f64) -> SegmentGrid {
        let segments = points.len().saturating_sub(1);
        let mut steps: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let median_m = if steps.is_empty() {
            0.0
        } else {
            let k = steps.len() / 2;
            *steps.select_nth_unstable_by(k, f64::total_cmp).1
        };
        let mut cell_m = min_cell_m.max(2.0 * median_m);
        if !(cell_m.is_finite() && cell_m > 0.0) {
            cell_m = 1.0;
        }
        let mut grid = SegmentGrid {
            cell_m,
            cells: std::collections::HashMap::new(),
            long: Vec::new(),
            segments,
        };
        let push = |runs: &mut Vec<(usize, usize)>, i: usize| match runs.last_mut() {
            Some(run) if run.1 == i => run.1 = i + 1,
            _ => runs.push((i, i + 1)),
        };
        for i in 0..segments {
            let (a, b) = (points[i], points[i + 1]);
            let (x0, x1) = (grid.cell(a.x.min(b.x)), grid.cell(a.x.max(b.x)));
            let (y0, y1) = (grid.cell(a.y.min(b.y)), grid.cell(a.y.max(b.y)));
            if x1 - x0 >= Self::MAX_SPAN || y1 - y0 >= Self::MAX_SPAN {
                push(&mut grid.long, i);
                continue;
            }
            for cx in x0..=x1 {
                for cy in y0..=y1 {
                    push(grid.cells.entry((cx, cy)).or_default(), i);
                }
            }
        }
        grid
    }

    fn cell(&self, v: f64) -> i64 {
        (v / self.cell_m).floor() as i64
    }

    /// Runs `(first, end)` of segment indices from `from` on, in order and disjoint,
    /// holding every segment whose box touches the square of half side `r_m` about `c`
    /// (and perhaps others).
    fn near(&self, c: Point2<f64>, r_m: f64, from: usize) -> Vec<(usize, usize)> {
        let mut runs: Vec<(usize, usize)> = self.long.clone();
        for cx in self.cell(c.x - r_m)..=self.cell(c.x + r_m) {
            for cy in self.cell(c.y - r_m)..=self.cell(c.y + r_m) {
                if let Some(r) = self.cells.get(&(cx, cy)) {
                    runs.extend_from_slice(r);
                }
            }
        }
        runs.sort_unstable();
        let mut merged: Vec<(usize, usize)> = Vec::with_capacity(runs.len());
        for (first, end) in runs {
            let (first, end) = (first.max(from), end.min(self.segments));
            if first >= end {
                continue;
            }
            match merged.last_mut() {
                Some(last) if first <= last.1 => last.1 = last.1.max(end),
                _ => merged.push((first, end)),
            }
        }
        merged
    }
}

/// Split a path into laps at a start gate of half width `half_width_m`.
///
/// The gate stands at the first point of the path the car comes back through most often:
/// the first moving point when the log starts on the line, a point further on when it
/// starts in the paddock (the out-lap before it is dropped). Candidates are tried every
/// 5 m over the first half of the path (at most 3 km); the earliest wins a tie.
pub fn split_laps(points: &[Point2<f64>], half_width_m: f64) -> LapSplit {
    const CANDIDATE_STEP_M: f64 = 5.0;
    const MAX_SEARCH_M: f64 = 3000.0;
    let mut none = LapSplit {
        gate: None,
        gate_distance_m: 0.0,
        laps: Vec::new(),
    };
    if points.len() < 3 {
        return none;
    }
    let total_m = path_length_m(points);
    let limit_m = (0.5 * total_m).min(MAX_SEARCH_M);
    let grid = SegmentGrid::new(points, half_width_m);
    let mut best: Option<(Gate, f64, Vec<usize>)> = None;
    let (mut distance_m, mut next_m) = (0.0, 0.0);
    for i in 0..points.len() - 1 {
        if i > 0 {
            distance_m += (points[i] - points[i - 1]).norm();
        }
        if distance_m > limit_m && i > 0 {
            break;
        }
        if distance_m < next_m {
            continue;
        }
        next_m = distance_m + CANDIDATE_STEP_M;
        let Some(gate) = gate_at(points, i, half_width_m) else {
            break;
        };
        if none.gate.is_none() {
            none.gate = Some(gate);
        }
        let found = crossings(points, &gate, &grid);
        if best.as_ref().is_none_or(|b| found.len() > b.2.len()) {
            best = Some((gate, distance_m, found));
        }
    }
    let Some((gate, gate_distance_m, found)) = best.filter(|b| !b.2.is_empty()) else {
        return none;
    };
    let mut starts = vec![gate.index];
    starts.extend(found);
    let laps = starts
        .windows(2)
        .map(|w| {
            let lap = &points[w[0]..w[1]];
            LapSpan {
                start: w[0],
                end: w[1],
                length_m: path_length_m(lap) + (lap[lap.len() - 1] - lap[0]).norm(),
            }
        })
        .collect();
    LapSplit {
        gate: Some(gate),
        gate_distance_m,
        laps,
    }
}

/// Slowest speed at which a logged channel's curvature is used, m/s: below it the division
/// by v (or v²) turns the channel's noise into any curvature.
pub const CHANNEL_MIN_SPEED_MPS: f64 = 2.0;

/// Tightest curvature believed from a channel, 1/m (R 2 m): a sample beyond is clipped.
pub const CHANNEL_MAX_CURVATURE_1PM: f64 = 0.5;

/// Narrowest kernel along the line for a channel's curvature, m.
pub const CHANNEL_MIN_BANDWIDTH_M: f64 = 0.1;

/// The kernel in combined sample spacings (all passes together).
pub const CHANNEL_SPACING_FACTOR: f64 = 0.1;

/// Most passes a channel's curvature is averaged over (the first ones; a long log's others
/// add little and cost an alignment each).
pub const MAX_CHANNEL_PASSES: usize = 20;

/// Windows of at least this length compare the channel's turning with the GPS path's, m.
const CHECK_WINDOW_M: f64 = 20.0;

/// Rounds of aligning every pass on all of them folded together.
const ALIGN_ROUNDS: usize = 2;

/// Kernel of the profiles the passes are aligned by, m.
const ALIGN_KERNEL_M: f64 = 1.0;

/// Grid of the channel's profile, m (at most).
const CHANNEL_GRID_M: f64 = 0.25;

/// A track's curvature from a logged channel: a profile along the distance the logged
/// speed gives, with what was checked and chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelProfile {
    /// Grid distances from the start, m (from 0, evenly spaced).
    pub distance_m: Vec<f64>,
    /// Curvature at each, 1/m (left positive).
    pub curvature_1pm: Vec<f64>,
    /// The same at √2 times the kernel (the wide end of its plausible range).
    pub wider_1pm: Vec<f64>,
    /// Length of the line, m.
    pub length_m: f64,
    /// Kernel width along the line (its standard deviation), m.
    pub bandwidth_m: f64,
    /// Passes fitted together.
    pub passes: usize,
    /// Samples used.
    pub samples: usize,
    /// What was checked and changed, one line each.
    pub notes: Vec<String>,
}

/// One pass of a channel: distance of each sample from the pass's first (∫ v dt), its
/// curvature, its weight (inverse variance, up to a factor) and its speed.
struct ChannelPass {
    d: Vec<f64>,
    k: Vec<f64>,
    w: Vec<f64>,
    v: Vec<f64>,
}

/// The turning of a polyline from its first point to each point, rad (the signed angle
/// between consecutive segments, summed; a zero-length segment turns nothing).
fn turning(points: &[Point2<f64>]) -> Vec<f64> {
    let n = points.len();
    let mut out = vec![0.0; n];
    let mut last: Option<Vector2<f64>> = None;
    for i in 1..n {
        out[i] = out[i - 1];
        let seg = points[i] - points[i - 1];
        if seg.norm() < 1e-9 {
            continue;
        }
        if let Some(a) = last {
            let turn = (a.x * seg.y - a.y * seg.x).atan2(a.dot(&seg));
            out[i - 1] += turn;
            out[i] += turn;
        }
        last = Some(seg);
    }
    out
}

/// Weighted samples `(u, value, weight)` averaged onto a grid of `count` points `step_m`
/// apart by a Gaussian kernel of standard deviation `h_m` (wrapped around `count ×
/// step_m` when `periodic`); grid points with no sample near get the nearest one's value.
fn kernel_profile(
    samples: &[(f64, f64, f64)],
    h_m: f64,
    step_m: f64,
    count: usize,
    periodic: bool,
) -> Vec<f64> {
    let mut num = vec![0.0; count];
    let mut den = vec![0.0; count];
    let reach = (3.0 * h_m / step_m).ceil() as isize;
    for &(u, value, weight) in samples {
        if weight <= 0.0 {
            continue;
        }
        let c = (u / step_m).round() as isize;
        for j in c - reach..=c + reach {
            let jj = if periodic {
                j.rem_euclid(count as isize) as usize
            } else if j < 0 || j >= count as isize {
                continue;
            } else {
                j as usize
            };
            let x = (j as f64 * step_m - u) / h_m;
            let k = weight * (-0.5 * x * x).exp();
            num[jj] += k * value;
            den[jj] += k;
        }
    }
    let max_den = den.iter().copied().fold(0.0, f64::max);
    let have: Vec<bool> = den.iter().map(|&d| d > 1e-9 * max_den && d > 0.0).collect();
    let mut out: Vec<f64> = (0..count)
        .map(|j| if have[j] { num[j] / den[j] } else { f64::NAN })
        .collect();
    // Fill the gaps from the nearest grid point with samples.
    let mut dist = vec![usize::MAX; count];
    let mut val = vec![0.0; count];
    let mut last: Option<(usize, f64)> = None;
    for j in 0..count {
        if have[j] {
            last = Some((j, out[j]));
        } else if let Some((i, v)) = last {
            dist[j] = j - i;
            val[j] = v;
        }
    }
    last = None;
    for j in (0..count).rev() {
        if have[j] {
            last = Some((j, out[j]));
        } else if let Some((i, v)) = last {
            if i - j < dist[j] {
                dist[j] = i - j;
                val[j] = v;
            }
        }
    }
    for j in 0..count {
        if !have[j] {
            out[j] = if dist[j] == usize::MAX { 0.0 } else { val[j] };
        }
    }
    out
}

/// The shift δ (m, within ±`reach_m`) that best lays profile `b` on profile `a` (both
/// on the grid `step_m`): `b[u + δ] ≈ a[u]`, by normalised cross-correlation over their
/// overlap, refined between grid points.
fn best_shift(a: &[f64], b: &[f64], step_m: f64, reach_m: f64) -> f64 {
    let reach = (reach_m / step_m).ceil() as isize;
    let score = |s: isize| -> f64 {
        let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
        for (i, &x) in a.iter().enumerate() {
            let j = i as isize + s;
            if j < 0 || j >= b.len() as isize {
                continue;
            }
            let y = b[j as usize];
            ab += x * y;
            aa += x * x;
            bb += y * y;
        }
        if aa > 0.0 && bb > 0.0 {
            ab / (aa * bb).sqrt()
        } else {
            f64::NEG_INFINITY
        }
    };
    let scores: Vec<f64> = (-reach..=reach).map(score).collect();

    let (mut best, mut best_v) = (0usize, f64::NEG_INFINITY);
    for (i, &v) in scores.iter().enumerate() {
        if v > best_v {
            (best, best_v) = (i, v);
        }
    }
    let mut shift = best as f64 - reach as f64;
    if best > 0 && best + 1 < scores.len() {
        let (l, c, r) = (scores[best - 1], scores[best], scores[best + 1]);
        let den = l - 2.0 * c + r;
        if l.is_finite() && r.is_finite() && den < 0.0 {
            shift += (0.5 * (l - r) / den).clamp(-0.5, 0.5);
        }
    }
    shift * step_m
}

/// The track's curvature from a logged channel (issue 13, item 3; OpenLAP's logged-data
/// mode): κ = r / v from a yaw rate or a_y / v² from a lateral acceleration, at the
/// distance ∫ v dt along each pass, every pass aligned on the first by the curvature
/// itself and averaged by a light kernel (samples weighted by their inverse variance,
/// v² or v⁴: nothing below [`CHANNEL_MIN_SPEED_MPS`]). The GPS path checks it: its
/// turning over windows of 20 m against the channel's gives the sign convention (flipped
/// where they turn opposite ways), and the unit where the name had none; its length the
/// speed's. A circuit's heading is closed to whole turns (the gap spread as a sensor
/// bias would spread it, ∝ 1/v² or 1/v). `Err` says why the channel is not used (the
/// positions are then).
pub fn channel_profile(
    laps: &[Vec<Point2<f64>>],
    ch: &CurvatureChannel,
    closed: bool,
) -> std::result::Result<ChannelProfile, String> {
    let name = match ch.kind {
        ChannelKind::YawRate => "yaw rate",
        ChannelKind::Lateral => "lateral acceleration",
    };
    // A log without positions (`laps` empty): the channel alone, its unit and sign as the
    // importer decided them.
    let positions = !laps.is_empty();
    let n_pass = (if positions {
        laps.len()
    } else {
        ch.value.len()
    })
    .min(ch.value.len())
    .min(ch.speed_mps.len())
    .min(ch.time_s.len())
    .min(MAX_CHANNEL_PASSES);
    let mut passes: Vec<ChannelPass> = Vec::with_capacity(n_pass);
    for (k, val) in ch.value.iter().enumerate().take(n_pass) {
        let (v, t) = (&ch.speed_mps[k], &ch.time_s[k]);
        // A pass's positions, where the log has them, set its samples.
        let n = laps.get(k).map_or(val.len(), Vec::len);
        if val.len() != n || v.len() != n || t.len() != n || n < 4 {
            return Err(format!(
                "the {name} channel does not have a value at every fix"
            ));
        }
        let mut d = vec![0.0; n];
        for i in 1..n {
            let dt = t[i] - t[i - 1];
            if dt.is_nan() || dt <= 0.0 {
                return Err("time does not increase from fix to fix".into());
            }
            d[i] = d[i - 1] + 0.5 * (v[i] + v[i - 1]) * dt;
        }
        let (mut kk, mut w) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            if v[i] >= CHANNEL_MIN_SPEED_MPS && val[i].is_finite() {
                let (kappa, weight) = match ch.kind {
                    ChannelKind::YawRate => (val[i] / v[i], v[i] * v[i]),
                    ChannelKind::Lateral => (val[i] / (v[i] * v[i]), v[i].powi(4)),
                };
                kk[i] = kappa.clamp(-CHANNEL_MAX_CURVATURE_1PM, CHANNEL_MAX_CURVATURE_1PM);
                w[i] = weight;
            }
        }
        passes.push(ChannelPass {
            d,
            k: kk,
            w,
            v: v.clone(),
        });
    }
    if passes.is_empty() {
        return Err(format!("the {name} channel has no pass"));
    }
    let mut notes = Vec::new();
    if laps.len() > n_pass && n_pass == MAX_CHANNEL_PASSES {
        notes.push(format!(
            "the channel's curvature is averaged over the first {MAX_CHANNEL_PASSES} of {} laps",
            laps.len()
        ));
    }

    let (factor, sign, gps_length_m) = if positions {
        check_against_path(laps, &passes, ch, name, n_pass, &mut notes)?
    } else {
        (1.0, 1.0, 0.0)
    };
    for p in passes.iter_mut() {
        for x in p.k.iter_mut() {
            *x *= sign * factor;
        }
    }

    // Length and alignment.
    let lengths: Vec<f64> = passes.iter().map(|p| p.d[p.d.len() - 1]).collect();
    if gps_length_m > 0.0 && (lengths[0] / gps_length_m - 1.0).abs() > 0.1 {
        return Err(format!(
            "the distance from the speed ({:.1} m) and the GPS path's length ({gps_length_m:.1} m) differ by more than 10 %: check the speed's unit",
            lengths[0]
        ));
    }
    align_and_profile(passes, lengths, ch, name, closed, gps_length_m, notes)
}

/// The GPS path's turning against the channel's, window by window: the unit factor (where
/// the name gave none), the sign, and the first pass's path length.
fn check_against_path(
    laps: &[Vec<Point2<f64>>],
    passes: &[ChannelPass],
    ch: &CurvatureChannel,
    name: &str,
    n_pass: usize,
    notes: &mut Vec<String>,
) -> std::result::Result<(f64, f64, f64), String> {
    let line_refs: Vec<&[Point2<f64>]> = laps[..n_pass].iter().map(|l| l.as_slice()).collect();
    let noise_m = super::estimate::noise_from_points(&line_refs).unwrap_or(0.0);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    let mut gps_length_m = 0.0;
    for (k, pass) in passes.iter().enumerate() {
        let calm = super::estimate::calmed(&laps[k], noise_m);
        if k == 0 {
            gps_length_m = path_length_m(&calm);
        }
        let tg = turning(&calm);
        let n = pass.d.len();
        let mut tc = vec![0.0; n];
        for i in 1..n {
            tc[i] = tc[i - 1] + 0.5 * (pass.k[i] + pass.k[i - 1]) * (pass.d[i] - pass.d[i - 1]);
        }
        let mut a = 0;
        for b in 1..n {
            if pass.d[b] - pass.d[a] >= CHECK_WINDOW_M || b == n - 1 {
                let (x, y) = (tc[b] - tc[a], tg[b] - tg[a]);
                sxy += x * y;
                sxx += x * x;
                syy += y * y;
                a = b;
            }
        }
    }
    if sxx < 1e-6 || syy < 1e-6 {
        return Err(format!(
            "the {name} channel or the GPS path shows no turning to compare"
        ));
    }
    let slope = sxy / sxx;
    let correlation = sxy / (sxx * syy).sqrt();
    if correlation.abs() < 0.5 {
        return Err(format!(
            "the {name} channel's turning does not follow the GPS path's (correlation {correlation:.2})"
        ));
    }
    let mut factor = 1.0;
    if !ch.unit_given {
        if let Some((f, unit)) = ch.alternative {
            if (slope.abs() / f).ln().abs() < slope.abs().ln().abs() {
                factor = f;
                notes.push(format!(
                    "the {name} channel's unit taken as {unit}: with it the channel turns as the GPS path does"
                ));
            }
        }
    }
    let ratio = slope.abs() / factor;
    if !(0.5..=2.0).contains(&ratio) {
        return Err(format!(
            "the {name} channel turns {ratio:.2} times as much as the GPS path: check its unit"
        ));
    }
    let sign = if slope < 0.0 {
        notes.push(format!(
            "the {name} channel is positive to the right (the GPS path turns the other way, correlation {:.2}): its sign is flipped",
            correlation
        ));
        -1.0
    } else {
        1.0
    };
    Ok((factor, sign, gps_length_m))
}

/// The passes aligned (a circuit's), folded and averaged by the kernel into the profile.
fn align_and_profile(
    passes: Vec<ChannelPass>,
    lengths: Vec<f64>,
    ch: &CurvatureChannel,
    name: &str,
    closed: bool,
    gps_length_m: f64,
    mut notes: Vec<String>,
) -> std::result::Result<ChannelProfile, String> {
    let mut shifts = vec![0.0; passes.len()];
    let length_m = if closed && passes.len() > 1 {
        let grid = |p: &ChannelPass, len: f64| -> Vec<f64> {
            let count = (len / CHANNEL_GRID_M).floor() as usize + 1;
            let s: Vec<(f64, f64, f64)> =
                (0..p.d.len()).map(|i| (p.d[i], p.k[i], p.w[i])).collect();
            kernel_profile(&s, ALIGN_KERNEL_M, CHANNEL_GRID_M, count, false)
        };
        let first = grid(&passes[0], lengths[0]);
        let max_step = passes
            .iter()
            .flat_map(|p| p.d.windows(2).map(|w| w[1] - w[0]))
            .fold(0.0, f64::max);
        let reach_m = (3.0 * max_step).max(10.0);
        for k in 1..passes.len() {
            shifts[k] = best_shift(
                &first,
                &grid(&passes[k], lengths[k]),
                CHANNEL_GRID_M,
                reach_m,
            );
        }
        let length_of = |shifts: &[f64]| -> f64 {
            // Consecutive passes: the lap from one pass's first sample to the next's is
            // the lap plus the difference of their offsets past the gate.
            let mut est = Vec::new();
            for k in 0..passes.len() {
                if let Some(j) = (0..passes.len())
                    .find(|&j| ch.lap_number.get(j) == ch.lap_number.get(k).map(|n| n + 1).as_ref())
                {
                    est.push(lengths[k] - shifts[k] + shifts[j]);
                }
            }
            if est.is_empty() {
                lengths.iter().sum::<f64>() / lengths.len() as f64
            } else {
                est.iter().sum::<f64>() / est.len() as f64
            }
        };
        // Then each pass again against all of them folded together (denser than one).
        for _ in 0..ALIGN_ROUNDS {
            let l = length_of(&shifts);
            let count = ((l / CHANNEL_GRID_M).round() as usize).max(8);
            let step = l / count as f64;
            let all: Vec<(f64, f64, f64)> = passes
                .iter()
                .enumerate()
                .flat_map(|(k, p)| {
                    let shift = shifts[k];
                    (0..p.d.len()).map(move |i| ((p.d[i] - shift).rem_euclid(l), p.k[i], p.w[i]))
                })
                .collect();
            let fold = kernel_profile(&all, ALIGN_KERNEL_M, step, count, true);
            let mut next = shifts.clone();
            for k in 0..passes.len() {
                let pk = grid(&passes[k], lengths[k]);
                let a: Vec<f64> = (0..pk.len())
                    .map(|j| fold[((j as f64 * CHANNEL_GRID_M / step).round() as usize) % count])
                    .collect();
                next[k] = best_shift(&a, &pk, CHANNEL_GRID_M, 0.5 * reach_m);
            }
            let anchor = next[0];
            for x in next.iter_mut() {
                *x -= anchor;
            }
            shifts = next;
        }
        length_of(&shifts)
    } else {
        lengths[0]
    };
    if !(length_m.is_finite() && length_m > 1.0) {
        return Err("the distance from the speed has no length".into());
    }
    let mut samples: Vec<(f64, f64, f64)> = Vec::new();
    let mut speeds: Vec<(f64, f64, f64)> = Vec::new();
    for (k, p) in passes.iter().enumerate() {
        for i in 0..p.d.len() {
            let u = p.d[i] - shifts[k];
            let u = if closed {
                u.rem_euclid(length_m)
            } else {
                u.clamp(0.0, length_m)
            };
            samples.push((u, p.k[i], p.w[i]));
            speeds.push((u, p.v[i], 1.0));
        }
    }
    let used = samples.iter().filter(|s| s.2 > 0.0).count();
    let count = if closed {
        ((length_m / CHANNEL_GRID_M).round() as usize).max(8)
    } else {
        ((length_m / CHANNEL_GRID_M).ceil() as usize).max(8) + 1
    };
    let step_m = length_m / if closed { count } else { count - 1 } as f64;
    let rho = used as f64 / length_m;
    let bandwidth_m = (CHANNEL_SPACING_FACTOR / rho.max(1e-9)).max(CHANNEL_MIN_BANDWIDTH_M);
    let v_mean = kernel_profile(&speeds, 2.0, step_m, count, closed);
    let profile = |h: f64, notes: Option<&mut Vec<String>>| -> Vec<f64> {
        let mut k = kernel_profile(&samples, h, step_m, count, closed);
        if closed {
            let total: f64 = k.iter().sum::<f64>() * step_m;
            let turns = (total / std::f64::consts::TAU).round();
            let gap = turns * std::f64::consts::TAU - total;
            let model: Vec<f64> = v_mean
                .iter()
                .map(|&v| {
                    let v = v.max(CHANNEL_MIN_SPEED_MPS);
                    match ch.kind {
                        ChannelKind::YawRate => 1.0 / v,
                        ChannelKind::Lateral => 1.0 / (v * v),
                    }
                })
                .collect();
            let bias = gap / (model.iter().sum::<f64>() * step_m);

            for (x, m) in k.iter_mut().zip(&model) {
                *x += bias * m;
            }
            if let Some(notes) = notes {
                notes.push(format!(
                    "heading closed to {} turn{} by {:+.1}° (a {name} bias of {:+.3} {})",
                    turns,
                    if turns.abs() == 1.0 { "" } else { "s" },
                    gap.to_degrees(),
                    bias,
                    match ch.kind {
                        ChannelKind::YawRate => "rad/s",
                        ChannelKind::Lateral => "m/s²",
                    }
                ));
            }
        }
        k
    };
    let curvature_1pm = profile(bandwidth_m, Some(&mut notes));
    let wider_1pm = profile(super::estimate::RANGE_FACTOR * bandwidth_m, None);
    notes.push(format!(
        "curvature from the {} ({} pass{}, {used} samples, kernel {bandwidth_m:.2} m), along the distance from the speed: {length_m:.1} m{}",
        ch.from,
        passes.len(),
        if passes.len() == 1 { "" } else { "es" },
        if gps_length_m > 0.0 {
            format!(" (the GPS path's: {gps_length_m:.1} m)")
        } else {
            String::new()
        }
    ));
    Ok(ChannelProfile {
        distance_m: (0..count).map(|j| j as f64 * step_m).collect(),
        curvature_1pm,
        wider_1pm,
        length_m,
        bandwidth_m,
        passes: passes.len(),
        samples: used,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The walk over every segment that [`crossings`] shortens: the reference it must equal.
    /// Indices where the path crosses the gate forwards (the first point past it), after the
    /// gate's own point. Hysteresis: a crossing only counts once the path has been more than
    /// two gate widths away since the last one, so GPS jitter at the line counts once.
    fn crossings_by_walk(points: &[Point2<f64>], gate: &Gate) -> Vec<usize> {
        let normal = Vector2::new(-gate.heading.y, gate.heading.x);
        let along = |p: &Point2<f64>| (p - gate.at).dot(&gate.heading);
        let mut armed = false;
        let mut out = Vec::new();
        for i in gate.index..points.len().saturating_sub(1) {
            let (a, b) = (points[i], points[i + 1]);
            if (a - gate.at).norm() > 2.0 * gate.half_width_m {
                armed = true;
            }
            let (sa, sb) = (along(&a), along(&b));
            if armed && sa < 0.0 && sb >= 0.0 {
                let f = -sa / (sb - sa);
                let cross = a + f * (b - a);
                if (cross - gate.at).dot(&normal).abs() <= gate.half_width_m {
                    out.push(i + 1);
                    armed = false;
                }
            }
        }
        out
    }

    /// Random walks that keep coming back near the origin, and gates on them: the grid
    /// finds exactly the crossings a walk over every segment finds.
    #[test]
    fn crossings_match_a_walk_over_every_segment() {
        let mut state = 12345u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut total = 0;
        for path in 0..20 {
            let step_m = [0.2, 1.0, 7.0, 40.0][path % 4];
            // Ten noisy laps of a circle of 300 steps, each at its own offset, with
            // jitter along and across and a rare glitch far off.
            let r_m = 300.0 * step_m / std::f64::consts::TAU;
            let mut pts = Vec::new();
            for _ in 0..10 {
                let offset_m = (uniform() - 0.5) * 30.0;
                for j in 0..300 {
                    let t = std::f64::consts::TAU * (j as f64 + 2.0 * (uniform() - 0.5)) / 300.0;
                    let r = r_m + offset_m + (uniform() - 0.5) * 3.0 * step_m;
                    let glitch = if uniform() < 0.002 { 80.0 } else { 0.0 };
                    pts.push(Point2::new(r * t.sin() + glitch, r_m - r * t.cos()));
                }
            }
            for hw in [1.0, GATE_HALF_WIDTH_M, 25.0] {
                let grid = SegmentGrid::new(&pts, hw);
                for k in 0..30 {
                    let index = (uniform() * 2900.0) as usize;
                    let Some(gate) = gate_at(&pts, index, hw) else {
                        continue;
                    };
                    let found = crossings(&pts, &gate, &grid);
                    total += found.len();
                    assert_eq!(
                        found,
                        crossings_by_walk(&pts, &gate),
                        "path {path}, half width {hw}, gate {k} at {index}"
                    );
                }
            }
        }
        assert!(
            total > 1000,
            "the walks come back through their gates: {total}"
        );
    }

    /// Fixes on a circle of radius `r_m` about (lat0, lon0), `n` per lap, `laps` laps.
    fn circle(lat0: f64, lon0: f64, r_m: f64, n: usize, laps: usize) -> Vec<LatLon> {
        (0..n * laps)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                let (x, y) = (r_m * t.sin(), r_m * (1.0 - t.cos()));
                LatLon {
                    lat_deg: lat0 + (y / EARTH_RADIUS_M).to_degrees(),
                    lon_deg: lon0 + (x / (EARTH_RADIUS_M * lat0.to_radians().cos())).to_degrees(),
                }
            })
            .collect()
    }

    #[test]
    fn the_projection_keeps_east_and_north_distances() {
        // One arc-minute of latitude is a nautical mile (to the sphere's 1852 m).
        let p = project(&[
            LatLon {
                lat_deg: 42.0,
                lon_deg: -84.0,
            },
            LatLon {
                lat_deg: 42.0 + 1.0 / 60.0,
                lon_deg: -84.0 + 1.0 / 60.0,
            },
        ]);
        let arcmin_m = EARTH_RADIUS_M * (1.0f64 / 60.0).to_radians();
        assert!((p[1].y - arcmin_m).abs() < 1e-6);
        assert!((p[1].x - arcmin_m * 42f64.to_radians().cos()).abs() < 1e-6);
        // Across the antimeridian.
        let q = project(&[
            LatLon {
                lat_deg: 0.0,
                lon_deg: 179.9999,
            },
            LatLon {
                lat_deg: 0.0,
                lon_deg: -179.9999,
            },
        ]);
        assert!((q[1].x - EARTH_RADIUS_M * 0.0002f64.to_radians()).abs() < 1e-6);
    }

    #[test]
    fn standstill_samples_are_dropped() {
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(0.01, 0.0),
            Point2::new(0.04, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(2.0, 0.0),
            Point2::new(3.0, 0.0),
        ];
        assert_eq!(moving(&pts, None), vec![0, 3, 4, 5]);
        let v = [5.0, 5.0, 5.0, 0.0, 5.0, 5.0];
        assert_eq!(moving(&pts, Some(&v)), vec![0, 4, 5]);
    }

    #[test]
    fn three_laps_of_a_circle_split_into_three_of_its_length() {
        let fixes = circle(42.0, -84.0, 40.0, 200, 3);
        let split = split_laps(&project(&fixes), GATE_HALF_WIDTH_M);
        // The third lap does not come back through the gate (its last point is one step short).
        assert_eq!(split.laps.len(), 2, "{:?}", split.laps);
        let chord = 2.0 * 40.0 * (std::f64::consts::PI / 200.0).sin();
        for lap in &split.laps {
            assert_eq!(lap.end - lap.start, 200);
            assert!(
                (lap.length_m - 200.0 * chord).abs() < 1e-3,
                "{}",
                lap.length_m
            );
        }
        assert_eq!(split.complete(), vec![0, 1]);
    }

    /// `laps` laps of a 30 m circle from (0, 0) heading east, 100 points a lap, with
    /// jitter back and forth across the line at each return, and a last point past it.
    fn jittery_laps(laps: usize) -> Vec<Point2<f64>> {
        let mut pts = Vec::new();
        for lap in 0..laps {
            if lap > 0 {
                for x in [-0.3, 0.2, -0.2, 0.1] {
                    pts.push(Point2::new(x, 0.0));
                }
            }
            for i in 0..100 {
                let t = std::f64::consts::TAU * i as f64 / 100.0;
                pts.push(Point2::new(30.0 * t.sin(), 30.0 * (1.0 - t.cos())));
            }
        }
        pts.push(Point2::new(0.3, 0.0));
        pts
    }

    #[test]
    fn jitter_at_the_line_counts_once() {
        let split = split_laps(&jittery_laps(3), GATE_HALF_WIDTH_M);
        assert_eq!(split.gate.map(|g| g.index), Some(0));
        assert_eq!(split.laps.len(), 3, "{:?}", split.laps);
        for lap in &split.laps {
            assert!((lap.length_m / (std::f64::consts::TAU * 30.0) - 1.0).abs() < 0.02);
        }
    }

    #[test]
    fn an_out_lap_from_the_paddock_is_dropped() {
        // 60 m north from the paddock, south of the circuit, joining it at its start.
        let mut pts: Vec<Point2<f64>> = (0..60)
            .map(|i| Point2::new(0.0, -60.0 + i as f64))
            .collect();
        pts.extend(jittery_laps(3));
        let split = split_laps(&pts, GATE_HALF_WIDTH_M);
        assert!(
            (split.gate_distance_m - 60.0).abs() < 1e-9,
            "{}",
            split.gate_distance_m
        );
        assert_eq!(split.laps.len(), 3, "{:?}", split.laps);
        for lap in &split.laps {
            assert!((lap.length_m / (std::f64::consts::TAU * 30.0) - 1.0).abs() < 0.02);
        }
    }

    #[test]
    fn a_path_that_never_comes_back_has_no_laps() {
        let pts: Vec<_> = (0..100).map(|i| Point2::new(i as f64, 0.0)).collect();
        assert!(split_laps(&pts, GATE_HALF_WIDTH_M).laps.is_empty());
    }

    #[test]
    fn a_glitch_is_cut_off() {
        let mut pts = vec![Point2::new(-500.0, 400.0)];
        pts.extend((0..50).map(|i| Point2::new(i as f64, 0.0)));
        assert_eq!(longest_clean_run(&pts, None), 1..51);
        let t: Vec<f64> = (0..51).map(|i| i as f64 * 0.1).collect();
        assert_eq!(longest_clean_run(&pts, Some(&t)), 1..51);
    }

    /// Three laps of an anticlockwise circle of R 20 m at 10 m/s, 10 Hz, positions with
    /// 1 m of noise, and a yaw-rate channel of `scale` × v/R.
    fn circle_channel(scale: f64, unit_given: bool) -> (Vec<Vec<Point2<f64>>>, CurvatureChannel) {
        let (r, v, hz) = (20.0, 10.0, 10.0);
        let per_lap = (std::f64::consts::TAU * r / v * hz).round() as usize;
        let mut state = 99u64;
        let mut noise = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 3.4
        };
        let (mut laps, mut value, mut speed, mut time) = (vec![], vec![], vec![], vec![]);
        for lap in 0..3 {
            let (mut p, mut val, mut sp, mut t) = (vec![], vec![], vec![], vec![]);
            // Each pass runs to the next lap's first fix, a little past the gate.
            for i in 0..=per_lap {
                let tt = (lap * per_lap + i) as f64 / hz + 0.03 * lap as f64;
                let a = v * tt / r;
                p.push(Point2::new(
                    r * a.sin() + noise(),
                    r * (1.0 - a.cos()) + noise(),
                ));
                val.push(scale * v / r);
                sp.push(v);
                t.push(tt);
            }
            laps.push(p);
            value.push(val);
            speed.push(sp);
            time.push(t);
        }
        let channel = CurvatureChannel {
            kind: ChannelKind::YawRate,
            from: "yaw rate `r` over speed `v`".into(),
            unit_given,
            alternative: (!unit_given).then_some((180.0 / std::f64::consts::PI, "rad/s")),
            value,
            speed_mps: speed,
            time_s: time,
            lap_number: vec![1, 2, 3],
        };
        (laps, channel)
    }

    #[test]
    fn a_yaw_rate_channel_gives_the_circle_whatever_its_sign_and_unnamed_unit() {
        let r = 20.0;
        let check = |p: &ChannelProfile| {
            assert!(
                (p.length_m / (std::f64::consts::TAU * r) - 1.0).abs() < 0.01,
                "{}",
                p.length_m
            );
            for &k in &p.curvature_1pm {
                assert!((k * r - 1.0).abs() < 0.02, "{k}");
            }
        };
        let (laps, ch) = circle_channel(1.0, true);
        let p = channel_profile(&laps, &ch, true).unwrap();
        check(&p);
        assert_eq!(p.passes, 3);
        // Positive to the right: flipped, with a note.
        let (laps, ch) = circle_channel(-1.0, true);
        let p = channel_profile(&laps, &ch, true).unwrap();
        check(&p);
        assert!(
            p.notes.iter().any(|n| n.contains("its sign is flipped")),
            "{:?}",
            p.notes
        );
        // Logged in rad/s without a unit (read as deg/s): the GPS path picks rad/s.
        let (laps, ch) = circle_channel(std::f64::consts::PI / 180.0, false);
        let p = channel_profile(&laps, &ch, true).unwrap();
        check(&p);
        assert!(
            p.notes.iter().any(|n| n.contains("unit taken as rad/s")),
            "{:?}",
            p.notes
        );
        // A unit given and wrong: not used.
        let (laps, ch) = circle_channel(std::f64::consts::PI / 180.0, true);
        let err = channel_profile(&laps, &ch, true).unwrap_err();
        assert!(err.contains("check its unit"), "{err}");
        // A dead channel (all zero) is not used.
        let (laps, ch) = circle_channel(0.0, true);
        let err = channel_profile(&laps, &ch, true).unwrap_err();
        assert!(err.contains("no turning"), "{err}");
        // A speed in the wrong unit (km/h read as m/s): the distance disagrees with the path.
        let (laps, mut ch) = circle_channel(1.0, true);
        for v in ch.speed_mps.iter_mut().flatten() {
            *v *= 3.6;
        }
        let err = channel_profile(&laps, &ch, true).unwrap_err();
        assert!(err.contains("check the speed's unit"), "{err}");
    }
}
