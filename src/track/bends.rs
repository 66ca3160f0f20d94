//! Track stage, after the straights and arcs (issue 13, item 1: "a fit of straights,
//! arcs and clothoids"; a departure from the thesis, whose tracks are exact): a bend
//! between two straights refitted on the measured points.
//!
//! A smoothed line spreads a short bend (3 m of R 15 m between two straights: a kink of
//! a slalom or a filleted polygon's shallow corner) over its smoothing's width, and the
//! runs cut from it ([`super::estimate::straights_and_arcs`]) keep its turning but not its
//! radius, or average it into a straight that turns: the car takes it near flat out,
//! and the lap comes out fast. The points themselves hold more: the straights either
//! side fix two lines, and where the corner between them is cut (its apex, R (sec θ/2 −
//! 1) from where they meet) sets its radius.
//!
//! 1. **A bend found** (a run between two straights): its radius is fitted to every pass's
//!    points near it (least squares, robust to a stray fix), its turning and its middle
//!    kept, and used where it fits them better than the run's radius by more than noise
//!    would and the points set it to a tenth ([`RADIUS_SHARE`]) — on clean logs
//!    ([`CLEAN_NOISE_M`]); under GPS noise the points seldom set it, and where they seem to
//!    the lap was measured to come out worse.
//! 2. **A bend lost** (a "straight" that turns by 3° or more, whose points a bend fits
//!    better than one circle): the vertex where two lines fit its points best, either
//!    side, and the widest radius the points allow there (they seldom set it, but the
//!    widest they allow is far tighter than the run's).

use super::surface::distances_along;
use super::Track;
use nalgebra::{Point2, Vector2};

/// A neighbour of a bend is a straight when its curvature is under this, 1/m (R 100 m),
/// and under [`STRAIGHT_SHARE`] of the bend's.
const STRAIGHT_1PM: f64 = 0.01;

/// See [`STRAIGHT_1PM`].
const STRAIGHT_SHARE: f64 = 0.25;

/// Least and most turning of a bend refitted, rad: under 2° there is nothing to cut; near
/// a hairpin's 180° the two lines are near parallel and meet far away.
const TURN_RAD: (f64, f64) = (0.035, 2.4);

/// How far along each straight its line is fitted, m at most.
const LINE_REACH_M: f64 = 20.0;

/// A straight's own curvature may bend its line away from the fitted one by this much
/// within its reach, m.
const LINE_SAG_M: f64 = 0.05;

/// Most a bend is widened, a share of its run's radius: smoothing spreads a bend, never
/// sharpens it, so the run's radius is near the widest the bend can be (a wider one was
/// noise: a draw of the noisy test below fitted 3 m of R 15 m, spread to R 60 m, at
/// R 114 m).
const WIDEN: f64 = 1.25;

/// Least radius a bend is refitted to, m (tighter than any car turns).
const MIN_RADIUS_M: f64 = 2.5;

/// A point further than this many noises (or a metre) from the line is not used.
const NEAR_NOISES: f64 = 5.0;

/// Residuals beyond this many noises count linearly (Huber), not squared.
const HUBER_NOISES: f64 = 2.5;

/// The refitted radius is used where it lowers the points' sum of squares by more than
/// this many noise variances (a likelihood-ratio test of one parameter).
const ACCEPT_NOISES2: f64 = 4.0;

/// The refitted radius is used only where the points set it to this share of itself
/// (its standard error): a short bend under noise of 0.3 m is not (3 m of R 15 m between
/// two straights, three laps of points 0.85 m apart: least squares put it anywhere from
/// 2.5 to 114 m over ten draws), and a radius drawn from that spread makes the lap worse
/// than the run's.
const RADIUS_SHARE: f64 = 0.1;

/// A radius is consistent with the points while its loss is within this many noise
/// variances of the least (χ² of one degree of freedom at 95 %).
const CONSISTENT_NOISES2: f64 = 3.84;

/// Bends found are refitted only where the noise is at most this, m: a clean log (1e-7°
/// rounding, 3 mm) or RTK. Above it the radius fit was measured to do harm: a logger's
/// rounding to 1e-6° (3 cm) is a staircase along the line, the same on every lap, that
/// biases it (21 of 48 clean circuits so rounded within 0.5 % of their lap, 25 without
/// it); under σ 0.3 m the few radii the points seemed to set made laps worse (a circuit
/// +1.84 → +3.59 %, an open course +0.50 → +0.67 %, 12 seeds).
const CLEAN_NOISE_M: f64 = 0.01;

/// A radius fitted within this share of the search's edges is not used (the least lies
/// beyond them).
const EDGE_SHARE: f64 = 1.05;

/// A straight's line is fitted from this share of its bend's run (and half a metre)
/// away from it: a fit's run is longer than its bend, so its ends lie on the straights.
/// At half the run a short straight at 5 Hz kept too few points for a line, and a clean
/// 5 Hz circuit stayed at −0.89 % (12 seeds: 47 of 48 clean circuits within 0.5 %, 48
/// at a tenth).
const LINE_MARGIN_SHARE: f64 = 0.1;

/// Least points on each straight's line (a clean 5 Hz log has three on a short one).
const MIN_POINTS: usize = 3;

/// Least length of the points a straight's line is fitted to, m.
const MIN_LINE_SPAN_M: f64 = 3.0;

/// A straight that turns by this much, rad (3°), over [`LOST_MIN_M`] or more, has a bend
/// averaged into it.
const LOST_TURN_RAD: f64 = 0.05;

