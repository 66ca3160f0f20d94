//! After `cargo install`, `lapsim` runs from any folder (issue 15 defect 8): the shipped
//! cars, tracks, rules and field are built in, bare names find them, and a file on disk
//! of that name wins, with a note.

use crate::common::{repo, temp_dir};
use std::path::Path;
use std::process::{Command, Output};

/// `lapsim args` run in `dir`, with its cache for built-in files inside `dir` too.
fn lapsim_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lapsim"))
        .args(args)
        .current_dir(dir)
        .env("XDG_CACHE_HOME", dir.join("cache"))
        .output()
        .unwrap()
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_str(&ok(o)).unwrap()
}

#[test]
fn the_default_run_bare_names_and_events_work_from_an_empty_folder() {
    let dir = temp_dir("install_empty");
    let j = |args: &[&str]| json(&lapsim_in(&dir, args));
    // The default run is the one in the lapsim folder, byte for byte the same summary.
    let args = ["run", "--no-plots", "--format", "json", "--out", "out"];
    let here = j(&args);
    let from_repo: serde_json::Value = serde_json::from_slice(
        &Command::new(env!("CARGO_BIN_EXE_lapsim"))
            .args(args.map(|a| {
                if a == "out" {
                    "target/tmp/install_repo_out"
                } else {
                    a
                }
            }))
            .current_dir(repo(""))
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    assert_eq!(here, from_repo);
    // Bare names of the shipped files, and the events with every default.
    let named = j(&[
        "run",
        "--car",
        "my20.toml",
        "--track",
        "fsae_autocross.png",
        "--no-plots",
        "--format",
        "json",
        "--out",
        "out",
    ]);
    assert_eq!(named["lap_time_s"], here["lap_time_s"]);
    let o = lapsim_in(&dir, &["events", "--no-plots", "--out", "events"]);
    assert!(ok(&o).contains("endurance"));
    // Nothing but the outputs and the cache is written into the folder.
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["cache", "events", "out"]);
}

#[test]
fn a_file_on_disk_wins_over_the_built_in_one_with_a_note() {
    let dir = temp_dir("install_own_car");
    let car = std::fs::read_to_string(repo("cars/my20.toml")).unwrap();
    std::fs::write(
        dir.join("my20.toml"),
        car.replacen("mass_kg = 287.0", "mass_kg = 250.0", 1),
    )
    .unwrap();
    let run = |car: &str| {
        lapsim_in(
            &dir,
            &[
                "run",
                "--car",
                car,
                "--track",
                "u_turn.toml",
                "--no-plots",
                "--format",
                "json",
                "--out",
                "out",
            ],
        )
    };
    let own = run("my20.toml");
    let err = String::from_utf8_lossy(&own.stderr).into_owned();
    assert!(
        err.contains("note: using my20.toml from this folder, not the built-in cars/my20.toml"),
        "{err}"
    );
    let shipped = run(repo("cars/my20.toml").to_str().unwrap());
    let t = |o: &Output| json(o)["lap_time_s"].as_f64().unwrap();
    // The lighter car of the folder is the one that ran: faster than the shipped one.
    assert!(t(&own) < t(&shipped), "{} vs {}", t(&own), t(&shipped));
}
