//! Car parameters: the typed form of a car TOML file (thesis §2.6.1, Table 2.1).
//!
//! Pure data. Reading the file lives in [`crate::input::car_toml`]; this module holds the
//! schema (unknown keys refused) and, in [`params`], the table of every parameter with its
//! unit, range and accessors, which [`CarSpec::validate`] and every setting go through.

pub mod params;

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
}

/// Tyre–road contact.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TireSpec {
    /// Friction coefficient, constant (thesis assumption 5).
    pub mu: f64,
    /// Loaded tyre radius, m.
    pub radius_m: f64,
}

/// Motor, gearing and drivetrain losses.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PowertrainSpec {
    /// Motor turns per wheel turn.
    pub gear_ratio: f64,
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
    /// negative or not strictly increasing in rpm), naming the first offending key.
    pub fn validate(&self) -> Result<(), InvalidKey> {
        params::PARAMS.iter().try_for_each(|p| p.check(self))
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
            (|c| c.tire.mu = 0.0, "tire.mu"),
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
