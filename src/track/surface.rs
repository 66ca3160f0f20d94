//! Track stage, the third dimension from the sources (issue 17): a description of the
//! road by plan-view distance along the line — heights, banking, grip and sectors — and
//! [`Track::with_surface`], which gives every element its [`Road`]. Pure.
//!
//! - **Heights** are measurements (s, z) of one profile z(s), s the plan-view distance
//!   along the built line, from one or several passes (laps) of it. Their noise σ is
//!   estimated from the samples themselves: the third divided difference of four
//!   consecutive samples of a pass annihilates any quadratic (a constant grade, a
//!   vertical curve), so what is left is noise (its median, robust to the kinks).
//!   Heights with no measurable noise (2 mm at most: a generated track, a surveyed
//!   line) are used as given, interpolated linearly between samples. Noisy ones (GPS
//!   altitude: metres) are fitted by a penalised least-squares profile on the
//!   elements' nodes, Σ (z_i − z(s_i))²/σ² + λ ∫ z''² ds, the estimator of the plan view
//!   ([`super::estimate`]) in s → z: a constant grade costs nothing; λ = (ρ/σ²) h⁴ with ρ
//!   the samples per metre of all passes, which makes h the fit's bandwidth (its
//!   equivalent kernel). h is chosen from the noise so that the grade's own noise,
//!   0.0884 σ²/(ρ h³) in variance for that kernel, is [`GRADE_NOISE_TARGET`]: more noise
//!   or fewer samples smooth over more road.
//! - **Closure.** On a circuit the fitted (or given) profile's end is brought back to
//!   its start by spreading the mismatch linearly along the lap, as the plan view spreads
//!   its closing gap (GPS altitude drifts: a note says when it is large).
//! - **Per element**: grade tan θ = Δz/Δs over the element (plan), vertical curvature
//!   κ_v = z''/(1 + z'²)^{3/2} from the change of grade over [`VERTICAL_SPAN_M`] (the
//!   elements' grades interpolated between their middles: constant inside a vertical
//!   curve, a kink spread over the span), bank by linear interpolation at the element's
//!   middle, the grip factor as steps (the value at the element's middle: a patch's edges
//!   fall within half an element of where they are given), the sector the one the
//!   element starts in (as `--sectors` has it; every sector must hold an element).
//! - **The 3-D fold** (the brief's convention): length = plan length / cos θ, curvature
//!   = κ_plan cos² θ, `end_distance_m` re-accumulated; `end` stays the plan point.

use super::{Road, Track};

/// The grade noise (standard deviation of tan θ) the height fit's bandwidth is chosen
/// for: 0.1 %-points.
pub const GRADE_NOISE_TARGET: f64 = 1e-3;

/// ∫ K'(u)² du of the smoothing spline's equivalent kernel K(u) = ½ e^{−|u|/√2}
/// sin(|u|/√2 + π/4) (Silverman 1984): the grade's variance is this × σ²/(ρ h³).
/// (K'(u) = −½ e^{−a} sin a, a = |u|/√2, so the integral is √2/16.)
pub const SLOPE_KERNEL: f64 = std::f64::consts::SQRT_2 / 16.0;

/// Height noise at or below which heights are used as given, m.
pub const EXACT_NOISE_M: f64 = 2e-3;

/// Narrowest and widest bandwidth of a height fit, m.
pub const MIN_HEIGHT_BANDWIDTH_M: f64 = 5.0;
/// See [`MIN_HEIGHT_BANDWIDTH_M`].
pub const MAX_HEIGHT_BANDWIDTH_M: f64 = 400.0;

/// Grid spacing of a height fit, m (at most).
const GRID_M: f64 = 1.0;

/// The span over which the change of grade gives the vertical curvature, m.
pub const VERTICAL_SPAN_M: f64 = 5.0;

/// A circuit's heights that miss closing by more than this (and than 2 σ) get a note, m.
pub const CLOSING_NOTE_M: f64 = 0.5;

/// Steepest grade accepted, tan θ (30 %).
pub const MAX_GRADE: f64 = 0.30;
/// Steepest bank accepted, degrees.
pub const MAX_BANK_DEG: f64 = 45.0;
/// Largest grip factor accepted (above 0).
pub const MAX_GRIP_FACTOR: f64 = 2.0;

