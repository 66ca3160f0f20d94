//! The accumulator (issue 18; the thesis' car has no battery model, §4.1 future work): a
//! pack of cells in series and parallel, each an open-circuit voltage E(soc) behind a
//! resistance R, so the terminals give V = E − I·R at a current I and a power P = E·I − R·I².
//!
//! Pure. The pack's limits on the power it can give (the discharge current limit, the
//! lowest cell voltage, and the most any resistance allows, E²/4R) and take back (the
//! charge current limit and the highest cell voltage), and one step of its state of charge
//! under a terminal power. State of charge is charge left over capacity, 0 (empty) to 1.

use crate::car::AccumulatorSpec;

/// Seconds in an hour: A·h to coulombs.
const S_PER_H: f64 = 3600.0;

/// A traction battery, in pack terms (the cells' values scaled by series and parallel).
#[derive(Debug, Clone, PartialEq)]
pub struct Pack {
    /// `(soc, pack open-circuit voltage V)` points, soc strictly increasing.
    ocv: Vec<(f64, f64)>,
    /// Pack resistance, Ω: R_cell · series / parallel.
    r_ohm: f64,
    /// Pack capacity, C (A·s): cell A·h · parallel · 3600.
    capacity_c: f64,
    /// Lowest terminal voltage under load, V.
    v_min_v: f64,
    /// Highest terminal voltage while charging, V.
    v_max_v: f64,
    /// Most discharge current, A (∞: no limit).
    discharge_limit_a: f64,
    /// Most charge current, A (∞: no limit).
    charge_limit_a: f64,
    /// State of charge at the start of a run.
    initial_soc: f64,
    /// The lumped thermal model, where the car file gives one.
    thermal: Option<Thermal>,
}

/// The pack as one body of heat capacity C behind a thermal resistance R_th to the air:
/// C dT/dt = I²R − (T − T_air) / R_th. Its power is derated linearly from 1 at
/// `derate_c` to 0 at `max_c` (what a BMS does to keep the cells below their limit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thermal {
    /// Heat capacity, J/K.
    pub heat_capacity_j_per_k: f64,
    /// To the air, K/W (∞: no cooling).
    pub resistance_k_per_w: f64,
    /// The air, °C.
    pub ambient_c: f64,
    /// At the start, °C.
    pub initial_c: f64,
    /// Derating begins, °C.
    pub derate_c: f64,
    /// No power left, °C.
    pub max_c: f64,
}

/// The pack's state after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackStep {
    /// State of charge at the step's end.
    pub soc: f64,
    /// Terminal voltage over the step (at its middle), V.
    pub voltage_v: f64,
    /// Current over the step, A: positive discharging, negative charging.
    pub current_a: f64,
    /// Heat in the resistance over the step, J.
    pub loss_j: f64,
    /// Chemical energy the cells gave over the step (E·I·dt at the middle state of
    /// charge: the terminals' energy plus the heat), J.
    pub chemical_j: f64,
}

/// Why a pack cannot give a power.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PackLimit {
    /// No charge is left (soc 0), or the cells' open-circuit voltage is at their lowest
    /// allowed voltage: nothing more can be drawn.
    Empty,
    /// More power than the pack can give at this state of charge, W (the most it can).
    Overdrawn(f64),
}

impl Pack {
    /// The pack of a valid `[accumulator]` section.
    pub fn new(spec: &AccumulatorSpec) -> Pack {
        let (series, parallel) = (spec.cells_series, spec.cells_parallel);
        let ocv: Vec<(f64, f64)> = spec.ocv_v.iter().map(|&[s, v]| (s, v * series)).collect();
        let lowest = ocv.first().map_or(0.0, |p| p.1);
        let highest = ocv.last().map_or(0.0, |p| p.1);
        Pack {
            r_ohm: spec.cell_resistance_ohm * series / parallel,
            capacity_c: spec.cell_capacity_ah * parallel * S_PER_H,
            v_min_v: spec.min_cell_voltage_v.map_or(lowest, |v| v * series),
            v_max_v: spec.max_cell_voltage_v.map_or(highest, |v| v * series),
            discharge_limit_a: spec.discharge_current_limit_a.unwrap_or(f64::INFINITY),
            charge_limit_a: spec.charge_current_limit_a.unwrap_or(f64::INFINITY),
            initial_soc: spec.initial_soc.unwrap_or(1.0),
            thermal: spec.heat_capacity_j_per_k.map(|c| {
                let ambient_c = spec.ambient_temperature_c.unwrap_or(25.0);
                Thermal {
                    heat_capacity_j_per_k: c,
                    resistance_k_per_w: spec.thermal_resistance_k_per_w.unwrap_or(f64::INFINITY),
                    ambient_c,
                    initial_c: spec.initial_temperature_c.unwrap_or(ambient_c),
                    derate_c: spec.derate_temperature_c.unwrap_or(50.0),
                    max_c: spec.max_temperature_c.unwrap_or(60.0),
                }
            }),
            ocv,
        }
    }

