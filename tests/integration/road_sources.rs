//! The third dimension from the sources (issue 17): grades, banks, grip and sectors read
//! from generated tracks, x/y lines, curvature tables and GPS logs, and GPS altitude
//! smoothed into a profile.

use crate::common::{lapsim, my20, rel, temp_dir, Rng};
use lapsim::input::{load_track, TrackOptions};
use lapsim::solver::{SolverOptions, Start};
use lapsim::track::gps::EARTH_RADIUS_M;
use lapsim::track::Track;
use lapsim::RunOptions;
use std::fmt::Write as _;
use std::path::PathBuf;

fn write(dir: &str, name: &str, text: &str) -> PathBuf {
    let p = temp_dir(dir).join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn load(path: &std::path::Path) -> Track {
    load_track(path, &TrackOptions::default()).unwrap()
}

fn lap(track: &Track) -> lapsim::lap::Lap {
    let opts = RunOptions {
        solver: SolverOptions {
            start: if track.closed {
                Start::Flying
            } else {
                Start::Standing
            },
            ..Default::default()
        },
        ..Default::default()
    };
    lapsim::simulate(&my20(), track, &opts).unwrap()
}

fn lap_time_s(track: &Track) -> f64 {
    lap(track).summary.lap_time_s
}

/// A standard normal deviate (sum of twelve uniforms less six).
fn gauss(rng: &mut Rng) -> f64 {
    (0..12).map(|_| rng.range(0.0, 1.0)).sum::<f64>() - 6.0
}

#[test]
fn a_generated_constant_grade_reads_back_on_every_element_and_climbs_l_sin_theta() {
    let path = write(
        "road_grade",
        "grade.toml",
        "name = \"grade\"\n[[piece]]\nkind = \"straight\"\nlength_m = 400.0\ngrade_pct = 3.0\n\
         [[piece]]\nkind = \"arc\"\nradius_m = 30.0\nangle_deg = 90.0\nturn = \"left\"\ngrade_pct = 3.0\n",
    );
    let t = load(&path);
    assert!(!t.is_flat());
    for e in &t.elements {
        assert!(
            (e.road.grade_pct() - 3.0).abs() < 1e-9,
            "{}",
            e.road.grade_pct()
        );
        assert!(e.road.vertical_curvature_1pm().abs() < 1e-12);
    }
    // Climb over the road's length L: L sin θ = L · 0.03 / √(1 + 0.03²).
    let l = t.length_m();
    let climb = t.elements.last().unwrap().road.z_end_m;
    assert!(
        (climb - l * 0.03 / (1.0f64 + 0.03 * 0.03).sqrt()).abs() < 1e-9,
        "{climb} over {l}"
    );
    // The plan is the pieces' (400 m + 30 π/2 m); the road is longer by 1/cos θ.
    let plan = 400.0 + 30.0 * std::f64::consts::FRAC_PI_2;
    assert!(
        (l - plan * (1.0f64 + 0.03 * 0.03).sqrt()).abs() < 1e-9,
        "{l}"
    );
}

#[test]
fn a_vertical_curve_piece_has_constant_vertical_curvature() {
    // Grade from −2 % to +4 % over 120 m plan: z'' = 0.06/120 1/m; κ_v = z''/(1+z'²)^1.5.
    let path = write(
        "road_dip",
        "dip.toml",
        "name = \"dip\"\n[[piece]]\nkind = \"straight\"\nlength_m = 120.0\ngrade_pct = -2.0\ngrade_end_pct = 4.0\n",
    );
    let t = load(&path);
    let z2 = 0.06 / 120.0;
    let mut plan = 0.0;
    for e in &t.elements {
        let c = e.road.grade_rad().cos();
        let mid = plan + 0.5 * e.length_m * c;
        plan += e.length_m * c;
        if !(5.0..115.0).contains(&mid) {
            continue;
        }
        let g = -0.02 + 0.06 * mid / 120.0;
        assert!((e.road.grade_pct() - 100.0 * g).abs() < 1e-6);
        let want = z2 / (1.0 + g * g).powf(1.5);
        assert!(
            rel(e.road.vertical_curvature_1pm(), want) < 1e-6,
            "at {mid}"
        );
    }
}

/// The pieces of the hill course: 100 m level, a vertical curve to 3 % over 50 m, eight
/// hairpins (120 m straight and a 180° R 12 m turn, alternating left and right) at 3 %,
/// back to level over 50 m, 100 m level (plan distances); without the grades when
/// `level`.
fn hill_toml(level: bool) -> String {
    let g = |keys: &str| {
        if level {
            String::new()
        } else {
            format!("{keys}\n")
        }
    };
    let mut s = String::from("name = \"hill\"\n[[piece]]\nkind = \"straight\"\nlength_m = 100.0\n");
    s += &format!(
        "[[piece]]\nkind = \"straight\"\nlength_m = 50.0\n{}",
        g("grade_pct = 0.0\ngrade_end_pct = 3.0")
    );
    for k in 0..8 {
        s += &format!(
            "[[piece]]\nkind = \"straight\"\nlength_m = 120.0\n{}",
            g("grade_pct = 3.0")
        );
        s += &format!(
            "[[piece]]\nkind = \"arc\"\nradius_m = 12.0\nangle_deg = 180.0\nturn = \"{}\"\n{}",
            if k % 2 == 0 { "left" } else { "right" },
            g("grade_pct = 3.0")
        );
    }
    s += &format!(
        "[[piece]]\nkind = \"straight\"\nlength_m = 50.0\n{}",
        g("grade_pct = 3.0\ngrade_end_pct = 0.0")
    );
    s + "[[piece]]\nkind = \"straight\"\nlength_m = 100.0\n"
}

/// Where the hill's 3 % ends, m (plan).
const HILL_END_M: f64 = 150.0 + 8.0 * (120.0 + 12.0 * std::f64::consts::PI);

/// The hill course's height at plan distance `s`, m (its pieces integrated by hand).
fn hill_z(s: f64) -> f64 {
    let g = 0.03;
    let top = 0.75 + g * (HILL_END_M - 150.0);
    match s {
        s if s <= 100.0 => 0.0,
        s if s <= 150.0 => g * (s - 100.0).powi(2) / 100.0,
        s if s <= HILL_END_M => 0.75 + g * (s - 150.0),
        s if s <= HILL_END_M + 50.0 => {
            let u = s - HILL_END_M;
            top + g * u - g * u * u / 100.0
        }
        _ => top + 0.75,
    }
}

/// A 10 Hz GPS log of the hill course driven at 15 m/s at 42° N, its altitude 250 m +
/// the hill + white noise of `sigma_m` (written to 0.1 mm).
fn hill_log(line: &Track, sigma_m: f64, seed: u64, hill: bool) -> String {
    let mut rng = Rng::new(seed);
    let (lat0, lon0) = (42.0f64, -84.0f64);
    let mut s = String::from("time_s,lat,lon,GPS Altitude\n");
    let pts: Vec<_> = std::iter::once(line.start)
        .chain(line.elements.iter().map(|e| e.end))
        .collect();
    let at: Vec<f64> = std::iter::once(0.0)
        .chain(line.elements.iter().map(|e| e.end_distance_m))
        .collect();
    let n = (line.length_m() / 1.5) as usize;
    for i in 0..=n {
        let d = 1.5 * i as f64;
        let k = at.partition_point(|&x| x <= d).clamp(1, at.len() - 1);
        let t = (d - at[k - 1]) / (at[k] - at[k - 1]);
        let p = pts[k - 1] + (pts[k] - pts[k - 1]) * t;
        let lat = lat0 + (p.y / EARTH_RADIUS_M).to_degrees();
        let lon = lon0 + (p.x / (EARTH_RADIUS_M * lat0.to_radians().cos())).to_degrees();
        let z = 250.0 + if hill { hill_z(d) } else { 0.0 } + sigma_m * gauss(&mut rng);
        writeln!(s, "{:.1},{lat:.10},{lon:.10},{z:.4}", 0.1 * i as f64).unwrap();
    }
    s
}

#[test]
fn the_hill_closed_form_is_the_generated_hill() {
    let t = load(&write("road_hill", "hill.toml", &hill_toml(false)));
    let mut plan = 0.0;
    for e in &t.elements {
        plan += e.length_m * e.road.grade_rad().cos();
        assert!((e.road.z_end_m - hill_z(plan)).abs() < 1e-6, "at {plan}");
    }
}

#[test]
fn gps_altitude_with_noise_recovers_the_hill_grade_and_lap() {
    let line = load(&write("road_hill_line", "level.toml", &hill_toml(true)));
    let import = |text: &str| {
        let path = write("road_hill_gps", "hill.csv", text);
        lapsim::input::tracks::load(&path, &TrackOptions::default()).unwrap()
    };
    // The same log with its heights exact.
    let exact = import(&hill_log(&line, 0.0, 0, true));
    let exact_s = lap_time_s(&exact.built.track);
    // The hill matters: the course level is faster by more than the tolerance below.
    let level_s = lap_time_s(&import(&hill_log(&line, 0.0, 0, false)).built.track);
    let exact_climb_m = exact.built.surface.as_ref().unwrap().climb_m;
    eprintln!(
        "level {level_s:.3} s, hill (exact heights) {exact_s:.3} s, climb {exact_climb_m:.2} m"
    );
    assert!((exact_climb_m - hill_z(f64::INFINITY)).abs() < 1e-3);
    // (The hill costs this car 0.2 %: it climbs less than it brakes into the hairpins.)
    let effect_s = exact_s - level_s;
    assert!(
        effect_s > 1e-3 * exact_s,
        "{level_s} s level, {exact_s} s on the hill"
    );
    for sigma_m in [1.0, 2.0, 3.0] {
        for seed in 1..=3u64 {
            let loaded = import(&hill_log(&line, sigma_m, seed, true));
            let fit = loaded.built.surface.clone().expect("heights were read");
            assert!(
                rel(fit.noise_m, sigma_m) < 0.25,
                "σ {sigma_m}: estimated {}",
                fit.noise_m
            );
            let t = &loaded.built.track;
            // On the hill, away from its vertical curves by more than the fit's reach.
            let mut plan = 0.0;
            let mut worst: f64 = 0.0;
            for e in &t.elements {
                let mid = plan + 0.5 * e.length_m * e.road.grade_rad().cos();
                plan += e.length_m * e.road.grade_rad().cos();
                if (500.0..HILL_END_M - 350.0).contains(&mid) {
                    worst = worst.max((e.road.grade_pct() - 3.0).abs());
                }
            }
            assert!(
                worst < 0.3,
                "σ {sigma_m} seed {seed}: grade off by {worst:.3} %-points"
            );
            let got_s = lap_time_s(t);
            assert!(
                rel(got_s, exact_s) < 0.005,
                "σ {sigma_m} seed {seed}: {got_s} s against {exact_s} s"
            );
            // And well within what the hill itself does to the lap.
            assert!(
                (got_s - exact_s).abs() < 0.5 * effect_s,
                "σ {sigma_m} seed {seed}: {got_s} s against {exact_s} s (level {level_s} s)"
            );
            eprintln!(
                "σ {sigma_m} m seed {seed}: noise {:.2} m, bandwidth {:.0} m, worst grade {worst:.3} %-pt, lap {got_s:.3} s vs {exact_s:.3} s ({:+.3} %), climb {:.1} m",
                fit.noise_m,
                fit.bandwidth_m,
                100.0 * (got_s / exact_s - 1.0),
                fit.climb_m
            );
        }
    }
}

/// An x/y table of `track`'s points, with `extra` columns (header, value per row).
fn xy_table(track: &Track, extra: &[(&str, &dyn Fn(usize) -> String)]) -> String {
    let mut s = String::from("x_m,y_m");
    for (h, _) in extra {
        write!(s, ",{h}").unwrap();
    }
    s.push('\n');
    for (i, p) in track.points().iter().enumerate() {
        write!(s, "{:.6},{:.6}", p.x, p.y).unwrap();
        for (_, f) in extra {
            write!(s, ",{}", f(i)).unwrap();
        }
        s.push('\n');
    }
    s
}

#[test]
fn neutral_columns_give_the_level_lap() {
    let shipped = crate::common::shipped("autocross");
    // x/y line.
    let plain = load(&write(
        "road_neutral_xy0",
        "a.csv",
        &xy_table(&shipped, &[]),
    ));
    let neutral = load(&write(
        "road_neutral_xy1",
        "a.csv",
        &xy_table(
            &shipped,
            &[
                ("z_m", &|_| "12.5".into()),
                ("bank_deg", &|_| "0".into()),
                ("grip_factor", &|_| "1.0".into()),
                ("sector", &|_| "S1".into()),
            ],
        ),
    ));
    assert!(neutral.is_flat());
    assert!(rel(lap_time_s(&neutral), lap_time_s(&plain)) < 1e-9);
    // Generated pieces.
    let pieces = "name = \"n\"\n[[piece]]\nkind = \"straight\"\nlength_m = 60.0\n\
        [[piece]]\nkind = \"arc\"\nradius_m = 12.0\nangle_deg = 120.0\nturn = \"right\"\n";
    let neutral_pieces = "name = \"n\"\n[[sector]]\nstart_m = 0.0\n[[piece]]\nkind = \"straight\"\nlength_m = 60.0\ngrade_pct = 0.0\ngrip_factor = 1.0\n\
        [[piece]]\nkind = \"arc\"\nradius_m = 12.0\nangle_deg = 120.0\nturn = \"right\"\nbank_deg = 0.0\nz_m = 0.0\n";
    let a = load(&write("road_neutral_t0", "a.toml", pieces));
    let b = load(&write("road_neutral_t1", "b.toml", neutral_pieces));
    assert_eq!(a.elements, b.elements);
    assert!(rel(lap_time_s(&b), lap_time_s(&a)) < 1e-9);
    // Curvature table.
    let profile = |extra: bool| {
        let mut s = String::from(if extra {
            "distance_m,curvature_1pm,elevation_m,bank_deg,grip_factor,sector\n"
        } else {
            "distance_m,curvature_1pm\n"
        });
        for i in 0..400 {
            let d = 0.5 * i as f64;
            let k = if (60.0..120.0).contains(&d) {
                0.05
            } else {
                0.0
            };
            write!(s, "{d},{k}").unwrap();
            if extra {
                s.push_str(",3.0,0,1,1");
            }
            s.push('\n');
        }
        s
    };
    let p0 = load(&write("road_neutral_p0", "p.csv", &profile(false)));
    let p1 = load(&write("road_neutral_p1", "p.csv", &profile(true)));
    assert!(p1.is_flat());
    assert!(rel(lap_time_s(&p1), lap_time_s(&p0)) < 1e-9);
}

#[test]
fn bad_third_dimension_values_exit_2_naming_the_key_or_column() {
    let shipped = crate::common::shipped("u_turn");
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "t.toml",
            "name = \"x\"\n[[piece]]\nkind = \"straight\"\nlength_m = 50.0\ngrade_pct = 40.0\n".into(),
            "piece[1].grade_pct",
        ),
        (
            "t.toml",
            "name = \"x\"\n[[piece]]\nkind = \"straight\"\nlength_m = 50.0\ngrade_pct = \"steep\"\n"
                .into(),
            "piece[1].grade_pct",
        ),
        (
            "t.toml",
            "name = \"x\"\n[[piece]]\nkind = \"straight\"\nlength_m = 50.0\nbank_deg = 50.0\n".into(),
            "piece[1].bank_deg",
        ),
        (
            "t.toml",
            "name = \"x\"\n[[piece]]\nkind = \"straight\"\nlength_m = 50.0\ngrip_factor = 0.0\n".into(),
            "piece[1].grip_factor",
        ),
        (
            "t.toml",
            "name = \"x\"\n[[piece]]\nkind = \"straight\"\nlength_m = 50.0\ngrade_pct = 1.0\nbanking = 2.0\n".into(),
            "banking",
        ),
        (
            "t.toml",
            "name = \"x\"\n[[sector]]\nstart_m = 80.0\n[[piece]]\nkind = \"straight\"\nlength_m = 50.0\n".into(),
            "sector[1].start_m",
        ),
        (
            "t.toml",
            "name = \"x\"\n[[sector]]\nstart_m = 10.1\n[[sector]]\nstart_m = 10.3\n[[piece]]\nkind = \"straight\"\nlength_m = 50.0\n".into(),
            "holds no element",
        ),
        (
            "a.csv",
            xy_table(&shipped, &[("bank_deg", &|i| if i == 7 { "60".into() } else { "0".into() })]),
            "`bank_deg`",
        ),
        (
            "a.csv",
            xy_table(&shipped, &[("grip_factor", &|i| if i == 3 { "2.5".into() } else { "1".into() })]),
            "`grip_factor`",
        ),
        (
            "a.csv",
            xy_table(&shipped, &[("z_m", &|i| if i == 5 { "nan".into() } else { "1".into() })]),
            "`z_m`",
        ),
        (
            "s.csv",
            "type,length_m,radius_m,grade_pct\nstraight,50,,35\n".into(),
            "`grade_pct`",
        ),
    ];
    for (k, (name, text, expected)) in cases.iter().enumerate() {
        let dir = temp_dir(&format!("road_bad_{k}"));
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let out = lapsim(&[
            "track",
            "--track",
            path.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name} ({expected}): {err}");
        assert!(err.contains(expected), "{expected} not in: {err}");
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    }
}