/// What lies along a line, by plan-view distance from its start (m). Empty channels are
/// absent: no heights is a level road, no bank 0, no grip 1, no sectors one sector.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Surface {
    /// Height measurements, per pass of the line: (distance m, z m) in the pass's order.
    pub heights: Vec<Vec<(f64, f64)>>,
    /// Bank, (distance m, degrees; positive where the road falls to the left), by
    /// distance; linear between, constant beyond the ends. Two samples at one distance
    /// make a step.
    pub bank_deg: Vec<(f64, f64)>,
    /// Grip factor from each distance on, (distance m, factor), by distance.
    pub grip: Vec<(f64, f64)>,
    /// Sector from each distance on, (distance m, sector from 0), by distance.
    pub sectors: Vec<(f64, u32)>,
    /// The heights are exact by construction (generated pieces, a segment table's grades):
    /// used as given, with no noise estimated (a kink between two grades is not noise).
    pub heights_exact: bool,
}

/// What [`Track::with_surface`] found and chose, for the notes and the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceFit {
    /// Height noise (standard deviation) estimated from the samples, m (0 without heights).
    pub noise_m: f64,
    /// Bandwidth of the height fit, m; 0 where the heights were used as given.
    pub bandwidth_m: f64,
    /// Passes (laps) of height measurements fitted together.
    pub passes: usize,
    /// Height samples used.
    pub samples: usize,
    /// Total climb of the built road, m ([`Track::road_summary`], which has the rest:
    /// grades, banks, grip, sectors).
    pub climb_m: f64,
    /// A circuit's heights' closing mismatch, spread along the lap, m.
    pub closing_mismatch_m: f64,
}

impl SurfaceFit {
    /// One line for the user.
    pub fn note(&self) -> String {
        let heights = if self.samples == 0 {
            "no heights (level)".to_string()
        } else if self.bandwidth_m > 0.0 {
            format!(
                "heights: noise {:.2} m (estimated), {} pass{} ({} samples), fitted with a {:.0} m bandwidth",
                self.noise_m,
                self.passes,
                if self.passes == 1 { "" } else { "es" },
                self.samples,
                self.bandwidth_m
            )
        } else {
            format!("heights as given ({} samples)", self.samples)
        };
        format!(
            "3-D road: {heights}; climb {:.1} m{}",
            self.climb_m,
            if self.closing_mismatch_m.abs() > 0.0 {
                format!(
                    "; the heights closed across {:.2} m, spread along the lap",
                    self.closing_mismatch_m
                )
            } else {
                String::new()
            }
        )
    }
}

impl Surface {
    /// Whether nothing is given.
    pub fn is_empty(&self) -> bool {
        self.heights.iter().all(|p| p.is_empty())
            && self.bank_deg.is_empty()
            && self.grip.is_empty()
            && self.sectors.is_empty()
    }

    /// The same road driven the other way along a line of plan length `length_m`:
    /// distances from the other end, the bank's sign turned (left is now right), steps
    /// starting where they ended.
    pub fn reversed(&self, length_m: f64) -> Surface {
        let flip = |s: f64| (length_m - s).max(0.0);
        let steps = |v: &[(f64, f64)]| -> Vec<(f64, f64)> {
            let mut sorted = v.to_vec();
            sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut out = Vec::with_capacity(sorted.len());
            for (k, &(_, value)) in sorted.iter().enumerate().rev() {
                let from = sorted.get(k + 1).map_or(0.0, |n| flip(n.0));
                out.push((from, value));
            }
            out
        };
        let sectors: Vec<(f64, f64)> = self.sectors.iter().map(|&(s, k)| (s, k as f64)).collect();
        let sectors = steps(&sectors);
        // Sectors renumbered in the new driving order.
        let mut seen: Vec<u32> = Vec::new();
        let sectors = sectors
            .into_iter()
            .map(|(s, k)| {
                let k = k as u32;
                let i = seen.iter().position(|&x| x == k).unwrap_or_else(|| {
                    seen.push(k);
                    seen.len() - 1
                });
                (s, i as u32)
            })
            .collect();
        Surface {
            heights: self
                .heights
                .iter()
                .map(|p| p.iter().rev().map(|&(s, z)| (flip(s), z)).collect())
                .collect(),
            bank_deg: self
                .bank_deg
                .iter()
                .rev()
                .map(|&(s, b)| (flip(s), -b))
                .collect(),
            grip: steps(&self.grip),
            sectors,
            heights_exact: self.heights_exact,
        }
    }
}

/// Steps from point samples (distance, value) in any order: the value changes half-way
/// between two samples of different values; the first sample's value holds from 0.
pub fn steps_from_samples<T: Copy + PartialEq>(samples: &[(f64, T)]) -> Vec<(f64, T)> {
    let mut sorted = samples.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, T)> = Vec::new();
    for (k, &(s, v)) in sorted.iter().enumerate() {
        match out.last() {
            None => out.push((0.0, v)),
            Some(&(_, last)) if last != v => out.push((0.5 * (s + sorted[k - 1].0), v)),
            _ => {}
        }
    }
    out
}

