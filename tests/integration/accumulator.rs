//! The electric car's accumulator (issue 18), against the physics written out here: an
//! ideal pack's constant-power discharge against its energy, a resistive pack at constant
//! current, regeneration on a braking run, the accumulator-side power cap, energy
//! conservation over a stint added up from the lap's speeds (not from the stint's own
//! bookkeeping), and what a pack that runs out, sags, is absent or is written wrong does.
//!
//! Every car is a shipped one whose `[accumulator]` and electric keys the test sets; the
//! tracks are short generated ones (the 214 m oval, a straight into a hairpin), so the
//! whole file runs in well under a second.

use crate::common::{lapsim, my20, rel, repo, shipped, temp_dir};
use lapsim::car::{AccumulatorSpec, CarSpec, Driven, PowerLimitAt};
use lapsim::events::{Competition, Courses};
use lapsim::input::events_toml::{load_field, load_rules};
use lapsim::input::load_car;
use lapsim::lap::Lap;
use lapsim::prepared::Prepared;
use lapsim::solver::{SolverOptions, Start, Workspace};
use lapsim::stint::{EnergyBalance, PackRow, Stint};
use lapsim::track::generate::{Piece, TrackSpec, Turn};
use lapsim::track::Track;
use lapsim::vehicle::accumulator::{Pack, PackLimit};
use lapsim::RunOptions;

/// An `[accumulator]` of `series`s`parallel`p cells of `ah` A·h and `r_cell` Ω with the
/// open-circuit table `ocv` (per cell), every optional key absent.
fn spec(series: f64, parallel: f64, ah: f64, r_cell: f64, ocv: &[[f64; 2]]) -> AccumulatorSpec {
    AccumulatorSpec {
        cells_series: series,
        cells_parallel: parallel,
        cell_capacity_ah: ah,
        cell_resistance_ohm: r_cell,
        ocv_v: ocv.to_vec(),
        min_cell_voltage_v: None,
        discharge_current_limit_a: None,
        charge_current_limit_a: None,
        max_cell_voltage_v: None,
        initial_soc: None,
        power_limit_at: None,
        heat_capacity_j_per_k: None,
        thermal_resistance_k_per_w: None,
        ambient_temperature_c: None,
        initial_temperature_c: None,
        derate_temperature_c: None,
        max_temperature_c: None,
    }
}

/// A cell table of the NMC shape (cars/ev_endurance.toml's, written out again here).
const NMC: [[f64; 2]; 12] = [
    [0.0, 3.00],
    [0.05, 3.30],
    [0.10, 3.45],
    [0.20, 3.55],
    [0.30, 3.62],
    [0.40, 3.68],
    [0.50, 3.74],
    [0.60, 3.82],
    [0.70, 3.90],
    [0.80, 3.98],
    [0.90, 4.07],
    [1.00, 4.18],
];

/// Piecewise-linear cell voltage of `table` at `soc`, held beyond the ends (the test's own).
fn cell_ocv(table: &[[f64; 2]], soc: f64) -> f64 {
    if soc <= table[0][0] {
        return table[0][1];
    }
    for w in table.windows(2) {
        let ([s0, v0], [s1, v1]) = (w[0], w[1]);
        if soc <= s1 {
            return v0 + (v1 - v0) * (soc - s0) / (s1 - s0);
        }
    }
    table[table.len() - 1][1]
}

/// Chemical energy of the pack `a` between `lo` and `hi` state of charge, J: capacity ×
/// ∫ E dsoc, by 20 000 midpoint slices (not the library's trapezoids over the knots).
fn chemical_j(a: &AccumulatorSpec, lo: f64, hi: f64) -> f64 {
    let n = 20_000;
    let h = (hi - lo) / n as f64;
    let integral: f64 = (0..n)
        .map(|k| cell_ocv(&a.ocv_v, lo + (k as f64 + 0.5) * h) * h)
        .sum();
    a.cell_capacity_ah * a.cells_parallel * 3600.0 * a.cells_series * integral
}

fn open_track(pieces: Vec<Piece>) -> Track {
    let spec = TrackSpec {
        name: "t".into(),
        closed: false,
        piece: pieces,
        points_m: None,
    };
    spec.validate().unwrap();
    spec.track(0.5).unwrap()
}

fn standing() -> RunOptions {
    RunOptions {
        solver: SolverOptions {
            tolerance_mps: 1e-4,
            start: Start::Standing,
        },
        ..RunOptions::default()
    }
}

/// `laps` laps of `lap` (an open track: one lap) driven as a stint, the first from a
/// standing start, each next one entered at the speed the one before left.
fn stint_on(car: &CarSpec, lap: &Track, laps: usize) -> lapsim::Result<Stint> {
    car.validate().unwrap();
    let course = Prepared::new(lap, standing());
    let mut ws = Workspace::new();
    lapsim::stint::drive(car, laps, |_, vehicle, entry| {
        course.lap_with(&mut ws, vehicle, entry, None)
    })
}

/// One lap of the shipped oval as an open run.
fn oval_lap() -> Track {
    shipped("oval").laps(1).unwrap()
}

/// The time each element of a run takes, s.
fn element_times(lap: &Lap) -> Vec<f64> {
    let mut before = 0.0;
    lap.elements
        .iter()
        .map(|r| {
            let dt = r.time_s - before;
            before = r.time_s;
            dt
        })
        .collect()
}

/// The car's resistance and mass numbers as MODEL.md §1 and §8 define them.
struct Resist {
    /// ½ ρ CdA, N/(m/s)².
    k_drag: f64,
    /// ½ ρ ClA, N/(m/s)².
    k_lift: f64,
    c_rr: f64,
    mass_kg: f64,
    weight_n: f64,
    /// J / r², kg: what the motor spins up besides the mass.
    rotating_kg: f64,
}

