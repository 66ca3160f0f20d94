//! What a user sees of the road (issue 17): `velocity.csv`'s road columns, sectors by
//! distance (`--sectors`) and their times in the summary, `compare`'s per-sector deltas,
//! `elevation.png`, and `lapsim track`'s climb, grades, banking, grip and sectors.

use crate::common::{lapsim, my20, shipped, temp_dir};
use lapsim::track::{Road, Track};
use lapsim::RunOptions;

const ROAD_COLUMNS: [&str; 5] = ["z_m", "grade_pct", "bank_deg", "grip_factor", "sector"];

fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

fn run_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["run", "--format", "json", "--no-plots"];
    all.extend(args);
    let o = lapsim(&all);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn the_road_columns_follow_the_pack_columns_with_neutral_values_on_a_flat_track() {
    let out = temp_dir("road_outputs_columns");
    let o = lapsim(&[
        "run",
        "--track",
        "tracks/autocross.toml",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out.join("velocity.csv"));
    // Today's 27 columns as they were, then the road's five.
    assert_eq!(header.len(), 32);
    assert_eq!(header[26], "pack_temperature_c");
    assert_eq!(header[..27], lapsim::output::csv::VELOCITY_COLUMNS[..27]);
    assert_eq!(header[27..], ROAD_COLUMNS);
    assert!(!rows.is_empty());
    for row in &rows {
        assert_eq!(row.len(), 32);
        // Level, unbanked, at the tyres' own grip, all in the first sector (counted from 1).
        assert_eq!(num(&row[27]), 0.0, "z_m");
        assert_eq!(num(&row[28]), 0.0, "grade_pct");
        assert_eq!(num(&row[29]), 0.0, "bank_deg");
        assert_eq!(num(&row[30]), 1.0, "grip_factor");
        assert_eq!(row[31], "1", "sector");
    }
    // One sector: no sector lines in the text.
    let o = lapsim(&[
        "run",
        "--track",
        "tracks/autocross.toml",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("sectors"));
}

#[test]
fn sector_times_sum_to_the_lap_and_are_the_time_between_their_boundaries() {
    let car = my20();
    let track = shipped("autocross");
    let plain = lapsim::simulate(&car, &track, &RunOptions::default()).unwrap();
    let asked = [0.0, 200.0, 450.0, 700.0];
    let track = track.with_sector_starts(&asked).unwrap();
    let lap = lapsim::simulate(&car, &track, &RunOptions::default()).unwrap();
    // Sector lines do not move the lap.
    assert_eq!(lap.summary.lap_time_s, plain.summary.lap_time_s);
    let sectors = lap.sectors();
    assert_eq!(sectors.len(), 4);
    let sum: f64 = sectors.iter().map(|s| s.time_s).sum();
    assert!((sum - lap.summary.lap_time_s).abs() < 1e-9, "{sum}");
    let longest = track
        .elements
        .iter()
        .map(|e| e.length_m)
        .fold(0.0, f64::max);
    for (k, s) in sectors.iter().enumerate() {
        assert_eq!(s.sector as usize, k + 1);
        assert_eq!(s.name, format!("S{}", k + 1));
        // A sector begins at the first element boundary at or after the distance asked.
        assert!(s.start_m >= asked[k] - 1e-9 && s.start_m < asked[k] + longest);
        let end_asked = asked.get(k + 1).copied().unwrap_or(lap.summary.distance_m);
        assert!(s.end_m >= end_asked - 1e-9 && s.end_m < end_asked + longest);
        // Its time is the time at its end less the time at its start, by the lap's own
        // kinematics between nodes (constant acceleration within an element).
        let between = lap.at_distance(s.end_m).0 - lap.at_distance(s.start_m).0;
        assert!(
            (s.time_s - between).abs() < 1e-9,
            "{}: {}",
            s.name,
            s.time_s
        );
        assert!(s.min_speed_mps > 0.0 && s.min_speed_mps <= s.max_speed_mps);
        assert!(s.max_speed_mps <= lap.summary.max_speed_mps);
    }
    for w in sectors.windows(2) {
        assert_eq!(w[0].end_m, w[1].start_m);
    }
    // The sector column of each element is the sector its start lies in.
    for (e, r) in track.elements.iter().zip(&lap.elements) {
        let start = e.end_distance_m - e.length_m;
        let k = asked.iter().rposition(|&a| start >= a - 1e-6).unwrap() as u32;
        // Within rounding of a boundary an element may go either way.
        let near = asked.iter().any(|&a| (start - a).abs() < 1e-6);
        assert!(r.sector == k || near, "element {} at {start}", r.element);
    }
}

#[test]
fn sectors_reach_the_summary_json_text_and_velocity_csv() {
    let out = temp_dir("road_outputs_sectors_cli");
    let o = lapsim(&[
        "run",
        "--track",
        "tracks/autocross.toml",
        "--sectors",
        "0,300,600",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    for name in ["S1", "S2", "S3"] {
        assert!(text.contains(name), "{text}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let sectors = json["sectors"].as_array().unwrap();
    assert_eq!(sectors.len(), 3);
    let lap_s = json["lap_time_s"].as_f64().unwrap();
    let sum: f64 = sectors.iter().map(|s| s["time_s"].as_f64().unwrap()).sum();
    assert!((sum - lap_s).abs() < 1e-9);
    assert_eq!(json["road"]["sectors"], 3);
    // velocity.csv: the sector column counts from 1 and each sector's rows take its time
    // (written to 6 decimals).
    let (_, rows) = read_csv(&out.join("velocity.csv"));
    for (k, s) in sectors.iter().enumerate() {
        let mine: Vec<&Vec<String>> = rows
            .iter()
            .filter(|r| r[31] == (k + 1).to_string())
            .collect();
        assert!(!mine.is_empty());
        let before = rows
            .iter()
            .take_while(|r| r[31] != (k + 1).to_string())
            .last()
            .map_or(0.0, |r| num(&r[10]));
        let t = num(&mine.last().unwrap()[10]) - before;
        assert!((t - s["time_s"].as_f64().unwrap()).abs() < 2e-6);
        assert!((num(&mine.last().unwrap()[5]) - s["end_m"].as_f64().unwrap()).abs() < 1e-4);
    }
    // Without --sectors the JSON has the one sector, the whole lap.
    let json = run_json(&["--track", "tracks/autocross.toml"]);
    let sectors = json["sectors"].as_array().unwrap();
    assert_eq!(sectors.len(), 1);
    assert_eq!(sectors[0]["start_m"], 0.0);
    assert_eq!(sectors[0]["time_s"], json["lap_time_s"]);
    assert_eq!(json["road"]["climb_m"], 0.0);
}

#[test]
fn bad_sector_lists_are_refused_with_exit_2_naming_the_flag() {
    for (command, list, words) in [
        ("run", "0,600,300", "increasing"),
        ("run", "0,300,300", "increasing"),
        ("run", "0,900", "beyond the lap"),
        ("run", "0,300,x", "'x'"),
        ("run", "0,,300", "expected distances"),
        ("run", "-10,300", "starts at 0 m"),
        ("run", "0,inf", "expected distances"),
        ("track", "0,900", "beyond the lap"),
        ("compare", "0,600,300", "increasing"),
    ] {
        let out = temp_dir("road_outputs_bad_sectors");
        let mut args = vec![
            command,
            "--track",
            "tracks/autocross.toml",
            "--sectors",
            list,
            "--out",
            out.to_str().unwrap(),
        ];
        if command == "compare" {
            args.extend(["--log", "tracks/autocross.toml"]);
        }
        let o = lapsim(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{command} {list}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.contains("--sectors") && err.contains(words),
            "{list}: {err}"
        );
        assert!(!out.join("velocity.csv").exists() && !out.join("track.csv").exists());
    }
}

/// The 1000 m straight, 3 % up for its first half and 3 % down for its second: the height
/// of each element's end from its length along the road and its grade.
fn hill() -> Track {
    let mut track = shipped("top_speed");
    let theta = 0.03f64.atan();
    let mut z = 0.0;
    for e in &mut track.elements {
        let grade = if e.end_distance_m <= 500.0 {
            theta
        } else {
            -theta
        };
        z += e.length_m * grade.sin();
        e.road = Road::new(grade, 0.0, 0.0, 1.0).at(z, 0);
    }
    track
}

#[test]
fn elevation_png_is_drawn_for_a_track_with_height_and_not_for_a_flat_one() {
    let car = my20();
    let track = hill().with_sector_starts(&[0.0, 500.0]).unwrap();
    assert!(track.has_height());
    let lap = lapsim::simulate(&car, &track, &RunOptions::default()).unwrap();
    let files = lapsim::output::plot::all(&lap, &track, "MY20 on a hill", "lap", None).unwrap();
    // Kept in the test's folder for a look.
    let dir = temp_dir("road_outputs_hill");
    lapsim::output::write_files(&dir, &files).unwrap();
    let png = &files
        .iter()
        .find(|f| f.0 == "elevation.png")
        .expect("elevation.png for a track with height")
        .1;
    let img = image::load_from_memory_with_format(png, image::ImageFormat::Png).unwrap();
    assert_eq!((img.width(), img.height()), lapsim::output::plot::SIZE_PX);
    // The climb: 500 m at 3 % is 15 m of height along the road (500 sin θ by the road's
    // length, within an element of the top).
    let r = track.road_summary();
    let expect = 500.0 * 0.03f64.atan().sin();
    assert!((r.climb_m - expect).abs() < 0.03, "{r:?}");
    assert!((r.steepest_grade_pct - 3.0).abs() < 1e-9);
    assert_eq!(r.sectors, 2);

    let flat = shipped("top_speed");
    let lap = lapsim::simulate(&car, &flat, &RunOptions::default()).unwrap();
    let files = lapsim::output::plot::all(&lap, &flat, "MY20", "lap", None).unwrap();
    assert!(files.iter().all(|f| f.0 != "elevation.png"));
    // Nor does `lapsim run` write one on a flat track.
    let out = temp_dir("road_outputs_no_elevation");
    let o = lapsim(&[
        "run",
        "--track",
        "tracks/acceleration.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("velocity_distance.png").exists());
    assert!(!out.join("elevation.png").exists());
}

/// A log of `car` on the autocross, one sample per element end with its time.
fn log_of(car: &lapsim::car::CarSpec, dir: &str) -> String {
    let lap = lapsim::simulate(car, &shipped("autocross"), &RunOptions::default()).unwrap();
    let mut text = String::from("distance_m,speed_mps,time_s\n");
    for r in &lap.elements {
        text.push_str(&format!(
            "{:.4},{:.6},{:.6}\n",
            r.distance_m, r.v_out_mps, r.time_s
        ));
    }
    let path = temp_dir(dir).join("log.csv");
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn compare_deltas_per_sector_sum_to_the_lap_delta() {
    // The log is a heavier car's lap: the simulation gains on it.
    let mut heavy = my20();
    heavy.mass_kg += 40.0;
    let log = log_of(&heavy, "road_outputs_compare");
    let compare = |sectors: Option<&str>| -> serde_json::Value {
        let mut args = vec![
            "compare",
            "--track",
            "tracks/autocross.toml",
            "--log",
            &log,
            "--format",
            "json",
            "--no-plots",
        ];
        if let Some(s) = sectors {
            args.extend(["--sectors", s]);
        }
        let o = lapsim(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let json = compare(Some("0,250,500"));
    let lap_delta =
        json["lap_time_sim_s"].as_f64().unwrap() - json["lap_time_log_s"].as_f64().unwrap();
    assert!(lap_delta < -0.1, "the lighter car is faster: {lap_delta}");
    let sectors = json["sectors"].as_array().unwrap();
    assert_eq!(sectors.len(), 3);
    let f = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap();
    let sum: f64 = sectors.iter().map(|s| f(s, "delta_s")).sum();
    assert!((sum - lap_delta).abs() < 1e-9, "{sum} vs {lap_delta}");
    let sim: f64 = sectors.iter().map(|s| f(s, "time_sim_s")).sum();
    assert!((sim - json["lap_time_sim_s"].as_f64().unwrap()).abs() < 1e-9);
    for s in sectors {
        // Gained in every sector (the heavier car is slower everywhere it is limited).
        assert!(f(s, "delta_s") < 0.0, "{s}");
        assert!((f(s, "time_sim_s") - f(s, "time_log_s") - f(s, "delta_s")).abs() < 1e-9);
    }
    // The text has a line per sector; without sectors there are none.
    let o = lapsim(&[
        "compare",
        "--track",
        "tracks/autocross.toml",
        "--log",
        &log,
        "--sectors",
        "0,250,500",
        "--no-plots",
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("sectors") && text.contains("S3"), "{text}");
    assert!(compare(None).get("sectors").is_none());
}

#[test]
fn lapsim_track_reports_the_sectors_and_a_level_road() {
    let out = temp_dir("road_outputs_track");
    let o = lapsim(&[
        "track",
        "--track",
        "tracks/autocross.toml",
        "--sectors",
        "0,400",
        "--format",
        "json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let sectors = json["sectors"].as_array().unwrap();
    assert_eq!(sectors.len(), 2);
    assert_eq!(sectors[0]["start_m"], 0.0);
    assert_eq!(sectors[0]["end_m"], sectors[1]["start_m"]);
    assert_eq!(sectors[1]["end_m"], json["length_m"]);
    let s1 = sectors[1]["start_m"].as_f64().unwrap();
    assert!((400.0..401.0).contains(&s1), "{s1}");
    // track.csv: the point's columns, then the road's, level, with the sector of the
    // element ending at each point (the start: the first's).
    let (header, rows) = read_csv(&out.join("track.csv"));
    assert_eq!(header[..4], ["x_m", "y_m", "distance_m", "radius_m"]);
    assert_eq!(header[4..], ROAD_COLUMNS);
    for row in &rows {
        assert_eq!(
            [num(&row[4]), num(&row[5]), num(&row[6]), num(&row[7])],
            [0.0, 0.0, 0.0, 1.0]
        );
        let d = num(&row[2]);
        let expect = if d <= s1 + 1e-3 { "1" } else { "2" };
        assert_eq!(row[8], expect, "at {d} m");
    }
    let road = &json["road"];
    for key in ["climb_m", "steepest_grade_pct", "max_bank_deg"] {
        assert_eq!(road[key], 0.0, "{key}");
    }
    assert_eq!(road["min_grip_factor"], 1.0);
    assert_eq!(road["max_grip_factor"], 1.0);
    let o = lapsim(&[
        "track",
        "--track",
        "tracks/autocross.toml",
        "--sectors",
        "0,400",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("sectors       S1 0.0–"), "{text}");
    assert!(
        !text.contains("road "),
        "a level road has no road line: {text}"
    );
}

/// The speed cap of the rpm limit: v = rpm/60 · 2π r / G.
fn cap_mps(car: &lapsim::car::CarSpec) -> f64 {
    car.powertrain.max_rpm / 60.0 * std::f64::consts::TAU * car.tire.radius_m
        / car.powertrain.gear_ratio.unwrap()
}

#[test]
fn a_sector_driven_at_the_rpm_cap_takes_its_length_over_the_cap_speed() {
    // On the 1000 m straight the car reaches its rpm cap in under 100 m and holds it: the
    // second half is driven at the cap, so its sector time is 500 m / v_cap, by hand.
    let car = my20();
    let track = shipped("top_speed")
        .with_sector_starts(&[0.0, 500.0])
        .unwrap();
    let lap = lapsim::simulate(&car, &track, &RunOptions::default()).unwrap();
    let s = &lap.sectors()[1];
    assert_eq!(s.name, "S2");
    assert!((s.start_m - 500.0).abs() < 1e-6 && (s.end_m - 1000.0).abs() < 1e-6);
    let v = cap_mps(&car);
    assert!((s.min_speed_mps - v).abs() < 1e-6 && (s.max_speed_mps - v).abs() < 1e-6);
    let expect_s = (s.end_m - s.start_m) / v;
    assert!(
        (s.time_s - expect_s).abs() < 1e-6,
        "{} vs {expect_s}",
        s.time_s
    );
    let s1 = &lap.sectors()[0];
    assert!(s1.time_s > 500.0 / v, "the first sector starts from rest");
}

#[test]
fn the_run_summary_has_a_road_line_and_the_json_its_climb_on_a_hill() {
    let car = my20();
    let track = hill();
    let lap = lapsim::simulate(&car, &track, &RunOptions::default()).unwrap();
    let info = lapsim::output::summary::RunInfo {
        car: car.name.clone(),
        track: track.name.clone(),
        start: "standing",
        closed: false,
        element_length_m: 0.5,
        tolerance_mps: 1e-3,
        overrides: vec![],
        lap_time_error_s: 0.0,
        lap_tolerance_s: None,
        lap_time_geometry_s: None,
        fuel: None,
        vehicle_model: "single_mass",
        accumulator: None,
        road: track.road_summary(),
    };
    let text = lapsim::output::summary::text(&lap, &info);
    // 500 m up at 3 % and back down: 500 sin(atan 0.03) = 14.99 m of climb.
    assert!(
        text.contains(
            "road          climb 15.0 m (heights +0.0 to +15.0 m), grades -3.0 to +3.0 %"
        ),
        "{text}"
    );
    assert!(!text.contains("sectors"), "one sector: no table\n{text}");
    let json: serde_json::Value =
        serde_json::from_str(&lapsim::output::summary::json_text(&lap, &info)).unwrap();
    let climb = json["road"]["climb_m"].as_f64().unwrap();
    assert!(
        (climb - 500.0 * 0.03f64.atan().sin()).abs() < 0.03,
        "{climb}"
    );
    assert!((json["road"]["descent_m"].as_f64().unwrap() - climb).abs() < 0.03);
    assert_eq!(json["sectors"].as_array().unwrap().len(), 1);
}
