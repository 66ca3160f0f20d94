//! Overrides, sweeps and sensitivities: what a design change is worth.

use crate::common::{lapsim, rel, repo, temp_dir, SHIPPED_TRACKS};
use lapsim::car::Override;
use lapsim::prepared::Prepared;
use lapsim::solver::Workspace;

fn stdout(args: &[&str]) -> String {
    let o = lapsim(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn lap_time_rises_with_mass_on_every_shipped_track() {
    let base = crate::common::my20();
    let mut ws = Workspace::new();
    let map = lapsim::input::load_track(
        &repo("tracks/fsae_autocross.png"),
        &lapsim::input::TrackOptions::default(),
    )
    .unwrap();
    let tracks = SHIPPED_TRACKS
        .iter()
        .map(|&name| (name, crate::common::shipped(name)))
        .chain([("fsae_autocross.png", map)]);
    for (name, track) in tracks {
        let opts = lapsim::RunOptions {
            solver: lapsim::solver::SolverOptions {
                start: if track.closed {
                    lapsim::solver::Start::Flying
                } else {
                    lapsim::solver::Start::Standing
                },
                ..Default::default()
            },
            ..Default::default()
        };
        let course = Prepared::new(&track, opts);
        let times: Vec<f64> = [240.0, 270.0, 300.0, 330.0]
            .iter()
            .map(|&m| {
                let car = base
                    .with(&[Override::number("mass_kg", m).unwrap()])
                    .unwrap();
                course.case(&mut ws, &car).unwrap().lap_time_s
            })
            .collect();
        assert!(times.windows(2).all(|w| w[1] > w[0]), "{name}: {times:?}");
    }
}

#[test]
fn sweep_rows_equal_run_with_set() {
    let csv = stdout(&[
        "sweep",
        "--track",
        "tracks/slalom.toml",
        "--vary",
        "mass_kg=260,300",
        "--vary",
        "aero.cla_m2=2.0:4.0:1.0",
    ]);
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 6);
    for row in [&rows[1], &rows[5]] {
        let json = stdout(&[
            "run",
            "--track",
            "tracks/slalom.toml",
            "--set",
            &format!("mass_kg={}", row[0]),
            "--set",
            &format!("aero.cla_m2={}", row[1]),
            "--format",
            "json",
            "--no-plots",
            "--out",
            temp_dir("sweep_vs_run").to_str().unwrap(),
        ]);
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let t: f64 = row[2].parse().unwrap();
        assert!(
            (v["lap_time_s"].as_f64().unwrap() - t).abs() < 1e-6,
            "{row:?} vs {}",
            v["lap_time_s"]
        );
        assert_eq!(v["overrides"][0], format!("mass_kg={}", row[0]));
    }
}

#[test]
fn the_csv_has_its_columns_and_an_impossible_case_is_a_row_not_a_crash() {
    let csv = stdout(&[
        "sweep",
        "--track",
        "tracks/u_turn.toml",
        "--vary",
        "mass_kg=-10,250",
    ]);
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "mass_kg,lap_time_s,max_speed_mps,energy_kwh,max_power_kw,status"
    );
    let bad = lines.next().unwrap();
    assert!(
        bad.starts_with("-10,,,,,") && bad.contains("mass_kg") && bad.contains("between 1 and"),
        "{bad}"
    );
    assert!(lines.next().unwrap().ends_with(",ok"));
}

#[test]
fn shards_concatenate_to_the_whole_sweep_byte_for_byte() {
    let args = [
        "sweep",
        "--track",
        "tracks/skidpad.toml",
        "--vary",
        "mass_kg=250:290:10",
        "--vary",
        "tire.mu=1.2,1.4",
    ];
    let whole = stdout(&args);
    let mut joined = String::new();
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let mut a = args.to_vec();
        a.extend(["--shard", &shard]);
        joined.push_str(&stdout(&a));
    }
    assert_eq!(joined, whole);
}