impl Resist {
    fn of(car: &CarSpec) -> Resist {
        let half_rho = 0.5 * car.aero.air_density_kgpm3;
        let r = car.tire.radius_m;
        Resist {
            k_drag: half_rho * car.aero.cda_m2,
            k_lift: half_rho * car.aero.cla_m2,
            c_rr: car.powertrain.rolling_resistance.unwrap_or(0.0),
            mass_kg: car.mass_kg,
            weight_n: car.mass_kg * car.gravity_mps2,
            rotating_kg: car.powertrain.rotating_inertia_kgm2.unwrap_or(0.0) / (r * r),
        }
    }

    /// Drag plus rolling resistance at `v`, N: k_D v² + C_rr (m g + k_L v²).
    fn force_n(&self, v: f64) -> f64 {
        self.k_drag * v * v + self.c_rr * (self.weight_n + self.k_lift * v * v)
    }

    /// Work the tyres do on an element of `d` m entered at `v_in` and left at `v_out`
    /// (the element's speed its average), J: the kinetic energy it gains, rotating parts'
    /// too while speeding up (MODEL.md §8: they slow only what the motor drives, braking
    /// uses m), plus drag and rolling over the element. Negative: the tyres brake.
    fn work_j(&self, v_in: f64, v_out: f64, d: f64) -> f64 {
        let m = if v_out > v_in {
            self.mass_kg + self.rotating_kg
        } else {
            self.mass_kg
        };
        0.5 * m * (v_out * v_out - v_in * v_in) + self.force_n(0.5 * (v_in + v_out)) * d
    }
}

/// Motor × inverter efficiency of an electric car.
fn eta_electric(car: &CarSpec) -> f64 {
    car.powertrain.motor_efficiency.unwrap_or(1.0)
        * car.powertrain.inverter_efficiency.unwrap_or(1.0)
}

/// A roomy pack that never limits: 150s4p of 4 A·h (8.7 kWh), 2.5 mΩ cells, no current
/// limits, a charging ceiling far above the table.
fn roomy() -> AccumulatorSpec {
    AccumulatorSpec {
        min_cell_voltage_v: Some(2.5),
        max_cell_voltage_v: Some(20.0),
        initial_soc: Some(0.9),
        ..spec(150.0, 4.0, 4.0, 0.0025, &NMC)
    }
}

/// Regeneration without the motor's torque and power limits: only `fraction` of the
/// driven axles' share of the brake force.
fn unlimited_regen(car: &mut CarSpec, fraction: f64) {
    car.powertrain.regen_fraction = Some(fraction);
    car.powertrain.regen_power_kw = Some(1.0e5);
    car.powertrain.regen_torque_nm = Some(1.0e5);
}

// ---------------------------------------------------------------------------------------
// 1. Closed forms.

/// An ideal pack (R = 0) with a linear cell table E(s) = a + b s, drawn at a constant
/// power P. The charge Q dS = −I dt with I = P / E(S), so Q (a + b S) dS = −P dt and
///     Q [a (1 − S) + b (1 − S²)/2] = P t         from S = 1 at t = 0,
/// whose root S(t) = (−a + √(a² + 2b (a + b/2 − P t / Q))) / b; it is empty at
/// t = E / P with E = Q (a + b/2) the pack's energy.
#[test]
fn an_ideal_pack_at_constant_power_follows_its_closed_form_and_lasts_its_energy_over_the_power() {
    // 100s2p of 3 A·h cells, 3.0 V empty to 4.0 V full: pack a = 300 V, b = 100 V,
    // Q = 6 A·h = 21 600 C, E = 21 600 × 350 = 7.56 MJ (2.1 kWh).
    let a = AccumulatorSpec {
        discharge_current_limit_a: Some(1000.0),
        ..spec(100.0, 2.0, 3.0, 0.0, &[[0.0, 3.0], [1.0, 4.0]])
    };
    let pack = Pack::new(&a);
    let (a_v, b_v, q_c) = (300.0, 100.0, 21_600.0);
    let energy_j = q_c * (a_v + 0.5 * b_v);
    assert!(rel(pack.energy_j(1.0, 0.0), energy_j) < 1e-12);
    let p_w = 20_000.0;
    let dt = 0.13;
    let closed =
        |t: f64| (-a_v + (a_v * a_v + 2.0 * b_v * (a_v + 0.5 * b_v - p_w * t / q_c)).sqrt()) / b_v;
    let (mut soc, mut t) = (1.0, 0.0);
    let mut worst: f64 = 0.0;
    loop {
        match pack.step(soc, p_w, dt) {
            Ok(s) => {
                t += dt;
                soc = s.soc;
                worst = worst.max((soc - closed(t)).abs());
                // No resistance: the terminals are at the open-circuit voltage, P = V I.
                assert!(rel(s.voltage_v * s.current_a, p_w) < 1e-12);
                assert_eq!(s.loss_j, 0.0);
            }
            Err(PackLimit::Empty) => break,
            Err(e) => panic!("{e:?} at t = {t} s, soc {soc}"),
        }
        assert!(t < 1000.0, "never empty");
    }
    // One midpoint step is second order: 2900 of them stay within a few 1e-9.
    assert!(worst < 1e-8, "SOC off its closed form by {worst}");
    // 378 s: it gives out within the step that would take it past empty.
    let t_empty = energy_j / p_w;
    assert!(
        t <= t_empty + 1e-9 && t_empty < t + dt,
        "empty after {t} s, E/P = {t_empty} s"
    );
}

/// The most an ideal pack (R = 0) without a current limit can give is unbounded: a number
/// (infinite), never NaN (0 × ∞ in E·I − R·I²).
#[test]
fn an_ideal_pack_without_a_current_limit_gives_any_power() {
    let pack = Pack::new(&spec(100.0, 2.0, 3.0, 0.0, &[[0.0, 3.0], [1.0, 4.0]]));
    let most = pack.max_discharge_w(0.5);
    assert!(!most.is_nan() && most > 1e9, "{most}");
    let back = pack.max_charge_w(0.5);
    assert!(!back.is_nan() && back > 1e9, "{back}");
}

