//! Car parameters: the typed form of a car TOML file (thesis §2.6.1, Table 2.1).
//!
//! Pure data. Reading the file lives in [`crate::input::car_toml`]; this module holds the
//! schema (unknown keys refused) and, in [`params`], the table of every parameter with its
//! unit, range and accessors, which [`CarSpec::validate`] and every setting go through.

pub mod axle;
pub mod params;
pub mod rules;

pub use axle::{AxleSpec, BrakeBias, Driven, Fuel, MagicFormulaPeak, PowertrainKind, TireModel};
pub use params::{Override, Param, SettingError, Value, PARAMS};

use serde::{Deserialize, Serialize};

/// Standard gravity used when a car file does not give `gravity_mps2` (the thesis' 9.8).
pub const DEFAULT_GRAVITY_MPS2: f64 = 9.8;

fn default_gravity() -> f64 {
    DEFAULT_GRAVITY_MPS2
}

/// A whole car file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CarSpec {
    /// Display name, e.g. "MY20".
    pub name: String,
    /// Mass with driver, kg.
    pub mass_kg: f64,
    /// Gravitational acceleration, m/s².
    #[serde(default = "default_gravity")]
    pub gravity_mps2: f64,
    /// Aerodynamics.
    pub aero: AeroSpec,
    /// Tyres.
    pub tire: TireSpec,
    /// Motor and drivetrain.
    pub powertrain: PowertrainSpec,
    /// Mass distribution and geometry (axle model; absent: a single mass).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chassis: Option<ChassisSpec>,
    /// Brake split (axle model; absent: ideal).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brakes: Option<BrakesSpec>,
    /// The traction battery (absent: energy is counted at the motor, with no state of
    /// charge).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accumulator: Option<AccumulatorSpec>,
}

/// Where the power limit `powertrain.max_power_kw` is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PowerLimitAt {
    /// At the accumulator's terminals (the FSAE rule, EV 2.2: 80 kW out of the
    /// accumulator): the motor gets that times the inverter's and its own efficiency.
    #[default]
    Accumulator,
    /// At the motor's shaft.
    Motor,
}

/// `[accumulator]`: the traction battery of an electric car, cells in series and
/// parallel, each an open-circuit voltage against state of charge behind a resistance.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AccumulatorSpec {
    /// Cells in series (a whole number).
    pub cells_series: f64,
    /// Cells in parallel in each series group (a whole number).
    pub cells_parallel: f64,
    /// Capacity of one cell, A·h.
    pub cell_capacity_ah: f64,
    /// Internal (DC) resistance of one cell, Ω.
    pub cell_resistance_ohm: f64,
    /// Open-circuit voltage of one cell against state of charge: `[soc, V]` pairs, soc
    /// from 0 (empty) to 1 (full) strictly increasing, linear between points.
    pub ocv_v: Vec<[f64; 2]>,
    /// Lowest cell voltage under load, V (default: the OCV table's lowest voltage).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_cell_voltage_v: Option<f64>,
    /// Most current the pack may give, A (default: no limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub discharge_current_limit_a: Option<f64>,
    /// Most current regeneration may push into the pack, A (default: no limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub charge_current_limit_a: Option<f64>,
    /// Highest cell voltage while charging, V (default: the OCV table's highest).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_cell_voltage_v: Option<f64>,
    /// State of charge at the start of a run, 0 to 1 (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_soc: Option<f64>,
    /// Where `powertrain.max_power_kw` is measured (default: the accumulator).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub power_limit_at: Option<PowerLimitAt>,
    /// Thermal model (off unless given): the pack's lumped heat capacity, J/K.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heat_capacity_j_per_k: Option<f64>,
    /// Thermal: resistance from the pack to the air, K/W (default: none, no cooling).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thermal_resistance_k_per_w: Option<f64>,
    /// Thermal: the air's temperature, °C (default 25).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ambient_temperature_c: Option<f64>,
    /// Thermal: the pack's temperature at the start, °C (default: the air's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_temperature_c: Option<f64>,
    /// Thermal: where the pack's power begins to be derated, °C (default 50).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derate_temperature_c: Option<f64>,
    /// Thermal: where the pack gives no more power, °C (default 60, the FSAE rules' cell
    /// limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_temperature_c: Option<f64>,
}

/// `[chassis]`: where the mass is and how the load moves (MODEL.md §8). Every key
/// optional.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ChassisSpec {
    /// Wheelbase l, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheelbase_m: Option<f64>,
    /// CoG height h, m (0: no load transfer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cg_height_m: Option<f64>,
    /// Static front weight share w_f, in [0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_weight_fraction: Option<f64>,
    /// Front track width t_f, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track_front_m: Option<f64>,
    /// Rear track width t_r, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track_rear_m: Option<f64>,
    /// Front share λ of the lateral load transfer, in [0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_stiffness_front_fraction: Option<f64>,
}

