//! Course-map images → ordered centre line → track (thesis §2.6.2): images rendered from
//! known geometry, then the TUM race-line plots and an FSAE autocross map.
//!
//! Rendered images use 0.1 m/px. The full path is the caller's: pixels → metres with y
//! flipped (`y_m = (height − y_px) · scale`), then `source::build` with 0.5 m elements and
//! 0.15 m (1.5 px) Gaussian smoothing, the width that removes the pixel staircase
//! without rounding corners.

use crate::common::Rng;
use lapsim::track::raster::{extract, Extraction, Image, RasterOptions};
use lapsim::track::source::{build, Built, Geometry, Processing, TrackSource};
use nalgebra::Point2;
use std::f64::consts::PI;
use std::path::Path;

const SCALE_M_PER_PX: f64 = 0.1;
const ELEMENT_M: f64 = 0.5;
const SMOOTHING_M: f64 = 0.15;
const RED: [u8; 3] = [230, 20, 20];

// ---------------------------------------------------------------- geometry in metres

/// A piece of a course: a straight or an arc (radius, signed angle: left positive).
#[derive(Clone, Copy, Debug)]
enum Piece {
    Straight(f64),
    Arc(f64, f64),
}

/// An arc as laid down: centre, radius, start angle about the centre, signed sweep.
#[derive(Clone, Copy, Debug)]
struct Turn {
    centre: [f64; 2],
    radius_m: f64,
    from_rad: f64,
    sweep_rad: f64,
}

/// A course in metres (x east, y north): densely sampled points and its arcs.
struct Course {
    pts: Vec<[f64; 2]>,
    turns: Vec<Turn>,
    length_m: f64,
    closed: bool,
}

fn lay(start: [f64; 2], heading_rad: f64, pieces: &[Piece], closed: bool) -> Course {
    let (mut p, mut h) = (start, heading_rad);
    let mut pts = vec![p];
    let mut turns = Vec::new();
    let mut length_m = 0.0;
    let step = 0.02;
    for &piece in pieces {
        match piece {
            Piece::Straight(l) => {
                let n = (l / step).ceil() as usize;
                let q = p;
                for k in 1..=n {
                    let s = l * k as f64 / n as f64;
                    pts.push([q[0] + s * h.cos(), q[1] + s * h.sin()]);
                }
                p = *pts.last().unwrap();
                length_m += l;
            }
            Piece::Arc(r, a) => {
                let side = a.signum();
                let c = [p[0] - side * r * h.sin(), p[1] + side * r * h.cos()];
                let from = (p[1] - c[1]).atan2(p[0] - c[0]);
                let n = (r * a.abs() / step).ceil() as usize;
                for k in 1..=n {
                    let t = from + a * k as f64 / n as f64;
                    pts.push([c[0] + r * t.cos(), c[1] + r * t.sin()]);
                }
                turns.push(Turn {
                    centre: c,
                    radius_m: r,
                    from_rad: from,
                    sweep_rad: a,
                });
                p = *pts.last().unwrap();
                h += a;
                length_m += r * a.abs();
            }
        }
    }
    Course {
        pts,
        turns,
        length_m,
        closed,
    }
}

fn circle(r: f64) -> Course {
    lay([0.0, 0.0], 0.0, &[Piece::Arc(r, 2.0 * PI)], true)
}

fn oval(straight: f64, r: f64) -> Course {
    use Piece::*;
    lay(
        [0.0, 0.0],
        0.0,
        &[
            Straight(straight),
            Arc(r, PI),
            Straight(straight),
            Arc(r, PI),
        ],
        true,
    )
}

/// Two circles joined by straights that cross at 2θ in the middle: a closed figure 8.
fn figure_eight(r: f64, theta: f64) -> Course {
    use Piece::*;
    let c = r / theta.sin();
    let half = c * theta.cos();
    lay(
        [0.0, 0.0],
        theta,
        &[
            Straight(half),
            Arc(r, -(PI + 2.0 * theta)),
            Straight(2.0 * half),
            Arc(r, PI + 2.0 * theta),
            Straight(half),
        ],
        true,
    )
}

/// An open course that crosses itself: east, a 270° left loop, then south across.
fn crossing_open() -> Course {
    use Piece::*;
    lay(
        [0.0, 0.0],
        0.0,
        &[Straight(50.0), Arc(15.0, 1.5 * PI), Straight(50.0)],
        false,
    )
}

/// A random open course of straights and arcs heading roughly east (so it never
/// crosses itself), from a seeded generator.
fn random_open(seed: u64) -> Course {
    let mut rng = Rng::new(seed);
    let mut pieces = vec![Piece::Straight(rng.range(5.0, 15.0))];
    let mut h: f64 = 0.0;
    for _ in 0..8 {
        let r = rng.range(12.0, 35.0);
        let mut a = rng.range(40.0, 110.0).to_radians();
        if h > 0.0 || (h == 0.0 && rng.below(2) == 0) {
            a = -a;
        }
        a = (h + a).clamp(-1.4, 1.4) - h;
        if a.abs() > 0.3 {
            pieces.push(Piece::Arc(r, a));
            h += a;
        }
        pieces.push(Piece::Straight(rng.range(5.0, 25.0)));
    }
    lay([0.0, 0.0], 0.0, &pieces, false)
}

