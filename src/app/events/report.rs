//! The text and JSON `lapsim events` prints, mode by mode: a competition's table and
//! notes (with the energy budget's line) and its `events.json`; the `--vary` table; the
//! `--sensitivity` table; and the JSON of those two modes, labelled with the car, rules
//! and field they were computed for. Rendering only: the modes compute what is shown.

use super::sensitivity::SensitivityRow;
use super::vary::CaseResult;
use super::Setup;
use lapsim::car::Override;
use lapsim::events::{Budget, Event, Outcome};
use lapsim::sensitivity::Difference;
use lapsim::sweep::Grid;
use serde::Serialize;

/// The JSON of one competition.
#[derive(Serialize)]
struct Report<'a> {
    car: &'a str,
    rules: &'a str,
    field: &'a str,
    /// A car with an accumulator: the power limit at the motor the rules allow, kW (each
    /// endurance lap's `motor_power_limit_kw` is lower where the pack's voltage sag set it).
    #[serde(skip_serializing_if = "Option::is_none")]
    rules_motor_power_limit_kw: Option<f64>,
    #[serde(flatten)]
    outcome: &'a Outcome,
    #[serde(skip_serializing_if = "Option::is_none")]
    energy_budget: Option<&'a Budget>,
    #[serde(flatten)]
    plans: &'a Plans<'a>,
}

pub(super) use super::strategy::Plans;

/// A competition's JSON (`events.json`, and what `--format json` prints).
pub(super) fn competition_json(
    s: &Setup,
    outcome: &Outcome,
    budget: Option<&Budget>,
    plans: &Plans,
) -> String {
    let report = Report {
        car: &s.car.name,
        rules: &s.rules.name,
        field: &s.field.name,
        rules_motor_power_limit_kw: rules_motor_power_limit_kw(&s.car),
        outcome,
        energy_budget: budget,
        plans,
    };
    serde_json::to_string_pretty(&report).expect("events JSON") + "\n"
}

/// A competition's text: the events' table, then the notes on skidpad, endurance,
/// efficiency and, where asked, the energy budget.
pub(super) fn competition_text(
    s: &Setup,
    o: &Outcome,
    budget: Option<&Budget>,
    plans: &Plans,
) -> String {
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
    let fuel = match (
        f.fuel_l,
        lapsim::energy::EnergySource::of(&s.car)
            .ok()
            .and_then(|e| e.fuel()),
    ) {
        (Some(l), Some(fuel)) => format!(" = {l:.2} L {}", lapsim::energy::fuel_name(fuel)),
        _ => String::new(),
    };
    t.push_str(&format!(
        "efficiency    {:.3} kWh{fuel} = {:.2} kg CO2; factor {:.3} (min {:.3}, max {:.3}){}\n",
        d.energy_kwh,
        f.co2_kg,
        f.factor,
        f.factor_min,
        f.factor_max,
        if f.eligible { "" } else { ": not eligible" }
    ));
    if let Some((a, rules_kw)) = d
        .accumulator
        .as_ref()
        .zip(rules_motor_power_limit_kw(&s.car))
    {
        t.push_str(&accumulator_lines(d, a, rules_kw));
        t.push_str(&lap_table(d, rules_kw));
    }
    if let Some(b) = budget {
        t.push_str(&budget_line(b));
    }
    t.push_str(&plans.text());
    t
}

/// The power limit at the motor the rules allow a car with an accumulator, kW: its
/// `max_power_kw` where it is measured, at the accumulator times the inverter's and the
/// motor's efficiency (`None` without an accumulator).
fn rules_motor_power_limit_kw(car: &lapsim::car::CarSpec) -> Option<f64> {
    lapsim::vehicle::electric::Electric::of(car).map(|e| e.rules_motor_kw())
}

/// A limit below the rules' by more than this is the pack's, kW.
const SAG_KW: f64 = 1e-6;

