//! CSV track sources (MODEL.md §2): GPS logs, x/y centre lines, curvature profiles, segment
//! tables and cone maps, from generated files and from the real public files in
//! `../shared/data` (`#[ignore = "needs ../shared/data"]`: `.ci/run` runs them where it exists).

use crate::common::{my20, rel, repo, shipped_at, temp_dir};
use lapsim::input::{
    cones, gps_csv, profile_csv, segments_csv, sniff_csv, xy_csv, CsvKind, ImportOptions,
};
use lapsim::solver::{SolverOptions, Start};
use lapsim::track::generate::{Piece, TrackSpec, Turn};
use lapsim::track::gps::EARTH_RADIUS_M;
use lapsim::track::source::{build, Built, Processing, TrackSource};
use lapsim::track::Track;
use lapsim::RunOptions;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A file under `../shared/data`, or `None` (and a note) when it is not there.
use crate::common::shared_data as shared;

/// Write `text` to `name` in a fresh folder `dir` (emptied first: one file per folder at a time).
fn write(dir: &str, name: &str, text: &str) -> PathBuf {
    let p = temp_dir(dir).join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn processing(smoothing_m: f64) -> Processing {
    Processing {
        element_length_m: 0.5,
        smoothing: lapsim::track::source::Smoothing::Gaussian {
            sigma_m: smoothing_m,
        },
        closed: None,
    }
}

fn built(source: TrackSource) -> Built {
    build(source, &processing(0.0)).unwrap()
}

fn lap_time_s(track: &Track, start: Start) -> f64 {
    let opts = RunOptions {
        solver: SolverOptions {
            start,
            ..Default::default()
        },
        ..Default::default()
    };
    lapsim::simulate(&my20(), track, &opts)
        .unwrap()
        .summary
        .lap_time_s
}

/// Median turn radius of a track's elements, m.
fn median_radius_m(track: &Track) -> f64 {
    let mut r: Vec<f64> = track.elements.iter().map(|e| e.radius_m()).collect();
    r.sort_by(f64::total_cmp);
    r[r.len() / 2]
}

/// x, y columns of a CSV (header skipped), for independent length checks.
fn read_xy(path: &Path, x_col: usize, y_col: usize, tag: Option<(usize, &str)>) -> Vec<[f64; 2]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::trim).collect::<Vec<_>>())
        .filter(|c| tag.is_none_or(|(i, t)| c[i] == t))
        .map(|c| [c[x_col].parse().unwrap(), c[y_col].parse().unwrap()])
        .collect()
}

fn polyline_m(p: &[[f64; 2]], closed: bool) -> f64 {
    let n = p.len();
    let segs = if closed { n } else { n - 1 };
    (0..segs)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        })
        .sum()
}

// ---------------------------------------------------------------- GPS

/// `laps` laps (plus a little) of a circle of radius `r_m` at 42° N, one fix per 0.1 s at
/// 10 m/s, starting with 2 s parked; columns time_s, lat, lon (degrees or 1e-7 integers)
/// and speed.
fn gps_circle_csv(r_m: f64, laps: f64, e7: bool) -> String {
    let (lat0, lon0) = (42.0f64, -84.0f64);
    let mut s = String::from(if e7 {
        "timestamp(ms),GPS.Lat,GPS.Lng,speed (km/h)\n"
    } else {
        "time_s,lat,lon,gps_speed_mps\n"
    });
    let circumference = std::f64::consts::TAU * r_m;
    let n = (laps * circumference / 1.0).round() as usize;
    for i in 0..20 + n {
        let (d, v) = if i < 20 {
            (0.0, 0.0)
        } else {
            ((i - 20) as f64, 10.0)
        };
        let t = d / r_m;
        let (x, y) = (r_m * t.sin(), r_m * (1.0 - t.cos()));
        let lat = lat0 + (y / EARTH_RADIUS_M).to_degrees();
        let lon = lon0 + (x / (EARTH_RADIUS_M * lat0.to_radians().cos())).to_degrees();
        let time = i as f64 * 0.1;
        if e7 {
            writeln!(
                s,
                "{:.0},{:.0},{:.0},{}",
                time * 1000.0,
                lat * 1e7,
                lon * 1e7,
                v * 3.6
            )
        } else {
            writeln!(s, "{time:.1},{lat:.9},{lon:.9},{v}")
        }
        .unwrap();
    }
    s
}

