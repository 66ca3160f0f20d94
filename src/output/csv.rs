//! `velocity.csv`: one row per element (MODEL.md §5 outputs), and `track.csv`, the
//! processed centre line. Pure: values in, bytes out.

use crate::lap::Lap;
use crate::stint::PackRow;
use crate::track::Track;

/// Columns of `track.csv` (`lapsim track`), in order: the point's, then the road's
/// (issue 17) as in `velocity.csv`. Never reorder, only append.
pub const TRACK_COLUMNS: [&str; 9] = [
    "x_m",
    "y_m",
    "distance_m",
    "radius_m",
    "z_m",
    "grade_pct",
    "bank_deg",
    "grip_factor",
    "sector",
];

/// Column names, in order. Scripts depend on them: never reorder, only append.
pub const VELOCITY_COLUMNS: [&str; 32] = [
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
    "gear",
    "motor_rpm",
    "limit",
    "fz_front_n",
    "fz_rear_n",
    "soc",
    "pack_voltage_v",
    "pack_current_a",
    "battery_power_kw",
    "regen_kw",
    "pack_temperature_c",
    "z_m",
    "grade_pct",
    "bank_deg",
    "grip_factor",
    "sector",
];

/// The road's columns at the end of a velocity CSV row (issue 17), each with its
/// decimals: height, grade, bank and grip factor (the sector, an integer, follows them).
fn road_fields(r: &crate::lap::ElementResult) -> [(f64, usize); 4] {
    [
        (r.z_m, 4),
        (r.grade_pct, 4),
        (r.bank_deg, 4),
        (r.grip_factor, 4),
    ]
}

/// The accumulator's columns at the end of a velocity CSV row (issue 18), each with its
/// decimals: the state of charge to 1e-8 (an element moves it by about 1e-4), so that
/// the current integrated over the rows' times gives it back.
fn pack_fields(p: &PackRow) -> [(f64, usize); 5] {
    [
        (p.soc, 8),
        (p.pack_voltage_v, 4),
        (p.pack_current_a, 4),
        (p.battery_power_kw, 4),
        (p.regen_kw, 4),
    ]
}

/// Append a number with `decimals` places to `out`; `inf` for infinity (a straight's
/// radius).
fn push_num(out: &mut Vec<u8>, v: f64, decimals: usize) {
    use std::io::Write;
    if v.is_infinite() {
        out.extend_from_slice(if v > 0.0 { b"inf" } else { b"-inf" });
    } else if !fixed(out, v, decimals) {
        // Writing to a Vec cannot fail.
        let _ = write!(out, "{v:.decimals$}");
    }
}

/// [`push_num`] into the emptied `buf`.
fn num(buf: &mut Vec<u8>, v: f64, decimals: usize) -> &[u8] {
    buf.clear();
    push_num(buf, v, decimals);
    buf
}

/// The number columns of a velocity CSV row (after element, segment and mode), each with
/// its decimals.
fn number_fields(r: &crate::lap::ElementResult) -> [(f64, usize); 13] {
    [
        (r.x_m, 4),
        (r.y_m, 4),
        (r.distance_m, 4),
        (r.radius_m, 4),
        (r.v_in_mps, 6),
        (r.v_ave_mps, 6),
        (r.v_out_mps, 6),
        (r.time_s, 6),
        (r.a_long_mps2, 6),
        (r.a_lat_mps2, 6),
        (r.force_n, 3),
        (r.power_kw, 4),
        (r.energy_kj, 4),
    ]
}

/// The operating columns after the number columns, as written: gear, motor rpm (with its
/// decimals), limit name, and the two axle loads (with their decimals).
struct OperatingFields {
    gear: usize,
    rpm: (f64, usize),
    limit: &'static str,
    loads: [(f64, usize); 2],
}

fn operating_fields(r: &crate::lap::ElementResult) -> OperatingFields {
    OperatingFields {
        gear: r.gear,
        rpm: (r.motor_rpm, 1),
        limit: r.limit.name(),
        loads: [(r.fz_front_n, 3), (r.fz_rear_n, 3)],
    }
}