#[test]
fn a_grip_patch_changes_the_lap_only_where_it_is() {
    // Straight, a left arc, a straight, a right arc, a straight; the patch (factor 0.6)
    // on the first arc from an x/y line's grip column.
    let spec = "name = \"g\"\n[[piece]]\nkind = \"straight\"\nlength_m = 80.0\n\
        [[piece]]\nkind = \"arc\"\nradius_m = 10.0\nangle_deg = 90.0\nturn = \"left\"\n\
        [[piece]]\nkind = \"straight\"\nlength_m = 40.0\n\
        [[piece]]\nkind = \"arc\"\nradius_m = 10.0\nangle_deg = 90.0\nturn = \"right\"\n\
        [[piece]]\nkind = \"straight\"\nlength_m = 80.0\n";
    let shape = load(&write("road_patch_t", "g.toml", spec));
    let (arc_from, arc_to) = (80.0, 80.0 + 10.0 * std::f64::consts::FRAC_PI_2);
    let pts = shape.points();
    let at: Vec<f64> = std::iter::once(0.0)
        .chain(shape.elements.iter().map(|e| e.end_distance_m))
        .collect();
    let plain = load(&write("road_patch0", "g.csv", &xy_table(&shape, &[])));
    let patched = load(&write(
        "road_patch1",
        "g.csv",
        &xy_table(
            &shape,
            &[("grip_factor", &|i| {
                if (arc_from..arc_to).contains(&at[i]) {
                    "0.6".into()
                } else {
                    "1".into()
                }
            })],
        ),
    ));
    assert_eq!(pts.len(), at.len() - 1 + usize::from(!shape.closed));
    // The patch covers the arc's length to within an element at each edge.
    let patch_m: f64 = patched
        .elements
        .iter()
        .filter(|e| e.road.grip_factor() == 0.6)
        .map(|e| e.length_m)
        .sum();
    assert!((patch_m - (arc_to - arc_from)).abs() <= 1.0, "{patch_m}");
    for (a, b) in plain.elements.iter().zip(&patched.elements) {
        assert_eq!(a.length_m, b.length_m);
        assert_eq!(a.curvature_1pm, b.curvature_1pm);
    }
    let (l0, l1) = (lap(&plain), lap(&patched));
    assert!(l1.summary.lap_time_s > l0.summary.lap_time_s + 0.05);
    // Before the braking for the first arc and after the second arc's apex (each lap's
    // slowest point there is that arc's own limit) the speeds are the same.
    for (a, b) in l0.elements.iter().zip(&l1.elements) {
        let d = a.distance_m;
        if d < 30.0 || d > arc_to + 40.0 + 10.0 * std::f64::consts::FRAC_PI_2 + 1.0 {
            assert!(
                (a.v_ave_mps - b.v_ave_mps).abs() < 1e-6,
                "at {d:.1} m: {} vs {}",
                a.v_ave_mps,
                b.v_ave_mps
            );
        }
        if (arc_from + 2.0..arc_to - 2.0).contains(&d) {
            assert!(b.v_ave_mps < a.v_ave_mps - 0.1, "at {d:.1} m");
        }
    }
}

