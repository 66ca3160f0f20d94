//! The energy strategies' lines of `lapsim events` (issue 18): for an electric car with an
//! accumulator, how endurance is driven to finish on it; with `--energy-budget-kwh`, how
//! it is driven within the budget. Each plan: the unconstrained run, each strategy at the
//! least it must give up, and which is better by how much. Rendering only.

use lapsim::events::strategy::{EnergyPlan, Strategy, StrategyRun};
use serde::Serialize;

/// The plans computed for one competition.
#[derive(Serialize)]
pub(crate) struct Plans<'a> {
    /// Finishing on the car's own accumulator (a car with one).
    #[serde(
        rename = "energy_plan_accumulator",
        skip_serializing_if = "Option::is_none"
    )]
    pub pack: Option<&'a EnergyPlan>,
    /// Fitting `--energy-budget-kwh`.
    #[serde(rename = "energy_plan_budget", skip_serializing_if = "Option::is_none")]
    pub budget: Option<&'a EnergyPlan>,
}

impl Plans<'_> {
    /// The lines of text of both plans.
    pub(crate) fn text(&self) -> String {
        let mut t = String::new();
        for plan in [self.pack, self.budget].into_iter().flatten() {
            t.push_str(&plan_text(plan));
        }
        t
    }
}

/// One strategy's details in words.
fn how(s: &Strategy) -> String {
    match s {
        Strategy::FullPower => "full power".into(),
        Strategy::PowerCap { power_limit_kw } => format!("power cap {power_limit_kw:.2} kW"),
        Strategy::LiftAndCoast {
            price_s_per_kj,
            coasted_m,
        } => format!(
            "lift-and-coast ({:.0} m; {:.2} s per wheel kWh)",
            coasted_m,
            price_s_per_kj * 3600.0,
        ),
    }
}

fn run_line(r: &StrategyRun) -> String {
    let soc = r.soc_end.map_or(String::new(), |s| {
        format!(", SOC {:.1} % at the end", 100.0 * s)
    });
    let cost = r
        .cost_s_per_kwh
        .map_or(String::new(), |c| format!(", {c:.1} s per kWh saved"));
    format!(
        "  {:<46} endurance {:.3} s, {:.3} kWh{soc}{cost}; endurance {:.1} + efficiency {:.1} points\n",
        how(&r.strategy),
        r.time_s,
        r.energy_kwh,
        r.endurance_points,
        r.efficiency_points,
    )
}

fn plan_text(p: &EnergyPlan) -> String {
    let what = match p.budget_kwh {
        Some(b) => format!("energy plan     to fit {b:.3} kWh"),
        None => "energy plan     to finish on the accumulator".to_string(),
    };
    let mut t = format!(
        "{what}: unconstrained endurance {:.3} s, {:.3} kWh\n",
        p.unconstrained.time_s, p.unconstrained.energy_kwh
    );
    if p.full_power_fits {
        t.push_str("  full power fits: no strategy needed\n");
        return t;
    }
    for r in &p.strategies {
        t.push_str(&run_line(r));
    }
    let chosen = p.chosen.name();
    match p.margin_s {
        Some(m) => t.push_str(&format!(
            "  best: {chosen}, {m:.3} s faster than the other\n"
        )),
        None => t.push_str(&format!("  best: {chosen} (the only one that fits)\n")),
    }
    t
}
