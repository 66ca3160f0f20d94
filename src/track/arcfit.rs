//! Track stage, analysis: a line of straights and arcs (a start pose, then runs of one
//! curvature), fitted to the measured points of every pass, and what those points can
//! tell about it at best (issue 13: "if you can show a tighter bound is impossible, say
//! so with the numbers"). Pure.
//!
//! [`fit`] moves the runs' curvatures and lengths to fit the points' distances across
//! the line (damped Gauss–Newton, Huber weights beyond 2.5 σ; a circuit held closed).
//! [`covariance`] is the Cramér–Rao bound of those curvatures and lengths: the inverse
//! of the Fisher information of the points' distances across the line for white noise
//! σ. No unbiased estimate from the points — even one told that the course is
//! straights and arcs, and how many — is surer than that; carried to the lap time by its
//! gradient it gives the least spread any unbiased geometry estimator can have on a log
//! (`geometry::gps_lap_time_information_bound`, README "How the geometry is estimated").
//!
//! Tried as the import's last step (the runs found on the estimator's line, refitted to
//! the raw points, neighbours merged by the Bayesian information criterion) it was not
//! better than the estimator on the generated logs and much slower, so
//! the import does not use it (README).

use nalgebra::{DMatrix, DVector, Point2, Vector2};

/// One run of constant curvature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    /// Length along the line, m.
    pub length_m: f64,
    /// Signed curvature, 1/m (positive turns left).
    pub curvature_1pm: f64,
}

impl Run {
    /// The run cut into `n` equal steps: each step's length, turning and chord (exact
    /// on an arc: 2 sin(Δψ/2)/κ, laid at the step's mean heading).
    fn steps(&self, n: usize) -> (f64, f64, f64) {
        let h = self.length_m / n as f64;
        let turn = self.curvature_1pm * h;
        let chord = if turn.abs() < 1e-9 {
            h
        } else {
            2.0 * (0.5 * turn).sin() / self.curvature_1pm
        };
        (h, turn, chord)
    }
}

/// A line of runs from a start pose.
#[derive(Debug, Clone, PartialEq)]
pub struct ArcSpline {
    /// Where the line starts, m.
    pub start: Point2<f64>,
    /// Its heading there, rad (from +x, anticlockwise).
    pub heading_rad: f64,
    /// The runs in order.
    pub runs: Vec<Run>,
    /// A circuit: the last run ends where the first begins.
    pub closed: bool,
}

/// Node spacing of the dense line the points are projected on, m.
const NODE_M: f64 = 0.1;

/// Shortest run the fit keeps, m.
pub const MIN_RUN_M: f64 = 0.3;

/// Huber's threshold, in noise standard deviations.
const HUBER: f64 = 2.5;

/// Most points fitted (more are thinned evenly: the fit's information is ample).
const MAX_POINTS: usize = 12_000;

/// Iterations of the damped Gauss–Newton.
const ITERATIONS: usize = 200;

/// Weight of the circuit's closure rows, in units of 1/noise.
const CLOSURE_WEIGHT: f64 = 300.0;

/// Length that turns the closure's heading error into metres, m.
const CLOSURE_ARM_M: f64 = 10.0;

/// The dense line: nodes, tangents, ∫p ds, and the run each node's segment is on.
struct Dense {
    s: Vec<f64>,
    p: Vec<Point2<f64>>,
    t: Vec<Vector2<f64>>,
    integral: Vec<Vector2<f64>>,
    run: Vec<usize>,
    /// Per run: start distance, start node.
    run_start: Vec<(f64, usize)>,
}

/// The unit vector at heading `psi`.
fn dir(psi: f64) -> Vector2<f64> {
    Vector2::new(psi.cos(), psi.sin())
}