#[test]
fn a_gps_circle_imports_to_its_radius_in_degrees_and_in_1e7_integers() {
    let r_m = 40.0;
    for e7 in [false, true] {
        let path = write(
            "sources_gps_circle",
            if e7 { "e7.csv" } else { "deg.csv" },
            &gps_circle_csv(r_m, 2.2, e7),
        );
        assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Gps);
        let log = gps_csv::read(&path, &ImportOptions::default()).unwrap();
        assert_eq!(log.split.laps.len(), 2, "{:?}", log.notes);
        let source = gps_csv::load(&path, &ImportOptions::default()).unwrap();
        assert_eq!(source.closed, Some(true));
        let notes = source.notes.join("\n");
        assert!(
            notes.contains(if e7 {
                "1e-7 degrees"
            } else {
                "read as degrees"
            }),
            "{notes}"
        );
        assert!(notes.contains("standstill"), "{notes}");
        // 1e-7 degrees is about 1 cm: smooth over 1 m so the curvature is not noise.
        let b = build(source, &processing(1.0)).unwrap();
        let circumference = std::f64::consts::TAU * r_m;
        let by_length = b.track.length_m() / std::f64::consts::TAU;
        let by_curvature = median_radius_m(&b.track);
        eprintln!(
            "GPS circle ({}): radius from length {by_length:.3} m, median element radius {by_curvature:.3} m (true {r_m} m)",
            if e7 { "1e-7" } else { "degrees" }
        );
        assert!(rel(by_length, r_m) < 0.005, "{by_length}");
        assert!(rel(by_curvature, r_m) < 0.005, "{by_curvature}");
        let log = b.log.expect("speed log");
        assert!(log.speed_mps.iter().all(|&v| (v - 10.0).abs() < 1e-6));
        let last_d = log.distance_m[log.len() - 1];
        assert!(rel(last_d, circumference) < 0.01, "{last_d}");
        assert!(rel(log.time_s[log.len() - 1], last_d / 10.0) < 0.01);
    }
}

#[test]
fn a_gps_lap_can_be_chosen_and_a_missing_lap_is_an_error() {
    let opts = |lap| ImportOptions {
        lap,
        ..Default::default()
    };
    // A spreadsheet artefact in a latitude cell drops that row, with a note naming it.
    let text = gps_circle_csv(30.0, 2.5, false);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let cells: Vec<String> = lines[99].split(',').map(str::to_string).collect();
    lines[99] = format!("{},136+E85:E96,{},{}", cells[0], cells[2], cells[3]);
    let path = write("sources_gps_lap", "c.csv", &(lines.join("\n") + "\n"));
    let notes = gps_csv::read(&path, &ImportOptions::default())
        .unwrap()
        .notes
        .join("\n");
    assert!(
        notes.contains("1 row without a GPS fix dropped") && notes.contains("line 100"),
        "{notes}"
    );
    let second = gps_csv::load(&path, &opts(Some(2))).unwrap();
    assert!(second.notes.iter().any(|n| n.starts_with("lap 2 selected")));
    let err = gps_csv::load(&path, &opts(Some(3)))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("c.csv") && err.contains("lap 3 was asked for") && err.contains("2 laps"),
        "{err}"
    );
    // Half a lap never comes back: one open course by default, an error when a lap is needed.
    let half = write(
        "sources_gps_lap",
        "half.csv",
        &gps_circle_csv(30.0, 0.5, false),
    );
    let open = gps_csv::load(&half, &ImportOptions::default()).unwrap();
    assert!(open.notes.iter().any(|n| n.starts_with("no complete lap")));
    assert!(!built(open).track.closed);
    for o in [
        opts(Some(1)),
        ImportOptions {
            closed: Some(true),
            ..Default::default()
        },
    ] {
        let err = gps_csv::load(&half, &o).unwrap_err().to_string();
        assert!(
            err.contains("half.csv")
                && err.contains("no complete lap: the path never comes back within 10 m"),
            "{err}"
        );
    }
}

#[test]
#[ignore = "needs ../shared/data"]
fn terps_first_lap_imports_at_its_trip_distance_with_its_speed_log() {
    let path = shared("terps-racing-ev-lapsim/analysis/data/lap/first_lap.csv");
    assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Gps);
    let source = gps_csv::load(&path, &ImportOptions::default()).unwrap();
    eprintln!("terps notes: {:#?}", source.notes);
    let b = build(source, &processing(2.0)).unwrap();
    let log = b.log.clone().expect("speed log");
    eprintln!(
        "terps: closed {}, track {:.1} m, log {} samples over {:.1} m and {:.2} s, {:.1}–{:.1} m/s",
        b.track.closed,
        b.track.length_m(),
        log.len(),
        log.distance_m[log.len() - 1],
        log.time_s[log.len() - 1],
        log.speed_mps.iter().cloned().fold(f64::INFINITY, f64::min),
        log.speed_mps.iter().cloned().fold(0.0, f64::max)
    );
    // The logger's GNSS trip distance for the lap is 989 m.
    assert!(b.track.closed);
    assert!(
        rel(b.track.length_m(), 989.0) < 0.02,
        "{}",
        b.track.length_m()
    );
    assert!(log.len() > 300);
    assert!(log.speed_mps.iter().all(|&v| (1.5..25.0).contains(&v)));
    assert!((60.0..72.0).contains(&log.time_s[log.len() - 1]));
    let t = lap_time_s(&b.track, Start::Flying);
    eprintln!(
        "terps lap, my20 flying: {t:.2} s (logged {:.2} s)",
        log.time_s[log.len() - 1]
    );
    assert!((40.0..90.0).contains(&t), "{t}");
}

