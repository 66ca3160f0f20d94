//! The track-import seam as a user meets it: `lapsim track`, sidecar files, the PNG
//! guard and the import flags (the extraction itself is tested in `raster`).

use crate::cli::refused;
use crate::common::{lapsim, temp_dir};
use std::path::{Path, PathBuf};

/// A small PNG: white with a red square outline, plus a sidecar text if given.
fn map_png(dir: &str, sidecar: Option<&str>) -> PathBuf {
    let dir = temp_dir(dir);
    let path = dir.join("map.png");
    let mut img = image::RgbaImage::from_pixel(200, 120, image::Rgba([255, 255, 255, 255]));
    for i in 20..180 {
        for w in 0..5 {
            img.put_pixel(i, 20 + w, image::Rgba([220, 30, 30, 255]));
            img.put_pixel(i, 95 + w, image::Rgba([220, 30, 30, 255]));
        }
    }
    img.save(&path).unwrap();
    if let Some(text) = sidecar {
        std::fs::write(dir.join("map.toml"), text).unwrap();
    }
    path
}

#[test]
fn track_writes_the_points_csv_and_a_summary() {
    let out = temp_dir("import_track_cmd");
    let o = lapsim(&[
        "track",
        "--track",
        "tracks/u_turn.toml",
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["closed"], false);
    assert_eq!(json["segments"], 3);
    let length = json["length_m"].as_f64().unwrap();
    let tightest = json["tightest_radius_m"].as_f64().unwrap();
    let csv = std::fs::read_to_string(out.join("track.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "x_m,y_m,distance_m,radius_m,z_m,grade_pct,bank_deg,grip_factor,sector"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len() as u64, json["elements"].as_u64().unwrap() + 1);
    assert_eq!(rows[0][2], 0.0);
    assert!((rows[rows.len() - 1][2] - length).abs() < 1e-3);
    // Distances grow by the step between the points.
    for w in rows.windows(2) {
        let step = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
        assert!((w[1][2] - w[0][2] - step).abs() < 1e-3);
    }
    let min_r = rows.iter().map(|r| r[3]).fold(f64::INFINITY, f64::min);
    assert!((min_r - tightest).abs() < 1e-3);
    // A generated track without smoothing has no import plots.
    assert!(!out.join("smoothing.png").exists());
}

#[test]
fn smoothing_a_generated_track_is_plotted_and_cuts_the_hairpin() {
    let out = temp_dir("import_smoothing");
    let o = lapsim(&[
        "track",
        "--track",
        "tracks/autocross.toml",
        "--smoothing",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // A Gaussian of σ pulls a 6 m hairpin in by about σ²/(2R) = 0.33 m.
    let r = json["tightest_radius_m"].as_f64().unwrap();
    assert!((5.5..5.9).contains(&r), "{r}");
    let img = image::open(out.join("smoothing.png")).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1600, 900));
    let coloured = img
        .pixels()
        .filter(|p| p.0.iter().max().unwrap() - p.0.iter().min().unwrap() > 80)
        .count();
    assert!(coloured > 2000, "traces drawn: {coloured}");
}

#[test]
fn reverse_drives_a_circuit_the_other_way() {
    let fwd = lapsim(&[
        "track",
        "--track",
        "tracks/oval.toml",
        "--no-plots",
        "--format",
        "json",
        "--out",
        temp_dir("import_fwd").to_str().unwrap(),
    ]);
    let rev_dir = temp_dir("import_rev");
    let rev = lapsim(&[
        "track",
        "--track",
        "tracks/oval.toml",
        "--reverse",
        "--format",
        "json",
        "--out",
        rev_dir.to_str().unwrap(),
    ]);
    assert!(
        rev.status.success(),
        "{}",
        String::from_utf8_lossy(&rev.stderr)
    );
    let (f, r): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&fwd.stdout).unwrap(),
        serde_json::from_slice(&rev.stdout).unwrap(),
    );
    assert!(
        ((f["length_m"].as_f64().unwrap() / r["length_m"].as_f64().unwrap()) - 1.0).abs() < 1e-3
    );
    let csv = std::fs::read_to_string(rev_dir.join("track.csv")).unwrap();
    let second: Vec<f64> = csv
        .lines()
        .nth(2)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // The oval starts on its bottom straight heading +x; reversed, it heads −x.
    assert!(second[0] < 0.0, "{second:?}");
}

#[test]
fn a_png_without_scale_or_colour_is_refused_with_what_to_pass() {
    let png = map_png("import_no_scale", None);
    let p = png.to_str().unwrap();
    refused(
        "png_no_colour",
        &["--track", p, "--scale", "0.5"],
        &[
            "map.png",
            "no track colour given",
            "--track-color",
            "map.toml",
        ],
    );
    refused(
        "png_no_scale",
        &["--track", p, "--track-color", "#DC1E1E"],
        &["map.png", "no scale", "--scale", "--track-length"],
    );
    refused(
        "png_both_scales",
        &["--track", p, "--scale", "1", "--track-length", "800"],
        &["--scale", "--track-length"],
    );
    refused(
        "png_bad_colour",
        &["--track", p, "--track-color", "red"],
        &["--track-color", "#RRGGBB"],
    );
    refused(
        "png_bad_start",
        &["--track", p, "--start-px", "10;20"],
        &["--start-px", "X,Y"],
    );
    refused(
        "png_bad_tolerance",
        &["--track", p, "--color-tolerance", "-3"],
        &["--color-tolerance"],
    );
}

#[test]
fn sidecar_values_are_checked_with_their_file_and_line() {
    let png = map_png(
        "import_sidecar_bad",
        Some("track_color = \"#DC1E1E\"\nscale_m_per_px = -2\n"),
    );
    refused(
        "sidecar_scale",
        &["--track", png.to_str().unwrap()],
        &["map.toml", "line 2", "scale_m_per_px"],
    );
    let png = map_png(
        "import_sidecar_unknown",
        Some("track_colour = \"#DC1E1E\"\n"),
    );
    refused(
        "sidecar_unknown",
        &["--track", png.to_str().unwrap()],
        &["map.toml", "line 1", "unknown field `track_colour`"],
    );
    let png = map_png(
        "import_sidecar_start",
        Some("track_color = \"#DC1E1E\"\nscale_m_per_px = 1\nstart_px = [1, 2, 3]\n"),
    );
    refused(
        "sidecar_start",
        &["--track", png.to_str().unwrap()],
        &["map.toml", "line 3", "start_px", "[x, y]"],
    );
    let png = map_png(
        "import_sidecar_colour",
        Some("track_color = \"crimson\"\nscale_m_per_px = 1\n"),
    );
    refused(
        "sidecar_colour",
        &["--track", png.to_str().unwrap()],
        &["map.toml", "line 1", "#RRGGBB"],
    );
    // The sidecar itself given as the track points at its map.
    let side = png.with_extension("toml");
    refused(
        "sidecar_as_track",
        &["--track", side.to_str().unwrap()],
        &["sidecar of the course map", "map.png"],
    );
}

#[test]
fn a_file_that_is_not_a_png_or_is_too_large_is_refused_before_decoding() {
    let dir = temp_dir("import_not_png");
    let fake = dir.join("fake.png");
    std::fs::write(&fake, b"this is not an image").unwrap();
    refused(
        "png_fake",
        &[
            "--track",
            fake.to_str().unwrap(),
            "--scale",
            "1",
            "--track-color",
            "#FF0000",
        ],
        &["fake.png", "not a readable PNG"],
    );
    // A valid PNG header claiming 40 000 × 40 000 px: refused from its header alone.
    let huge = dir.join("huge.png");
    std::fs::write(&huge, png_header(40_000, 40_000)).unwrap();
    refused(
        "png_huge",
        &[
            "--track",
            huge.to_str().unwrap(),
            "--scale",
            "1",
            "--track-color",
            "#FF0000",
        ],
        &["huge.png", "40000 × 40000", "over the limit"],
    );
}

/// The signature and IHDR chunk of an 8-bit RGBA PNG of `w` × `h`, with no image data.
fn png_header(w: u32, h: u32) -> Vec<u8> {
    let mut ihdr = Vec::new();
    ihdr.extend(b"IHDR");
    ihdr.extend(w.to_be_bytes());
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    let mut out = vec![0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
    out.extend(13u32.to_be_bytes());
    out.extend(&ihdr);
    out.extend(crc32(&ihdr).to_be_bytes());
    out
}

fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in data {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

#[test]
fn compare_without_a_log_on_a_track_without_speed_says_what_to_pass() {
    let o = lapsim(&["compare", "--track", "tracks/u_turn.toml", "--no-plots"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--log") && err.contains("no logged speed"),
        "{err}"
    );
    let _ = Path::new("");
}

#[test]
fn the_shipped_course_map_drives_like_the_pieces_it_was_drawn_from() {
    // tracks/fsae_autocross.png is drawn from tracks/autocross.toml: the image import,
    // through skeleton, scale, smoothing and resampling, must give the same course.
    let truth = lapsim::input::load_track(
        &crate::common::repo("tracks/autocross.toml"),
        &Default::default(),
    )
    .unwrap();
    let map = lapsim::input::tracks::load(
        &crate::common::repo("tracks/fsae_autocross.png"),
        &Default::default(),
    )
    .unwrap();
    let track = &map.built.track;
    assert!(!track.closed);
    assert!(
        crate::common::rel(track.length_m(), truth.length_m()) < 0.01,
        "{} vs {}",
        track.length_m(),
        truth.length_m()
    );
    let car = crate::common::my20();
    let opts = lapsim::RunOptions::default();
    let t_map = lapsim::simulate(&car, track, &opts)
        .unwrap()
        .summary
        .lap_time_s;
    let t_truth = lapsim::simulate(&car, &truth, &opts)
        .unwrap()
        .summary
        .lap_time_s;
    // Issue 13's target for a map at 0.2 m/px: 0.5 % of the pieces' lap. This hard-edged
    // 10 px line reads within 0.01 % with its steps of curvature put back (0.27 % fast
    // while a run on a blurred ramp was kept at its hairpins' entries and exits, 1.1 %
    // before the steps were put back; examples/map_accuracy.rs measures the sweep).
    // Held at 0.1 %.
    assert!(
        crate::common::rel(t_map, t_truth) < 0.001,
        "map {t_map} s, pieces {t_truth} s"
    );
    // Start where the sidecar says and finish where the pieces end (metres from the
    // image's origin: compare shapes after moving both starts to the origin).
    let end = |t: &lapsim::track::Track| t.elements.last().unwrap().end - t.start;
    assert!(
        (end(track) - end(&truth)).norm() < 3.0,
        "{} vs {}",
        end(track),
        end(&truth)
    );
    // Every point of the imported line lies within 0.5 m of the true line.
    let truth_pts: Vec<_> = std::iter::once(truth.start)
        .chain(truth.elements.iter().map(|e| e.end))
        .map(|p| p - truth.start)
        .collect();
    let mut worst = 0.0f64;
    for p in &map.built.points_m {
        let q = p - track.start;
        let d = truth_pts
            .iter()
            .map(|t| (t - q).norm())
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(d);
    }
    assert!(worst < 0.5, "a point is {worst} m off the drawn course");
}

#[test]
fn the_default_track_is_the_course_map_and_its_import_plots_are_drawn() {
    let out = temp_dir("import_default_map");
    let o = lapsim(&["track", "--out", out.to_str().unwrap(), "--format", "json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["file"], "tracks/fsae_autocross.png");
    assert_eq!(json["smoothing_m"], 0.0, "from the sidecar");
    let overlay = image::open(out.join("points_overlay.png"))
        .unwrap()
        .to_rgb8();
    let (w, h) = overlay.dimensions();
    assert!(w >= 600 && h > w, "the map's portrait shape: {w} × {h}");
    // The extracted line (blue) is drawn over the lightened map (red course pixels
    // lightened towards pink); the start arrow is green.
    let count = |f: &dyn Fn([u8; 3]) -> bool| overlay.pixels().filter(|p| f(p.0)).count();
    assert!(
        count(&|[r, g, b]| b > 150 && r < 80 && g < 120) > 3000,
        "centre line drawn"
    );
    assert!(
        count(&|[r, g, b]| g > 120 && r < 40 && b < 90) > 200,
        "start arrow drawn"
    );
    let smoothing = image::open(out.join("smoothing.png")).unwrap().to_rgb8();
    assert_eq!(smoothing.dimensions(), (1600, 900));
}

#[test]
fn a_gps_log_with_speed_overlays_it_and_compares_with_it() {
    // A synthetic 5 Hz log of a 40 m circle at 42° N, driven at 12 m/s: the run's plots
    // carry the logged speed, and compare needs no --log.
    let dir = temp_dir("import_gps_overlay");
    let log = dir.join("circle.csv");
    let (lat0, lon0, r) = (42.0_f64, -84.0_f64, 40.0);
    let mut text = String::from("time_s,lat,lon,speed (m/s)\n");
    // Constant speed: one sample every 0.2 s is 2.4 m of the 251 m circle.
    let n = 110;
    for i in 0..=2 * n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        let (x, y) = (r * a.sin(), r - r * a.cos());
        let lat = lat0 + (y / 6_371_000.0).to_degrees();
        let lon = lon0 + (x / (6_371_000.0 * lat0.to_radians().cos())).to_degrees();
        text.push_str(&format!("{:.3},{lat:.9},{lon:.9},12.0\n", i as f64 * 0.2));
    }
    std::fs::write(&log, text).unwrap();
    let out = dir.join("out");
    let o = lapsim(&[
        "run",
        "--track",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["closed"], true);
    assert!(
        crate::common::rel(
            json["distance_m"].as_f64().unwrap(),
            std::f64::consts::TAU * r
        ) < 0.005
    );
    let img = image::open(out.join("velocity_distance.png"))
        .unwrap()
        .to_rgb8();
    let orange = img
        .pixels()
        .filter(|p| p.0[0] > 220 && (120..160).contains(&p.0[1]) && p.0[2] < 30)
        .count();
    assert!(orange > 1000, "logged speed drawn ({orange} px)");
    let o = lapsim(&[
        "compare",
        "--track",
        log.to_str().unwrap(),
        "--no-plots",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The log's own lap: about one lap of samples (110), its time the length over 12 m/s
    // (the alignment is arbitrary on a circle, where both speeds are constant).
    let samples = v["samples"].as_u64().unwrap();
    // The same log given as --log beside the same track reads the same lap.
    let o = lapsim(&[
        "compare",
        "--track",
        log.to_str().unwrap(),
        "--log",
        log.to_str().unwrap(),
        "--no-plots",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let w: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(w["samples"], v["samples"]);
    assert_eq!(w["lap_time_log_s"], v["lap_time_log_s"]);
    assert!((85..=112).contains(&samples), "{v}");
    let logged = v["lap_time_log_s"].as_f64().unwrap();
    assert!(
        crate::common::rel(logged, (samples - 1) as f64 * 0.2) < 1e-6,
        "{v}"
    );
}

#[test]
#[ignore = "needs ../shared/data"]
fn the_terps_endurance_lap_correlates_with_the_terps_car() {
    // The Terps Racing EV's first FSAE Michigan endurance lap (GPS with speed) against
    // cars/terps_ev.toml (the team's published values). The thesis reports r = 0.8067 for
    // its own car and log (§3.4); the endurance lap is driven well below the limit, so the
    // simulated lap must be faster, and fitting grip and power must bring it close.
    let path = crate::common::shared_data("terps-racing-ev-lapsim/analysis/data/lap/first_lap.csv");
    let o = lapsim(&[
        "compare",
        "--car",
        "cars/terps_ev.toml",
        "--track",
        path.to_str().unwrap(),
        "--smoothing",
        "2",
        "--no-plots",
        "--format",
        "json",
        "--fit",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    eprintln!("terps compare: {v}");
    let r = v["correlation"].as_f64().unwrap();
    assert!(r > 0.85, "{v}");
    let (sim, logged) = (
        v["lap_time_sim_s"].as_f64().unwrap(),
        v["lap_time_log_s"].as_f64().unwrap(),
    );
    assert!(sim < logged && logged > 60.0 && logged < 75.0, "{v}");
    let fit = &v["fit"];
    assert!(
        fit["speed_rmse_mps"].as_f64().unwrap() < 0.5 * v["speed_rmse_mps"].as_f64().unwrap(),
        "{v}"
    );
    assert!(fit["lap_time_error_s"].as_f64().unwrap().abs() < 5.0, "{v}");
}

#[test]
fn bad_track_tables_are_one_line_with_exit_code_2() {
    let dir = temp_dir("import_bad_tables");
    let cases: [(&str, &str, &[&str]); 7] = [
        (
            "nocoords.csv",
            "a,b\n1,2\n3,4\n5,6\n",
            &["nocoords.csv", "not a track table", "columns a, b"],
        ),
        (
            "broken.csv",
            "x_m,y_m\n0,0\n1,0\n2,zero\n3,0\n",
            &["broken.csv", "line 4"],
        ),
        (
            "nan.csv",
            "lat,lon\nNaN,NaN\nNaN,NaN\nnan,nan\n",
            &["nan.csv"],
        ),
        (
            "two.csv",
            "x,y\n0,0\n1,1\n1,1\n",
            &["two.csv", "2 distinct points", "at least 3"],
        ),
        (
            "half_lap.csv",
            &half_circle_log(),
            &["half_lap.csv", "no complete lap"],
        ),
        ("empty.csv", "", &["empty.csv"]),
        (
            "kappa.csv",
            "distance_m,curvature_1pm\n0,0\n5,0\n10,100\n15,0\n",
            &["kappa.csv", "line 4", "curvature_1pm", "100"],
        ),
    ];
    for (name, text, needles) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let mut args = vec!["--track", path.to_str().unwrap()];
        if name == "half_lap.csv" {
            args.extend(["--lap", "1"]);
        }
        refused(&format!("table_{name}"), &args, needles);
    }
}

/// Half a lap of a 30 m circle as a GPS log: it never comes back through its start.
fn half_circle_log() -> String {
    let mut text = String::from("lat,lon\n");
    for i in 0..=60 {
        let a = std::f64::consts::PI * i as f64 / 60.0;
        let (x, y) = (30.0 * a.sin(), 30.0 - 30.0 * a.cos());
        text.push_str(&format!(
            "{:.9},{:.9}\n",
            42.0 + (y / 6_371_000.0).to_degrees(),
            -84.0 + (x / (6_371_000.0 * 42f64.to_radians().cos())).to_degrees()
        ));
    }
    text
}

/// `lapsim track --format json` on `track`, with `extra` flags.
fn track_json(dir: &str, track: &str, extra: &[&str]) -> serde_json::Value {
    let out = temp_dir(dir);
    let mut args = vec!["track", "--track", track, "--no-plots", "--format", "json"];
    args.extend(extra);
    args.extend(["--out", out.to_str().unwrap()]);
    let o = lapsim(&args);
    assert!(
        o.status.success(),
        "{track}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn repeated_points_a_reversed_open_profile_and_a_generated_twin_all_load() {
    let dir = temp_dir("import_review_fixes");
    // Repeated points, as exports write them, are merged, not turned into NaN.
    let dup = dir.join("dup.csv");
    std::fs::write(&dup, "x,y\n0,0\n50,0\n50,0\n100,0\n100,0\n").unwrap();
    let v = track_json("import_dup", dup.to_str().unwrap(), &[]);
    assert!(
        (v["length_m"].as_f64().unwrap() - 100.0).abs() < 1e-6,
        "{v}"
    );
    // An open curvature profile driven the other way: same length, turns the other way.
    let prof = dir.join("prof.csv");
    std::fs::write(
        &prof,
        "distance_m,curvature_1pm\n0,0\n40,0\n41,0.05\n60,0.05\n61,0\n95,0\n",
    )
    .unwrap();
    let fwd = track_json("import_prof_fwd", prof.to_str().unwrap(), &[]);
    let rev = track_json("import_prof_rev", prof.to_str().unwrap(), &["--reverse"]);
    assert_eq!(fwd["length_m"], rev["length_m"]);
    assert!(
        (rev["tightest_radius_m"].as_f64().unwrap() - 20.0).abs() < 0.1,
        "{rev}"
    );
    // A generated track beside a CSV of the same name is not taken for its sidecar.
    let twin = temp_dir("import_twin");
    std::fs::copy(
        crate::common::repo("tracks/oval.toml"),
        twin.join("oval.toml"),
    )
    .unwrap();
    std::fs::write(twin.join("oval.csv"), "x,y\n0,0\n10,0\n20,0\n").unwrap();
    let v = track_json(
        "import_twin_out",
        twin.join("oval.csv").to_str().unwrap(),
        &[],
    );
    assert!((v["length_m"].as_f64().unwrap() - 20.0).abs() < 1e-6, "{v}");
}

#[test]
fn flags_that_do_not_apply_to_the_source_are_refused() {
    refused(
        "flag_start_px_toml",
        &["--track", "tracks/oval.toml", "--start-px", "1,1"],
        &["--start-px", "course maps"],
    );
    refused(
        "flag_lap_png",
        &["--track", "tracks/fsae_autocross.png", "--lap", "2"],
        &["--lap", "GPS logs"],
    );
    let dir = temp_dir("import_flag_xy");
    let xy = dir.join("xy.csv");
    std::fs::write(&xy, "x,y\n0,0\n10,0\n20,0\n").unwrap();
    refused(
        "flag_scale_csv",
        &["--track", xy.to_str().unwrap(), "--scale", "2"],
        &["--scale", "course maps"],
    );
    refused(
        "flag_lat_xy",
        &["--track", xy.to_str().unwrap(), "--lat-col", "x"],
        &["--lat-col", "GPS logs"],
    );
}

#[test]
#[ignore = "needs ../shared/data"]
fn an_acceleration_cone_map_with_start_and_finish_gates_keeps_its_whole_straight() {
    let path =
        crate::common::shared_data("epfl-track-database/data/acceleration/acceleration_cones.csv");
    let v = track_json("import_accel_cones", path.to_str().unwrap(), &[]);
    let l = v["length_m"].as_f64().unwrap();
    assert!((60.0..80.0).contains(&l), "{v}");
}

#[test]
fn noise_in_the_track_colour_is_not_a_course_and_a_transparent_map_lists_its_line_colour() {
    let dir = temp_dir("import_noise");
    // Scattered single red pixels: no line anywhere.
    let mut img = image::RgbaImage::from_pixel(400, 400, image::Rgba([255, 255, 255, 255]));
    let mut k = 0u32;
    for y in 0..400 {
        for x in 0..400 {
            k = k.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            if (k >> 16).is_multiple_of(10) {
                img.put_pixel(x, y, image::Rgba([255, 0, 0, 255]));
            }
        }
    }
    let noise = dir.join("noise.png");
    img.save(&noise).unwrap();
    let o = lapsim(&[
        "track",
        "--track",
        noise.to_str().unwrap(),
        "--track-color",
        "#FF0000",
        "--scale",
        "0.1",
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("noise.png") && (err.contains("not a course line") || err.contains("line")),
        "{err}"
    );
    assert!(!dir.join("o").exists());
    // A black ring on a transparent background: black is the line, not the background.
    let mut ring = image::RgbaImage::from_pixel(200, 200, image::Rgba([0, 0, 0, 0]));
    for y in 0..200u32 {
        for x in 0..200u32 {
            let r = ((x as f64 - 100.0).powi(2) + (y as f64 - 100.0).powi(2)).sqrt();
            if (r - 70.0).abs() < 3.0 {
                ring.put_pixel(x, y, image::Rgba([0, 0, 0, 255]));
            }
        }
    }
    let ring_path = dir.join("ring.png");
    ring.save(&ring_path).unwrap();
    refused(
        "transparent_ring",
        &["--track", ring_path.to_str().unwrap(), "--scale", "0.1"],
        &["ring.png", "no track colour given", "#000000 ("],
    );
}

#[test]
#[ignore = "needs ../shared/data"]
fn real_course_maps_run_through_the_command_line() {
    // The TUM Spielberg race-line plot (scale read from its grid, 200 m per 349 px) as a
    // user would run it, against its own CSV; and the Wazzu handbook map (1400 ft across
    // its 1909 px) as one open course with its flag icons dropped.
    let png =
        crate::common::shared_data("tumftm-racetrack-database/racelines/Spielberg_raceline.png");
    let csv = crate::common::shared_data("tumftm-racetrack-database/racelines/Spielberg.csv");
    let scale = format!("{}", 200.0 / 349.0);
    let map = track_json(
        "import_cli_tum",
        png.to_str().unwrap(),
        &["--track-color", "#FF0000", "--scale", &scale],
    );
    let line = track_json("import_cli_tum_csv", csv.to_str().unwrap(), &[]);
    assert_eq!(map["closed"], true);
    assert_eq!(line["closed"], true);
    let (a, b) = (
        map["length_m"].as_f64().unwrap(),
        line["length_m"].as_f64().unwrap(),
    );
    assert!(crate::common::rel(a, b) < 0.02, "map {a} m, CSV {b} m");
    let wazzu = crate::common::shared_data("wazzu-racing-lapsim/Data/Track_Images/autocross.png");
    let scale = format!("{}", 1400.0 * 0.3048 / 1909.0);
    let out = temp_dir("import_cli_wazzu");
    let o = lapsim(&[
        "track",
        "--track",
        wazzu.to_str().unwrap(),
        "--track-color",
        "#E90000",
        "--scale",
        &scale,
        "--no-plots",
        "--format",
        "json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["closed"], false);
    let l = v["length_m"].as_f64().unwrap();
    assert!((700.0..1500.0).contains(&l), "{v}");
    let notes = String::from_utf8_lossy(&o.stderr);
    assert!(
        notes.contains("dropped"),
        "the flags are dropped and said: {notes}"
    );
}
