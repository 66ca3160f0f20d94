//! How close a course map's lap comes to the track it was drawn from: courses of known
//! geometry (random FSAE-like open courses, ovals down to R 4.6 m, a figure-eight, a
//! shallow crossing, the shipped autocross) drawn by the fixture `tests/common/course_map.rs` at
//! several scales, line widths and edge types (with its grid, text and cones), imported
//! at the default settings (only the scale and the line colour given, as
//! `lapsim run --track map.png --scale S --track-color '#D62728' --start-px X,Y` does), and compared with
//! the same solver on the exact pieces: lap time, length and tightest radius.
//!
//! ```sh
//! cargo run --release --example map_accuracy            # the whole sweep
//! cargo run --release --example map_accuracy -- quick   # a few maps
//! # only random courses, 12 a scale, from seeds the sweep does not use:
//! MAP_SEEDS=12 MAP_SEED_OFFSET=100 cargo run --release --example map_accuracy -- random
//! ```
//!
//! Prints one row per map and a summary per scale against the targets (issue 13: lap
//! within 1 %, 0.5 % at ≤ 0.2 m/px; tightest radius within 5 %; length within 0.3 %),
//! with the geometry error bar `lapsim run` reports and how many maps it covers.

use lapsim::input::png_map;
use lapsim::input::sidecar::Found;
use lapsim::input::TrackOptions;
#[path = "../tests/common/course_map.rs"]
mod course_map;

use course_map::{course_map_styled, MapStyle, MapText};
use lapsim::track::generate::{Piece, TrackSpec, Turn};
use lapsim::track::Track;
use std::path::Path;

const TEXT: MapText<'static> = MapText {
    title: "Accuracy sweep",
    name: "sweep",
    png_file: "sweep.png",
    source: "examples/map_accuracy.rs",
    drawn_by: "examples/map_accuracy.rs",
};

/// SplitMix64.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn straight(length_m: f64) -> Piece {
    Piece::Straight { length_m }
}

fn arc(radius_m: f64, angle_deg: f64) -> Piece {
    Piece::Arc {
        radius_m,
        angle_deg: angle_deg.abs(),
        turn: if angle_deg > 0.0 {
            Turn::Left
        } else {
            Turn::Right
        },
    }
}

fn spec(name: &str, closed: bool, piece: Vec<Piece>) -> TrackSpec {
    TrackSpec {
        name: name.into(),
        closed,
        piece,
        points_m: None,
    }
}

/// A random open FSAE-like course in a box of at most `box_m` a side that never comes
/// within 6 m of itself away from its own neighbourhood (no touching lines).
fn random_course(seed: u64, box_m: f64) -> TrackSpec {
    let mut rng = Rng(seed);
    loop {
        let mut pieces = vec![straight(rng.range(8.0, 25.0))];
        for _ in 0..10 {
            let r = if rng.next() < 0.3 {
                rng.range(4.6, 7.0)
            } else {
                rng.range(7.0, 25.0)
            };
            let a = rng.range(30.0, 180.0) * if rng.next() < 0.5 { 1.0 } else { -1.0 };
            pieces.push(arc(r, a));
            pieces.push(straight(rng.range(5.0, 30.0)));
        }
        let s = spec(&format!("random {seed}"), false, pieces);
        let Ok(p) = s.points(1.0) else { continue };
        let (x0, x1) = p
            .iter()
            .fold((f64::MAX, f64::MIN), |a, q| (a.0.min(q.x), a.1.max(q.x)));
        let (y0, y1) = p
            .iter()
            .fold((f64::MAX, f64::MIN), |a, q| (a.0.min(q.y), a.1.max(q.y)));
        if x1 - x0 > box_m || y1 - y0 > box_m {
            continue;
        }
        let touching = (0..p.len()).any(|i| (i + 25..p.len()).any(|j| (p[i] - p[j]).norm() < 6.0));
        if !touching {
            return s;
        }
    }
}