#[test]
#[ignore = "needs ../shared/data"]
fn lhr_drive_day_splits_into_laps_of_one_loop_and_imports_at_auto() {
    let path = shared("lhr-jomama-lapsim/racing_lines/drive_day_2023.csv");
    // The corrupt cell (`136+E85:E96`, line 96) is in the unused `y` column.
    let log = gps_csv::read(&path, &ImportOptions::default()).unwrap();
    let lengths: Vec<f64> = log.split.laps.iter().map(|l| l.length_m).collect();
    let complete = log.split.complete();
    eprintln!("lhr notes: {:#?}", log.notes);
    eprintln!(
        "lhr: {} laps {:.1?}, complete {:?}",
        lengths.len(),
        lengths,
        complete.iter().map(|i| i + 1).collect::<Vec<_>>()
    );
    let notes = log.notes.join("\n");
    assert!(notes.contains("1e-7 degrees"), "{notes}");
    assert!(
        notes.contains("speed derived from positions and time"),
        "{notes}"
    );
    assert!((12..=25).contains(&lengths.len()), "{lengths:?}");
    assert!(complete.len() >= 10, "{complete:?}");
    let mut c: Vec<f64> = complete.iter().map(|&i| lengths[i]).collect();
    c.sort_by(f64::total_cmp);
    let median = c[c.len() / 2];
    assert!((230.0..280.0).contains(&median), "{median}");
    // The middle half of the complete laps agree within 1 %.
    let (q1, q3) = (c[c.len() / 4], c[3 * c.len() / 4]);
    assert!((q3 - q1) / median < 0.01, "{c:?}");
    let auto_source = gps_csv::read(&path, &ImportOptions::default())
        .unwrap()
        .lap_source(&ImportOptions::default())
        .unwrap();
    let source = log.lap_source(&ImportOptions::default()).unwrap();
    let b = build(source, &processing(2.0)).unwrap();
    assert!(b.track.closed);
    let lap_log = b.log.expect("derived speed");
    eprintln!(
        "lhr first complete lap: {:.1} m, logged {:.1} s",
        b.track.length_m(),
        lap_log.time_s[lap_log.len() - 1]
    );
    assert!(rel(b.track.length_m(), median) < 0.05);
    // At the default (auto) the laps lie about a metre apart, dozens of times the noise
    // within each (0.02 m): not measurements of one line. Fitted together they folded and
    // the log was refused; the first lap alone imports, its length within 1 % of the
    // complete laps' median.
    let auto = Processing {
        smoothing: lapsim::track::source::Smoothing::Auto,
        ..processing(0.0)
    };
    let b = build(auto_source, &auto).unwrap();
    let notes = b.notes.join("\n");
    assert!(
        notes.contains("they are not measurements of one line, and the first is fitted alone"),
        "{notes}"
    );
    assert!(b.track.closed);
    assert!(
        rel(b.track.length_m(), median) < 0.01,
        "{} against {median}",
        b.track.length_m()
    );
}

#[test]
fn a_gps_that_updates_seldom_is_refused_saying_so() {
    // A logger writing every 0.1 s beside a GPS that updates every 1.5 s (15 m at
    // 10 m/s, on an R 8 m circle), its fix jittering by a few decimetres in between (the
    // WSU log's pattern): most rows repeat a fix, and the fixes that move are mostly
    // small jitter steps or 15 m jumps, too far apart for the corner. The refusal says
    // so.
    let (lat0, lon0) = (42.0f64, -84.0f64);
    let r_m = 8.0;
    let mut csv = String::from("time_s,lat,lon\n");
    let mut fix = (0.0, 0.0);
    for i in 0..400 {
        let t = i as f64 * 0.1;
        if i % 15 == 0 {
            let a = 10.0 * t / r_m;
            fix = (r_m * a.sin(), r_m * (1.0 - a.cos()));
        }
        // A jitter of ±0.3 m on every fifth row.
        let j = if i % 5 == 2 {
            0.3 * ((i / 5) % 3) as f64 - 0.3
        } else {
            0.0
        };
        let (x, y) = (fix.0 + j, fix.1 - j);
        let lat = lat0 + (y / EARTH_RADIUS_M).to_degrees();
        let lon = lon0 + (x / (EARTH_RADIUS_M * lat0.to_radians().cos())).to_degrees();
        writeln!(csv, "{t:.1},{lat:.9},{lon:.9}").unwrap();
    }
    let path = write("gps_sparse", "sparse.csv", &csv);
    let source = gps_csv::load(&path, &ImportOptions::default()).unwrap();
    let notes = source.notes.join("\n");
    assert!(notes.contains("repeat the fix before them"), "{notes}");
    let auto = Processing {
        smoothing: lapsim::track::source::Smoothing::Auto,
        ..processing(0.0)
    };
    let refused = build(source, &auto).unwrap_err().to_string();
    assert!(
        refused.contains("steps of more than 5 m between points"),
        "{refused}"
    );
}