// ---------------------------------------------------------------- the test rasteriser

struct Canvas {
    width: usize,
    height: usize,
    rgba: Vec<u8>,
    /// Pixel → metres: x_m = x_px · s + x0, y_m = (height − y_px) · s + y0.
    origin_m: [f64; 2],
}

impl Canvas {
    /// White, with a 2 px grey grid every `grid_px` (0: none).
    fn new(width: usize, height: usize, grid_px: usize) -> Canvas {
        let mut rgba = vec![255u8; width * height * 4];
        if grid_px > 0 {
            for y in 0..height {
                for x in 0..width {
                    if x % grid_px < 2 || y % grid_px < 2 {
                        let i = (y * width + x) * 4;
                        rgba[i..i + 3].copy_from_slice(&[176, 176, 176]);
                    }
                }
            }
        }
        Canvas {
            width,
            height,
            rgba,
            origin_m: [0.0, 0.0],
        }
    }

    /// A canvas holding `course` with `margin_px` around it.
    fn around(course: &Course, margin_px: f64) -> Canvas {
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for p in &course.pts {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let w = ((hi[0] - lo[0]) / SCALE_M_PER_PX + 2.0 * margin_px).ceil() as usize;
        let h = ((hi[1] - lo[1]) / SCALE_M_PER_PX + 2.0 * margin_px).ceil() as usize;
        let mut c = Canvas::new(w, h, 50);
        c.origin_m = [
            lo[0] - margin_px * SCALE_M_PER_PX,
            lo[1] - margin_px * SCALE_M_PER_PX,
        ];
        c
    }

    fn to_px(&self, p: [f64; 2]) -> [f64; 2] {
        [
            (p[0] - self.origin_m[0]) / SCALE_M_PER_PX,
            self.height as f64 - (p[1] - self.origin_m[1]) / SCALE_M_PER_PX,
        ]
    }

    fn to_m(&self, p: Point2<f64>) -> Point2<f64> {
        Point2::new(
            p.x * SCALE_M_PER_PX + self.origin_m[0],
            (self.height as f64 - p.y) * SCALE_M_PER_PX + self.origin_m[1],
        )
    }

    /// Stamp discs `width_px` wide along a polyline given in metres (anti-aliased from
    /// 3 px up; a 1 px line is drawn hard so that it stays connected).
    fn line_m(&mut self, pts_m: &[[f64; 2]], width_px: f64, colour: [u8; 3]) {
        let px: Vec<[f64; 2]> = pts_m.iter().map(|&p| self.to_px(p)).collect();
        self.line_px(&px, width_px, colour);
    }

    fn line_px(&mut self, px: &[[f64; 2]], width_px: f64, colour: [u8; 3]) {
        let r = width_px / 2.0;
        let mut cover = vec![0f32; self.width * self.height];
        for w in px.windows(2) {
            let (a, b) = (w[0], w[1]);
            let x0 = (a[0].min(b[0]) - r - 2.0).floor().max(0.0) as usize;
            let x1 = ((a[0].max(b[0]) + r + 2.0).ceil() as usize).min(self.width);
            let y0 = (a[1].min(b[1]) - r - 2.0).floor().max(0.0) as usize;
            let y1 = ((a[1].max(b[1]) + r + 2.0).ceil() as usize).min(self.height);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let l2 = (dx * dx + dy * dy).max(1e-12);
            for y in y0..y1 {
                for x in x0..x1 {
                    let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                    let t = (((cx - a[0]) * dx + (cy - a[1]) * dy) / l2).clamp(0.0, 1.0);
                    let d = (cx - a[0] - t * dx).hypot(cy - a[1] - t * dy);
                    let c = if width_px < 2.0 {
                        if d <= 0.5 {
                            1.0
                        } else {
                            0.0
                        }
                    } else {
                        (r + 0.5 - d).clamp(0.0, 1.0)
                    };
                    let k = y * self.width + x;
                    cover[k] = cover[k].max(c as f32);
                }
            }
        }
        for (k, &c) in cover.iter().enumerate() {
            if c > 0.0 {
                for (v, &want) in self.rgba[k * 4..k * 4 + 3].iter_mut().zip(&colour) {
                    *v = (*v as f32 * (1.0 - c) + want as f32 * c).round() as u8;
                }
            }
        }
    }

    /// A filled rectangle (an icon, a flag, a letter).
    fn rect(&mut self, x: usize, y: usize, w: usize, h: usize, colour: [u8; 3]) {
        for yy in y..(y + h).min(self.height) {
            for xx in x..(x + w).min(self.width) {
                let i = (yy * self.width + xx) * 4;
                self.rgba[i..i + 3].copy_from_slice(&colour);
            }
        }
    }

    fn image(&self) -> Image<'_> {
        Image {
            width: self.width,
            height: self.height,
            rgba: &self.rgba,
        }
    }
}

fn render(course: &Course, width_px: f64) -> Canvas {
    let mut c = Canvas::around(course, 40.0 + width_px);
    c.line_m(&course.pts, width_px, RED);
    c
}

// ---------------------------------------------------------------- the full path