/// The value of steps at distance `s` (the last step at or before it; the first before all).
fn step_at<T: Copy>(steps: &[(f64, T)], s: f64) -> Option<T> {
    let first = steps.first()?;
    Some(
        steps
            .iter()
            .take_while(|st| st.0 <= s)
            .last()
            .unwrap_or(first)
            .1,
    )
}

/// Linear interpolation in samples sorted by distance (constant beyond the ends); on a
/// circuit of length `period` the samples wrap.
fn interpolate(samples: &[(f64, f64)], s: f64, period: Option<f64>) -> f64 {
    let n = samples.len();
    if n == 1 {
        return samples[0].1;
    }
    let i = samples.partition_point(|p| p.0 <= s);
    match (i, period) {
        (0, Some(l)) => {
            let (a, b) = (samples[n - 1], samples[0]);
            lerp((a.0 - l, a.1), b, s)
        }
        (0, None) => samples[0].1,
        (i, Some(l)) if i == n => {
            let (a, b) = (samples[n - 1], samples[0]);
            lerp(a, (b.0 + l, b.1), s)
        }
        (i, None) if i == n => samples[n - 1].1,
        (i, _) => lerp(samples[i - 1], samples[i], s),
    }
}

/// The line through `a` and `b` at `s`, beyond them too (`b`'s value where they share a
/// distance).
fn lerp(a: (f64, f64), b: (f64, f64), s: f64) -> f64 {
    if b.0 - a.0 <= 0.0 {
        b.1
    } else {
        a.1 + (b.1 - a.1) * (s - a.0) / (b.0 - a.0)
    }
}

/// Height noise of passes of (distance, z) samples, m: the third divided difference of
/// four consecutive samples, normalised by its weights' norm, is noise of variance σ²
/// (it annihilates any quadratic); the median of its square over 0.455 (χ²₁'s median).
/// A quantised altitude (most consecutive samples equal) counts at least its step/√12.
/// `None` with fewer than 8 differences.
pub fn height_noise_m(passes: &[Vec<(f64, f64)>]) -> Option<f64> {
    const CHI2_1_MEDIAN: f64 = 0.454_936;
    let mut d: Vec<f64> = Vec::new();
    let (mut equal, mut steps, mut smallest) = (0usize, 0usize, f64::INFINITY);
    for pass in passes {
        for w in pass.windows(2) {
            let dz = (w[1].1 - w[0].1).abs();
            steps += 1;
            if dz == 0.0 {
                equal += 1;
            } else {
                smallest = smallest.min(dz);
            }
        }
        for w in pass.windows(4) {
            let mut c = [0.0; 4];
            let mut ok = true;
            for k in 0..4 {
                let mut den = 1.0;
                for m in 0..4 {
                    if m != k {
                        den *= w[k].0 - w[m].0;
                    }
                }
                if den == 0.0 || !den.is_finite() {
                    ok = false;
                    break;
                }
                c[k] = 1.0 / den;
            }
            if !ok {
                continue;
            }
            let norm2: f64 = c.iter().map(|x| x * x).sum();
            let v: f64 = (0..4).map(|k| c[k] * w[k].1).sum();
            d.push(v * v / norm2);
        }
    }
    if d.len() < 8 {
        return None;
    }
    let mid = d.len() / 2;
    let (_, median, _) = d.select_nth_unstable_by(mid, f64::total_cmp);
    let sigma = (*median / CHI2_1_MEDIAN).sqrt();
    let quantised = if steps > 0 && equal * 10 >= steps * 3 && smallest.is_finite() {
        smallest / 12f64.sqrt()
    } else {
        0.0
    };
    Some(sigma.max(quantised))
}