#[test]
#[ignore = "needs ../shared/data"]
fn wazzu_log_without_fixes_in_most_rows_and_mph_speed_imports() {
    let path = shared("wazzu-racing-lapsim/validator/data/18.csv");
    let source = gps_csv::load(&path, &ImportOptions::default()).unwrap();
    eprintln!("wazzu notes: {:#?}", source.notes);
    let notes = source.notes.join("\n");
    assert!(notes.contains("without a GPS fix dropped"), "{notes}");
    assert!(notes.contains("`ground_speed` in mph"), "{notes}");
    // 2812 rows with a fix, 191 distinct: the logger writes faster than its GPS updates.
    assert!(notes.contains("repeat the fix before them"), "{notes}");
    let log = source.log.clone().expect("speed log");
    let vmax = log.speed_mps.iter().cloned().fold(0.0, f64::max);
    assert!((3.0..40.0).contains(&vmax), "{vmax}");
    // At the default its fit folds, and the refusal says why: the GPS updates seldom
    // (about every 2 s, 12–39 m), so three quarters of the line is in long steps.
    let auto = Processing {
        smoothing: lapsim::track::source::Smoothing::Auto,
        ..processing(0.0)
    };
    let refused = build(source.clone(), &auto).unwrap_err().to_string();
    assert!(
        refused.contains("steps of more than 5 m between points"),
        "{refused}"
    );
    let b = build(source, &processing(2.0)).unwrap();
    eprintln!(
        "wazzu: {:.1} m, closed {}",
        b.track.length_m(),
        b.track.closed
    );
    assert!(b.track.length_m() > 50.0);
}

#[test]
#[ignore = "needs ../shared/data"]
fn race_keeper_export_and_a_headerless_lon_lat_trace_import() {
    {
        let path = shared("rkd-telemetry-extractor/sample_output.csv");
        assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Gps);
        let source = gps_csv::load(&path, &ImportOptions::default()).unwrap();
        let notes = source.notes.join("\n");
        assert!(notes.contains("`speed (m/s)`"), "{notes}");
        assert!(notes.contains("`lat (deg)`"), "{notes}");
        let log = source.log.clone().unwrap();
        let b = built(source);
        eprintln!(
            "rkd: {:.1} m over {:.2} s, closed {}",
            b.track.length_m(),
            log.time_s[log.len() - 1],
            b.track.closed
        );
        // The logger's own `distance (km)` ends at 0.1527 km.
        assert!(
            rel(b.track.length_m(), 152.7) < 0.01,
            "{}",
            b.track.length_m()
        );
        assert!(!b.track.closed);
    }
    {
        let path = shared("gps2curv-tfs/Toijala.txt");
        assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Gps);
        let err = gps_csv::load(&path, &ImportOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("Toijala.txt") && err.contains("line 1") && err.contains("by number"),
            "{err}"
        );
        let opts = ImportOptions {
            lat_col: Some("2".into()),
            lon_col: Some("1".into()),
            ..Default::default()
        };
        let source = gps_csv::load(&path, &opts).unwrap();
        eprintln!("Toijala notes: {:#?}", source.notes);
        let b = build(source, &processing(1.0)).unwrap();
        eprintln!(
            "Toijala: {:.1} m, closed {}",
            b.track.length_m(),
            b.track.closed
        );
        assert!((300.0..2000.0).contains(&b.track.length_m()));
    }
}

// ---------------------------------------------------------------- x/y

#[test]
fn xy_headers_with_and_without_hash_and_scientific_numbers_read_the_same() {
    let ring: Vec<(f64, f64)> = (0..200)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / 200.0;
            (25.0 * t.cos(), 25.0 * t.sin())
        })
        .collect();
    let body =
        |f: &dyn Fn(f64, f64) -> String| ring.iter().map(|&(x, y)| f(x, y)).collect::<String>();
    let files = [
        format!(
            "# x_m,y_m,w_tr_right_m,w_tr_left_m\n{}",
            body(&|x, y| format!("{x},{y},1.5,1.5\n"))
        ),
        format!(
            "x,y,right_width,left_width\n{}",
            body(&|x, y| format!("{x:.18e},{y:.18e},1.5e+00,1.5e+00\n"))
        ),
        format!("x_m , y_m\n{}", body(&|x, y| format!("{x} , {y}\n"))),
        body(&|x, y| format!("{x}\t{y}\n")),
    ];
    for (i, text) in files.iter().enumerate() {
        let path = write("sources_xy", &format!("{i}.csv"), text);
        assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Xy, "{i}");
        let b = built(xy_csv::load(&path, &ImportOptions::default()).unwrap());
        assert!(b.track.closed, "{i}");
        assert!(rel(median_radius_m(&b.track), 25.0) < 0.005, "{i}");
    }
}

