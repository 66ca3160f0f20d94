//! The electric drive between the accumulator and the wheels (issue 18): the pack, the
//! motor's and the inverter's efficiency, where the rules' power limit is measured, and
//! regeneration on the driven axles. Pure.

use super::accumulator::Pack;
use crate::car::{AccumulatorSpec, CarSpec, Driven, PowerLimitAt};

/// An electric car's accumulator and what lies between it and the wheels.
#[derive(Debug, Clone, PartialEq)]
pub struct Electric {
    pack: Pack,
    /// Motor × inverter efficiency: shaft power over terminal power.
    eta_electric: f64,
    /// Drivetrain efficiency: wheel power over shaft power.
    eta_drivetrain: f64,
    at: PowerLimitAt,
    max_power_kw: f64,
    regen: Regen,
}

/// Regeneration's limits.
#[derive(Debug, Clone, PartialEq)]
struct Regen {
    fraction: f64,
    shaft_w: f64,
    torque_nm: Option<f64>,
    torque_curve_nm: Vec<[f64; 2]>,
    overall_ratios: Vec<f64>,
    radius_m: f64,
    driven: Driven,
    bias_front: Option<f64>,
}

impl Electric {
    /// The electric side of `car`, if it has an accumulator (a valid car).
    pub fn of(car: &CarSpec) -> Option<Electric> {
        let spec: &AccumulatorSpec = car.accumulator.as_ref()?;
        let p = &car.powertrain;
        Some(Electric {
            pack: Pack::new(spec),
            eta_electric: p.motor_efficiency.unwrap_or(1.0) * p.inverter_efficiency.unwrap_or(1.0),
            eta_drivetrain: p.efficiency,
            at: spec.power_limit_at.unwrap_or_default(),
            max_power_kw: p.max_power_kw,
            regen: Regen {
                fraction: p.regen_fraction.unwrap_or(0.0),
                shaft_w: 1000.0 * p.regen_power_kw.unwrap_or(p.max_power_kw),
                torque_nm: p.regen_torque_nm,
                torque_curve_nm: p.torque_curve_nm.clone(),
                overall_ratios: p.overall_ratios(),
                radius_m: car.tire.radius_m,
                driven: p.driven.unwrap_or(Driven::All),
                bias_front: car.brakes.as_ref().and_then(|b| b.bias_front),
            },
        })
    }

    /// The pack.
    pub fn pack(&self) -> &Pack {
        &self.pack
    }

    /// Motor × inverter efficiency.
    pub fn electric_efficiency(&self) -> f64 {
        self.eta_electric
    }

    /// The power limit at the motor's shaft at state of charge `soc`, kW: the car's
    /// `max_power_kw` where it is measured (at the accumulator: times the efficiencies),
    /// and what the pack can give times the efficiencies.
    pub fn motor_power_limit_kw(&self, soc: f64) -> f64 {
        self.motor_power_limit_at_kw(soc, self.pack.initial_temperature_c())
    }

    /// The car's own power limit at the motor, kW: `max_power_kw` where it is measured
    /// (at the accumulator: times both efficiencies).
    pub fn rules_motor_kw(&self) -> f64 {
        match self.at {
            PowerLimitAt::Accumulator => self.max_power_kw * self.eta_electric,
            PowerLimitAt::Motor => self.max_power_kw,
        }
    }

    /// What sets [`Electric::motor_power_limit_at_kw`] at `soc` and `temperature_c`.
    pub fn limit_source(&self, soc: f64, temperature_c: Option<f64>) -> LimitSource {
        let rule_kw = self.rules_motor_kw();
        let pack_kw = self.pack.max_discharge_w(soc) / 1000.0 * self.eta_electric;
        let derate = self.pack.derate(temperature_c);
        if rule_kw <= pack_kw * derate {
            LimitSource::Motor
        } else if derate < 1.0 && pack_kw * derate < rule_kw.min(pack_kw) {
            LimitSource::Temperature
        } else {
            LimitSource::Charge
        }
    }

    /// [`Electric::motor_power_limit_kw`] with the pack at `temperature_c` (its thermal
    /// model's derating of what it can give).
    pub fn motor_power_limit_at_kw(&self, soc: f64, temperature_c: Option<f64>) -> f64 {
        let pack_kw = self.pack.max_discharge_w(soc) * self.pack.derate(temperature_c) / 1000.0
            * self.eta_electric;
        self.rules_motor_kw().min(pack_kw)
    }

    /// Drivetrain efficiency.
    pub fn drivetrain_efficiency(&self) -> f64 {
        self.eta_drivetrain
    }

    /// Regeneration's force at the wheels where the tyres' longitudinal force is
    /// `tyre_force_n` (negative: braking) at `v_mps`, in `gear` (from 1) at `motor_rpm`,
    /// with axle loads `fz_front_n` and `fz_rear_n` (for the ideal brake split): the
    /// driven axles' share of the brake force times `regen_fraction`, within the motor's
    /// regenerating torque and power, N (0 when not braking).
    pub fn regen_force_n(
        &self,
        tyre_force_n: f64,
        v_mps: f64,
        gear: usize,
        motor_rpm: f64,
        fz_front_n: f64,
        fz_rear_n: f64,
    ) -> f64 {
        let g = &self.regen;
        let brake_n = -tyre_force_n;
        if g.fraction <= 0.0 || brake_n <= 0.0 || v_mps <= 0.0 {
            return 0.0;
        }
        let front = g.bias_front.unwrap_or_else(|| {
            let total = fz_front_n + fz_rear_n;
            if total > 0.0 {
                fz_front_n / total
            } else {
                0.5
            }
        });
        let share = match g.driven {
            Driven::All => 1.0,
            Driven::Rear => 1.0 - front,
            Driven::Front => front,
        };
        let ratio = g
            .overall_ratios
            .get(gear.saturating_sub(1))
            .or(g.overall_ratios.first())
            .copied()
            .unwrap_or(1.0);
        let torque_nm = g
            .torque_nm
            .unwrap_or_else(|| interpolate(&g.torque_curve_nm, motor_rpm));
        let torque_n = torque_nm * ratio / g.radius_m;
        let power_n = g.shaft_w / (v_mps * self.eta_drivetrain);
        (g.fraction * share * brake_n).min(torque_n).min(power_n)
    }
}

/// What sets a lap's power limit at the motor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitSource {
    /// `max_power_kw` where it is measured (the rules', or a strategy's cap).
    Motor,
    /// The pack at its state of charge: its voltage sags as it empties.
    Charge,
    /// The pack's temperature (its thermal model's derating).
    Temperature,
}

/// Piecewise-linear interpolation of `[x, y]` points, held beyond the ends.
fn interpolate(points: &[[f64; 2]], x: f64) -> f64 {
    let i = points.partition_point(|p| p[0] < x);
    match i {
        0 => points.first().map_or(0.0, |p| p[1]),
        i if i == points.len() => points[i - 1][1],
        i => {
            let ([x0, y0], [x1, y1]) = (points[i - 1], points[i]);
            y0 + (y1 - y0) * (x - x0) / (x1 - x0)
        }
    }
}
