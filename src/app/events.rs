//! `lapsim events`: the five dynamic events for one car and their points; with `--vary`
//! the points of each car variant, with `--sensitivity` the points a unit of each main
//! parameter is worth, with `--energy-budget-kwh` the power limit an accumulator allows.

use super::{check_default, note, print_stdout, shipped};
use crate::cli::{self, EventsArgs, Format};
use lapsim::car::CarSpec;
use lapsim::car::Override;
use lapsim::error::{Error, Result};
use lapsim::events::rules::{Field, Rules};
use lapsim::events::{Budget, Competition, Courses, Event, EventLaps, Outcome};
use lapsim::input::TrackOptions;
use lapsim::output;
use lapsim::sensitivity::{self, Difference, Probe};
use lapsim::solver::Workspace;
use lapsim::sweep::Grid;
use lapsim::track::Track;
use rayon::prelude::*;
use serde::Serialize;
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
        return vary(args, &s);
    }
    if args.sensitivity {
        return sensitivity(args, &s);
    }
    competition(args, &s)
}

fn setup(args: &EventsArgs) -> Result<Setup> {
    let element_length_m = cli::check_element_length(args.element_length)?;
    if args.endurance_laps == Some(0) {
        return Err(Error::Usage {
            flag: "endurance-laps",
            message: "must be at least 1".into(),
        });
    }
    if let Some(kwh) = args
        .energy_budget_kwh
        .filter(|k| !(k.is_finite() && *k > 0.0))
    {
        return Err(Error::Usage {
            flag: "energy-budget-kwh",
            message: format!("must be a positive number of kWh (got {kwh})"),
        });
    }
    check_default(&args.car, cli::DEFAULT_CAR, "car")?;
    check_default(&args.autocross, cli::DEFAULT_TRACK, "autocross")?;
    check_default(&args.endurance, cli::DEFAULT_ENDURANCE, "endurance")?;
    check_default(&args.rules, cli::DEFAULT_RULES, "rules")?;
    check_default(&args.field, cli::DEFAULT_FIELD, "field")?;
    let overrides = lapsim::input::overrides::parse_set(&args.set)?;
    let car = lapsim::input::load_car_with(&shipped(&args.car, "cars"), &overrides)?;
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

/// The JSON of one competition.
#[derive(Serialize)]
struct Report<'a> {
    car: &'a str,
    rules: &'a str,
    field: &'a str,
    #[serde(flatten)]
    outcome: &'a Outcome,
    #[serde(skip_serializing_if = "Option::is_none")]
    energy_budget: Option<&'a Budget>,
}

fn competition(args: &EventsArgs, s: &Setup) -> Result<()> {
    let comp = Competition::new(&s.courses, &s.rules, &s.field, args.tolerance)?;
    let mut ws = Workspace::new();
    let (outcome, laps) = comp.run(&mut ws, &s.car)?;
    let budget = match args.energy_budget_kwh {
        Some(kwh) => Some(comp.energy_budget(&mut ws, &s.car, kwh)?),
        None => None,
    };
    let report = Report {
        car: &s.car.name,
        rules: &s.rules.name,
        field: &s.field.name,
        outcome: &outcome,
        energy_budget: budget.as_ref(),
    };
    let json = serde_json::to_string_pretty(&report).expect("events JSON") + "\n";
    let files = event_files(args, s, &laps, &outcome, &json)?;
    let count = files.len();
    let (names, bytes): (Vec<String>, Vec<Vec<u8>>) = files.into_iter().unzip();
    let files: Vec<(&str, Vec<u8>)> = names.iter().map(String::as_str).zip(bytes).collect();
    let out = args.output.out_dir(cli::DEFAULT_EVENTS_OUT);
    output::write_files(&out, &files)?;
    print_stdout(&match args.output.format {
        Format::Json => json,
        Format::Text => {
            text(s, &outcome, budget.as_ref())
                + &format!("wrote         {} ({} files)\n", out.display(), count)
        }
    })
}

