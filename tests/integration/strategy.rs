//! Energy strategies (issue 18): lift-and-coast against its closed form, and the two
//! strategies against each other on one budget.

use crate::common::{my20, repo, shipped};
use lapsim::car::CarSpec;
use lapsim::events::strategy::Strategy;
use lapsim::events::{Competition, Courses};
use lapsim::input::events_toml::{load_field, load_rules};
use lapsim::prepared::Prepared;
use lapsim::solver::{LiftAndCoast, Mode, Start, Workspace};
use lapsim::vehicle::Vehicle;
use lapsim::RunOptions;

fn flying() -> RunOptions {
    RunOptions {
        solver: lapsim::solver::SolverOptions {
            tolerance_mps: 1e-6,
            start: Start::Flying,
        },
        ..RunOptions::default()
    }
}

#[test]
fn a_coast_slows_by_drag_alone_and_only_lowers_the_profile() {
    let car = my20();
    let track = shipped("fsae_endurance");
    let prepared = Prepared::new(&track, flying());
    let mut ws = Workspace::new();
    let vehicle = Vehicle::new(&car);
    let full = prepared.lap_with(&mut ws, &vehicle, None, None).unwrap();
    let plan = LiftAndCoast {
        price_s_per_kj: 0.005,
    };
    let coasted = prepared
        .lap_with(&mut ws, &vehicle, None, Some(plan))
        .unwrap();
    // The single mass coasts on drag alone: (v_out² − v_in²) / 2d = −½ρCdA v_ave² / m.
    let k = 0.5 * car.aero.air_density_kgpm3 * car.aero.cda_m2 / car.mass_kg;
    let mut coast_m = 0.0;
    let mut before_m = 0.0;
    for (r, f) in coasted.elements.iter().zip(&full.elements) {
        let d = r.distance_m - before_m;
        before_m = r.distance_m;
        assert!(r.v_out_mps <= f.v_out_mps + 1e-9, "element {}", r.element);
        if r.mode == Mode::Coast {
            coast_m += d;
            let a = (r.v_out_mps.powi(2) - r.v_in_mps.powi(2)) / (2.0 * d);
            let drag = -k * r.v_ave_mps.powi(2);
            assert!(
                (a - drag).abs() < 1e-4,
                "element {}: {a} vs {drag}",
                r.element
            );
        }
    }
    assert!(coast_m > 50.0, "{coast_m} m coasted");
    // Coasting trades time for energy.
    assert!(coasted.summary.lap_time_s > full.summary.lap_time_s);
    assert!(coasted.summary.energy_kwh < full.summary.energy_kwh);
}

#[test]
fn coasting_longer_before_each_braking_point_saves_more_and_costs_more() {
    let car = my20();
    let track = shipped("fsae_endurance");
    let prepared = Prepared::new(&track, flying());
    let mut ws = Workspace::new();
    let vehicle = Vehicle::new(&car);
    let mut last = prepared
        .lap_with(&mut ws, &vehicle, None, None)
        .unwrap()
        .summary;
    // Up to coasts that save 40 % of the lap's energy; beyond, coasts are long against
    // their straights and the first-order price understates what they cost.
    for price in [0.0005, 0.001, 0.002, 0.004] {
        let plan = LiftAndCoast {
            price_s_per_kj: price,
        };
        let s = prepared
            .lap_with(&mut ws, &vehicle, None, Some(plan))
            .unwrap()
            .summary;
        assert!(s.energy_kwh < last.energy_kwh, "{price}: {s:?}");
        assert!(s.lap_time_s > last.lap_time_s, "{price}: {s:?}");
        // At the margin the last coast costs `price` s per kJ, the ones before it less (to
        // first order in the coast's length).
        let cost_s_per_kj =
            (s.lap_time_s - last.lap_time_s) / ((last.energy_kwh - s.energy_kwh) * 3600.0);
        assert!(cost_s_per_kj < 1.5 * price, "{price}: {cost_s_per_kj} s/kJ");
        last = s;
    }
}