fn to_track(canvas: &Canvas, ex: &Extraction) -> Built {
    let pts: Vec<Point2<f64>> = ex.points_px.iter().map(|&p| canvas.to_m(p)).collect();
    build(
        TrackSource {
            name: "image".into(),
            geometry: Geometry::Points(pts),
            closed: Some(ex.closed),
            log: None,
            notes: ex.notes.clone(),
            position_noise_m: None,
            surface: None,
        },
        &Processing {
            element_length_m: ELEMENT_M,
            smoothing: lapsim::track::source::Smoothing::Gaussian {
                sigma_m: SMOOTHING_M,
            },
            closed: None,
        },
    )
    .expect("the extracted line builds")
}

fn opts() -> RasterOptions {
    RasterOptions::new(RED)
}

/// Median radius over the middle half of each turn, relative error; and the extracted
/// and built lines free of jumps and folds.
fn check_geometry(label: &str, course: &Course, canvas: &Canvas, ex: &Extraction) -> Built {
    assert_eq!(ex.closed, course.closed, "{label}: closed");
    // The ordered pixels: small steps, never turning back.
    let p = &ex.points_px;
    for w in p.windows(2) {
        let d = (w[1] - w[0]).norm();
        assert!(d <= 3.0, "{label}: a {d:.1} px jump at {:?}", w[0]);
    }
    for w in p.windows(3) {
        let (u, v) = (w[1] - w[0], w[2] - w[1]);
        assert!(
            u.dot(&v) > 0.0,
            "{label}: the line turns back at {:?}",
            w[1]
        );
    }
    let built = to_track(canvas, ex);
    let t = &built.track;
    let err_len = (t.length_m() - course.length_m) / course.length_m;
    assert!(
        err_len.abs() < 0.01,
        "{label}: length {:.2} m, true {:.2} m ({:+.2} %)",
        t.length_m(),
        course.length_m,
        100.0 * err_len
    );
    let pts = &built.points_m;
    let n = pts.len();
    let steps = if t.closed { n } else { n - 1 };
    for i in 0..steps {
        let d = (pts[(i + 1) % n] - pts[i]).norm();
        assert!(d <= 2.0 * ELEMENT_M, "{label}: a {d:.2} m step at {i}");
    }
    let max_turn_deg = (0..t.elements.len().saturating_sub(1))
        .map(|e| {
            let a = t.element_start(e);
            let b = t.elements[e].end;
            let c = t.elements[e + 1].end;
            let (u, v) = (b - a, c - b);
            (u.dot(&v) / (u.norm() * v.norm()))
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees()
        })
        .fold(0.0, f64::max);
    assert!(
        max_turn_deg < 10.0,
        "{label}: {max_turn_deg:.1}° between two elements"
    );
    let mut worst = 0.0f64;
    for turn in &course.turns {
        let mut radii: Vec<f64> = t
            .elements
            .iter()
            .filter(|e| {
                let d = [e.end.x - turn.centre[0], e.end.y - turn.centre[1]];
                if (d[0].hypot(d[1]) - turn.radius_m).abs() > 0.05 * turn.radius_m {
                    return false;
                }
                let phi = d[1].atan2(d[0]);
                let along = ((phi - turn.from_rad) * turn.sweep_rad.signum()).rem_euclid(2.0 * PI);
                let span = turn.sweep_rad.abs();
                along >= 0.25 * span && along <= 0.75 * span
            })
            .map(|e| e.radius_m())
            .collect();
        assert!(radii.len() >= 5, "{label}: turn {turn:?} not found");
        radii.sort_by(f64::total_cmp);
        let median = radii[radii.len() / 2];
        let err = (median - turn.radius_m) / turn.radius_m;
        assert!(
            err.abs() < 0.02,
            "{label}: radius {median:.2} m, true {:.2} m ({:+.2} %)",
            turn.radius_m,
            100.0 * err
        );
        worst = worst.max(err.abs());
    }
    eprintln!(
        "{label}: length {:+.2} %, worst turn radius {:.2} %, {} px wide",
        100.0 * err_len,
        100.0 * worst,
        ex.line_width_px.round()
    );
    built
}

fn signed_area(p: &[Point2<f64>]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        / 2.0
}

// ---------------------------------------------------------------- rendered cases

#[test]
fn raster_circles_of_every_line_width_keep_length_and_radius() {
    let course = circle(25.0);
    for width in [1.0, 3.0, 7.0, 15.0] {
        let canvas = render(&course, width);
        let ex = extract(&canvas.image(), &opts()).unwrap();
        let built = check_geometry(&format!("circle {width} px"), &course, &canvas, &ex);
        // Default start: the leftmost point (the circle is flat there: within 2 m of
        // (−25, 25)), anticlockwise as drawn.
        let s = built.points_m[0];
        assert!((s - Point2::new(-25.0, 25.0)).norm() < 2.0, "start {s}");
        assert!(signed_area(&built.points_m) > 0.0, "anticlockwise");
    }
}

#[test]
fn raster_oval_on_a_grid_is_closed_and_keeps_its_turns() {
    let course = oval(60.0, 20.0);
    for width in [1.0, 3.0, 7.0, 15.0] {
        let canvas = render(&course, width);
        let ex = extract(&canvas.image(), &opts()).unwrap();
        check_geometry(&format!("oval {width} px"), &course, &canvas, &ex);
        assert!(ex.notes.is_empty(), "{:?}", ex.notes);
    }
}