#[test]
#[ignore = "needs ../shared/data"]
fn tum_tracks_and_racelines_import_as_closed_circuits_at_their_length() {
    let dir = shared("tumftm-racetrack-database");
    let mut count = 0;
    for sub in ["tracks", "racelines"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join(sub))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "csv"))
            .collect();
        files.sort();
        for path in files {
            assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Xy);
            let truth = polyline_m(&read_xy(&path, 0, 1, None), true);
            let source = xy_csv::load(&path, &ImportOptions::default()).unwrap();
            let b = build(
                source,
                &Processing {
                    element_length_m: 1.0,
                    smoothing: lapsim::track::source::Smoothing::Gaussian { sigma_m: 0.0 },
                    closed: None,
                },
            )
            .unwrap();
            let name = path.file_name().unwrap().to_string_lossy();
            eprintln!(
                "TUM {sub}/{name}: {:.1} m vs {truth:.1} m",
                b.track.length_m()
            );
            assert!(b.track.closed, "{name}");
            assert!(rel(b.track.length_m(), truth) < 0.005, "{name}");
            count += 1;
        }
    }
    assert!(count >= 50, "{count}");
}

#[test]
#[ignore = "needs ../shared/data"]
fn epfl_centre_lines_import_with_either_header_style() {
    let dir = shared("epfl-track-database/data");
    let mut styles = [0, 0];
    for n in 1..=5 {
        let path = dir.join(format!("track_{n}/track_{n}_center_line.csv"));
        let text = std::fs::read_to_string(&path).unwrap();
        styles[usize::from(text.starts_with('#'))] += 1;
        let truth = polyline_m(&read_xy(&path, 0, 1, None), true);
        let b = built(xy_csv::load(&path, &ImportOptions::default()).unwrap());
        eprintln!(
            "EPFL track_{n} centre line: {:.1} m vs {truth:.1} m",
            b.track.length_m()
        );
        assert!(b.track.closed);
        assert!(rel(b.track.length_m(), truth) < 0.005);
        assert!((280.0..450.0).contains(&b.track.length_m()));
    }
    // Some tracks' files have `# x,y,...`, others `x,y,...`: look for both.
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        let path = dir.join(&name).join(format!("{name}_center_line.csv"));
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        styles[usize::from(text.starts_with('#'))] += 1;
        let source = xy_csv::load(&path, &ImportOptions::default()).unwrap();
        assert!(build(source, &processing(0.0)).is_ok(), "{name}");
    }
    eprintln!(
        "EPFL header styles: {} without #, {} with #",
        styles[0], styles[1]
    );
    assert!(styles[0] > 0 && styles[1] > 0, "{styles:?}");
}

// ---------------------------------------------------------------- profiles

#[test]
fn a_curvature_profile_of_a_circle_is_a_closed_circuit_of_its_length() {
    let r = 25.0;
    let n = 300;
    let step = std::f64::consts::TAU * r / n as f64;
    let mut with_header = String::from("distance_m,curvature_1pm\n");
    let mut tab = String::new();
    for i in 0..n {
        writeln!(with_header, "{},{}", i as f64 * step, 1.0 / r).unwrap();
        writeln!(tab, "{}\t{}", i as f64 * step, 1.0 / r).unwrap();
    }
    for (name, text) in [("h.csv", &with_header), ("t.txt", &tab)] {
        let path = write("sources_profile", name, text);
        assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Curvature);
        let source = profile_csv::load(&path, &ImportOptions::default()).unwrap();
        assert_eq!(source.closed, Some(true), "{:?}", source.notes);
        let b = built(source);
        assert!((b.track.length_m() - std::f64::consts::TAU * r).abs() < 1e-6);
    }
    // Half the circle is an open course to its last sample.
    let half: String = std::iter::once("distance_m,curvature_1pm\n".to_string())
        .chain((0..=n / 2).map(|i| format!("{},{}\n", i as f64 * step, -1.0 / r)))
        .collect();
    let path = write("sources_profile", "half.csv", &half);
    let source = profile_csv::load(&path, &ImportOptions::default()).unwrap();
    assert_eq!(source.closed, Some(false));
    assert!((built(source).track.length_m() - std::f64::consts::PI * r).abs() < 1e-6);
}

