//! Track stage: the centre line estimated from noisy points (issue 13; MODEL.md §2, the
//! smoothing step of thesis §2.6.2). Pure.
//!
//! 1. **Noise.** The position noise σ is the importer's (a course map's scale, a log's
//!    accuracy column) or, without one, estimated from the points themselves: the third
//!    difference of consecutive samples, p[i+2] − 3 p[i+1] + 3 p[i] − p[i−1], is pure
//!    noise (variance 20 σ² per axis) wherever the line's jerk is small, which is most
//!    of a lap (its component across the line: along it, arcs and speed changes show);
//!    its median over the log is robust to the corners' entries where it is not.
//! 2. **One line through every measurement.** Each lap of a log (or the one line of
//!    another source) is projected onto a reference line, giving every point a distance
//!    s along it and an offset e across it; the laps are aligned by distance.
//! 3. **A fit that does not shrink corners.** The line is moved by a normal offset w(s)
//!    that minimises Σ (e − w)²/σ² + λ ∫ κ'(s)² ds, where κ is the moved line's
//!    curvature (κ + w'' + κ² w to first order). The penalty is on the change of
//!    curvature, so an arc of any radius costs nothing and is kept; a Gaussian on x, y
//!    (or a penalty on x'', y'') pulls a corner of radius R out to about R + σ²/2R. The
//!    penalty is reweighted each round so that a curvature step well above the typical
//!    one (a corner's entry) costs less (towards a total-variation penalty: straights
//!    and arcs). Five rounds re-take the reference from the last fit; the first
//!    reference is the first pass smoothed in sample order, then along its length. A circuit is fitted as
//!    periodic (the data wrap around), so its ends are matched, never joined by a false
//!    hairpin.
//! 4. **The penalty from the noise.** With ρ points per metre (all laps; one lap's where
//!    the noise is of the place, [`PLACE_NOISE_MAX_M`]: a logger's rounding is the same on
//!    every lap), the fit's bandwidth is h = C (σ²/ρ)^(1/5) (the bandwidth that balances
//!    the curvature's noise, ∝ σ/√(ρ h⁵), against its bias), λ = (ρ/σ²) h⁶ with all laps'
//!    ρ (the points the fit weighs), so more noise or fewer samples
//!    smooth more; never narrower than 1.5 sample spacings (0.5 m at least) — but half a
//!    spacing where the points are far apart for their noise ([`followed_spacing_m`]: a
//!    clean log at 5–10 Hz), which the fit then follows; a GPS jump it would follow too is
//!    found by the importer from the logged speed ([`implausible`]) and fitted without
//!    its points ([`Unreliable`]). The same fit at h√2 shows what the geometry's
//!    uncertainty can do to the lap.
//! 5. **Straights and arcs.** Any fit spreads a step of curvature over about its
//!    bandwidth, and a spread corner is faster than a sharp one; [`straights_and_arcs`]
//!    cuts the built line's curvature into runs of one curvature and puts each step back
//!    where it keeps the turning (also for lines used as they are, whose spline spreads
//!    steps over a spacing of their points, and for course maps). A run must pay for
//!    itself against the curvature noise the fit leaves (σ²/(ρh⁵): a constant at the
//!    bandwidth law's h, lower where h is held at its floor; four times that where the
//!    noise is over a logger's rounding, `GPS_NOISE_RUN_COST`), so a short gentle bend beside
//!    straights is kept on a clean log and noise is not cut into runs on a noisier one.
//!    A bend that is still averaged into a straight shows in position: the runs' line
//!    then leaves the fit by far more than the fit's own uncertainty across it
//!    ([`Estimate::wander_tolerance_m`]), and that run is cut again at a lower price.
//!    Fits up to σ = 0.5 m are cut so ([`SHARPEN_MAX_NOISE_M`]); noisier ones are used as
//!    fitted.
//!
//! Every step is O(n) in the points, plus O(K) in the grid nodes.

use super::resample::{length_m, resample_spline};
use nalgebra::{Point2, Vector2};

/// Bandwidth constant C in h = C (σ²/ρ)^(1/5) (from the generated logs of
/// `tests/integration/geometry.rs`).
pub const BANDWIDTH_CONSTANT: f64 = 3.0;

/// Narrowest bandwidth in sample spacings (of all passes together).
pub const SPACING_FLOOR: f64 = 1.5;

/// The same where the noise is over a logger's rounding ([`PLACE_NOISE_MAX_M`]): one
/// spacing. The floor's reason, a fit narrower than the spacing follows each sample's
/// rounding, is rounding's; GPS noise is drawn afresh at each sample and the bandwidth
/// law calms it. Measured on the sweep's open courses (one pass, where the floor holds;
/// 24 seeds, seeds 0–11 / 12–23; 1.0 was tried, then 0.75, no better): within the target
/// at σ 0.3 m 23 → 26 / 27 → 27 of 48, at σ 1 m 11 → 16 / 9 → 14 (medians 4.28 → 2.82 %,
/// 4.29 → 3.42 %), at σ 2 m 16 → 17 / 19 → 19; circuits (three passes, above the floor)
/// and rounded logs unchanged; the error bar covering 936 of 960 either way. (At every
/// noise, one spacing also put the open courses rounded to 1e-6° at 45 → 38 of 48 within
/// 0.5 % on seeds 12–23: there the floor stays.)
pub const GPS_SPACING_FLOOR: f64 = 1.0;

/// Narrowest bandwidth in sample spacings where the samples are far apart for their noise
/// (at least [`followed_spacing_m`]): the fit follows them. (On the GPS sweep's
/// noise-free logs, 12 seeds: 0.3–0.7 spacings alike, 1.0 loses 5 Hz open courses.)
pub const FOLLOWED_SPACING_FLOOR: f64 = 0.5;

/// Most position noise taken to be of the place rather than of the lap, m: a logger's
/// rounding (to 1e-7° or 1e-6°: 3 or 32 mm) is a function of the position, the same on
/// every lap; RTK's error drifts slowly. (The regime of [`SHARPEN_MAX_NOISE_M`].)
pub const PLACE_NOISE_MAX_M: f64 = 0.15;

/// Whether noise of `noise_m` is of the place ([`PLACE_NOISE_MAX_M`]): a logger's
/// rounding, the same on every lap, not GPS noise drawn afresh at each sample.
pub fn of_the_place(noise_m: f64) -> bool {
    noise_m <= PLACE_NOISE_MAX_M
}

/// Narrowest bandwidth, m: below it the fit follows the points. (1 m before the
/// straights-and-arcs stage: 0.5 m takes noise-free circuits' median lap error from 0.57 %
/// to 0.45 % and leaves noisy logs as they were.)
pub const MIN_BANDWIDTH_M: f64 = 0.5;

/// Most position noise whose fit [`straights_and_arcs`] sharpens, m: a logger's rounding,
/// RTK, a surveyed line, and GPS of σ 0.3 m (on the sweep's σ 0.3 m logs the fit's
/// curvature noise, taken as corners, made open courses 5 % slow in median, 1.5 % cut;
/// at σ 1 and 2 m cutting made circuits faster than the truth, median 3.1 → 3.7 and
/// 3.1 → 4.4 %, so those are left as fitted). Nothing was measured between: 0.5 m is a
/// boundary between the two, not a finding.
pub const SHARPEN_MAX_NOISE_M: f64 = 0.5;

/// Narrowest blur assumed of a line used as it is (the spline through its points), m.
pub const MIN_BLUR_M: f64 = 1.0;

/// Widest bandwidth, m.
pub const MAX_BANDWIDTH_M: f64 = 25.0;

/// Least noise assumed, m (a surveyed line still has its rounding).
pub const MIN_NOISE_M: f64 = 1e-3;

/// Grid spacing of the fit, m (at most).
const GRID_M: f64 = 0.5;

/// Whether the penalty preserves curvature steps (see [`solve`]).
const EDGES: bool = true;

/// A curvature step this many times the median step is an edge.
const EDGE_FACTOR: f64 = 2.0;

/// The wide end of the plausible bandwidth: h × this.
pub const RANGE_FACTOR: f64 = std::f64::consts::SQRT_2;

/// An open line's curvature is penalised within this many bandwidths of its ends.
const END_BANDWIDTHS: f64 = 2.0;

/// The first reference of an open line runs straight over this many noise σ at each end.
const END_STRAIGHT_NOISES: f64 = 2.0;

/// Rounds of re-referencing.
const ROUNDS: usize = 5;

/// Most points fitted: a longer log is thinned evenly (every k-th sample of every lap).
pub(crate) const MAX_SAMPLES: usize = 100_000;

/// Where the noise figure came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseFrom {
    /// The importer knew it (a course map's scale, a log's accuracy column).
    Source,
    /// Estimated from the points (third differences).
    Points,
}

/// What the estimator chose and found.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// The fitted line, evenly spaced (a circuit does not repeat its first point), m.
    pub points_m: Vec<Point2<f64>>,
    /// The same fit at √2 times the bandwidth (the wide end of its plausible range).
    pub wider_m: Vec<Point2<f64>>,
    /// Position noise (standard deviation per axis) used, m.
    pub noise_m: f64,
    /// Where that figure came from.
    pub noise_from: NoiseFrom,
    /// Bandwidth of the fit, m.
    pub bandwidth_m: f64,
    /// How many passes of the line (laps) were fitted together.
    pub passes: usize,
    /// Points used.
    pub samples: usize,
    /// Points per metre of line, all passes together.
    pub points_per_m: f64,
    /// Whether the points were far apart for their noise and followed (bandwidth floor
    /// [`FOLLOWED_SPACING_FLOOR`] spacings, not [`SPACING_FLOOR`]).
    pub followed: bool,
}

impl Estimate {
    /// The curvature noise a fit of bandwidth `bandwidth_m` leaves, 1/m: σ / √(ρ h⁵) for
    /// σ the noise and ρ the points per metre (its scale, not a calibrated figure). At the
    /// chosen bandwidth, h = C (σ²/ρ)^(1/5), this is C^−2.5 (0.064 /m) whatever the log; it
    /// is smaller only where h is held at its floor (a clean log, whose points resolve more
    /// than the bandwidth law asks), and 2^1.25 times smaller for the wider twin.
    pub fn curvature_noise_1pm(&self, bandwidth_m: f64) -> f64 {
        self.noise_m / (self.points_per_m * bandwidth_m.powi(5)).sqrt()
    }

    /// The least cost of one more run when [`straights_and_arcs`] cuts a fit of bandwidth
    /// `bandwidth_m` (this one's, or its wider twin's): 4.1e-3 /m² at an unheld bandwidth
    /// (four times that where the noise is over a logger's rounding, 0.15 m), down to
    /// [`LEAST_RUN_FLOOR_1PM2`] on a clean log.
    pub fn run_floor_1pm2(&self, bandwidth_m: f64) -> f64 {
        let cost = if !of_the_place(self.noise_m) {
            GPS_NOISE_RUN_COST
        } else {
            FIT_NOISE_RUN_COST
        };
        (cost * self.curvature_noise_1pm(bandwidth_m).powi(2)).max(LEAST_RUN_FLOOR_1PM2)
    }

    /// How far across the line a fit of bandwidth `bandwidth_m` is sure of, m:
    /// [`WANDER_NOISES`] times its position noise, σ / √(ρ h) (the noise averaged over the
    /// points within a bandwidth), [`MIN_WANDER_M`] at least. [`straights_and_arcs`] cuts
    /// again a run that leaves the fit by more. None for noise of the place (at most
    /// [`PLACE_NOISE_MAX_M`]: a logger's rounding), whose run price is already at its
    /// floor: there the check moved the sweep's 1e-6° circuits both ways (12 seeds: three
    /// 0.5–1.1 % further off, one 0.9 % nearer).
    pub fn wander_tolerance_m(&self, bandwidth_m: f64) -> Option<f64> {
        (!of_the_place(self.noise_m)).then(|| {
            (WANDER_NOISES * self.noise_m / (self.points_per_m * bandwidth_m).sqrt())
                .max(MIN_WANDER_M)
        })
    }