#[test]
fn raster_random_open_courses_start_at_the_left_end() {
    for (seed, width) in [(1u64, 1.0), (2, 3.0), (3, 7.0), (4, 15.0)] {
        let course = random_open(seed);
        let canvas = render(&course, width);
        let ex = extract(&canvas.image(), &opts()).unwrap();
        let label = format!("random course {seed}, {width} px");
        let built = check_geometry(&label, &course, &canvas, &ex);
        let (first, last) = (built.points_m[0], built.points_m[built.points_m.len() - 1]);
        let (a, b) = (course.pts[0], course.pts[course.pts.len() - 1]);
        let tol = 0.1 * width + 0.5;
        assert!(
            (first - Point2::new(a[0], a[1])).norm() < tol,
            "{label}: starts at {first}, not {a:?}"
        );
        assert!(
            (last - Point2::new(b[0], b[1])).norm() < tol,
            "{label}: ends at {last}, not {b:?}"
        );
    }
}

#[test]
fn raster_walks_straight_through_crossings() {
    let eight = figure_eight(20.0, 40f64.to_radians());
    for width in [3.0, 9.0] {
        let canvas = render(&eight, width);
        let ex = extract(&canvas.image(), &opts()).unwrap();
        check_geometry(&format!("figure 8, {width} px"), &eight, &canvas, &ex);
    }
    let alpha = crossing_open();
    for width in [3.0, 9.0] {
        let canvas = render(&alpha, width);
        let ex = extract(&canvas.image(), &opts()).unwrap();
        check_geometry(
            &format!("crossing course, {width} px"),
            &alpha,
            &canvas,
            &ex,
        );
    }
}

#[test]
fn raster_bridges_a_small_gap() {
    let course = circle(25.0);
    let mut canvas = Canvas::around(&course, 50.0);
    // Leave out 1.2 m (12 px) of the circle at the top.
    let gap: Vec<[f64; 2]> = course.pts.clone();
    let keep: Vec<[f64; 2]> = gap
        .iter()
        .copied()
        .filter(|p| {
            let a = (p[1] - course.turns[0].centre[1]).atan2(p[0] - course.turns[0].centre[0]);
            (a - PI / 2.0).abs() * 25.0 > 0.6
        })
        .collect();
    // The points run anticlockwise from the bottom; split at the gap so no segment spans it.
    let split = keep
        .windows(2)
        .position(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) > 0.5)
        .unwrap();
    canvas.line_m(&keep[..=split], 7.0, RED);
    canvas.line_m(&keep[split + 1..], 7.0, RED);
    let ex = extract(&canvas.image(), &opts()).unwrap();
    assert!(
        ex.notes.iter().any(|n| n.starts_with("bridged a")),
        "{:?}",
        ex.notes
    );
    check_geometry("circle with a gap", &course, &canvas, &ex);
}

#[test]
fn raster_drops_icons_specks_and_text_in_the_track_colour() {
    let course = oval(60.0, 20.0);
    let mut canvas = render(&course, 7.0);
    // Flags, a legend block, letters and specks, all in the track colour, off the line.
    let (w, h) = (canvas.width, canvas.height);
    canvas.rect(10, 10, 24, 16, RED);
    canvas.rect(w - 40, 8, 18, 26, RED);
    canvas.rect(w / 2 - 30, h / 2 - 10, 60, 20, RED);
    for k in 0..6 {
        canvas.rect(w / 2 - 60 + 12 * k, h / 2 + 30, 3, 9, RED);
    }
    for k in 0..10 {
        canvas.rect(30 + 37 * k, h - 12, 2, 2, RED);
    }
    let ex = extract(&canvas.image(), &opts()).unwrap();
    let note = ex.notes.iter().find(|n| n.starts_with("dropped")).cloned();
    let note = note.unwrap_or_else(|| panic!("no note: {:?}", ex.notes));
    assert!(note.contains("specks") && note.contains("blobs"), "{note}");
    check_geometry("oval with icons", &course, &canvas, &ex);
}

#[test]
fn raster_start_and_reverse_are_respected() {
    let course = oval(60.0, 20.0);
    let canvas = render(&course, 5.0);
    // Start at the middle of the bottom straight (30, 0) m.
    let at = canvas.to_px([30.0, 0.0]);
    let fwd = extract(
        &canvas.image(),
        &RasterOptions {
            start_px: Some(at),
            ..opts()
        },
    )
    .unwrap();
    let rev = extract(
        &canvas.image(),
        &RasterOptions {
            start_px: Some(at),
            reverse: true,
            ..opts()
        },
    )
    .unwrap();
    for ex in [&fwd, &rev] {
        let s = canvas.to_m(ex.points_px[0]);
        assert!((s - Point2::new(30.0, 0.0)).norm() < 0.3, "start {s}");
    }
    let (a, b) = (to_track(&canvas, &fwd), to_track(&canvas, &rev));
    assert!(signed_area(&a.points_m) > 0.0 && signed_area(&b.points_m) < 0.0);
    // Driving east along the bottom straight, then the reverse drives west.
    assert!(a.points_m[10].x > a.points_m[0].x + 4.0);
    assert!(b.points_m[10].x < b.points_m[0].x - 4.0);
    assert!((a.track.length_m() - b.track.length_m()).abs() < 0.01 * a.track.length_m());

    // An open course starts at the end nearest start_px; reverse drives it backwards.
    let open = random_open(7);
    let canvas = render(&open, 5.0);
    let far = open.pts[open.pts.len() - 1];
    let from_far = extract(
        &canvas.image(),
        &RasterOptions {
            start_px: Some(canvas.to_px([far[0] + 1.0, far[1]])),
            ..opts()
        },
    )
    .unwrap();
    let s = canvas.to_m(from_far.points_px[0]);
    assert!((s - Point2::new(far[0], far[1])).norm() < 1.0, "{s}");
    let reversed = extract(
        &canvas.image(),
        &RasterOptions {
            reverse: true,
            ..opts()
        },
    )
    .unwrap();
    let s = canvas.to_m(reversed.points_px[0]);
    assert!((s - Point2::new(far[0], far[1])).norm() < 1.0, "{s}");
    // Forcing open cuts a circuit at its start; forcing closed joins an open course.
    let forced = extract(
        &render(&circle(25.0), 5.0).image(),
        &RasterOptions {
            closed: Some(false),
            ..opts()
        },
    )
    .unwrap();
    assert!(!forced.closed);
    assert!(
        extract(
            &canvas.image(),
            &RasterOptions {
                closed: Some(true),
                ..opts()
            }
        )
        .unwrap()
        .closed
    );
}