fn oval(r: f64, l: f64) -> TrackSpec {
    spec(
        &format!("oval R {r}"),
        true,
        vec![straight(l), arc(r, 180.0), straight(l), arc(r, 180.0)],
    )
}

/// Two circles of radius `r` joined by straights crossing at `2 θ`: a closed figure 8.
fn figure_eight(r: f64, theta_deg: f64) -> TrackSpec {
    let t = theta_deg.to_radians();
    let half = r / t.tan();
    let turn = 180.0 + 2.0 * theta_deg;
    spec(
        &format!("figure 8, {:.0}° crossing", 2.0 * theta_deg),
        true,
        // Starting on an arc, so the start gate is not drawn over the crossing.
        vec![
            arc(r, -turn),
            straight(2.0 * half),
            arc(r, turn),
            straight(2.0 * half),
        ],
    )
}

/// Open: a straight, a loop of `360 − angle` degrees, out across the straight at `angle`.
fn crossing(angle_deg: f64) -> TrackSpec {
    spec(
        &format!("open, crossing at {angle_deg:.0}°"),
        false,
        vec![straight(60.0), arc(12.0, 360.0 - angle_deg), straight(50.0)],
    )
}

struct Row {
    /// Tightest radius within 3 m of an open course's ends, m (∞ on a circuit).
    end_r: f64,
    lap: f64,
    len: f64,
    radius: f64,
    /// The geometry error bar `lapsim run` reports, as a share of the lap (NaN: none).
    bar: f64,
}

fn tightest(t: &Track) -> f64 {
    t.elements
        .iter()
        .map(|e| e.radius_m().abs())
        .fold(f64::INFINITY, f64::min)
}