    /// One line for the user: what was chosen and why.
    pub fn note(&self) -> String {
        format!(
            "smoothing auto: position noise {:.2} m ({}), {} pass{} of the line ({} points{}), fitted with a {:.1} m bandwidth (corners kept: the fit penalises change of curvature)",
            self.noise_m,
            match self.noise_from {
                NoiseFrom::Source => "from the source",
                NoiseFrom::Points => "estimated from the points",
            },
            self.passes,
            if self.passes == 1 { "" } else { "es" },
            self.samples,
            if self.followed {
                ", far apart for their noise: followed"
            } else {
                ""
            },
            self.bandwidth_m
        )
    }
}

/// Position noise (per axis) of lines of consecutive samples, m: from the third
/// difference across the line (its component normal to the chord of the four samples),
/// whose variance is 20 σ² for white noise and whose signal is small — on an arc or a
/// straight the third difference lies along the line, and so does a change of speed.
/// The median of its square over 20 · 0.455 (a χ² with one degree of freedom has median
/// 0.455) is robust to the corners' entries where it is not. `None` with fewer than 8
/// differences.
pub fn noise_from_points(lines: &[&[Point2<f64>]]) -> Option<f64> {
    const CHI2_1_MEDIAN: f64 = 0.454_936;
    let mut d3: Vec<f64> = Vec::new();
    for line in lines {
        for w in line.windows(4) {
            let d = w[3].coords - 3.0 * w[2].coords + 3.0 * w[1].coords - w[0].coords;
            let chord = w[3] - w[0];
            let n = chord.norm();
            if n > 0.0 {
                let normal = Vector2::new(-chord.y, chord.x) / n;
                d3.push(d.dot(&normal).powi(2));
            }
        }
    }
    if d3.len() < 8 {
        return None;
    }
    Some((middle(&mut d3) / (20.0 * CHI2_1_MEDIAN)).sqrt())
}

/// The spacing of consecutive samples, m, from chords ten samples long: a noisy
/// polyline is far longer than the line (its steps zigzag), a chord is not.
pub fn sample_spacing_m(points: &[Point2<f64>], closed: bool) -> f64 {
    let mut c: Vec<f64> = points
        .windows(11)
        .map(|w| (w[10] - w[0]).norm() / 10.0)
        .collect();
    if c.is_empty() {
        length_m(points, closed) / points.len().max(1) as f64
    } else {
        middle(&mut c)
    }
}

/// The median of `v` (the upper one of an even count), reordering it; `v` not empty.
fn middle(v: &mut [f64]) -> f64 {
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The line smoothed enough that noise of `noise_m` no longer steps it back and forth
/// (a Gaussian of 2σ along it, by sample order): for finding laps in a noisy log, whose
/// polyline is otherwise far longer than the line. Indices are kept.
pub fn calmed(points: &[Point2<f64>], noise_m: f64) -> Vec<Point2<f64>> {
    let spacing_m = sample_spacing_m(points, false);
    if !(spacing_m > 0.0 && spacing_m.is_finite()) {
        return points.to_vec();
    }
    by_index(points, false, 2.0 * noise_m / spacing_m)
}

/// A Gaussian over the samples by their index (σ in samples), wrapped on a circuit and
/// reflected about the ends of an open line.
fn by_index(points: &[Point2<f64>], closed: bool, sigma: f64) -> Vec<Point2<f64>> {
    let n = points.len() as isize;
    if sigma < 0.3 || n < 3 {
        return points.to_vec();
    }
    let reach = (4.0 * sigma).ceil() as isize;
    let w: Vec<f64> = (-reach..=reach)
        .map(|k| (-(k as f64).powi(2) / (2.0 * sigma * sigma)).exp())
        .collect();
    let at = |i: isize| -> Vector2<f64> {
        if closed {
            points[i.rem_euclid(n) as usize].coords
        } else if i < 0 {
            2.0 * points[0].coords - points[(-i).min(n - 1) as usize].coords
        } else if i >= n {
            2.0 * points[(n - 1) as usize].coords - points[(2 * (n - 1) - i).max(0) as usize].coords
        } else {
            points[i as usize].coords
        }
    };
    (0..n)
        .map(|i| {
            let (mut sum, mut wsum) = (Vector2::zeros(), 0.0);
            for (j, wj) in w.iter().enumerate() {
                sum += at(i + j as isize - reach) * *wj;
                wsum += wj;
            }
            Point2::from(sum / wsum)
        })
        .collect()
}

/// The reference line: nodes, unit tangents and normals (left), curvature.
struct Reference {
    p: Vec<Point2<f64>>,
    t: Vec<Vector2<f64>>,
    kappa: Vec<f64>,
    step_m: f64,
    closed: bool,
}

impl Reference {
    fn new(points: &[Point2<f64>], closed: bool) -> Reference {
        let total = length_m(points, closed);
        let k = ((total / GRID_M).ceil() as usize).max(8);
        let p = resample_spline(points, closed, total / k as f64);
        let n = p.len();
        let step_m = length_m(&p, closed) / if closed { n } else { n - 1 } as f64;
        let at = |i: isize| -> Point2<f64> {
            if closed {
                p[i.rem_euclid(n as isize) as usize]
            } else {
                p[i.clamp(0, n as isize - 1) as usize]
            }
        };
        let mut t = Vec::with_capacity(n);
        let mut kappa = Vec::with_capacity(n);
        for i in 0..n as isize {
            let (a, b, c) = (at(i - 1), at(i), at(i + 1));
            let d = c - a;
            t.push(if d.norm() > 0.0 {
                d / d.norm()
            } else {
                Vector2::x()
            });
            kappa.push(if (!closed && (i == 0 || i == n as isize - 1)) || a == c {
                0.0
            } else {
                super::curvature(a, b, c)
            });
        }
        if !closed && n > 2 {
            kappa[0] = kappa[1];
            kappa[n - 1] = kappa[n - 2];
        }
        Reference {
            p,
            t,
            kappa,
            step_m,
            closed,
        }
    }

    fn len(&self) -> usize {
        self.p.len()
    }

    fn normal(&self, i: usize) -> Vector2<f64> {
        Vector2::new(-self.t[i].y, self.t[i].x)
    }

    fn length_m(&self) -> f64 {
        self.step_m
            * if self.closed {
                self.len()
            } else {
                self.len() - 1
            } as f64
    }

    fn wrap(&self, i: isize) -> usize {
        let n = self.len() as isize;
        if self.closed {
            i.rem_euclid(n) as usize
        } else {
            i.clamp(0, n - 1) as usize
        }
    }

    /// Each point of `line` as (s, offset, weight), by following the line along the
    /// reference from the node nearest its first point; `weights` scales each point's
    /// (1 without). Points beyond an open line's ends are left out.
    fn project(
        &self,
        line: &[Point2<f64>],
        weights: Option<&[f64]>,
        out: &mut Vec<(f64, f64, f64)>,
    ) {
        self.each(line, |i, s, e| {
            out.push((s, e, weights.map_or(1.0, |w| w[i])))
        });
    }

    /// Call `f` with the index, distance along and offset across of each point of `line`
    /// (see [`Reference::project`]).
    fn each(&self, line: &[Point2<f64>], mut f: impl FnMut(usize, f64, f64)) {
        let Some(first) = line.first() else { return };
        let d2 = |i: usize, q: &Point2<f64>| (self.p[i] - q).norm_squared();
        let mut c = (0..self.len())
            .min_by(|&a, &b| d2(a, first).total_cmp(&d2(b, first)))
            .unwrap_or(0);
        for (i, q) in line.iter().enumerate() {
            // Hill-climb along the reference, a few nodes' patience for flat stretches.
            loop {
                let mut best = c;
                for k in [-3isize, -2, -1, 1, 2, 3, 6, 10] {
                    let j = self.wrap(c as isize + k);
                    if d2(j, q) < d2(best, q) {
                        best = j;
                    }
                }
                if best == c {
                    break;
                }
                c = best;
            }
            let r = q - self.p[c];
            let along = r.dot(&self.t[c]);
            let s = c as f64 * self.step_m + along;
            if !self.closed && (s < 0.0 || s > self.length_m()) {
                continue;
            }
            let s = if self.closed {
                s.rem_euclid(self.length_m())
            } else {
                s
            };
            f(i, s, r.dot(&self.normal(c)));
        }
    }
}

/// Fit the normal offset on the reference's nodes; the moved nodes.
fn solve(
    reference: &Reference,
    data: &[(f64, f64, f64)],
    weight: f64,
    lambda: f64,
    pad_m: f64,
    edges: bool,
    bandwidth_m: f64,
) -> Vec<Point2<f64>> {
    let end_lambda = lambda / (bandwidth_m * bandwidth_m);
    let n = reference.len();
    let d = reference.step_m;
    let l = reference.length_m();
    // A circuit is solved on a grid padded by `pad` nodes at both ends, its data wrapped
    // into them, and the middle kept: the join is interior, so the fit is periodic.
    let pad = if reference.closed {
        ((pad_m / d).ceil() as usize).min(n)
    } else {
        0
    };
    let m = n + 2 * pad;
    let node = |u: usize| reference.wrap(u as isize - pad as isize);
    const B: usize = 3;
    // Banded lower storage: a[u][k] = A[u][u - k].
    let mut a = vec![[0.0f64; B + 1]; m];
    let mut b = vec![0.0f64; m];
    let add = |a: &mut Vec<[f64; B + 1]>, i: usize, j: usize, v: f64| {
        let (hi, lo) = if i >= j { (i, j) } else { (j, i) };
        a[hi][hi - lo] += v;
    };
    let place = |s: f64, e: f64, scale: f64, a: &mut Vec<[f64; B + 1]>, b: &mut Vec<f64>| {
        let weight = weight * scale;
        let x = s / d + pad as f64;
        if x < 0.0 || x > (m - 1) as f64 {
            return;
        }
        let u = (x.floor() as usize).min(m - 2);
        let t = x - u as f64;
        let (c0, c1) = (1.0 - t, t);
        add(a, u, u, weight * c0 * c0);
        add(a, u + 1, u + 1, weight * c1 * c1);
        add(a, u + 1, u, weight * c0 * c1);
        b[u] += weight * c0 * e;
        b[u + 1] += weight * c1 * e;
    };
    for &(s, e, scale) in data {
        place(s, e, scale, &mut a, &mut b);
        if reference.closed {
            place(s - l, e, scale, &mut a, &mut b);
            place(s + l, e, scale, &mut a, &mut b);
        }
    }
    let inv_d2 = 1.0 / (d * d);
    // Edge-preserving weights (iteratively reweighted: a total-variation penalty on κ in
    // the limit): a step of curvature the last round found, far above the typical step,
    // is penalised less, so an arc keeps its full curvature up to its ends.
    let steps: Vec<f64> = (0..n)
        .map(|i| (reference.kappa[reference.wrap(i as isize + 1)] - reference.kappa[i]).abs())
        .collect();
    let eps = (EDGE_FACTOR * middle(&mut steps.clone())).max(1e-6);
    for u in 1..m.saturating_sub(2) {
        let (k0, k1) = (reference.kappa[node(u)], reference.kappa[node(u + 1)]);
        let step = steps[node(u)];
        let pen = lambda / d
            * if edges {
                eps / (step * step + eps * eps).sqrt()
            } else {
                1.0
            };
        let row = [
            (u - 1, -inv_d2),
            (u, 3.0 * inv_d2 - k0 * k0),
            (u + 1, -3.0 * inv_d2 + k1 * k1),
            (u + 2, inv_d2),
        ];
        let c = k1 - k0;
        for &(i, ri) in &row {
            b[i] -= pen * c * ri;
            for &(j, rj) in &row {
                if j <= i {
                    add(&mut a, i, j, pen * ri * rj);
                }
            }
        }
    }
    // An open line's ends have data on one side only, and a fit penalising only the
    // change of curvature lets them follow the noise into a hook (an arc of any
    // curvature costs nothing there). Within END_BANDWIDTHS bandwidths of an end the
    // curvature itself is penalised too (λ/h² ∫ κ² ds, fading to nothing): the ends
    // run out straight unless the points bend them (a standstill start, a finish line).
    if !reference.closed && end_lambda > 0.0 {
        let reach_m = END_BANDWIDTHS * bandwidth_m;
        for u in 1..m.saturating_sub(1) {
            let from_end_m = (u as f64 * d).min((m - 1 - u) as f64 * d);
            if from_end_m >= reach_m {
                continue;
            }
            let fade = (1.0 - from_end_m / reach_m).powi(2);
            let k0 = reference.kappa[node(u)];
            let pen = end_lambda * d * fade;
            let row = [
                (u - 1, inv_d2),
                (u, -2.0 * inv_d2 + k0 * k0),
                (u + 1, inv_d2),
            ];
            for &(i, ri) in &row {
                b[i] -= pen * k0 * ri;
                for &(j, rj) in &row {
                    if j <= i {
                        add(&mut a, i, j, pen * ri * rj);
                    }
                }
            }
        }
    }
    // A whisper of ridge keeps a stretch with no data and no curvature change solvable.
    let ridge = 1e-12 * a.iter().map(|r| r[0]).fold(0.0, f64::max).max(1e-300);
    for r in a.iter_mut() {
        r[0] += ridge;
    }
    let w = band_cholesky_solve(&mut a, b);
    // The offset is a linearisation: no more than a third of the reference's radius in
    // one round (the next round goes on from there), so a round never folds the line.
    (0..n)
        .map(|i| {
            let limit = 1.0 / (3.0 * reference.kappa[i].abs()).max(1e-9);
            reference.p[i] + reference.normal(i) * w[i + pad].clamp(-limit, limit)
        })
        .collect()
}

/// Solve A x = b for a symmetric positive definite band matrix given by its lower band
/// (`a[i][k]` = A[i][i − k]), in place, O(n B²).
pub(crate) fn band_cholesky_solve<const W: usize>(a: &mut [[f64; W]], mut b: Vec<f64>) -> Vec<f64> {
    let n = a.len();
    let bw = W - 1;
    for i in 0..n {
        for k in (1..=bw.min(i)).rev() {
            // L[i][i-k] = (A[i][i-k] - Σ_{j<i-k} L[i][j] L[i-k][j]) / L[i-k][i-k]
            let col = i - k;
            let mut sum = a[i][k];
            for j in 1..=(bw - k).min(col) {
                // L[i][col - j] * L[col][col - j]
                sum -= a[i][k + j] * a[col][j];
            }
            a[i][k] = sum / a[col][0];
        }
        let diag = a[i][0] - a[i][1..=bw.min(i)].iter().map(|v| v * v).sum::<f64>();
        a[i][0] = diag.max(1e-300).sqrt();
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 1..=bw.min(i) {
            s -= a[i][k] * b[i - k];
        }
        b[i] = s / a[i][0];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in 1..=bw.min(n - 1 - i) {
            s -= a[i + k][k] * b[i + k];
        }
        b[i] = s / a[i][0];
    }
    b
}

/// An open line with its first and last `reach_m` replaced by the straight its tangent
/// continues beyond them (points at the same distances from there): where the samples of
/// a start bunch up (a standstill, a slow pull-away), noise larger than their spacing
/// tangles the first reference into a hook no offset across it can undo.
fn straight_ends(points: &[Point2<f64>], reach_m: f64) -> Vec<Point2<f64>> {
    const TANGENT_M: f64 = 2.0;
    let n = points.len();
    if n < 4 || reach_m <= 0.0 || length_m(points, false) < 4.0 * (reach_m + TANGENT_M) {
        return points.to_vec();
    }
    let mut out = points.to_vec();
    for pass in 0..2 {
        let idx = |k: usize| if pass == 0 { k } else { n - 1 - k };
        let mut run = 0.0;
        let mut dist = vec![0.0];
        let mut k = 1;
        while k < n && run < reach_m {
            run += (out[idx(k)] - out[idx(k - 1)]).norm();
            dist.push(run);
            k += 1;
        }
        let anchor = k - 1;
        let mut m = anchor;
        while m + 1 < n && (out[idx(m)] - out[idx(anchor)]).norm() < TANGENT_M {
            m += 1;
        }
        let t = out[idx(m)] - out[idx(anchor)];
        if t.norm() < 1e-9 {
            continue;
        }
        let t = t / t.norm();
        let a = out[idx(anchor)];
        for j in 0..anchor {
            out[idx(j)] = a - t * (dist[anchor] - dist[j]);
        }
    }
    out
}

/// Estimate the centre line from one or more passes of it (`lines[0]` is the one whose
/// start and direction the result keeps), `closed` for a circuit; `noise_m` is the
/// importer's noise figure, if it has one. `None` for fewer than 4 points, and for a line
/// whose points show no measurable noise (2 mm at most), which is used as it is.
pub fn estimate(lines: &[&[Point2<f64>]], closed: bool, noise_m: Option<f64>) -> Option<Estimate> {
    estimate_with(lines, closed, noise_m, SparsePoints::Follow, None)
}

/// Stretches of a line whose points are not to be followed (a GPS jump), as distances
/// along `line_m` (an earlier estimate's line), m.
#[derive(Debug, Clone, Copy)]
pub struct Unreliable<'a> {
    /// The line the distances are along.
    pub line_m: &'a [Point2<f64>],
    /// Where its points are unreliable, (from, to) m.
    pub spans_m: &'a [(f64, f64)],
}

