//! The dynamic competition (thesis §1.1–1.3, §3.5.2): a car driven through the five FSAE
//! dynamic events the way the rules run them, and the points each scores against a field
//! of reference results. Pure: courses, rules and field in, times, energies and points
//! out; reading files and printing are the binary's job.
//!
//! - acceleration: the straight from a staged standing start, timed from the line;
//! - skidpad: the figure eight as a track, the second lap of each circle timed;
//! - autocross: one lap of the course from a standing start;
//! - endurance: laps of a circuit to about the rules' distance as one run (the first lap
//!   from a standing start, the rest flying, braking for a corner after the line done
//!   before it), with every lap's time and energy;
//! - efficiency: the endurance energy as CO2 against the endurance time.

pub mod courses;
pub mod rules;
pub mod strategy;

use crate::car::CarSpec;
use crate::energy::EnergySource;
use crate::error::Result;
use crate::lap::Lap;
use crate::prepared::Prepared;
use crate::solver::{LiftAndCoast, SolverOptions, Start, Workspace};
use crate::track::Track;
use crate::vehicle::Vehicle;
use crate::RunOptions;
use rules::{EfficiencyScore, Field, Rules};
use serde::Serialize;

/// The five dynamic events.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Event {
    /// 75 m from a standing start.
    Acceleration,
    /// The figure eight.
    Skidpad,
    /// One lap of the autocross course.
    Autocross,
    /// About 22 km of the endurance course.
    Endurance,
    /// Energy over endurance, against time.
    Efficiency,
}

impl Event {
    /// All five, in the order of the results table.
    pub const ALL: [Event; 5] = [
        Event::Acceleration,
        Event::Skidpad,
        Event::Autocross,
        Event::Endurance,
        Event::Efficiency,
    ];

    /// Name as written in outputs and folder names.
    pub fn name(self) -> &'static str {
        match self {
            Event::Acceleration => "acceleration",
            Event::Skidpad => "skidpad",
            Event::Autocross => "autocross",
            Event::Endurance => "endurance",
            Event::Efficiency => "efficiency",
        }
    }
}

/// The courses of one competition, built once for every car run on them.
#[derive(Debug, Clone)]
pub struct Courses {
    /// The acceleration run, staging included.
    pub acceleration: Track,
    /// The skidpad figure eight.
    pub skidpad: Track,
    /// The autocross course.
    pub autocross: Track,
    /// One lap of the endurance circuit.
    pub endurance_lap: Track,
    /// All the endurance laps as one open run.
    pub endurance: Track,
    /// Number of endurance laps.
    pub endurance_laps: usize,
    /// A lap and the first [`STINT_LOOKAHEAD_M`] of the next as one open run: a lap of an
    /// electric car's stint, with the corner after the line that the car may brake for
    /// before it.
    pub endurance_pair: Track,
    /// One lap as an open run: a stint's last lap.
    pub endurance_single: Track,
    /// Two whole laps as one open run: a stint's lap for a car whose braking from its top
    /// speed takes longer than [`STINT_LOOKAHEAD_M`].
    pub endurance_two: Track,
}

impl Courses {
    /// Build the rules' courses at `element_length_m` and the endurance run of `laps`
    /// laps of `endurance_lap` (default: the whole number of laps nearest the rules'
    /// distance).
    pub fn new(
        rules: &Rules,
        autocross: Track,
        endurance_lap: Track,
        laps: Option<usize>,
        element_length_m: f64,
    ) -> Result<Courses> {
        let laps = laps.unwrap_or_else(|| laps_for(rules.endurance.distance_m, &endurance_lap));
        Ok(Courses {
            acceleration: courses::acceleration(&rules.acceleration, element_length_m)?,
            skidpad: courses::skidpad(&rules.skidpad, element_length_m)?,
            endurance: endurance_lap.laps(laps)?,
            endurance_pair: lap_and_lookahead(&endurance_lap)?,
            endurance_single: endurance_lap.laps(1)?,
            endurance_two: endurance_lap.laps(2)?,
            autocross,
            endurance_lap,
            endurance_laps: laps,
        })
    }
}