    /// State of charge at the start of a run.
    pub fn initial_soc(&self) -> f64 {
        self.initial_soc
    }

    /// The thermal model, if the pack has one.
    pub fn thermal(&self) -> Option<&Thermal> {
        self.thermal.as_ref()
    }

    /// The pack's temperature at the start of a run, °C (`None` without a thermal model).
    pub fn initial_temperature_c(&self) -> Option<f64> {
        self.thermal.map(|t| t.initial_c)
    }

    /// The share of its power the pack may give at `temperature_c` (1 without a thermal
    /// model or below the derating; 0 at the limit).
    pub fn derate(&self, temperature_c: Option<f64>) -> f64 {
        match (self.thermal, temperature_c) {
            (Some(t), Some(c)) => ((t.max_c - c) / (t.max_c - t.derate_c)).clamp(0.0, 1.0),
            _ => 1.0,
        }
    }

    /// The temperature after `dt_s` at `temperature_c` with `loss_j` of heat from the
    /// resistance over it, °C (explicit Euler: a step is milliseconds, the pack's time
    /// constant minutes).
    pub fn heated_c(&self, temperature_c: Option<f64>, loss_j: f64, dt_s: f64) -> Option<f64> {
        let (t, c) = (self.thermal?, temperature_c?);
        let cooling_w = (c - t.ambient_c) / t.resistance_k_per_w;
        Some(c + (loss_j - cooling_w * dt_s) / t.heat_capacity_j_per_k)
    }

    /// Pack resistance, Ω.
    pub fn resistance_ohm(&self) -> f64 {
        self.r_ohm
    }

    /// Pack capacity, A·h.
    pub fn capacity_ah(&self) -> f64 {
        self.capacity_c / S_PER_H
    }

    /// Open-circuit voltage of the pack at `soc`, V (linear between the table's points,
    /// held beyond its ends).
    pub fn ocv_v(&self, soc: f64) -> f64 {
        let p = &self.ocv;
        let i = p.partition_point(|&(s, _)| s < soc);
        if i == 0 {
            return p[0].1;
        }
        if i == p.len() {
            return p[p.len() - 1].1;
        }
        let ((s0, v0), (s1, v1)) = (p[i - 1], p[i]);
        v0 + (v1 - v0) * (soc - s0) / (s1 - s0)
    }

    /// Chemical energy between states of charge `from` and `to` (from > to: what a
    /// discharge releases), J: the capacity times ∫ E(soc) dsoc, exact on the linear
    /// table.
    pub fn energy_j(&self, from: f64, to: f64) -> f64 {
        let (lo, hi) = (from.min(to), from.max(to));
        // Trapezoids over the table's pieces clipped to [lo, hi] (E is linear on each).
        let mut knots: Vec<f64> = vec![lo];
        knots.extend(self.ocv.iter().map(|p| p.0).filter(|&s| s > lo && s < hi));
        knots.push(hi);
        let integral: f64 = knots
            .windows(2)
            .map(|w| 0.5 * (self.ocv_v(w[0]) + self.ocv_v(w[1])) * (w[1] - w[0]))
            .sum();
        self.capacity_c * integral * if from >= to { 1.0 } else { -1.0 }
    }

    /// The most power the terminals can give at `soc`, W: E·I − R·I² at the lowest of the
    /// discharge current limit, the current that pulls the terminals down to the lowest
    /// voltage, (E − V_min)/R, and the current of the most power, E/2R. 0 when empty.
    pub fn max_discharge_w(&self, soc: f64) -> f64 {
        self.max_discharge_at_w(soc, self.ocv_v(soc))
    }