/// `v` turned 90° anticlockwise.
fn left(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

impl ArcSpline {
    /// Total length, m.
    pub fn length_m(&self) -> f64 {
        self.runs.iter().map(|r| r.length_m).sum()
    }

    /// Total turning, rad.
    pub fn turning_rad(&self) -> f64 {
        self.runs.iter().map(|r| r.length_m * r.curvature_1pm).sum()
    }

    fn dense(&self) -> Dense {
        let mut d = Dense {
            s: vec![0.0],
            p: vec![self.start],
            t: vec![dir(self.heading_rad)],
            integral: vec![Vector2::zeros()],
            run: Vec::new(),
            run_start: Vec::with_capacity(self.runs.len()),
        };
        let mut psi = self.heading_rad;
        for (j, r) in self.runs.iter().enumerate() {
            d.run_start.push((d.s[d.s.len() - 1], d.s.len() - 1));
            let n = ((r.length_m / NODE_M).ceil() as usize).max(1);
            let (h, turn, chord) = r.steps(n);
            for _ in 0..n {
                let k = d.p.len() - 1;
                let next = d.p[k] + dir(psi + 0.5 * turn) * chord;
                psi += turn;
                let integral = d.integral[k] + (d.p[k].coords + next.coords) * (0.5 * h);
                d.s.push(d.s[k] + h);
                d.p.push(next);
                d.t.push(dir(psi));
                d.integral.push(integral);
                d.run.push(j);
            }
        }
        d
    }

    /// Points every `step_m` or less along the line (a circuit does not repeat its first).
    pub fn points(&self, step_m: f64) -> Vec<Point2<f64>> {
        let d = self.dense();
        let total = self.length_m();
        let n = ((total / step_m).ceil() as usize).max(2);
        let count = if self.closed { n } else { n + 1 };
        (0..count)
            .map(|i| d.at(total * i as f64 / n as f64).0)
            .collect()
    }

    /// Elements of about `element_length_m`, cut at every step of curvature, each with
    /// its run's curvature and its exact end; flat roads.
    pub fn track(&self, name: &str, element_length_m: f64) -> super::Track {
        let mut elements = Vec::new();
        let mut psi = self.heading_rad;
        let mut p = self.start;
        let mut s = 0.0;
        for r in &self.runs {
            let n = ((r.length_m / element_length_m).round() as usize).max(1);
            let (h, turn, chord) = r.steps(n);
            let k = if r.curvature_1pm.abs() < super::STRAIGHT_CURVATURE_1PM {
                0.0
            } else {
                r.curvature_1pm
            };
            for _ in 0..n {
                p += dir(psi + 0.5 * turn) * chord;
                psi += turn;
                s += h;
                elements.push(super::Element {
                    length_m: h,
                    curvature_1pm: k,
                    end_distance_m: s,
                    end: p,
                    road: super::Road::FLAT,
                });
            }
        }
        super::Track {
            name: name.to_string(),
            closed: self.closed,
            start: self.start,
            elements,
        }
    }

    fn params(&self) -> Vec<f64> {
        let mut v = vec![self.start.x, self.start.y, self.heading_rad];
        v.extend(self.runs.iter().map(|r| r.curvature_1pm));
        v.extend(self.runs.iter().map(|r| r.length_m));
        v
    }

    fn with_params(&self, v: &[f64]) -> ArcSpline {
        let m = self.runs.len();
        ArcSpline {
            start: Point2::new(v[0], v[1]),
            heading_rad: v[2],
            runs: (0..m)
                .map(|j| Run {
                    curvature_1pm: v[3 + j],
                    length_m: v[3 + m + j].max(MIN_RUN_M),
                })
                .collect(),
            closed: self.closed,
        }
    }
}

impl Dense {
    fn total(&self) -> f64 {
        self.s[self.s.len() - 1]
    }

    /// Position, tangent, ∫p ds and run at distance `x` (clamped to the line).
    fn at(&self, x: f64) -> (Point2<f64>, Vector2<f64>, Vector2<f64>, usize) {
        let x = x.clamp(0.0, self.total());
        let k = (self.s.partition_point(|&v| v <= x).max(1) - 1).min(self.s.len() - 2);
        let u = x - self.s[k];
        let h = self.s[k + 1] - self.s[k];
        let f = if h > 0.0 { u / h } else { 0.0 };
        let p = self.p[k] + (self.p[k + 1] - self.p[k]) * f;
        let t = (self.t[k] * (1.0 - f) + self.t[k + 1] * f).normalize();
        let integral = self.integral[k] + (self.p[k].coords + p.coords) * (0.5 * u);
        (p, t, integral, self.run[k])
    }

    /// The node nearest `q`, searching the whole line.
    fn nearest(&self, q: &Point2<f64>) -> usize {
        (0..self.p.len())
            .min_by(|&a, &b| {
                (self.p[a] - q)
                    .norm_squared()
                    .total_cmp(&(self.p[b] - q).norm_squared())
            })
            .unwrap_or(0)
    }

    /// Each point's distance along the line, following the line from `c`; `None` for a
    /// point beyond an open line's ends.
    fn project(&self, line: &[Point2<f64>], closed: bool, feet: &mut Vec<Option<f64>>) {
        let Some(first) = line.first() else { return };
        let n = self.p.len() as isize;
        // A circuit's last node is its first.
        let wrap = |i: isize| -> usize {
            if closed {
                i.rem_euclid(n - 1) as usize
            } else {
                i.clamp(0, n - 1) as usize
            }
        };
        let d2 = |i: usize, q: &Point2<f64>| (self.p[i] - q).norm_squared();
        let mut c = self.nearest(first);
        for q in line {
            loop {
                let mut best = c;
                for k in [-3isize, -2, -1, 1, 2, 3, 6, 10, 20, 40] {
                    let j = wrap(c as isize + k);
                    if d2(j, q) < d2(best, q) {
                        best = j;
                    }
                }
                if best == c {
                    break;
                }
                c = best;
            }
            let along = (q - self.p[c]).dot(&self.t[c]);
            let x = self.s[c] + along;
            let total = self.total();
            feet.push(if closed {
                Some(x.rem_euclid(total))
            } else if (0.0..=total).contains(&x) {
                Some(x)
            } else {
                None
            });
        }
    }
}

/// What the derivatives need of one run: where it starts, ∫p ds there, its end point
/// and tangent, and ∫p ds across it.
struct RunEnds {
    start_m: f64,
    integral_start: Vector2<f64>,
    end: Point2<f64>,
    end_tangent: Vector2<f64>,
    integral_across: Vector2<f64>,
}

/// The normal equations of one linearisation.
struct System {
    /// JᵀWJ.
    a: DMatrix<f64>,
    /// JᵀWr.
    g: DVector<f64>,
    /// Σ w r² (the Huber cost's quadratic form at fixed weights).
    cost: f64,
    /// The distances across the line, per line, m (NaN where not projected).
    residuals: Vec<Vec<f64>>,
}

/// Points fitted, per line.
fn thin(lines: &[&[Point2<f64>]]) -> Vec<Vec<Point2<f64>>> {
    let all: usize = lines.iter().map(|l| l.len()).sum();
    let step = all.div_ceil(MAX_POINTS).max(1);
    lines
        .iter()
        .map(|l| l.iter().step_by(step).copied().collect())
        .collect()
}

/// The linearised system at `spline` for `lines` (the normal matrix and gradient only
/// with `jacobian`), each point weighted by `weights` (Huber's) when given, else 1.
fn linearise(
    spline: &ArcSpline,
    lines: &[Vec<Point2<f64>>],
    noise_m: f64,
    weights: Option<&[Vec<f64>]>,
    jacobian: bool,
) -> System {
    let m = spline.runs.len();
    let np = 3 + 2 * m;
    let d = spline.dense();
    let mut a = DMatrix::zeros(if jacobian { np } else { 0 }, if jacobian { np } else { 0 });
    let mut g = DVector::zeros(if jacobian { np } else { 0 });
    let mut cost = 0.0;
    let inv = 1.0 / noise_m;
    let ends: Vec<RunEnds> = (0..m)
        .map(|j| {
            let (a0, i0) = d.run_start[j];
            let i1 = if j + 1 < m {
                d.run_start[j + 1].1
            } else {
                d.p.len() - 1
            };
            RunEnds {
                start_m: a0,
                integral_start: d.integral[i0],
                end: d.p[i1],
                end_tangent: d.t[i1],
                integral_across: d.integral[i1] - d.integral[i0],
            }
        })
        .collect();
    let mut residuals = Vec::with_capacity(lines.len());
    let mut row = vec![0.0; np];
    let mut feet = Vec::new();
    for (li, line) in lines.iter().enumerate() {
        feet.clear();
        d.project(line, spline.closed, &mut feet);
        let mut res = Vec::with_capacity(line.len());
        for (qi, (q, foot)) in line.iter().zip(&feet).enumerate() {
            let Some(x) = *foot else {
                res.push(f64::NAN);
                continue;
            };
            let (p, t, integral, j) = d.at(x);
            let n = left(t);
            let e = (q - p).dot(&n);
            res.push(e);
            let w = weights.map_or(1.0, |w| w[li][qi]) * inv * inv;
            cost += w * e * e;
            if !jacobian {
                continue;
            }
            row.iter_mut().for_each(|v| *v = 0.0);
            row[0] = -n.x;
            row[1] = -n.y;
            row[2] = -t.dot(&(p - spline.start));
            // A change of curvature over run k turns everything after it about each
            // point it passes; a longer run k moves everything after it along its end
            // tangent and turns it by κ_k δL about its end.
            for (k, r) in ends.iter().enumerate().take(j + 1) {
                if k < j {
                    let len = spline.runs[k].length_m;
                    row[3 + k] = -t.dot(&(p.coords * len - r.integral_across));
                    row[3 + m + k] = -(n.dot(&r.end_tangent)
                        + spline.runs[k].curvature_1pm * t.dot(&(p - r.end)));
                } else {
                    row[3 + k] =
                        -t.dot(&(p.coords * (x - r.start_m) - (integral - r.integral_start)));
                }
            }
            let last = 3 + m + j; // the nonzero entries: 0..3, κ₀..κ_j, L₀..L_{j−1}
            let idx: Vec<usize> = (0..3).chain(3..3 + j + 1).chain(3 + m..last).collect();
            for &r in &idx {
                let wr = w * row[r];
                g[r] += wr * e;
                for &c in &idx {
                    a[(r, c)] += wr * row[c];
                }
            }
        }
        residuals.push(res);
    }
    // A circuit is held closed: the end pose is the start pose, one whole turn on.
    if spline.closed {
        let end = d.p[d.p.len() - 1];
        let turns = (spline.turning_rad() / std::f64::consts::TAU).round();
        let gap = end - spline.start;
        let dpsi = spline.turning_rad() - turns * std::f64::consts::TAU;
        let wc = (CLOSURE_WEIGHT * inv).powi(2);
        // Rows for gap.x, gap.y, dpsi·arm.
        let mut rows = [vec![0.0; np], vec![0.0; np], vec![0.0; np]];
        let rot = left(end - spline.start);
        rows[0][2] = rot.x;
        rows[1][2] = rot.y;
        for (k, r) in ends.iter().enumerate() {
            let len = spline.runs[k].length_m;
            let dk = left(end.coords * len - r.integral_across);
            rows[0][3 + k] = dk.x;
            rows[1][3 + k] = dk.y;
            let dl = r.end_tangent + left(end - r.end) * spline.runs[k].curvature_1pm;
            rows[0][3 + m + k] = dl.x;
            rows[1][3 + m + k] = dl.y;
            rows[2][3 + k] = len * CLOSURE_ARM_M;
            rows[2][3 + m + k] = spline.runs[k].curvature_1pm * CLOSURE_ARM_M;
        }
        let values = [gap.x, gap.y, dpsi * CLOSURE_ARM_M];
        for (rw, v) in rows.iter().zip(values) {
            cost += wc * v * v;
            if jacobian {
                for r in 0..np {
                    if rw[r] == 0.0 {
                        continue;
                    }
                    g[r] += wc * rw[r] * v;
                    for c in 0..np {
                        a[(r, c)] += wc * rw[r] * rw[c];
                    }
                }
            }
        }
    }
    System {
        a,
        g,
        cost,
        residuals,
    }
}

/// The gauges and the open ends, added to the normal equations at `theta` (the fit
/// started at `theta0`): the start slides along the first run (pinned where it was, as
/// one point would); an open line's last run reaches as far as the points do, and its
/// end runs keep their curvature (a standstill at an end bunches the samples, whose noise would
/// otherwise bend a short end run into a hook).
fn pin(
    a: &mut DMatrix<f64>,
    g: &mut DVector<f64>,
    theta: &[f64],
    theta0: &[f64],
    closed: bool,
    noise_m: f64,
) {
    let m = (theta.len() - 3) / 2;
    let w = 1.0 / (noise_m * noise_m);
    // The start slides along the first run, which grows by as much, with the same line.
    let t = dir(theta[2]);
    let v = t.x * (theta[0] - theta0[0]) + t.y * (theta[1] - theta0[1]);
    let row = [t.x, t.y];
    for r in 0..2 {
        g[r] += w * row[r] * v;
        for c in 0..2 {
            a[(r, c)] += w * row[r] * row[c];
        }
    }
    if !closed {
        for k in [3, 3 + m - 1, 3 + 2 * m - 1] {
            let wk = 1e6 * w;
            g[k] += wk * (theta[k] - theta0[k]);
            a[(k, k)] += wk;
        }
    }
}

/// Damped Gauss–Newton from `init` with Huber weights; the fitted line and the
/// residuals at it.
fn converge(
    init: &ArcSpline,
    lines: &[Vec<Point2<f64>>],
    noise_m: f64,
    iterations: usize,
) -> Option<ArcSpline> {
    let np = 3 + 2 * init.runs.len();
    let mut spline = init.clone();
    let theta0 = spline.params();
    let mut theta = theta0.clone();
    let mut mu = 1e-3;
    let mut weights: Vec<Vec<f64>> = lines.iter().map(|l| vec![1.0; l.len()]).collect();
    let system = |spline: &ArcSpline, theta: &[f64], weights: &[Vec<f64>]| {
        let mut sys = linearise(spline, lines, noise_m, Some(weights), true);
        pin(
            &mut sys.a,
            &mut sys.g,
            theta,
            &theta0,
            spline.closed,
            noise_m,
        );
        sys
    };
    let mut sys = system(&spline, &theta, &weights);
    for _ in 0..iterations {
        let mut damped = sys.a.clone();
        for i in 0..np {
            damped[(i, i)] += mu * sys.a[(i, i)].max(1e-12);
        }
        let step = damped.cholesky()?.solve(&(-&sys.g));
        let trial_theta: Vec<f64> = theta.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
        let trial = spline.with_params(&trial_theta);
        let trial_sys = linearise(&trial, lines, noise_m, Some(&weights), false);
        if trial_sys.cost < sys.cost {
            let gain = sys.cost - trial_sys.cost;
            spline = trial;
            theta = spline.params();
            mu = (mu / 3.0).max(1e-9);
            // New Huber weights at the new line.
            let scale = HUBER * noise_m;
            for (w, r) in weights.iter_mut().zip(&trial_sys.residuals) {
                for (wi, ri) in w.iter_mut().zip(r) {
                    *wi = if ri.abs() <= scale {
                        1.0
                    } else {
                        scale / ri.abs()
                    };
                }
            }
            sys = system(&spline, &theta, &weights);
            if gain < 1e-10 * sys.cost.max(1.0) && mu < 1e-2 {
                break;
            }
        } else {
            mu *= 4.0;
            if mu > 1e8 {
                break;
            }
        }
    }
    Some(spline)
}

/// The covariance of the runs' (curvature, length) pairs that points at `lines` with
/// white noise of `noise_m` per axis allow at best (the Cramér–Rao bound: the inverse
/// of the Fisher information of their distances across `spline`), in the order
/// κ₀ … κ_{J−1}, L₀ … L_{J−1} (1/m, m). Its pins are knowledge the points do not give
/// (a circuit's start along its first run; an open line's end runs' curvature and its
/// last run's length), so it stays a lower bound; so does a direction the points do
/// not see at all, taken as known. `None` without information.
pub fn covariance(
    spline: &ArcSpline,
    lines: &[&[Point2<f64>]],
    noise_m: f64,
) -> Option<DMatrix<f64>> {
    let m = spline.runs.len();
    if m == 0 || !(noise_m.is_finite() && noise_m > 0.0) {
        return None;
    }
    let np = 3 + 2 * m;
    let lines: Vec<Vec<Point2<f64>>> = lines.iter().map(|l| l.to_vec()).collect();
    let mut a = linearise(spline, &lines, noise_m, None, true).a;
    let theta = spline.params();
    pin(
        &mut a,
        &mut DVector::zeros(np),
        &theta,
        &theta,
        spline.closed,
        noise_m,
    );
    // A direction the points do not see at all (a corner too short to hold a sample,
    // whose curvature and length trade against each other) is taken as known: dropping
    // it only lowers the bound.
    let e = a.symmetric_eigen();
    let largest = e.eigenvalues.iter().fold(0.0f64, |x, &v| x.max(v));
    if !(largest.is_finite() && largest > 0.0) {
        return None;
    }
    let mut inverse = DMatrix::zeros(np, np);
    for (i, &v) in e.eigenvalues.iter().enumerate() {
        if v > 1e-12 * largest {
            let u = e.eigenvectors.column(i);
            inverse += (u * u.transpose()) / v;
        }
    }
    Some(inverse.view((3, 3), (2 * m, 2 * m)).into_owned())
}

/// The line of `init`'s runs that fits the points of every pass in `lines` best (least
/// squares across the line, Huber weights beyond 2.5 σ), by damped Gauss–Newton from
/// `init`; `None` where it cannot be solved.
pub fn fit(init: &ArcSpline, lines: &[&[Point2<f64>]], noise_m: f64) -> Option<ArcSpline> {
    if init.runs.is_empty() || !(noise_m.is_finite() && noise_m > 0.0) {
        return None;
    }
    converge(init, &thin(lines), noise_m, ITERATIONS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::estimate::tests::noisy;

    fn stadium(r: f64, straight: f64) -> ArcSpline {
        let run = |length_m, curvature_1pm| Run {
            length_m,
            curvature_1pm,
        };
        ArcSpline {
            start: Point2::new(0.0, -r),
            heading_rad: 0.0,
            runs: vec![
                run(straight, 0.0),
                run(std::f64::consts::PI * r, 1.0 / r),
                run(straight, 0.0),
                run(std::f64::consts::PI * r, 1.0 / r),
            ],
            closed: true,
        }
    }

    #[test]
    fn the_jacobian_matches_finite_differences() {
        // An open line of four runs and points off it: the gradient Jᵀr of the
        // linearised system against central differences of the cost.
        let s = ArcSpline {
            start: Point2::new(1.0, 2.0),
            heading_rad: 0.3,
            runs: vec![
                // (lengths off the 0.1 m node grid: at a whole number of nodes a
                // difference would count one node more or fewer)
                Run {
                    length_m: 10.03,
                    curvature_1pm: 0.01,
                },
                Run {
                    length_m: 8.04,
                    curvature_1pm: 0.15,
                },
                Run {
                    length_m: 12.05,
                    curvature_1pm: -0.05,
                },
                Run {
                    length_m: 9.06,
                    curvature_1pm: 0.0,
                },
            ],
            closed: false,
        };
        let pts = noisy(&s.points(0.7), 0.3, 5);
        let lines = vec![pts[1..pts.len() - 1].to_vec()];
        let sys = linearise(&s, &lines, 1.0, None, true);
        let theta = s.params();
        let scale = sys.g.norm();
        for k in 0..theta.len() - 1 {
            let h = 1e-6;
            let mut tp = theta.clone();
            tp[k] += h;
            let mut tm = theta.clone();
            tm[k] -= h;
            let cp = linearise(&s.with_params(&tp), &lines, 1.0, None, false).cost;
            let cm = linearise(&s.with_params(&tm), &lines, 1.0, None, false).cost;
            let fd = (cp - cm) / (4.0 * h);
            assert!(
                (fd - sys.g[k]).abs() < 5e-3 * scale,
                "parameter {k}: {fd} against {}",
                sys.g[k]
            );
        }
    }

    #[test]
    fn the_dense_line_is_exact_on_arcs() {
        // A stadium of R 5 m and 30 m straights closes on itself to the nanometre.
        let s = stadium(5.0, 30.0);
        let d = s.dense();
        let end = d.p[d.p.len() - 1];
        assert!((end - s.start).norm() < 1e-9, "{end}");
        // ∫ p ds over the loop is the area's centroid times the length: here the
        // stadium's centroid (15, 0) is its symmetry centre.
        let c = d.integral[d.integral.len() - 1] / s.length_m();
        assert!((c - Vector2::new(15.0, 0.0)).norm() < 1e-3, "{c}");
    }

    #[test]
    fn the_fit_is_unbiased_and_as_tight_as_the_bound() {
        // A stadium (R 5 m, 30 m straights) logged three times, a point every 0.8 m,
        // σ = 0.5 m, 40 noise draws. Started 20 % off in curvature and 1 m off in length,
        // the fit finds the arcs' curvature without bias (mean within 2 standard errors)
        // and with the spread the Cramér–Rao covariance gives (within 35 %: 40 draws), and
        // closes the loop.
        let truth = stadium(5.0, 30.0);
        let pts = truth.points(0.8);
        let clean: Vec<&[Point2<f64>]> = vec![&pts, &pts, &pts];
        let bound = covariance(&truth, &clean, 0.5).expect("information");
        let sd_bound = bound[(1, 1)].sqrt();
        let mut got = Vec::new();
        for draw in 0..40 {
            let laps: Vec<Vec<Point2<f64>>> =
                (0..3).map(|k| noisy(&pts, 0.5, 100 * draw + k)).collect();
            let lines: Vec<&[Point2<f64>]> = laps.iter().map(|l| l.as_slice()).collect();
            let mut init = truth.clone();
            for (j, r) in init.runs.iter_mut().enumerate() {
                r.curvature_1pm *= 0.8;
                r.length_m += if j % 2 == 0 { 1.0 } else { -1.0 };
            }
            let f = fit(&init, &lines, 0.5).expect("fits");
            let d = f.dense();
            assert!((d.p[d.p.len() - 1] - f.start).norm() < 0.05, "closed");
            assert!(f.runs[0].curvature_1pm.abs() < 0.01, "{:?}", f.runs[0]);
            got.push(f.runs[1].curvature_1pm);
        }
        let n = got.len() as f64;
        let mean = got.iter().sum::<f64>() / n;
        let sd = (got.iter().map(|k| (k - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!(
            (mean - 0.2).abs() < 2.0 * sd / n.sqrt() + 1e-4,
            "mean {mean} against 0.2 (sd {sd})"
        );
        assert!(
            (sd / sd_bound - 1.0).abs() < 0.35,
            "spread {sd} against the bound's {sd_bound}"
        );
    }
}