/// A run that cannot be driven, named by its event and course (a car that is not valid
/// is the car's error, not the event's).
fn in_event(event: Event, track: &Track, e: crate::error::Error) -> crate::error::Error {
    use crate::error::Error;
    match e {
        Error::Unfinishable { .. }
        | Error::AccumulatorEmpty { .. }
        | Error::AccumulatorHot { .. }
        | Error::Internal { .. } => Error::Event {
            event: event.name(),
            course: track.name.clone(),
            source: Box::new(e),
        },
        other => other,
    }
}

/// Where `car`'s energy comes from; a combustion car without a usable thermal efficiency
/// cannot be scored (the command checks this against the car file first, with its path).
fn energy_source(car: &CarSpec) -> Result<EnergySource> {
    EnergySource::of(car).map_err(|bad| crate::error::Error::InvalidValue {
        path: car.name.clone().into(),
        key: bad.key,
        line: None,
        message: bad.message,
    })
}

/// How far into the next lap a stint's lap looks for the braking it must begin before the
/// line, m: longer than any FSAE braking zone (40 m/s at 0.8 g takes 100 m).
pub const STINT_LOOKAHEAD_M: f64 = 400.0;

/// The distance `vehicle` needs to brake from its top speed to rest at its weakest (no
/// downforce, straight, on the steepest descent of `lap`), m: v² / 2a at the lowest
/// speed's deceleration.
fn braking_from_top_m(vehicle: &Vehicle, lap: &Track) -> f64 {
    use crate::vehicle::VehicleModel;
    let steepest = lap
        .elements
        .iter()
        .map(|e| e.road)
        .min_by(|a, b| a.sin_grade().total_cmp(&b.sin_grade()))
        .filter(|r| r.sin_grade() < 0.0)
        .unwrap_or(crate::track::Road::FLAT);
    let decel = vehicle.brake_force_n(0.0, 0.0, &steepest) / vehicle.mass_kg();
    let top = vehicle.speed_cap_mps();
    if decel > 0.0 && top.is_finite() {
        top * top / (2.0 * decel)
    } else {
        f64::INFINITY
    }
}

/// `lap` and the first [`STINT_LOOKAHEAD_M`] of the lap after it, as one open run.
fn lap_and_lookahead(lap: &Track) -> Result<Track> {
    let mut pair = lap.laps(2)?;
    let n = lap.elements.len();
    let extra = lap
        .elements
        .partition_point(|e| e.end_distance_m < STINT_LOOKAHEAD_M);
    pair.elements.truncate((n + extra + 1).min(2 * n));
    Ok(pair)
}

/// Metres of `lap` driven coasting before a braking point.
fn coasted_m(lap: &Lap) -> f64 {
    let mut before = 0.0;
    let mut coasted = 0.0;
    for r in &lap.elements {
        if r.mode == crate::solver::Mode::Coast {
            coasted += r.distance_m - before;
        }
        before = r.distance_m;
    }
    coasted
}

/// The whole number of laps of `lap` nearest `distance_m`, at least one.
pub fn laps_for(distance_m: f64, lap: &Track) -> usize {
    let laps = (distance_m / lap.length_m()).round();
    if laps.is_finite() && laps >= 1.0 {
        laps.min(crate::track::MAX_ELEMENTS as f64) as usize
    } else {
        1
    }
}

/// One event's line of the results.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EventScore {
    /// Which event.
    pub event: Event,
    /// The scored time, s (skidpad: the average of the timed laps; none for efficiency).
    pub time_s: Option<f64>,
    /// Motor energy over the whole run, staging, entry and untimed laps included, kWh
    /// (efficiency: over endurance).
    pub energy_kwh: Option<f64>,
    /// Endurance only: the time the points are scored on, over the field's distance, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scored_time_s: Option<f64>,
    /// Points scored.
    pub points: f64,
    /// The most the event can score.
    pub max_points: f64,
}

