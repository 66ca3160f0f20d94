//! Car files: TOML text → validated [`CarSpec`] (thesis §2.6.1). The file's structure
//! (unknown keys, missing keys, wrong types) is refused here with its line; its values are
//! checked by the car's parameter table ([`crate::car::params`]).

use super::text::{invalid, parse_toml, read_text};
use crate::car::{CarSpec, Override};
use crate::error::{Error, Result};
use std::path::Path;

/// Read, parse and validate a car file. Unknown keys, missing keys, wrong types and
/// impossible values are refused with the file, the key and, where known, the line.
pub fn load_car(path: &Path) -> Result<CarSpec> {
    let text = read_text(path)?;
    parse_car(path, &text)
}

/// Parse and validate car TOML text; `path` is used in messages only.
pub fn parse_car(path: &Path, text: &str) -> Result<CarSpec> {
    let car: CarSpec = parse_toml(path, text).map_err(|e| misplaced_hint(text, e))?;
    car.validate().map_err(|bad| invalid(path, text, bad))?;
    Ok(car)
}

/// A key refused on its line that is a key of another table of the car (`mu` under
/// `[aero]`): the error says where it belongs. Found by comparing the file's tables with
/// the car's schema, not by reading the error's text.
fn misplaced_hint(text: &str, e: Error) -> Error {
    let Error::ParseAt {
        path,
        line,
        column,
        message,
    } = e
    else {
        return e;
    };
    let key_on_line = text.lines().nth(line.saturating_sub(1)).map(|l| {
        l.trim_start()
            .split(['=', ' '])
            .next()
            .unwrap_or("")
            .to_string()
    });
    // The schema's keys, from the shipped car (which sets every key).
    let known: toml::Table =
        toml::from_str(include_str!("../../cars/my20.toml")).unwrap_or_default();
    let Ok(file) = text.parse::<toml::Table>() else {
        return Error::ParseAt {
            path,
            line,
            column,
            message,
        };
    };
    let keys_of = |t: &toml::Table| -> Vec<String> { t.keys().cloned().collect() };
    // Where each key of the schema lives: `None` at the top, `Some(table)` in a table.
    let home = |key: &str| -> Option<Option<String>> {
        if known.get(key).is_some_and(|v| !v.is_table()) {
            return Some(None);
        }
        known.iter().find_map(|(name, v)| {
            v.as_table()
                .filter(|t| t.contains_key(key))
                .map(|_| Some(name.clone()))
        })
    };
    let mut hint = None;
    let mut check = |table: Option<&str>, keys: Vec<String>| {
        for key in keys {
            if key_on_line.as_deref() != Some(key.as_str()) || hint.is_some() {
                continue;
            }
            let here = match table {
                None => known.contains_key(&key),
                Some(t) => known
                    .get(t)
                    .and_then(|v| v.as_table())
                    .is_some_and(|t| t.contains_key(&key)),
            };
            if let (false, Some(at)) = (here, home(&key)) {
                let there = at.map_or("at the top of the file (before any table)".into(), |t| {
                    format!("in [{t}]")
                });
                let from = table.map_or("at the top of the file".into(), |t| format!("in [{t}]"));
                hint = Some(format!("`{key}` belongs {there}, not {from}"));
            }
        }
    };
    check(None, keys_of(&file));
    for (name, v) in &file {
        if let Some(t) = v.as_table() {
            check(Some(name), keys_of(t));
        }
    }
    Error::ParseAt {
        path,
        line,
        column,
        message: match hint {
            Some(h) => format!("{message}; {h}"),
            None => message,
        },
    }
}

/// Read a car file and make `--set` settings in order (an impossible value names the
/// `--set` flag and the setting).
pub fn load_car_with(path: &Path, overrides: &[Override]) -> Result<CarSpec> {
    load_car(path)?
        .with(overrides)
        .map_err(|e| e.on_flag("set"))
}