/// A pack with resistance R at a constant current I: the terminals sag to V = E − I R,
/// give P = V I (of the chemical E I, I² R is heat), and the state of charge falls
/// linearly, S(t) = S₀ − I t / Q. The power that holds I at each step is (E(S_mid) − I R) I
/// with the step's middle state of charge S_mid = S − I dt / 2Q (the test's own E).
#[test]
fn a_resistive_pack_at_constant_current_sags_by_i_r_and_empties_linearly() {
    // 100s2p, 0.02 Ω cells: R = 1 Ω; Q = 21 600 C; E(s) = 300 + 100 s V.
    let table = [[0.0, 3.0], [1.0, 4.0]];
    let pack = Pack::new(&spec(100.0, 2.0, 3.0, 0.02, &table));
    let (r_ohm, q_c, i_a, dt) = (1.0, 21_600.0, 50.0, 0.5);
    let e = |s: f64| 100.0 * cell_ocv(&table, s);
    let mut soc = 1.0;
    for k in 1..=400 {
        let mid = soc - 0.5 * i_a * dt / q_c;
        let p_w = (e(mid) - i_a * r_ohm) * i_a;
        let s = pack.step(soc, p_w, dt).unwrap();
        assert!(rel(s.current_a, i_a) < 1e-6, "step {k}: {} A", s.current_a);
        assert!(
            (s.voltage_v - (e(mid) - i_a * r_ohm)).abs() < 1e-3,
            "step {k}"
        );
        assert!(rel(s.voltage_v * s.current_a, p_w) < 1e-9);
        assert!(rel(s.loss_j, i_a * i_a * r_ohm * dt) < 1e-5);
        soc = s.soc;
        let linear = 1.0 - i_a * k as f64 * dt / q_c;
        assert!(
            (soc - linear).abs() < 1e-7,
            "step {k}: {soc} against {linear}"
        );
    }
    // The first step: 400 V less 50 A × 1 Ω, less the step's own fall of E.
    let first = pack.step(1.0, (e(1.0) - 50.0) * 50.0, 1e-6).unwrap();
    assert!(
        (first.voltage_v - 350.0).abs() < 1e-4,
        "{}",
        first.voltage_v
    );
    // With no current limit and a floor below E/2, the most power is at I = E/2R: E²/4R.
    let free = Pack::new(&AccumulatorSpec {
        min_cell_voltage_v: Some(1.0),
        ..spec(100.0, 2.0, 3.0, 0.02, &table)
    });
    for s in [0.2, 0.5, 0.9] {
        let most = e(s) * e(s) / (4.0 * r_ohm);
        assert!(rel(free.max_discharge_w(s), most) < 1e-12, "soc {s}");
        assert!(matches!(
            free.step(s, 1.01 * most, 1e-3),
            Err(PackLimit::Overdrawn(_))
        ));
        // Below the peak the terminals sit at the larger root of V² − E V + P R = 0:
        // V = E (1 + √(1 − P / P_max)) / 2, three quarters of E at P = 3/4 P_max.
        let three_quarters = free.step(s, 0.75 * most, 1e-9).unwrap();
        assert!(rel(three_quarters.voltage_v, 0.75 * e(s)) < 1e-9, "soc {s}");
    }
}

/// A straight from a standing start into a hairpin: the car brakes once.
fn braking_run() -> Track {
    open_track(vec![
        Piece::Straight { length_m: 120.0 },
        Piece::Arc {
            radius_m: 8.0,
            angle_deg: 180.0,
            turn: Turn::Left,
        },
        Piece::Straight { length_m: 10.0 },
    ])
}

/// The energy regeneration returns over `stint`'s braking zones, J, by the stint, and as
/// `share` × η_drivetrain η_motor η_inverter × (kinetic energy lost − drag and rolling work)
/// over each zone (the maximal runs of elements where the tyres brake), from the speeds.
fn regen_measured_and_expected(
    car: &CarSpec,
    track: &Track,
    stint: &Stint,
    share: f64,
) -> (f64, f64, f64) {
    let res = Resist::of(car);
    let eta = car.powertrain.efficiency * eta_electric(car);
    let dts = element_times(&stint.lap);
    let rows = &stint.lap.elements;
    let measured: f64 = stint
        .pack
        .iter()
        .zip(&dts)
        .map(|(p, dt)| 1000.0 * p.regen_kw * dt)
        .sum();
    let braking: Vec<bool> = rows
        .iter()
        .map(|r| res.work_j(r.v_in_mps, r.v_out_mps, track.elements[r.element].length_m) < 0.0)
        .collect();
    let (mut expected, mut ke_lost_total) = (0.0, 0.0);
    let mut i = 0;
    while i < rows.len() {
        if !braking[i] {
            i += 1;
            continue;
        }
        let first = i;
        while i < rows.len() && braking[i] {
            i += 1;
        }
        let (v0, v1) = (rows[first].v_in_mps, rows[i - 1].v_out_mps);
        let ke_lost = 0.5 * res.mass_kg * (v0 * v0 - v1 * v1);
        let resist: f64 = rows[first..i]
            .iter()
            .map(|r| res.force_n(r.v_ave_mps) * track.elements[r.element].length_m)
            .sum();
        expected += share * eta * (ke_lost - resist);
        ke_lost_total += ke_lost;
    }
    (measured, expected, ke_lost_total)
}