/// One endurance lap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LapSplit {
    /// Lap number, from 1.
    pub lap: usize,
    /// Lap time, s.
    pub time_s: f64,
    /// Energy over the lap, kWh: out of the accumulator net of regeneration for a car
    /// with one, else at the motor.
    pub energy_kwh: f64,
    /// With an accumulator: its state of charge at the lap's end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub soc_end: Option<f64>,
    /// With an accumulator: regeneration into it over the lap, kWh.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub regen_kwh: Option<f64>,
    /// With an accumulator: the power limit at the motor the lap was driven at (the
    /// pack's, lower as it empties), kW.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor_power_limit_kw: Option<f64>,
    /// With an accumulator: what set that limit (`motor`: `max_power_kw`, the rules' or a
    /// strategy's cap; `charge`: the pack's voltage sag; `temperature`: its derating).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limited_by: Option<crate::vehicle::electric::LimitSource>,
}

/// An electric car's accumulator over endurance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AccumulatorDetail {
    /// State of charge at the start.
    pub soc_start: f64,
    /// State of charge at the finish.
    pub soc_end: f64,
    /// Where the energy went.
    pub energy: crate::stint::EnergyBalance,
}

/// The pack along an electric car's endurance run.
#[derive(Debug, Clone, PartialEq)]
pub struct EndurancePack {
    /// Every element.
    pub rows: Vec<crate::stint::PackRow>,
    /// Every lap.
    pub laps: Vec<crate::stint::StintLap>,
    /// The totals.
    pub energy: crate::stint::EnergyBalance,
    /// State of charge at the start.
    pub soc_start: f64,
}

/// Endurance in detail.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnduranceDetail {
    /// Every lap.
    pub laps: Vec<LapSplit>,
    /// Total distance, m.
    pub distance_m: f64,
    /// Total time, s.
    pub time_s: f64,
    /// Total energy, kWh: out of the accumulator net of regeneration for a car with one
    /// (what the rules' energy meter measures), else at the motor.
    pub energy_kwh: f64,
    /// With an accumulator: its state of charge and energy balance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accumulator: Option<AccumulatorDetail>,
    /// Metres coasted before braking points (the lift-and-coast strategy; 0 otherwise).
    pub coasted_m: f64,
    /// The time over the field's endurance distance, which is what is scored (the laps of
    /// the simulated course rarely add up to the field's distance exactly): the driven
    /// time plus the difference in distance at the flying laps' pace, s.
    pub scored_time_s: f64,
}

/// A car's results in the whole competition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// The five events in order.
    pub events: Vec<EventScore>,
    /// Sum of the events' points.
    pub total_points: f64,
    /// The two timed skidpad laps, right then left, s.
    pub skidpad_laps_s: [f64; 2],
    /// Endurance lap by lap.
    pub endurance: EnduranceDetail,
    /// The efficiency event's numbers.
    pub efficiency: EfficiencyScore,
}

impl Outcome {
    /// The line of `event`.
    pub fn event(&self, event: Event) -> &EventScore {
        self.events
            .iter()
            .find(|e| e.event == event)
            .expect("every event is scored")
    }
}

/// Every event's solved run, for velocity CSVs and plots.
#[derive(Debug, Clone)]
pub struct EventLaps {
    /// The acceleration run.
    pub acceleration: Lap,
    /// The skidpad run.
    pub skidpad: Lap,
    /// The autocross lap.
    pub autocross: Lap,
    /// The endurance run, every lap.
    pub endurance: Lap,
    /// With an accumulator: the pack along the endurance run.
    pub endurance_pack: Option<EndurancePack>,
}

/// A competition ready to score cars: the courses segmented and seen by driver vision
/// once, then any number of cars (variants of one car file).
pub struct Competition<'a> {
    rules: &'a Rules,
    field: &'a Field,
    courses: &'a Courses,
    acceleration: Prepared<'a>,
    skidpad: Prepared<'a>,
    autocross: Prepared<'a>,
    endurance: Prepared<'a>,
    endurance_pair: Prepared<'a>,
    endurance_single: Prepared<'a>,
    endurance_two: Prepared<'a>,
}

impl<'a> Competition<'a> {
    /// Prepare the four driven events of `courses`, every run from a standing start,
    /// solved to `tolerance_mps`.
    pub fn new(
        courses: &'a Courses,
        rules: &'a Rules,
        field: &'a Field,
        tolerance_mps: f64,
    ) -> Result<Self> {
        let opts = RunOptions {
            solver: SolverOptions {
                tolerance_mps,
                start: Start::Standing,
            },
            ..RunOptions::default()
        };
        opts.solver.validate()?;
        Ok(Competition {
            rules,
            field,
            courses,
            acceleration: Prepared::new(&courses.acceleration, opts),
            skidpad: Prepared::new(&courses.skidpad, opts),
            autocross: Prepared::new(&courses.autocross, opts),
            endurance: Prepared::new(&courses.endurance, opts),
            endurance_pair: Prepared::new(&courses.endurance_pair, opts),
            endurance_single: Prepared::new(&courses.endurance_single, opts),
            endurance_two: Prepared::new(&courses.endurance_two, opts),
        })
    }