/// The weight of an unreliable point against a reliable one: as if its noise were 100 σ.
const UNRELIABLE_WEIGHT: f64 = 1e-4;

/// What the fit does with points far apart for their noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SparsePoints {
    /// Follows them (bandwidth floor [`FOLLOWED_SPACING_FLOOR`] spacings).
    Follow,
    /// Holds the bandwidth at [`SPACING_FLOOR`] spacings, as for any points (where
    /// following them would turn the car harder than any car can: a GPS jump).
    Hold,
}

/// [`estimate`], choosing what to do with points far apart for their noise.
pub fn estimate_with(
    lines: &[&[Point2<f64>]],
    closed: bool,
    noise_m: Option<f64>,
    sparse: SparsePoints,
    unreliable: Option<Unreliable>,
) -> Option<Estimate> {
    let first = lines.first()?;
    if first.len() < 4 {
        return None;
    }
    let (noise_m, noise_from) = match noise_m.filter(|n| n.is_finite() && *n > 0.0) {
        Some(n) => (n, NoiseFrom::Source),
        None => (noise_from_points(lines)?, NoiseFrom::Points),
    };
    // A line with no measurable noise (a surveyed or drawn centre line) is its own best
    // estimate: any fit would only round its corners.
    if noise_from == NoiseFrom::Points && noise_m <= 2.0 * MIN_NOISE_M {
        return None;
    }
    let noise_m = noise_m.max(MIN_NOISE_M);
    let all: usize = lines.iter().map(|l| l.len()).sum();
    let thin = all.div_ceil(MAX_SAMPLES).max(1);
    let thinned: Vec<Vec<Point2<f64>>>;
    let lines: Vec<&[Point2<f64>]> = if thin > 1 {
        thinned = lines
            .iter()
            .map(|l| l.iter().step_by(thin).copied().collect())
            .collect();
        thinned.iter().map(|l| l.as_slice()).collect()
    } else {
        lines.to_vec()
    };
    let lines = lines.as_slice();
    // Each point's weight: UNRELIABLE_WEIGHT within an unreliable stretch.
    let weights: Vec<Option<Vec<f64>>> = match unreliable {
        Some(u) if !u.spans_m.is_empty() && u.line_m.len() >= 4 => {
            let r = Reference::new(u.line_m, closed);
            let total = r.length_m();
            let inside = |x: f64| u.spans_m.iter().any(|&(a, b)| x >= a && x <= b);
            lines
                .iter()
                .map(|line| {
                    let mut w = vec![1.0; line.len()];
                    r.each(line, |i, s, _| {
                        // (A circuit's span may run below 0 or past its length.)
                        if inside(s) || (closed && (inside(s + total) || inside(s - total))) {
                            w[i] = UNRELIABLE_WEIGHT;
                        }
                    });
                    Some(w)
                })
                .collect()
        }
        _ => vec![None; lines.len()],
    };
    let samples: usize = lines.iter().map(|l| l.len()).sum();
    let spacing_m = sample_spacing_m(first, closed);
    if !(spacing_m.is_finite() && spacing_m > 0.0) {
        return None;
    }
    let rho = samples as f64 / (spacing_m * first.len() as f64);
    // The bandwidth law's ρ counts the points whose noise is independent: all passes'
    // for noise drawn afresh each lap, one pass's for noise of the place — rounding is a
    // function of the position, the same on every lap, and more laps do not calm it (the
    // sweep's circuits rounded to 1e-6°, 12 seeds: 18 of 48 within 0.5 % with all laps'
    // density, 24 with one lap's). (The run cost of straights and arcs keeps all passes'
    // ρ: with one pass's, 15 of 48.)
    let independent = if of_the_place(noise_m) {
        1.0 / spacing_m
    } else {
        rho
    };
    // Never narrower than the samples' own spacing where they are close for their
    // noise: between samples only the penalty decides, and a fit narrower than that
    // follows each sample's rounding. Points far apart for their noise (a clean log at a
    // low rate) are followed: half a spacing, and the fit keeps a corner that a bandwidth
    // of one and a half spacings spread (a clean 5 Hz open course: −3 % at the wider
    // floor). (A line with no measurable noise, written to the millimetre, has no rounding
    // to follow: only the absolute floor.)
    let followed = sparse == SparsePoints::Follow && 1.0 / rho >= followed_spacing_m(noise_m);
    let spacings = if followed {
        FOLLOWED_SPACING_FLOOR
    } else if !of_the_place(noise_m) {
        GPS_SPACING_FLOOR
    } else {
        SPACING_FLOOR
    };
    let floor_m = if noise_m > 2.0 * MIN_NOISE_M {
        (spacings / rho).max(MIN_BANDWIDTH_M)
    } else {
        MIN_BANDWIDTH_M
    };
    let bandwidth_m = (BANDWIDTH_CONSTANT * (noise_m * noise_m / independent).powf(0.2))
        .clamp(floor_m, MAX_BANDWIDTH_M.max(floor_m));
    // The first reference: the first pass smoothed in sample order (noise larger than
    // the spacing makes the samples step back and forth, which a window along the
    // polyline's length would follow) enough that its tangents are good; the rounds
    // take out the corners this shrinks.
    let sigma_ref = (1.5 * bandwidth_m).clamp(1.0, 5.0);
    // Then along its length, for where the samples bunch up (a slow start).
    let start = super::smooth::gaussian(
        &by_index(first, closed, sigma_ref / spacing_m),
        closed,
        sigma_ref,
        GRID_M,
    );
    let start = if closed {
        start
    } else {
        straight_ends(&start, END_STRAIGHT_NOISES * noise_m)
    };
    let mut reference = Reference::new(&start, closed);
    let weight = 1.0 / (noise_m * noise_m);
    let lambda_at = |h: f64| rho * weight * h.powi(6);
    let pad_m = (20.0 * bandwidth_m).max(50.0);
    let mut data = Vec::with_capacity(samples);
    let mut fitted = reference.p.clone();
    for _ in 0..ROUNDS {
        data.clear();
        for (line, w) in lines.iter().zip(&weights) {
            reference.project(line, w.as_deref(), &mut data);
        }
        fitted = solve(
            &reference,
            &data,
            weight,
            lambda_at(bandwidth_m),
            pad_m,
            EDGES,
            bandwidth_m,
        );
        reference = Reference::new(&fitted, closed);
    }
    // The wide end of the plausible range: the last round at √2 times the bandwidth.
    data.clear();
    for (line, w) in lines.iter().zip(&weights) {
        reference.project(line, w.as_deref(), &mut data);
    }
    let wider = solve(
        &reference,
        &data,
        weight,
        lambda_at(RANGE_FACTOR * bandwidth_m),
        pad_m,
        EDGES,
        RANGE_FACTOR * bandwidth_m,
    );
    Some(Estimate {
        points_m: fitted,
        wider_m: wider,
        noise_m,
        noise_from,
        bandwidth_m,
        passes: lines.len(),
        samples,
        points_per_m: rho,
        followed,
    })
}