/// See [`LOST_TURN_RAD`], m.
const LOST_MIN_M: f64 = 12.0;

/// Points this close to a lost bend's vertex are left out of the lines either side, m.
const LOST_GAP_M: f64 = 2.0;

/// Least length of each line either side of a lost bend, m.
const LOST_LINE_M: f64 = 3.0;

/// The vertex of a lost bend is sought every this many metres (about a coarse least
/// found at [`LOST_COARSE_STEPS`] steps along the run).
const LOST_STEP_M: f64 = 0.5;

/// See [`LOST_STEP_M`].
const LOST_COARSE_STEPS: f64 = 48.0;

/// A lost bend must fit its run's points better than one circle through them by this
/// many noise variances (two lines and a radius against a circle: two more parameters).
const LOST_ACCEPT_NOISES2: f64 = 8.0;

/// Least points near a bend.
const MIN_NEAR_POINTS: usize = 8;

/// One run of constant curvature: where it begins and ends along the track, m, and its
/// curvature, 1/m.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    from_m: f64,
    to_m: f64,
    k_1pm: f64,
}

impl Run {
    fn length_m(&self) -> f64 {
        self.to_m - self.from_m
    }
}

/// The runs of equal curvature of `track`'s elements; a circuit's run across its start
/// is one run (beginning before 0).
fn runs_of(track: &Track) -> Vec<Run> {
    let mut runs: Vec<Run> = Vec::new();
    for e in &track.elements {
        let from_m = e.end_distance_m - e.length_m;
        match runs.last_mut() {
            Some(r) if r.k_1pm == e.curvature_1pm => r.to_m = e.end_distance_m,
            _ => runs.push(Run {
                from_m,
                to_m: e.end_distance_m,
                k_1pm: e.curvature_1pm,
            }),
        }
    }
    if track.closed && runs.len() > 1 && runs[0].k_1pm == runs[runs.len() - 1].k_1pm {
        let last = runs.pop().expect("two or more");
        runs[0].from_m = last.from_m - track.length_m();
    }
    runs
}

/// A straight line: a point on it and its unit direction (the way the car drives).
#[derive(Debug, Clone, Copy)]
struct Line {
    at: Point2<f64>,
    dir: Vector2<f64>,
}

/// The total-least-squares line through `points`, pointing from the first to the last.
fn line_through(points: &[Point2<f64>]) -> Option<Line> {
    if points.len() < MIN_POINTS {
        return None;
    }
    let n = points.len() as f64;
    let c = points.iter().fold(Vector2::zeros(), |a, p| a + p.coords) / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in points {
        let d = p.coords - c;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
    }
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let mut dir = Vector2::new(angle.cos(), angle.sin());
    if dir.dot(&(points[points.len() - 1] - points[0])) < 0.0 {
        dir = -dir;
    }
    // (Points bunched in one place, as laps sampled at the same places are, set no
    // direction.)
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let u = (p.coords - c).dot(&dir);
            (lo.min(u), hi.max(u))
        });
    if hi - lo < MIN_LINE_SPAN_M {
        return None;
    }
    Some(Line {
        at: Point2::from(c),
        dir,
    })
}

/// [`line_through`] the points within `near_m` of the line through all of them (a stray
/// fix does not tilt a straight's line).
fn trimmed_line(points: &[Point2<f64>], near_m: f64) -> Option<Line> {
    let first = line_through(points)?;
    let kept: Vec<Point2<f64>> = points
        .iter()
        .filter(|p| cross(&first.dir, &(*p - first.at)).abs() <= near_m)
        .copied()
        .collect();
    line_through(&kept)
}

fn cross(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Two lines meeting at `vertex`, joined by an arc of any radius tangent to both: the
/// corner a bend between two straights is.
struct Corner {
    vertex: Point2<f64>,
    dir_in: Vector2<f64>,
    dir_out: Vector2<f64>,
    /// Signed turning from `dir_in` to `dir_out`, rad (left positive).
    turn_rad: f64,
}

impl Corner {
    fn new(a: Line, b: Line) -> Option<Corner> {
        let turn_rad = cross(&a.dir, &b.dir).atan2(a.dir.dot(&b.dir));
        let det = cross(&a.dir, &b.dir);
        if det.abs() < 1e-3 {
            return None;
        }
        // a.at + u a.dir = b.at + w b.dir
        let u = cross(&(b.at - a.at), &b.dir) / det;
        Some(Corner {
            vertex: a.at + a.dir * u,
            dir_in: a.dir,
            dir_out: b.dir,
            turn_rad,
        })
    }

    /// Distance from `p` to the corner filleted at `radius_m`, m.
    fn distance_m(&self, p: &Point2<f64>, radius_m: f64) -> f64 {
        let half = 0.5 * self.turn_rad.abs();
        let tangent_m = radius_m * half.tan();
        let pa = self.vertex - self.dir_in * tangent_m;
        let pb = self.vertex + self.dir_out * tangent_m;
        let side = self.turn_rad.signum();
        let normal_in = Vector2::new(-self.dir_in.y, self.dir_in.x) * side;
        let centre = pa + normal_in * radius_m;
        // Before the arc: the ray into `pa`; after it: the ray out of `pb`.
        let ray = |start: Point2<f64>, dir: Vector2<f64>, forward: bool| -> f64 {
            let t = (p - start).dot(&dir);
            if (t >= 0.0) == forward {
                cross(&dir, &(p - start)).abs()
            } else {
                (p - start).norm()
            }
        };
        let d_in = ray(pa, self.dir_in, false);
        let d_out = ray(pb, self.dir_out, true);
        let (ra, rp) = (pa - centre, p - centre);
        let phi = side * cross(&ra, &rp).atan2(ra.dot(&rp));
        let d_arc = if (0.0..=self.turn_rad.abs()).contains(&phi) {
            (rp.norm() - radius_m).abs()
        } else {
            f64::INFINITY
        };
        d_in.min(d_out).min(d_arc)
    }
}

/// Huber's loss of a residual `d` with threshold `c`.
fn huber(d: f64, c: f64) -> f64 {
    if d <= c {
        d * d
    } else {
        c * (2.0 * d - c)
    }
}

/// What [`refit_bends`] changed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Refitted {
    /// Bends between two straights given the radius the points put them at.
    pub radii: usize,
    /// Bends put back into straights that turned.
    pub lost: usize,
}