/// Which way the brake bias is given (`bias = "ideal"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BiasKind {
    /// Every axle at its limit.
    Ideal,
}

/// `[brakes]`: `bias_front` (0–1) or `bias = "ideal"` (the default), not both.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BrakesSpec {
    /// Fixed front share of the brake force.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias_front: Option<f64>,
    /// `"ideal"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias: Option<BiasKind>,
}

/// Aerodynamic coefficients (already multiplied by the frontal area).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AeroSpec {
    /// Drag coefficient × frontal area, m².
    pub cda_m2: f64,
    /// Downforce (lift) coefficient × frontal area, m²; positive presses the car down.
    pub cla_m2: f64,
    /// Air density, kg/m³.
    pub air_density_kgpm3: f64,
    /// Front share a_b of the downforce (default: the front weight share).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_downforce_fraction: Option<f64>,
    /// Height h_D of the drag force above the ground, m (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag_height_m: Option<f64>,
}

/// `tire.model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TireModelKind {
    /// Constant μ (`mu`).
    #[default]
    Constant,
    /// Linear load sensitivity (`mu_x`, `mu_y`, `fz0_n`, `dmu_x_dfz_1pn`, `dmu_y_dfz_1pn`).
    Linear,
    /// Pacejka peak friction from `tir_file`, times `grip_scale`.
    MagicFormula,
}

/// The tyre keys that `[tire.front]` / `[tire.rear]` may override.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AxleTireSpec {
    /// Tyre model of this axle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<TireModelKind>,
    /// Constant μ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
    /// Linear: longitudinal μ at `fz0_n`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_x: Option<f64>,
    /// Linear: lateral μ at `fz0_n`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_y: Option<f64>,
    /// Linear: reference load, N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fz0_n: Option<f64>,
    /// Linear: dμ_x/dF_z, 1/N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dmu_x_dfz_1pn: Option<f64>,
    /// Linear: dμ_y/dF_z, 1/N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dmu_y_dfz_1pn: Option<f64>,
    /// Magic formula: `.tir` file, relative to the car file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tir_file: Option<String>,
    /// Magic formula: multiplies the file's μ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grip_scale: Option<f64>,
    /// Combined-slip exponent (2: ellipse).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_exponent: Option<f64>,
    /// The `.tir` file's peak coefficients, read by the car loader (not a key).
    #[serde(skip)]
    pub tir_peak: Option<MagicFormulaPeak>,
}

/// Tyre–road contact: the keys of both axles (flattened: `tire.mu`, `tire.model`, ...),
/// `[tire.front]` / `[tire.rear]` overriding them per axle.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TireSpec {
    /// Loaded tyre radius, m.
    pub radius_m: f64,
    /// Tyre model (default constant).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<TireModelKind>,
    /// Constant friction coefficient (thesis assumption 5); required by the constant model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
    /// Linear: longitudinal μ at `fz0_n`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_x: Option<f64>,
    /// Linear: lateral μ at `fz0_n`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_y: Option<f64>,
    /// Linear: reference load, N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fz0_n: Option<f64>,
    /// Linear: dμ_x/dF_z, 1/N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dmu_x_dfz_1pn: Option<f64>,
    /// Linear: dμ_y/dF_z, 1/N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dmu_y_dfz_1pn: Option<f64>,
    /// Magic formula: `.tir` file, relative to the car file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tir_file: Option<String>,
    /// Magic formula: multiplies the file's μ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grip_scale: Option<f64>,
    /// Combined-slip exponent (default 2: ellipse).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_exponent: Option<f64>,
    /// Front-axle overrides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front: Option<AxleTireSpec>,
    /// Rear-axle overrides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear: Option<AxleTireSpec>,
    /// The `.tir` file's peak coefficients, read by the car loader (not a key).
    #[serde(skip)]
    pub tir_peak: Option<MagicFormulaPeak>,
}