/// How far the points of `others` lie across `line` (a fit of one pass), m: 1.4826 times
/// their median distance from it, a robust standard deviation. `None` without points.
pub fn scatter_about_m(
    line: &[Point2<f64>],
    closed: bool,
    others: &[&[Point2<f64>]],
) -> Option<f64> {
    if line.len() < 4 {
        return None;
    }
    let r = Reference::new(line, closed);
    let mut across: Vec<f64> = Vec::new();
    for other in others {
        r.each(other, |_, _, e| across.push(e.abs()));
    }
    if across.is_empty() {
        return None;
    }
    Some(1.4826 * middle(&mut across))
}

/// Laps that lie further apart than this many times the noise within each are not
/// measurements of one line (a GPS whose error wanders from lap to lap, a driver who moves
/// the line): the first is fitted alone — unless its own fit folds, as the build would
/// mend it too (a first lap too sparse for its noise is no line to measure them against).
/// (The generated logs' laps: 1.1–3.1 times; the LHR drive day's 14 laps: 57 times, and
/// fitted together they fold.)
pub const PASSES_APART: f64 = 10.0;

/// The least spacing of points with noise `noise_m` that a line through them follows with
/// no more curvature noise than the straights-and-arcs stage leaves uncut (√ of
/// [`LEAST_RUN_FLOOR_1PM2`], 0.022 /m), m: a second difference of points `d` apart has a
/// noise of √6 σ / d². A log rounded to 1e-7° (σ ≈ 3 mm) has it at 0.6 m, one rounded to
/// 1e-6° at 1.9 m, one with σ = 0.3 m at 5.8 m.
pub fn followed_spacing_m(noise_m: f64) -> f64 {
    (6f64.sqrt() * noise_m / LEAST_RUN_FLOOR_1PM2.sqrt()).sqrt()
}

/// The most lateral acceleration a logged line is believed to ask of its car, m/s²: 4 g,
/// about twice what an FSAE car corners at (the sweep's followed logs ask 2.4 g at most,
/// the fit's overshoot included). A line that asks more at the logged speed follows
/// something the car did not do: the Terps lap's GPS jumps 2 m sideways between two fixes
/// in a chicane, which a line through the fixes turns at 6.2 g.
pub const PLAUSIBLE_LATERAL_MPS2: f64 = 4.0 * STANDARD_GRAVITY_MPS2;

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY_MPS2: f64 = 9.806_65;

/// Where a line asks too much of its car: a stretch where the car, at its logged speed,
/// would corner harder than [`PLAUSIBLE_LATERAL_MPS2`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Implausible {
    /// From and to, m along the line (padded each side; on a circuit it may run below 0
    /// or past the length).
    pub span_m: (f64, f64),
    /// Where it asks most, m along the line.
    pub at_m: f64,
    /// The most it asks, m/s².
    pub lateral_mps2: f64,
    /// The logged speed there, m/s.
    pub speed_mps: f64,
}

impl Implausible {
    /// Take in `next`, the stretch that follows and overlaps this one (its span shifted
    /// by `shift_m`: a circuit's length, where it is the first stretch again): one span,
    /// the harder of the two peaks.
    fn absorb(&mut self, next: Implausible, shift_m: f64) {
        self.span_m.1 = next.span_m.1 + shift_m;
        if next.lateral_mps2 > self.lateral_mps2 {
            (self.at_m, self.lateral_mps2, self.speed_mps) =
                (next.at_m, next.lateral_mps2, next.speed_mps);
        }
    }
}

/// Where the samples of a speed log lie along a fitted line: the log's distances of its
/// samples, their speeds, and the stretch of the log's distance the line spans (a
/// circuit's joined log has dropped some of its start and end).
#[derive(Debug, Clone, Copy)]
pub struct LoggedSpeed<'a> {
    /// Distance of each sample along the logged line, m (increasing).
    pub distance_m: &'a [f64],
    /// Speed of each sample, m/s.
    pub speed_mps: &'a [f64],
    /// The log's distance where the fitted line starts, m.
    pub from_m: f64,
    /// The length of log the fitted line spans, m.
    pub length_m: f64,
}

