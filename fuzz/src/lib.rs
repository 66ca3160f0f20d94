//! What every fuzz target shares: the invariant a run must hold, the shipped car and a
//! short test track, and a reader that turns the fuzzer's bytes into values.
//!
//! The invariant: no panic, no hang, no abort; every failure is an `Err(lapsim::Error)`
//! that is not [`Error::Internal`] (a solver invariant that did not hold is a bug, never
//! bad input); and a solved lap has finite, non-negative speeds and a finite, positive
//! lap time.

use lapsim::car::CarSpec;
use lapsim::lap::Lap;
use lapsim::solver::{SolverOptions, Start};
use lapsim::track::source::{self, Geometry, Processing, Smoothing, TrackSource};
use lapsim::track::Track;
use lapsim::{Error, RunOptions};
use nalgebra::Point2;

/// The shipped thesis car.
pub fn my20() -> CarSpec {
    lapsim::input::car_toml::parse_car("my20.toml".as_ref(), include_str!("../../cars/my20.toml"))
        .expect("the shipped car is valid")
}

/// A short open track (straight, hairpin, straight) and a small circuit, both built from
/// the library's own pieces, for targets that fuzz the car.
pub fn test_tracks() -> [Track; 2] {
    let build = |text: &str| {
        lapsim::input::track_toml::parse(
            "test.toml".as_ref(),
            text,
            &lapsim::input::TrackOptions::default(),
        )
        .expect("the test track builds")
    };
    [
        build(
            "name = \"hairpin\"\n[[piece]]\nkind = \"straight\"\nlength_m = 30.0\n\
             [[piece]]\nkind = \"arc\"\nradius_m = 8.0\nangle_deg = 180.0\nturn = \"left\"\n\
             [[piece]]\nkind = \"straight\"\nlength_m = 20.0\n",
        ),
        build(
            "name = \"ring\"\nclosed = true\n[[piece]]\nkind = \"arc\"\nradius_m = 12.0\n\
             angle_deg = 360.0\nturn = \"right\"\n",
        ),
    ]
}

/// Panic on a bug: an internal error, or a solved lap that is not physical.
pub fn check(result: lapsim::Result<Lap>) {
    match result {
        Ok(lap) => check_lap(&lap),
        Err(e) => check_error(&e),
    }
}

/// An error is fine unless it is [`Error::Internal`].
pub fn check_error(e: &Error) {
    assert!(!matches!(e, Error::Internal { .. }), "internal error: {e}");
    // The message must be printable (the binary prints every error).
    let _ = e.to_string();
}

/// Speeds finite and ≥ 0, lap time finite and > 0.
pub fn check_lap(lap: &Lap) {
    let t = lap.summary.lap_time_s;
    assert!(t.is_finite() && t > 0.0, "lap time {t}");
    for r in &lap.elements {
        for v in [r.v_in_mps, r.v_ave_mps, r.v_out_mps] {
            assert!(
                v.is_finite() && v >= 0.0,
                "element {}: speed {v}",
                r.element
            );
        }
        assert!(
            r.time_s.is_finite(),
            "element {}: time {}",
            r.element,
            r.time_s
        );
    }
}

/// Solve `track` with `car` from a standing and a flying start, checking each (tracks
/// over [`MAX_LENGTH_M`] are skipped).
pub fn solve_both(car: &CarSpec, track: &Track) {
    if track.length_m() > MAX_LENGTH_M {
        return;
    }
    for start in [Start::Standing, Start::Flying] {
        let opts = RunOptions {
            solver: SolverOptions {
                start,
                ..Default::default()
            },
            ..Default::default()
        };
        check(lapsim::simulate(car, track, &opts));
    }
}

/// Longest track the targets build and solve, m (six autocrosses). Longer ones are
/// valid input (up to 2 500 km) but take up to seconds under the sanitiser, time the fuzzer spends better on
/// many small inputs; they are skipped, not failed. (Solve time is linear in length.)
pub const MAX_LENGTH_M: f64 = 5_000.0;

/// Whether a point list is a valid track longer than [`MAX_LENGTH_M`] (a list with a
/// non-finite or far-away point is not skipped: the builder must refuse it).
pub fn too_long(points: &[Point2<f64>], closed: bool) -> bool {
    let length_m = lapsim::track::resample::length_m(points, closed);
    let in_range = points
        .iter()
        .all(|p| p.x.abs().max(p.y.abs()) <= lapsim::track::MAX_COORDINATE_M);
    in_range && length_m > MAX_LENGTH_M
}

/// Build a source as the binary does and, if it builds, solve it with the shipped car.
pub fn build_and_solve(source: TrackSource, processing: &Processing) {
    if let Geometry::Points(points) = &source.geometry {
        if too_long(points, true) {
            return;
        }
    }
    match source::build(source, processing) {
        Ok(built) => solve_both(&my20(), &built.track),
        Err(e) => check_error(&e),
    }
}

/// Reads values off the front of the fuzzer's bytes; zeros once they run out.
pub struct Bytes<'a> {
    data: &'a [u8],
}

impl<'a> Bytes<'a> {
    /// Read from `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data }
    }

    /// Whether nothing is left.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The next `n` bytes (fewer at the end).
    pub fn take(&mut self, n: usize) -> &'a [u8] {
        let (head, tail) = self.data.split_at(n.min(self.data.len()));
        self.data = tail;
        head
    }

    /// The next byte.
    pub fn u8(&mut self) -> u8 {
        self.take(1).first().copied().unwrap_or(0)
    }

    /// The next two bytes, little-endian.
    pub fn u16(&mut self) -> u16 {
        u16::from(self.u8()) | (u16::from(self.u8()) << 8)
    }

    /// The next two bytes as a signed number.
    pub fn i16(&mut self) -> i16 {
        self.u16() as i16
    }

    /// The next eight bytes as an f64's bits (any value: NaN, ±inf, subnormals).
    pub fn f64_bits(&mut self) -> f64 {
        let mut b = [0u8; 8];
        let head = self.take(8);
        b[..head.len()].copy_from_slice(head);
        f64::from_le_bytes(b)
    }

    /// Everything left.
    pub fn rest(&mut self) -> &'a [u8] {
        self.take(self.data.len())
    }
}

/// `Some(true)`, `Some(false)` or `None` from a byte, as the `--closed`/`--open` flags.
pub fn closed_flag(b: u8) -> Option<bool> {
    match b % 3 {
        0 => None,
        1 => Some(true),
        _ => Some(false),
    }
}

/// One of a few element lengths and smoothings the binary accepts (auto, none, or a
/// Gaussian width).
pub fn processing(b: &mut Bytes) -> Processing {
    let element_length_m = [0.5, 0.25, 1.0, 2.0][usize::from(b.u8() % 4)];
    let smoothing = match [-1.0, 0.0, 1.0, 2.0, 0.3, 10.0][usize::from(b.u8() % 6)] {
        s if s < 0.0 => Smoothing::Auto,
        sigma_m => Smoothing::Gaussian { sigma_m },
    };
    Processing {
        element_length_m,
        smoothing,
        closed: closed_flag(b.u8()),
    }
}