/// Motor, gearing and drivetrain losses.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PowertrainSpec {
    /// Motor turns per wheel turn, one fixed gear (or `gear_ratios`, not both).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gear_ratio: Option<f64>,
    /// Ratio of each gear, first gear first (times `final_drive`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gear_ratios: Option<Vec<f64>>,
    /// Final drive ratio (default 1), multiplying every gear.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_drive: Option<f64>,
    /// Time without drive at each upshift, s (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shift_time_s: Option<f64>,
    /// Rotating inertia at the wheels J, kg·m² (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotating_inertia_kgm2: Option<f64>,
    /// Which axles are driven (default all).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub driven: Option<Driven>,
    /// Electric (default) or combustion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<PowertrainKind>,
    /// Combustion: fuel energy to shaft energy, in (0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thermal_efficiency: Option<f64>,
    /// Combustion: gasoline (default) or e85.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fuel: Option<Fuel>,
    /// Rolling resistance coefficient C_rr (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_resistance: Option<f64>,
    /// Electric: the motor's efficiency, electric power in to shaft power out (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_efficiency: Option<f64>,
    /// Electric: the inverter's efficiency, accumulator power in to motor power out
    /// (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inverter_efficiency: Option<f64>,
    /// Electric: share of the driven axles' brake force the motor takes back as
    /// regeneration, 0 to 1 (default 0: friction brakes only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen_fraction: Option<f64>,
    /// Electric: most regenerating power at the motor's shaft, kW (default
    /// `max_power_kw`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen_power_kw: Option<f64>,
    /// Electric: most regenerating torque at the motor, N·m (default: the torque curve's
    /// at the motor's speed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regen_torque_nm: Option<f64>,
    /// Drivetrain efficiency, in (0, 1].
    pub efficiency: f64,
    /// Motor power limit, kW (80 kW is the FSAE electric limit).
    pub max_power_kw: f64,
    /// Motor speed limit, rpm; the controller holds the car at the matching road speed.
    pub max_rpm: f64,
    /// Motor torque curve as `[rpm, N·m]` pairs, rpm strictly increasing, linear between
    /// points and held constant beyond the ends.
    pub torque_curve_nm: Vec<[f64; 2]>,
}

impl PowertrainSpec {
    /// Overall ratio (motor turns per wheel turn) of every gear, first gear first:
    /// `gear_ratios` (or the one `gear_ratio`) times `final_drive`.
    pub fn overall_ratios(&self) -> Vec<f64> {
        let final_drive = self.final_drive.unwrap_or(1.0);
        match (&self.gear_ratios, self.gear_ratio) {
            (Some(gears), _) => gears.iter().map(|g| g * final_drive).collect(),
            (None, Some(g)) => vec![g * final_drive],
            (None, None) => Vec::new(),
        }
    }

    /// The first gear's overall ratio (the only one on a single-gear car).
    pub fn first_overall_ratio(&self) -> f64 {
        self.overall_ratios().first().copied().unwrap_or(f64::NAN)
    }
}

/// A value that failed validation: the dotted key and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidKey {
    /// Dotted key, e.g. `tire.mu`.
    pub key: String,
    /// What is wrong, with the value found.
    pub message: String,
}

impl CarSpec {
    /// Refuse impossible values, key by key through [`params::PARAMS`] (non-finite
    /// numbers, a number out of its range, an empty name, a torque curve that is empty,
    /// negative or not strictly increasing in rpm, gears not from short to tall), then the
    /// rules between keys ([`rules`]: the keys a tyre model needs, one gear ratio or a
    /// gearbox, ...), naming the first offending key.
    pub fn validate(&self) -> Result<(), InvalidKey> {
        params::PARAMS.iter().try_for_each(|p| p.check(self))?;
        rules::check(self)
    }
}

/// The shipped thesis car, for unit tests.
#[cfg(test)]
pub(crate) fn my20() -> CarSpec {
    toml::from_str(include_str!("../../cars/my20.toml")).expect("the shipped car parses")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_thesis_car_is_valid() {
        assert_eq!(my20().validate(), Ok(()));
    }

    #[test]
    fn impossible_values_name_their_key() {
        type Spoil = fn(&mut CarSpec);
        let cases: Vec<(Spoil, &str)> = vec![
            (|c| c.mass_kg = -1.0, "mass_kg"),
            (|c| c.mass_kg = f64::NAN, "mass_kg"),
            (|c| c.tire.mu = Some(0.0), "tire.mu"),
            (|c| c.powertrain.efficiency = 1.5, "powertrain.efficiency"),
            (|c| c.powertrain.efficiency = 0.0, "powertrain.efficiency"),
            (
                |c| c.powertrain.torque_curve_nm.clear(),
                "powertrain.torque_curve_nm",
            ),
            (
                |c| c.powertrain.torque_curve_nm[1][0] = 0.0,
                "powertrain.torque_curve_nm",
            ),
            (
                |c| c.powertrain.torque_curve_nm[0][1] = -5.0,
                "powertrain.torque_curve_nm",
            ),
            (|c| c.aero.air_density_kgpm3 = 0.0, "aero.air_density_kgpm3"),
        ];
        for (spoil, key) in cases {
            let mut car = my20();
            spoil(&mut car);
            let err = car.validate().expect_err(key);
            assert_eq!(err.key, key, "{}", err.message);
        }
    }
}