#[test]
fn generated_sectors_and_a_banked_arc_land_on_their_elements() {
    let path = write(
        "road_sectors",
        "s.toml",
        "name = \"s\"\n[[sector]]\nname = \"S2\"\nstart_m = 50.0\n[[sector]]\nname = \"S3\"\nstart_m = 90.0\n\
         [[piece]]\nkind = \"straight\"\nlength_m = 60.0\n\
         [[piece]]\nkind = \"arc\"\nradius_m = 20.0\nangle_deg = 90.0\nturn = \"right\"\nbank_deg = 10.0\n",
    );
    let t = load(&path);
    let mut start = 0.0;
    for e in &t.elements {
        // An element belongs to the sector in which it starts.
        let mid = start + 0.5 * e.length_m;
        let want = if start < 50.0 - 1e-6 {
            0
        } else if start < 90.0 - 1e-6 {
            1
        } else {
            2
        };
        start = e.end_distance_m;
        assert_eq!(e.road.sector, want, "at {mid}");
        // Banked into the right turn: the road falls to the right (negative).
        if mid > 60.0 {
            assert!((e.road.bank_rad().to_degrees() + 10.0).abs() < 1e-9);
        } else {
            assert_eq!(e.road.bank_rad(), 0.0);
        }
    }
}

/// A point of an oval of two 200 m straights and two R 30 m half circles, `s` m along it
/// from the middle of its lower straight (heading east, turning left).
fn oval(s: f64) -> (f64, f64) {
    let r = 30.0;
    let half = std::f64::consts::PI * r;
    let l = 400.0 + 2.0 * half;
    let s = s.rem_euclid(l);
    if s < 100.0 {
        (s, 0.0)
    } else if s < 100.0 + half {
        let a = (s - 100.0) / r;
        (100.0 + r * a.sin(), r - r * a.cos())
    } else if s < 300.0 + half {
        (100.0 - (s - 100.0 - half), 2.0 * r)
    } else if s < 300.0 + 2.0 * half {
        let a = (s - 300.0 - half) / r;
        (-100.0 - r * a.sin(), r + r * a.cos())
    } else {
        (-100.0 + (s - 300.0 - 2.0 * half), 0.0)
    }
}