/// events.json, and each driven event's velocity CSV and plots in its own folder.
fn event_files(
    args: &EventsArgs,
    s: &Setup,
    laps: &EventLaps,
    outcome: &Outcome,
    json: &str,
) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = vec![("events.json".to_string(), json.as_bytes().to_vec())];
    let runs = [
        (
            Event::Acceleration,
            &laps.acceleration,
            &s.courses.acceleration,
        ),
        (Event::Skidpad, &laps.skidpad, &s.courses.skidpad),
        (Event::Autocross, &laps.autocross, &s.courses.autocross),
        (Event::Endurance, &laps.endurance, &s.courses.endurance),
    ];
    // The endurance plots show its first two laps (from rest, then flying): 22 km in one
    // 1600 px trace would be a solid band.
    let shown = s.courses.endurance_laps.min(2);
    let endurance_head = (
        laps.endurance
            .head(shown * s.courses.endurance_lap.elements.len()),
        s.courses.endurance_lap.laps(shown)?,
    );
    for (event, lap, track) in runs {
        let dir = event.name();
        files.push((
            format!("{dir}/velocity.csv"),
            output::csv::velocity_csv(lap),
        ));
        if args.output.no_plots {
            continue;
        }
        let (plotted, plotted_track) = match event {
            Event::Endurance => (&endurance_head.0, &endurance_head.1),
            _ => (lap, track),
        };
        let (title, timing) = plot_caption(s, event, lap, outcome, shown);
        for (name, bytes) in output::plot::all(plotted, plotted_track, &title, &timing, None)? {
            files.push((format!("{dir}/{name}"), bytes));
        }
    }
    let mut laps_csv = String::from("lap,time_s,energy_kwh\n");
    for l in &outcome.endurance.laps {
        laps_csv.push_str(&format!("{},{:.6},{:.6}\n", l.lap, l.time_s, l.energy_kwh));
    }
    files.push(("endurance/laps.csv".into(), laps_csv.into_bytes()));
    Ok(files)
}

/// The title of an event's plots (car and course) and what they say about time: the
/// time the event scores, and what of the run the plot shows where that is not the
/// scored time (an acceleration run from staging, a whole skidpad run, the first
/// `shown` endurance laps). `run` is the event's whole run.
fn plot_caption(
    s: &Setup,
    event: Event,
    run: &lapsim::lap::Lap,
    o: &Outcome,
    shown: usize,
) -> (String, String) {
    let c = &s.courses;
    let course = match event {
        Event::Acceleration => &c.acceleration.name,
        Event::Skidpad => &c.skidpad.name,
        Event::Autocross => &c.autocross.name,
        Event::Endurance | Event::Efficiency => &c.endurance_lap.name,
    };
    let title = format!("{} — {course}", s.car.name);
    let run_s = run.summary.lap_time_s;
    let scored = o.event(event).time_s.unwrap_or(f64::NAN);
    let timing = match event {
        Event::Acceleration => format!(
            "acceleration {scored:.3} s (timed from the line; run from staging {run_s:.3} s)"
        ),
        Event::Skidpad => {
            let [right, left] = o.skidpad_laps_s;
            format!(
                "skidpad timed laps {right:.3} s right / {left:.3} s left (whole run {run_s:.2} s)"
            )
        }
        Event::Autocross => format!("autocross lap {scored:.3} s"),
        Event::Endurance | Event::Efficiency => {
            let laps: Vec<String> = o.endurance.laps[..shown]
                .iter()
                .map(|l| format!("{:.3} s", l.time_s))
                .collect();
            let which = match shown {
                1 => "lap 1".to_string(),
                n => format!("laps 1–{n}"),
            };
            format!(
                "endurance {which} of {} shown: {} (scored {:.3} s)",
                c.endurance_laps,
                laps.join(" + "),
                o.endurance.scored_time_s
            )
        }
    };
    (title, timing)
}

