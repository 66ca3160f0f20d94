//! Car files: TOML text → validated [`CarSpec`] (thesis §2.6.1).

use super::text::{invalid, parse_toml, read_text};
use crate::car::CarSpec;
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