#[test]
#[ignore = "needs ../shared/data"]
fn peer_profiles_run_as_closed_circuits_at_their_recorded_length() {
    let recorded = [
        ("Shanghai_5m.csv", 5341.4),
        ("Shanghai_1m.csv", 5341.4),
        ("Spielberg_5m.csv", 4285.0),
        ("Spielberg_1m.csv", 4285.0),
        ("Monza_5m.csv", 5758.2),
        ("Budapest_5m.csv", 4317.9),
    ];
    let mut times = Vec::new();
    for (file, length_m) in recorded {
        let path = shared(&format!("peer-profiles/{file}"));
        assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Curvature);
        let source = profile_csv::load(&path, &ImportOptions::default()).unwrap();
        assert_eq!(source.closed, Some(true), "{file}: {:?}", source.notes);
        let b = built(source);
        let t = lap_time_s(&b.track, Start::Flying);
        eprintln!(
            "peer {file}: {:.1} m (recorded {length_m} m), my20 flying lap {t:.2} s",
            b.track.length_m()
        );
        assert!(b.track.closed);
        assert!((b.track.length_m() - length_m).abs() < 0.5, "{file}");
        // An FSAE car on an F1 circuit: mean speed between 15 and 40 m/s.
        assert!(
            (length_m / 40.0..length_m / 15.0).contains(&t),
            "{file}: {t}"
        );
        times.push(t);
    }
    // The 1 m and 5 m profiles of one circuit give the same lap.
    assert!(rel(times[0], times[1]) < 0.01, "Shanghai {times:?}");
    assert!(rel(times[2], times[3]) < 0.01, "Spielberg {times:?}");
}

#[test]
#[ignore = "needs ../shared/data"]
fn openlapsim_michigan_profile_reads_as_an_unsigned_1070_m_course() {
    let path = shared("openlapsim/src/trackFiles/MichiganEndurance2014.txt");
    assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Curvature);
    let source = profile_csv::load(&path, &ImportOptions::default()).unwrap();
    let notes = source.notes.join("\n");
    assert!(notes.contains("never negative"), "{notes}");
    let b = built(source);
    let open = lap_time_s(&b.track, Start::Standing);
    let closed = built(
        profile_csv::load(
            &path,
            &ImportOptions {
                closed: Some(true),
                ..Default::default()
            },
        )
        .unwrap(),
    );
    let flying = lap_time_s(&closed.track, Start::Flying);
    eprintln!(
        "Michigan 2014: {:.1} m open, standing {open:.2} s; as a circuit {:.1} m, flying {flying:.2} s",
        b.track.length_m(),
        closed.track.length_m()
    );
    assert!(rel(b.track.length_m(), 1070.0) < 0.005);
    assert!(rel(closed.track.length_m(), 1070.0) < 0.005);
    // FSAE endurance laps of about 1 km take about a minute.
    assert!((45.0..90.0).contains(&open), "{open}");
    assert!(flying < open);
}

// ---------------------------------------------------------------- segments

/// A segment table for a generated track of straights and arcs.
fn segments_of(spec: &TrackSpec) -> String {
    let mut s = String::from("type,length_m,radius_m\n");
    for p in &spec.piece {
        match p {
            Piece::Straight { length_m } => writeln!(s, "Straight,{length_m},"),
            Piece::Arc {
                radius_m,
                angle_deg,
                turn,
            } => writeln!(
                s,
                "{},{},{radius_m}",
                if *turn == Turn::Left { "left" } else { "RIGHT" },
                radius_m * angle_deg.to_radians()
            ),
            other => panic!("not a straight or an arc: {other:?}"),
        }
        .unwrap();
    }
    s
}

/// At 0.1 m elements both lines are within 0.1 % of each other. (At 0.5 m the generated
/// track is 0.2–0.6 % faster: its elements at each straight–arc joint take the curvature
/// of a circle through both pieces, about half the arc's, while the profile's are exact;
/// the profile's lap time barely moves with element length, the points' converges to it.)
#[test]
fn a_segment_table_runs_as_fast_as_the_generated_track() {
    const ELEMENT_M: f64 = 0.1;
    for name in ["u_turn", "autocross", "oval"] {
        let spec: TrackSpec =
            toml::from_str(&std::fs::read_to_string(repo(&format!("tracks/{name}.toml"))).unwrap())
                .unwrap();
        let path = write(
            "sources_segments",
            &format!("{name}.csv"),
            &segments_of(&spec),
        );
        assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Segments);
        let source = segments_csv::load(&path, &ImportOptions::default()).unwrap();
        assert_eq!(
            source.closed,
            Some(spec.closed),
            "{name}: {:?}",
            source.notes
        );
        let b = build(
            source,
            &Processing {
                element_length_m: ELEMENT_M,
                smoothing: lapsim::track::source::Smoothing::Gaussian { sigma_m: 0.0 },
                closed: None,
            },
        )
        .unwrap();
        let generated = shipped_at(name, ELEMENT_M);
        let start = if spec.closed {
            Start::Flying
        } else {
            Start::Standing
        };
        let (t_seg, t_gen) = (lap_time_s(&b.track, start), lap_time_s(&generated, start));
        eprintln!(
            "segments {name}: {t_seg:.4} s vs generated {t_gen:.4} s ({:+.4} %), {:.2} m vs {:.2} m",
            100.0 * (t_seg / t_gen - 1.0),
            b.track.length_m(),
            generated.length_m()
        );
        assert!(rel(t_seg, t_gen) < 0.001, "{name}");
        assert!((b.track.length_m() - spec.length_m()).abs() < 1e-6);
    }
}

// ---------------------------------------------------------------- cones