fn text(s: &Setup, o: &Outcome, budget: Option<&Budget>) -> String {
    let mut t = format!(
        "{} at {} ({})\n\n{:<14}{:>12}{:>13}{:>9}{:>7}\n",
        s.car.name, s.field.name, s.rules.name, "event", "time", "energy", "points", "max"
    );
    let field_best = |event| match event {
        Event::Acceleration => Some(s.field.acceleration.tmin_s),
        Event::Skidpad => Some(s.field.skidpad.tmin_s),
        Event::Autocross => Some(s.field.autocross.tmin_s),
        Event::Endurance => Some(s.field.endurance.tmin_s),
        Event::Efficiency => None,
    };
    let mut any_best = false;
    for e in &o.events {
        let scored = match e.event {
            Event::Endurance => Some(o.endurance.scored_time_s),
            _ => e.time_s,
        };
        let best = matches!((scored, field_best(e.event)), (Some(t), Some(b)) if t <= b);
        any_best |= best;
        let time = e.time_s.map_or("—".to_string(), |t| format!("{t:.3} s"));
        let energy = e
            .energy_kwh
            .map_or(String::new(), |k| format!("{k:.3} kWh"));
        t.push_str(&format!(
            "{:<14}{time:>12}{energy:>13}{:>9.1}{:>7.1}{}\n",
            e.event.name(),
            e.points,
            e.max_points,
            if best { "  *" } else { "" }
        ));
    }
    let max: f64 = o.events.iter().map(|e| e.max_points).sum();
    t.push_str(&format!(
        "{:<14}{:>34.1}{max:>7.1}\n",
        "total", o.total_points
    ));
    if any_best {
        t.push_str("* faster than the field's best: the car sets Tmin and scores full points\n");
    }
    t.push('\n');
    let d = &o.endurance;
    let [right, left] = o.skidpad_laps_s;
    t.push_str(&format!(
        "skidpad       timed laps {right:.3} s right, {left:.3} s left\n"
    ));
    let (first, rest) = (d.laps[0], &d.laps[1..]);
    let flying =
        rest.iter()
            .map(|l| l.time_s)
            .fold(f64::NAN, |a, b| if a.is_nan() { b } else { a.max(b) });
    t.push_str(&format!(
        "endurance     {} lap{} of {} ({:.2} km): first {:.3} s, then {}; scored as {:.3} s over the field's {} km\n",
        d.laps.len(),
        if d.laps.len() == 1 { "" } else { "s" },
        s.courses.endurance_lap.name,
        d.distance_m / 1000.0,
        first.time_s,
        if rest.is_empty() {
            "none".to_string()
        } else {
            format!("{flying:.3} s")
        },
        d.scored_time_s,
        s.field.endurance.distance_km
    ));
    let f = &o.efficiency;
    t.push_str(&format!(
        "efficiency    {:.3} kWh = {:.2} kg CO2; factor {:.3} (min {:.3}, max {:.3}){}\n",
        d.energy_kwh,
        f.co2_kg,
        f.factor,
        f.factor_min,
        f.factor_max,
        if f.eligible { "" } else { ": not eligible" }
    ));
    if let Some(b) = budget {
        t.push_str(&format!(
            "energy budget {:.3} kWh: {}; endurance {:.3} s, {:.3} kWh, {:.1} points; efficiency {:.1} points\n",
            b.budget_kwh,
            if b.binding {
                format!("power limit {:.2} kW", b.power_limit_kw)
            } else {
                format!("does not bind at the car's {:.2} kW", b.power_limit_kw)
            },
            b.endurance.time_s,
            b.endurance.energy_kwh,
            b.endurance_points,
            b.efficiency.points
        ));
    }
    t
}

/// One `--vary` case's result.
#[derive(Serialize)]
struct CaseResult {
    values: serde_json::Map<String, serde_json::Value>,
    #[serde(skip_serializing_if = "Option::is_none")]
    events: Option<Vec<lapsim::events::EventScore>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    total_points: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
}

fn vary(args: &EventsArgs, s: &Setup) -> Result<()> {
    let grid = Grid::parse(&args.vary, args.zip)?;
    let comp = Competition::new(&s.courses, &s.rules, &s.field, args.tolerance)?;
    let results: Vec<(Vec<Override>, CaseResult)> = (0..grid.len())
        .into_par_iter()
        .map_init(Workspace::new, |ws, i| {
            let case = grid.case(i);
            let values = case
                .iter()
                .map(|o| (o.param.key.to_string(), json_value(&o.value)))
                .collect();
            let outcome = s.car.with(&case).map_err(Error::from);
            let result = match outcome.and_then(|car| comp.run(ws, &car)) {
                Ok((o, _)) => CaseResult {
                    values,
                    events: Some(o.events),
                    total_points: Some(o.total_points),
                    error: None,
                },
                Err(e) => CaseResult {
                    values,
                    events: None,
                    total_points: None,
                    error: Some(e.to_string()),
                },
            };
            (case, result)
        })
        .collect();
    print_stdout(&match args.output.format {
        Format::Json => {
            let cases: Vec<&CaseResult> = results.iter().map(|r| &r.1).collect();
            labelled_json(s, serde_json::json!({ "cases": cases }))
        }
        Format::Text => vary_text(s, &grid, &results),
    })
}

