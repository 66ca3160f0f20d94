//! Car overrides, `--set KEY=VALUE`: any car value by its dotted TOML path
//! (`mass_kg=250`, `aero.cla_m2=3.4`), applied to the car file's table before it is
//! typed, so an unknown key or a wrong type is refused exactly as in a car file.

use crate::error::{Error, Result};
use std::fmt;

/// One `KEY=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted key, e.g. `aero.cla_m2`.
    pub key: String,
    /// The value, parsed as a TOML value (a number, a string, an array, …).
    pub value: toml::Value,
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.key, self.value)
    }
}

fn usage(message: String) -> Error {
    Error::Usage {
        flag: "set",
        message,
    }
}

impl Override {
    /// Parse `KEY=VALUE`. The value is read as TOML (`250`, `3.4`, `[[0, 200]]`, `"x"`);
    /// anything that is not valid TOML is taken as a plain string (`name=My car`).
    pub fn parse(text: &str) -> Result<Override> {
        let (key, raw) = text
            .split_once('=')
            .ok_or_else(|| usage(format!("`{text}`: expected KEY=VALUE, e.g. mass_kg=250")))?;
        let key = key.trim();
        let valid_key = !key.is_empty()
            && key
                .split('.')
                .all(|p| !p.is_empty() && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
        if !valid_key {
            return Err(usage(format!(
                "`{text}`: `{key}` is not a dotted key like aero.cla_m2"
            )));
        }
        let raw = raw.trim();
        if raw.is_empty() {
            return Err(usage(format!("`{text}`: no value after `=`")));
        }
        if raw.contains(['\n', '\r']) {
            return Err(usage(format!(
                "`{}`: a value is one line",
                text.escape_debug()
            )));
        }
        let parsed = toml::from_str::<toml::Table>(&format!("v = {raw}"))
            .ok()
            .filter(|t| t.len() == 1);
        let value = match parsed.and_then(|mut t| t.remove("v")) {
            Some(v) => v,
            // A number TOML cannot hold (1e999) is refused, not taken as text.
            None if raw.parse::<f64>().is_ok() => {
                return Err(usage(format!("`{text}`: {raw} is not a finite number")));
            }
            None => toml::Value::String(raw.to_string()),
        };
        Ok(Override {
            key: key.to_string(),
            value,
        })
    }

    /// Set this override in `table`. Tables on the way must exist (`aero`, `tire`, …).
    pub fn apply(&self, table: &mut toml::Table) -> Result<()> {
        let parts: Vec<&str> = self.key.split('.').collect();
        let (last, path) = parts.split_last().expect("a valid key has a part");
        let mut t = table;
        for (i, part) in path.iter().enumerate() {
            t = match t.get_mut(*part) {
                Some(toml::Value::Table(inner)) => inner,
                _ => {
                    return Err(usage(format!(
                        "{self}: `{}` is not a table of the car file",
                        parts[..=i].join(".")
                    )))
                }
            };
        }
        t.insert((*last).to_string(), self.value.clone());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_read_as_toml_with_a_plain_string_fallback() {
        assert_eq!(
            Override::parse("mass_kg=250").unwrap().value,
            toml::Value::Integer(250)
        );
        assert_eq!(
            Override::parse("aero.cla_m2 = 3.4").unwrap().value,
            toml::Value::Float(3.4)
        );
        assert_eq!(
            Override::parse("name=My car").unwrap().value,
            toml::Value::String("My car".into())
        );
        assert!(Override::parse("mass_kg").is_err());
        assert!(Override::parse("=3").is_err());
        assert!(Override::parse("a..b=3").is_err());
        assert!(Override::parse("mass_kg=").is_err());
        assert!(Override::parse("mass_kg=1e999").is_err());
        assert!(Override::parse("mass_kg=250\nother=1").is_err());
    }

    #[test]
    fn apply_sets_nested_keys_and_refuses_missing_tables() {
        let mut t: toml::Table = toml::from_str("[aero]\ncla_m2 = 1.0\n").unwrap();
        Override::parse("aero.cla_m2=2.5")
            .unwrap()
            .apply(&mut t)
            .unwrap();
        assert_eq!(t["aero"]["cla_m2"], toml::Value::Float(2.5));
        assert!(Override::parse("wing.cla_m2=2.5")
            .unwrap()
            .apply(&mut t)
            .is_err());
    }
}
