//! Driving endurance to an energy budget (issue 18): the trade a team makes between the
//! endurance and the efficiency points. Pure.
//!
//! A run fits when it finishes (an electric car's accumulator never runs out) using at
//! most the budget (`--energy-budget-kwh`; with none, the accumulator's own energy is the
//! budget: finishing is the test). Two strategies are searched, each by bisection on its
//! one number (both use less energy the harder they are applied):
//! - **power cap**: a lower `powertrain.max_power_kw` (measured where the car's limit is:
//!   at the accumulator for an electric car with one): the car goes slower wherever power
//!   limits it;
//! - **lift-and-coast** ([`crate::solver::coast`]): coasting before every braking point,
//!   longest where it costs least time per energy saved, at one marginal price.
//!
//! The better is the one with the shorter endurance time on the same budget. Each is
//! reported against the unconstrained run (full power with the accumulator held at its
//! start: what the car would use without a budget): the time it costs per kWh saved, and
//! the endurance and efficiency points it scores.

use super::{Competition, EnduranceDetail, MIN_POWER_KW};
use crate::car::CarSpec;
use crate::error::{Error, Result};
use crate::events::rules::EfficiencyScore;
use crate::solver::{LiftAndCoast, Workspace};
use serde::Serialize;

/// Power caps the plan tells apart, kW (coarser than `--energy-budget-kwh`'s line, to keep
/// the plan's search short).
const PLAN_POWER_RESOLUTION_KW: f64 = 0.1;
/// Lift-and-coast prices searched, s per kJ: from none to coasting nearly everywhere.
const MAX_PRICE_S_PER_KJ: f64 = 1.0e3;
/// The lowest lift-and-coast price tried, s per kJ (a coast of millimetres).
const MIN_PRICE_S_PER_KJ: f64 = 1e-6;
/// Relative resolution of the lift-and-coast price.
const PRICE_RESOLUTION: f64 = 1e-2;

/// How endurance is driven.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "strategy", rename_all = "snake_case")]
pub enum Strategy {
    /// At the car's limits.
    FullPower,
    /// At a lower power limit, kW (where the car's limit is measured).
    PowerCap {
        /// The limit, kW.
        power_limit_kw: f64,
    },
    /// Lifting and coasting before every braking point.
    LiftAndCoast {
        /// The marginal price: seconds the last metre of each coast costs per kJ of drive
        /// energy it saves at the wheels.
        price_s_per_kj: f64,
        /// Metres coasted over the run.
        coasted_m: f64,
    },
}

impl Strategy {
    /// Name as written in outputs.
    pub fn name(&self) -> &'static str {
        match self {
            Strategy::FullPower => "full power",
            Strategy::PowerCap { .. } => "power cap",
            Strategy::LiftAndCoast { .. } => "lift-and-coast",
        }
    }
}

/// Endurance driven one way.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrategyRun {
    /// How.
    pub strategy: Strategy,
    /// Endurance time, s.
    pub time_s: f64,
    /// Energy (out of the accumulator net of regeneration for a car with one), kWh.
    pub energy_kwh: f64,
    /// State of charge at the finish (a car with an accumulator).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub soc_end: Option<f64>,
    /// Endurance points.
    pub endurance_points: f64,
    /// Efficiency points.
    pub efficiency_points: f64,
    /// Time lost against the unconstrained run per kWh saved, s/kWh (none for the
    /// unconstrained run itself).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost_s_per_kwh: Option<f64>,
}

/// The energy strategies' outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnergyPlan {
    /// The budget, kWh (none: the accumulator's own energy).
    pub budget_kwh: Option<f64>,
    /// Full power with the accumulator held at its start: what the car would use.
    pub unconstrained: StrategyRun,
    /// Whether full power fits (then no strategy is needed).
    pub full_power_fits: bool,
    /// The strategies searched, each at the least it must give up to fit (empty when full
    /// power fits).
    pub strategies: Vec<StrategyRun>,
    /// The fastest way to fit: full power, or the better strategy.
    pub chosen: Strategy,
    /// How much faster the chosen strategy is than the other one, s (none when full
    /// power fits or only one strategy fits).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin_s: Option<f64>,
}

/// One endurance run's numbers: its detail, endurance points and efficiency, or `None`
/// when the accumulator runs out.
type Scored = Option<Endurance>;

/// An endurance run's detail, endurance points and efficiency.
type Endurance = (EnduranceDetail, f64, EfficiencyScore);