    /// [`Pack::max_discharge_w`] with the open-circuit voltage `e` at `soc` known.
    fn max_discharge_at_w(&self, soc: f64, e: f64) -> f64 {
        if soc <= 0.0 || e <= self.v_min_v {
            return 0.0;
        }
        let r = self.r_ohm;
        let i = if r > 0.0 {
            self.discharge_limit_a
                .min((e - self.v_min_v) / r)
                .min(0.5 * e / r)
        } else {
            self.discharge_limit_a
        };
        if i.is_infinite() {
            // No resistance and no current limit: no limit on power either.
            return f64::INFINITY;
        }
        e * i - r * i * i
    }

    /// The most power the terminals can take back at `soc`, W (a positive number): V·I at
    /// the lower of the charge current limit and the current that lifts the terminals to
    /// the highest voltage, (V_max − E)/R. 0 when full.
    pub fn max_charge_w(&self, soc: f64) -> f64 {
        let e = self.ocv_v(soc);
        if soc >= 1.0 || e >= self.v_max_v {
            return 0.0;
        }
        let r = self.r_ohm;
        let i = if r > 0.0 {
            self.charge_limit_a.min((self.v_max_v - e) / r)
        } else {
            self.charge_limit_a
        };
        if i.is_infinite() {
            return f64::INFINITY;
        }
        (e + r * i) * i
    }

    /// The current that gives terminal power `power_w` (negative: charging) at open-circuit
    /// voltage `e_v`, A: the smaller root of R·I² − E·I + P = 0, 2P / (E + √(E² − 4RP)),
    /// which holds at R = 0 too; `None` beyond the most power, E²/4R.
    pub fn current_a(&self, e_v: f64, power_w: f64) -> Option<f64> {
        let disc = e_v * e_v - 4.0 * self.r_ohm * power_w;
        (disc >= 0.0).then(|| 2.0 * power_w / (e_v + disc.sqrt()))
    }

    /// Draw terminal power `power_w` (negative: charge) for `dt_s` from `soc`: the current
    /// at the step's middle state of charge (one midpoint step: second order in dt).
    pub fn step(&self, soc: f64, power_w: f64, dt_s: f64) -> Result<PackStep, PackLimit> {
        self.step_derated(soc, power_w, dt_s, 1.0)
    }

