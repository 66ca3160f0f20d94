//! The sweep's CSV (output edge): its header, one row per case, and the key by which
//! `--resume` recognises a case already written.
//!
//! Columns: the varied keys in `--vary` order, then [`RESULT_COLUMNS`]. A value is written
//! as its shortest exact decimal (`250`, `0.3`) or its text; a case that failed has empty
//! results and its error in `status`.

use crate::car::Override;
use crate::error::Result;
use crate::prepared::CaseResult;
use crate::sweep::Vary;

/// The columns after the varied keys, in order.
pub const RESULT_COLUMNS: [&str; 5] = [
    "lap_time_s",
    "max_speed_mps",
    "energy_kwh",
    "max_power_kw",
    "status",
];

/// The CSV header of a sweep over `varies`.
pub fn header(varies: &[Vary]) -> Vec<String> {
    varies
        .iter()
        .map(|v| v.key().to_string())
        .chain(RESULT_COLUMNS.iter().map(|c| c.to_string()))
        .collect()
}

/// One canonical text per value, so that `250` and `250.0` are the same case.
fn canonical(field: &str) -> String {
    match field.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => format!("{v}"),
        _ => field.to_string(),
    }
}

/// The key identifying a case (for `--resume`): its values, canonical.
pub fn case_key(case: &[Override]) -> Vec<String> {
    case.iter()
        .map(|o| canonical(&o.value.to_string()))
        .collect()
}

/// The key of a row read back from a sweep's CSV: its key fields, canonical.
pub fn key_of_fields(fields: &[String]) -> Vec<String> {
    fields.iter().map(|f| canonical(f)).collect()
}

/// The CSV fields of one case: its values, then the results or, for a case that failed
/// (or whose numbers cannot be computed), empty results and the error in `status`.
pub fn row(case: &[Override], result: &Result<CaseResult>) -> Vec<String> {
    let mut fields: Vec<String> = case.iter().map(|o| o.value.to_string()).collect();
    match result.as_ref().map(|r| r.computed()) {
        Ok(Ok(r)) => fields.extend([
            format!("{:.6}", r.lap_time_s),
            format!("{:.6}", r.max_speed_mps),
            format!("{:.6}", r.energy_kwh),
            format!("{:.4}", r.max_power_kw),
            "ok".to_string(),
        ]),
        Ok(Err(e)) => error_fields(&mut fields, &e),
        Err(e) => error_fields(&mut fields, e),
    }
    fields
}

/// Empty results and the error in `status`.
fn error_fields(fields: &mut Vec<String>, e: &crate::Error) {
    fields.extend(std::iter::repeat_n(String::new(), 4));
    fields.push(e.to_string());
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::Grid;

    fn case(text: &str) -> Vec<Override> {
        Grid::parse(&[text.to_string()], false).unwrap().case(0)
    }

    #[test]
    fn keys_are_canonical_so_250_and_250_0_are_one_case() {
        assert_eq!(
            case_key(&case("mass_kg=250")),
            case_key(&case("mass_kg=250.0"))
        );
        assert_eq!(
            case_key(&case("mass_kg=250:250:1")),
            key_of_fields(&["250.0".to_string()])
        );
    }

    #[test]
    fn a_result_with_a_number_that_cannot_be_computed_is_an_error_row_not_nan() {
        let case = case("mass_kg=250");
        let good = CaseResult {
            lap_time_s: 10.0,
            max_speed_mps: 20.0,
            energy_kwh: 0.1,
            max_power_kw: 80.0,
        };
        assert_eq!(
            row(&case, &Ok(good)),
            ["250", "10.000000", "20.000000", "0.100000", "80.0000", "ok"]
        );
        for bad in [
            CaseResult {
                lap_time_s: f64::INFINITY,
                ..good
            },
            CaseResult {
                energy_kwh: f64::NAN,
                ..good
            },
        ] {
            let fields = row(&case, &Ok(bad));
            assert_eq!(fields.len(), 6);
            assert!(fields[1..5].iter().all(String::is_empty), "{fields:?}");
            assert!(fields[5].contains("cannot be computed"), "{fields:?}");
        }
    }
}
