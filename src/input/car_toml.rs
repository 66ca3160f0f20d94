//! Car files: TOML text → validated [`CarSpec`] (thesis §2.6.1). The file's structure
//! (unknown keys, missing keys, wrong types) is refused here with its line; its values are
//! checked by the car's parameter table ([`crate::car::params`]).

use super::text::{invalid, parse_toml, read_text};
use crate::car::{CarSpec, Override};
use crate::error::Result;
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

/// Read a car file and make `--set` settings in order (an impossible value names the
/// `--set` flag and the setting).
pub fn load_car_with(path: &Path, overrides: &[Override]) -> Result<CarSpec> {
    load_car(path)?
        .with(overrides)
        .map_err(|e| e.on_flag("set"))
}
