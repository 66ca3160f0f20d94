//! `cargo bench`: wall-time benchmarks of the pipeline, printed as a table.
//!
//! A plain harness (no extra crates): each case runs in batches for about half a second
//! and reports the median batch time per run. For repeatable instruction counts use
//! `benches/instructions.sh` (callgrind).

use lapsim::input::{load_car, load_track, TrackOptions};
use lapsim::output::plot;
use lapsim::solver::{self, SolverOptions};
use lapsim::track::generate::TrackSpec;
use lapsim::track::Track;
use lapsim::vehicle::PointMass;
use lapsim::RunOptions;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

/// Median time of one run of `f`, from batches filling about `budget`.
fn time(budget: Duration, mut f: impl FnMut()) -> Duration {
    let start = Instant::now();
    f();
    let once = start.elapsed().max(Duration::from_nanos(50));
    let per_batch = ((budget.as_secs_f64() / 15.0) / once.as_secs_f64()).clamp(1.0, 1e6) as u32;
    let mut batches = Vec::new();
    let end = Instant::now() + budget;
    while batches.len() < 5 || (Instant::now() < end && batches.len() < 15) {
        let t = Instant::now();
        for _ in 0..per_batch {
            f();
        }
        batches.push(t.elapsed() / per_batch);
    }
    batches.sort();
    batches[batches.len() / 2]
}