    /// The courses.
    pub fn courses(&self) -> &Courses {
        self.courses
    }

    /// Drive every event with `car`, and score it.
    pub fn run(&self, ws: &mut Workspace, car: &CarSpec) -> Result<(Outcome, EventLaps)> {
        self.run_with(ws, car, strategy::Strategy::FullPower)
    }

    /// Drive every event with `car`, endurance with `strategy` (an energy plan's choice,
    /// [`Competition::plan_energy`]), and score it.
    pub fn run_with(
        &self,
        ws: &mut Workspace,
        car: &CarSpec,
        strategy: strategy::Strategy,
    ) -> Result<(Outcome, EventLaps)> {
        let source = energy_source(car)?;
        let c = self.courses;
        let mut drive = |event: Event, course: &Prepared, track: &Track| {
            course.lap(ws, car).map_err(|e| in_event(event, track, e))
        };
        let acceleration = drive(Event::Acceleration, &self.acceleration, &c.acceleration)?;
        let skidpad = drive(Event::Skidpad, &self.skidpad, &c.skidpad)?;
        let autocross = drive(Event::Autocross, &self.autocross, &c.autocross)?;
        let (endurance, endurance_pack) = match strategy {
            strategy::Strategy::FullPower => self.drive_endurance(ws, car, None)?,
            strategy::Strategy::PowerCap { power_limit_kw } => {
                self.drive_endurance(ws, &strategy::power_capped(car, power_limit_kw), None)?
            }
            strategy::Strategy::LiftAndCoast { price_s_per_kj, .. } => {
                self.drive_endurance(ws, car, Some(LiftAndCoast { price_s_per_kj }))?
            }
        };
        let laps = EventLaps {
            acceleration,
            skidpad,
            autocross,
            endurance,
            endurance_pack,
        };
        Ok((self.score(&laps, source), laps))
    }

    /// Endurance and efficiency only (for an energy budget's power search): the detail,
    /// endurance points and the efficiency numbers.
    pub fn endurance_only(
        &self,
        ws: &mut Workspace,
        car: &CarSpec,
    ) -> Result<(EnduranceDetail, f64, EfficiencyScore)> {
        let source = energy_source(car)?;
        let (lap, stint) = self.drive_endurance(ws, car, None)?;
        let detail = self.endurance_detail(&lap, stint.as_ref());
        let (points, efficiency) = self.endurance_points(&detail, source);
        Ok((detail, points, efficiency))
    }

    /// The endurance run of `car`: all its laps as one run, and for a car with an
    /// accumulator its pack along the run (the laps then driven one by one, each from the
    /// state the one before left, [`crate::stint`]); with `coast`, lifting and coasting
    /// before every braking point.
    fn drive_endurance(
        &self,
        ws: &mut Workspace,
        car: &CarSpec,
        coast: Option<LiftAndCoast>,
    ) -> Result<(Lap, Option<EndurancePack>)> {
        let in_endurance = |e| in_event(Event::Endurance, &self.courses.endurance, e);
        if car.accumulator.is_none() {
            let lap = match coast {
                None => self.endurance.lap(ws, car),
                Some(_) => self.endurance.lap_with(ws, &Vehicle::new(car), None, coast),
            };
            return Ok((lap.map_err(in_endurance)?, None));
        }
        let n = self.courses.endurance_laps;
        let lap_elements = self.courses.endurance_lap.elements.len();
        let stint = crate::stint::drive(car, n, |k, vehicle, entry| {
            if k + 1 == n {
                self.endurance_single.lap_with(ws, vehicle, entry, coast)
            } else {
                // The lap and enough of the next to brake from the top speed before it.
                let course = if braking_from_top_m(vehicle, &self.courses.endurance_lap)
                    <= STINT_LOOKAHEAD_M
                {
                    &self.endurance_pair
                } else {
                    &self.endurance_two
                };
                let pair = course.lap_with(ws, vehicle, entry, coast)?;
                Ok(pair.truncated(lap_elements))
            }
        })
        .map_err(in_endurance)?;
        let pack = EndurancePack {
            rows: stint.pack,
            laps: stint.laps,
            energy: stint.energy,
            soc_start: stint.soc_start,
        };
        Ok((stint.lap, Some(pack)))
    }

