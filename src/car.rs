//! Car parameters: the typed form of a car TOML file (thesis §2.6.1, Table 2.1).
//!
//! Pure data. Reading the file lives in [`crate::input::car_toml`]; this module holds the
//! schema (unknown keys refused) and [`CarSpec::validate`], which refuses physically
//! impossible values and names the offending key.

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

fn check(key: &str, value: f64, ok: bool, expected: &str) -> Result<(), InvalidKey> {
    if !value.is_finite() {
        return Err(InvalidKey {
            key: key.into(),
            message: format!("must be a finite number (got {value})"),
        });
    }
    if ok {
        Ok(())
    } else {
        Err(InvalidKey {
            key: key.into(),
            message: format!("must be {expected} (got {value})"),
        })
    }
}

impl CarSpec {
    /// Refuse impossible values: non-finite numbers, a mass outside 1–100 000 kg, μ ≤ 0, efficiency outside
    /// (0, 1], negative drag or power, a torque curve that is empty, negative or not
    /// strictly increasing in rpm. The bounds are wide (a mass of 10⁶ kg is refused) so
    /// that typing slips are caught, not unusual cars.
    pub fn validate(&self) -> Result<(), InvalidKey> {
        if self.name.trim().is_empty() {
            return Err(InvalidKey {
                key: "name".into(),
                message: "must not be empty".into(),
            });
        }
        let m = self.mass_kg;
        check(
            "mass_kg",
            m,
            (1.0..=1.0e5).contains(&m),
            "between 1 and 100000 kg",
        )?;
        let g = self.gravity_mps2;
        check(
            "gravity_mps2",
            g,
            g > 0.0 && g <= 100.0,
            "> 0 and at most 100 m/s²",
        )?;
        let a = &self.aero;
        check(
            "aero.cda_m2",
            a.cda_m2,
            (0.0..=100.0).contains(&a.cda_m2),
            "between 0 and 100 m²",
        )?;
        check(
            "aero.cla_m2",
            a.cla_m2,
            (-100.0..=100.0).contains(&a.cla_m2),
            "between -100 and 100 m²",
        )?;
        let rho = a.air_density_kgpm3;
        check(
            "aero.air_density_kgpm3",
            rho,
            rho > 0.0 && rho <= 10.0,
            "> 0 and at most 10",
        )?;
        let t = &self.tire;
        check(
            "tire.mu",
            t.mu,
            t.mu > 0.0 && t.mu <= 10.0,
            "> 0 and at most 10",
        )?;
        let r = t.radius_m;
        check(
            "tire.radius_m",
            r,
            r > 0.0 && r <= 5.0,
            "> 0 and at most 5 m",
        )?;
        let p = &self.powertrain;
        check(
            "powertrain.gear_ratio",
            p.gear_ratio,
            p.gear_ratio > 0.0,
            "> 0",
        )?;
        let eta = p.efficiency;
        check(
            "powertrain.efficiency",
            eta,
            eta > 0.0 && eta <= 1.0,
            "in (0, 1]",
        )?;
        let pk = p.max_power_kw;
        check(
            "powertrain.max_power_kw",
            pk,
            (0.0..=1.0e5).contains(&pk),
            "between 0 and 100000",
        )?;
        let rpm = p.max_rpm;
        check(
            "powertrain.max_rpm",
            rpm,
            rpm > 0.0 && rpm <= 1.0e6,
            "> 0 and at most 1000000",
        )?;
        self.validate_torque_curve()
    }

    fn validate_torque_curve(&self) -> Result<(), InvalidKey> {
        let key = "powertrain.torque_curve_nm";
        let curve = &self.powertrain.torque_curve_nm;
        let bad = |message: String| {
            Err(InvalidKey {
                key: key.into(),
                message,
            })
        };
        if curve.is_empty() {
            return bad("must hold at least one [rpm, N·m] point".into());
        }
        for (i, &[rpm, nm]) in curve.iter().enumerate() {
            if !rpm.is_finite() || !nm.is_finite() {
                return bad(format!(
                    "point {} must be finite numbers (got [{rpm}, {nm}])",
                    i + 1
                ));
            }
            if rpm < 0.0 {
                return bad(format!("point {}: rpm must be ≥ 0 (got {rpm})", i + 1));
            }
            if nm < 0.0 {
                return bad(format!(
                    "point {}: torque must be ≥ 0 N·m (got {nm})",
                    i + 1
                ));
            }
            if i > 0 && rpm <= curve[i - 1][0] {
                return bad(format!(
                    "rpm must increase from point to point (point {} has {rpm} after {})",
                    i + 1,
                    curve[i - 1][0]
                ));
            }
        }
        Ok(())
    }
}

/// The shipped thesis car, for unit tests.
#[cfg(test)]
pub(crate) fn my20() -> CarSpec {
    toml::from_str(include_str!("../cars/my20.toml")).expect("the shipped car parses")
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