// ---------------------------------------------------------------- real maps

use crate::common::shared_data as data;

fn decode(path: &Path) -> (usize, usize, Vec<u8>) {
    let img = image::open(path).expect("decodes").to_rgba8();
    (img.width() as usize, img.height() as usize, img.into_raw())
}

fn csv_points(path: &Path) -> Vec<Point2<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|s| s.trim().parse().unwrap()).collect();
            Point2::new(v[0], v[1])
        })
        .collect()
}

fn closed_length(p: &[Point2<f64>]) -> f64 {
    (0..p.len())
        .map(|i| (p[(i + 1) % p.len()] - p[i]).norm())
        .sum()
}

/// Distance from `q` to the closed polyline `p`.
fn to_polyline(q: Point2<f64>, p: &[Point2<f64>]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            let ab = b - a;
            let t = ((q - a).dot(&ab) / ab.norm_squared().max(1e-12)).clamp(0.0, 1.0);
            (q - (a + ab * t)).norm()
        })
        .fold(f64::MAX, f64::min)
}

/// The TUM race-line plots: red line, the grid at known east/north values. Scales read
/// from the grid: each grey grid line is 3 px wide (its middle pixel's centre is the
/// tick), checked against the tick labels in the picture.
#[test]
#[ignore = "needs ../shared/data"]
fn raster_tum_race_lines_match_their_csv() {
    // (name, x of one vertical grid line px, its east m, y of one horizontal grid line
    //  px, its north m, metres per pixel).
    // Spielberg: ticks every 200 m east at columns 716…2461 (349 px apart), every 100 m
    //   north at rows 277…1673 (174.5 px): 0.573066 m/px; column 716 is −800 m, row 277
    //   is 700 m.
    // Monza: every 500 m at columns 498…2423 (320.83 px) and rows 435…1718 (320.75 px):
    //   1.55844 m/px; column 1139 is 0 m east, row 1077 is 500 m north.
    // Brands Hatch: every 200 m at columns 470…2530 (294.29 px) and rows 404…1581
    //   (294.25 px): 0.67961 m/px; column 1353 is 0 m east, row 404 is 0 m north.
    let cases = [
        ("Spielberg", 716.0, -800.0, 277.0, 700.0, 200.0 / 349.0),
        ("Monza", 1139.0, 0.0, 1077.0, 500.0, 500.0 / 320.83),
        ("BrandsHatch", 1353.0, 0.0, 404.0, 0.0, 200.0 / 294.29),
    ];
    for (name, gx, gx_m, gy, gy_m, scale) in cases {
        let png = data(&format!(
            "tumftm-racetrack-database/racelines/{name}_raceline.png"
        ));
        let csv = csv_points(&png.with_file_name(format!("{name}.csv")));
        let truth_m = closed_length(&csv);
        let (w, h, rgba) = decode(&png);
        let img = Image {
            width: w,
            height: h,
            rgba: &rgba,
        };
        let ex = extract(&img, &RasterOptions::new([255, 0, 0])).unwrap();
        assert!(ex.closed, "{name}: a circuit ({:?})", ex.notes);
        // Pixel centres: column gx spans gx..gx+1, so the tick is at gx + 0.5.
        let to_m = |p: Point2<f64>| {
            Point2::new(
                gx_m + (p.x - gx - 0.5) * scale,
                gy_m - (p.y - gy - 0.5) * scale,
            )
        };
        let built = build(
            TrackSource {
                name: name.into(),
                geometry: Geometry::Points(ex.points_px.iter().map(|&p| to_m(p)).collect()),
                closed: Some(true),
                log: None,
                notes: vec![],
                position_noise_m: None,
                surface: None,
            },
            &Processing {
                element_length_m: ELEMENT_M,
                smoothing: lapsim::track::source::Smoothing::Gaussian {
                    sigma_m: 1.5 * scale,
                },
                closed: None,
            },
        )
        .unwrap();
        let len = built.track.length_m();
        let err = (len - truth_m) / truth_m;
        // Where the line is: every 20th built point near the CSV race line.
        let off: Vec<f64> = built
            .points_m
            .iter()
            .step_by(20)
            .map(|&q| to_polyline(q, &csv))
            .collect();
        let mean_off = off.iter().sum::<f64>() / off.len() as f64;
        let max_off = off.iter().copied().fold(0.0, f64::max);
        eprintln!(
            "{name}: {len:.0} m from the image, {truth_m:.0} m in the CSV ({:+.2} %), \
             {:.1} m mean / {max_off:.1} m max off the CSV line; notes {:?}",
            100.0 * err,
            mean_off,
            ex.notes
        );
        assert!(err.abs() < 0.02, "{name}: {len:.0} m vs {truth_m:.0} m");
        assert!(mean_off < 2.0 && max_off < 10.0, "{name}: off the line");
    }
}