/// `body` (an object) after the car, rules and field it was computed for, as JSON text.
fn labelled_json(s: &Setup, body: serde_json::Value) -> String {
    let mut out = serde_json::Map::new();
    out.insert("car".into(), s.car.name.clone().into());
    out.insert("rules".into(), s.rules.name.clone().into());
    out.insert("field".into(), s.field.name.clone().into());
    if let serde_json::Value::Object(body) = body {
        out.extend(body);
    }
    serde_json::to_string_pretty(&out).expect("events JSON") + "\n"
}

fn json_value(v: &lapsim::car::Value) -> serde_json::Value {
    use lapsim::car::Value;
    match v {
        // A whole number as an integer (`250`, as the CSV of a sweep writes it).
        Value::Number(x) if x.fract() == 0.0 && x.abs() < 9.0e15 => serde_json::json!(*x as i64),
        Value::Number(x) => serde_json::json!(x),
        Value::Text(t) => serde_json::json!(t),
        Value::Points(p) => serde_json::json!(p),
    }
}

fn vary_text(s: &Setup, grid: &Grid, results: &[(Vec<Override>, CaseResult)]) -> String {
    let varies = grid.varies();
    let mut t = format!(
        "{} at {} ({}): points\n\n",
        s.car.name, s.field.name, s.rules.name
    );
    let width = |k: &str| k.len().max(10) + 2;
    for v in varies {
        t.push_str(&format!("{:<w$}", v.key(), w = width(v.key())));
    }
    for e in Event::ALL {
        t.push_str(&format!("{:>13}", e.name()));
    }
    t.push_str(&format!("{:>9}\n", "total"));
    for (case, r) in results {
        for (o, v) in case.iter().zip(varies) {
            t.push_str(&format!("{:<w$}", o.value.to_string(), w = width(v.key())));
        }
        match (&r.events, r.total_points) {
            (Some(events), Some(total)) => {
                for e in events {
                    t.push_str(&format!("{:>13.2}", e.points));
                }
                t.push_str(&format!("{total:>9.2}\n"));
            }
            _ => t.push_str(&format!(
                "  cannot run: {}\n",
                r.error.as_deref().unwrap_or("")
            )),
        }
    }
    t
}

/// The parameters of `--sensitivity`, their steps, and how much of each a row reports.
const PROBES: [Probe; 5] = [
    Probe::new("mass_kg", 1.0, 1.0),
    Probe::new("aero.cla_m2", 0.05, 0.1),
    Probe::new("aero.cda_m2", 0.05, 0.1),
    Probe::new("powertrain.max_power_kw", 1.0, 10.0),
    Probe::new("tire.mu", 0.01, 0.1),
];

/// Finer than the default, so that differences of nearby cars are not step noise.
const SENSITIVITY_TOLERANCE_MPS: f64 = 1e-6;

#[derive(Serialize)]
struct SensitivityRow {
    key: &'static str,
    value: f64,
    per: String,
    /// `central`, or `forward` / `backward` where one side is not a valid car.
    difference: Difference,
    /// Points gained per `per`, event by event, in [`Event::ALL`] order.
    #[serde(skip_serializing_if = "Option::is_none")]
    points: Option<serde_json::Map<String, serde_json::Value>>,
    /// Their sum.
    #[serde(skip_serializing_if = "Option::is_none")]
    total_points: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
}

fn sensitivity(args: &EventsArgs, s: &Setup) -> Result<()> {
    let tolerance = args.tolerance.min(SENSITIVITY_TOLERANCE_MPS);
    let comp = Competition::new(&s.courses, &s.rules, &s.field, tolerance)?;
    let mut ws = Workspace::new();
    // The points of each event, in Event::ALL order (the total is their sum).
    let mut points = |car: &CarSpec| -> Result<Vec<f64>> {
        let (o, _) = comp.run(&mut ws, car)?;
        Ok(o.events.iter().map(|e| e.points).collect())
    };
    let base = points(&s.car)?;
    let base_total: f64 = base.iter().sum();
    let mut rows = Vec::new();
    for p in &PROBES {
        let slope = sensitivity::slope(&s.car, p, &base, &mut points)?;
        let shown = slope
            .per_unit
            .map(|d| d.iter().map(|x| x * p.many).collect::<Vec<f64>>());
        rows.push(SensitivityRow {
            key: p.key,
            value: slope.value,
            per: p.per(),
            difference: slope.difference,
            points: shown.as_ref().ok().map(|d| {
                Event::ALL
                    .iter()
                    .zip(d)
                    .map(|(e, x)| (e.name().to_string(), serde_json::json!(x)))
                    .collect()
            }),
            total_points: shown.as_ref().ok().map(|d| d.iter().sum()),
            error: shown.err(),
        });
    }
    print_stdout(&match args.output.format {
        Format::Json => labelled_json(
            s,
            serde_json::json!({ "total_points": base_total, "parameters": rows }),
        ),
        Format::Text => sensitivity_text(s, base_total, &rows),
    })
}