/// Regeneration on a straight braking run: with `regen_fraction = 1`, all wheels driven
/// and no torque, power or charge limit, the pack gets back the kinetic energy lost over
/// the braking zone less what drag and rolling took there, times η_d η_m η_i; rear-driven
/// with a fixed front bias β, the rear's share (1 − β) of it.
#[test]
fn regeneration_returns_the_braking_zones_kinetic_energy_less_resistance_times_the_efficiencies() {
    let track = braking_run();
    let mut car = load_car(&repo("cars/ev_rwd.toml")).unwrap();
    car.powertrain.rotating_inertia_kgm2 = Some(0.0);
    car.powertrain.motor_efficiency = Some(0.95);
    car.powertrain.inverter_efficiency = Some(0.97);
    unlimited_regen(&mut car, 1.0);
    car.accumulator = Some(roomy());
    let bias = car.brakes.as_ref().unwrap().bias_front.unwrap();
    assert_eq!(bias, 0.65);
    for (driven, share) in [(Driven::All, 1.0), (Driven::Rear, 1.0 - bias)] {
        car.powertrain.driven = Some(driven);
        let stint = stint_on(&car, &track, 1).unwrap();
        let (measured, expected, ke_lost) =
            regen_measured_and_expected(&car, &track, &stint, share);
        // The hairpin is taken near 10 m/s from about 30 m/s: most of the energy is there.
        assert!(ke_lost > 80_000.0, "{driven:?}: {ke_lost} J lost braking");
        assert!(
            rel(measured, expected) < 1e-6,
            "{driven:?}: {measured} J regenerated, {expected} J expected"
        );
        // Nothing else came in: regeneration is all that charged the pack.
        for p in &stint.pack {
            assert!(p.regen_kw >= 0.0 && (p.battery_power_kw >= 0.0 || p.regen_kw > 0.0));
        }
    }
}

/// Blended regeneration takes from the friction brakes, not from the lap: with a pack that
/// never limits, the lap's speeds are the same to the bit with and without it, and the
/// pack's net energy falls by exactly what it took back.
#[test]
fn blended_regeneration_leaves_the_lap_as_it_was_and_only_returns_energy() {
    let track = braking_run();
    let mut car = load_car(&repo("cars/ev_rwd.toml")).unwrap();
    car.accumulator = Some(roomy());
    let without = stint_on(&car, &track, 1).unwrap();
    unlimited_regen(&mut car, 1.0);
    let with = stint_on(&car, &track, 1).unwrap();
    assert_eq!(without.energy.regen_kwh, 0.0);
    assert!(with.energy.regen_kwh > 0.0);
    for (a, b) in without.lap.elements.iter().zip(&with.lap.elements) {
        assert_eq!(
            (a.v_in_mps, a.v_out_mps),
            (b.v_in_mps, b.v_out_mps),
            "{}",
            a.element
        );
    }
    let fell = without.energy.battery_kwh - with.energy.battery_kwh;
    assert!(
        rel(fell, with.energy.regen_kwh) < 1e-9,
        "{fell} kWh against {:?}",
        with.energy
    );
    // What the motor drew is the same; the pack's own heat is not more.
    assert!(rel(with.energy.motor_kwh, without.energy.motor_kwh) < 1e-12);
}

/// The shipped endurance car regenerates within its limits: at most its 40 kW at the
/// shaft (so 40 kW × η_m η_i at the terminals) and its 18 A charge current, at which it is
/// held in hard braking (18 A is about 10 kW: the tighter of the two); its terminals
/// never above 4.2 V a cell while charging, never below 2.8 V a cell under load.
#[test]
fn the_shipped_car_regenerates_within_its_motor_and_charge_limits() {
    let mut car = load_car(&repo("cars/ev_endurance.toml")).unwrap();
    car.accumulator.as_mut().unwrap().initial_soc = Some(0.9);
    let a = car.accumulator.clone().unwrap();
    let shaft_kw = car.powertrain.regen_power_kw.unwrap();
    let charge_a = a.charge_current_limit_a.unwrap();
    let stint = stint_on(&car, &oval_lap(), 2).unwrap();
    let eta_e = eta_electric(&car);
    let mut most_in_a: f64 = 0.0;
    for p in &stint.pack {
        assert!(p.regen_kw <= shaft_kw * eta_e * (1.0 + 1e-9), "{p:?}");
        assert!(p.pack_current_a >= -charge_a * (1.0 + 1e-9), "{p:?}");
        if p.pack_current_a < 0.0 {
            assert!(p.pack_voltage_v <= a.max_cell_voltage_v.unwrap() * a.cells_series + 1e-6);
        } else {
            assert!(p.pack_voltage_v >= a.min_cell_voltage_v.unwrap() * a.cells_series - 1e-6);
        }
        most_in_a = most_in_a.max(-p.pack_current_a);
    }
    // The limit's power is taken at the element's start and its current at its middle,
    // where the charge (and E) is a little higher: a little under 18 A.
    assert!(
        rel(most_in_a, charge_a) < 1e-5,
        "most charge current {most_in_a} A"
    );
}

/// The accumulator-side cap (FSAE EV 2.2): `max_power_kw` measured at the accumulator
/// gives the wheels P η_i η_m η_d; measured at the motor, P η_d. On a drag-free straight
/// from rest the car is torque-limited to v_c = P_w / F then at constant wheel power,
///     v(x)³ = v_c³ + 3 P_w (x − x_c) / m,   x_c = v_c² / 2a,
/// and the pack's terminals give P (at the accumulator) or P / (η_m η_i) (at the motor).
#[test]
fn the_accumulator_side_cap_gives_the_wheels_its_power_times_every_efficiency() {
    let track = open_track(vec![Piece::Straight { length_m: 200.0 }]);
    let mut car = my20();
    car.aero.cda_m2 = 0.0;
    car.aero.cla_m2 = 0.0;
    car.powertrain.max_rpm = 20_000.0;
    car.powertrain.torque_curve_nm = vec![[0.0, 200.0], [20_000.0, 200.0]];
    car.powertrain.efficiency = 0.95;
    car.powertrain.motor_efficiency = Some(0.95);
    car.powertrain.inverter_efficiency = Some(0.97);
    let (eta_d, eta_e) = (0.95, 0.95 * 0.97);
    // 150s10p, 1 mΩ cells (15 mΩ): hundreds of kW at any charge, far above the cap.
    let pack = AccumulatorSpec {
        min_cell_voltage_v: Some(2.5),
        ..spec(150.0, 10.0, 4.0, 0.001, &NMC)
    };
    for (at, wheel_w, terminal_w) in [
        (PowerLimitAt::Accumulator, 80e3 * eta_e * eta_d, 80e3),
        (PowerLimitAt::Motor, 80e3 * eta_d, 80e3 / eta_e),
    ] {
        car.accumulator = Some(AccumulatorSpec {
            power_limit_at: Some(at),
            ..pack.clone()
        });
        let stint = stint_on(&car, &track, 1).unwrap();
        let m = car.mass_kg;
        let force_n = 200.0 * car.powertrain.gear_ratio.unwrap() * eta_d / car.tire.radius_m;
        let a = force_n / m;
        let v_c = wheel_w / force_n;
        let x_c = v_c * v_c / (2.0 * a);
        let mut powered = 0;
        for (r, p) in stint.lap.elements.iter().zip(&stint.pack) {
            let x = r.distance_m;
            let exact = if x <= x_c {
                (2.0 * a * x).sqrt()
            } else {
                (v_c.powi(3) + 3.0 * wheel_w * (x - x_c) / m).cbrt()
            };
            let allowed = if (x - x_c).abs() < 1.0 { 2e-3 } else { 1e-4 };
            assert!(
                rel(r.v_out_mps, exact) < allowed,
                "{at:?} x = {x}: {} vs {exact}",
                r.v_out_mps
            );
            if x > x_c + 2.0 {
                powered += 1;
                assert!(
                    rel(1000.0 * p.battery_power_kw, terminal_w) < 1e-4,
                    "{at:?} x = {x}: {} kW at the terminals",
                    p.battery_power_kw
                );
            }
        }
        assert!(
            powered > 300,
            "{at:?}: {powered} elements at the power limit"
        );
    }
}