/// An electric car's accumulator over endurance: the state of charge from start to
/// finish, the energy balance, and where the pack's limit fell below the rules'
/// `rules_kw` (at the motor).
fn accumulator_lines(
    d: &lapsim::events::EnduranceDetail,
    a: &lapsim::events::AccumulatorDetail,
    rules_kw: f64,
) -> String {
    let e = &a.energy;
    let mut t = format!(
        "accumulator   charge {:.1} % to {:.1} %; {:.3} kWh out of the pack net of {:.3} kWh regeneration, {:.3} kWh lost in its resistance ({:.3} kWh chemical)\n",
        100.0 * a.soc_start,
        100.0 * a.soc_end,
        e.battery_kwh,
        e.regen_kwh,
        e.pack_loss_kwh,
        e.chemical_kwh
    );
    use lapsim::vehicle::electric::LimitSource;
    let limits: Vec<(usize, f64, Option<LimitSource>)> = d
        .laps
        .iter()
        .filter_map(|l| Some((l.lap, l.motor_power_limit_kw?, l.limited_by)))
        .collect();
    let by_pack = |l: &&(usize, f64, Option<LimitSource>)| {
        l.1 < rules_kw - SAG_KW
            && matches!(l.2, Some(LimitSource::Charge | LimitSource::Temperature))
    };
    let lowest = limits
        .iter()
        .filter(by_pack)
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let why = |s: Option<LimitSource>| match s {
        Some(LimitSource::Temperature) => "its temperature derates it",
        _ => "its voltage sags",
    };
    t.push_str(&match (limits.iter().find(by_pack), lowest) {
        (Some(&(from, kw, by)), Some(&(low, low_kw, low_by))) => format!(
            "power limit   the pack's below the rules' {rules_kw:.2} kW at the motor from lap {from}: {kw:.2} kW ({}), lowest {low_kw:.2} kW in lap {low} ({})\n",
            why(by),
            why(low_by)
        ),
        _ => match limits.iter().map(|l| l.1).reduce(f64::min) {
            Some(cap_kw) if cap_kw < rules_kw - SAG_KW => format!(
                "power limit   a strategy's cap of {cap_kw:.2} kW at the motor (the rules' {rules_kw:.2} kW)\n"
            ),
            _ => format!("power limit   the rules' {rules_kw:.2} kW at the motor in every lap\n"),
        },
    });
    t
}

/// Endurance lap by lap for a car with an accumulator: time, energy out of the pack,
/// regeneration, state of charge at the lap's end and the power limit at the motor it
/// was driven at, marked where it is below the rules' `rules_kw`: `sag` where the pack's
/// charge set it, `hot` its temperature, `cap` a strategy's power cap.
fn lap_table(d: &lapsim::events::EnduranceDetail, rules_kw: f64) -> String {
    let mut t = format!(
        "\n{:<6}{:>11}{:>12}{:>12}{:>9}{:>14}\n",
        "lap", "time", "energy", "regen", "charge", "power limit"
    );
    for l in &d.laps {
        let (Some(soc), Some(regen), Some(kw)) = (l.soc_end, l.regen_kwh, l.motor_power_limit_kw)
        else {
            continue;
        };
        t.push_str(&format!(
            "{:<6}{:>11}{:>12}{:>12}{:>9}{:>14}{}\n",
            l.lap,
            format!("{:.3} s", l.time_s),
            format!("{:.3} kWh", l.energy_kwh),
            format!("{regen:.3} kWh"),
            format!("{:.1} %", 100.0 * soc),
            format!("{kw:.2} kW"),
            match l.limited_by {
                _ if kw >= rules_kw - SAG_KW => "",
                Some(lapsim::vehicle::electric::LimitSource::Charge) => "  sag",
                Some(lapsim::vehicle::electric::LimitSource::Temperature) => "  hot",
                _ => "  cap",
            }
        ));
    }
    t
}

/// The energy budget's line of text.
fn budget_line(b: &Budget) -> String {
    format!(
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
    )
}

/// `body` (an object) after the car, rules and field it was computed for, as JSON text.
pub(super) fn labelled_json(s: &Setup, body: serde_json::Value) -> String {
    let mut out = serde_json::Map::new();
    out.insert("car".into(), s.car.name.clone().into());
    out.insert("rules".into(), s.rules.name.clone().into());
    out.insert("field".into(), s.field.name.clone().into());
    if let serde_json::Value::Object(body) = body {
        out.extend(body);
    }
    serde_json::to_string_pretty(&out).expect("events JSON") + "\n"
}

/// A car parameter's value as JSON.
pub(super) fn json_value(v: &lapsim::car::Value) -> serde_json::Value {
    use lapsim::car::Value;
    match v {
        // A whole number as an integer (`250`, as the CSV of a sweep writes it).
        Value::Number(x) if x.fract() == 0.0 && x.abs() < 9.0e15 => serde_json::json!(*x as i64),
        Value::Number(x) => serde_json::json!(x),
        Value::Text(t) => serde_json::json!(t),
        Value::Points(p) => serde_json::json!(p),
        Value::Choice(c) => serde_json::json!(c),
        Value::List(l) => serde_json::json!(l),
    }
}

/// The `--vary` table: a row of each event's points for each case.
pub(super) fn vary_text(s: &Setup, grid: &Grid, results: &[(Vec<Override>, CaseResult)]) -> String {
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

/// The `--sensitivity` table: the points a change of each parameter gains, event by event.
pub(super) fn sensitivity_text(s: &Setup, total: f64, rows: &[SensitivityRow]) -> String {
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
