//! Track stage: walking the skeleton graph into one ordered centre line (thesis
//! §2.6.2). Where branches meet, the walk takes the one that keeps its direction, so it
//! goes straight through a crossing and comes back through it later; the skeleton's bend
//! into a junction is cut off and replaced by a straight join.

use super::graph::{between, dist, Graph, Px, Sizes};
use nalgebra::{Matrix3, Vector3};

/// One edge, walked forwards (`a` to `b`) or backwards.
#[derive(Debug, Clone, Copy)]
pub(super) struct Step {
    /// Edge index.
    pub edge: usize,
    /// Walked from `a` to `b`.
    pub forward: bool,
}

/// Index along `pts` at about `px` pixels of arc length from the start (capped).
fn index_at(pts: &[Px], px: f64) -> usize {
    if px <= 0.0 {
        return 0;
    }
    let mut d = 0.0;
    for k in 1..pts.len() {
        d += dist(pts[k - 1], pts[k]);
        if d >= px {
            return k;
        }
    }
    pts.len() - 1
}

/// The points of an edge in walking order.
fn oriented(g: &Graph, s: Step) -> Vec<Px> {
    let mut p = g.edges[s.edge].pts.clone();
    if !s.forward {
        p.reverse();
    }
    p
}

/// Cut-off at each end of a walked edge: `trim_px` at a junction (three or more branches
/// after clean-up), at most a third of the edge.
fn trims(g: &Graph, s: Step, z: &Sizes) -> (f64, f64) {
    let e = &g.edges[s.edge];
    let (from, to) = if s.forward { (e.a, e.b) } else { (e.b, e.a) };
    let cut = |n: usize| {
        let node = &g.nodes[g.find(n)];
        if node.junction {
            z.trim_px.max(node.trim_px).min(e.len_px / 3.0)
        } else {
            0.0
        }
    };
    (cut(from), cut(to))
}

/// Unit direction of travel leaving (`leaving`) or arriving at the end of a walked edge.
fn direction(g: &Graph, s: Step, z: &Sizes, leaving: bool) -> Px {
    let mut p = oriented(g, s);
    let (t0, t1) = trims(g, s, z);
    let t = if leaving {
        t0
    } else {
        p.reverse();
        t1
    };
    let i = index_at(&p, t);
    let j = index_at(&p, t + z.tangent_px).max(i);
    let (a, b) = (p[i], p[j]);
    let d = dist(a, b);
    if d == 0.0 {
        return [0.0, 0.0];
    }
    let v = [(b[0] - a[0]) / d, (b[1] - a[1]) / d];
    if leaving {
        v
    } else {
        [-v[0], -v[1]]
    }
}

/// Walk from node `start` along unused edges of its group, at each node taking the
/// branch that turns least, until none is left. `first` forces the first edge.
pub(super) fn walk(g: &Graph, start: usize, z: &Sizes, first: Option<Step>) -> Vec<Step> {
    let mut incident: Vec<Vec<Step>> = vec![Vec::new(); g.nodes.len()];
    for (k, e) in g.edges.iter().enumerate().filter(|(_, e)| e.alive) {
        incident[g.find(e.a)].push(Step {
            edge: k,
            forward: true,
        });
        incident[g.find(e.b)].push(Step {
            edge: k,
            forward: false,
        });
    }
    let mut used = vec![false; g.edges.len()];
    let mut out = Vec::new();
    let mut at = g.find(start);
    let mut heading: Option<Px> = None;
    let mut next = first;
    loop {
        let step = match next.take() {
            Some(s) => Some(s),
            None => incident[at]
                .iter()
                .copied()
                .filter(|s| !used[s.edge])
                .map(|s| {
                    let d = direction(g, s, z, true);
                    let score = heading.map_or(0.0, |h| h[0] * d[0] + h[1] * d[1]);
                    (score, s)
                })
                .fold(None, |best: Option<(f64, Step)>, c| match best {
                    Some(b) if b.0 >= c.0 => Some(b),
                    _ => Some(c),
                })
                .map(|(_, s)| s),
        };
        let Some(step) = step else { break };
        if used[step.edge] {
            break;
        }
        used[step.edge] = true;
        out.push(step);
        let e = &g.edges[step.edge];
        at = g.find(if step.forward { e.b } else { e.a });
        heading = Some(direction(g, step, z, false));
    }
    out
}