    fn endurance_detail(&self, lap: &Lap, pack: Option<&EndurancePack>) -> EnduranceDetail {
        let lap_m = self.courses.endurance_lap.length_m();
        let mut before = (0.0, 0.0);
        let laps: Vec<LapSplit> = (1..=self.courses.endurance_laps)
            .map(|k| {
                let (t, e) = lap.at_distance(k as f64 * lap_m);
                let stint_lap = pack.and_then(|p| p.laps.get(k - 1));
                let split = LapSplit {
                    lap: k,
                    time_s: t - before.0,
                    // An electric car's energy is what left its accumulator.
                    energy_kwh: stint_lap.map_or(e - before.1, |l| l.energy_kwh),
                    soc_end: stint_lap.map(|l| l.soc_end),
                    regen_kwh: stint_lap.map(|l| l.regen_kwh),
                    motor_power_limit_kw: stint_lap.map(|l| l.motor_power_limit_kw),
                    limited_by: stint_lap.map(|l| l.limited_by),
                };
                before = (t, e);
                split
            })
            .collect();
        let s = &lap.summary;
        let field_m = 1000.0 * self.field.endurance.distance_km;
        // The distance the laps fall short of the field's (or run past it) is driven at
        // the flying laps' pace, so the standing start counts once, as it does in the event.
        let flying: &[LapSplit] = match laps.len() {
            1 => &laps,
            _ => &laps[1..],
        };
        let flying_s: f64 = flying.iter().map(|l| l.time_s).sum();
        let pace_mps = flying.len() as f64 * lap_m / flying_s;
        EnduranceDetail {
            scored_time_s: s.lap_time_s + (field_m - s.distance_m) / pace_mps,
            laps,
            distance_m: s.distance_m,
            time_s: s.lap_time_s,
            energy_kwh: pack.map_or(s.energy_kwh, |p| p.energy.battery_kwh),
            coasted_m: coasted_m(lap),
            accumulator: pack.map(|p| AccumulatorDetail {
                soc_start: p.soc_start,
                soc_end: p.laps.last().map_or(p.soc_start, |l| l.soc_end),
                energy: p.energy,
            }),
        }
    }

    fn endurance_points(
        &self,
        d: &EnduranceDetail,
        source: EnergySource,
    ) -> (f64, EfficiencyScore) {
        let points = self
            .rules
            .endurance
            .score
            .points(d.scored_time_s, self.field.endurance.tmin_s);
        let efficiency = self.rules.efficiency.score(
            d.time_s,
            d.distance_m / 1000.0,
            d.energy_kwh,
            source,
            &self.field.endurance,
            &self.field.efficiency,
        );
        (points, efficiency)
    }

