//! A stint: laps driven one after another by an electric car whose accumulator carries its
//! state from each lap to the next (issue 18; beyond the thesis, which solves one lap at a
//! fixed power limit). Pure: the solve of one lap is the caller's closure.
//!
//! Each lap is solved at one power limit at the motor: the lower of the motor's own and
//! what the pack can give at the lap's *lowest* state of charge (its end, or a dip before
//! regeneration puts charge back; the pack's limit only falls as it empties, so the car
//! never asks for more than the pack has anywhere in the lap); the lowest is guessed from
//! the lap before and the lap solved again where it came out lower. With the pack's
//! thermal model the same holds for its highest temperature in the lap (its power derated
//! from there), guessed from the lap before's rise and tried again lower where the lap
//! stayed cooler (the limit rises again as the pack cools). Then the pack is stepped element by element through the solved lap: the motor's
//! power over the motor's and the inverter's efficiency out of it, regeneration on the
//! driven axles back into it (blended: the motor takes `regen_fraction` of the driven
//! axles' share of the brake force, within its torque and power and the pack's charge
//! limits, the friction brakes the rest, so the lap's speeds do not change).

use crate::car::CarSpec;
use crate::error::{Error, Result};
use crate::lap::Lap;
use crate::vehicle::accumulator::PackLimit;
use crate::vehicle::electric::{Electric, LimitSource};
use crate::vehicle::Vehicle;

/// Solves of one lap at most, guessing its lowest state of charge (and highest
/// temperature).
const MAX_SOLVES_PER_LAP: usize = 10;

/// How closely a lap's highest temperature is bracketed, K: a guess more than this above
/// what is known too cool is tried again lower (the limit may rise when the pack cooled).
const REFINE_C: f64 = 0.2;

/// The pack along one element.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PackRow {
    /// State of charge at the element's end, 0 to 1.
    pub soc: f64,
    /// Terminal voltage over the element, V.
    pub pack_voltage_v: f64,
    /// Current, A (positive: out of the pack).
    pub pack_current_a: f64,
    /// Power at the terminals, kW (positive: out of the pack, negative: regeneration in).
    pub battery_power_kw: f64,
    /// Regeneration into the pack, kW (≥ 0).
    pub regen_kw: f64,
    /// The pack's temperature at the element's end, °C (with a thermal model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pack_temperature_c: Option<f64>,
}

/// One lap of a stint.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StintLap {
    /// Lap number, from 1.
    pub lap: usize,
    /// Lap time, s.
    pub time_s: f64,
    /// Energy out of the pack's terminals, net of regeneration, kWh.
    pub energy_kwh: f64,
    /// Regeneration into the pack, kWh.
    pub regen_kwh: f64,
    /// State of charge at the lap's end.
    pub soc_end: f64,
    /// The power limit at the motor the lap was driven at, kW.
    pub motor_power_limit_kw: f64,
    /// The pack's temperature at the lap's end, °C (with a thermal model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub temperature_end_c: Option<f64>,
    /// What set that limit.
    pub limited_by: LimitSource,
}

/// Energy totals of a stint, kWh: where the pack's chemical energy went.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct EnergyBalance {
    /// Out of the terminals, net of regeneration.
    pub battery_kwh: f64,
    /// Into the terminals from regeneration.
    pub regen_kwh: f64,
    /// At the motor's shaft while driving.
    pub motor_kwh: f64,
    /// Heat in the pack's resistance.
    pub pack_loss_kwh: f64,
    /// The chemical energy the pack gave (terminals plus heat).
    pub chemical_kwh: f64,
}

/// A stint driven.
#[derive(Debug, Clone, PartialEq)]
pub struct Stint {
    /// Every element of every lap, as one run (distances, times and energies from the
    /// stint's start).
    pub lap: Lap,
    /// The pack along every element.
    pub pack: Vec<PackRow>,
    /// Lap by lap.
    pub laps: Vec<StintLap>,
    /// The totals.
    pub energy: EnergyBalance,
    /// State of charge at the start.
    pub soc_start: f64,
}

