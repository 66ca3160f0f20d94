//! `lapsim events --vary KEY=VALUES` (with `--zip`): the points of each car variant of a
//! grid, solved in parallel; a case the car refuses is reported, not fatal. This file owns
//! the cases' computation; [`super::report`] renders them.

use super::{report, Setup};
use crate::app::print_stdout;
use crate::cli::{EventsArgs, Format};
use lapsim::car::Override;
use lapsim::error::Result;
use lapsim::events::Competition;
use lapsim::solver::Workspace;
use lapsim::sweep::Grid;
use rayon::prelude::*;
use serde::Serialize;

/// One `--vary` case's result.
#[derive(Serialize)]
pub(super) struct CaseResult {
    pub(super) values: serde_json::Map<String, serde_json::Value>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) events: Option<Vec<lapsim::events::EventScore>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) total_points: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) error: Option<String>,
}

/// Run every case of the `--vary` grid and print their points.
pub(super) fn run(args: &EventsArgs, s: &Setup) -> Result<()> {
    let grid = Grid::parse(&args.vary, args.zip)?;
    let comp = Competition::new(&s.courses, &s.rules, &s.field, args.tolerance)?;
    let results: Vec<(Vec<Override>, CaseResult)> = (0..grid.len())
        .into_par_iter()
        .map_init(Workspace::new, |ws, i| {
            let case = grid.case(i);
            let values = case
                .iter()
                .map(|o| (o.param.key.to_string(), report::json_value(&o.value)))
                .collect();
            let outcome = lapsim::input::car_toml::with_settings(&s.car, &case);
            let result =
                match outcome.and_then(|car| comp.run_planned(ws, &car).map(|(o, l, _)| (o, l))) {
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
            report::labelled_json(s, serde_json::json!({ "cases": cases }))
        }
        Format::Text => report::vary_text(s, &grid, &results),
    })
}
