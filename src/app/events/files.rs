//! The plain run's output folder: `events.json`, each driven event's velocity CSV and
//! plots in a folder of its own (with captions that say what time is scored and what of
//! the run a plot shows), and the endurance laps' CSV; for a car with an accumulator the
//! endurance CSVs carry the pack and `endurance/endurance_energy.png` shows it over the
//! whole run.

use super::Setup;
use crate::cli::EventsArgs;
use lapsim::error::Result;
use lapsim::events::{Event, EventLaps, Outcome};
use lapsim::output;

/// events.json, and each driven event's velocity CSV and plots in its own folder.
pub(super) fn event_files(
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
        let pack = match event {
            Event::Endurance => laps.endurance_pack.as_ref().map(|p| p.rows.as_slice()),
            _ => None,
        };
        files.push((
            format!("{dir}/velocity.csv"),
            output::csv::velocity_csv_with(lap, pack),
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
    if let (Some(pack), false) = (&laps.endurance_pack, args.output.no_plots) {
        files.push((
            "endurance/endurance_energy.png".into(),
            energy_plot(s, &laps.endurance, pack, outcome)?,
        ));
    }
    files.push(("endurance/laps.csv".into(), laps_csv(outcome)));
    Ok(files)
}

/// `endurance/laps.csv`: `lap,time_s,energy_kwh`, and for a car with an accumulator
/// `soc_end,regen_kwh,motor_power_limit_kw` after them.
fn laps_csv(outcome: &Outcome) -> Vec<u8> {
    let pack = outcome.endurance.accumulator.is_some();
    let mut csv = String::from(if pack {
        "lap,time_s,energy_kwh,soc_end,regen_kwh,motor_power_limit_kw\n"
    } else {
        "lap,time_s,energy_kwh\n"
    });
    for l in &outcome.endurance.laps {
        csv.push_str(&format!("{},{:.6},{:.6}", l.lap, l.time_s, l.energy_kwh));
        if let (true, Some(soc), Some(regen), Some(kw)) =
            (pack, l.soc_end, l.regen_kwh, l.motor_power_limit_kw)
        {
            csv.push_str(&format!(",{soc:.8},{regen:.6},{kw:.4}"));
        }
        csv.push('\n');
    }
    csv.into_bytes()
}

/// `endurance_energy.png`: the pack over the whole endurance, captioned with its laps,
/// distance, state of charge and energy.
fn energy_plot(
    s: &Setup,
    run: &lapsim::lap::Lap,
    pack: &lapsim::events::EndurancePack,
    o: &Outcome,
) -> Result<Vec<u8>> {
    let lap_m = s.courses.endurance_lap.length_m();
    let d = &o.endurance;
    let lap_ends_m: Vec<f64> = (1..=d.laps.len()).map(|k| k as f64 * lap_m).collect();
    let lap_energy: Vec<(f64, f64)> = d.laps.iter().map(|l| (l.energy_kwh, l.time_s)).collect();
    let soc_end = pack.laps.last().map_or(pack.soc_start, |l| l.soc_end);
    let title = format!("{} — {}", s.car.name, s.courses.endurance_lap.name);
    let timing = format!(
        "{} laps, {:.2} km: charge {:.1} % to {:.1} %, {:.3} kWh out, {:.3} kWh regenerated",
        d.laps.len(),
        d.distance_m / 1000.0,
        100.0 * pack.soc_start,
        100.0 * soc_end,
        pack.energy.battery_kwh,
        pack.energy.regen_kwh
    );
    let energy_run = output::plot::EnergyRun {
        lap: run,
        pack: &pack.rows,
        soc_start: pack.soc_start,
        lap_ends_m: &lap_ends_m,
        lap_energy: &lap_energy,
    };
    output::plot::endurance_energy_png(&energy_run, &title, &timing)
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

#[cfg(test)]
mod tests {
    use super::super::setup_with;
    use super::*;
    use lapsim::events::Competition;
    use lapsim::solver::Workspace;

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
}