#[test]
fn a_killed_sweep_resumes_with_every_case_once() {
    let dir = temp_dir("sweep_resume");
    let file = dir.join("sweep.csv");
    let f = file.to_str().unwrap();
    let args = [
        "sweep",
        "--track",
        "tracks/u_turn.toml",
        "--vary",
        "mass_kg=250:400:1",
        "--output",
        f,
    ];
    stdout(&args);
    let whole = std::fs::read_to_string(&file).unwrap();
    assert_eq!(whole.lines().count(), 152);
    // As a kill would leave it: finished rows, then half a row.
    let cut = whole.match_indices('\n').nth(60).unwrap().0 + 12;
    std::fs::write(&file, &whole[..cut]).unwrap();
    let mut resume = args.to_vec();
    resume.push("--resume");
    stdout(&resume);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), whole);
    // Resuming a finished sweep changes nothing.
    stdout(&resume);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), whole);
}

#[test]
fn bad_overrides_and_ranges_are_refused() {
    for (args, needle) in [
        (
            vec!["run", "--set", "aero.foo=3", "--no-plots"],
            "unknown field `foo`",
        ),
        (vec!["run", "--set", "mass_kg", "--no-plots"], "KEY=VALUE"),
        (
            vec!["run", "--set", "mass_kg=-3", "--no-plots"],
            "between 1 and",
        ),
        (vec!["sweep", "--vary", "mass_kg=300:250:10"], "STEP"),
        (
            vec![
                "sweep",
                "--vary",
                "mass_kg=1,2",
                "--vary",
                "tire.mu=1,2,3",
                "--zip",
            ],
            "--zip",
        ),
        (
            vec!["sweep", "--vary", "mass_kg=1,2", "--shard", "4/3"],
            "--shard",
        ),
    ] {
        let o = lapsim(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle) && err.lines().count() == 1,
            "{args:?}: {err}"
        );
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn sensitivities_have_the_physical_signs_and_match_a_direct_difference() {
    let json = stdout(&[
        "sensitivity",
        "--track",
        "tracks/slalom.toml",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let slope = |key: &str| {
        v["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["key"] == key)
            .unwrap()["lap_time_s_per_unit"]
            .as_f64()
            .unwrap()
    };
    assert!(slope("mass_kg") > 0.0, "heavier is slower");
    assert!(slope("aero.cda_m2") > 0.0, "more drag is slower");
    assert!(slope("tire.mu") < 0.0, "more grip is faster");
    assert!(
        slope("powertrain.max_power_kw") < 0.0,
        "more power is faster"
    );
    // Against two plain runs 20 kg apart.
    let run = |m: &str| {
        let out = temp_dir("sens_direct");
        let j = stdout(&[
            "run",
            "--track",
            "tracks/slalom.toml",
            "--set",
            m,
            "--format",
            "json",
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
            "--tolerance",
            "1e-6",
        ]);
        serde_json::from_str::<serde_json::Value>(&j).unwrap()["lap_time_s"]
            .as_f64()
            .unwrap()
    };
    let direct = (run("mass_kg=297") - run("mass_kg=277")) / 20.0;
    assert!(
        rel(slope("mass_kg"), direct) < 0.02,
        "{} vs {direct}",
        slope("mass_kg")
    );
}

#[test]
fn resume_refuses_another_sweeps_file_and_leaves_it_untouched() {
    let dir = temp_dir("sweep_resume_other");
    let file = dir.join("other.csv");
    let f = file.to_str().unwrap();
    stdout(&[
        "sweep",
        "--track",
        "tracks/u_turn.toml",
        "--vary",
        "tire.mu=1.2,1.3",
        "--output",
        f,
    ]);
    let before = std::fs::read(&file).unwrap();
    let o = lapsim(&[
        "sweep",
        "--track",
        "tracks/u_turn.toml",
        "--vary",
        "mass_kg=250,1.3",
        "--output",
        f,
        "--resume",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("header") && err.contains("other.csv"), "{err}");
    assert_eq!(std::fs::read(&file).unwrap(), before);
    // Not a sweep at all, and no newline at the end: refused, and nothing cut off.
    std::fs::write(&file, "a,b,c\nkeep").unwrap();
    let o = lapsim(&["sweep", "--vary", "mass_kg=250", "--output", f, "--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "a,b,c\nkeep");
}

#[test]
fn resume_knows_250_and_250_0_are_one_case_and_counts_repeated_values() {
    let dir = temp_dir("sweep_resume_canonical");
    let file = dir.join("s.csv");
    let f = file.to_str().unwrap();
    stdout(&[
        "sweep",
        "--track",
        "tracks/u_turn.toml",
        "--vary",
        "mass_kg=250,260,270",
        "--output",
        f,
    ]);
    stdout(&[
        "sweep",
        "--track",
        "tracks/u_turn.toml",
        "--vary",
        "mass_kg=250:280:10",
        "--output",
        f,
        "--resume",
    ]);
    let text = std::fs::read_to_string(&file).unwrap();
    let masses: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(masses, ["250", "260", "270", "280"], "{text}");
    let twice = dir.join("twice.csv");
    let t = twice.to_str().unwrap();
    stdout(&[
        "sweep",
        "--track",
        "tracks/u_turn.toml",
        "--vary",
        "mass_kg=250,250,260",
        "--output",
        t,
    ]);
    let full = std::fs::read_to_string(&twice).unwrap();
    let cut = full.match_indices('\n').nth(1).unwrap().0 + 1;
    std::fs::write(&twice, &full[..cut]).unwrap();
    stdout(&[
        "sweep",
        "--track",
        "tracks/u_turn.toml",
        "--vary",
        "mass_kg=250,250,260",
        "--output",
        t,
        "--resume",
    ]);
    assert_eq!(std::fs::read_to_string(&twice).unwrap(), full);
}

#[test]
fn a_sweep_into_a_closed_pipe_ends_quietly() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_lapsim"))
        .args(["sweep", "--vary", "mass_kg=200:300:0.5"])
        .current_dir(repo(""))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    drop(child.stdout.take());
    let status = child.wait().unwrap();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
}

#[test]
fn a_key_varied_twice_is_refused() {
    let o = lapsim(&["sweep", "--vary", "mass_kg=250", "--vary", "mass_kg=260"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("varied twice"));
}

#[test]
fn a_typo_in_a_varied_key_stops_the_sweep_before_it_runs() {
    let o = lapsim(&["sweep", "--vary", "mass=250,260"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("`mass` is not a value of the car file") && o.stdout.is_empty(),
        "{err}"
    );
    // Every real key is accepted, the optional gravity too.
    let o = lapsim(&[
        "sweep",
        "--track",
        "tracks/acceleration.toml",
        "--vary",
        "gravity_mps2=9.8",
        "--vary",
        "aero.cla_m2=3.0",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Issue 15 defect 2: the last of 10⁶ shards of a 10⁷-case grid (1000 masses × 10 000
/// downforce values) runs its own 10 cases and nothing else; the grid is never built
/// (before, every shard built all 10⁷ cases: 1.5 GB).
#[test]
fn a_millionth_shard_of_a_ten_million_case_grid_runs_only_its_ten_cases() {
    let csv = stdout(&[
        "sweep",
        "--track",
        "tracks/u_turn.toml",
        "--vary",
        "mass_kg=200:299.9:0.1",
        "--vary",
        "aero.cla_m2=2:2.9999:0.0001",
        "--shard",
        "1000000/1000000",
    ]);
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 10, "{csv}");
    for (j, row) in rows.iter().enumerate() {
        assert_eq!(row[0], "299.9", "{row:?}");
        assert_eq!(
            row[1],
            format!("2.999{j}").replace("2.9990", "2.999"),
            "{row:?}"
        );
        assert_eq!(row[6], "ok", "{row:?}");
    }
}