#[test]
fn a_circuit_logged_over_laps_with_drifting_altitude_closes_and_keeps_its_hill() {
    let r = 30.0;
    let l = 400.0 + 2.0 * std::f64::consts::PI * r;
    // The hill: z = 5 sin(2π s / L), climbing 10 m a lap (steepest 5.3 %).
    let z = |s: f64| 5.0 * (std::f64::consts::TAU * s / l).sin();
    // The exact circuit: the oval every 0.5 m with its heights.
    let mut exact = String::from("x_m,y_m,z_m\n");
    let n = (l / 0.5).round() as usize;
    for i in 0..n {
        let s = l * i as f64 / n as f64;
        let (x, y) = oval(s);
        writeln!(exact, "{x:.6},{y:.6},{:.6}", z(s)).unwrap();
    }
    let exact = load(&write("road_oval_exact", "oval.csv", &exact));
    assert!(exact.closed);
    let exact_s = lap_time_s(&exact);
    let (lat0, lon0) = (42.0f64, -84.0f64);
    for seed in 1..=2u64 {
        let mut rng = Rng::new(seed);
        // 4.2 laps at 15 m/s, 10 Hz; altitude white noise 1.5 m and a drift of 0.5 m a lap.
        let mut log = String::from("time_s,lat,lon,altitude_m\n");
        let samples = (4.2 * l / 1.5) as usize;
        for i in 0..samples {
            let s = 1.5 * i as f64;
            let (x, y) = oval(s);
            let lat = lat0 + (y / EARTH_RADIUS_M).to_degrees();
            let lon = lon0 + (x / (EARTH_RADIUS_M * lat0.to_radians().cos())).to_degrees();
            let alt = 180.0 + z(s) + 0.5 * s / l + 1.5 * gauss(&mut rng);
            writeln!(log, "{:.1},{lat:.10},{lon:.10},{alt:.2}", 0.1 * i as f64).unwrap();
        }
        let path = write("road_oval_gps", "oval.csv", &log);
        let loaded = lapsim::input::tracks::load(&path, &TrackOptions::default()).unwrap();
        let fit = loaded.built.surface.clone().unwrap();
        let t = &loaded.built.track;
        assert!(t.closed);
        assert!(fit.passes >= 3, "{} passes", fit.passes);
        assert!(rel(fit.noise_m, 1.5) < 0.25, "noise {}", fit.noise_m);
        // Closed: the last element ends at the start's height.
        assert!(t.elements.last().unwrap().road.z_end_m.abs() < 1e-9);
        assert!((fit.climb_m - 10.0).abs() < 1.5, "climb {}", fit.climb_m);
        let got_s = lap_time_s(t);
        assert!(rel(got_s, exact_s) < 0.005, "{got_s} s against {exact_s} s");
        eprintln!(
            "oval seed {seed}: {} passes, noise {:.2} m, bandwidth {:.0} m, climb {:.2} m, lap {got_s:.3} s vs {exact_s:.3} s",
            fit.passes, fit.noise_m, fit.bandwidth_m, fit.climb_m
        );
    }
}