/// The velocity CSV of a lap without an accumulator: its six pack cells empty.
pub fn velocity_csv(lap: &Lap) -> Vec<u8> {
    velocity_csv_with(lap, None)
}

/// The velocity CSV of a lap, with the accumulator along it in its six columns where
/// the car has one (`pack`: a row per element, [`crate::stint::Stint::pack`]); without,
/// those cells are empty. Every field is a number or a mode or limit name, so none needs
/// quoting: the rows are written directly.
pub fn velocity_csv_with(lap: &Lap, pack: Option<&[PackRow]>) -> Vec<u8> {
    let mut out = Vec::with_capacity((lap.elements.len() + 1) * 200);
    out.extend_from_slice(VELOCITY_COLUMNS.join(",").as_bytes());
    out.push(b'\n');
    for (i, r) in lap.elements.iter().enumerate() {
        push_digits(&mut out, r.element as u64, 0);
        out.push(b',');
        push_digits(&mut out, r.segment as u64, 0);
        out.push(b',');
        out.extend_from_slice(r.mode.name().as_bytes());
        for (v, decimals) in number_fields(r) {
            out.push(b',');
            push_num(&mut out, v, decimals);
        }
        let OperatingFields {
            gear,
            rpm: (rpm, rpm_decimals),
            limit,
            loads,
        } = operating_fields(r);
        out.push(b',');
        push_digits(&mut out, gear as u64, 0);
        out.push(b',');
        push_num(&mut out, rpm, rpm_decimals);
        out.push(b',');
        out.extend_from_slice(limit.as_bytes());
        for (v, decimals) in loads {
            out.push(b',');
            push_num(&mut out, v, decimals);
        }
        match pack.and_then(|p| p.get(i)) {
            Some(p) => {
                for (v, decimals) in pack_fields(p) {
                    out.push(b',');
                    push_num(&mut out, v, decimals);
                }
                out.push(b',');
                if let Some(c) = p.pack_temperature_c {
                    push_num(&mut out, c, 3);
                }
            }
            None => out.extend_from_slice(b",,,,,,"),
        }
        for (v, decimals) in road_fields(r) {
            out.push(b',');
            push_num(&mut out, v, decimals);
        }
        out.push(b',');
        push_digits(&mut out, u64::from(r.sector) + 1, 0);
        out.push(b'\n');
    }
    out
}

/// Write `v` with `decimals` places exactly as `format!("{v:.decimals$}")` does (the exact
/// binary value rounded half to even, the sign of a negative kept), by integer arithmetic:
/// the standard formatter's exact decimal expansion is 88 % of `lapsim run`'s instructions
/// on a long track. Returns false (writing nothing) outside `|v| < 2⁵² / 10^decimals`.
fn fixed(buf: &mut Vec<u8>, v: f64, decimals: usize) -> bool {
    const POW10: [f64; 10] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];
    let Some(&scale) = POW10.get(decimals) else {
        return false;
    };
    let a = v.abs();
    let p = a * scale;
    if p.is_nan() || p >= 4.503_599_627_370_496e15 {
        return false;
    }
    // The product's rounding error, exactly (10^d is exact, so a·10^d = p + e).
    let e = a.mul_add(scale, -p);
    let floor = p.floor();
    let d = p - floor;
    let whole = floor as u64;
    let odd = whole % 2 == 1;
    let up = d > 0.5 || (d == 0.5 && (e > 0.0 || (e == 0.0 && odd)));
    // Just below a whole number by less than its rounding error still rounds to it.
    let m = whole + u64::from(up);
    if v.is_sign_negative() {
        buf.push(b'-');
    }
    push_digits(buf, m, decimals);
    true
}