impl Refitted {
    /// A line for the user, `None` where nothing changed.
    pub fn note(&self) -> Option<String> {
        let plural = |n: usize| if n == 1 { "" } else { "s" };
        let mut parts = Vec::new();
        if self.radii > 0 {
            parts.push(format!(
                "{} bend{} between straights given the radius the points put {} at",
                self.radii,
                plural(self.radii),
                if self.radii == 1 { "it" } else { "them" }
            ));
        }
        if self.lost > 0 {
            parts.push(format!(
                "{} bend{} averaged into a straight put back where the points turn",
                self.lost,
                plural(self.lost)
            ));
        }
        (!parts.is_empty()).then(|| format!("smoothing auto: {}", parts.join("; ")))
    }
}

/// The measured points, each with where it lies along the track, in order of distance.
struct Along {
    points: Vec<(f64, Point2<f64>)>,
    closed: bool,
    total_m: f64,
    /// How many passes repeat each error: their count where the noise is the logger's
    /// rounding (a function of the place, the same on every lap), else 1. The points'
    /// information is that much less than their number says.
    repeat: f64,
}

impl Along {
    fn new(track: &Track, passes: &[&[Point2<f64>]], alike: bool) -> Along {
        let mut points: Vec<(f64, Point2<f64>)> = Vec::new();
        for pass in passes {
            for (d, p) in distances_along(track, pass).into_iter().zip(pass.iter()) {
                if let Some(d) = d {
                    points.push((d, *p));
                }
            }
        }
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        Along {
            points,
            closed: track.closed,
            total_m: track.length_m(),
            repeat: if alike {
                passes.len().max(1) as f64
            } else {
                1.0
            },
        }
    }

    /// The points between two distances (on a circuit, either may lie past its start or
    /// its end).
    fn between(&self, a_m: f64, b_m: f64) -> Vec<Point2<f64>> {
        let mut out = Vec::new();
        let mut take = |lo: f64, hi: f64| {
            let i = self.points.partition_point(|x| x.0 < lo);
            out.extend(
                self.points[i..]
                    .iter()
                    .take_while(|x| x.0 <= hi)
                    .map(|x| x.1),
            );
        };
        let shift = if self.closed {
            (a_m / self.total_m).floor() * self.total_m
        } else {
            0.0
        };
        let (a_m, b_m) = (a_m - shift, b_m - shift);
        take(a_m, b_m.min(self.total_m));
        if self.closed && b_m > self.total_m {
            take(0.0, b_m - self.total_m);
        }
        out
    }
}

/// What the points say of a corner's radius ([`fit_radius`]).
#[derive(Debug, Clone, Copy)]
struct RadiusFit {
    /// The least-squares radius, m.
    best_m: f64,
    /// The widest radius the points do not reject (its loss within [`CONSISTENT_NOISES2`]
    /// noise variances of the least), m.
    widest_m: f64,
    /// How much the least-squares radius lowers the loss from the one given, m² (over
    /// [`Along::repeat`]: per independent measurement).
    gain_m2: f64,
    /// The least-squares radius's standard error, m.
    sd_m: f64,
}