    /// Times, energies and points from the solved runs of a car whose energy comes from
    /// `source`.
    pub fn score(&self, laps: &EventLaps, source: EnergySource) -> Outcome {
        let (rules, field) = (self.rules, self.field);
        let between = |lap: &Lap, (from, to): (f64, f64)| {
            let (t0, _) = lap.at_distance(from);
            let (t1, _) = lap.at_distance(to);
            t1 - t0
        };
        let accel_s = between(
            &laps.acceleration,
            courses::acceleration_window(&rules.acceleration),
        );
        let [right, left] = courses::skidpad_windows(&rules.skidpad, &self.courses.skidpad);
        let skidpad_laps_s = [between(&laps.skidpad, right), between(&laps.skidpad, left)];
        let skidpad_s = 0.5 * (skidpad_laps_s[0] + skidpad_laps_s[1]);
        let autocross_s = laps.autocross.summary.lap_time_s;
        let endurance = self.endurance_detail(&laps.endurance, laps.endurance_pack.as_ref());
        let (endurance_points, efficiency) = self.endurance_points(&endurance, source);
        let timed = |event, t: f64, lap: &Lap, score: &rules::TimeScore, t_field_s| EventScore {
            event,
            time_s: Some(t),
            energy_kwh: Some(lap.summary.energy_kwh),
            points: score.points(t, t_field_s),
            max_points: score.max_points(),
            scored_time_s: None,
        };
        let events = vec![
            timed(
                Event::Acceleration,
                accel_s,
                &laps.acceleration,
                &rules.acceleration.score,
                field.acceleration.tmin_s,
            ),
            timed(
                Event::Skidpad,
                skidpad_s,
                &laps.skidpad,
                &rules.skidpad.score,
                field.skidpad.tmin_s,
            ),
            timed(
                Event::Autocross,
                autocross_s,
                &laps.autocross,
                &rules.autocross.score,
                field.autocross.tmin_s,
            ),
            // Reported as driven, scored on the time over the field's distance.
            EventScore {
                event: Event::Endurance,
                time_s: Some(endurance.time_s),
                energy_kwh: Some(endurance.energy_kwh),
                points: endurance_points,
                max_points: rules.endurance.score.max_points(),
                scored_time_s: Some(endurance.scored_time_s),
            },
            EventScore {
                event: Event::Efficiency,
                time_s: None,
                energy_kwh: Some(endurance.energy_kwh),
                points: efficiency.points,
                max_points: rules.efficiency.points,
                scored_time_s: None,
            },
        ];
        Outcome {
            total_points: events.iter().map(|e| e.points).sum(),
            events,
            skidpad_laps_s,
            endurance,
            efficiency,
        }
    }
}

/// The highest endurance power limit that fits an energy budget, and what it costs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Budget {
    /// The budget, kWh.
    pub budget_kwh: f64,
    /// The highest `powertrain.max_power_kw` whose endurance fits, kW.
    pub power_limit_kw: f64,
    /// False when the car's own power limit already fits (the budget does not bind).
    pub binding: bool,
    /// Endurance at that limit.
    pub endurance: EnduranceDetail,
    /// Endurance points at that limit.
    pub endurance_points: f64,
    /// Efficiency at that limit.
    pub efficiency: EfficiencyScore,
}

/// Lowest power limit an energy budget searches down to, kW.
pub const MIN_POWER_KW: f64 = 1.0;

/// The power limits an energy budget's search tells apart, kW.
pub const POWER_RESOLUTION_KW: f64 = 0.01;

impl Competition<'_> {
    /// The highest power limit, between [`MIN_POWER_KW`] and `car`'s own, with which
    /// endurance uses at most `budget_kwh`, by bisection (less power never uses more
    /// energy over the same laps: the car only goes slower where power limits it).
    /// Refused when even the lowest limit does not fit.
    pub fn energy_budget(
        &self,
        ws: &mut Workspace,
        car: &CarSpec,
        budget_kwh: f64,
    ) -> Result<Budget> {
        let car_power_kw = car.powertrain.max_power_kw;
        // A run fits when it finishes (an accumulator that runs out does not) within budget.
        let fits = |r: &Option<(EnduranceDetail, f64, EfficiencyScore)>| {
            r.as_ref()
                .is_some_and(|(d, _, _)| d.energy_kwh <= budget_kwh)
        };
        let full = self.endurance_scored(ws, car, None)?;
        let best = match full {
            Some(run) if run.0.energy_kwh <= budget_kwh => Some((car_power_kw, run)),
            _ => self.highest_power_cap(ws, car, &fits, POWER_RESOLUTION_KW)?,
        };
        let Some((kw, (endurance, endurance_points, efficiency))) = best else {
            return Err(crate::error::Error::Usage {
                flag: "energy-budget-kwh",
                message: format!(
                    "{budget_kwh} kWh is not enough: even at {} kW the {} laps of endurance do not fit",
                    MIN_POWER_KW.min(car_power_kw),
                    self.courses.endurance_laps
                ),
            });
        };
        Ok(Budget {
            budget_kwh,
            power_limit_kw: kw,
            binding: kw < car_power_kw,
            endurance,
            endurance_points,
            efficiency,
        })
    }
}
