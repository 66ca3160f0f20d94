//! `lapsim check`: lap-time regression cases for CI, run in parallel; a table on stdout,
//! optionally JUnit XML; exit 0 when all hold, 1 when any moved (or is new), 2 when a case
//! cannot run.

use super::print_stdout;
use crate::cli::CheckArgs;
use lapsim::check::{self, CheckCase, CheckFile, Outcome, StartSpec, Verdict};
use lapsim::error::Result;
use lapsim::input::TrackOptions;
use lapsim::solver::{SolverOptions, Start};
use lapsim::RunOptions;
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;

/// Run the cases; returns the exit code.
pub fn run(args: &CheckArgs) -> Result<u8> {
    let (file, text) = lapsim::input::load_check(&args.file)?;
    let dir = args.file.parent().unwrap_or(Path::new("."));
    let outcomes: Vec<Outcome> = file
        .case
        .par_iter()
        .map(|case| {
            let t = Instant::now();
            let got = lap_time(dir, case).map_err(|e| e.to_string());
            Outcome::judge(case, got, t.elapsed().as_secs_f64())
        })
        .collect();
    let mut report = check::table(&outcomes);
    if let Some(path) = &args.junit {
        lapsim::output::write_file(path, check::junit(&outcomes).as_bytes())?;
    }
    let errors = outcomes
        .iter()
        .any(|o| matches!(o.verdict, Verdict::Error(_)));
    for o in &outcomes {
        if let Verdict::Error(e) = &o.verdict {
            eprintln!(
                "lapsim: error: {}: case `{}`: {e}",
                args.file.display(),
                o.name
            );
        }
    }
    if args.update {
        let updated = updated_text(&args.file, &text, &file, &outcomes)?;
        lapsim::output::write_file(&args.file, updated.as_bytes())?;
        report.push_str(&format!("updated {}\n", args.file.display()));
        print_stdout(&report)?;
        return Ok(if errors { 2 } else { 0 });
    }
    print_stdout(&report)?;
    let all_hold = outcomes.iter().all(|o| o.verdict == Verdict::Holds);
    Ok(if errors {
        2
    } else if all_hold {
        0
    } else {
        1
    })
}

/// The check file with every case that ran given its new lap time — checked by parsing
/// the result back: if anything but those lap times changed (a layout the line editor
/// cannot follow, such as inline tables), nothing is written.
fn updated_text(path: &Path, text: &str, file: &CheckFile, outcomes: &[Outcome]) -> Result<String> {
    let mut updated = text.to_string();
    let mut expected = file.clone();
    for (i, o) in outcomes.iter().enumerate() {
        if let Some(t) = o.got_s {
            updated = check::update_expected(&updated, i, t);
            expected.case[i].lap_time_s = Some(t);
        }
    }
    let same = |a: &CheckFile, b: &CheckFile| {
        a.case.len() == b.case.len()
            && a.case.iter().zip(&b.case).all(|(x, y)| {
                let close = match (x.lap_time_s, y.lap_time_s) {
                    (Some(p), Some(q)) => (p - q).abs() <= 1e-6,
                    (p, q) => p == q,
                };
                close
                    && CheckCase {
                        lap_time_s: None,
                        ..x.clone()
                    } == CheckCase {
                        lap_time_s: None,
                        ..y.clone()
                    }
            })
    };
    match toml::from_str::<CheckFile>(&updated) {
        Ok(parsed) if same(&parsed, &expected) => Ok(updated),
        _ => Err(lapsim::Error::Parse {
            path: path.into(),
            line: None,
            message: "cannot update in place (write each case as a [[case]] table with lap_time_s on a line \
                      of its own); nothing was changed"
                .into(),
        }),
    }
}

/// Simulate one case, its paths taken relative to the check file's folder.
fn lap_time(dir: &Path, case: &CheckCase) -> Result<f64> {
    let overrides = lapsim::input::overrides::parse_set(&case.set)?;
    let car = lapsim::input::load_car_with(&dir.join(&case.car), &overrides)?;
    let track_opts = TrackOptions {
        element_length_m: case
            .element_length_m
            .unwrap_or(lapsim::DEFAULT_ELEMENT_LENGTH_M),
        ..TrackOptions::default()
    };
    let track = lapsim::input::load_track(&dir.join(&case.track), &track_opts)?;
    let start = match case.start {
        Some(StartSpec::Standing) => Start::Standing,
        Some(StartSpec::Flying) => Start::Flying,
        None if track.closed => Start::Flying,
        None => Start::Standing,
    };
    let tolerance_mps = case
        .tolerance_mps
        .unwrap_or(lapsim::solver::DEFAULT_TOLERANCE_MPS);
    let opts = RunOptions {
        solver: SolverOptions {
            tolerance_mps,
            start,
        },
        ..Default::default()
    };
    Ok(lapsim::simulate(&car, &track, &opts)?.summary.lap_time_s)
}
