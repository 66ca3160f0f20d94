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
//! Around the pipeline, also pure: [`sweep`] (car variants for "what is a kilogram
//! worth"), [`compare`] (a simulated lap against a logged one, and fitting grip and power
//! to it) and [`check`] (lap-time regression verdicts for CI).
//!
//! # Example
//! ```
//! use lapsim::{car::CarSpec, track::{generate::TrackSpec, Track}, RunOptions};
//!
//! let car: CarSpec = toml::from_str(include_str!("../cars/my20.toml")).unwrap();
//! let spec: TrackSpec = toml::from_str(include_str!("../tracks/skidpad.toml")).unwrap();
//! let track = Track::from_points(&spec.name, &spec.points(0.5).unwrap(), spec.closed).unwrap();
//! let lap = lapsim::simulate(&car, &track, &RunOptions::default()).unwrap();
//! assert!(lap.summary.lap_time_s > 0.0);
//! ```
#![deny(missing_docs)]

pub mod car;
pub mod check;
pub mod compare;
pub mod error;
pub mod events;
pub mod input;
pub mod lap;
pub mod logged;
pub mod output;
pub mod segment;
pub mod solver;
pub mod sweep;
pub mod track;
pub mod vehicle;
pub mod vision;

pub use error::{Error, Result};

use car::CarSpec;
use lap::Lap;
use segment::SegmentOptions;
use solver::SolverOptions;
use track::Track;
use vehicle::PointMass;

/// Default element length, m (MODEL.md §2).
pub const DEFAULT_ELEMENT_LENGTH_M: f64 = 0.5;

/// Options of a simulation, from segmenter to solver.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// Segmenter settings.
    pub segment: SegmentOptions,
    /// Solver settings.
    pub solver: SolverOptions,
}

/// Simulate one lap of `car` on `track` with the point-mass model: segmenter, driver
/// vision, solver, lap assembly. The car must be valid ([`CarSpec::validate`]).
pub fn simulate(car: &CarSpec, track: &Track, opts: &RunOptions) -> Result<Lap> {
    simulate_with(&PointMass::new(car), track, opts)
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
/// bandwidth), times [`track::source::GEOMETRY_ERROR_FACTOR`]. One extra solve; `None`
/// when there is no such track (an exact source, an explicit `--smoothing`) or it cannot
/// be driven.
pub fn geometry_error_s(
    car: &CarSpec,
    fit: &track::source::GeometryFit,
    lap_time_s: f64,
    opts: &RunOptions,
) -> Option<f64> {
    let lap = simulate(car, fit.wider.as_ref()?, opts).ok()?;
    Some((lap.summary.lap_time_s - lap_time_s).abs() * track::source::GEOMETRY_ERROR_FACTOR)
}