/// The stretches of `points` (evenly spaced, a circuit's not repeating its first) where
/// the car, at the logged speeds, would corner harder than [`PLAUSIBLE_LATERAL_MPS2`]:
/// each from where it asks more than half that to where it asks less again, widened by
/// `pad_m` each side, and stretches that then overlap merged (on a circuit, also across
/// its start: a span may run below 0 or past the length). Curvature from points 1 m apart
/// either side; a point's distance along the line is matched to the log's by share of the
/// length the line spans.
pub fn implausible(
    points: &[Point2<f64>],
    closed: bool,
    log: &LoggedSpeed,
    pad_m: f64,
) -> Vec<Implausible> {
    let n = points.len();
    let (distance_m, speed_mps) = (log.distance_m, log.speed_mps);
    if n < 8
        || distance_m.len() < 2
        || distance_m.len() != speed_mps.len()
        || log.length_m.is_nan()
        || log.length_m <= 0.0
    {
        return Vec::new();
    }
    let total = length_m(points, closed);
    let step = total / if closed { n } else { n - 1 } as f64;
    if step.is_nan() || step <= 0.0 {
        return Vec::new();
    }
    let k = ((1.0 / step).round() as usize).clamp(1, (n - 1) / 2);
    let speed_at = |s: f64| -> f64 {
        let s = if closed { s.rem_euclid(total) } else { s };
        let x = log.from_m + s * log.length_m / total;
        let i = distance_m
            .partition_point(|&d| d <= x)
            .clamp(1, distance_m.len() - 1);
        let (d0, d1) = (distance_m[i - 1], distance_m[i]);
        let f = if d1 > d0 {
            ((x - d0) / (d1 - d0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let v = speed_mps[i - 1] + f * (speed_mps[i] - speed_mps[i - 1]);
        if v.is_finite() {
            v
        } else {
            0.0
        }
    };
    let lateral: Vec<f64> = (0..n)
        .map(|i| {
            let (a, c) = if closed {
                (points[(i + n - k) % n], points[(i + k) % n])
            } else if i >= k && i + k < n {
                (points[i - k], points[i + k])
            } else {
                return 0.0;
            };
            let v = speed_at(i as f64 * step);
            let a = v * v * super::curvature(a, points[i], c).abs();
            if a.is_finite() {
                a
            } else {
                0.0
            }
        })
        .collect();
    let half = 0.5 * PLAUSIBLE_LATERAL_MPS2;
    // A circuit is scanned from a point that asks little, once round, so no stretch is
    // cut in two by its start.
    let first = if closed {
        match (0..n).find(|&i| lateral[i] <= half) {
            Some(i) => i,
            None => {
                let peak = (0..n)
                    .max_by(|&a, &b| lateral[a].total_cmp(&lateral[b]))
                    .unwrap_or(0);
                return if lateral[peak] > PLAUSIBLE_LATERAL_MPS2 {
                    vec![Implausible {
                        span_m: (0.0, total),
                        at_m: peak as f64 * step,
                        lateral_mps2: lateral[peak],
                        speed_mps: speed_at(peak as f64 * step),
                    }]
                } else {
                    Vec::new()
                };
            }
        }
    } else {
        0
    };
    let at = |j: usize| lateral[(first + j) % n];
    let mut out: Vec<Implausible> = Vec::new();
    let mut j = 0;
    while j < n {
        if at(j) <= half {
            j += 1;
            continue;
        }
        let start = j;
        let mut peak = j;
        while j < n && at(j) > half {
            if at(j) > at(peak) {
                peak = j;
            }
            j += 1;
        }
        if at(peak) > PLAUSIBLE_LATERAL_MPS2 {
            let u = |j: usize| (first + j) as f64 * step;
            let found = Implausible {
                span_m: (u(start) - pad_m, u(j) + pad_m),
                at_m: u(peak).rem_euclid(total),
                lateral_mps2: at(peak),
                speed_mps: speed_at(u(peak)),
            };
            // Stretches that overlap once padded are one (a jump bends the line both
            // ways, and each bend is a stretch).
            match out.last_mut() {
                Some(last) if last.span_m.1 >= found.span_m.0 => last.absorb(found, 0.0),
                _ => out.push(found),
            }
        }
    }
    // (Round a circuit, the last may reach the first.)
    if closed && out.len() > 1 && out[out.len() - 1].span_m.1 >= out[0].span_m.0 + total {
        let head = out.remove(0);
        out.last_mut().expect("two or more").absorb(head, total);
    }
    out
}

/// Straights and arcs from a line's elements (issue 13, item 1: "a fit of straights, arcs
/// and clothoids"): a smoothed line spreads every step of curvature (a straight into an
/// arc) over about its smoothing width `blur_m`, and a spread corner is faster than a sharp
/// one (the friction circle is concave in curvature). The elements' curvature is cut into
/// runs of one curvature each (least squares, a cost per run set by the curvature's own
/// ripple and never under `floor_1pm2` times the blur — [`MAP_RUN_FLOOR_1PM2`] for a
/// course map, [`Estimate::run_floor_1pm2`] for a fit, [`LEAST_RUN_FLOOR_1PM2`] for a clean
/// line — runs no shorter than `min_run_m`: the blur, or more); a short run on the ramp
/// between two others is merged into one of them ([`merge_transitions`]); each run takes
/// the mean of its core (its ends, within the blur of a neighbour or a ramp merged into
/// it, left out), and the step
/// between two runs is placed where it keeps the turning of the stretch between their
/// cores. A run's turning and the whole line's are kept (but where a step's place is
/// clamped between its cores: on a 20 km course of 40 000 elements the whole turning
/// moves by 1e-4 rad, 2e-3 rad with `within_m`, whose short runs clamp more), the length
/// is unchanged, and a change of curvature slower than the blur (a clothoid) is kept as a
/// staircase of runs. With `within_m` (a fit's [`Estimate::wander_tolerance_m`], a
/// course map's [`map_wander_tolerance_m`]), a run whose line leaves
/// the given one by more than that across it ([`wandering_runs`]: a bend priced out and
/// averaged into a straight) is cut again at a quarter of the price, then a sixteenth, …,
/// four rounds at most, the new cuts on a blurred ramp merged as the first ones are.
pub fn straights_and_arcs(
    track: &super::Track,
    blur_m: f64,
    min_run_m: f64,
    floor_1pm2: f64,
    within_m: Option<f64>,
) -> super::Track {
    let el = &track.elements;
    let n = el.len();
    let total_m = track.length_m();
    if n < 8 || total_m.is_nan() || total_m <= 0.0 || blur_m.is_nan() || blur_m <= 0.0 {
        return track.clone();
    }
    let mean_len = total_m / n as f64;
    let closed = track.closed;
    // A circuit is cut where it is straightest (the least mean |κ| over 10 m), so the
    // first run does not start inside a corner.
    let rot = if closed {
        let w = ((5.0 / mean_len).ceil() as usize).min(n / 2);
        let mut window: f64 = (0..=2 * w)
            .map(|k| el[(k + n - w) % n].curvature_1pm.abs())
            .sum();
        let (mut best, mut best_sum) = (0, window);
        for i in 1..n {
            window +=
                el[(i + w) % n].curvature_1pm.abs() - el[(i + n - w - 1) % n].curvature_1pm.abs();
            if window < best_sum {
                (best, best_sum) = (i, window);
            }
        }
        best
    } else {
        0
    };
    let at = |k: usize| &el[(k + rot) % n];
    let offset_m = at(0).end_distance_m - at(0).length_m;
    // Prefix sums over the rotated elements: length, turning, ℓκ².
    let mut s = vec![0.0; n + 1];
    let mut t = vec![0.0; n + 1];
    let mut q = vec![0.0; n + 1];
    for k in 0..n {
        let e = at(k);
        s[k + 1] = s[k] + e.length_m;
        t[k + 1] = t[k] + e.length_m * e.curvature_1pm;
        q[k + 1] = q[k] + e.length_m * e.curvature_1pm * e.curvature_1pm;
    }
    let cost = |j: usize, i: usize| {
        let l = s[i] - s[j];
        let tt = t[i] - t[j];
        (q[i] - q[j] - tt * tt / l).max(0.0)
    };
    // The ripple: each curvature against the running median around it.
    let half = ((blur_m.max(1.0) / mean_len).round() as usize).max(1);
    let mut r2: Vec<f64> = (0..n)
        .map(|k| {
            let lo = k.saturating_sub(half);
            let hi = (k + half + 1).min(n);
            let mut w: Vec<f64> = (lo..hi).map(|j| at(j).curvature_1pm).collect();
            let med = middle(&mut w);
            (at(k).curvature_1pm - med).powi(2)
        })
        .collect();
    let ripple_var = middle(&mut r2) / 0.454_936;
    let beta = (RUN_COST * ripple_var).max(floor_1pm2) * blur_m.max(1.0);
    // Optimal partitioning (with PELT's pruning) of the elements lo..hi: the cut indices
    // from lo to hi.
    let partition = |lo: usize, hi: usize, beta: f64| -> Option<Vec<usize>> {
        let len = hi - lo;
        let mut f = vec![f64::INFINITY; len + 1];
        let mut prev = vec![0usize; len + 1];
        f[0] = 0.0;
        let mut candidates: Vec<usize> = vec![0];
        for i in 1..=len {
            let mut best = f64::INFINITY;
            let mut arg = 0;
            for &j in &candidates {
                if s[lo + i] - s[lo + j] + 1e-9 < min_run_m {
                    continue;
                }
                let v = f[j] + cost(lo + j, lo + i) + beta;
                if v < best {
                    (best, arg) = (v, j);
                }
            }
            f[i] = best;
            prev[i] = arg;
            if best.is_finite() {
                candidates.retain(|&j| {
                    s[lo + i] - s[lo + j] + 1e-9 < min_run_m || f[j] + cost(lo + j, lo + i) <= best
                });
                candidates.push(i);
            }
        }
        if !f[len].is_finite() {
            return None;
        }
        let mut cuts = vec![len];
        while let Some(&i) = cuts.last() {
            if i == 0 {
                break;
            }
            cuts.push(prev[i]);
        }
        cuts.reverse();
        Some(cuts.into_iter().map(|c| c + lo).collect())
    };
    let Some(mut cuts) = partition(0, n, beta) else {
        return track.clone();
    };
    // (A run on the ramp is at least `min_run_m` long: on a course map, whose runs are two
    // blurs, a window of two blurs would merge none.)
    let ramp_m = (TRANSITION_BLURS * blur_m).max(TRANSITION_RUNS * min_run_m);
    // Per run, the ramp merged into its start and its end, m.
    let mut pads_m = vec![[0.0; 2]; cuts.len() - 1];
    merge_transitions(&mut cuts, &mut pads_m, &s, &t, ramp_m);
    if cuts.len() < 3 && within_m.is_none() {
        return track.clone();
    }
    // Turning from the (rotated) start to x, exact within elements; x may pass the end on
    // a circuit.
    let theta = |x: f64| -> f64 {
        let (wraps, x) = if closed && x > total_m {
            (t[n], x - total_m)
        } else if closed && x < 0.0 {
            (-t[n], x + total_m)
        } else {
            (0.0, x.clamp(0.0, total_m))
        };
        let k = s.partition_point(|&v| v <= x).clamp(1, n) - 1;
        wraps + t[k] + at(k).curvature_1pm * (x - s[k])
    };
    // Each run's curvature and where it ends (rotated distance; a circuit's last ends past
    // the length), from the cuts.
    let model = |cuts: &[usize], pads_m: &[[f64; 2]]| -> (Vec<f64>, Vec<f64>) {
        let runs: Vec<(f64, f64)> = cuts.windows(2).map(|w| (s[w[0]], s[w[1]])).collect();
        let m = runs.len();
        let excl = |j: usize, at_start: bool| -> f64 {
            if !closed && ((at_start && j == 0) || (!at_start && j == m - 1)) {
                0.0
            } else {
                // (Or the ramp merged into it there: the ramp's mean is the spread step's,
                // and left in the core it bent a course map's 40 m straight to R 440 m.)
                let ramp_m = pads_m[j][usize::from(!at_start)];
                blur_m.max(ramp_m).min(0.25 * (runs[j].1 - runs[j].0))
            }
        };
        let core: Vec<(f64, f64)> = (0..m)
            .map(|j| (runs[j].0 + excl(j, true), runs[j].1 - excl(j, false)))
            .collect();
        let value: Vec<f64> = core
            .iter()
            .map(|&(a, b)| (theta(b) - theta(a)) / (b - a))
            .collect();
        // The step between run j and the next, where it keeps the turning between the cores.
        let step_at = |j: usize| -> f64 {
            let k = (j + 1) % m;
            let z0 = core[j].1;
            let z1 = core[k].0 + if k == 0 { total_m } else { 0.0 };
            let turn = theta(z1) - theta(z0);
            let (cj, ck) = (value[j], value[k]);
            if (cj - ck).abs() < 1e-9 {
                0.5 * (z0 + z1)
            } else {
                (z0 + (turn - ck * (z1 - z0)) / (cj - ck)).clamp(z0, z1)
            }
        };
        // The end of each run (rotated distance; a circuit's last ends past the length).
        let ends: Vec<f64> = (0..m)
            .map(|j| {
                if j + 1 == m && !closed {
                    total_m
                } else {
                    step_at(j)
                }
            })
            .collect();
        (ends, value)
    };
    let (mut ends, mut value) = model(&cuts, &pads_m);
    // Where the runs' line leaves the line it was cut from by more than `within_m` across
    // it (a bend averaged into a straight), that run is cut again at a quarter of the
    // price, then a sixteenth, …, four rounds at most.
    if let Some(tol_m) = within_m {
        let mut price = beta;
        for _ in 0..4 {
            let wide = wandering_runs(&s, &t, &cuts, &ends, &value, closed, total_m, tol_m);
            if !wide.contains(&true) {
                break;
            }
            price *= 0.25;
            let mut next: Vec<usize> = Vec::with_capacity(cuts.len());
            let mut next_pads: Vec<[f64; 2]> = Vec::with_capacity(cuts.len());
            for j in 0..cuts.len() - 1 {
                let sub = if wide[j] {
                    partition(cuts[j], cuts[j + 1], price)
                } else {
                    None
                };
                match sub {
                    Some(sub) => {
                        next.extend_from_slice(&sub[..sub.len() - 1]);
                        let pieces_m: Vec<f64> =
                            sub.windows(2).map(|w| s[w[1]] - s[w[0]]).collect();
                        next_pads.extend(pads_of_pieces(pads_m[j], &pieces_m));
                    }
                    None => {
                        next.push(cuts[j]);
                        next_pads.push(pads_m[j]);
                    }
                }
            }
            next.push(n);
            // (A cut at the lower price on a blurred ramp is a piece of the spread step,
            // as in the first partition; where nothing new is kept, the next round tries
            // a lower price still.)
            merge_transitions(&mut next, &mut next_pads, &s, &t, ramp_m);
            if next != cuts {
                cuts = next;
                pads_m = next_pads;
                (ends, value) = model(&cuts, &pads_m);
            }
        }
    }
    let m = value.len();
    if m < 2 {
        return track.clone();
    }
    // (distance along the original line where a run begins, its curvature)
    let mut starts: Vec<(f64, f64)> = Vec::with_capacity(m);
    for (j, &v) in value.iter().enumerate() {
        let begin = if j == 0 {
            if closed {
                ends[m - 1] - total_m
            } else {
                0.0
            }
        } else {
            ends[j - 1]
        };
        starts.push(((begin + offset_m).rem_euclid(total_m), v));
    }
    if !closed {
        starts[0].0 = 0.0;
    }
    lay_runs(track, starts)
}

/// `track`'s elements cut where a run begins and given its curvature: `starts` holds each
/// run's (distance along the track where it begins, curvature), the first at 0 on an
/// open line; a circuit's last run runs on past its end into the first element. The
/// positions stay the track's own (interpolated where an element is cut), so only the
/// curvature and the lengths of the pieces change.
pub(crate) fn lay_runs(track: &super::Track, mut starts: Vec<(f64, f64)>) -> super::Track {
    let el = &track.elements;
    let n = el.len();
    let closed = track.closed;
    starts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let value_at = |x: f64| -> f64 {
        let k = starts.partition_point(|&(b, _)| b <= x);
        if k == 0 {
            starts[starts.len() - 1].1
        } else {
            starts[k - 1].1
        }
    };
    let clean = |k: f64| {
        if k.abs() < super::STRAIGHT_CURVATURE_1PM {
            0.0
        } else {
            k
        }
    };
    let mut out = Vec::with_capacity(n + starts.len());
    let mut from = track.start;
    const SLIVER_M: f64 = 1e-3;
    for e in el {
        let (s0, s1) = (e.end_distance_m - e.length_m, e.end_distance_m);
        let mut cuts: Vec<f64> = starts
            .iter()
            .map(|&(b, _)| b)
            .filter(|&b| b > s0 + SLIVER_M && b < s1 - SLIVER_M)
            .collect();
        cuts.push(s1);
        let mut a = s0;
        for b in cuts {
            let frac = (b - s0) / e.length_m;
            out.push(super::Element {
                length_m: b - a,
                curvature_1pm: clean(value_at(0.5 * (a + b))),
                end_distance_m: b,
                end: if b == s1 {
                    e.end
                } else {
                    from + (e.end - from) * frac
                },
                road: e.road,
            });
            a = b;
        }
        from = e.end;
    }
    super::Track {
        name: track.name.clone(),
        closed,
        start: track.start,
        elements: out,
    }
}

/// Whether each run's line leaves the line it was cut from by more than
/// `tol_m` across it: the turning's difference integrated along the run (the offset
/// across the line, to first order), less its straight-line trend (a run's ends may sit
/// off as a whole). A bend averaged into a straight sets it off by metres; noise the fit
/// left, by its own few centimetres.
#[allow(clippy::too_many_arguments)]
fn wandering_runs(
    s: &[f64],
    t: &[f64],
    cuts: &[usize],
    ends: &[f64],
    value: &[f64],
    closed: bool,
    total_m: f64,
    tol_m: f64,
) -> Vec<bool> {
    let m = value.len();
    let model_at = |x: f64| -> f64 {
        let r = ends.partition_point(|&e| e <= x);
        if r == m {
            value[0]
        } else if r == 0 && closed && x < ends[m - 1] - total_m {
            value[m - 1]
        } else {
            value[r]
        }
    };
    let mut out = vec![false; cuts.len() - 1];
    for j in 0..cuts.len() - 1 {
        let (lo, hi) = (cuts[j], cuts[j + 1]);
        if hi - lo < 3 {
            continue;
        }
        // (x, offset, weight) at each element's middle.
        let mut pts: Vec<(f64, f64, f64)> = Vec::with_capacity(hi - lo);
        let (mut offset, mut turned, mut last) = (0.0, 0.0, 0.0);
        for k in lo..hi {
            let len = s[k + 1] - s[k];
            let mid = s[k] + 0.5 * len;
            let data = 0.5 * (t[k] + t[k + 1]);
            if k > lo {
                turned += model_at(s[k]) * (mid - last);
            } else {
                turned = data;
            }
            offset += (data - turned) * len;
            last = mid;
            pts.push((mid, offset, len));
        }
        let w: f64 = pts.iter().map(|p| p.2).sum();
        let xm = pts.iter().map(|p| p.0 * p.2).sum::<f64>() / w;
        let ym = pts.iter().map(|p| p.1 * p.2).sum::<f64>() / w;
        let sxx: f64 = pts.iter().map(|p| p.2 * (p.0 - xm).powi(2)).sum();
        let sxy: f64 = pts.iter().map(|p| p.2 * (p.0 - xm) * (p.1 - ym)).sum();
        let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
        let worst = pts
            .iter()
            .map(|p| (p.1 - ym - slope * (p.0 - xm)).abs())
            .fold(0.0, f64::max);
        out[j] = worst > tol_m;
    }
    out
}

/// A run's merged ramps `pads_m` (at its start, at its end, m) handed to the pieces it is
/// cut into, of lengths `pieces_m`: each stays at its end of the run, and a ramp longer
/// than the piece there runs on into the next.
fn pads_of_pieces(pads_m: [f64; 2], pieces_m: &[f64]) -> Vec<[f64; 2]> {
    let mut out = vec![[0.0; 2]; pieces_m.len()];
    let (mut head_m, mut tail_m) = (pads_m[0], pads_m[1]);
    for k in 0..pieces_m.len() {
        out[k][0] = head_m;
        head_m = (head_m - pieces_m[k]).max(0.0);
        let back = pieces_m.len() - 1 - k;
        out[back][1] = tail_m;
        tail_m = (tail_m - pieces_m[back]).max(0.0);
    }
    out
}

/// A run shorter than this many blurs whose curvature lies between its neighbours' is a
/// piece of the spread step between them, not a run of its own (see [`merge_transitions`]).
const TRANSITION_BLURS: f64 = 2.0;

/// … or shorter than this many of the least run length, where that is longer (a course
/// map's runs of two blurs): the DP can find a ramp run of just the least length, which a
/// window of two blurs would keep. Measured on the 302 maps of `examples/map_accuracy.rs`:
/// laps within 0.5 % at ≤ 0.2 m/px 214 → 231 of 248 (the R 4.6 m ovals −1.0…−1.9 % →
/// −0.4…+0.1 %); 1.25 and 1.75 are alike (230, 228), 2 is worse (227).
const TRANSITION_RUNS: f64 = 1.5;

/// Merge into a neighbour each run (between `cuts`, indices into the prefix sums of
/// length `s` and turning `t`) shorter than `within_m` whose mean curvature lies between
/// its two neighbours': a blurred step of curvature is a ramp about two blurs wide, and
/// a run found on the ramp would keep part of the spread the step is put back from
/// (the corner's entry is then faster than the truth). The step between the merged
/// neighbours is placed by the turning as any other. The line's first and last runs stay
/// (on a circuit, a ramp at the seam is not merged: the seam is at the straightest place).
/// `pads_m` holds, per run, the length of ramp merged into its start and into its end, m,
/// which its core then leaves out.
fn merge_transitions(
    cuts: &mut Vec<usize>,
    pads_m: &mut Vec<[f64; 2]>,
    s: &[f64],
    t: &[f64],
    within_m: f64,
) {
    let value = |c: &[usize], j: usize| (t[c[j + 1]] - t[c[j]]) / (s[c[j + 1]] - s[c[j]]);
    loop {
        let m = cuts.len() - 1;
        let mut best: Option<(f64, usize, usize)> = None;
        for j in 1..m.saturating_sub(1) {
            let len = s[cuts[j + 1]] - s[cuts[j]];
            let (a, v, b) = (value(cuts, j - 1), value(cuts, j), value(cuts, j + 1));
            if len < within_m && v > a.min(b) && v < a.max(b) && best.is_none_or(|x| len < x.0) {
                // The cut towards the neighbour nearer in curvature goes.
                let cut = if (v - a).abs() <= (v - b).abs() {
                    j
                } else {
                    j + 1
                };
                best = Some((len, j, cut));
            }
        }
        match best {
            Some((len, j, cut)) => {
                // The ramp (run j) joins run j − 1 (cut j goes) or run j + 1 (cut j + 1
                // goes): it is that run's end or start now, left out of its core with the
                // ramp that run already held there.
                if cut == j {
                    pads_m[j - 1][1] += len;
                } else {
                    pads_m[j + 1][0] += len;
                }
                pads_m.remove(j);
                cuts.remove(cut);
            }
            None => return,
        }
    }
}

/// The cost of one more run, in units of the curvature's ripple variance times the blur.
const RUN_COST: f64 = 8.0;

/// The least cost of one more run on a course map's line, 1/m² (times the blur, m): a run
/// whose curvature differs from its neighbours' by less than about √(this) over the blur
/// is not worth its own. (The pixel staircase leaves a ripple the running median does not
/// see; measured on the maps of `examples/map_accuracy.rs`.)
pub const MAP_RUN_FLOOR_1PM2: f64 = 2e-3;

/// How far a course map's runs of straights and arcs may leave its extracted line across
/// it before a run is cut again ([`straights_and_arcs`]' `within_m`): 0.2 m, or a pixel
/// where that is more. The map's floor prices out a short straight between two arcs
/// turning the same way (5.6 m between R 22 and R 18 m, made one R 24 m arc of 40 m:
/// −0.8 % on the lap), which leaves the line by a few tenths of a metre. Measured on the
/// 302 maps of `examples/map_accuracy.rs`: laps within 0.5 % at ≤ 0.2 m/px 235 → 238 of
/// 248, within 1 % 288 → 291 of 302 (before a merged ramp was left out of a run's mean;
/// with it, 237 and 291); 0.15 and 0.3 m alike (238, 237); without the pixel
/// floor 0.5 m/px maps lose their tightest radius (within 5 %: 44 → 40 of 54), and
/// 0.1 m or less takes the pixel staircase for bends.
pub fn map_wander_tolerance_m(m_per_px: f64) -> f64 {
    MAP_WANDER_M.max(m_per_px)
}

/// See [`map_wander_tolerance_m`].
const MAP_WANDER_M: f64 = 0.2;

/// The least cost of one more run on a fitted or clean line, 1/m² (times the blur): an
/// R 25 m bend of 3 m (7°) beside straights is worth its own run (under the map's floor it
/// was averaged into the straights around it, and the car took it flat out).
pub const LEAST_RUN_FLOOR_1PM2: f64 = 5e-4;

/// How many of a fit's position noise a run of straights and arcs may leave it by
/// ([`Estimate::wander_tolerance_m`]; on the sweep's σ 0.3 m circuits, 2 and 4 alike, 8
/// too loose to see a bend).
pub const WANDER_NOISES: f64 = 4.0;

/// The least of [`Estimate::wander_tolerance_m`], m: runs leave even a sure fit by
/// centimetres where a step is put back from its spread, and cutting those again makes
/// the corners' entries a staircase (the sweep's noise-free circuits, checked with no
/// floor: median 0.17 → 0.37 %).
pub const MIN_WANDER_M: f64 = 0.1;

/// The cost of one more run on a fitted line, in units of the curvature noise variance the
/// fit leaves (σ² / (ρ h⁵), [`Estimate::curvature_noise_1pm`]), where the noise is at most
/// a logger's rounding ([`PLACE_NOISE_MAX_M`]; four, [`GPS_NOISE_RUN_COST`], was not kept
/// there: the sweep's 1e-6° circuits went from 0.98 to 1.58 % median at 4 seeds, and with
/// white noise of σ 0.1 m, a row added for the trial, circuits from 24 to 7 of 48 within
/// 1 %).
const FIT_NOISE_RUN_COST: f64 = 1.0;

/// The same where the noise is over a logger's rounding (GPS noise, σ over
/// [`PLACE_NOISE_MAX_M`]): 4, Akaike's price of a run's two parameters (its curvature and
/// its length, two noise variances each). At 1 the fit's noise left spikes and wiggles of
/// about one curvature noise in a single pass (an open course at 20 Hz, σ 0.3 m: R 8 m
/// inside an arc of R 24 m, +0.6 s). Measured on the sweep's σ 0.3 m logs (24 seeds; 1, 3,
/// 4, 6 and 8 were tried on seeds 0–11, and seeds 12–23 were not looked at before the
/// choice): open courses within 1 % 17 → 23 of 48 on seeds 0–11, 19 → 27 on seeds 12–23
/// (median 1.89 → 0.86 %); circuits 10 → 14 and 17 → 17; the error bar covering 180 → 176
/// of the 192.
const GPS_NOISE_RUN_COST: f64 = 4.0;

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn circle(r: f64, n: usize) -> Vec<Point2<f64>> {
        (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                Point2::new(r * a.cos(), r * a.sin())
            })
            .collect()
    }

    /// Deterministic Gaussian noise.
    pub(crate) fn noisy(points: &[Point2<f64>], sigma: f64, seed: u64) -> Vec<Point2<f64>> {
        let mut s = seed;
        let mut u = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        points
            .iter()
            .map(|p| {
                let (a, b) = (u(), u());
                let r = (-2.0 * a.ln()).sqrt();
                let t = std::f64::consts::TAU * b;
                p + Vector2::new(r * t.cos(), r * t.sin()) * sigma
            })
            .collect()
    }

    #[test]
    fn the_band_solver_solves_a_known_system() {
        // A = tridiagonal (−1, 4, −1) with an outer band of 0.5 at distance 3; x = 1..n.
        let n = 12;
        let mut a = vec![[0.0f64; 4]; n];
        for (i, r) in a.iter_mut().enumerate() {
            r[0] = 4.0;
            if i >= 1 {
                r[1] = -1.0;
            }
            if i >= 3 {
                r[3] = 0.5;
            }
        }
        let x: Vec<f64> = (1..=n).map(|v| v as f64).collect();
        let b: Vec<f64> = (0..n)
            .map(|i| {
                x.iter()
                    .enumerate()
                    .map(|(j, xj)| {
                        xj * match i.abs_diff(j) {
                            0 => 4.0,
                            1 => -1.0,
                            3 => 0.5,
                            _ => 0.0,
                        }
                    })
                    .sum()
            })
            .collect();
        let got = band_cholesky_solve(&mut a, b);
        for (g, e) in got.iter().zip(&x) {
            assert!((g - e).abs() < 1e-9, "{g} vs {e}");
        }
    }

    #[test]
    fn the_noise_is_read_from_the_points() {
        // A 60 m circle sampled every 1.5 m, σ = 0.5 m: within 15 %.
        let pts = noisy(&circle(60.0, 250), 0.5, 7);
        let est = noise_from_points(&[&pts]).unwrap();
        assert!((est / 0.5 - 1.0).abs() < 0.15, "{est}");
    }

    #[test]
    fn a_noisy_circle_keeps_its_radius() {
        // Three passes of a 10 m circle, σ = 0.5 m, a point every 0.6 m: a Gaussian wide
        // enough to calm the noise would pull the radius out by σ²/2R; the fit keeps it
        // within 2 % (and its curvature within 25 % on average, element by element).
        let truth = circle(10.0, 105);
        let passes: Vec<Vec<Point2<f64>>> = (0..3).map(|k| noisy(&truth, 0.5, 11 + k)).collect();
        let lines: Vec<&[Point2<f64>]> = passes.iter().map(|v| v.as_slice()).collect();
        let e = estimate(&lines, true, None).unwrap();
        let t = crate::track::Track::from_points("c", &e.points_m, true).unwrap();
        let mean_r = t.length_m() / std::f64::consts::TAU;
        assert!((mean_r / 10.0 - 1.0).abs() < 0.02, "{mean_r}");
        let mean_err = t
            .elements
            .iter()
            .map(|el| (el.curvature_1pm * 10.0 - 1.0).abs())
            .sum::<f64>()
            / t.elements.len() as f64;
        assert!(mean_err < 0.25, "curvature off by {mean_err} on average");
        // A 4 m Gaussian (along the noisy polyline, so less along the line) pulls it in.
        let g = crate::track::smooth::gaussian(&passes[0], true, 4.0, 0.5);
        let mean_dist =
            |p: &[Point2<f64>]| p.iter().map(|q| q.coords.norm()).sum::<f64>() / p.len() as f64;
        let (g_r, e_r) = (mean_dist(&g), mean_dist(&e.points_m));
        assert!(
            g_r < e_r - 0.15,
            "the Gaussian shrinks it: {g_r} against {e_r}"
        );
        assert!((e_r - 10.0).abs() < 0.1, "the fit does not: {e_r}");
        assert_eq!(e.noise_from, NoiseFrom::Points);
        // Given noise is used as it is.
        let given = estimate(&lines, true, Some(0.8)).unwrap();
        assert_eq!(given.noise_m, 0.8);
        assert_eq!(given.noise_from, NoiseFrom::Source);
        assert!(given.bandwidth_m > e.bandwidth_m);
    }

    /// A stadium of R `r` and straights of `straight`, a point every `step_m` (a circuit).
    fn stadium(r: f64, straight: f64, step_m: f64) -> Vec<Point2<f64>> {
        let arc = std::f64::consts::PI * r;
        let total = 2.0 * (straight + arc);
        let n = (total / step_m).round() as usize;
        (0..n)
            .map(|i| {
                let s = total * i as f64 / n as f64;
                let (s, flip) = if s < straight + arc {
                    (s, 1.0)
                } else {
                    (s - straight - arc, -1.0)
                };
                let p = if s < straight {
                    Point2::new(s, -r)
                } else {
                    let a = (s - straight) / r;
                    Point2::new(straight + r * a.sin(), -r * a.cos())
                };
                if flip > 0.0 {
                    p
                } else {
                    Point2::new(straight - p.x, -p.y)
                }
            })
            .collect()
    }

    #[test]
    fn points_far_apart_for_their_noise_are_followed() {
        // A stadium of R 8 m and 40 m straights, a point every 3 m (a 5 Hz log): rounded
        // to 3 mm the points are far apart for their noise, and the fit follows them (half
        // a spacing); at σ = 0.3 m the same points are not (one spacing and more,
        // [`GPS_SPACING_FLOOR`]). Followed, the arcs' middle keeps 1/R within 2 % (7.96 and 7.99 m; at one
        // and a half spacings, 8.19 and 7.98 m: the first arc is out).
        let truth = stadium(8.0, 40.0, 3.0);
        let clean = noisy(&truth, 0.003, 3);
        let e = estimate(&[&clean], true, None).unwrap();
        let spacing_m = 1.0 / e.points_per_m;
        assert!((spacing_m / 3.0 - 1.0).abs() < 0.1, "{spacing_m}");
        assert!(
            (e.bandwidth_m / spacing_m - FOLLOWED_SPACING_FLOOR).abs() < 0.01,
            "{} m",
            e.bandwidth_m
        );
        let noisy_points = noisy(&truth, 0.3, 3);
        let n = estimate(&[&noisy_points], true, None).unwrap();
        assert!(
            n.bandwidth_m * n.points_per_m >= GPS_SPACING_FLOOR - 0.01,
            "{} m",
            n.bandwidth_m
        );
        let t = crate::track::Track::from_points("s", &e.points_m, true).unwrap();
        let t = straights_and_arcs(
            &t,
            e.bandwidth_m,
            e.bandwidth_m,
            e.run_floor_1pm2(e.bandwidth_m),
            e.wander_tolerance_m(e.bandwidth_m),
        );
        // The middle 10 m of each arc (at 40 + 4π ± 5 m and 2·40 + 12π ± 5 m from the start).
        let arc = std::f64::consts::PI * 8.0;
        for mid in [40.0 + 0.5 * arc, 80.0 + 1.5 * arc] {
            let k: Vec<f64> = t
                .elements
                .iter()
                .filter(|el| (el.end_distance_m - 0.5 * el.length_m - mid).abs() < 5.0)
                .map(|el| el.curvature_1pm)
                .collect();
            let mean = k.iter().sum::<f64>() / k.len() as f64;
            assert!(
                (mean * 8.0 - 1.0).abs() < 0.02,
                "arc at {mid} m: R {}",
                1.0 / mean
            );
        }
    }

    #[test]
    fn a_line_asks_too_much_of_the_car_where_v2_kappa_is_over_4_g() {
        // A straight of 50 m, a quarter circle of R 10 m, a straight of 50 m, a point
        // every 0.5 m; logged at 15 m/s (22.5 m/s² on the arc) nothing is implausible; at
        // 20.5 m/s on the arc (42 m/s² > 4 g) the arc is, and only the arc (± the pad).
        let r = 10.0;
        let arc = 0.5 * std::f64::consts::PI * r;
        let total = 100.0 + arc;
        let n = (total / 0.5).round() as usize;
        let points: Vec<Point2<f64>> = (0..=n)
            .map(|i| {
                let s = total * i as f64 / n as f64;
                if s < 50.0 {
                    Point2::new(s, 0.0)
                } else if s < 50.0 + arc {
                    let a = (s - 50.0) / r;
                    Point2::new(50.0 + r * a.sin(), r - r * a.cos())
                } else {
                    Point2::new(50.0 + r, r + s - 50.0 - arc)
                }
            })
            .collect();
        let distance_m: Vec<f64> = (0..=100).map(|i| total * i as f64 / 100.0).collect();
        let logged = |speed_mps: &[f64]| {
            implausible(
                &points,
                false,
                &LoggedSpeed {
                    distance_m: &distance_m,
                    speed_mps,
                    from_m: 0.0,
                    length_m: total,
                },
                1.0,
            )
        };
        assert!(logged(&vec![15.0; distance_m.len()]).is_empty());
        let found = logged(&vec![20.5; distance_m.len()]);
        assert_eq!(found.len(), 1, "{found:?}");
        let f = found[0];
        assert!(
            (f.lateral_mps2 / (20.5 * 20.5 / r) - 1.0).abs() < 0.02,
            "{f:?}"
        );
        // From the arc's start to its end, within the 1 m points' reach and the pad.
        // (And round a circuit: a stadium of such arcs started in the middle of one has
        // two stretches, the one across its start whole; see below.)
        assert!(
            (f.span_m.0 - 49.0).abs() < 1.1 && (f.span_m.1 - (51.0 + arc)).abs() < 1.1,
            "{f:?}"
        );
    }

    #[test]
    fn a_stretch_across_a_circuits_start_is_one() {
        // A stadium of R 10 m and 30 m straights, a point every 0.5 m, started in the
        // middle of an arc and logged at 20.5 m/s (42 m/s² on the arcs): two stretches,
        // one per arc, the first running across the start (its span below 0 or past the
        // length), each as long as its arc and the pads.
        let pts = stadium(10.0, 30.0, 0.5);
        let arc = std::f64::consts::PI * 10.0;
        let shift = ((30.0 + 0.5 * arc) / 0.5).round() as usize;
        let mut points = pts.clone();
        points.rotate_left(shift);
        let total = 2.0 * (30.0 + arc);
        let distance_m = vec![0.0, total];
        let speed = vec![20.5, 20.5];
        let found = implausible(
            &points,
            true,
            &LoggedSpeed {
                distance_m: &distance_m,
                speed_mps: &speed,
                from_m: 0.0,
                length_m: total,
            },
            1.0,
        );
        assert_eq!(found.len(), 2, "{found:?}");
        assert!(
            found.iter().any(|f| f.span_m.0 < 0.0 || f.span_m.1 > total),
            "{found:?}"
        );
        for f in &found {
            let len = f.span_m.1 - f.span_m.0;
            assert!((len - (arc + 2.0)).abs() < 1.1, "{f:?}: {len} m");
        }
    }

    /// A curvature profile: `exact(s)` under a Gaussian of `blur_m` (what a fit leaves),
    /// plus a ripple of `ripple_1pm` at a 3 m period, every 0.1 m over `length_m`; the
    /// open line built from it at 0.5 m elements.
    fn blurred(
        exact: impl Fn(f64) -> f64,
        length_m: f64,
        blur_m: f64,
        ripple_1pm: f64,
    ) -> crate::track::Track {
        let n = (length_m / 0.1).round() as usize;
        let d: Vec<f64> = (0..=n).map(|i| i as f64 * 0.1).collect();
        let k: Vec<f64> = d
            .iter()
            .map(|&s| {
                let (mut sum, mut w) = (0.0, 0.0);
                for j in -40..=40 {
                    let u = j as f64 * blur_m / 10.0;
                    let g = (-0.5 * (u / blur_m).powi(2)).exp();
                    sum += g * exact(s + u);
                    w += g;
                }
                sum / w + ripple_1pm * (std::f64::consts::TAU * s / 3.0).sin()
            })
            .collect();
        crate::track::Track::from_curvature("blurred", &d, &k, length_m, false, 0.5).unwrap()
    }

    /// A 7° bend at R 25 m (35–38 m) between straights, then an R 10 m corner (70–80 m),
    /// under a 0.9 m blur with a ripple of 0.0015 /m.
    fn bend_then_corner() -> crate::track::Track {
        let line = |s: f64| {
            if (35.0..38.0).contains(&s) {
                1.0 / 25.0
            } else if (70.0..80.0).contains(&s) {
                0.1
            } else {
                0.0
            }
        };
        blurred(line, 100.0, 0.9, 0.0015)
    }

    #[test]
    fn straights_and_arcs_keep_a_short_gentle_bend() {
        // A 7° bend at R 25 m (3 m of arc) between straights, then an R 10 m corner, as a
        // 0.9 m fit of a clean log leaves them (with a ripple of 0.0015 /m): at the floor of
        // a fit held at its narrowest bandwidth the bend is a run of its own over about its
        // length, its radius up to 20 % wide (a run this short takes its value from a core
        // still under the blur: R 28.6 m here); at a map's floor it is averaged into the
        // straights around it and the car would take it flat out (seed 1001 of the GPS
        // sweep, `geometry::gps_circuits_of_three_laps_come_out_near_the_true_lap`).
        let track = bend_then_corner();
        let bend = |t: &crate::track::Track| -> f64 {
            t.elements
                .iter()
                .filter(|e| e.end_distance_m < 55.0)
                .map(|e| e.curvature_1pm)
                .fold(0.0, f64::max)
        };
        let kept = straights_and_arcs(&track, 0.9, 0.9, LEAST_RUN_FLOOR_1PM2, None);
        let peak = bend(&kept);
        assert!(
            peak * 25.0 > 0.8 && peak * 25.0 < 1.05,
            "R {:.1} m",
            1.0 / peak
        );
        let arc_m: f64 = kept
            .elements
            .iter()
            .filter(|e| e.end_distance_m < 55.0 && e.curvature_1pm > 0.02)
            .map(|e| e.length_m)
            .sum();
        assert!((arc_m - 3.0).abs() < 1.0, "arc {arc_m} m");
        assert!(kept
            .elements
            .iter()
            .filter(|e| e.end_distance_m < 55.0)
            .all(|e| e.curvature_1pm > 0.02 || e.curvature_1pm.abs() < 0.005));
        let lost = bend(&straights_and_arcs(
            &track,
            0.9,
            0.9,
            MAP_RUN_FLOOR_1PM2,
            None,
        ));
        assert!(lost < 0.01, "at the map's floor: R {:.1} m", 1.0 / lost);
    }

    #[test]
    fn a_bend_averaged_into_a_straight_is_cut_back_out_where_the_line_leaves_its_fit() {
        // The 7° bend of the test above, priced out (the map's floor): averaged into the
        // 35 m and 32 m straights around it, the runs' line leaves the fitted one by about
        // 0.12 rad × 35 m / 8 = 0.5 m across. Told the fit is sure to 0.1 m, the run that
        // swallowed it is cut again and the bend is a run of its own where it was; the
        // straights stay straight and the R 10 m corner is as it was.
        let track = bend_then_corner();
        let lost = straights_and_arcs(&track, 0.9, 0.9, MAP_RUN_FLOOR_1PM2, None);
        let back = straights_and_arcs(&track, 0.9, 0.9, MAP_RUN_FLOOR_1PM2, Some(0.1));
        let bend = |t: &crate::track::Track| -> (f64, f64) {
            let mut peak = (0.0, 0.0);
            for e in t.elements.iter().filter(|e| e.end_distance_m < 55.0) {
                if e.curvature_1pm > peak.0 {
                    peak = (e.curvature_1pm, e.end_distance_m);
                }
            }
            peak
        };
        assert!(bend(&lost).0 < 0.01, "R {:.1} m", 1.0 / bend(&lost).0);
        let (k, at_m) = bend(&back);
        assert!(k * 25.0 > 0.7 && k * 25.0 < 1.05, "R {:.1} m", 1.0 / k);
        assert!((34.0..40.0).contains(&at_m), "at {at_m} m");
        let turned: f64 = back
            .elements
            .iter()
            .filter(|e| e.end_distance_m < 55.0)
            .map(|e| e.length_m * e.curvature_1pm)
            .sum();
        assert!((turned - 3.0 / 25.0).abs() < 0.01, "{turned} rad");
        let corner = |t: &crate::track::Track| -> f64 {
            t.elements
                .iter()
                .filter(|e| e.end_distance_m > 60.0)
                .map(|e| e.curvature_1pm)
                .fold(0.0, f64::max)
        };
        assert!((corner(&back) - corner(&lost)).abs() < 1e-9);
        assert!(back
            .elements
            .iter()
            .filter(|e| e.end_distance_m < 55.0)
            .all(|e| e.curvature_1pm > 0.02 || e.curvature_1pm.abs() < 0.005));
        // The corner's entry is one step, not a terrace left by the cut at the lower price
        // on its blurred ramp.
        assert!(
            back.elements
                .iter()
                .filter(|e| e.end_distance_m > 60.0 && e.end_distance_m < 70.0)
                .all(|e| e.curvature_1pm < 0.005 || e.curvature_1pm > 0.09),
            "a terrace at the corner's entry"
        );
        // A line the first cut leaves as one run is checked too: a 1.1° bend (2 m at
        // R 100 m) alone on a 120 m straight, 0.15 m off it at its middle if averaged in.
        let alone = blurred(
            |s: f64| {
                if (60.0..62.0).contains(&s) {
                    1.0 / 100.0
                } else {
                    0.0
                }
            },
            120.0,
            0.9,
            0.0015,
        );
        let one = straights_and_arcs(&alone, 0.9, 0.9, MAP_RUN_FLOOR_1PM2, None);
        let found = straights_and_arcs(&alone, 0.9, 0.9, MAP_RUN_FLOOR_1PM2, Some(0.1));
        let peak = |t: &crate::track::Track| {
            t.elements
                .iter()
                .map(|e| e.curvature_1pm)
                .fold(0.0, f64::max)
        };
        assert!(peak(&one) < 0.01, "R {:.1} m", 1.0 / peak(&one));
        assert!(
            peak(&found) * 100.0 > 0.7 && peak(&found) * 100.0 < 1.05,
            "R {:.1} m",
            1.0 / peak(&found)
        );
    }

    #[test]
    fn a_blurred_step_is_put_back_as_one_step() {
        // Straight into R 5 m under a 1 m blur: the ramp between them is two blurs wide,
        // and a run found on it would keep part of the spread. No element is left between
        // the straight and the arc's curvature (merge_transitions), and the turning is kept.
        let step = |s: f64| if s >= 20.0 { 0.2 } else { 0.0 };
        let track = blurred(step, 40.0, 1.0, 0.0);
        let turning = |t: &crate::track::Track| -> f64 {
            t.elements
                .iter()
                .map(|e| e.curvature_1pm * e.length_m)
                .sum()
        };
        let sharp = straights_and_arcs(&track, 1.0, 1.0, LEAST_RUN_FLOOR_1PM2, None);
        assert!((turning(&sharp) - turning(&track)).abs() < 1e-6);
        for e in &sharp.elements {
            assert!(
                e.curvature_1pm.abs() < 0.003 || (e.curvature_1pm / 0.2 - 1.0).abs() < 0.01,
                "{:.4} /m at {:.1} m",
                e.curvature_1pm,
                e.end_distance_m
            );
        }
    }

    #[test]
    fn a_course_maps_blurred_corner_keeps_no_ramp_at_its_entry() {
        // An R 4.6 m half turn (14.45 m) between straights of 30 and 45.55 m under a 1 m
        // blur, cut as a course map's line is (runs of at least two blurs, the map's
        // floor): a run of just two blurs can sit on the ramp, and before the merge window
        // was widened past the least run the entry kept 0.5 m at R 9 m.
        // Every element is straight or the arc's (within 10 %: the core's mean under
        // this plain Gaussian's tails is 5 % low; a map's twiced kernel has none), and
        // the arc keeps the half turn.
        let arc_1pm = 1.0 / 4.6;
        let half_turn = std::f64::consts::PI * 4.6;
        let corner = |s: f64| {
            if (30.0..30.0 + half_turn).contains(&s) {
                arc_1pm
            } else {
                0.0
            }
        };
        let track = blurred(corner, 90.0, 1.0, 0.0);
        let sharp = straights_and_arcs(&track, 1.0, 2.0, MAP_RUN_FLOOR_1PM2, None);
        let (mut arc_m, mut arc_rad) = (0.0, 0.0);
        for e in &sharp.elements {
            assert!(
                e.curvature_1pm.abs() < 0.003 || (e.curvature_1pm / arc_1pm - 1.0).abs() < 0.1,
                "{:.4} /m at {:.1} m",
                e.curvature_1pm,
                e.end_distance_m
            );
            if e.curvature_1pm > 0.1 {
                arc_m += e.length_m;
                arc_rad += e.length_m * e.curvature_1pm;
            }
        }
        assert!(
            (arc_rad - std::f64::consts::PI).abs() < 0.01,
            "arc {arc_m:.2} m, {arc_rad:.4} rad"
        );
    }

    #[test]
    fn a_ramp_merged_into_a_straight_leaves_the_straight_straight() {
        // An R 6 m half turn under a 0.2 m/px hard map's 1.7 m blur, cut as a map's line
        // is: the ramp runs found at its ends merge into the straights (their curvature is
        // nearer the straight's), and a straight's mean over its core then took in the
        // ramp's spread curvature unless the merged ramp is left out too: its straights
        // read 0.0022 /m (R 450 m; the shipped map's 40 m straight after its R 6 m
        // hairpin read R 440 m); now under 0.001 /m.
        let turn = std::f64::consts::PI * 6.0;
        let corner = |s: f64| {
            if (30.0..30.0 + turn).contains(&s) {
                1.0 / 6.0
            } else {
                0.0
            }
        };
        let track = blurred(corner, 100.0, 1.7, 0.0);
        let sharp = straights_and_arcs(&track, 1.7, 3.4, MAP_RUN_FLOOR_1PM2, None);
        let straight_1pm = sharp
            .elements
            .iter()
            .filter(|e| e.curvature_1pm < 0.1)
            .map(|e| e.curvature_1pm.abs())
            .fold(0.0f64, f64::max);
        assert!(straight_1pm < 1e-3, "{straight_1pm:.5} /m");
    }

    #[test]
    fn a_course_maps_short_straight_between_two_arcs_is_cut_back_out() {
        // R 22 m for 23 m, a 5.6 m straight, R 18 m for 11 m, between straights, under a
        // 0.2 m/px hard map's 1.7 m blur: the map's floor prices the short straight out
        // and the two arcs become one of about R 24 m, whose line leaves the map's by
        // some tenths of a metre across the straight (−0.8 % on the lap of a drawn
        // course). Held within the map's tolerance, the straight is cut back out: 0.041
        // → 0.008 /m there.
        let line = |s: f64| {
            if (30.0..53.0).contains(&s) {
                1.0 / 22.0
            } else if (58.6..69.6).contains(&s) {
                1.0 / 18.0
            } else {
                0.0
            }
        };
        let track = blurred(line, 100.0, 1.7, 0.0);
        let gap = |t: &crate::track::Track| -> f64 {
            t.elements
                .iter()
                .filter(|e| (54.5..57.5).contains(&e.end_distance_m))
                .map(|e| e.curvature_1pm.abs())
                .fold(f64::INFINITY, f64::min)
        };
        let priced_out = straights_and_arcs(&track, 1.7, 3.4, MAP_RUN_FLOOR_1PM2, None);
        assert!(gap(&priced_out) > 0.03, "{:.4} /m", gap(&priced_out));
        let kept = straights_and_arcs(
            &track,
            1.7,
            3.4,
            MAP_RUN_FLOOR_1PM2,
            Some(map_wander_tolerance_m(0.2)),
        );
        // (Not to zero: the short run's core still holds the arcs' blurred tails.)
        assert!(gap(&kept) < 0.015, "{:.4} /m", gap(&kept));
    }

    #[test]
    fn straights_and_arcs_put_back_a_step_of_curvature() {
        // 10 m straight, R 5 m for 60° (5.236 m), 10 m straight, sampled every 0.5 m off
        // the joins and built through the spline: the spline spreads both steps over
        // about a metre. Put back, the arc has its exact curvature (0.2 /m within 0.5 %)
        // over its exact length (within 0.1 m), the straights are straight, and the
        // turning and the length are kept.
        let spec = crate::track::generate::TrackSpec {
            name: "step".into(),
            closed: false,
            piece: vec![
                crate::track::generate::Piece::Straight { length_m: 10.0 },
                crate::track::generate::Piece::Arc {
                    radius_m: 5.0,
                    angle_deg: 60.0,
                    turn: crate::track::generate::Turn::Left,
                },
                crate::track::generate::Piece::Straight { length_m: 10.0 },
            ],
            points_m: None,
        };
        let dense = spec.points(0.01).unwrap();
        let pts: Vec<Point2<f64>> = dense.iter().skip(19).step_by(47).copied().collect();
        let built =
            crate::track::Track::from_points("step", &resample_spline(&pts, false, 0.5), false)
                .unwrap();
        let turning = |t: &crate::track::Track| -> f64 {
            t.elements
                .iter()
                .map(|e| e.curvature_1pm * e.length_m)
                .sum()
        };
        let spread = built
            .elements
            .iter()
            .filter(|e| e.curvature_1pm > 0.01 && e.curvature_1pm < 0.19)
            .count();
        assert!(
            spread >= 2,
            "the spline spreads the steps ({spread} elements)"
        );
        let sharp = straights_and_arcs(&built, 1.0, 1.0, MAP_RUN_FLOOR_1PM2, None);
        assert!((sharp.length_m() - built.length_m()).abs() < 1e-9);
        assert!((turning(&sharp) - turning(&built)).abs() < 1e-6);
        let arc_m: f64 = sharp
            .elements
            .iter()
            .filter(|e| e.curvature_1pm > 0.01)
            .map(|e| {
                assert!(
                    (e.curvature_1pm / 0.2 - 1.0).abs() < 0.005,
                    "{} /m at {} m",
                    e.curvature_1pm,
                    e.end_distance_m
                );
                e.length_m
            })
            .sum();
        assert!(
            (arc_m - 5.0 * 60f64.to_radians()).abs() < 0.1,
            "arc {arc_m} m"
        );
        assert!(sharp
            .elements
            .iter()
            .all(|e| e.curvature_1pm > 0.19 || e.curvature_1pm.abs() < 1e-3));
    }
}