/// The fitted heights at `nodes` (increasing plan distances from 0): penalised least
/// squares (see the module's notes) with data weight 1/σ² and penalty λ on ∫ z''².
fn fit_heights(nodes: &[f64], data: &[(f64, f64)], noise_m: f64, lambda: f64) -> Vec<f64> {
    let m = nodes.len();
    let mean = data.iter().map(|d| d.1).sum::<f64>() / data.len() as f64;
    let weight = 1.0 / (noise_m * noise_m);
    const W: usize = 3;
    let mut a = vec![[0.0f64; W]; m];
    let mut b = vec![0.0f64; m];
    let add = |a: &mut Vec<[f64; W]>, i: usize, j: usize, v: f64| {
        let (hi, lo) = if i >= j { (i, j) } else { (j, i) };
        a[hi][hi - lo] += v;
    };
    for &(s, z) in data {
        let u = nodes.partition_point(|&x| x <= s).clamp(1, m - 1) - 1;
        let h = nodes[u + 1] - nodes[u];
        let t = ((s - nodes[u]) / h).clamp(0.0, 1.0);
        let (c0, c1) = (1.0 - t, t);
        add(&mut a, u, u, weight * c0 * c0);
        add(&mut a, u + 1, u + 1, weight * c1 * c1);
        add(&mut a, u + 1, u, weight * c0 * c1);
        b[u] += weight * c0 * (z - mean);
        b[u + 1] += weight * c1 * (z - mean);
    }
    for j in 1..m.saturating_sub(1) {
        let (h0, h1) = (nodes[j] - nodes[j - 1], nodes[j + 1] - nodes[j]);
        let (ca, cc) = (2.0 / (h0 * (h0 + h1)), 2.0 / (h1 * (h0 + h1)));
        let row = [(j - 1, ca), (j, -ca - cc), (j + 1, cc)];
        let pen = lambda * 0.5 * (h0 + h1);
        for &(i, ri) in &row {
            for &(k, rk) in &row {
                if k <= i {
                    add(&mut a, i, k, pen * ri * rk);
                }
            }
        }
    }
    // A whisper of ridge (against the data's weight) keeps a stretch with no data solvable.
    let ridge = 1e-9 * weight;
    for r in a.iter_mut() {
        r[0] += ridge;
    }
    super::estimate::band_cholesky_solve(&mut a, b)
        .into_iter()
        .map(|z| z + mean)
        .collect()
}

/// Heights at the nodes and what was chosen: (z, noise, bandwidth, samples, passes).
fn heights_at(
    passes: &[Vec<(f64, f64)>],
    nodes: &[f64],
    closed: bool,
    exact: bool,
) -> Option<(Vec<f64>, f64, f64, usize, usize)> {
    let used: Vec<Vec<(f64, f64)>> = passes.iter().filter(|p| !p.is_empty()).cloned().collect();
    let mut all: Vec<(f64, f64)> = used.iter().flatten().copied().collect();
    if all.is_empty() {
        return None;
    }
    // A level road given as heights (all equal) is the plane, exactly.
    if all.iter().all(|p| p.1 == all[0].1) {
        return None;
    }
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total = nodes[nodes.len() - 1];
    let noise_m = if exact {
        0.0
    } else {
        height_noise_m(&used).unwrap_or(0.0)
    };
    let samples = all.len();
    if noise_m <= EXACT_NOISE_M || samples < 8 {
        // Linear between samples; on a circuit on past its last (and before its first)
        // sample along the grade there, so what does not close is the closing mismatch,
        // spread along the lap, not a step in the last gap.
        let n = all.len();
        let z = nodes
            .iter()
            .map(|&s| {
                if closed && n >= 2 && s > all[n - 1].0 {
                    lerp(all[n - 2], all[n - 1], s)
                } else if closed && n >= 2 && s < all[0].0 {
                    lerp(all[0], all[1], s)
                } else {
                    interpolate(&all, s, None)
                }
            })
            .collect();
        return Some((z, noise_m, 0.0, samples, used.len()));
    }
    let rho = samples as f64 / total.max(1e-9);
    let spacing_m = total / (samples as f64 / used.len() as f64);
    let h = (SLOPE_KERNEL * noise_m * noise_m / (rho * GRADE_NOISE_TARGET * GRADE_NOISE_TARGET))
        .cbrt()
        .clamp(
            MIN_HEIGHT_BANDWIDTH_M.max(2.0 * spacing_m),
            MAX_HEIGHT_BANDWIDTH_M.max(2.0 * spacing_m),
        );
    let lambda = rho / (noise_m * noise_m) * h.powi(4);
    // On an even grid of at most 1 m (a fraction of the bandwidth), then interpolated at
    // the nodes: the elements' own nodes may be uneven (a corner's join cut close by).
    // A circuit's profile is periodic: its grid runs three bandwidths on past both ends,
    // with the data wrapped there, so its start and end are fitted from the same laps.
    let pad = if closed { (3.0 * h).min(total) } else { 0.0 };
    let span = total + 2.0 * pad;
    let cells = (span / GRID_M).ceil().max(8.0) as usize;
    let grid: Vec<f64> = (0..=cells)
        .map(|k| span * k as f64 / cells as f64 - pad)
        .collect();
    let data: Vec<(f64, f64)> = if closed {
        let mut d: Vec<(f64, f64)> = all
            .iter()
            .flat_map(|&(s, z)| [(s - total, z), (s, z), (s + total, z)])
            .filter(|&(s, _)| s >= -pad && s <= total + pad)
            .collect();
        d.sort_by(|a, b| a.0.total_cmp(&b.0));
        d
    } else {
        all.clone()
    };
    let fitted = fit_heights(&grid, &data, noise_m, lambda);
    let at: Vec<(f64, f64)> = grid.iter().copied().zip(fitted).collect();
    let z = nodes.iter().map(|&s| interpolate(&at, s, None)).collect();
    Some((z, noise_m, h, samples, used.len()))
}