/// How a lap's pack steps went.
struct Integrated {
    /// State of charge at the lap's end.
    soc_end: f64,
    /// The lowest state of charge in the lap (below the end where regeneration put
    /// charge back after it).
    soc_min: f64,
    /// The temperature at the lap's end and its highest in the lap, °C.
    temperature_end_c: Option<f64>,
    temperature_max_c: Option<f64>,
    /// The first element where the lap asked for more than the pack could give (it gave
    /// what it could there), if any.
    short_at: Option<usize>,
}

/// Step the pack through `lap`'s elements from `soc`, adding to `totals` and `rows`.
/// Where the lap asks for more than the pack can give, the pack gives its most and the
/// element is reported; `Err` where it is empty, with the element.
fn integrate(
    electric: &Electric,
    lap: &Lap,
    soc: f64,
    temperature_c: Option<f64>,
    totals: &mut EnergyBalance,
    rows: &mut Vec<PackRow>,
) -> std::result::Result<Integrated, usize> {
    let pack = electric.pack();
    let (eta_e, eta_d) = (
        electric.electric_efficiency(),
        electric.drivetrain_efficiency(),
    );
    let mut soc = soc;
    let mut t_before = 0.0;
    let mut short_at = None;
    let mut soc_min = soc;
    let mut temperature_c = temperature_c;
    let mut temperature_max_c = temperature_c;
    for (i, r) in lap.elements.iter().enumerate() {
        let dt = r.time_s - t_before;
        t_before = r.time_s;
        let drive_w = 1000.0 * r.power_kw / eta_e;
        let regen_force_n = electric.regen_force_n(
            r.force_n,
            r.v_ave_mps,
            r.gear,
            r.motor_rpm,
            r.fz_front_n,
            r.fz_rear_n,
        );
        let regen_w = if regen_force_n > 0.0 {
            (regen_force_n * r.v_ave_mps * eta_d * eta_e).min(pack.max_charge_w(soc))
        } else {
            0.0
        };
        let mut power_w = drive_w - regen_w;
        let derate = pack.derate(temperature_c);
        let step = match pack.step_derated(soc, power_w, dt, derate) {
            Ok(step) => step,
            Err(PackLimit::Empty) => return Err(i),
            Err(PackLimit::Overdrawn(most_w)) => {
                short_at.get_or_insert(i);
                power_w = most_w;
                pack.step_derated(soc, power_w, dt, derate).map_err(|_| i)?
            }
        };
        temperature_c = pack.heated_c(temperature_c, step.loss_j, dt);
        temperature_max_c = hotter(temperature_max_c, temperature_c);
        totals.battery_kwh += power_w * dt / 3.6e6;
        totals.regen_kwh += regen_w * dt / 3.6e6;
        totals.motor_kwh += r.power_kw * dt / 3600.0;
        totals.pack_loss_kwh += step.loss_j / 3.6e6;
        totals.chemical_kwh += step.chemical_j / 3.6e6;
        soc = step.soc;
        soc_min = soc_min.min(soc);
        rows.push(PackRow {
            soc,
            pack_voltage_v: step.voltage_v,
            pack_current_a: step.current_a,
            battery_power_kw: power_w / 1000.0,
            regen_kw: regen_w / 1000.0,
            pack_temperature_c: temperature_c,
        });
    }
    Ok(Integrated {
        soc_end: soc,
        soc_min,
        temperature_end_c: temperature_c,
        temperature_max_c,
        short_at,
    })
}