#[test]
fn segment_and_curvature_tables_carry_their_grades() {
    let seg = load(&write(
        "road_segments",
        "s.csv",
        "type,length_m,radius_m,grade_pct,grip_factor,sector\n\
         straight,100,,5,1,A\nleft,31.4159,20,5,0.7,B\nstraight,100,,-5,1,B\n",
    ));
    let mut plan = 0.0;
    for e in &seg.elements {
        let c = e.road.grade_rad().cos();
        let mid = plan + 0.5 * e.length_m * c;
        plan += e.length_m * c;
        let (grade, grip, sector) = if mid < 100.0 {
            (5.0, 1.0, 0)
        } else if mid < 131.4159 {
            (5.0, 0.7, 1)
        } else {
            (-5.0, 1.0, 1)
        };
        assert!((e.road.grade_pct() - grade).abs() < 1e-6, "at {mid}");
        assert_eq!(e.road.grip_factor(), grip, "at {mid}");
        assert_eq!(e.road.sector, sector, "at {mid}");
    }
    // Up 5 % over 131.4 m, down 5 % over 100 m.
    let end = seg.elements.last().unwrap().road.z_end_m;
    assert!((end - 0.05 * 31.4159).abs() < 1e-6, "{end}");
    let mut s = String::from("distance_m,curvature_1pm,elevation_m\n");
    for i in 0..300 {
        let d = 0.5 * i as f64;
        writeln!(s, "{d},0,{}", 100.0 + 0.04 * d).unwrap();
    }
    let profile = load(&write("road_profile", "p.csv", &s));
    for e in &profile.elements {
        assert!((e.road.grade_pct() - 4.0).abs() < 1e-6);
    }
}

