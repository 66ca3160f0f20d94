//! `lapsim events --energy-budget-kwh`: added to the plain run, the power limit at which
//! the endurance run uses no more than the accumulator's budget, and the points the car
//! scores under it. This file owns the flag's check and the budget's computation; its
//! line of text and its JSON are rendered in [`super::report`].

use lapsim::car::CarSpec;
use lapsim::error::{Error, Result};
use lapsim::events::{Budget, Competition};
use lapsim::solver::Workspace;

/// Refuse a budget that is not a positive, finite number of kWh.
pub(super) fn check(energy_budget_kwh: Option<f64>) -> Result<()> {
    if let Some(kwh) = energy_budget_kwh.filter(|k| !(k.is_finite() && *k > 0.0)) {
        return Err(Error::Usage {
            flag: "energy-budget-kwh",
            message: format!("must be a positive number of kWh (got {kwh})"),
        });
    }
    Ok(())
}

/// The budget's outcome for `car`, where `--energy-budget-kwh` was given.
pub(super) fn budget(
    comp: &Competition<'_>,
    ws: &mut Workspace,
    car: &CarSpec,
    energy_budget_kwh: Option<f64>,
) -> Result<Option<Budget>> {
    match energy_budget_kwh {
        Some(kwh) => Ok(Some(comp.energy_budget(ws, car, kwh)?)),
        None => Ok(None),
    }
}