/// Where each of `points` (in driving order, a pass of the line) lies along `track`, as
/// plan-view distance from its start, m: the nearest point of the track's polyline,
/// followed along it from the node nearest the first point (so a line that passes close
/// to itself is not confused). On an open track points beyond its ends are `None`.
pub fn distances_along(track: &Track, points: &[nalgebra::Point2<f64>]) -> Vec<Option<f64>> {
    let n = track.elements.len();
    if n == 0 {
        return vec![None; points.len()];
    }
    let mut node = Vec::with_capacity(n + 1);
    let mut dist = Vec::with_capacity(n + 1);
    node.push(track.start);
    dist.push(0.0);
    let mut s = 0.0;
    for e in &track.elements {
        s += e.length_m;
        node.push(e.end);
        dist.push(s);
    }
    let total = s;
    // Segment j: node j to node j + 1; (squared distance, parameter).
    let on = |j: usize, q: &nalgebra::Point2<f64>| -> (f64, f64) {
        let (a, b) = (node[j], node[j + 1]);
        let ab = b - a;
        let l2 = ab.norm_squared();
        let t = if l2 > 0.0 { (q - a).dot(&ab) / l2 } else { 0.0 };
        let tc = t.clamp(0.0, 1.0);
        ((a + ab * tc - q).norm_squared(), t)
    };
    let wrap = |j: isize| -> Option<usize> {
        if track.closed {
            Some(j.rem_euclid(n as isize) as usize)
        } else if (0..n as isize).contains(&j) {
            Some(j as usize)
        } else {
            None
        }
    };
    let mut out = Vec::with_capacity(points.len());
    let mut c: Option<usize> = None;
    for q in points {
        let range: Vec<usize> = match c {
            None => (0..n).collect(),
            Some(c) => (-12isize..=60)
                .filter_map(|k| wrap(c as isize + k))
                .collect(),
        };
        let best = range
            .into_iter()
            .map(|j| (j, on(j, q)))
            .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0));
        let Some((j, (_, t))) = best else {
            out.push(None);
            continue;
        };
        c = Some(j);
        if !track.closed && ((j == 0 && t < 0.0) || (j == n - 1 && t > 1.0)) {
            out.push(None);
            continue;
        }
        let t = t.clamp(0.0, 1.0);
        let s = dist[j] + t * (dist[j + 1] - dist[j]);
        out.push(Some(if track.closed { s.rem_euclid(total) } else { s }));
    }
    out
}