/// The walked edges as one polyline: junction ends trimmed and joined straight; for a
/// closed line the join back to the first point is included (without repeating it).
/// Also returns which points are such joins (not on a skeleton branch).
pub(super) fn assemble(g: &Graph, steps: &[Step], z: &Sizes, closed: bool) -> (Vec<Px>, Vec<bool>) {
    let mut out: Vec<Px> = Vec::new();
    let mut joined: Vec<bool> = Vec::new();
    let mut arriving: Option<Px> = None;
    for &s in steps {
        let leaving = direction(g, s, z, true);
        let p = oriented(g, s);
        let (t0, t1) = trims(g, s, z);
        let i = index_at(&p, t0);
        let mut rev = p.clone();
        rev.reverse();
        let j = p.len() - 1 - index_at(&rev, t1);
        let piece = if i < j {
            &p[i..=j]
        } else {
            &p[i.min(j)..=i.min(j)]
        };
        if let (Some(&last), Some(&head)) = (out.last(), piece.first()) {
            if dist(last, head) < 1e-9 {
                out.pop();
                joined.pop();
            }
            let before = out.len();
            match arriving {
                Some(t) => out.extend(hermite(last, t, head, leaving)),
                None => out.extend(between(last, head)),
            }
            joined.resize(before, false);
            joined.resize(out.len(), true);
        }
        out.extend_from_slice(piece);
        joined.resize(out.len(), false);
        arriving = Some(direction(g, s, z, false));
    }
    if closed && out.len() > 2 {
        let (last, first) = (out[out.len() - 1], out[0]);
        if dist(last, first) < 1e-9 {
            out.pop();
            joined.pop();
        } else {
            out.extend(between(last, first));
            joined.resize(out.len(), true);
        }
    }
    (out, joined)
}

/// Points at most about 1 px apart on the cubic from `a` leaving along unit `ta` to
/// `b` arriving along unit `tb` (a straight line when both point along `b − a`), both
/// ends left out: a join through a crossing that keeps the lines' directions.
fn hermite(a: Px, ta: Px, b: Px, tb: Px) -> Vec<Px> {
    let d = dist(a, b);
    let ok = |t: Px| t[0].is_finite() && t[1].is_finite() && t[0].hypot(t[1]) > 0.5;
    if d == 0.0 || !ok(ta) || !ok(tb) {
        return between(a, b).collect();
    }
    let n = d.ceil().max(1.0) as usize;
    (1..n)
        .map(|k| {
            let t = k as f64 / n as f64;
            let (t2, t3) = (t * t, t * t * t);
            let (h00, h10, h01, h11) = (
                2.0 * t3 - 3.0 * t2 + 1.0,
                t3 - 2.0 * t2 + t,
                -2.0 * t3 + 3.0 * t2,
                t3 - t2,
            );
            [
                h00 * a[0] + h10 * d * ta[0] + h01 * b[0] + h11 * d * tb[0],
                h00 * a[1] + h10 * d * ta[1] + h01 * b[1] + h11 * d * tb[1],
            ]
        })
        .collect()
}