fn measure(spec: &TrackSpec, scale: f64, width: f64, aa: bool, verbose: bool) -> Option<Row> {
    let car =
        lapsim::input::load_car(&Path::new(env!("CARGO_MANIFEST_DIR")).join("cars/my20.toml"))
            .ok()?;
    // Started as `lapsim run` starts it: standing on an open course, flying on a circuit.
    let run_for = |closed: bool| {
        let mut run = lapsim::RunOptions::default();
        if closed {
            run.solver.start = lapsim::solver::Start::Flying;
        }
        run
    };
    let run = run_for(spec.closed);
    // The truth: each piece's own curvature (points of the line would spread an arc
    // shorter than their spacing into a wider corner).
    let truth = if spec.points_m.is_none() {
        spec.track(lapsim::DEFAULT_ELEMENT_LENGTH_M).ok()?
    } else {
        Track::from_points(
            &spec.name,
            &spec.points(lapsim::DEFAULT_ELEMENT_LENGTH_M).ok()?,
            spec.closed,
        )
        .ok()?
    };
    let t_truth = lapsim::simulate(&car, &truth, &run)
        .ok()?
        .summary
        .lap_time_s;
    let style = MapStyle {
        scale_m_per_px: Some(scale),
        line_width_px: width,
        anti_aliased: aa,
    };
    let map = match course_map_styled(spec, &TEXT, &style) {
        Ok(m) => m,
        Err(e) => {
            println!(
                "{:<28} {scale:>5} {width:>4} {}: not drawn ({e})",
                spec.name,
                if aa { "aa  " } else { "hard" }
            );
            return None;
        }
    };
    let opts = map.import_options(scale);
    let edge = if aa { "aa  " } else { "hard" };
    let loaded = match png_map::from_bytes(Path::new("map.png"), &map.png, &opts, &Found::default())
    {
        Ok(l) => l,
        Err(e) => {
            println!(
                "{:<28} {scale:>5} {width:>4} {edge} REFUSED: {e}",
                spec.name
            );
            return Some(Row {
                end_r: f64::NAN,
                lap: f64::NAN,
                len: f64::NAN,
                radius: f64::NAN,
                bar: f64::NAN,
            });
        }
    };
    // Driven the way the start arrow points (east, as the pieces start): a user passes
    // --reverse when the import runs the other way (a figure 8 has no "anticlockwise").
    let heads_east = |l: &lapsim::input::tracks::Loaded| {
        let p = &l.built.points_m;
        p.len() > 8 && p[8].x > p[0].x
    };
    let loaded = if heads_east(&loaded) {
        loaded
    } else {
        let back = TrackOptions {
            reverse: Some(true),
            ..opts.clone()
        };
        match png_map::from_bytes(Path::new("map.png"), &map.png, &back, &Found::default()) {
            Ok(l) => l,
            Err(_) => loaded,
        }
    };
    let track = &loaded.built.track;
    let run = run_for(track.closed);
    let t_map = lapsim::simulate(&car, track, &run)
        .map(|l| l.summary.lap_time_s)
        .unwrap_or(f64::NAN);
    let n = track.elements.len();
    let k = (3.0 / lapsim::DEFAULT_ELEMENT_LENGTH_M) as usize;
    let end_r = if track.closed || n < 2 * k {
        f64::INFINITY
    } else {
        track.elements[..k]
            .iter()
            .chain(&track.elements[n - k..])
            .map(|e| e.radius_m().abs())
            .fold(f64::INFINITY, f64::min)
    };
    let bar = loaded
        .built
        .fit
        .as_ref()
        .and_then(|f| lapsim::geometry_error_s(&car, f, t_map, &run))
        .map_or(f64::NAN, |b| b / t_map);
    let row = Row {
        end_r,
        lap: t_map / t_truth - 1.0,
        len: track.length_m() / truth.length_m() - 1.0,
        radius: tightest(track) / tightest(&truth) - 1.0,
        bar,
    };
    if std::env::var("WHERE").is_ok() {
        let (k, e) = track
            .elements
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.radius_m().abs().total_cmp(&b.1.radius_m().abs()))
            .unwrap();
        let px = map.start_px;
        println!(
            "  tightest at element {k} ({:.1}, {:.1}) m from start; start px {px:?}",
            e.end.x - track.start.x,
            e.end.y - track.start.y
        );
    }
    if verbose {
        println!(
            "{:<28} {scale:>5} {width:>4} {edge} {:>8.3} {:>8.3} {:+7.2} % {:+7.2} % {:+7.2} % {:>8.1} {:>7.4} {:>6.2} % {}",
            spec.name,
            t_truth,
            t_map,
            100.0 * row.lap,
            100.0 * row.len,
            100.0 * row.radius,
            row.end_r,
            loaded.source.position_noise_m.unwrap_or(f64::NAN),
            100.0 * row.bar,
            loaded.built.notes.iter().chain(&loaded.source.notes).filter(|n| !n.starts_with("a loop starts")).cloned().collect::<Vec<_>>().join("; ")
        );
    }
    Some(row)
}