/// A shuffled copy of a cone file (same header), to show the order does not matter.
fn shuffled(path: &Path, dir: &str) -> PathBuf {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let header = lines.remove(0);
    let mut rng = crate::common::Rng::new(7);
    for i in (1..lines.len()).rev() {
        lines.swap(i, rng.below(i + 1));
    }
    let mut out = format!("{header}\n");
    for l in lines {
        out.push_str(l);
        out.push('\n');
    }
    write(dir, path.file_name().unwrap().to_str().unwrap(), &out)
}

/// Import a cone map and check its centre line: closed, no fold (the build refuses one),
/// clear of every cone, and as long as the mean of the boundaries (within 5 %) where the
/// file lists each boundary in driving order. Otherwise (a tiny loop, its boundaries
/// ordered by the importer and checked to use every cone and close) its length lies
/// between the two boundaries'.
fn check_cones(path: &Path, in_file_order: bool) -> f64 {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(sniff_csv(path).unwrap(), CsvKind::Cones, "{name}");
    let cones_of = |tag| read_xy(path, 1, 2, Some((0, tag)));
    let (blue, yellow) = if in_file_order {
        (
            polyline_m(&cones_of("blue"), true),
            polyline_m(&cones_of("yellow"), true),
        )
    } else {
        let pts = |tag| -> Vec<nalgebra::Point2<f64>> {
            cones_of(tag)
                .iter()
                .map(|p| nalgebra::Point2::new(p[0], p[1]))
                .collect()
        };
        let start = pts("car_start")[0];
        let (_, (l, r)) = cones::centre_line(&pts("blue"), &pts("yellow"), start).unwrap();
        for b in [&l, &r] {
            assert!(b.closed && b.unused == 0, "{name}: {b:?}");
        }
        (l.length_m(), r.length_m())
    };
    let mean = 0.5 * (blue + yellow);
    let source = cones::load(path, &ImportOptions::default()).unwrap();
    let b = build(source, &processing(1.0)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let shuffled_b = build(
        cones::load(
            &shuffled(path, "sources_cones_shuffled"),
            &ImportOptions::default(),
        )
        .unwrap(),
        &processing(1.0),
    )
    .unwrap();
    eprintln!(
        "cones {name}: centre {:.1} m (shuffled {:.1} m), boundaries {blue:.1} / {yellow:.1} m, closed {}; {:?}",
        b.track.length_m(),
        shuffled_b.track.length_m(),
        b.track.closed,
        b.notes
    );
    let all_cones: Vec<[f64; 2]> = ["blue", "yellow"]
        .iter()
        .flat_map(|t| cones_of(t))
        .collect();
    let clearance_m = b
        .points_m
        .iter()
        .map(|p| {
            all_cones
                .iter()
                .map(|c| (c[0] - p.x).hypot(c[1] - p.y))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(f64::INFINITY, f64::min);
    eprintln!("cones {name}: closest cone to the centre line {clearance_m:.2} m");
    assert!(b.track.closed, "{name}");
    assert!(clearance_m > 0.75, "{name}: {clearance_m}");
    if in_file_order {
        assert!(rel(b.track.length_m(), mean) < 0.05, "{name}");
    } else {
        assert!(
            (blue.min(yellow)..blue.max(yellow)).contains(&b.track.length_m()),
            "{name}"
        );
    }
    assert!(
        rel(shuffled_b.track.length_m(), b.track.length_m()) < 0.01,
        "{name}"
    );
    b.track.length_m()
}

#[test]
fn a_generated_ring_of_shuffled_cones_gives_its_centre_circle() {
    let mut rng = crate::common::Rng::new(3);
    let mut rows: Vec<String> = Vec::new();
    for (tag, r, n) in [("blue", 18.5, 40), ("yellow", 21.5, 46)] {
        for i in 0..n {
            let t = std::f64::consts::TAU * (i as f64 + rng.range(-0.2, 0.2)) / n as f64;
            rows.push(format!(
                "{tag},{},{},0,0.01,0.01,0.0",
                r * t.cos(),
                r * t.sin()
            ));
        }
    }
    for y in [-0.5, 0.5] {
        rows.push(format!("big_orange,{y},-18.3,0,0,0,0"));
        rows.push(format!("big_orange,{y},-21.7,0,0,0,0"));
    }
    for i in (1..rows.len()).rev() {
        rows.swap(i, rng.below(i + 1));
    }
    let text = format!(
        "tag,x,y,direction,x_variance,y_variance,xy_covariance\n{}\n",
        rows.join("\n")
    );
    let path = write("sources_cones", "ring.csv", &text);
    let b = build(
        cones::load(&path, &ImportOptions::default()).unwrap(),
        &processing(1.0),
    )
    .unwrap();
    let r = b.track.length_m() / std::f64::consts::TAU;
    eprintln!(
        "cone ring: centre radius {r:.3} m (true 20 m); {:?}",
        b.notes
    );
    assert!(b.track.closed);
    assert!(rel(r, 20.0) < 0.01, "{r}");
    // Blue on the left: counter-clockwise, so the track turns left.
    assert!(
        b.track
            .elements
            .iter()
            .filter(|e| e.curvature_1pm > 0.0)
            .count()
            > b.track.elements.len() / 2
    );
    // Starts at the orange cones (x = 0, y = −20).
    assert!(
        (b.track.start - nalgebra::Point2::new(0.0, -20.0)).norm() < 2.0,
        "{}",
        b.track.start
    );
}

#[test]
#[ignore = "needs ../shared/data"]
fn eufs_and_epfl_cone_maps_give_their_centre_lines() {
    for (file, in_order) in [
        ("small_track.csv", true),
        ("Hairpin_02_03_2023.csv", false),
        ("FSDS_Training.csv", true),
    ] {
        {
            let path = shared(&format!("eufs-sim-qut/csv/{file}"));
            check_cones(&path, in_order);
        }
    }
    for n in 1..=5 {
        {
            let path = shared(&format!(
                "epfl-track-database/data/track_{n}/track_{n}_cones.csv"
            ));
            let l = check_cones(&path, true);
            assert!((280.0..450.0).contains(&l), "track_{n}: {l}");
            // EPFL's own centre line of the same track.
            let line = path.with_file_name(format!("track_{n}_center_line.csv"));
            let truth = polyline_m(&read_xy(&line, 0, 1, None), true);
            eprintln!("cones track_{n}: centre {l:.1} m vs EPFL centre line {truth:.1} m");
            assert!(rel(l, truth) < 0.02, "track_{n}: {l} vs {truth}");
        }
    }
}

// ---------------------------------------------------------------- bad input

#[test]
fn bad_csv_files_are_refused_with_file_and_line_or_column() {
    let check = |name: &str,
                 text: &str,
                 load: fn(&Path, &ImportOptions) -> lapsim::Result<TrackSource>,
                 wants: &[&str]| {
        let path = write("sources_bad", name, text);
        let err = load(&path, &ImportOptions::default()).unwrap_err();
        let msg = err.to_string();
        assert_eq!(err.exit_code(), 2, "{msg}");
        assert!(msg.contains(name), "{msg}");
        for w in wants {
            assert!(msg.contains(w), "{name}: `{w}` not in: {msg}");
        }
        assert!(!msg.contains('\n'), "one line: {msg}");
    };
    // No coordinate columns: the columns it has and what was expected.
    check(
        "nocoords.csv",
        "time_s,speed_mps\n0,1\n1,2\n2,3\n",
        gps_csv::load,
        &[
            "line 1",
            "latitude",
            "columns time_s, speed_mps",
            "gps_latitude_deg",
        ],
    );
    check(
        "noxy.csv",
        "east,north\n0,1\n1,2\n2,3\n",
        xy_csv::load,
        &["line 1", "x column", "columns east, north"],
    );
    // A broken row: too short to hold latitude and longitude.
    check(
        "short.csv",
        "time_s,lat,lon\n0,42.0,-84.0\n1,42.0001\n2,42.0002,-84.0\n",
        gps_csv::load,
        &["line 3", "has 2 cells"],
    );
    check(
        "badcell.csv",
        "x,y\n0,0\n1,oops\n2,0\n",
        xy_csv::load,
        &["line 3", "column `y`", "expected a number", "`oops`"],
    );
    // No fix at all.
    check(
        "nofix.csv",
        "lat,lon\nNaN,NaN\n0,0\n,\n",
        gps_csv::load,
        &["no row has a GPS fix", "`lat`", "`lon`"],
    );
    // Too few usable points (the rest is standstill).
    check(
        "two.csv",
        "lat,lon\n42.0,-84.0\n42.0,-84.0\n42.0001,-84.0\n42.0001,-84.0\n",
        gps_csv::load,
        &["2 usable GPS fixes", "at least 3"],
    );
    check(
        "profile.csv",
        "distance_m,curvature_1pm\n0,0\n5,0.01\n4,0.02\n",
        profile_csv::load,
        &["line 4", "distance must increase"],
    );
    check(
        "segments.csv",
        "type,length_m,radius_m\nstraight,10,\nhairpin,5,3\n",
        segments_csv::load,
        &[
            "line 3",
            "column `type`",
            "straight, left or right",
            "`hairpin`",
        ],
    );
    check(
        "segradius.csv",
        "type,length_m,radius_m\nleft,10,-3\n",
        segments_csv::load,
        &["line 2", "column `radius_m`", "above 0"],
    );
    check(
        "cones.csv",
        "tag,x,y\nblue,0,0\nblue,1,0\nyellow,0,3\n",
        cones::load,
        &["1 yellow", "at least 2 of each"],
    );
    let path = write("sources_bad", "unknown.csv", "a,b\n1,2\n");
    let msg = sniff_csv(&path).unwrap_err().to_string();
    assert!(
        msg.contains("unknown.csv") && msg.contains("line 1") && msg.contains("columns a, b"),
        "{msg}"
    );
}