impl Track {
    /// This (level) track with the road `surface` describes: each element's grade,
    /// vertical curvature, bank, grip factor, height and sector, and its length and
    /// curvature folded into 3-D (see the module's notes). The elements' distances are
    /// taken as plan-view distances. An empty surface gives the track back unchanged
    /// (and no fit). Refuses (with what was found and where) a fitted or given grade
    /// beyond ±30 %, a bank beyond ±45° and a grip factor outside (0, 2].
    pub fn with_surface(&self, surface: &Surface) -> Result<(Track, Option<SurfaceFit>), String> {
        if surface.is_empty() || self.elements.is_empty() {
            return Ok((self.clone(), None));
        }
        let n = self.elements.len();
        let mut nodes = Vec::with_capacity(n + 1);
        nodes.push(0.0);
        let mut s = 0.0;
        for e in &self.elements {
            s += e.length_m;
            nodes.push(s);
        }
        let total = s;
        let mids: Vec<f64> = (0..n).map(|e| 0.5 * (nodes[e] + nodes[e + 1])).collect();
        let mut fit = SurfaceFit {
            noise_m: 0.0,
            bandwidth_m: 0.0,
            passes: 0,
            samples: 0,
            climb_m: 0.0,
            closing_mismatch_m: 0.0,
        };
        let mut sector_count = 1;
        let mut grade = vec![0.0; n];
        let mut z_nodes = vec![0.0; n + 1];
        if let Some((mut z, noise_m, h, samples, passes)) =
            heights_at(&surface.heights, &nodes, self.closed, surface.heights_exact)
        {
            if self.closed {
                let mismatch = z[n] - z[0];
                for (zj, sj) in z.iter_mut().zip(&nodes) {
                    *zj -= mismatch * sj / total;
                }
                if mismatch.abs() > CLOSING_NOTE_M.max(2.0 * noise_m) {
                    fit.closing_mismatch_m = mismatch;
                }
            }
            for e in 0..n {
                grade[e] = (z[e + 1] - z[e]) / self.elements[e].length_m;
            }
            let z0 = z[0];
            z_nodes = z.iter().map(|v| v - z0).collect();
            fit.noise_m = noise_m;
            fit.bandwidth_m = h;
            fit.samples = samples;
            fit.passes = passes;
        }
        if let Some(e) = (0..n).find(|&e| !grade[e].is_finite() || grade[e].abs() > MAX_GRADE) {
            return Err(format!(
                "the heights give a grade of {:.1} % at {:.1} m; expected at most ±{:.0} %",
                100.0 * grade[e],
                mids[e],
                100.0 * MAX_GRADE
            ));
        }
        // The change of grade over the span, from the grades between the elements' middles.
        let grade_at = |x: f64| -> f64 {
            let x = if self.closed { x.rem_euclid(total) } else { x };
            let i = mids.partition_point(|&m| m <= x);
            if i == 0 || i == n {
                if !self.closed || n == 1 {
                    return grade[if i == 0 { 0 } else { n - 1 }];
                }
                let (a, b) = (mids[n - 1] - total, mids[0]);
                let x = if i == 0 { x } else { x - total };
                return grade[n - 1] + (grade[0] - grade[n - 1]) * (x - a) / (b - a);
            }
            let (a, b) = (mids[i - 1], mids[i]);
            grade[i - 1] + (grade[i] - grade[i - 1]) * (x - a) / (b - a)
        };
        let any_grade = grade.iter().any(|&g| g != 0.0);
        let bank: Vec<(f64, f64)> = {
            let mut b = surface.bank_deg.clone();
            b.sort_by(|p, q| p.0.total_cmp(&q.0));
            b
        };
        let mut sectors = surface.sectors.clone();
        sectors.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut grip = surface.grip.clone();
        grip.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut elements = Vec::with_capacity(n);
        let mut extra_m = 0.0;
        for (e, el) in self.elements.iter().enumerate() {
            let g = grade[e];
            let theta = g.atan();
            let kv = if any_grade {
                let half = 0.5 * VERTICAL_SPAN_M;
                let (lo, hi) = if self.closed {
                    (mids[e] - half, mids[e] + half)
                } else {
                    ((mids[e] - half).max(0.0), (mids[e] + half).min(total))
                };
                let z2 = if hi > lo {
                    (grade_at(hi) - grade_at(lo)) / (hi - lo)
                } else {
                    0.0
                };
                z2 / (1.0 + g * g).powf(1.5)
            } else {
                0.0
            };
            let bank_deg = if bank.is_empty() {
                0.0
            } else {
                interpolate(&bank, mids[e], None)
            };
            if !(bank_deg.is_finite() && bank_deg.abs() <= MAX_BANK_DEG) {
                return Err(format!(
                    "a bank of {bank_deg}° at {:.1} m; expected at most ±{MAX_BANK_DEG}°",
                    mids[e]
                ));
            }
            let grip_factor = step_at(&grip, mids[e]).unwrap_or(1.0);
            if !(grip_factor.is_finite() && grip_factor > 0.0 && grip_factor <= MAX_GRIP_FACTOR) {
                return Err(format!(
                    "a grip factor of {grip_factor} at {:.1} m; expected above 0 and at most {MAX_GRIP_FACTOR}",
                    mids[e]
                ));
            }
            // An element belongs to the sector in which it starts (as `--sectors` has it).
            let sector = step_at(&sectors, nodes[e] + 1e-9).unwrap_or(0);
            let road =
                Road::new(theta, bank_deg.to_radians(), kv, grip_factor).at(z_nodes[e + 1], sector);
            let (length_m, curvature_1pm) = if g == 0.0 {
                (el.length_m, el.curvature_1pm)
            } else {
                let c = theta.cos();
                (el.length_m / c, el.curvature_1pm * c * c)
            };
            extra_m += length_m - el.length_m;
            sector_count = sector_count.max(sector + 1);
            elements.push(super::Element {
                length_m,
                curvature_1pm,
                end_distance_m: if extra_m == 0.0 {
                    el.end_distance_m
                } else {
                    el.end_distance_m + extra_m
                },
                end: el.end,
                road,
            });
        }
        let mut seen = vec![false; sector_count as usize];
        for e in &elements {
            seen[e.road.sector as usize] = true;
        }
        if let Some(k) = seen.iter().position(|s| !s) {
            let at = sectors
                .iter()
                .find(|s| s.1 as usize == k)
                .map_or(0.0, |s| s.0);
            return Err(format!(
                "the sector starting at {at} m holds no element: expected sector lines at least one element ({:.2} m) apart",
                total / n as f64
            ));
        }
        let track = Track {
            name: self.name.clone(),
            closed: self.closed,
            start: self.start,
            elements,
        };
        fit.climb_m = track.road_summary().climb_m;
        Ok((track, Some(fit)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    fn straight(length_m: f64, n: usize) -> Track {
        let pts: Vec<_> = (0..=n)
            .map(|i| Point2::new(length_m * i as f64 / n as f64, 0.0))
            .collect();
        Track::from_points("s", &pts, false).unwrap()
    }

    #[test]
    fn an_empty_surface_leaves_the_track_as_it_is() {
        let t = straight(100.0, 200);
        let (u, fit) = t.with_surface(&Surface::default()).unwrap();
        assert_eq!(u, t);
        assert!(fit.is_none());
    }

    #[test]
    fn neutral_values_leave_every_element_flat_and_its_length() {
        let t = straight(100.0, 200);
        let s = Surface {
            heights: vec![(0..=100).map(|i| (i as f64, 12.5)).collect()],
            bank_deg: vec![(0.0, 0.0), (100.0, 0.0)],
            grip: vec![(0.0, 1.0)],
            sectors: vec![(0.0, 0)],
            heights_exact: false,
        };
        let (u, fit) = t.with_surface(&s).unwrap();
        assert!(u.is_flat());
        assert!(fit.is_some());
        assert_eq!(u.road_summary().sectors, 1);
        for (a, b) in t.elements.iter().zip(&u.elements) {
            assert_eq!(a.length_m, b.length_m);
            assert_eq!(a.end_distance_m, b.end_distance_m);
            assert_eq!(b.road.z_end_m, 0.0);
        }
    }

    #[test]
    fn a_constant_grade_folds_the_length_and_climbs_l_sin_theta() {
        // Plan 100 m at 5 %: the road is 100 √(1 + 0.05²) long and climbs 5 m.
        let t = straight(100.0, 200);
        let s = Surface {
            heights: vec![(0..=20)
                .map(|i| (5.0 * i as f64, 0.25 * i as f64))
                .collect()],
            ..Surface::default()
        };
        let (u, fit) = t.with_surface(&s).unwrap();
        let fit = fit.unwrap();
        assert_eq!(fit.bandwidth_m, 0.0, "exact heights are used as given");
        let road_m = 100.0 * (1.0f64 + 0.05 * 0.05).sqrt();
        assert!((u.length_m() - road_m).abs() < 1e-9, "{}", u.length_m());
        for e in &u.elements {
            assert!((e.road.grade_pct() - 5.0).abs() < 1e-9);
            assert!(e.road.vertical_curvature_1pm().abs() < 1e-12);
        }
        assert!((fit.climb_m - 5.0).abs() < 1e-9);
        assert!((u.elements.last().unwrap().road.z_end_m - 5.0).abs() < 1e-9);
    }

    #[test]
    fn a_parabolic_dip_has_its_vertical_curvature() {
        // z = s²/(2R) with R = 2000 m: z'' = 1/R; κ_v = z''/(1+z'²)^1.5 at each middle.
        let t = straight(200.0, 400);
        let r = 2000.0;
        let s = Surface {
            heights: vec![(0..=400)
                .map(|i| {
                    let x = 0.5 * i as f64;
                    (x, x * x / (2.0 * r))
                })
                .collect()],
            ..Surface::default()
        };
        let (u, _) = t.with_surface(&s).unwrap();
        let mut x0 = 0.0;
        for (e, el) in t.elements.iter().enumerate() {
            let mid = x0 + 0.5 * el.length_m;
            x0 += el.length_m;
            if !(5.0..195.0).contains(&mid) {
                continue;
            }
            let g = mid / r;
            let want = (1.0 / r) / (1.0 + g * g).powf(1.5);
            let got = u.elements[e].road.vertical_curvature_1pm();
            assert!((got - want).abs() < 1e-3 * want, "{got} {want} at {mid}");
        }
    }

    #[test]
    fn a_grip_patch_covers_its_distance_to_within_an_element() {
        let t = straight(100.0, 200);
        let s = Surface {
            grip: vec![(0.0, 1.0), (30.2, 0.6), (55.1, 1.0)],
            ..Surface::default()
        };
        let (u, _) = t.with_surface(&s).unwrap();
        let patch: f64 = u
            .elements
            .iter()
            .filter(|e| e.road.grip_factor() == 0.6)
            .map(|e| e.length_m)
            .sum();
        assert!((patch - 24.9).abs() <= 0.5, "{patch}");
        assert!(!u.is_flat());
    }

    #[test]
    fn a_circuit_whose_heights_do_not_close_has_the_mismatch_spread_along_it() {
        // A circle whose surveyed heights rise 1 m a lap besides a 3 cm wave: closed,
        // the mismatch noted and spread evenly (no step in the last gap).
        let t = Track::from_points("c", &crate::track::circle(50.0, 628), true).unwrap();
        let l = t.length_m();
        let pts = crate::track::circle(50.0, 314);
        let s = distances_along(&t, &pts);
        let heights = s
            .iter()
            .map(|s| {
                let s = s.unwrap();
                (s, 0.03 * (std::f64::consts::TAU * s / l).sin() + s / l)
            })
            .collect();
        let (u, fit) = t
            .with_surface(&Surface {
                heights: vec![heights],
                ..Surface::default()
            })
            .unwrap();
        let fit = fit.unwrap();
        assert!((fit.closing_mismatch_m - 1.0).abs() < 0.01, "{fit:?}");
        assert!(u.elements.last().unwrap().road.z_end_m.abs() < 1e-9);
        let steepest = u
            .elements
            .iter()
            .map(|e| e.road.grade_pct().abs())
            .fold(0.0, f64::max);
        assert!(steepest < 0.1, "{steepest} %");
    }

    #[test]
    fn points_along_a_hairpin_are_placed_on_their_own_leg() {
        // Out 50 m along y = 0, a U turn of R 3 m, back along y = 6: a point of the way
        // back, 6 m from the way out, lies at its distance along the line.
        let mut pts: Vec<Point2<f64>> = (0..=100)
            .map(|i| Point2::new(0.5 * i as f64, 0.0))
            .collect();
        for k in 1..19 {
            let a = std::f64::consts::PI * k as f64 / 19.0;
            pts.push(Point2::new(50.0 + 3.0 * a.sin(), 3.0 - 3.0 * a.cos()));
        }
        pts.extend((0..=100).map(|i| Point2::new(50.0 - 0.5 * i as f64, 6.0)));
        let t = Track::from_points("u", &pts, false).unwrap();
        let turn_m = 3.0 * std::f64::consts::PI;
        let line: Vec<Point2<f64>> = (0..40)
            .map(|i| Point2::new(1.0 * i as f64 + 0.3, 0.2))
            .chain((0..40).map(|i| Point2::new(45.0 - 1.0 * i as f64, 5.8)))
            .collect();
        let s = distances_along(&t, &line);
        for (k, s) in s.iter().enumerate() {
            let s = s.unwrap();
            let want = if k < 40 {
                k as f64 + 0.3
            } else {
                50.0 + turn_m + 5.0 + (k - 40) as f64
            };
            assert!((s - want).abs() < 0.1, "point {k}: {s} against {want}");
        }
        // Beyond an open line's ends: none.
        assert_eq!(distances_along(&t, &[Point2::new(-5.0, 0.0)]), vec![None]);
    }

    #[test]
    fn noise_of_white_heights_is_estimated() {
        // A 4 % grade plus a known noise from a fixed pseudo-random sequence.
        let mut x: u64 = 12345;
        let mut gauss = || {
            let mut sum = 0.0;
            for _ in 0..12 {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                sum += (x >> 11) as f64 / (1u64 << 53) as f64;
            }
            sum - 6.0
        };
        let pass: Vec<(f64, f64)> = (0..4000)
            .map(|i| {
                let s = 1.5 * i as f64 + 0.3 * (i as f64 * 0.1).sin();
                (s, 0.04 * s + 2.0 * gauss())
            })
            .collect();
        let n = height_noise_m(&[pass]).unwrap();
        assert!((n - 2.0).abs() < 0.15, "{n}");
    }

    #[test]
    fn reversing_turns_the_bank_and_moves_the_steps() {
        let s = Surface {
            heights: vec![vec![(0.0, 0.0), (10.0, 1.0)]],
            bank_deg: vec![(0.0, 5.0), (10.0, 5.0)],
            grip: vec![(0.0, 1.0), (2.0, 0.5), (4.0, 1.0)],
            sectors: vec![(0.0, 0), (6.0, 1)],
            heights_exact: true,
        };
        let r = s.reversed(10.0);
        assert!(r.heights_exact);
        assert_eq!(r.heights[0], vec![(0.0, 1.0), (10.0, 0.0)]);
        assert_eq!(r.bank_deg[0], (0.0, -5.0));
        assert_eq!(r.grip, vec![(0.0, 1.0), (6.0, 0.5), (8.0, 1.0)]);
        assert_eq!(r.sectors, vec![(0.0, 0), (4.0, 1)]);
    }
}