/// An FSAE autocross map: thick red course on a grid, red/yellow flag icons, a pink
/// entry/exit lane. The `<--1400'-->` label sits on an arrow only 147 px long, which
/// read as a scale bar would make the course over 11 km; it gives the map's full width
/// (1909 px = 1400 ft = 426.7 m, 0.2235 m/px), which makes it an ordinary autocross.
#[test]
#[ignore = "needs ../shared/data"]
fn raster_fsae_autocross_map_is_one_course() {
    let png = data("wazzu-racing-lapsim/Data/Track_Images/autocross.png");
    let (w, h, rgba) = decode(&png);
    let img = Image {
        width: w,
        height: h,
        rgba: &rgba,
    };
    let ex = extract(&img, &RasterOptions::new([233, 0, 0])).unwrap();
    let scale = 1400.0 * 0.3048 / w as f64;
    let pts: Vec<Point2<f64>> = ex
        .points_px
        .iter()
        .map(|p| Point2::new(p.x * scale, (h as f64 - p.y) * scale))
        .collect();
    let built = build(
        TrackSource {
            name: "autocross".into(),
            geometry: Geometry::Points(pts),
            closed: Some(ex.closed),
            log: None,
            notes: vec![],
            position_noise_m: None,
            surface: None,
        },
        &Processing {
            element_length_m: ELEMENT_M,
            smoothing: lapsim::track::source::Smoothing::Gaussian {
                sigma_m: 1.5 * scale,
            },
            closed: None,
        },
    )
    .unwrap();
    let len = built.track.length_m();
    eprintln!(
        "autocross: {len:.0} m, {} points, {} px wide, closed {}; notes {:?}",
        ex.points_px.len(),
        ex.line_width_px.round(),
        ex.closed,
        ex.notes
    );
    assert!(!ex.closed, "an autocross is open");
    assert!(
        ex.notes.iter().any(|n| n.contains("blob")),
        "flags dropped: {:?}",
        ex.notes
    );
    // Measured 775 m (the thesis gives about 800 m for its FSAE autocross).
    assert!((700.0..1500.0).contains(&len), "{len:.0} m");
    // One course from the start (top left, by the green flag) to the finish (bottom left).
    let (s, f) = (ex.points_px[0], ex.points_px[ex.points_px.len() - 1]);
    assert!(s.x < 260.0 && s.y < 120.0, "start {s}");
    assert!(f.x < 450.0 && f.y > 150.0, "finish {f}");
}

// ---------------------------------------------------------------- drawn maps, full import

use crate::map_fixture::{course_map_styled, MapStyle, MapText};
use lapsim::input::png_map;
use lapsim::input::sidecar::Found;
use lapsim::track::generate::{Piece as SpecPiece, TrackSpec, Turn as SpecTurn};

const SWEEP_TEXT: MapText<'static> = MapText {
    title: "test map",
    name: "test map",
    png_file: "test.png",
    source: "tests/integration/raster.rs",
    drawn_by: "tests/integration/raster.rs",
};

fn spec_arc(radius_m: f64, angle_deg: f64) -> SpecPiece {
    SpecPiece::Arc {
        radius_m,
        angle_deg: angle_deg.abs(),
        turn: if angle_deg > 0.0 {
            SpecTurn::Left
        } else {
            SpecTurn::Right
        },
    }
}

fn spec_straight(length_m: f64) -> SpecPiece {
    SpecPiece::Straight { length_m }
}

/// A random FSAE-like open course in a 70 m box: straights of 5–25 m, arcs of R 4.6–20 m
/// turning 30–150°, never within 6 m of itself away from its own neighbourhood.
fn fsae_like(seed: u64) -> TrackSpec {
    let mut rng = Rng::new(seed);
    loop {
        let mut piece = vec![spec_straight(rng.range(8.0, 20.0))];
        for _ in 0..6 {
            let r = rng.range(4.6, 20.0);
            let a = rng.range(30.0, 150.0) * if rng.below(2) == 0 { 1.0 } else { -1.0 };
            piece.push(spec_arc(r, a));
            piece.push(spec_straight(rng.range(5.0, 25.0)));
        }
        let spec = TrackSpec {
            name: format!("fsae-like {seed}"),
            closed: false,
            piece,
            points_m: None,
        };
        let p = spec.points(1.0).unwrap();
        let span = |f: fn(&Point2<f64>) -> f64| {
            let v: Vec<f64> = p.iter().map(f).collect();
            v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min)
        };
        let touching = (0..p.len()).any(|i| (i + 25..p.len()).any(|j| (p[i] - p[j]).norm() < 6.0));
        if span(|q| q.x) < 70.0 && span(|q| q.y) < 70.0 && !touching {
            return spec;
        }
    }
}