fn competition_run(car: &CarSpec, laps: usize, check: impl Fn(&Competition<'_>, &mut Workspace)) {
    let rules = load_rules(&repo("rules/fsae-2021.toml")).unwrap();
    let field = load_field(&repo("fields/fsae-michigan-2019.toml")).unwrap();
    let autocross = shipped("autocross");
    let courses = Courses::new(
        &rules,
        autocross,
        shipped("fsae_endurance"),
        Some(laps),
        0.5,
    )
    .unwrap();
    let comp = Competition::new(&courses, &rules, &field, 1e-3).unwrap();
    let mut ws = Workspace::new();
    let _ = car;
    check(&comp, &mut ws);
}

#[test]
fn on_a_budget_20_percent_below_lift_and_coast_loses_less_time_than_a_power_cap() {
    let car = my20();
    competition_run(&car, 3, |comp, ws| {
        let free = comp.plan_energy(ws, &car, None).unwrap();
        assert!(free.full_power_fits);
        let budget = 0.8 * free.unconstrained.energy_kwh;
        let plan = comp.plan_energy(ws, &car, Some(budget)).unwrap();
        assert!(!plan.full_power_fits);
        let [cap, coast] = plan.strategies.as_slice() else {
            panic!("both strategies fit: {plan:?}")
        };
        assert!(matches!(cap.strategy, Strategy::PowerCap { .. }));
        assert!(matches!(coast.strategy, Strategy::LiftAndCoast { .. }));
        for s in [cap, coast] {
            assert!(s.energy_kwh <= budget + 1e-12, "{s:?}");
            // Each gives up no more than it must: within 1 % of the budget.
            assert!(s.energy_kwh > 0.99 * budget, "{s:?}");
            assert!(s.time_s > free.unconstrained.time_s);
        }
        // Energy spent just before braking is lost in the brakes: not spending it costs
        // less time than taking power away everywhere.
        assert!(coast.time_s < cap.time_s, "{coast:?} vs {cap:?}");
        assert!(matches!(plan.chosen, Strategy::LiftAndCoast { .. }));
        let margin = plan.margin_s.unwrap();
        assert!((margin - (cap.time_s - coast.time_s)).abs() < 1e-9);
        // The chosen strategy drives the events' endurance.
        let (outcome, _) = comp.run_with(ws, &car, plan.chosen).unwrap();
        assert!((outcome.endurance.time_s - coast.time_s).abs() < 1e-9);
        assert!(outcome.endurance.coasted_m > 0.0);
    });
}

#[test]
fn an_electric_car_that_runs_out_at_full_power_finishes_with_a_strategy() {
    let mut car: CarSpec =
        lapsim::input::car_toml::load_car(&repo("cars/ev_endurance.toml")).unwrap();
    // A quarter charged: about 1.5 kWh for 5 laps of 1.14 km at 0.4 kWh each.
    car.accumulator.as_mut().unwrap().initial_soc = Some(0.25);
    competition_run(&car, 5, |comp, ws| {
        let err = comp.run(ws, &car).unwrap_err().to_string();
        assert!(err.contains("accumulator is empty in lap"), "{err}");
        let plan = comp.plan_energy(ws, &car, None).unwrap();
        assert!(!plan.full_power_fits);
        assert!(!plan.strategies.is_empty());
        for s in &plan.strategies {
            let soc = s.soc_end.unwrap();
            assert!((0.0..0.25).contains(&soc), "{s:?}");
            assert!(s.energy_kwh < plan.unconstrained.energy_kwh);
        }
        let (outcome, laps) = comp.run_with(ws, &car, plan.chosen).unwrap();
        let pack = laps.endurance_pack.unwrap();
        assert_eq!(pack.rows.len(), laps.endurance.elements.len());
        // The state of charge only falls where the pack gives power.
        for w in pack.rows.windows(2) {
            if w[1].battery_power_kw > 0.0 {
                assert!(w[1].soc < w[0].soc);
            }
        }
        assert!(outcome.endurance.accumulator.unwrap().soc_end >= 0.0);
    });
}

#[test]
fn where_coasting_cannot_save_enough_the_power_cap_still_finishes() {
    let mut car: CarSpec =
        lapsim::input::car_toml::load_car(&repo("cars/ev_endurance.toml")).unwrap();
    // 0.16 of 6.2 kWh for 5 laps: about half of what full power would use. Coasting
    // before every braking point saves at most about a third of the energy; only less
    // power everywhere gets there.
    car.accumulator.as_mut().unwrap().initial_soc = Some(0.16);
    competition_run(&car, 5, |comp, ws| {
        let plan = comp.plan_energy(ws, &car, None).unwrap();
        let [cap] = plan.strategies.as_slice() else {
            panic!("only the power cap fits: {plan:?}")
        };
        assert!(matches!(cap.strategy, Strategy::PowerCap { .. }));
        assert_eq!(plan.chosen, cap.strategy);
        assert!(plan.margin_s.is_none());
        assert!(cap.soc_end.unwrap() >= 0.0);
    });
}

#[test]
fn a_pack_that_heats_up_is_derated_lap_by_lap_and_one_at_its_limit_cannot_start() {
    let mut car: CarSpec =
        lapsim::input::car_toml::load_car(&repo("cars/ev_endurance.toml")).unwrap();
    let a = car.accumulator.as_mut().unwrap();
    a.heat_capacity_j_per_k = Some(30_000.0);
    a.thermal_resistance_k_per_w = Some(0.05);
    a.initial_temperature_c = Some(45.0);
    competition_run(&car, 4, |comp, ws| {
        let (o, laps) = comp.run(ws, &car).unwrap();
        let pack = laps.endurance_pack.unwrap();
        let limits: Vec<f64> = pack.laps.iter().map(|l| l.motor_power_limit_kw).collect();
        let hot: Vec<f64> = pack
            .laps
            .iter()
            .map(|l| l.temperature_end_c.unwrap())
            .collect();
        // I²R heats it faster than 20 W/K cools it: past 50 °C the limit falls (and rises
        // again in a lap after one that let it cool).
        assert!(hot[0] > 45.0 && hot.iter().all(|&t| t < 60.0), "{hot:?}");
        assert!(limits[1..].iter().all(|&l| l < limits[0]), "{limits:?}");
        assert!(limits.iter().any(|&l| l < 0.9 * limits[0]), "{limits:?}");
        // Every element within the derating of its temperature: never more than the
        // pack gives at the temperature it has.
        assert!(pack
            .rows
            .iter()
            .all(|r| r.pack_temperature_c.unwrap() < 60.0));
        assert!(o.endurance.time_s > 0.0);
    });
    car.accumulator.as_mut().unwrap().initial_temperature_c = Some(60.0);
    competition_run(&car, 2, |comp, ws| {
        let err = comp.endurance_only(ws, &car).unwrap_err().to_string();
        assert!(err.contains("60 °C limit in lap 1"), "{err}");
    });
}

#[test]
fn a_budget_just_below_full_power_is_met_by_a_short_coast_and_a_hot_pack_is_planned() {
    let car: CarSpec = lapsim::input::car_toml::load_car(&repo("cars/ev_endurance.toml")).unwrap();
    competition_run(&car, 3, |comp, ws| {
        let full = comp.plan_energy(ws, &car, None).unwrap();
        assert!(full.full_power_fits);
        let (o, _) = comp.run(ws, &car).unwrap();
        let budget = 0.99 * o.endurance.energy_kwh;
        let plan = comp.plan_energy(ws, &car, Some(budget)).unwrap();
        for s in &plan.strategies {
            // Each gives up no more than it must: a coast of a few metres, not a floor.
            assert!(
                s.energy_kwh <= budget && s.energy_kwh > 0.98 * budget,
                "{s:?}"
            );
        }
    });
    // A pack that overheats at full power: planned to the finish, not refused.
    let mut hot = car.clone();
    let a = hot.accumulator.as_mut().unwrap();
    a.heat_capacity_j_per_k = Some(10_000.0);
    a.thermal_resistance_k_per_w = Some(0.01);
    a.initial_temperature_c = Some(50.0);
    competition_run(&hot, 3, |comp, ws| {
        let (o, laps, _) = comp.run_planned(ws, &hot).unwrap();
        let pack = laps.endurance_pack.unwrap();
        assert!(pack
            .rows
            .iter()
            .all(|r| r.pack_temperature_c.unwrap() <= 60.0 + 1e-9));
        assert!(o.endurance.time_s.is_finite());
    });
}

#[test]
fn a_sweep_case_of_an_electric_car_is_its_one_lap_stint() {
    let car: CarSpec = lapsim::input::car_toml::load_car(&repo("cars/ev_endurance.toml")).unwrap();
    let track = shipped("autocross");
    let prepared = Prepared::new(&track, RunOptions::default());
    let mut ws = Workspace::new();
    let case = prepared.case(&mut ws, &car).unwrap();
    let stint = lapsim::stint::drive(&car, 1, |_, vehicle, entry| {
        prepared.lap_with(&mut ws, vehicle, entry, None)
    })
    .unwrap();
    assert_eq!(case.lap_time_s, stint.lap.summary.lap_time_s);
    assert_eq!(case.energy_kwh, stint.lap.summary.energy_kwh);
    // Slower than the lap at the full pack's limit: the pack sags over the lap.
    let fresh = prepared
        .lap_with(&mut ws, &Vehicle::new(&car), None, None)
        .unwrap();
    assert!(case.lap_time_s > fresh.summary.lap_time_s);
}