impl Competition<'_> {
    /// Endurance of `car` driven with `coast`: scored, or `None` when the accumulator runs
    /// out (any other failure is an error).
    pub(super) fn endurance_scored(
        &self,
        ws: &mut Workspace,
        car: &CarSpec,
        coast: Option<LiftAndCoast>,
    ) -> Result<Scored> {
        let source = super::energy_source(car)?;
        match self.drive_endurance(ws, car, coast) {
            Ok((lap, pack)) => {
                let detail = self.endurance_detail(&lap, pack.as_ref());
                let (points, efficiency) = self.endurance_points(&detail, source);
                Ok(Some((detail, points, efficiency)))
            }
            Err(e) if runs_out(&e) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// The fastest way for `car` to drive endurance within `budget_kwh` (none: the
    /// accumulator's own energy), with both strategies searched when full power does not
    /// fit. Refused when neither fits.
    pub fn plan_energy(
        &self,
        ws: &mut Workspace,
        car: &CarSpec,
        budget_kwh: Option<f64>,
    ) -> Result<EnergyPlan> {
        let fits = |s: &Scored| {
            s.as_ref()
                .is_some_and(|(d, _, _)| budget_kwh.is_none_or(|b| d.energy_kwh <= b))
        };
        let full = self.endurance_scored(ws, car, None)?;
        // The unconstrained run: the accumulator held at its start (a thousand times the
        // capacity keeps its state of charge, so its voltage, where it began; the heat
        // capacity its temperature). Only a pack that gives nothing at its start fails it:
        // full power's error says where.
        let mut held = car.clone();
        if let Some(a) = held.accumulator.as_mut() {
            a.cell_capacity_ah *= 1e3;
            // And its temperature: a thousand times the heat capacity.
            a.heat_capacity_j_per_k = a.heat_capacity_j_per_k.map(|c| 1e3 * c);
        }
        let Some(reference) = self.endurance_scored(ws, &held, None)? else {
            return Err(self.full_power_error(ws, car));
        };
        let unconstrained = run_of(Strategy::FullPower, &reference, None);
        if fits(&full) {
            return Ok(EnergyPlan {
                budget_kwh,
                unconstrained,
                full_power_fits: true,
                strategies: Vec::new(),
                chosen: Strategy::FullPower,
                margin_s: None,
            });
        }
        let mut strategies = Vec::new();
        if let Some(run) = self.power_cap(ws, car, &fits)? {
            strategies.push(run_of(run.0, &run.1, Some(&reference)));
        }
        if let Some(run) = self.coast(ws, car, &fits)? {
            strategies.push(run_of(run.0, &run.1, Some(&reference)));
        }
        let best = strategies
            .iter()
            .min_by(|a, b| a.time_s.total_cmp(&b.time_s))
            .cloned()
            .ok_or_else(|| match budget_kwh {
                Some(b) => Error::Usage {
                    flag: "energy-budget-kwh",
                    message: format!(
                        "{b} kWh is not enough: neither a power cap down to {MIN_POWER_KW} kW nor coasting finishes endurance within it"
                    ),
                },
                // Nothing gets it to the finish: where full power runs out.
                None => self.full_power_error(ws, car),
            })?;
        let margin_s = match strategies.as_slice() {
            [a, b] => Some((a.time_s - b.time_s).abs()),
            _ => None,
        };
        Ok(EnergyPlan {
            budget_kwh,
            unconstrained,
            full_power_fits: false,
            strategies,
            chosen: best.strategy,
            margin_s,
        })
    }

    /// Every event driven and scored as a team would run it: a car with an accumulator
    /// drives endurance the fastest way that finishes on it ([`Competition::plan_energy`]),
    /// any other car at full power. With the plan, where one was made.
    pub fn run_planned(
        &self,
        ws: &mut Workspace,
        car: &CarSpec,
    ) -> Result<(super::Outcome, super::EventLaps, Option<EnergyPlan>)> {
        let plan = match car.accumulator {
            Some(_) => Some(self.plan_energy(ws, car, None)?),
            None => None,
        };
        let chosen = plan.as_ref().map_or(Strategy::FullPower, |p| p.chosen);
        let (outcome, laps) = self.run_with(ws, car, chosen)?;
        Ok((outcome, laps, plan))
    }

    /// The error of `car`'s full-power endurance (one that does not finish).
    fn full_power_error(&self, ws: &mut Workspace, car: &CarSpec) -> Error {
        self.drive_endurance(ws, car, None)
            .err()
            .unwrap_or_else(|| Error::Internal {
                message: "an endurance that ran out finished when driven again".into(),
            })
    }

    /// The highest power cap that fits, by bisection (less power never uses more).
    fn power_cap(
        &self,
        ws: &mut Workspace,
        car: &CarSpec,
        fits: &dyn Fn(&Scored) -> bool,
    ) -> Result<Option<(Strategy, Endurance)>> {
        let best = self.highest_power_cap(ws, car, fits, PLAN_POWER_RESOLUTION_KW)?;
        Ok(best.map(|(kw, b)| (Strategy::PowerCap { power_limit_kw: kw }, b)))
    }

    /// The highest power limit between [`MIN_POWER_KW`] and `car`'s own whose endurance
    /// `fits`, to `resolution_kw`, by bisection, with that endurance; `None` when even
    /// the lowest does not fit. (Less power never uses more energy over the same laps.)
    pub(super) fn highest_power_cap(
        &self,
        ws: &mut Workspace,
        car: &CarSpec,
        fits: &dyn Fn(&Scored) -> bool,
        resolution_kw: f64,
    ) -> Result<Option<(f64, Endurance)>> {
        let at =
            |kw: f64, ws: &mut Workspace| self.endurance_scored(ws, &power_capped(car, kw), None);
        let (mut lo, mut hi) = (
            MIN_POWER_KW.min(car.powertrain.max_power_kw),
            car.powertrain.max_power_kw,
        );
        let mut best = at(lo, ws)?;
        if !fits(&best) {
            return Ok(None);
        }
        while hi - lo > resolution_kw {
            let mid = 0.5 * (lo + hi);
            let r = at(mid, ws)?;
            if fits(&r) {
                (lo, best) = (mid, r);
            } else {
                hi = mid;
            }
        }
        Ok(best.map(|b| (lo, b)))
    }

    /// The lowest lift-and-coast price that fits, by bisection on a log scale (more
    /// coasting uses less).
    fn coast(
        &self,
        ws: &mut Workspace,
        car: &CarSpec,
        fits: &dyn Fn(&Scored) -> bool,
    ) -> Result<Option<(Strategy, Endurance)>> {
        let at = |price: f64, ws: &mut Workspace| {
            let plan = LiftAndCoast {
                price_s_per_kj: price,
            };
            self.endurance_scored(ws, car, Some(plan))
        };
        // Double up to a price that fits, or halve down to one that does not (price 0 is
        // full power, which does not fit), then bisect between them.
        let mut hi = 2e-3;
        let mut best = at(hi, ws)?;
        let doubled = !fits(&best);
        while !fits(&best) {
            hi *= 2.0;
            if hi > MAX_PRICE_S_PER_KJ {
                return Ok(None);
            }
            best = at(hi, ws)?;
        }
        let mut lo = hi / 2.0;
        if !doubled {
            loop {
                if lo < MIN_PRICE_S_PER_KJ {
                    lo = 0.0;
                    break;
                }
                let r = at(lo, ws)?;
                if !fits(&r) {
                    break;
                }
                (hi, best) = (lo, r);
                lo /= 2.0;
            }
        }
        while lo > 0.0 && hi / lo > 1.0 + PRICE_RESOLUTION {
            let mid = (lo * hi).sqrt();
            let r = at(mid, ws)?;
            if fits(&r) {
                (hi, best) = (mid, r);
            } else {
                lo = mid;
            }
        }
        let Some(b) = best else { return Ok(None) };
        let coasted_m = b.0.coasted_m;
        Ok(Some((
            Strategy::LiftAndCoast {
                price_s_per_kj: hi,
                coasted_m,
            },
            b,
        )))
    }
}

/// `car` with its power limit at `power_limit_kw` (where the car's limit is measured),
/// its regeneration's limit kept at the car's own (which defaults to `max_power_kw`).
pub fn power_capped(car: &CarSpec, power_limit_kw: f64) -> CarSpec {
    let mut capped = car.clone();
    let p = &mut capped.powertrain;
    p.regen_power_kw = Some(p.regen_power_kw.unwrap_or(p.max_power_kw));
    p.max_power_kw = power_limit_kw;
    capped
}

/// Whether `e` is an accumulator running out (in an event or not).
fn runs_out(e: &Error) -> bool {
    match e {
        Error::AccumulatorEmpty { .. } | Error::AccumulatorHot { .. } => true,
        Error::Event { source, .. } | Error::Lap { source, .. } => runs_out(source),
        _ => false,
    }
}

/// The report of a run driven with `strategy`, against `reference` where given.
fn run_of(
    strategy: Strategy,
    (d, points, efficiency): &Endurance,
    reference: Option<&Endurance>,
) -> StrategyRun {
    StrategyRun {
        strategy,
        time_s: d.time_s,
        energy_kwh: d.energy_kwh,
        soc_end: d.accumulator.map(|a| a.soc_end),
        endurance_points: *points,
        efficiency_points: efficiency.points,
        cost_s_per_kwh: reference
            .map(|(r, _, _)| (d.time_s - r.time_s) / (r.energy_kwh - d.energy_kwh)),
    }
}