fn main() {
    let quick = std::env::args().nth(1).as_deref() == Some("quick");
    let only_random = std::env::args().nth(1).as_deref() == Some("random");
    let env_u64 = |key: &str, default: u64| -> u64 {
        match std::env::var(key) {
            Ok(v) => v
                .parse()
                .unwrap_or_else(|_| panic!("{key}={v}: expected a whole number")),
            Err(_) => default,
        }
    };
    let (n_random, seed_offset) = (
        env_u64("MAP_SEEDS", if quick { 1 } else { 4 }),
        env_u64("MAP_SEED_OFFSET", 0),
    );
    let autocross: TrackSpec = toml::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tracks/autocross.toml"),
        )
        .unwrap(),
    )
    .unwrap();
    println!(
        "{:<28} {:>5} {:>4} {:4} {:>8} {:>8} {:>9} {:>9} {:>9} {:>8} {:>7} {:>8} notes",
        "course",
        "m/px",
        "px",
        "edge",
        "true s",
        "map s",
        "lap",
        "length",
        "tightest R",
        "end R m",
        "noise m",
        "bar"
    );
    let scales = [0.05, 0.1, 0.2, 0.5];
    let mut summary = Vec::new();
    // Every map's lap error, for the overall line.
    let mut all_laps: Vec<f64> = Vec::new();
    for &scale in &scales {
        // Line widths from 2 px to 30 px, about 0.4–3 m wide on the ground.
        let widths: Vec<f64> = [2.0, 3.0, 6.0, 10.0, 20.0, 30.0]
            .into_iter()
            .filter(|&w| w * scale <= 3.0 && w * scale >= 0.2 || w == 2.0)
            .collect();
        let mut courses: Vec<TrackSpec> = Vec::new();
        let box_m = if scale < 0.1 { 90.0 } else { 140.0 };
        for seed in 0..n_random {
            courses.push(random_course(
                1000 * (scale * 100.0) as u64 + seed_offset + seed,
                box_m,
            ));
        }
        if !only_random {
            courses.push(oval(4.6, 30.0));
            courses.push(oval(15.0, 40.0));
            courses.push(figure_eight(10.0, 35.0));
            courses.push(crossing(25.0));
            if scale >= 0.2 {
                courses.push(autocross.clone());
            }
        }
        let (mut n, mut lap_ok, mut r_ok, mut len_ok, mut worst) = (0, 0, 0, 0, 0.0f64);
        let mut hooks = 0;
        let mut bars: Vec<f64> = Vec::new();
        let mut covered = 0;
        // Maps within the lap target whose bar is under 1 % of the lap.
        let mut tight = 0;
        let lap_target = if scale <= 0.2 { 0.005 } else { 0.01 };
        for (k, c) in courses.iter().enumerate() {
            for (j, &w) in widths.iter().enumerate() {
                for aa in [false, true] {
                    if quick && (j + k) % 3 != 0 {
                        continue;
                    }
                    if let Some(r) = measure(c, scale, w, aa, true) {
                        n += 1;
                        all_laps.push(r.lap);
                        lap_ok += usize::from(r.lap.abs() <= lap_target);
                        r_ok += usize::from(r.radius.abs() <= 0.05);
                        len_ok += usize::from(r.len.abs() <= 0.003);
                        hooks += usize::from(r.end_r < 4.0);
                        covered += usize::from(r.bar >= r.lap.abs());
                        tight += usize::from(r.lap.abs() <= lap_target && r.bar < 0.01);
                        if r.bar.is_finite() {
                            bars.push(r.bar);
                        }
                        worst = worst.max(if r.lap.is_nan() {
                            f64::INFINITY
                        } else {
                            r.lap.abs()
                        });
                    }
                }
            }
        }
        bars.sort_by(f64::total_cmp);
        let median_bar = bars.get(bars.len() / 2).copied().unwrap_or(f64::NAN);
        summary.push((
            scale, n, lap_ok, r_ok, len_ok, worst, lap_target, hooks, covered, median_bar, tight,
        ));
    }
    println!();
    for (scale, n, lap_ok, r_ok, len_ok, worst, target, hooks, covered, bar, tight) in summary {
        println!(
            "{scale} m/px: {n} maps; lap within {:.1} %: {lap_ok}, tightest R within 5 %: {r_ok}, length within 0.3 %: {len_ok}; worst lap {:.2} %; hooks (R < 4 m within 3 m of an end): {hooks}; geometry error bar covers {covered} (median {:.2} %), under 1 % on {tight} of the {lap_ok} within the lap target",
            100.0 * target,
            100.0 * worst,
            100.0 * bar
        );
    }
    let mut abs: Vec<f64> = all_laps.iter().map(|e| e.abs()).collect();
    abs.sort_by(f64::total_cmp);
    println!(
        "all: {} maps; lap within 1 %: {}; median |lap error| {:.2} %; fast: {:.0} %",
        abs.len(),
        abs.iter().filter(|&&e| e <= 0.01).count(),
        100.0 * abs.get(abs.len() / 2).copied().unwrap_or(f64::NAN),
        100.0 * all_laps.iter().filter(|&&e| e < 0.0).count() as f64 / all_laps.len().max(1) as f64
    );
}