/// `m / 10^decimals` in decimal: the digits of `m` from the right, the point `decimals`
/// from the end and at least one digit before it (the standard formatter's machinery was
/// most of the cost of writing a number).
fn push_digits(buf: &mut Vec<u8>, m: u64, decimals: usize) {
    let mut digits = [0u8; 24];
    let (mut at, mut rest) = (digits.len(), m);
    for i in 0.. {
        if i == decimals && decimals > 0 {
            at -= 1;
            digits[at] = b'.';
        }
        at -= 1;
        digits[at] = b'0' + (rest % 10) as u8;
        rest /= 10;
        if rest == 0 && i >= decimals {
            break;
        }
    }
    buf.extend_from_slice(&digits[at..]);
}

/// The processed centre line: one row per point, from the start (a circuit's first point
/// is not repeated), with the distance from the start and the radius there (the radius of
/// the element ending at the point; the start takes the first element's), and the road:
/// the height of the point above the start, and the grade, bank, grip factor and sector
/// (from 1) of the element ending there (the start: the first element's).
pub fn track_csv(track: &Track) -> Vec<u8> {
    let mut w = ::csv::Writer::from_writer(Vec::with_capacity(track.elements.len() * 48));
    let mut buf = Vec::with_capacity(32);
    w.write_record(TRACK_COLUMNS).expect("in-memory CSV");
    let n = track.elements.len();
    let rows = if track.closed { n } else { n + 1 };
    for k in 0..rows {
        let (p, d, e, z) = if k == 0 {
            (track.start, 0.0, &track.elements[0], 0.0)
        } else {
            let e = &track.elements[k - 1];
            (e.end, e.end_distance_m, e, e.road.z_end_m)
        };
        let road = &e.road;
        for (v, decimals) in [
            (p.x, 4),
            (p.y, 4),
            (d, 4),
            (e.radius_m(), 4),
            (z, 4),
            (road.grade_pct(), 4),
            (road.bank_rad().to_degrees(), 4),
            (road.grip_factor(), 4),
        ] {
            w.write_field(num(&mut buf, v, decimals))
                .expect("in-memory CSV");
        }
        w.write_field((road.sector + 1).to_string())
            .expect("in-memory CSV");
        w.write_record(None::<&[u8]>).expect("in-memory CSV");
    }
    w.into_inner().expect("in-memory CSV")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The velocity CSV as the csv crate writes it with the standard formatter (the
    /// implementation before the direct one): an independent writer to compare with.
    fn reference_csv(lap: &Lap, pack: Option<&[PackRow]>) -> Vec<u8> {
        fn num(buf: &mut String, v: f64, decimals: usize) -> &str {
            use std::fmt::Write;
            buf.clear();
            if v.is_infinite() {
                buf.push_str(if v > 0.0 { "inf" } else { "-inf" });
            } else {
                let _ = write!(buf, "{v:.decimals$}");
            }
            buf
        }
        let mut w = ::csv::Writer::from_writer(Vec::with_capacity(lap.elements.len() * 160));
        let mut buf = String::with_capacity(32);
        // Writing to a Vec cannot fail.
        w.write_record(VELOCITY_COLUMNS).expect("in-memory CSV");
        for (i, r) in lap.elements.iter().enumerate() {
            w.write_field(r.element.to_string()).expect("in-memory CSV");
            w.write_field(r.segment.to_string()).expect("in-memory CSV");
            w.write_field(r.mode.name()).expect("in-memory CSV");
            for (v, decimals) in number_fields(r) {
                w.write_field(num(&mut buf, v, decimals))
                    .expect("in-memory CSV");
            }
            let OperatingFields {
                gear,
                rpm: (rpm, rpm_decimals),
                limit,
                loads,
            } = operating_fields(r);
            w.write_field(gear.to_string()).expect("in-memory CSV");
            w.write_field(num(&mut buf, rpm, rpm_decimals))
                .expect("in-memory CSV");
            w.write_field(limit).expect("in-memory CSV");
            for (v, decimals) in loads {
                w.write_field(num(&mut buf, v, decimals))
                    .expect("in-memory CSV");
            }
            match pack.map(|p| &p[i]) {
                Some(p) => {
                    for (v, decimals) in pack_fields(p) {
                        w.write_field(num(&mut buf, v, decimals))
                            .expect("in-memory CSV");
                    }
                    match p.pack_temperature_c {
                        Some(c) => w.write_field(num(&mut buf, c, 3)),
                        None => w.write_field(""),
                    }
                    .expect("in-memory CSV");
                }
                None => {
                    for _ in 0..6 {
                        w.write_field("").expect("in-memory CSV");
                    }
                }
            }
            for (v, decimals) in road_fields(r) {
                w.write_field(num(&mut buf, v, decimals))
                    .expect("in-memory CSV");
            }
            w.write_field((r.sector + 1).to_string())
                .expect("in-memory CSV");
            w.write_record(None::<&[u8]>).expect("in-memory CSV");
        }
        w.into_inner().expect("in-memory CSV")
    }

    #[test]
    fn the_velocity_csv_is_what_the_csv_crate_writes_to_the_byte() {
        let car = crate::car::my20();
        for text in [
            include_str!("../../tracks/autocross.toml"),
            include_str!("../../tracks/skidpad.toml"),
        ] {
            let spec: crate::track::generate::TrackSpec = toml::from_str(text).unwrap();
            let track =
                Track::from_points(&spec.name, &spec.points(0.5).unwrap(), spec.closed).unwrap();
            let lap = crate::simulate(&car, &track, &crate::RunOptions::default()).unwrap();
            assert!(
                velocity_csv(&lap) == reference_csv(&lap, None),
                "{}",
                track.name
            );
        }
    }

    /// The same with an accumulator's columns filled: an electric car's one-lap stint.
    #[test]
    fn the_velocity_csv_with_a_pack_is_what_the_csv_crate_writes_to_the_byte() {
        let mut car: crate::car::CarSpec =
            toml::from_str(include_str!("../../cars/ev_endurance.toml")).unwrap();
        // With the thermal model, so that the temperature's column is filled too.
        car.accumulator.as_mut().unwrap().heat_capacity_j_per_k = Some(40_000.0);
        let spec: crate::track::generate::TrackSpec =
            toml::from_str(include_str!("../../tracks/autocross.toml")).unwrap();
        let track =
            Track::from_points(&spec.name, &spec.points(0.5).unwrap(), spec.closed).unwrap();
        let prepared = crate::prepared::Prepared::new(&track, crate::RunOptions::default());
        let mut ws = crate::solver::Workspace::new();
        let stint = crate::stint::drive(&car, 1, |_, vehicle, entry| {
            prepared.lap_with(&mut ws, vehicle, entry, None)
        })
        .unwrap();
        let pack = Some(stint.pack.as_slice());
        let csv = velocity_csv_with(&stint.lap, pack);
        assert!(csv == reference_csv(&stint.lap, pack));
        // Not an empty cell in it.
        let text = String::from_utf8(csv).unwrap();
        assert!(text
            .lines()
            .skip(1)
            .all(|l| !l.contains(",,") && !l.ends_with(',')));
    }

    /// The fast path writes what the standard formatter writes, on values of every
    /// magnitude, on exact ties (half to even), on values just beside ties, and on signs.
    #[test]
    fn fixed_decimals_are_the_standard_formatters_to_the_byte() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut values = vec![0.0, -0.0, 0.5, 1.5, 2.5, 0.125, 0.375, 1e-9, -1e-9, 123.45];
        for _ in 0..10_000 {
            let mantissa = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let exponent = (next() % 30) as i32 - 12;
            let sign = if next() % 2 == 0 { 1.0 } else { -1.0 };
            values.push(sign * mantissa * 10f64.powi(exponent));
            // Ties k/2^j and their neighbours.
            let tie = (next() % 100_000) as f64 / 2f64.powi((next() % 12) as i32);
            values.extend([tie, f64::from_bits(tie.to_bits() + 1), -tie]);
        }
        let mut buf = Vec::new();
        for v in values {
            for d in [0, 3, 4, 6] {
                let want = format!("{v:.d$}");
                assert_eq!(num(&mut buf, v, d), want.as_bytes(), "{v:e} to {d} places");
            }
        }
    }
}