fn show(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 1e-3 {
        format!("{:.1} µs", s * 1e6)
    } else if s < 1.0 {
        format!("{:.2} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}

fn solve_only(track: &Track, vehicle: &PointMass) {
    solve_from(track, vehicle, solver::Start::Standing);
}

fn solve_from(track: &Track, vehicle: &PointMass, start: solver::Start) {
    let mut segments = lapsim::segment::split(track, &Default::default());
    lapsim::vision::mark_apexes(track, &mut segments);
    let opts = SolverOptions {
        start,
        ..SolverOptions::default()
    };
    black_box(solver::solve(track, &segments, vehicle, &opts).unwrap());
}

/// A 4000 × 3000 course map in memory: white, a grey grid every 100 px, a closed wiggly
/// course 12 px thick in red (anti-aliased), for `raster::extract`.
fn course_map() -> (usize, usize, Vec<u8>) {
    let (w, h) = (4000usize, 3000usize);
    let mut rgba = vec![255u8; w * h * 4];
    for y in 0..h {
        for x in 0..w {
            if x % 100 < 2 || y % 100 < 2 {
                rgba[(y * w + x) * 4..][..3].copy_from_slice(&[176, 176, 176]);
            }
        }
    }
    let n = 20_000;
    let pts: Vec<[f64; 2]> = (0..=n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            [
                2000.0 + 1700.0 * t.cos() + 60.0 * (9.0 * t).sin(),
                1500.0 + 1200.0 * t.sin() + 60.0 * (7.0 * t).cos(),
            ]
        })
        .collect();
    let r = 6.0;
    let mut cover = vec![0f32; w * h];
    for s in pts.windows(2) {
        let (a, b) = (s[0], s[1]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l2 = (dx * dx + dy * dy).max(1e-12);
        let x0 = (a[0].min(b[0]) - r - 2.0).max(0.0) as usize;
        let y0 = (a[1].min(b[1]) - r - 2.0).max(0.0) as usize;
        let x1 = ((a[0].max(b[0]) + r + 2.0) as usize).min(w);
        let y1 = ((a[1].max(b[1]) + r + 2.0) as usize).min(h);
        for y in y0..y1 {
            for x in x0..x1 {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let t = (((cx - a[0]) * dx + (cy - a[1]) * dy) / l2).clamp(0.0, 1.0);
                let d = (cx - a[0] - t * dx).hypot(cy - a[1] - t * dy);
                let c = (r + 0.5 - d).clamp(0.0, 1.0) as f32;
                cover[y * w + x] = cover[y * w + x].max(c);
            }
        }
    }
    for (k, &c) in cover.iter().enumerate() {
        if c > 0.0 {
            for (v, want) in rgba[k * 4..k * 4 + 3].iter_mut().zip([230.0, 20.0, 20.0]) {
                *v = (*v as f32 * (1.0 - c) + want * c).round() as u8;
            }
        }
    }
    (w, h, rgba)
}

fn main() {
    // `cargo bench` passes `--bench`; a filter word, if given, selects cases.
    let filter = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .unwrap_or_default();
    let budget = Duration::from_millis(500);
    let car = load_car(Path::new("cars/my20.toml")).unwrap();
    let vehicle = PointMass::new(&car);
    let autocross =
        load_track(Path::new("tracks/autocross.toml"), &TrackOptions::default()).unwrap();
    let long = {
        let text = std::fs::read_to_string("tracks/autocross.toml").unwrap();
        let mut spec: TrackSpec = toml::from_str(&text).unwrap();
        let pieces = spec.piece.clone();
        while spec.length_m() < 19_800.0 {
            spec.piece.extend(pieces.iter().cloned());
        }
        Track::from_points("20 km", &spec.points(0.5).unwrap(), false).unwrap()
    };
    let lap = lapsim::simulate(&car, &autocross, &RunOptions::default()).unwrap();
    let n = autocross.elements.len();

    let mut rows: Vec<(String, String, Duration)> = Vec::new();
    let mut case = |name: &str, size: String, f: &mut dyn FnMut()| {
        if name.contains(filter.as_str()) {
            let t = time(budget, f);
            println!("{name:<44} {size:>16} {:>12}", show(t));
            rows.push((name.to_string(), size, t));
        }
    };
    println!("{:<44} {:>16} {:>12}", "case", "size", "time");
    case("solve: autocross", format!("{n} elements"), &mut || {
        solve_only(&autocross, &vehicle)
    });
    // A circuit: a flying lap (periodic) and a standing one (one more backward pass, for
    // the braking it owes the corners after the line).
    let endurance = load_track(
        Path::new("tracks/fsae_endurance.toml"),
        &TrackOptions::default(),
    )
    .unwrap();
    let n_end = endurance.elements.len();
    for (label, start) in [
        ("flying", solver::Start::Flying),
        ("standing", solver::Start::Standing),
    ] {
        case(
            &format!("solve: endurance circuit, {label}"),
            format!("{n_end} elements"),
            &mut || solve_from(&endurance, &vehicle, start),
        );
    }
    let n_long = long.elements.len();
    case(
        "solve: 20 km generated",
        format!("{n_long} elements"),
        &mut || solve_only(&long, &vehicle),
    );
    case(
        "simulate (solve + per-element results)",
        format!("{n} elements"),
        &mut || {
            black_box(lapsim::simulate(&car, &autocross, &RunOptions::default()).unwrap());
        },
    );
    case("velocity.csv", format!("{n} rows"), &mut || {
        black_box(lapsim::output::csv::velocity_csv(&lap));
    });
    case("plots: all five PNGs", "1600 × 900".into(), &mut || {
        black_box(
            plot::all(
                &lap,
                &autocross,
                "MY20 on autocross",
                &plot::lap_timing(&lap),
                None,
            )
            .unwrap(),
        );
    });
    let course = lapsim::prepared::Prepared::new(&autocross, RunOptions::default());
    let masses: Vec<lapsim::car::Override> = (0..1000)
        .map(|i| lapsim::car::Override::number("mass_kg", 200.0 + 0.1 * i as f64).unwrap())
        .collect();
    case(
        "sweep: 1000 cases, all cores",
        format!("{} threads", rayon::current_num_threads()),
        &mut || {
            use rayon::prelude::*;
            let times: Vec<f64> = masses
                .par_iter()
                .map_init(lapsim::solver::Workspace::new, |ws, o| {
                    let variant = car.with(std::slice::from_ref(o)).unwrap();
                    course.case(ws, &variant).unwrap().lap_time_s
                })
                .collect();
            black_box(times);
        },
    );
    // The axle model (issue 16): the rear-drive EV with load transfer and load-sensitive
    // tyres, and the engine car with six gears and shift time.
    let ev_rwd = load_car(Path::new("cars/ev_rwd.toml")).unwrap();
    let ice = load_car(Path::new("cars/ice_4cyl.toml")).unwrap();
    for (label, axle_car) in [("ev_rwd", &ev_rwd), ("ice_4cyl", &ice)] {
        let model = lapsim::vehicle::AxleModel::new(axle_car);
        case(
            &format!("axle model: solve autocross, {label}"),
            format!("{n} elements"),
            &mut || {
                let mut segments = lapsim::segment::split(&autocross, &Default::default());
                lapsim::vision::mark_apexes(&autocross, &mut segments);
                black_box(
                    solver::solve(&autocross, &segments, &model, &SolverOptions::default())
                        .unwrap(),
                );
            },
        );
        case(
            &format!("axle model: g-g-v table, {label}"),
            format!(
                "{} × {}",
                lapsim::vehicle::axle::SPEED_ROWS,
                lapsim::vehicle::axle::LATERAL_COLUMNS
            ),
            &mut || {
                black_box(lapsim::vehicle::AxleModel::new(axle_car));
            },
        );
    }
    // The autocross on a road (issue 17): a rolling grade of ±4 % (a 120 m wave, its
    // vertical curvature with it), banked 3° into every turn, grip 0.95 on the second half.
    let hilly = {
        let mut t = autocross.clone();
        let wave_1pm = std::f64::consts::TAU / 120.0;
        let half_m = 0.5 * t.length_m();
        for el in &mut t.elements {
            let s = el.end_distance_m;
            let grade = 0.04 * (wave_1pm * s).sin();
            let kv = 0.04 * wave_1pm * (wave_1pm * s).cos();
            let bank = 3f64.to_radians() * el.curvature_1pm.signum();
            let grip = if s > half_m { 0.95 } else { 1.0 };
            el.road = lapsim::track::Road::new(grade.atan(), bank, kv, grip);
        }
        t
    };
    case(
        "solve: autocross on a road, my20",
        format!("{n} elements"),
        &mut || solve_only(&hilly, &vehicle),
    );
    let ev_model = lapsim::vehicle::AxleModel::new(&ev_rwd);
    case(
        "axle model: solve autocross on a road, ev_rwd",
        format!("{n} elements"),
        &mut || {
            let mut segments = lapsim::segment::split(&hilly, &Default::default());
            lapsim::vision::mark_apexes(&hilly, &mut segments);
            black_box(
                solver::solve(&hilly, &segments, &ev_model, &SolverOptions::default()).unwrap(),
            );
        },
    );
    // 1000 variants of CoG height and aero balance, each a new g-g-v table.
    let layouts: Vec<[lapsim::car::Override; 2]> = (0..1000)
        .map(|i| {
            let h = 0.20 + 0.005 * (i / 25) as f64;
            let balance = 0.35 + 0.01 * (i % 25) as f64;
            [
                lapsim::car::Override::number("chassis.cg_height_m", h).unwrap(),
                lapsim::car::Override::number("aero.front_downforce_fraction", balance).unwrap(),
            ]
        })
        .collect();
    case(
        "axle model: sweep 1000 cases (CoG × aero balance)",
        format!("{} threads", rayon::current_num_threads()),
        &mut || {
            use rayon::prelude::*;
            let times: Vec<f64> = layouts
                .par_iter()
                .map_init(lapsim::solver::Workspace::new, |ws, o| {
                    let variant = ev_rwd.with(o).unwrap();
                    course.case(ws, &variant).unwrap().lap_time_s
                })
                .collect();
            black_box(times);
        },
    );
    let rules = lapsim::input::events_toml::load_rules(Path::new("rules/fsae-2021.toml")).unwrap();
    let field = lapsim::input::events_toml::load_field(Path::new("fields/fsae-michigan-2019.toml"))
        .unwrap();
    let endurance = load_track(
        Path::new("tracks/fsae_endurance.toml"),
        &TrackOptions::default(),
    )
    .unwrap();
    let courses =
        lapsim::events::Courses::new(&rules, autocross.clone(), endurance, None, 0.5).unwrap();
    let competition = lapsim::events::Competition::new(&courses, &rules, &field, 1e-3).unwrap();
    let mut ws = lapsim::solver::Workspace::new();
    let driven = courses.acceleration.elements.len()
        + courses.skidpad.elements.len()
        + courses.autocross.elements.len()
        + courses.endurance.elements.len();
    case(
        "events: all five, scored",
        format!("{driven} elements"),
        &mut || {
            black_box(competition.run(&mut ws, &car).unwrap());
        },
    );
    // The electric car over endurance: its accumulator stepped lap by lap (a pack of a
    // thousand times the capacity, which does not run out), and the energy plan that makes
    // the real one finish (it runs out at full power).
    let ev_endurance = load_car(Path::new("cars/ev_endurance.toml")).unwrap();
    let mut ev_full = ev_endurance.clone();
    if let Some(a) = ev_full.accumulator.as_mut() {
        a.cell_capacity_ah *= 1e3;
    }
    case(
        "accumulator: endurance stint, ev_endurance",
        format!("{} laps", courses.endurance_laps),
        &mut || {
            black_box(competition.endurance_only(&mut ws, &ev_full).unwrap());
        },
    );
    case(
        "accumulator: energy plan (two strategies)",
        format!("{} laps", courses.endurance_laps),
        &mut || {
            black_box(
                competition
                    .plan_energy(&mut ws, &ev_endurance, None)
                    .unwrap(),
            );
        },
    );
    let (map_w, map_h, map) = course_map();
    let map_image = lapsim::track::raster::Image {
        width: map_w,
        height: map_h,
        rgba: &map,
    };
    let map_opts = lapsim::track::raster::RasterOptions::new([230, 20, 20]);
    case(
        "raster: extract centre line",
        format!("{map_w} × {map_h}"),
        &mut || {
            black_box(lapsim::track::raster::extract(&map_image, &map_opts).unwrap());
        },
    );
    case(
        "import: the autocross course map (PNG → track)",
        "tracks/fsae_autocross.png".into(),
        &mut || {
            black_box(
                lapsim::input::tracks::load(
                    Path::new("tracks/fsae_autocross.png"),
                    &TrackOptions::default(),
                )
                .unwrap(),
            );
        },
    );
    let big_png = std::env::temp_dir().join(format!("lapsim-bench-{}.png", std::process::id()));
    image::RgbaImage::from_raw(map_w as u32, map_h as u32, map.clone())
        .unwrap()
        .save(&big_png)
        .unwrap();
    let big_opts = TrackOptions {
        map: lapsim::input::MapOptions {
            track_color: Some([230, 20, 20]),
            scale: Some(lapsim::input::Scale::MetresPerPixel(0.1)),
            ..Default::default()
        },
        ..TrackOptions::default()
    };
    case(
        "import: a map, PNG decode + extract + build",
        format!("{map_w} × {map_h}"),
        &mut || {
            black_box(lapsim::input::tracks::load(&big_png, &big_opts).unwrap());
        },
    );
    let _ = std::fs::remove_file(&big_png);
    // A 10⁶-row GPS log (a 100 Hz logger over 2¾ hours): 250 laps of a 100 m circle,
    // 4000 fixes a lap, with ±0.3 m of noise; its lap split, then the whole import (of
    // the same circle without noise: the import's smoothing is not what is measured).
    let gps_m: Vec<nalgebra::Point2<f64>> = {
        let mut rng = 1u64;
        let mut noise = move || {
            rng = rng
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            0.6 * ((rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        };
        (0..1_000_000u32)
            .map(|i| {
                let a = std::f64::consts::TAU * f64::from(i % 4000) / 4000.0;
                nalgebra::Point2::new(100.0 * a.cos() + noise(), 100.0 * a.sin() + noise())
            })
            .collect()
    };
    case("gps: lap split", "10⁶ fixes".into(), &mut || {
        black_box(lapsim::track::gps::split_laps(
            &gps_m,
            lapsim::track::gps::GATE_HALF_WIDTH_M,
        ));
    });
    let gps_csv = std::env::temp_dir().join(format!("lapsim-bench-{}.csv", std::process::id()));
    if "gps: import".contains(filter.as_str()) {
        let (lat0, lon0) = (42.0_f64, -83.0_f64);
        let mut s = String::from("time_s,latitude,longitude,speed_mps\n");
        for i in 0..1_000_000u32 {
            let a = std::f64::consts::TAU * f64::from(i % 4000) / 4000.0;
            let lat = lat0 + 100.0 * a.sin() / 111_320.0;
            let lon = lon0 + 100.0 * a.cos() / (111_320.0 * lat0.to_radians().cos());
            s.push_str(&format!(
                "{:.2},{lat:.7},{lon:.7},15.7\n",
                f64::from(i) * 0.01
            ));
        }
        std::fs::write(&gps_csv, s).unwrap();
    }
    case(
        "gps: import, CSV → track",
        "10⁶ rows".into(),
        &mut || {
            black_box(lapsim::input::tracks::load(&gps_csv, &TrackOptions::default()).unwrap());
        },
    );
    let _ = std::fs::remove_file(&gps_csv);
    let out = std::env::temp_dir().join(format!("lapsim-bench-{}", std::process::id()));
    case(
        "lapsim run (process, all outputs)",
        "autocross".into(),
        &mut || {
            let status = std::process::Command::new(env!("CARGO_BIN_EXE_lapsim"))
                .args(["run", "--out", out.to_str().unwrap()])
                .stdout(std::process::Stdio::null())
                .status()
                .unwrap();
            assert!(status.success());
        },
    );
    let _ = std::fs::remove_dir_all(&out);

    if let (Some(a), Some(b)) = (
        rows.iter().find(|r| r.0 == "solve: autocross"),
        rows.iter().find(|r| r.0 == "solve: 20 km generated"),
    ) {
        let scale = b.2.as_secs_f64() / a.2.as_secs_f64() / (n_long as f64 / n as f64);
        println!("\ncost per element, 20 km relative to autocross: {scale:.2}× (1.00 = linear)");
        println!(
            "solve per element: {:.0} ns",
            a.2.as_secs_f64() * 1e9 / n as f64
        );
    }
}