/// The radius that best fillets `corner` through `near` (Huber's loss), searched in
/// [`r_lo`, `r_hi`], against the radius `r_from`, for points of noise `noise_m` each
/// error repeated on `repeat` of them ([`Along::repeat`]); `None` with too few points or
/// no room.
fn fit_radius(
    corner: &Corner,
    near: &[Point2<f64>],
    (r_lo, r_hi): (f64, f64),
    r_from: f64,
    noise_m: f64,
    repeat: f64,
) -> Option<RadiusFit> {
    let c = HUBER_NOISES * noise_m;
    let cost = |r_m: f64| -> f64 {
        near.iter()
            .map(|p| huber(corner.distance_m(p, r_m), c))
            .sum()
    };
    if r_hi <= r_lo * 1.1 || near.len() < MIN_NEAR_POINTS {
        return None;
    }
    let steps = 48;
    let ln = |k: usize| (r_lo.ln() + (r_hi / r_lo).ln() * k as f64 / steps as f64).exp();
    let (mut best_k, mut best) = (0, f64::INFINITY);
    for k in 0..=steps {
        let v = cost(ln(k));
        if v < best {
            (best_k, best) = (k, v);
        }
    }
    // Golden-section search between the grid's neighbours of its least.
    let (mut lo, mut hi) = (ln(best_k.saturating_sub(1)), ln((best_k + 1).min(steps)));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..30 {
        let x1 = hi - g * (hi - lo);
        let x2 = lo + g * (hi - lo);
        if cost(x1) < cost(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    let best_m = 0.5 * (lo + hi);
    let least = cost(best_m);
    // How well the points set the radius: its standard error from the loss's curvature
    // at the least (the Fisher information of a sum of squares, S''/2σ²).
    let dr = 0.05 * best_m;
    let s2 = (cost(best_m + dr) - 2.0 * least + cost((best_m - dr).max(0.5 * r_lo))) / (dr * dr);
    let var_m2 = repeat * noise_m * noise_m;
    let sd_m = if s2 > 0.0 {
        (2.0 * var_m2 / s2).sqrt()
    } else {
        f64::INFINITY
    };
    // The widest consistent radius, by bisection on the loss beyond the least.
    let allowed = least + CONSISTENT_NOISES2 * var_m2;
    let widest_m = if cost(r_hi) <= allowed {
        r_hi
    } else {
        let (mut a, mut b) = (best_m, r_hi);
        for _ in 0..40 {
            let mid = 0.5 * (a + b);
            if cost(mid) <= allowed {
                a = mid;
            } else {
                b = mid;
            }
        }
        a
    };
    Some(RadiusFit {
        best_m,
        widest_m,
        gain_m2: (cost(r_from.clamp(r_lo, r_hi)) - least) / repeat,
        sd_m,
    })
}

/// A straight's reach for its line: half its length (it may have a bend at its other
/// end), no further than its own curvature keeps it within [`LINE_SAG_M`] of a line.
fn reach_m(r: &Run) -> f64 {
    let sag = if r.k_1pm == 0.0 {
        f64::INFINITY
    } else {
        (2.0 * LINE_SAG_M / r.k_1pm.abs()).sqrt()
    };
    (0.5 * r.length_m()).min(LINE_REACH_M).min(sag)
}

/// `track` (a line cut into straights and arcs) with each bend between two straights
/// refitted to the measured `passes` (in driving order, in the track's frame) whose
/// position noise is `noise_m` (on a clean log only, [`CLEAN_NOISE_M`]): its radius set
/// where the points put it, its turning and its middle kept, the straights either side
/// giving or taking its change of length at their own turning; and each "straight" that
/// turns (a bend the runs averaged into it) cut into two straights and the bend the
/// points put between them (see the module's doc). `alike`: the noise is a logger's
/// rounding, the same on every pass (its passes are not independent measurements). The
/// other runs, the total length and the positions are unchanged; with what changed.
pub fn refit_bends(
    track: &Track,
    passes: &[&[Point2<f64>]],
    noise_m: f64,
    alike: bool,
) -> (Track, Refitted) {
    if !(noise_m.is_finite() && noise_m > 0.0) || track.elements.len() < 8 {
        return (track.clone(), Refitted::default());
    }
    let along = Along::new(track, passes, alike);
    if along.points.len() < MIN_NEAR_POINTS {
        return (track.clone(), Refitted::default());
    }
    // (Bends found are refitted on clean points only: see [`CLEAN_NOISE_M`].)
    let (found, radii) = if noise_m > CLEAN_NOISE_M {
        (track.clone(), 0)
    } else {
        refit_found(track, &along, noise_m)
    };
    let (out, lost) = insert_lost(&found, &along, noise_m);
    (out, Refitted { radii, lost })
}

/// The runs laid again on `track` from their curvatures and lengths, from `from_m`.
fn relaid(track: &Track, from_m: f64, runs: &[(f64, f64)]) -> Track {
    let total_m = track.length_m();
    let mut starts: Vec<(f64, f64)> = Vec::with_capacity(runs.len());
    let mut at_m = from_m;
    for &(len, k) in runs {
        starts.push((at_m.rem_euclid(total_m.max(1e-9)), k));
        at_m += len;
    }
    if !track.closed {
        starts[0].0 = 0.0;
    }
    super::estimate::lay_runs(track, starts)
}

/// Each bend between two straights refitted (see [`refit_bends`]).
fn refit_found(track: &Track, along: &Along, noise_m: f64) -> (Track, usize) {
    let runs = runs_of(track);
    let m = runs.len();
    if m < 3 {
        return (track.clone(), 0);
    }
    let closed = track.closed;
    let near_m = (NEAR_NOISES * noise_m).max(1.0);
    // Each run's start and turning as refitted (a run ends where the next starts; a
    // circuit's last where the first starts, a lap on).
    let total_m = track.length_m();
    let mut starts_m: Vec<f64> = runs.iter().map(|r| r.from_m).collect();
    let turnings: Vec<f64> = runs.iter().map(|r| r.k_1pm * r.length_m()).collect();
    let length_of = |starts_m: &[f64], r: usize| -> f64 {
        if r + 1 < m {
            starts_m[r + 1] - starts_m[r]
        } else if closed {
            starts_m[0] + total_m - starts_m[r]
        } else {
            runs[r].to_m - starts_m[r]
        }
    };
    let mut changed = 0;
    for j in 0..m {
        if !closed && (j == 0 || j + 1 == m) {
            continue;
        }
        let (ia, ib) = ((j + m - 1) % m, (j + 1) % m);
        let (a, bend, b) = (runs[ia], runs[j], runs[ib]);
        let turn_rad = bend.k_1pm * bend.length_m();
        let straight = |r: &Run| {
            r.k_1pm.abs() <= STRAIGHT_1PM && r.k_1pm.abs() <= STRAIGHT_SHARE * bend.k_1pm.abs()
        };
        if !(TURN_RAD.0..=TURN_RAD.1).contains(&turn_rad.abs()) || !straight(&a) || !straight(&b) {
            continue;
        }
        let (reach_a, reach_b) = (reach_m(&a), reach_m(&b));
        // (The straights' lines from beyond a margin: the bend may be longer than its run.)
        let margin_m = LINE_MARGIN_SHARE * bend.length_m() + 0.5;
        if reach_a <= margin_m + 1.0 || reach_b <= margin_m + 1.0 {
            continue;
        }
        let (Some(line_a), Some(line_b)) = (
            trimmed_line(
                &along.between(bend.from_m - reach_a, bend.from_m - margin_m),
                near_m,
            ),
            trimmed_line(
                &along.between(bend.to_m + margin_m, bend.to_m + reach_b),
                near_m,
            ),
        ) else {
            continue;
        };
        let Some(corner) = Corner::new(line_a, line_b) else {
            continue;
        };
        // The lines must turn the way the run does, by about as much.
        if !(0.5..=2.0).contains(&(corner.turn_rad / turn_rad)) {
            continue;
        }
        let radius_m = 1.0 / bend.k_1pm.abs();
        let near: Vec<Point2<f64>> = along
            .between(bend.from_m - reach_a, bend.to_m + reach_b)
            .into_iter()
            .filter(|p| corner.distance_m(p, radius_m) <= near_m)
            .collect();
        // Radii whose tangent points stay within both reaches.
        let half_tan = (0.5 * corner.turn_rad.abs()).tan();
        let r_hi = ((reach_a.min(reach_b) - 0.5) / half_tan).min(WIDEN * radius_m);
        let Some(fit) = fit_radius(
            &corner,
            &near,
            (MIN_RADIUS_M, r_hi),
            radius_m,
            noise_m,
            along.repeat,
        ) else {
            continue;
        };
        // (A least on the edge of the search is the search's, not the points'.)
        let on_edge = fit.best_m < EDGE_SHARE * MIN_RADIUS_M || fit.best_m > r_hi / EDGE_SHARE;
        if fit.gain_m2 <= ACCEPT_NOISES2 * noise_m * noise_m
            || fit.sd_m > RADIUS_SHARE * fit.best_m
            || on_edge
        {
            continue;
        }
        // The new length at the run's turning, about its middle; the straights either
        // side give or take half each (a bend longer than they allow is left alone).
        let give_m = 0.5 * (fit.best_m * turn_rad.abs() - bend.length_m());
        if length_of(&starts_m, ia) - give_m < 0.5 || length_of(&starts_m, ib) - give_m < 0.5 {
            continue;
        }
        starts_m[j] -= give_m;
        starts_m[ib] += give_m;
        changed += 1;
    }
    if changed == 0 {
        return (track.clone(), 0);
    }
    // Each run keeps its turning over its new length (a straight's small curvature too).
    let runs_now: Vec<(f64, f64)> = (0..m)
        .map(|r| {
            let len = length_of(&starts_m, r);
            let k = if runs[r].k_1pm == 0.0 {
                0.0
            } else {
                turnings[r] / len.max(1e-9)
            };
            (len, k)
        })
        .collect();
    (relaid(track, starts_m[0], &runs_now), changed)
}

/// Each "straight" that turns by more than [`LOST_TURN_RAD`] over at least
/// [`LOST_MIN_M`] cut into two straights and the bend between them (see [`refit_bends`]):
/// where the two lines fitted to its points either side of a vertex fit best, that
/// vertex, and the radius the points put there.
fn insert_lost(track: &Track, along: &Along, noise_m: f64) -> (Track, usize) {
    let runs = runs_of(track);
    let m = runs.len();
    if m < 2 {
        return (track.clone(), 0);
    }
    let near_m = (NEAR_NOISES * noise_m).max(1.0);
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(m + 4);
    let mut changed = 0;
    for run in &runs {
        let turn_rad = run.k_1pm * run.length_m();
        let keep = (run.length_m(), run.k_1pm);
        let lost = run.k_1pm.abs() <= STRAIGHT_1PM
            && turn_rad.abs() >= LOST_TURN_RAD
            && run.length_m() >= LOST_MIN_M;
        let split = lost
            .then(|| lost_bend(run, along, noise_m, near_m))
            .flatten();
        match split {
            Some((at_m, r_m)) => {
                let arc_m = r_m * turn_rad.abs();
                let before_m = at_m - 0.5 * arc_m - run.from_m;
                let after_m = run.to_m - (at_m + 0.5 * arc_m);
                if before_m < 0.5 || after_m < 0.5 {
                    out.push(keep);
                    continue;
                }
                out.extend([(before_m, 0.0), (arc_m, turn_rad / arc_m), (after_m, 0.0)]);
                changed += 1;
            }
            None => out.push(keep),
        }
    }
    if changed == 0 {
        return (track.clone(), 0);
    }
    (relaid(track, runs[0].from_m, &out), changed)
}

/// Where along `run` (a straight that turns) its bend lies and its radius, m; `None`
/// where its points show no bend the fit can place.
fn lost_bend(run: &Run, along: &Along, noise_m: f64, near_m: f64) -> Option<(f64, f64)> {
    let turn_rad = run.k_1pm * run.length_m();
    let gap_m = LOST_GAP_M;
    let (lo_m, hi_m) = (
        run.from_m + gap_m + LOST_LINE_M,
        run.to_m - gap_m - LOST_LINE_M,
    );
    if hi_m <= lo_m {
        return None;
    }
    // The vertex where two lines, one each side of it, fit the points best.
    let squares = |pts: &[Point2<f64>], l: &Line| -> f64 {
        pts.iter().map(|p| cross(&l.dir, &(p - l.at)).powi(2)).sum()
    };
    let search = |lo_m: f64, hi_m: f64, step_m: f64, best: &mut Option<(f64, f64, Line, Line)>| {
        let steps = ((hi_m - lo_m) / step_m).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let u = lo_m + (hi_m - lo_m) * k as f64 / steps as f64;
            let (pa, pb) = (
                along.between(run.from_m, u - gap_m),
                along.between(u + gap_m, run.to_m),
            );
            let (Some(a), Some(b)) = (line_through(&pa), line_through(&pb)) else {
                continue;
            };
            let v = squares(&pa, &a) + squares(&pb, &b);
            if best.as_ref().is_none_or(|x| v < x.1) {
                *best = Some((u, v, a, b));
            }
        }
    };
    // Coarse, then fine about the coarse least (a long run is not searched at every
    // half metre).
    let coarse_m = ((hi_m - lo_m) / LOST_COARSE_STEPS).max(LOST_STEP_M);
    let mut best = None;
    search(lo_m, hi_m, coarse_m, &mut best);
    if coarse_m > LOST_STEP_M {
        let u = best.as_ref()?.0;
        search(
            (u - coarse_m).max(lo_m),
            (u + coarse_m).min(hi_m),
            LOST_STEP_M,
            &mut best,
        );
    }
    let (at_m, _, a, b) = best?;
    let corner = Corner::new(a, b)?;
    if !(0.5..=2.0).contains(&(corner.turn_rad / turn_rad)) {
        return None;
    }
    let near: Vec<Point2<f64>> = along
        .between(run.from_m, run.to_m)
        .into_iter()
        .filter(|p| corner.distance_m(p, 1.0 / run.k_1pm.abs().max(1e-6)) <= near_m)
        .collect();
    // The widest fillet the run holds is its turning spread over it.
    let half_tan = (0.5 * corner.turn_rad.abs()).tan();
    let room_m = (at_m - run.from_m).min(run.to_m - at_m) - 0.5;
    let r_hi = room_m / half_tan;
    let fit = fit_radius(
        &corner,
        &near,
        (MIN_RADIUS_M, r_hi),
        r_hi,
        noise_m,
        along.repeat,
    )?;
    // (Its radius is often not set by the points — a 12° bend under σ 0.3 m fits as well
    // at R 2.5 m as at 40 — but the widest radius they allow is far tighter than the
    // run's: the bend is put at that, the fast side of what the points allow.)
    if !(fit.gain_m2 > ACCEPT_NOISES2 * noise_m * noise_m && fit.widest_m < r_hi) {
        return None;
    }
    // A true sweeper fits its own arc: the bend must fit the points better than one
    // circle through them, by more than its two more parameters would by chance.
    let all = along.between(run.from_m, run.to_m);
    let c = HUBER_NOISES * noise_m;
    let split: f64 = all
        .iter()
        .map(|p| huber(corner.distance_m(p, fit.widest_m), c))
        .sum();
    let arc: f64 = circle_through(&all)
        .map(|(centre, r_m)| {
            all.iter()
                .map(|p| huber(((p - centre).norm() - r_m).abs(), c))
                .sum()
        })
        .unwrap_or(f64::INFINITY);
    let var_m2 = along.repeat * noise_m * noise_m;
    ((arc - split) / along.repeat > LOST_ACCEPT_NOISES2 * noise_m * noise_m && var_m2 > 0.0)
        .then_some((at_m, fit.widest_m))
}

/// The least-squares circle through `points` (Kåsa's algebraic fit, about their centroid):
/// its centre and radius; `None` for fewer than three points or points on a line.
fn circle_through(points: &[Point2<f64>]) -> Option<(Point2<f64>, f64)> {
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let c = points.iter().fold(Vector2::zeros(), |a, p| a + p.coords) / n;
    // x² + y² + D x + E y + F = 0 about the centroid, by the normal equations.
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for p in points {
        let d = p.coords - c;
        let row = nalgebra::Vector3::new(d.x, d.y, 1.0);
        ata += row * row.transpose();
        atb += row * -(d.x * d.x + d.y * d.y);
    }
    let sol = ata.lu().solve(&atb)?;
    let (cx, cy) = (-0.5 * sol[0], -0.5 * sol[1]);
    let r2 = cx * cx + cy * cy - sol[2];
    (r2.is_finite() && r2 > 0.0).then(|| (Point2::new(cx + c.x, cy + c.y), r2.sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::generate::{Piece, TrackSpec, Turn};

    fn spec(pieces: Vec<Piece>) -> TrackSpec {
        TrackSpec {
            name: "t".into(),
            closed: false,
            piece: pieces,
            points_m: None,
        }
    }

    fn kink(radius_m: f64, angle_deg: f64) -> TrackSpec {
        let arc_m = radius_m * angle_deg.to_radians();
        spec(vec![
            Piece::Straight { length_m: 40.0 },
            Piece::Arc {
                radius_m,
                angle_deg,
                turn: Turn::Left,
            },
            Piece::Straight {
                length_m: 40.0 + 10.0 - arc_m,
            },
        ])
    }

    /// The bend's radius (1 / the largest curvature), m.
    fn tightest_m(t: &Track) -> f64 {
        1.0 / t
            .elements
            .iter()
            .map(|e| e.curvature_1pm.abs())
            .fold(0.0, f64::max)
    }

    /// Total turning of a track, rad.
    fn turning_rad(t: &Track) -> f64 {
        t.elements
            .iter()
            .map(|e| e.curvature_1pm * e.length_m)
            .sum()
    }

    /// The turning of 3 m of R 15 m, rad.
    const KINK_TURN_RAD: f64 = 3.0 / 15.0;

    /// The points (every 0.5 m) of 3 m of R 15 m at 40 m between two straights, and a line
    /// through them whose runs are `runs` (start, curvature), as a fit's runs would be.
    fn kink_and_runs(runs: Vec<(f64, f64)>) -> (Vec<Point2<f64>>, Track) {
        let truth = kink(15.0, KINK_TURN_RAD.to_degrees());
        let model = crate::track::estimate::lay_runs(&truth.track(0.5).unwrap(), runs);
        (truth.points(0.5).unwrap(), model)
    }

    #[test]
    fn a_spread_kink_gets_its_radius_back_from_clean_points() {
        // The truth: 3 m of R 15 m. The line: the same turning spread over 12 m.
        let (points, spread) =
            kink_and_runs(vec![(0.0, 0.0), (35.5, KINK_TURN_RAD / 12.0), (47.5, 0.0)]);
        let (fixed, refitted) = refit_bends(&spread, &[&points], 0.005, false);
        let r = tightest_m(&fixed);
        assert!((r - 15.0).abs() < 0.5, "R {r:.2} m");
        assert_eq!(refitted, Refitted { radii: 1, lost: 0 });
        assert!((fixed.length_m() - spread.length_m()).abs() < 1e-9);
    }

    #[test]
    fn a_spread_corner_across_a_circuits_start_gets_its_radius_back() {
        // A square of R 5 m corners whose first corner is cut by the start line.
        let corner = |deg: f64| Piece::Arc {
            radius_m: 5.0,
            angle_deg: deg,
            turn: Turn::Left,
        };
        let side = Piece::Straight { length_m: 30.0 };
        let mut pieces = vec![corner(45.0)];
        for _ in 0..3 {
            pieces.extend([side.clone(), corner(90.0)]);
        }
        pieces.extend([side, corner(45.0)]);
        let truth = TrackSpec {
            closed: true,
            ..spec(pieces)
        };
        let exact = truth.track(0.5).unwrap();
        let total_m = exact.length_m();
        let arc_m = 5.0 * std::f64::consts::FRAC_PI_2;
        let k = 1.0 / 5.0;
        // The first corner spread to R 8 m (its turning kept), the others exact.
        let wide_m = 8.0 * std::f64::consts::FRAC_PI_2;
        let mut starts = vec![(0.0, 1.0 / 8.0), (0.5 * wide_m, 0.0)];
        let mut at_m = 0.5 * arc_m + 30.0;
        for _ in 0..3 {
            starts.push((at_m, k));
            starts.push((at_m + arc_m, 0.0));
            at_m += arc_m + 30.0;
        }
        starts.push((total_m - 0.5 * wide_m, 1.0 / 8.0));
        let model = crate::track::estimate::lay_runs(&exact, starts);
        let points = truth.points(0.5).unwrap();
        let fixed = refit_bends(&model, &[&points], 0.005, false).0;
        let at_start = fixed.elements[0].curvature_1pm;
        assert!(
            (1.0 / at_start - 5.0).abs() < 0.25,
            "R {:.2} m",
            1.0 / at_start
        );
        // The other corners were right and stay so; the turning is kept.
        assert!((turning_rad(&fixed) - turning_rad(&model)).abs() < 1e-6);
        assert!((tightest_m(&fixed) - 5.0).abs() < 0.25);
        // The other corners stay where they were (their middles a side and a corner
        // apart), and so does the refitted one's (the start).
        let middles: Vec<f64> = {
            let mut out = Vec::new();
            let mut run: Option<(f64, f64)> = None;
            for e in &fixed.elements {
                let from = e.end_distance_m - e.length_m;
                match (&mut run, e.curvature_1pm > 0.15) {
                    (Some(r), true) => r.1 = e.end_distance_m,
                    (None, true) => run = Some((from, e.end_distance_m)),
                    (Some(r), false) => {
                        out.push(0.5 * (r.0 + r.1));
                        run = None;
                    }
                    (None, false) => {}
                }
            }
            out
        };
        // (The first, cut by the start line, is its second half: 0 to 3.93 m.)
        assert!((middles[0] - 0.25 * arc_m).abs() < 0.1, "{middles:?}");
        for (c, &x) in middles[1..4].iter().enumerate() {
            let want = (c + 1) as f64 * (arc_m + 30.0);
            assert!(
                (x - want).abs() < 0.05,
                "corner {} at {x:.2} m, not {want:.2}",
                c + 1
            );
        }
    }

    #[test]
    fn a_true_sweeper_is_not_taken_for_a_bend_in_a_straight() {
        // 60 m of R 150 m between two straights: a "straight" that turns 23°, but its
        // points lie on one circle.
        let truth = spec(vec![
            Piece::Straight { length_m: 30.0 },
            Piece::Arc {
                radius_m: 150.0,
                angle_deg: (60.0f64 / 150.0).to_degrees(),
                turn: Turn::Left,
            },
            Piece::Straight { length_m: 30.0 },
        ]);
        let model = crate::track::estimate::lay_runs(
            &truth.track(0.5).unwrap(),
            vec![(0.0, 0.0), (30.0, 1.0 / 150.0), (90.0, 0.0)],
        );
        let points = truth.points(0.5).unwrap();
        for noise_m in [0.005, 0.05] {
            let (fixed, refitted) = refit_bends(&model, &[&points], noise_m, false);
            assert_eq!(refitted, Refitted::default(), "noise {noise_m} m");
            assert_eq!(fixed, model);
        }
    }

    #[test]
    fn a_stray_fix_on_a_straight_does_not_tilt_its_line() {
        let (mut points, spread) =
            kink_and_runs(vec![(0.0, 0.0), (35.5, KINK_TURN_RAD / 12.0), (47.5, 0.0)]);
        points[40].y += 4.0; // 20 m along the first straight
        let (fixed, _) = refit_bends(&spread, &[&points], 0.005, false);
        let r = tightest_m(&fixed);
        assert!((r - 15.0).abs() < 0.5, "R {r:.2} m");
    }

    #[test]
    fn straights_with_a_little_curvature_keep_their_turning() {
        let (points, model) = kink_and_runs(vec![
            (0.0, 0.0008),
            (35.5, KINK_TURN_RAD / 12.0),
            (47.5, 0.0008),
        ]);
        let (fixed, refitted) = refit_bends(&model, &[&points], 0.005, false);
        assert_eq!(refitted.radii, 1);
        // (Within the slivers `lay_runs` leaves uncut, 1 mm at each step of curvature;
        // the straights keeping their curvature over a new length moved it by 7e-3 rad.)
        let moved = (turning_rad(&fixed) - turning_rad(&model)).abs();
        assert!(moved < 2e-4, "{moved:e} rad");
    }

    #[test]
    fn a_short_bend_under_gps_noise_is_left_as_the_runs_put_it() {
        // 3 m of R 15 m, three laps of points 0.85 m apart, σ 0.3 m per axis: the
        // points do not set its radius (least squares put it anywhere from 2.5 to 114 m
        // over ten draws), and a radius drawn from that spread is worse than the run's.
        let mut state: u64 = 12345;
        let mut uniform = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut gauss = move || {
            let (a, b) = (uniform().max(1e-12), uniform());
            (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
        };
        let (_, spread) =
            kink_and_runs(vec![(0.0, 0.0), (35.5, KINK_TURN_RAD / 12.0), (47.5, 0.0)]);
        let clean = kink(15.0, KINK_TURN_RAD.to_degrees()).points(0.85).unwrap();
        for _ in 0..20 {
            let passes: Vec<Vec<Point2<f64>>> = (0..3)
                .map(|_| {
                    clean
                        .iter()
                        .map(|p| p + Vector2::new(0.3 * gauss(), 0.3 * gauss()))
                        .collect()
                })
                .collect();
            let refs: Vec<&[Point2<f64>]> = passes.iter().map(Vec::as_slice).collect();
            let fixed = refit_bends(&spread, &refs, 0.3, false).0;
            assert!(fixed == spread, "refitted to R {:.1} m", tightest_m(&fixed));
        }
    }

    #[test]
    fn a_bend_averaged_into_a_straight_is_put_back_where_the_points_turn() {
        // The truth: 3 m of R 15 m at 40 m. The runs: its turning spread over 40 m of
        // "straight" (R 200 m), as a smoothed line's runs leave a short bend. At 2 cm of
        // noise (over a clean log's, so not refitted as a bend found) it is put back at
        // the widest radius the points allow: wider than the truth, far tighter than 200 m.
        let (points, spread) =
            kink_and_runs(vec![(0.0, 0.0), (20.0, KINK_TURN_RAD / 40.0), (60.0, 0.0)]);
        let (fixed, refitted) = refit_bends(&spread, &[&points], 0.02, false);
        let r = tightest_m(&fixed);
        assert!((15.0..22.0).contains(&r), "R {r:.2} m");
        assert_eq!(refitted, Refitted { radii: 0, lost: 1 });
        assert_eq!(
            refitted.note().as_deref(),
            Some("smoothing auto: 1 bend averaged into a straight put back where the points turn")
        );
        // Where: the tight elements lie about the bend's middle, 41.5 m.
        let tight: Vec<f64> = fixed
            .elements
            .iter()
            .filter(|e| e.curvature_1pm > 0.5 / 22.0)
            .map(|e| e.end_distance_m - 0.5 * e.length_m)
            .collect();
        let middle_m = 0.5 * (tight[0] + tight[tight.len() - 1]);
        assert!((middle_m - 41.5).abs() < 1.0, "at {middle_m:.2} m");
        assert!((turning_rad(&fixed) - KINK_TURN_RAD).abs() < 1e-6);
        assert!((fixed.length_m() - spread.length_m()).abs() < 1e-9);
        // On a clean log (5 mm) the same run is a bend found between two straights, and
        // gets the radius the points put it at.
        let (fixed, refitted) = refit_bends(&spread, &[&points], 0.005, false);
        let r = tightest_m(&fixed);
        assert!((r / 15.0 - 1.0).abs() < 0.05, "R {r:.2} m");
        assert_eq!(refitted, Refitted { radii: 1, lost: 0 });
    }
}