/// Gaussian smoothing along the polyline's points, `sigma` in points (≈ px); wraps on a
/// closed line, reflects about the end points on an open one (ends stay put).
pub(super) fn smooth(p: &[Px], closed: bool, sigma: f64) -> Vec<Px> {
    let n = p.len();
    if n < 3 || sigma <= 0.0 {
        return p.to_vec();
    }
    let reach = (3.0 * sigma).ceil() as isize;
    let w: Vec<f64> = (-reach..=reach)
        .map(|k| (-(k * k) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let ni = n as isize;
    let at = |i: isize| -> Px {
        if closed {
            p[i.rem_euclid(ni) as usize]
        } else if i < 0 {
            let q = p[((-i).min(ni - 1)) as usize];
            [2.0 * p[0][0] - q[0], 2.0 * p[0][1] - q[1]]
        } else if i >= ni {
            let q = p[((2 * (ni - 1) - i).max(0)) as usize];
            let e = p[n - 1];
            [2.0 * e[0] - q[0], 2.0 * e[1] - q[1]]
        } else {
            p[i as usize]
        }
    };
    (0..ni)
        .map(|i| {
            let (mut x, mut y, mut s) = (0.0, 0.0, 0.0);
            for (k, wk) in (-reach..=reach).zip(&w) {
                let q = at(i + k);
                x += q[0] * wk;
                y += q[1] * wk;
                s += wk;
            }
            [x / s, y / s]
        })
        .collect()
}

/// An open line's points within its end caps (half a line width and two pixels of each
/// end), where the cross-section is the cap's and not the line's, put on the curve fitted
/// through the points before them — across their principal axis a quadratic of the
/// distance along it, so a line ending in a corner keeps turning — evenly spaced from the
/// first point before the cap to where the end was along that axis. The fit is taken over
/// three line widths (30 pixels at least), or half that, a quarter, … down to one width
/// (ten pixels), the longest over which the quadratic leaves the points by at most
/// [`END_FIT_RMS_PX`]; where none fits (the line changes its turn within a few metres of
/// its end), the cap is left as it was. (A straight line through one width did as well on
/// lines ending on straights and straightened the last 2 m of a line ending in an R 6 m
/// turn; a quadratic always over three widths read the last 4 m of a course ending in
/// an R 5 m, 45° turn drawn 1–1.6 m wide at 0.2 m/px as R 10–12 m, −5 % on the lap. On
/// the maps of `examples/map_accuracy.rs`, which end on straights, all three do alike:
/// 237 of the 248 at ≤ 0.2 m/px within 0.5 %.)
pub(super) fn straighten_ends(p: &mut [Px], width_px: f64) {
    let cap = (0.5 * width_px + 2.0).ceil() as usize;
    let longest = (3.0 * width_px).max(30.0).ceil() as usize;
    let shortest = width_px.max(10.0).ceil() as usize;
    for from_end in [false, true] {
        if from_end {
            p.reverse();
        }
        let mut fit = longest;
        while fit >= shortest {
            if p.len() >= 2 * (cap + fit) {
                if let Some(curve) = EndCurve::fit(&p[cap..cap + fit]) {
                    if curve.rms_px <= END_FIT_RMS_PX {
                        let (u_cap, u_end) = (curve.along(&p[cap]), curve.along(&p[0]));
                        for (i, q) in p[..cap].iter_mut().enumerate() {
                            let u = u_cap + (u_end - u_cap) * (cap - i) as f64 / cap as f64;
                            *q = curve.at(u);
                        }
                        break;
                    }
                }
            }
            fit /= 2;
        }
        if from_end {
            p.reverse();
        }
    }
}

/// How far (RMS, px) the end curve of [`straighten_ends`] may leave the points it is
/// fitted to: centred points of a drawn line lie within a few tenths of a pixel of it.
const END_FIT_RMS_PX: f64 = 0.25;

/// A quadratic across the principal axis of some points, as a function of the distance
/// along it (least squares).
struct EndCurve {
    centre: Px,
    axis: Px,
    coef: [f64; 3],
    rms_px: f64,
}

impl EndCurve {
    fn fit(seg: &[Px]) -> Option<EndCurve> {
        let n = seg.len() as f64;
        let mx = seg.iter().map(|q| q[0]).sum::<f64>() / n;
        let my = seg.iter().map(|q| q[1]).sum::<f64>() / n;
        let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
        for q in seg {
            sxx += (q[0] - mx).powi(2);
            syy += (q[1] - my).powi(2);
            sxy += (q[0] - mx) * (q[1] - my);
        }
        let th = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        let mut curve = EndCurve {
            centre: [mx, my],
            axis: [th.cos(), th.sin()],
            coef: [0.0; 3],
            rms_px: 0.0,
        };
        // The normal equations of v = c0 + c1 u + c2 u².
        let (mut a, mut b) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
        for q in seg {
            let (u, v) = curve.frame(q);
            let pw = Vector3::new(1.0, u, u * u);
            a += pw * pw.transpose();
            b += pw * v;
        }
        let c = a.lu().solve(&b)?;
        curve.coef = [c[0], c[1], c[2]];
        let sq: f64 = seg
            .iter()
            .map(|q| {
                let (u, v) = curve.frame(q);
                (v - curve.across(u)).powi(2)
            })
            .sum();
        curve.rms_px = (sq / n).sqrt();
        curve.rms_px.is_finite().then_some(curve)
    }

    /// (along, across) the axis from the centre.
    fn frame(&self, q: &Px) -> (f64, f64) {
        let (x, y) = (q[0] - self.centre[0], q[1] - self.centre[1]);
        let [dx, dy] = self.axis;
        (x * dx + y * dy, -x * dy + y * dx)
    }

    fn along(&self, q: &Px) -> f64 {
        self.frame(q).0
    }

    fn across(&self, u: f64) -> f64 {
        self.coef[0] + self.coef[1] * u + self.coef[2] * u * u
    }

    fn at(&self, u: f64) -> Px {
        let v = self.across(u);
        let [dx, dy] = self.axis;
        [
            self.centre[0] + u * dx - v * dy,
            self.centre[1] + u * dy + v * dx,
        ]
    }
}

/// The line resampled to points `step_px` apart along it (linear between points).
pub(super) fn uniform(p: &[Px], closed: bool, step_px: f64) -> Vec<Px> {
    let mut path = p.to_vec();
    if closed && !p.is_empty() {
        path.push(p[0]);
    }
    let total: f64 = path.windows(2).map(|w| dist(w[0], w[1])).sum();
    if path.len() < 2 || !(total > 0.0 && total.is_finite()) {
        return p.to_vec();
    }
    let n = ((total / step_px).round() as usize).max(2);
    let step = total / n as f64;
    let count = if closed { n } else { n + 1 };
    let mut out = Vec::with_capacity(count);
    let (mut seg, mut seg_start) = (0usize, 0.0);
    for k in 0..count {
        let s = (k as f64 * step).min(total);
        while seg + 2 < path.len() && seg_start + dist(path[seg], path[seg + 1]) < s {
            seg_start += dist(path[seg], path[seg + 1]);
            seg += 1;
        }
        let (a, b) = (path[seg], path[seg + 1]);
        let l = dist(a, b);
        let t = if l > 0.0 {
            ((s - seg_start) / l).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push([a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]);
    }
    out
}

/// Gaussian smoothing "twiced" (2 G − G²): the staircase noise goes as with a Gaussian,
/// but a circle of radius R keeps it to O((σ/R)⁴) instead of shrinking by σ²/2R.
pub(super) fn smooth_twice(p: &[Px], closed: bool, sigma: f64) -> Vec<Px> {
    let g = smooth(p, closed, sigma);
    let gg = smooth(&g, closed, sigma);
    g.iter()
        .zip(&gg)
        .map(|(a, b)| [2.0 * a[0] - b[0], 2.0 * a[1] - b[1]])
        .collect()
}
