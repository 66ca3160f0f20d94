//! `lapsim events --sensitivity`: the points a unit of each main car parameter is worth,
//! event by event, by the library's central differences (one-sided where one side is not
//! a valid car). This file owns the parameters probed and the rows' computation;
//! [`super::report`] renders them.

use super::{report, Setup};
use crate::app::print_stdout;
use crate::cli::{EventsArgs, Format};
use lapsim::car::CarSpec;
use lapsim::error::Result;
use lapsim::events::{Competition, Event};
use lapsim::sensitivity::{self, Difference, Probe};
use lapsim::solver::Workspace;
use serde::Serialize;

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

/// One parameter's row: its value, the change a row reports and the points it gains.
#[derive(Serialize)]
pub(super) struct SensitivityRow {
    pub(super) key: &'static str,
    pub(super) value: f64,
    pub(super) per: String,
    /// `central`, or `forward` / `backward` where one side is not a valid car.
    pub(super) difference: Difference,
    /// Points gained per `per`, event by event, in [`Event::ALL`] order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) points: Option<serde_json::Map<String, serde_json::Value>>,
    /// Their sum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) total_points: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) error: Option<String>,
}

/// Probe each parameter of [`PROBES`] and print the points it is worth.
pub(super) fn run(args: &EventsArgs, s: &Setup) -> Result<()> {
    let tolerance = args.tolerance.min(SENSITIVITY_TOLERANCE_MPS);
    let comp = Competition::new(&s.courses, &s.rules, &s.field, tolerance)?;
    let mut ws = Workspace::new();
    // The points of each event, in Event::ALL order (the total is their sum).
    let mut points = |car: &CarSpec| -> Result<Vec<f64>> {
        let (o, _, _) = comp.run_planned(&mut ws, car)?;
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
        Format::Json => report::labelled_json(
            s,
            serde_json::json!({ "total_points": base_total, "parameters": rows }),
        ),
        Format::Text => report::sensitivity_text(s, base_total, &rows),
    })
}
