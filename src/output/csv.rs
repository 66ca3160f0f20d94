//! `velocity.csv`: one row per element (MODEL.md §5 outputs). Pure: lap in, bytes out.

use crate::lap::Lap;

/// Column names, in order. Scripts depend on them: never reorder, only append.
pub const VELOCITY_COLUMNS: [&str; 16] = [
    "element",
    "segment",
    "mode",
    "x_m",
    "y_m",
    "distance_m",
    "radius_m",
    "v_in_mps",
    "v_ave_mps",
    "v_out_mps",
    "time_s",
    "a_long_mps2",
    "a_lat_mps2",
    "force_n",
    "power_kw",
    "energy_kj",
];

/// Format a number with `decimals` places; `inf` for infinity (a straight's radius).
fn num(v: f64, decimals: usize) -> String {
    if v.is_infinite() {
        if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        format!("{v:.decimals$}")
    }
}

/// The velocity CSV of a lap.
pub fn velocity_csv(lap: &Lap) -> Vec<u8> {
    let mut w = ::csv::Writer::from_writer(Vec::with_capacity(lap.elements.len() * 160));
    // Writing to a Vec cannot fail.
    w.write_record(VELOCITY_COLUMNS).expect("in-memory CSV");
    for r in &lap.elements {
        w.write_record([
            r.element.to_string(),
            r.segment.to_string(),
            r.mode.name().to_string(),
            num(r.x_m, 4),
            num(r.y_m, 4),
            num(r.distance_m, 4),
            num(r.radius_m, 4),
            num(r.v_in_mps, 6),
            num(r.v_ave_mps, 6),
            num(r.v_out_mps, 6),
            num(r.time_s, 6),
            num(r.a_long_mps2, 6),
            num(r.a_lat_mps2, 6),
            num(r.force_n, 3),
            num(r.power_kw, 4),
            num(r.energy_kj, 4),
        ])
        .expect("in-memory CSV");
    }
    w.into_inner().expect("in-memory CSV")
}
