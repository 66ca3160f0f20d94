//! `lapsim`: a lap-time simulator for Formula SAE cars.
//!
//! The pipeline follows the thesis it comes from (MIT, 2020; see `MODEL.md` in the
//! project's notes and the README) stage by stage:
//!
//! ```text
//! input (car TOML, track file) → track (points → elements) → segment (one turn each)
//!   → vision (apex of each turn) → solver (start / backward / forward / backward-only)
//!   → lap (per-element results, summary) → output (CSV, JSON)
//! ```
//!
//! The stages from `track` to `lap` are pure: no files, no printing. The vehicle model
//! sits behind [`vehicle::VehicleModel`], so another model drops in without touching the
//! solver.
//!
//! Around the pipeline, also pure: [`car::params`] (every car parameter with its unit,
//! range and accessors), [`prepared`] (a course segmented once, solved for many cars),
//! [`sweep`] (the grid of car variants for "what is a kilogram worth"), [`sensitivity`]
//! (central differences per parameter), [`compare`] (a simulated lap against a logged one,
//! and fitting grip and power to it), [`check`] (lap-time regression verdicts for CI) and
//! [`stint`] (an electric car's laps one after another, its accumulator's state carried
//! from lap to lap; [`events::strategy`] drives endurance to an energy budget).
//!
//! # Example
//! ```
//! use lapsim::{car::CarSpec, track::{generate::TrackSpec, Track}, RunOptions};
//!
//! let car: CarSpec = toml::from_str(include_str!("../cars/my20.toml")).unwrap();
//! let spec: TrackSpec = toml::from_str(include_str!("../tracks/skidpad.toml")).unwrap();
//! let track = spec.track(0.5).unwrap();
//! let lap = lapsim::simulate(&car, &track, &RunOptions::default()).unwrap();
//! assert!(lap.summary.lap_time_s > 0.0);
//! ```
#![deny(missing_docs)]

pub mod car;
pub mod check;
pub mod compare;
pub mod energy;
pub mod error;
pub mod events;
pub mod input;
pub mod lap;
pub mod logged;
pub mod output;
pub mod prepared;
pub mod segment;
pub mod sensitivity;
pub mod solver;
pub mod stint;
pub mod sweep;
pub mod track;
pub mod vehicle;
pub mod vision;

pub use error::{Error, RasterError, Result};

use car::CarSpec;
use lap::Lap;
use segment::SegmentOptions;
use solver::SolverOptions;
use track::Track;
use vehicle::Vehicle;

/// Default element length, m (MODEL.md §2).
pub const DEFAULT_ELEMENT_LENGTH_M: f64 = 0.5;

/// The element lengths a track may be cut into, m (`--element-length`, a check case's
/// `element_length_m`).
pub const ELEMENT_LENGTH_RANGE_M: car::params::Range = car::params::Range::Between(0.01, 50.0);

/// `element_length_m` if it is in [`ELEMENT_LENGTH_RANGE_M`]; otherwise what was expected.
pub fn check_element_length(element_length_m: f64) -> std::result::Result<f64, String> {
    let range = ELEMENT_LENGTH_RANGE_M;
    if range.contains(element_length_m) {
        Ok(element_length_m)
    } else {
        Err(format!(
            "must be {} (got {element_length_m})",
            range.expected("m")
        ))
    }
}

/// Options of a simulation, from segmenter to solver.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// Segmenter settings.
    pub segment: SegmentOptions,
    /// Solver settings.
    pub solver: SolverOptions,
}

/// Simulate one lap of `car` on `track` with its model ([`Vehicle::new`]: the single mass
/// when the car is one, the axle model otherwise): segmenter, driver vision, solver, lap
/// assembly. The car must be valid ([`CarSpec::validate`]).
pub fn simulate(car: &CarSpec, track: &Track, opts: &RunOptions) -> Result<Lap> {
    with_vehicle!(&Vehicle::new(car), |v| simulate_with(v, track, opts))
}

/// The estimated discretisation error of a lap time at `track`'s element length and the
/// solver's step tolerance, s (MODEL.md §3). Two parts, added:
/// - elements: the gap to the same lap on elements twice as long ([`Track::coarsened`]),
///   which bounds the finer lap's error when the lap time converges as the element length
///   or faster (on exact geometry it converges as its square, so this overstates it about
///   three times);
/// - steps: each element's speed is within the tolerance δv of its exact value, so its time
///   is within δv / v of it: Σ dt · δv / v_ave over the lap.
///
/// `lap` is the lap already solved on `track` with `opts`.
pub fn lap_time_error_s<V: vehicle::VehicleModel + ?Sized>(
    vehicle: &V,
    track: &Track,
    opts: &RunOptions,
    lap: &Lap,
) -> Result<f64> {
    let coarse = track.coarsened();
    let mut segments = segment::split(&coarse, &opts.segment);
    vision::mark_apexes(&coarse, &mut segments);
    let profile = solver::solve(&coarse, &segments, vehicle, &opts.solver)?;
    let coarse_s: f64 = coarse
        .elements
        .iter()
        .zip(profile.v_mps.windows(2))
        .map(|(e, v)| 2.0 * e.length_m / (v[0] + v[1]))
        .sum();
    let steps_s: f64 = track
        .elements
        .iter()
        .zip(&lap.elements)
        .map(|(e, r)| e.length_m * opts.solver.tolerance_mps / (r.v_ave_mps * r.v_ave_mps))
        .sum();
    Ok((coarse_s - lap.summary.lap_time_s).abs() + steps_s)
}

/// [`simulate`] with any vehicle model.
pub fn simulate_with<V: vehicle::VehicleModel + ?Sized>(
    vehicle: &V,
    track: &Track,
    opts: &RunOptions,
) -> Result<Lap> {
    let mut segments = segment::split(track, &opts.segment);
    vision::mark_apexes(track, &mut segments);
    let profile = solver::solve(track, &segments, vehicle, &opts.solver)?;
    Lap::new(track, segments, &profile, vehicle).computed()
}

/// How far the lap time of `lap_time_s` on `fit`'s track could move from the geometry's
/// uncertainty, s: the change of lap time on the track fitted at the wide end of the
/// estimator's plausible range ([`track::source::GeometryFit::wider`], √2 times its
/// bandwidth; a course map's line at 1.12 times its blur), times the fit's
/// [`track::source::GeometryFit::error_factor`], and never under the fit's
/// [`track::source::GeometryFit::error_floor`] of the lap. One extra solve; `None`
/// when there is no such track (an exact source, an explicit `--smoothing`) or it cannot
/// be driven.
pub fn geometry_error_s(
    car: &CarSpec,
    fit: &track::source::GeometryFit,
    lap_time_s: f64,
    opts: &RunOptions,
) -> Option<f64> {
    let lap = simulate(car, fit.wider.as_ref()?, opts).ok()?;
    Some(
        ((lap.summary.lap_time_s - lap_time_s).abs() * fit.error_factor)
            .max(lap_time_s * fit.error_floor),
    )
}