// ---------------------------------------------------------------------------------------
// 2. Energy conservation.

/// An endurance driven with a pack: its rows, the pack along them, the totals.
struct Run<'a> {
    lap: &'a Lap,
    pack: &'a [PackRow],
    energy: EnergyBalance,
    soc_start: f64,
    soc_end: f64,
    /// The laps' own energies, added, kWh.
    laps_kwh: f64,
}

impl<'a> Run<'a> {
    fn of_stint(stint: &'a Stint) -> Run<'a> {
        Run {
            lap: &stint.lap,
            pack: &stint.pack,
            energy: stint.energy,
            soc_start: stint.soc_start,
            soc_end: stint.laps.last().unwrap().soc_end,
            laps_kwh: stint.laps.iter().map(|l| l.energy_kwh).sum(),
        }
    }
}

/// Over laps of `circuit` driven as `run`, the pack's net terminal energy is what the
/// tyres' work needed through the drivetrain and the electric drive, less what
/// regeneration gave back:
///     E_batt = Σ_drive W / (η_d η_e) − Σ_brake f s |W| η_d η_e,
/// W an element's work from its speeds (kinetic energy, rotating parts while speeding up,
/// drag and rolling), f the regen fraction and s the driven axles' share of the brake
/// force; the rest of |W| went to the friction brakes. (The speed is continuous from
/// element to element, lap joins included, so no kinetic energy appears between them.)
/// And the pack's chemical energy, capacity × ∫ E dsoc over the SOC it fell, is its
/// terminal energy plus the I² R heat of its rows.
fn check_balance(label: &str, car: &CarSpec, circuit: &Track, run: Run, share: f64, fraction: f64) {
    let res = Resist::of(car);
    let (eta_d, eta_e) = (car.powertrain.efficiency, eta_electric(car));
    let n = circuit.elements.len();
    let rows = &run.lap.elements;
    assert_eq!(rows.len(), run.pack.len(), "{label}");
    assert_eq!(rows.len() % n, 0, "{label}: whole laps");
    assert!(
        run.pack.iter().all(|p| (0.0..=1.0).contains(&p.soc)),
        "{label}: SOC out of [0, 1]"
    );
    for w in rows.windows(2) {
        assert_eq!(
            w[1].v_in_mps, w[0].v_out_mps,
            "{label}: a jump at element {}",
            w[1].element
        );
    }
    let (mut drive_j, mut motor_j, mut regen_j, mut friction_j) = (0.0, 0.0, 0.0, 0.0);
    for (k, r) in rows.iter().enumerate() {
        let w = res.work_j(r.v_in_mps, r.v_out_mps, circuit.elements[k % n].length_m);
        if w > 0.0 {
            motor_j += w / eta_d;
            drive_j += w / (eta_d * eta_e);
        } else {
            regen_j += fraction * share * -w * eta_d * eta_e;
            friction_j += (1.0 - fraction * share) * -w;
        }
    }
    let e = &run.energy;
    let kwh = 3.6e6;
    assert!(friction_j > 0.0 && regen_j > 0.0, "{label}");
    assert!(
        rel(e.battery_kwh * kwh, drive_j - regen_j) < 1e-3,
        "{label}: {} kWh out of the pack, {} kWh from the speeds",
        e.battery_kwh,
        (drive_j - regen_j) / kwh
    );
    assert!(rel(e.regen_kwh * kwh, regen_j) < 1e-3, "{label}: regen");
    assert!(rel(e.motor_kwh * kwh, motor_j) < 1e-3, "{label}: motor");

    // The pack's side, from its rows alone: V I dt at the terminals, I² R dt in the cells.
    let a = car.accumulator.as_ref().unwrap();
    let r_ohm = a.cell_resistance_ohm * a.cells_series / a.cells_parallel;
    let (mut terminal_j, mut heat_j) = (0.0, 0.0);
    for (p, dt) in run.pack.iter().zip(element_times(run.lap)) {
        terminal_j += p.pack_voltage_v * p.pack_current_a * dt;
        heat_j += p.pack_current_a * p.pack_current_a * r_ohm * dt;
    }
    assert_eq!(run.pack.last().unwrap().soc, run.soc_end);
    let chemical = chemical_j(a, run.soc_end, run.soc_start);
    assert!(
        rel(terminal_j, e.battery_kwh * kwh) < 1e-6,
        "{label}: Σ V I dt {terminal_j} J"
    );
    assert!(rel(heat_j, e.pack_loss_kwh * kwh) < 1e-6, "{label}: heat");
    assert!(
        rel(terminal_j + heat_j, chemical) < 1e-3,
        "{label}: terminals {terminal_j} J + heat {heat_j} J against {chemical} J of charge"
    );
    assert!(
        rel(e.chemical_kwh * kwh, chemical) < 1e-3,
        "{label}: chemical"
    );
    // The laps' energies add up to the run's.
    assert!(rel(run.laps_kwh, e.battery_kwh) < 1e-9, "{label}");
}

/// [`check_balance`] over a stint of four oval laps.
fn energy_is_conserved(label: &str, car: &CarSpec, share: f64, fraction: f64) {
    let circuit = oval_lap();
    let stint = stint_on(car, &circuit, 4).unwrap();
    check_balance(label, car, &circuit, Run::of_stint(&stint), share, fraction);
}

#[test]
fn energy_is_conserved_over_a_stint_of_the_single_mass() {
    let mut car = my20();
    car.powertrain.motor_efficiency = Some(0.95);
    car.powertrain.inverter_efficiency = Some(0.97);
    unlimited_regen(&mut car, 0.7);
    car.accumulator = Some(roomy());
    assert_eq!(lapsim::vehicle::Vehicle::name_for(&car), "single_mass");
    energy_is_conserved("single mass", &car, 1.0, 0.7);
}

#[test]
fn energy_is_conserved_over_a_stint_of_the_axle_model() {
    // The shipped endurance car (rear drive, 65 % front bias, rotating parts, rolling
    // resistance, its own cells) with regeneration's limits lifted so that its share is
    // the rear's 35 %.
    let mut car = load_car(&repo("cars/ev_endurance.toml")).unwrap();
    unlimited_regen(&mut car, 1.0);
    let a = car.accumulator.as_mut().unwrap();
    a.charge_current_limit_a = None;
    a.max_cell_voltage_v = Some(20.0);
    a.initial_soc = Some(0.95);
    // The pack's own power limit lifted above the rules' 80 kW (no current limit, a
    // 2.5 V floor: 85 kW at 0.9), so that no lap stops at it (see
    // a_lap_whose_charge_dips_below_its_end_by_regeneration_still_settles).
    a.discharge_current_limit_a = None;
    a.min_cell_voltage_v = Some(2.5);
    assert_eq!(lapsim::vehicle::Vehicle::name_for(&car), "axle");
    assert!(car.powertrain.rotating_inertia_kgm2.unwrap() > 0.0);
    energy_is_conserved("axle model", &car, 0.35, 1.0);
}

/// The same balance through `lapsim events` (Competition::run): its endurance, driven
/// lap by lap with each lap's next corner in view, and the pack it reports.
#[test]
fn energy_is_conserved_over_the_events_endurance() {
    let mut car = load_car(&repo("cars/ev_endurance.toml")).unwrap();
    car.powertrain.regen_fraction = Some(0.8);
    car.powertrain.regen_power_kw = Some(1.0e5);
    car.powertrain.regen_torque_nm = Some(1.0e5);
    let a = car.accumulator.as_mut().unwrap();
    a.charge_current_limit_a = None;
    a.max_cell_voltage_v = Some(20.0);
    a.initial_soc = Some(0.9);
    a.discharge_current_limit_a = None;
    a.min_cell_voltage_v = Some(2.5);
    car.validate().unwrap();
    let (rules, field, courses) = small_competition();
    let comp = Competition::new(&courses, &rules, &field, 1e-3).unwrap();
    let (o, laps) = comp.run(&mut Workspace::new(), &car).unwrap();
    let pack = laps.endurance_pack.as_ref().unwrap();
    let soc_end = pack.laps.last().unwrap().soc_end;
    let detail = o.endurance.accumulator.as_ref().unwrap();
    assert_eq!((detail.soc_start, detail.soc_end), (0.9, soc_end));
    assert_eq!(o.endurance.energy_kwh, pack.energy.battery_kwh);
    let run = Run {
        lap: &laps.endurance,
        pack: &pack.rows,
        energy: pack.energy,
        soc_start: pack.soc_start,
        soc_end,
        laps_kwh: o.endurance.laps.iter().map(|l| l.energy_kwh).sum(),
    };
    check_balance("events", &car, &courses.endurance_lap, run, 0.35, 0.8);
}

/// With regeneration the charge inside a lap dips below its end value (it falls before a
/// braking zone and regeneration lifts it again), so a lap at the pack's limit at its end
/// asks more than the pack gives at the dip. The stint must still find a limit the whole
/// lap can be driven at.
#[test]
fn a_lap_whose_charge_dips_below_its_end_by_regeneration_still_settles() {
    let mut car = load_car(&repo("cars/ev_endurance.toml")).unwrap();
    let a = car.accumulator.as_mut().unwrap();
    a.charge_current_limit_a = None;
    a.max_cell_voltage_v = Some(20.0);
    a.initial_soc = Some(0.95);
    let stint = stint_on(&car, &oval_lap(), 1).unwrap();
    let lowest = stint.pack.iter().map(|p| p.soc).fold(1.0, f64::min);
    assert!(
        lowest < stint.laps[0].soc_end,
        "the charge dips below the end"
    );
    // Every element within what the pack gives at the charge it starts from.
    let pack = Pack::new(car.accumulator.as_ref().unwrap());
    let mut soc = stint.soc_start;
    for p in &stint.pack {
        assert!(1000.0 * p.battery_power_kw <= pack.max_discharge_w(soc) * (1.0 + 1e-9));
        soc = p.soc;
    }
}

// ---------------------------------------------------------------------------------------
// 3. Behaviour.

/// `lapsim events` on the shipped endurance car with a nearly empty pack, on the oval.
fn events_with_soc(soc: &str, laps: &str, out: &str) -> std::process::Output {
    lapsim(&[
        "events",
        "--car",
        "cars/ev_endurance.toml",
        "--set",
        &format!("accumulator.initial_soc={soc}"),
        "--endurance",
        "tracks/oval.toml",
        "--autocross",
        "tracks/autocross.toml",
        "--endurance-laps",
        laps,
        "--no-plots",
        "--format",
        "json",
        "--out",
        temp_dir(out).to_str().unwrap(),
    ])
}

/// A pack that runs out is an error naming the lap and the distance, exit code 2; one lap
/// fewer on the same pack finishes, with less charge left than its last lap used (so the
/// next lap, at no more power, cannot be driven). Driven at full power through the
/// library: `lapsim events` itself would plan a strategy that finishes.
#[test]
fn a_pack_that_runs_out_is_an_error_naming_the_lap_and_the_distance() {
    let mut car = load_car(&repo("cars/ev_endurance.toml")).unwrap();
    car.accumulator.as_mut().unwrap().initial_soc = Some(0.03);
    let rules = load_rules(&repo("rules/fsae-2021.toml")).unwrap();
    let field = load_field(&repo("fields/fsae-michigan-2019.toml")).unwrap();
    let run = |laps: usize| {
        let courses = Courses::new(
            &rules,
            shipped("autocross"),
            shipped("oval"),
            Some(laps),
            0.5,
        )
        .unwrap();
        let comp = Competition::new(&courses, &rules, &field, 1e-3).unwrap();
        comp.run(&mut Workspace::new(), &car).map(|(o, _)| o)
    };
    let err = run(6).unwrap_err();
    assert_eq!(err.exit_code(), 2, "{err}");
    let line = err.to_string();
    assert!(
        line.contains("endurance") && line.contains("empty"),
        "{line}"
    );
    // "... empty in lap L at D m (K km driven)"
    let after = |word: &str| -> f64 {
        let rest = &line[line
            .find(word)
            .unwrap_or_else(|| panic!("{word} in {line}"))
            + word.len()..];
        rest.split_whitespace().next().unwrap().parse().unwrap()
    };
    let (lap, at_m, km) = (after("in lap "), after(" at "), after("m ("));
    let lap_m = shipped("oval").length_m();
    assert!(lap >= 2.0 && lap.fract() == 0.0, "{line}");
    assert!(at_m > 0.0 && at_m < lap_m, "{line}");
    assert!(
        ((lap - 1.0) * lap_m + at_m - 1000.0 * km).abs() < 6.0,
        "{line}"
    );
    let o = run(lap as usize - 1).unwrap();
    let soc: Vec<f64> = std::iter::once(0.03)
        .chain(o.endurance.laps.iter().map(|l| l.soc_end.unwrap()))
        .collect();
    let n = soc.len() - 1;
    assert!(soc[n] > 0.0 && soc[n] < soc[n - 1] - soc[n], "{soc:?}");
    // The command line drives it to the finish with a strategy instead, and says so.
    let o = events_with_soc("0.03", "6", "acc_empty");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let plan = &json["energy_plan_accumulator"];
    assert_eq!(plan["full_power_fits"], false, "{plan}");
    assert!(
        json["endurance"]["accumulator"]["soc_end"]
            .as_f64()
            .unwrap()
            >= 0.0
    );
}

/// A pack whose current limit holds the power: its terminals give at most
/// (E − I R) I at the limit I, which falls with E as it empties. Every lap is driven at
/// no more than the pack gives at its own end and no less than it gives at the next
/// lap's end; so the limit never rises and the flying laps never get faster.
#[test]
fn the_power_limit_falls_lap_by_lap_as_the_pack_sags() {
    let mut car = load_car(&repo("cars/ev_endurance.toml")).unwrap();
    let a = car.accumulator.as_mut().unwrap();
    a.discharge_current_limit_a = Some(90.0);
    a.initial_soc = Some(0.5);
    let a = a.clone();
    let eta_e = eta_electric(&car);
    let r_ohm = a.cell_resistance_ohm * a.cells_series / a.cells_parallel;
    let limit_kw = |soc: f64| {
        let e = a.cells_series * cell_ocv(&a.ocv_v, soc);
        (e - 90.0 * r_ohm) * 90.0 * eta_e / 1000.0
    };
    // Well below the rules' 80 kW: the current limit binds.
    assert!(limit_kw(0.5) < 0.8 * 80.0 * eta_e);
    let stint = stint_on(&car, &oval_lap(), 8).unwrap();
    let laps = &stint.laps;
    for (k, l) in laps.iter().enumerate() {
        let own = limit_kw(l.soc_end);
        assert!(
            l.motor_power_limit_kw <= own * (1.0 + 1e-9),
            "lap {}: {l:?}, {own} kW",
            l.lap
        );
        if let Some(next) = laps.get(k + 1) {
            let floor = limit_kw(next.soc_end);
            assert!(
                l.motor_power_limit_kw >= floor * (1.0 - 1e-9),
                "lap {}: {l:?}",
                l.lap
            );
            assert!(
                next.motor_power_limit_kw <= l.motor_power_limit_kw,
                "lap {}",
                next.lap
            );
            assert!(next.soc_end < l.soc_end);
            if k >= 1 {
                assert!(
                    next.time_s >= l.time_s,
                    "lap {} faster than lap {}",
                    next.lap,
                    l.lap
                );
            }
        }
    }
    // It sagged enough over the laps to matter.
    let (first, last) = (&laps[0], &laps[laps.len() - 1]);
    assert!(last.motor_power_limit_kw < 0.99 * first.motor_power_limit_kw);
    assert!(last.time_s > laps[1].time_s);
}

/// The courses of a small competition: the oval as the endurance circuit (four laps),
/// the shipped generated autocross.
fn small_competition() -> (
    lapsim::events::rules::Rules,
    lapsim::events::rules::Field,
    Courses,
) {
    let rules = load_rules(&repo("rules/fsae-2021.toml")).unwrap();
    let field = load_field(&repo("fields/fsae-michigan-2019.toml")).unwrap();
    let courses =
        Courses::new(&rules, shipped("autocross"), shipped("oval"), Some(4), 0.5).unwrap();
    (rules, field, courses)
}

/// A car without `[accumulator]` is scored as before the section existed (its endurance
/// the whole run solved as one track, its energy at the motor); the same car with a pack
/// that never limits it and no efficiency keys drives the same events to the same times
/// and energies.
#[test]
fn a_car_without_an_accumulator_scores_as_before_and_a_pack_that_never_limits_changes_nothing() {
    let (rules, field, courses) = small_competition();
    let comp = Competition::new(&courses, &rules, &field, 1e-3).unwrap();
    let mut ws = Workspace::new();
    let plain = load_car(&repo("cars/ev_rwd.toml")).unwrap();
    assert!(plain.accumulator.is_none());
    let (o, laps) = comp.run(&mut ws, &plain).unwrap();
    assert!(laps.endurance_pack.is_none() && o.endurance.accumulator.is_none());
    let whole = Prepared::new(
        &courses.endurance,
        RunOptions {
            solver: SolverOptions {
                tolerance_mps: 1e-3,
                start: Start::Standing,
            },
            ..RunOptions::default()
        },
    )
    .lap(&mut ws, &plain)
    .unwrap();
    assert_eq!(o.endurance.time_s, whole.summary.lap_time_s);
    assert_eq!(o.endurance.energy_kwh, whole.summary.energy_kwh);

    let (p, _) = comp.run(&mut ws, &never_limiting(&plain)).unwrap();
    // The runs of one lap are the same solves: the same bits.
    for (a, b) in o.events.iter().zip(&p.events).take(3) {
        assert_eq!(a.event, b.event);
        assert_eq!(a.time_s, b.time_s, "{:?}", a.event);
        assert_eq!(a.energy_kwh, b.energy_kwh, "{:?}", a.event);
        assert_eq!(a.points, b.points, "{:?}", a.event);
    }
    // Endurance is driven lap by lap with a pack (each lap with the next one's first
    // corner), as one run without: the same to far below the solver's 1e-3 m/s.
    let (a, b) = (&o.endurance, &p.endurance);
    assert!(
        rel(b.time_s, a.time_s) < 1e-6,
        "{} s against {} s",
        b.time_s,
        a.time_s
    );
    assert!(
        rel(b.energy_kwh, a.energy_kwh) < 1e-6,
        "{} kWh against {} kWh",
        b.energy_kwh,
        a.energy_kwh
    );
    for (x, y) in a.laps.iter().zip(&b.laps) {
        assert!((x.time_s - y.time_s).abs() < 1e-5, "lap {}", x.lap);
    }
}

/// `car` with the roomy pack, full at the start, and no efficiency or regeneration keys:
/// a pack that never limits it.
fn never_limiting(car: &CarSpec) -> CarSpec {
    assert!(
        car.powertrain.motor_efficiency.is_none() && car.powertrain.inverter_efficiency.is_none()
    );
    assert!(car.powertrain.regen_fraction.is_none());
    let mut with_pack = car.clone();
    with_pack.accumulator = Some(AccumulatorSpec {
        initial_soc: None,
        ..roomy()
    });
    with_pack
}

/// A bad `[accumulator]` key is refused with the file, the key and what was expected,
/// exit code 2, nothing on stdout.
#[test]
fn bad_accumulator_keys_are_refused_naming_the_key() {
    let dir = temp_dir("acc_bad_keys");
    let base = std::fs::read_to_string(repo("cars/ev_rwd.toml")).unwrap();
    let good = "cells_series = 144\ncells_parallel = 3\ncell_capacity_ah = 4.0\ncell_resistance_ohm = 0.02\nocv_v = [[0.0, 3.0], [0.5, 3.7], [1.0, 4.18]]\nmin_cell_voltage_v = 2.8\n";
    let cases: [(&str, &str, &str, &[&str]); 7] = [
        ("ok", "", "", &[]),
        (
            "cells",
            "cells_series = 144",
            "cells_series = 143.5",
            &["accumulator.cells_series", "whole number"],
        ),
        (
            "one_point",
            "ocv_v = [[0.0, 3.0], [0.5, 3.7], [1.0, 4.18]]",
            "ocv_v = [[0.5, 3.7]]",
            &["accumulator.ocv_v", "two"],
        ),
        (
            "falling",
            "ocv_v = [[0.0, 3.0], [0.5, 3.7], [1.0, 4.18]]",
            "ocv_v = [[0.0, 3.0], [0.5, 3.9], [1.0, 3.8]]",
            &["accumulator.ocv_v", "fall"],
        ),
        (
            "floor",
            "min_cell_voltage_v = 2.8",
            "min_cell_voltage_v = 4.3",
            &["accumulator.min_cell_voltage_v", "4.18"],
        ),
        (
            "parallel",
            "cells_parallel = 3",
            "cells_parallel = 0",
            &["accumulator.cells_parallel", "> 0"],
        ),
        (
            "unknown",
            "cells_series = 144",
            "cells_series = 144\ncapacity_kwh = 6.2",
            &["unknown field `capacity_kwh`"],
        ),
    ];
    for (name, from, to, needles) in cases {
        let path = dir.join(format!("{name}.toml"));
        let section = good.replacen(from, to, 1);
        assert!(from.is_empty() || section != good, "{name}");
        std::fs::write(&path, format!("{base}\n[accumulator]\n{section}")).unwrap();
        let o = lapsim(&[
            "run",
            "--car",
            path.to_str().unwrap(),
            "--track",
            "tracks/oval.toml",
            "--no-plots",
            "--out",
            dir.join(format!("out_{name}")).to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        if needles.is_empty() {
            assert!(o.status.success(), "{name}: {err}");
            continue;
        }
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(o.stdout.is_empty(), "{name}");
        let line = err.lines().last().unwrap_or("");
        assert!(line.contains(&format!("{name}.toml")), "{name}: {line}");
        for n in needles {
            assert!(line.contains(n), "{name}: `{n}` in {line}");
        }
    }
}
