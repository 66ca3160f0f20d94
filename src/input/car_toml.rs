//! Car files: TOML text → validated [`CarSpec`] (thesis §2.6.1).

use super::overrides::Override;
use super::text::{invalid, parse_toml, read_text};
use crate::car::CarSpec;
use crate::error::{Error, Result};
use serde::Deserialize;
use std::path::Path;

/// Read, parse and validate a car file. Unknown keys, missing keys, wrong types and
/// impossible values are refused with the file, the key and, where known, the line.
pub fn load_car(path: &Path) -> Result<CarSpec> {
    let text = read_text(path)?;
    parse_car(path, &text)
}

/// Parse and validate car TOML text; `path` is used in messages only.
pub fn parse_car(path: &Path, text: &str) -> Result<CarSpec> {
    let car: CarSpec = parse_toml(path, text)?;
    car.validate().map_err(|bad| invalid(path, text, bad))?;
    Ok(car)
}

/// Read a car file and apply `--set` overrides in order (see [`CarBase::with`]).
pub fn load_car_with(path: &Path, overrides: &[Override]) -> Result<CarSpec> {
    CarBase::load(path)?.with(overrides)
}

/// A car file read once, to which different overrides can be applied (a sweep's cases).
#[derive(Debug, Clone)]
pub struct CarBase {
    /// The car as the file gives it.
    pub car: CarSpec,
    table: toml::Table,
}

impl CarBase {
    /// Read, parse and validate a car file.
    pub fn load(path: &Path) -> Result<CarBase> {
        let text = read_text(path)?;
        let car = parse_car(path, &text)?;
        let table = parse_toml(path, &text)?;
        Ok(CarBase { car, table })
    }

    /// Refuse a dotted key that is not a value of the car file's schema (a typo in
    /// `--vary mass=…` must stop a sweep before it runs, not fill it with error rows).
    pub fn check_key(&self, key: &str) -> Result<()> {
        let known = toml::Table::try_from(&self.car).map_err(|e| Error::Internal {
            message: e.to_string(),
        })?;
        let mut at: Option<&toml::Value> = None;
        let mut table = &known;
        for part in key.split('.') {
            at = table.get(part);
            match at {
                Some(toml::Value::Table(t)) => table = t,
                Some(_) => {}
                None => break,
            }
        }
        match at {
            Some(v) if !v.is_table() => Ok(()),
            _ => Err(Error::Usage {
                flag: "vary",
                message: format!(
                    "`{key}` is not a value of the car file (e.g. mass_kg, aero.cla_m2, tire.mu)"
                ),
            }),
        }
    }

    /// The car with `overrides` applied in order; each is checked as it is applied (an
    /// unknown key, a wrong type or an impossible value names the override).
    pub fn with(&self, overrides: &[Override]) -> Result<CarSpec> {
        if overrides.is_empty() {
            return Ok(self.car.clone());
        }
        let mut table = self.table.clone();
        let mut car = self.car.clone();
        for o in overrides {
            o.apply(&mut table)?;
            car = CarSpec::deserialize(toml::Value::Table(table.clone())).map_err(|e| {
                Error::Usage {
                    flag: "set",
                    message: format!("{o}: {}", super::text::plain(e.message())),
                }
            })?;
            car.validate().map_err(|bad| Error::Usage {
                flag: "set",
                message: format!("{o}: key `{}`: {}", bad.key, bad.message),
            })?;
        }
        Ok(car)
    }
}