    /// [`Pack::step`] with the pack's most power scaled by `derate` (its temperature's,
    /// [`Pack::derate`]).
    pub fn step_derated(
        &self,
        soc: f64,
        power_w: f64,
        dt_s: f64,
        derate: f64,
    ) -> Result<PackStep, PackLimit> {
        let e0 = self.ocv_v(soc);
        if power_w > 0.0 {
            let most = derate * self.max_discharge_at_w(soc, e0);
            if most <= 0.0 {
                return Err(PackLimit::Empty);
            }
            // A relative 1e-9 of slack: a power cap set at this limit must meet it.
            if power_w > most * (1.0 + 1e-9) {
                return Err(PackLimit::Overdrawn(most));
            }
        }
        let i0 = self.current_a(e0, power_w).ok_or(PackLimit::Overdrawn(
            derate * self.max_discharge_at_w(soc, e0),
        ))?;
        let mid = soc - 0.5 * i0 * dt_s / self.capacity_c;
        let e = self.ocv_v(mid);
        let i = self.current_a(e, power_w).ok_or(PackLimit::Overdrawn(
            derate * self.max_discharge_at_w(mid, e),
        ))?;
        let soc_end = soc - i * dt_s / self.capacity_c;
        if soc_end < 0.0 {
            return Err(PackLimit::Empty);
        }
        Ok(PackStep {
            soc: soc_end,
            voltage_v: e - self.r_ohm * i,
            current_a: i,
            loss_j: self.r_ohm * i * i * dt_s,
            chemical_j: e * i * dt_s,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(r_cell: f64) -> AccumulatorSpec {
        AccumulatorSpec {
            cells_series: 100.0,
            cells_parallel: 2.0,
            cell_capacity_ah: 3.0,
            cell_resistance_ohm: r_cell,
            ocv_v: vec![[0.0, 3.0], [1.0, 4.0]],
            min_cell_voltage_v: Some(2.5),
            discharge_current_limit_a: Some(100.0),
            charge_current_limit_a: Some(20.0),
            max_cell_voltage_v: Some(4.2),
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

    #[test]
    fn the_pack_scales_the_cells() {
        let p = Pack::new(&spec(0.02));
        // 100 s × 0.02 Ω / 2 p = 1 Ω; 2 × 3 A·h = 6 A·h; 100 × 3.5 V at half charge.
        assert!((p.resistance_ohm() - 1.0).abs() < 1e-12);
        assert!((p.capacity_ah() - 6.0).abs() < 1e-12);
        assert!((p.ocv_v(0.5) - 350.0).abs() < 1e-9);
        // E linear from 300 to 400 V: ∫ = 350 V × 6 A·h = 2.1 kWh.
        assert!((p.energy_j(1.0, 0.0) - 2100.0 * 3600.0).abs() < 1e-6);
    }

    #[test]
    fn the_most_power_is_the_tightest_of_the_three_limits() {
        let p = Pack::new(&spec(0.02));
        // At soc 1, E = 400 V, R = 1 Ω: current limit 100 A (the voltage floor allows
        // 150 A, the power peak 200 A): 400·100 − 100² = 30 kW.
        assert!((p.max_discharge_w(1.0) - 30_000.0).abs() < 1e-6);
        // At soc 0.1, E = 310 V: the floor 250 V allows 60 A: 310·60 − 3600 = 15 kW.
        assert!((p.max_discharge_w(0.1) - 15_000.0).abs() < 1e-6);
        assert_eq!(p.max_discharge_w(0.0), 0.0);
        // Charging at soc 0.5 (E 350 V): 20 A (the 420 V ceiling allows 70 A) at 370 V.
        assert!((p.max_charge_w(0.5) - 7_400.0).abs() < 1e-6);
    }

    #[test]
    fn the_terminal_voltage_sags_by_i_r() {
        let p = Pack::new(&spec(0.02));
        let step = p.step(0.5, 10_000.0, 1e-3).unwrap();
        // P = (E − I R) I with E 350, R 1: I = (350 − √(350² − 40000))/2 = 31.386 A.
        let i = (350.0 - (350.0f64.powi(2) - 40_000.0).sqrt()) / 2.0;
        assert!((step.current_a - i).abs() < 1e-4, "{}", step.current_a);
        assert!((step.voltage_v * step.current_a - 10_000.0).abs() < 1e-6);
    }

    #[test]
    fn a_lumped_pack_heats_to_its_steady_state_and_derates_linearly() {
        let mut a = spec(0.02);
        a.heat_capacity_j_per_k = Some(20_000.0);
        a.thermal_resistance_k_per_w = Some(0.02);
        a.ambient_temperature_c = Some(20.0);
        a.derate_temperature_c = Some(50.0);
        a.max_temperature_c = Some(60.0);
        let p = Pack::new(&a);
        // 50 A through 1 Ω: 2.5 kW of heat. C dT/dt = Q − (T − T_air)/R_th: T approaches
        // T_air + Q R_th = 70 °C with time constant R_th C = 400 s.
        let (q_w, dt) = (2500.0, 0.05);
        let mut t = p.initial_temperature_c();
        assert_eq!(t, Some(20.0));
        for _ in 0..(400.0 / dt) as usize {
            t = p.heated_c(t, q_w * dt, dt);
        }
        let exact = 20.0 + 50.0 * (1.0 - (-1.0f64).exp());
        assert!((t.unwrap() - exact).abs() < 0.01, "{t:?} vs {exact}");
        // Derated from 1 at 50 °C to 0 at 60 °C, linearly.
        assert_eq!(p.derate(Some(45.0)), 1.0);
        assert!((p.derate(Some(57.5)) - 0.25).abs() < 1e-12);
        assert_eq!(p.derate(Some(61.0)), 0.0);
        // No thermal model: no derating, no temperature.
        let cold = Pack::new(&spec(0.02));
        assert_eq!(cold.derate(Some(100.0)), 1.0);
        assert_eq!(cold.heated_c(None, 1e6, 1.0), None);
    }
}