/// The course drawn as a map and imported as `lapsim run --track map.png --scale S
/// --track-color '#D62728' --start-px X,Y` would: all else default.
fn drawn_and_imported(
    spec: &TrackSpec,
    scale: f64,
    width_px: f64,
    anti_aliased: bool,
) -> lapsim::input::tracks::Loaded {
    let style = MapStyle {
        scale_m_per_px: Some(scale),
        line_width_px: width_px,
        anti_aliased,
    };
    let map = course_map_styled(spec, &SWEEP_TEXT, &style).unwrap();
    let opts = map.import_options(scale);
    png_map::from_bytes(Path::new("map.png"), &map.png, &opts, &Found::default()).unwrap()
}

fn lap_s(track: &lapsim::track::Track) -> f64 {
    lapsim::simulate(
        &crate::common::my20(),
        track,
        &lapsim::RunOptions::default(),
    )
    .unwrap()
    .summary
    .lap_time_s
}

/// The tightest radius within 3 m (six elements) of either end of an open course, m.
fn tightest_end_radius_m(track: &lapsim::track::Track) -> f64 {
    let (k, n) = (6, track.elements.len());
    track.elements[..k]
        .iter()
        .chain(&track.elements[n - k..])
        .map(|e| e.radius_m().abs())
        .fold(f64::INFINITY, f64::min)
}

fn exact(spec: &TrackSpec) -> lapsim::track::Track {
    spec.track(lapsim::DEFAULT_ELEMENT_LENGTH_M).unwrap()
}

/// Issue 13's targets at 0.1 m/px: lap within 0.5 % of the exact pieces' (the same
/// solver on both; held at 0.3 %), length within 0.3 %, no hook at the ends; hard and anti-aliased
/// edges, with the map's grid, labels, start gate and finish in other colours.
#[test]
fn drawn_maps_lap_like_the_pieces_they_are_drawn_from() {
    let spec = fsae_like(3);
    let truth = exact(&spec);
    let t_truth = lap_s(&truth);
    let mut noise = Vec::new();
    for anti_aliased in [false, true] {
        let loaded = drawn_and_imported(&spec, 0.1, 8.0, anti_aliased);
        let track = &loaded.built.track;
        let label = format!("{}, anti-aliased {anti_aliased}", spec.name);
        let t = lap_s(track);
        // Against the exact pieces (elements cut at their joins) both edges are within
        // 0.3 % with the steps of curvature put back (1.2-1.3 % fast before straights and
        // arcs): issue 13's 0.5 %, held at what the extraction does.
        assert!(
            crate::common::rel(t, t_truth) < 0.003,
            "{label}: lap {t:.3} s, pieces {t_truth:.3} s"
        );
        assert!(
            crate::common::rel(track.length_m(), truth.length_m()) < 0.003,
            "{label}: {:.2} m, pieces {:.2} m",
            track.length_m(),
            truth.length_m()
        );
        // No hook: the pieces start and end on straights; nothing tighter than the
        // tightest arc within 3 m of either end.
        let end_r = tightest_end_radius_m(track);
        assert!(end_r > 20.0, "{label}: R {end_r:.1} m at an end");
        // The geometry error bar (issue 13, item 5) covers the true error and, on a map
        // this good, is under 1 % of the lap.
        let fit = loaded.built.fit.as_ref().expect("a map has an error bar");
        let bar = lapsim::geometry_error_s(
            &crate::common::my20(),
            fit,
            t,
            &lapsim::RunOptions::default(),
        )
        .expect("its twin is drivable");
        assert!(
            bar >= (t - t_truth).abs() && bar < 0.01 * t,
            "{label}: bar {bar:.3} s, error {:+.3} s",
            t - t_truth
        );
        noise.push(
            loaded
                .source
                .position_noise_m
                .expect("a map sets its noise"),
        );
    }
    // A hard edge's mid-points are quantised to the pixel; an anti-aliased one's are finer.
    assert!(noise[0] > noise[1], "{noise:?}");
    assert!(noise.iter().all(|&s| s > 0.0 && s < 0.3 * 0.1), "{noise:?}");
}