/// Drive `laps` laps of a stint with `car` (which has an accumulator): `solve_lap(k,
/// vehicle, entry)` solves lap `k` (from 0) with `vehicle`, entered at `entry` m/s (none:
/// the first lap, which starts as the caller's course says), and gives that lap alone.
/// Refused when the pack runs out, naming the lap and the distance.
pub fn drive(
    car: &CarSpec,
    laps: usize,
    mut solve_lap: impl FnMut(usize, &Vehicle, Option<f64>) -> Result<Lap>,
) -> Result<Stint> {
    let electric = Electric::of(car).ok_or_else(|| Error::Internal {
        message: "a stint needs a car with an accumulator".into(),
    })?;
    let base = Vehicle::new(car);
    let base_kw = electric.motor_power_limit_kw(electric.pack().initial_soc());
    let soc_start = electric.pack().initial_soc();
    let mut soc = soc_start;
    let mut used = 0.0_f64;
    let mut temperature_c = electric.pack().initial_temperature_c();
    let mut rise_c = 0.0_f64;
    let mut entry: Option<f64> = None;
    let mut totals = EnergyBalance::default();
    let mut pack_rows: Vec<PackRow> = Vec::new();
    let mut stint_laps: Vec<StintLap> = Vec::with_capacity(laps);
    let mut whole: Option<Lap> = None;
    let mut driven_m = 0.0;
    for k in 0..laps {
        // The lap's lowest state of charge, guessed (from the lap before) and then taken
        // from the lap driven at the guess's limit. A lower guess lowers the limit, so the
        // lap uses less and ends higher: the second guess holds (within a few solves where
        // the pack's limit clips the first).
        let mut guess = (soc - used).max(0.0);
        // With a thermal model, the lap's hottest temperature likewise, bracketed: `cool_c`
        // a guess the lap ran hotter than (at first its start), `warm_c` one it stayed
        // within; the lowest that holds gives the highest limit.
        let max_c = electric.pack().thermal().map(|t| t.max_c);
        let mut cool_c = temperature_c;
        let mut warm_c: Option<f64> = None;
        let mut hottest_c = match (temperature_c, max_c) {
            (Some(c), Some(top)) => Some((c + rise_c).min(0.5 * (c + top)).max(c)),
            _ => None,
        };
        let mut solved = None;
        let mut short_m = 0.0;
        let mut from_start = false;
        for _ in 0..MAX_SOLVES_PER_LAP {
            let mut cap_kw = electric.motor_power_limit_at_kw(guess, hottest_c);
            if cap_kw <= 0.0 && electric.pack().derate(hottest_c) <= 0.0 {
                // Guessed at the limit: halfway back to what is known too cool.
                match (cool_c, hottest_c) {
                    (Some(c), Some(h)) if h - c > REFINE_C => {
                        hottest_c = Some(0.5 * (c + h));
                        continue;
                    }
                    _ => return Err(hot(k, short_m, driven_m + short_m, electric.pack())),
                }
            }
            if cap_kw <= 0.0 && !from_start {
                // Nothing left by the guessed end: drive at the limit of the lap's start
                // to find where the pack gives out.
                from_start = true;
                cap_kw = electric.motor_power_limit_at_kw(soc, temperature_c);
            }
            if cap_kw <= 0.0 {
                return Err(empty(k, short_m, driven_m + short_m));
            }
            let lap = if cap_kw == base_kw {
                solve_lap(k, &base, entry)?
            } else {
                solve_lap(k, &base.with_max_power_kw(car, cap_kw), entry)?
            };
            let mut t = totals;
            let mut rows = Vec::with_capacity(lap.elements.len());
            match integrate(&electric, &lap, soc, temperature_c, &mut t, &mut rows) {
                Ok(done) => {
                    let charge_ok = done.short_at.is_none() && done.soc_min >= guess - 1e-12;
                    let heat_ok = done.temperature_max_c <= hottest_c.map(|c| c + 1e-9);
                    if charge_ok && heat_ok {
                        // Drivable. Where the lap stayed well below the guess (it cooled at
                        // the lower limit), try cooler: at what it reached, or halfway.
                        warm_c = hottest_c;
                        let top = done.temperature_max_c;
                        let by = electric.limit_source(guess, hottest_c);
                        solved = Some((lap, t, rows, done, cap_kw, by));
                        match (top, cool_c, warm_c) {
                            (Some(top), Some(c), Some(w)) if w - top.max(c) > REFINE_C => {
                                hottest_c = Some(top.max(0.5 * (c + w)));
                            }
                            _ => break,
                        }
                        continue;
                    }
                    if !charge_ok {
                        short_m = done
                            .short_at
                            .map_or(short_m, |i| lap.elements[i].distance_m);
                        guess = done.soc_min.min(guess) - 1e-9;
                    }
                    if !heat_ok {
                        cool_c = hottest_c;
                        hottest_c = match (warm_c, done.temperature_max_c, hottest_c, max_c) {
                            // Between the two known guesses.
                            (Some(w), _, Some(h), _) => Some(0.5 * (h + w)),
                            // Hotter, at most halfway to the limit.
                            (None, Some(top), Some(h), Some(m)) => Some(top.min(0.5 * (h + m))),
                            (_, top, h, _) => hotter(h, top),
                        };
                    }
                    if solved.is_some() && charge_ok {
                        // A cooler try that ran too hot: the drivable lap stands unless the
                        // bracket is still wide.
                        if let (Some(c), Some(w)) = (cool_c, warm_c) {
                            if w - c <= REFINE_C {
                                break;
                            }
                        }
                    }
                }
                Err(_) if solved.is_some() => break,
                Err(i) => {
                    let at = lap.elements[i].distance_m;
                    let here = rows
                        .last()
                        .and_then(|r| r.pack_temperature_c)
                        .or(temperature_c);
                    if electric.pack().derate(here) <= 0.0 {
                        return Err(hot(k, at, driven_m + at, electric.pack()));
                    }
                    return Err(empty(k, at, driven_m + at));
                }
            }
        }
        let Some((lap, t, rows, done, cap_kw, limited_by)) = solved else {
            return Err(Error::Internal {
                message: format!("lap {}'s power limit did not settle", k + 1),
            });
        };
        stint_laps.push(StintLap {
            lap: k + 1,
            time_s: lap.summary.lap_time_s,
            energy_kwh: t.battery_kwh - totals.battery_kwh,
            regen_kwh: t.regen_kwh - totals.regen_kwh,
            soc_end: done.soc_end,
            motor_power_limit_kw: cap_kw,
            temperature_end_c: done.temperature_end_c,
            limited_by,
        });
        totals = t;
        used = soc - done.soc_min;
        soc = done.soc_end;
        if let (Some(start), Some(top)) = (temperature_c, done.temperature_max_c) {
            rise_c = top - start;
        }
        temperature_c = done.temperature_end_c;
        entry = lap.elements.last().map(|r| r.v_out_mps);
        driven_m += lap.summary.distance_m;
        pack_rows.extend(rows);
        match whole.as_mut() {
            None => {
                pack_rows.reserve(laps * lap.elements.len());
                let mut first = lap;
                first.elements.reserve((laps - 1) * first.elements.len());
                whole = Some(first);
            }
            Some(w) => w.append(&lap),
        }
    }
    let lap = whole.ok_or_else(|| Error::Internal {
        message: "a stint of no laps".into(),
    })?;
    Ok(Stint {
        lap,
        pack: pack_rows,
        laps: stint_laps,
        energy: totals,
        soc_start,
    })
}

/// The higher of two temperatures (none without a thermal model).
fn hotter(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.max(y)),
        (x, y) => x.or(y),
    }
}

/// The error of a pack too hot to give any power in lap `k` (from 0), `at_m` into it.
fn hot(k: usize, at_m: f64, driven_m: f64, pack: &crate::vehicle::accumulator::Pack) -> Error {
    Error::AccumulatorHot {
        lap: k + 1,
        at_m,
        driven_km: driven_m / 1000.0,
        max_c: pack.thermal().map_or(f64::NAN, |t| t.max_c),
    }
}

/// The error of a pack that runs out in lap `k` (from 0), `at_m` into it.
fn empty(k: usize, at_m: f64, driven_m: f64) -> Error {
    Error::AccumulatorEmpty {
        lap: k + 1,
        at_m,
        driven_km: driven_m / 1000.0,
    }
}