fn sensitivity_text(s: &Setup, total: f64, rows: &[SensitivityRow]) -> String {
    let mut t = format!(
        "{} at {} ({}): {:.1} points\npoints gained by central differences (one-sided where marked)\n\n{:<25}{:>10}{:>12}",
        s.car.name, s.field.name, s.rules.name, total, "parameter", "value", "change"
    );
    for e in Event::ALL {
        t.push_str(&format!("{:>13}", e.name()));
    }
    t.push_str(&format!("{:>9}\n", "total"));
    for r in rows {
        t.push_str(&format!("{:<25}{:>10.4}{:>12}", r.key, r.value, r.per));
        match (&r.points, r.total_points) {
            (Some(p), Some(total)) => {
                for e in Event::ALL {
                    let v = p[e.name()].as_f64().unwrap_or(f64::NAN);
                    t.push_str(&format!("{v:>13.3}"));
                }
                t.push_str(&format!("{total:>9.3}"));
                if r.difference != Difference::Central {
                    t.push_str(&format!("  ({} difference)", r.difference.name()));
                }
                t.push('\n');
            }
            _ => t.push_str(&format!(
                "  cannot vary: {}\n",
                r.error.as_deref().unwrap_or("")
            )),
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The setup of `lapsim events` with `extra` arguments, from the repository's files.
    fn setup_with(extra: &[&str]) -> Setup {
        use clap::Parser;
        let argv = ["lapsim", "events"].iter().chain(extra);
        match cli::Cli::try_parse_from(argv).unwrap().command {
            cli::Command::Events(args) => setup(&args).unwrap(),
            _ => unreachable!("an events command line"),
        }
    }

    #[test]
    fn event_plots_are_titled_with_the_scored_time_and_what_they_show() {
        let s = setup_with(&["--endurance-laps", "3"]);
        let comp = Competition::new(&s.courses, &s.rules, &s.field, 1e-3).unwrap();
        let (o, laps) = comp.run(&mut Workspace::new(), &s.car).unwrap();
        let caption = |event, lap| plot_caption(&s, event, lap, &o, 2);
        let t = |x: f64| format!("{x:.3} s");

        let (title, timing) = caption(Event::Acceleration, &laps.acceleration);
        let scored = o.event(Event::Acceleration).time_s.unwrap();
        let run = laps.acceleration.summary.lap_time_s;
        // The staged run takes longer than the timed 75 m: the two must not be confused.
        assert!(run > scored + 0.05, "run {run} s, scored {scored} s");
        assert!(title.contains(&s.car.name) && title.contains(&s.courses.acceleration.name));
        assert!(
            timing.starts_with(&format!("acceleration {}", t(scored))),
            "{timing}"
        );
        assert!(
            timing.contains(&format!("run from staging {}", t(run))),
            "{timing}"
        );

        let (_, timing) = caption(Event::Skidpad, &laps.skidpad);
        let [right, left] = o.skidpad_laps_s;
        let whole = laps.skidpad.summary.lap_time_s;
        assert!(whole > 3.0 * right, "the run is more than its timed laps");
        assert!(
            timing.contains(&format!("{} right / {} left", t(right), t(left)))
                && timing.contains(&format!("whole run {whole:.2} s")),
            "{timing}"
        );

        let (_, timing) = caption(Event::Autocross, &laps.autocross);
        let lap = o.event(Event::Autocross).time_s.unwrap();
        assert_eq!(timing, format!("autocross lap {}", t(lap)));

        let (title, timing) = caption(Event::Endurance, &laps.endurance);
        let d = &o.endurance;
        assert!(title.contains(&s.courses.endurance_lap.name));
        assert!(
            timing.starts_with("endurance laps 1–2 of 3 shown")
                && timing.contains(&format!(
                    "{} + {}",
                    t(d.laps[0].time_s),
                    t(d.laps[1].time_s)
                ))
                && timing.contains(&format!("scored {}", t(d.scored_time_s))),
            "{timing}"
        );
        assert!(
            !timing.contains(&t(d.time_s)),
            "not the whole run's time: {timing}"
        );
    }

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