/// A line drawn thick ends in a round cap, where a cross-section is the cap's and not the
/// line's: on this course (`random 5003` of `examples/map_accuracy.rs`), drawn 1–1.5 m wide
/// at 0.05 m/px, the skeleton's end veered across the cap, the centring left the last
/// points up to 5 px to one side, and the smoothing, which keeps the end point, bent them
/// into a hook (R 5.8 m in the last 2 m of a 23 m straight: +2.4 % on the lap). The ends
/// stay straight, and the lap is within issue 13's 0.5 %.
#[test]
fn a_thick_line_ending_on_a_straight_does_not_hook_in_its_end_cap() {
    let pieces: [(f64, f64); 21] = [
        (0.0, 11.438),
        (7.769, -58.716),
        (0.0, 28.479),
        (23.848, -76.459),
        (0.0, 23.537),
        (14.508, -66.805),
        (0.0, 14.611),
        (6.486, -118.828),
        (0.0, 5.272),
        (16.082, 56.395),
        (0.0, 7.646),
        (13.612, 70.888),
        (0.0, 6.349),
        (5.299, 48.159),
        (0.0, 5.923),
        (6.727, 40.039),
        (0.0, 12.078),
        (8.430, 49.759),
        (0.0, 6.138),
        (9.544, -59.649),
        (0.0, 23.339),
    ];
    let spec = TrackSpec {
        name: "thick ends".into(),
        closed: false,
        piece: pieces
            .iter()
            .map(|&(radius_m, x)| {
                if radius_m == 0.0 {
                    spec_straight(x)
                } else {
                    spec_arc(radius_m, x)
                }
            })
            .collect(),
        points_m: None,
    };
    let t_truth = lap_s(&exact(&spec));
    for width_px in [20.0, 30.0] {
        let loaded = drawn_and_imported(&spec, 0.05, width_px, false);
        let track = &loaded.built.track;
        let end_r = tightest_end_radius_m(track);
        let t = lap_s(track);
        assert!(end_r > 50.0, "{width_px} px: R {end_r:.1} m at an end");
        assert!(
            crate::common::rel(t, t_truth) < 0.005,
            "{width_px} px: lap {t:.3} s, pieces {t_truth:.3} s"
        );
    }
}

/// The end cap's points are put on a quadratic through the points before them, not on a
/// straight line: a course that ends in a corner keeps turning to its end (a straight
/// line there read the last 2 m of an R 6 m turn drawn 1–1.5 m wide at 0.05 m/px as R 15
/// and R 37 m). And where the quadratic does not fit the points before the cap (a 4 m
/// corner ending the course, drawn 1–1.6 m wide at 0.2 m/px), the cap is left alone: put
/// on a quadratic through 6 m, mostly of the straight before the corner, that corner read
/// R 10–12 m and the lap was 4.4–5.5 % fast (it is 0.8–2.7 % fast without any change of
/// the cap: the corner's 4 m is under three blurs).
#[test]
fn a_thick_line_ending_in_a_corner_keeps_turning_to_its_end() {
    let short = TrackSpec {
        name: "short corner end".into(),
        closed: false,
        piece: vec![
            spec_straight(20.0),
            spec_arc(8.0, 100.0),
            spec_straight(15.0),
            spec_arc(5.0, 45.0),
        ],
        points_m: None,
    };
    let t_truth = lap_s(&exact(&short));
    for width_px in [5.0, 8.0] {
        for anti_aliased in [false, true] {
            let t = lap_s(
                &drawn_and_imported(&short, 0.2, width_px, anti_aliased)
                    .built
                    .track,
            );
            assert!(
                crate::common::rel(t, t_truth) < 0.03,
                "{width_px} px, anti-aliased {anti_aliased}: lap {t:.3} s, pieces {t_truth:.3} s"
            );
        }
    }
    let spec = TrackSpec {
        name: "corner end".into(),
        closed: false,
        piece: vec![
            spec_straight(20.0),
            spec_arc(8.0, 100.0),
            spec_straight(15.0),
            spec_arc(6.0, 90.0),
        ],
        points_m: None,
    };
    for width_px in [20.0, 30.0] {
        let loaded = drawn_and_imported(&spec, 0.05, width_px, false);
        let track = &loaded.built.track;
        let n = track.elements.len();
        for e in &track.elements[n - 6..] {
            assert!(
                (e.radius_m().abs() / 6.0 - 1.0).abs() < 0.1,
                "{width_px} px: R {:.1} m at {:.1} m of {:.1} m",
                e.radius_m(),
                e.end_distance_m,
                track.length_m()
            );
        }
    }
}

/// A course that crosses itself at 25° keeps the whole loop beyond the crossing (the
/// walk goes straight through, twice) and says so in a note.
#[test]
fn a_shallow_crossing_is_driven_straight_through() {
    let spec = TrackSpec {
        name: "crossing at 25°".into(),
        closed: false,
        piece: vec![
            spec_straight(60.0),
            spec_arc(12.0, 335.0),
            spec_straight(50.0),
        ],
        points_m: None,
    };
    let truth = exact(&spec);
    let loaded = drawn_and_imported(&spec, 0.1, 6.0, true);
    let track = &loaded.built.track;
    assert!(
        crate::common::rel(track.length_m(), truth.length_m()) < 0.003,
        "{:.2} m, pieces {:.2} m; notes {:?}",
        track.length_m(),
        truth.length_m(),
        loaded.source.notes
    );
    // The lap within issue 13's 0.5 % for maps at 0.1 m/px (it reads 0.41 % fast; 1 % was
    // held before straights and arcs; the join through the crossing is a cubic between
    // where the lines part).
    let (t, t_truth) = (lap_s(track), lap_s(&truth));
    assert!(
        crate::common::rel(t, t_truth) < 0.005,
        "lap {t:.3} s, pieces {t_truth:.3} s"
    );
    assert!(
        loaded
            .source
            .notes
            .iter()
            .any(|n| n.contains("straight through 1 crossing")),
        "{:?}",
        loaded.source.notes
    );
    assert!(
        !loaded.source.notes.iter().any(|n| n.contains("left out")),
        "{:?}",
        loaded.source.notes
    );
}
