//! `lapsim events`: the five dynamic events for one car and their points; with `--vary`
//! the points of each car variant, with `--sensitivity` the points a unit of each main
//! parameter is worth, with `--energy-budget-kwh` the power limit an accumulator allows.
//!
//! This file owns the arguments: it checks them, loads the car, rules, field and courses
//! every mode shares ([`Setup`]) and hands them to the mode the flags ask for. The modes:
//! [`competition`] (the plain run, which writes the output folder), [`energy_budget`] (its
//! `--energy-budget-kwh` addition), [`vary`] and [`sensitivity`]; [`report`] renders their
//! text and JSON, [`files`] assembles the plain run's output folder.

mod competition;
mod energy_budget;
mod files;
mod report;
mod sensitivity;
mod strategy;
mod vary;

use super::{check_default, note, shipped};
use crate::cli::{self, EventsArgs};
use lapsim::car::CarSpec;
use lapsim::error::{Error, Result};
use lapsim::events::rules::{Field, Rules};
use lapsim::events::Courses;
use lapsim::input::TrackOptions;
use lapsim::track::Track;
use std::path::Path;

/// What every mode needs: the car, the rules, the field and the courses.
struct Setup {
    /// The car file with the `--set` settings made.
    car: CarSpec,
    rules: Rules,
    field: Field,
    courses: Courses,
}

/// Run the command.
pub fn run(args: &EventsArgs) -> Result<()> {
    let s = setup(args)?;
    if !args.vary.is_empty() {
        return vary::run(args, &s);
    }
    if args.sensitivity {
        return sensitivity::run(args, &s);
    }
    competition::run(args, &s)
}

/// Check the arguments and load what every mode needs.
fn setup(args: &EventsArgs) -> Result<Setup> {
    let element_length_m = cli::check_element_length(args.element_length)?;
    if args.endurance_laps == Some(0) {
        return Err(Error::Usage {
            flag: "endurance-laps",
            message: "must be at least 1".into(),
        });
    }
    energy_budget::check(args.energy_budget_kwh)?;
    check_default(&args.car, cli::DEFAULT_CAR, "car")?;
    check_default(&args.autocross, cli::DEFAULT_TRACK, "autocross")?;
    check_default(&args.endurance, cli::DEFAULT_ENDURANCE, "endurance")?;
    check_default(&args.rules, cli::DEFAULT_RULES, "rules")?;
    check_default(&args.field, cli::DEFAULT_FIELD, "field")?;
    let overrides = lapsim::input::overrides::parse_set(&args.set)?;
    let car_path = shipped(&args.car, "cars");
    let car = lapsim::input::load_car_with(&car_path, &overrides)?;
    lapsim::input::events_toml::energy_source(&car, &car_path)?;
    let rules = lapsim::input::events_toml::load_rules(&shipped(&args.rules, "rules"))?;
    let field = lapsim::input::events_toml::load_field(&shipped(&args.field, "fields"))?;
    let opts = TrackOptions {
        element_length_m,
        ..TrackOptions::default()
    };
    for (flag, s) in [
        ("autocross-smoothing", args.autocross_smoothing),
        ("endurance-smoothing", args.endurance_smoothing),
    ] {
        let max = lapsim::track::smooth::MAX_SMOOTHING_M;
        if let Some(s) = s.filter(|s| !(s.is_finite() && (0.0..=max).contains(s))) {
            return Err(Error::Usage {
                flag,
                message: format!("must be between 0 and {max} m (got {s})"),
            });
        }
    }
    let smoothed = |smoothing_m| TrackOptions {
        smoothing_m,
        ..opts.clone()
    };
    let autocross = load_track(
        &args.autocross,
        &smoothed(args.autocross_smoothing),
        "autocross-smoothing",
    )?;
    let endurance_path = shipped(&args.endurance, "tracks");
    let endurance = load_track(
        &endurance_path,
        &smoothed(args.endurance_smoothing),
        "endurance-smoothing",
    )?;
    if !endurance.closed {
        return Err(Error::Track {
            source_name: endurance_path.display().to_string(),
            message: "endurance needs a circuit, and this track is an open course: give a \
                      closed track as --endurance (`closed = true` in a generated track or in \
                      a course map's sidecar)"
                .into(),
        });
    }
    if let Some(n) = args.endurance_laps {
        let most = endurance.max_laps();
        if n > most {
            return Err(Error::Usage {
                flag: "endurance-laps",
                message: format!(
                    "{n} laps of {} ({} elements a lap) is more than the {most} a run may have",
                    endurance.name,
                    endurance.elements.len()
                ),
            });
        }
    }
    let courses = Courses::new(
        &rules,
        autocross,
        endurance,
        args.endurance_laps,
        element_length_m,
    )?;
    Ok(Setup {
        car,
        rules,
        field,
        courses,
    })
}

/// Load a course; `smoothing_flag` is its smoothing flag here, named in its notes and
/// errors where the track builder names `run`'s and `track`'s `--smoothing` (which
/// `events` does not have).
fn load_track(path: &Path, opts: &TrackOptions, smoothing_flag: &str) -> Result<Track> {
    let flag = |text: &str| with_smoothing_flag(text, smoothing_flag);
    let loaded =
        lapsim::input::tracks::load(&shipped(path, "tracks"), opts).map_err(|e| match e {
            Error::Track {
                source_name,
                message,
            } => Error::Track {
                source_name,
                message: flag(&message),
            },
            other => other,
        })?;
    let notes: Vec<String> = loaded.built.notes.iter().map(|n| flag(n)).collect();
    note(&notes);
    Ok(loaded.built.track)
}

/// `text` with each mention of the flag `--smoothing` (not of a longer flag such as
/// `--smoothing-foo`) naming `--{flag}` instead.
fn with_smoothing_flag(text: &str, flag: &str) -> String {
    const FLAG: &str = "--smoothing";
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(FLAG) {
        let after = &rest[i + FLAG.len()..];
        out.push_str(&rest[..i]);
        if after.starts_with(|c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
            out.push_str(FLAG);
        } else {
            out.push_str("--");
            out.push_str(flag);
        }
        rest = after;
    }
    out.push_str(rest);
    out
}

/// The setup of `lapsim events` with `extra` arguments, from the repository's files.
#[cfg(test)]
fn setup_with(extra: &[&str]) -> Setup {
    use clap::Parser;
    let argv = ["lapsim", "events"].iter().chain(extra);
    match cli::Cli::try_parse_from(argv).unwrap().command {
        cli::Command::Events(args) => setup(&args).unwrap(),
        _ => unreachable!("an events command line"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_smoothing_hint_names_the_events_flag_of_its_course() {
        let hint = "the line turns back; a noisy source may need --smoothing, e.g. 2";
        assert_eq!(
            with_smoothing_flag(hint, "autocross-smoothing"),
            "the line turns back; a noisy source may need --autocross-smoothing, e.g. 2"
        );
        assert_eq!(
            with_smoothing_flag(
                "--smoothing 4 leaves; a wider --smoothing",
                "endurance-smoothing"
            ),
            "--endurance-smoothing 4 leaves; a wider --endurance-smoothing"
        );
        // Other flags are left alone.
        assert_eq!(
            with_smoothing_flag("see --smoothing-auto and --element-length", "x"),
            "see --smoothing-auto and --element-length"
        );
    }
}
