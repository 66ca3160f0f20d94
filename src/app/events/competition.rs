//! `lapsim events` without `--vary` or `--sensitivity`: one competition for the car, its
//! output folder written and its report printed. This file owns the run's order: solve the
//! events, add the energy budget where asked, write the files, print the text or JSON.

use super::{energy_budget, files, report, Setup};
use crate::app::print_stdout;
use crate::cli::{self, EventsArgs, Format};
use lapsim::error::Result;
use lapsim::events::Competition;
use lapsim::output;
use lapsim::solver::Workspace;

/// Run the competition, write its folder and print its report.
pub(super) fn run(args: &EventsArgs, s: &Setup) -> Result<()> {
    let comp = Competition::new(&s.courses, &s.rules, &s.field, args.tolerance)?;
    let mut ws = Workspace::new();
    // An electric car with an accumulator drives endurance so that it finishes on it.
    let (outcome, laps, pack_plan) = comp.run_planned(&mut ws, &s.car)?;
    let budget = energy_budget::budget(&comp, &mut ws, &s.car, args.energy_budget_kwh)?;
    let budget_plan = match args.energy_budget_kwh {
        Some(kwh) => Some(comp.plan_energy(&mut ws, &s.car, Some(kwh))?),
        None => None,
    };
    let plans = report::Plans {
        pack: pack_plan.as_ref(),
        budget: budget_plan.as_ref(),
    };
    let json = report::competition_json(s, &outcome, budget.as_ref(), &plans);
    let files = files::event_files(args, s, &laps, &outcome, &json)?;
    let count = files.len();
    let (names, bytes): (Vec<String>, Vec<Vec<u8>>) = files.into_iter().unzip();
    let files: Vec<(&str, Vec<u8>)> = names.iter().map(String::as_str).zip(bytes).collect();
    let out = args.output.out_dir(cli::DEFAULT_EVENTS_OUT);
    output::write_files(&out, &files)?;
    print_stdout(&match args.output.format {
        Format::Json => json,
        Format::Text => {
            report::competition_text(s, &outcome, budget.as_ref(), &plans)
                + &format!("wrote         {} ({} files)\n", out.display(), count)
        }
    })
}