#[test]
fn a_gps_log_with_neutral_road_columns_gives_the_level_lap() {
    let line = load(&write(
        "road_gps_neutral_line",
        "level.toml",
        &hill_toml(true),
    ));
    let log = hill_log(&line, 0.0, 0, false);
    let strip = |with: bool| -> String {
        log.lines()
            .enumerate()
            .map(|(i, l)| {
                let (rest, _) = l.rsplit_once(',').unwrap();
                match (with, i) {
                    (false, _) => format!("{rest}\n"),
                    (true, 0) => format!("{l},bank_deg,grip_factor,sector\n"),
                    (true, _) => format!("{l},0,1,1\n"),
                }
            })
            .collect()
    };
    let plain = load(&write("road_gps_neutral0", "l.csv", &strip(false)));
    let neutral = load(&write("road_gps_neutral1", "l.csv", &strip(true)));
    assert!(neutral.is_flat());
    assert!(rel(lap_time_s(&neutral), lap_time_s(&plain)) < 1e-9);
}

/// A hill of generated pieces with kinks between their grades (level, 4 % for 60 m,
/// level): its heights are exact by construction, used as given — no noise is estimated
/// from the kinks (which had made a 5 m fit that rounded the hill and left it 0.1 m low)
/// — and away from the kinks every height is the pieces' own.
#[test]
fn a_kinked_generated_hill_keeps_its_heights_as_given() {
    let text = "name = \"kinks\"\n\
        [[piece]]\nkind = \"straight\"\nlength_m = 50.0\n\
        [[piece]]\nkind = \"straight\"\nlength_m = 60.0\ngrade_pct = 4.0\n\
        [[piece]]\nkind = \"straight\"\nlength_m = 50.0\n";
    let path = write("road_kinks", "kinks.toml", text);
    let t = load(&path);
    let exact = |s: f64| 0.04 * (s - 50.0).clamp(0.0, 60.0);
    let mut plan = 0.0;
    for e in &t.elements {
        plan += e.length_m * e.road.grade_rad().cos();
        if (plan - 50.0).abs() > 5.0 && (plan - 110.0).abs() > 5.0 {
            assert!(
                (e.road.z_end_m - exact(plan)).abs() < 1e-6,
                "at {plan}: {}",
                e.road.z_end_m
            );
        }
    }
    let out = lapsim(&["track", "--track", path.to_str().unwrap()]);
    let text =
        String::from_utf8_lossy(&out.stderr).to_string() + &String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("heights as given"), "{text}");
}
