//! Command-line interface (binary only): clap definitions and their translation into the
//! library's options. The only module that knows about flags.

use clap::{Parser, Subcommand, ValueEnum};
use lapsim::error::{Error, Result};
use lapsim::input::TrackOptions;
use lapsim::solver::{SolverOptions, Start};
use lapsim::RunOptions;
use std::path::PathBuf;

/// Default car file.
pub const DEFAULT_CAR: &str = "cars/my20.toml";
/// Default track file.
pub const DEFAULT_TRACK: &str = "tracks/autocross.toml";

/// Lap-time simulator for Formula SAE cars.
#[derive(Debug, Parser)]
#[command(name = "lapsim", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one lap: print a summary, write velocity.csv, summary.json and plots.
    Run(RunArgs),
}

/// Summary format on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A short readable summary.
    Text,
    /// One JSON object (the same as summary.json).
    Json,
}

/// How the lap begins.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StartArg {
    /// From rest.
    Standing,
    /// Already moving (on a circuit: the same speed at both ends of the lap).
    Flying,
}

/// Flags of `lapsim run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Car file (TOML).
    #[arg(long, value_name = "FILE", default_value = DEFAULT_CAR)]
    pub car: PathBuf,
    /// Track file: a generated track (.toml).
    #[arg(long, value_name = "FILE", default_value = DEFAULT_TRACK)]
    pub track: PathBuf,
    /// Folder for velocity.csv, summary.json and the plots (created if needed).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Summary format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Distance-step tolerance, m/s.
    #[arg(long, value_name = "MPS", default_value_t = lapsim::solver::DEFAULT_TOLERANCE_MPS)]
    pub tolerance: f64,
    /// Element length, m.
    #[arg(long, value_name = "M", default_value_t = lapsim::DEFAULT_ELEMENT_LENGTH_M)]
    pub element_length: f64,
    /// Standing or flying start [default: standing on an open track, flying on a circuit].
    #[arg(long, value_enum)]
    pub start: Option<StartArg>,
    /// Do not write the PNG plots.
    #[arg(long)]
    pub no_plots: bool,
}

impl RunArgs {
    /// Track-loading options, checked.
    pub fn track_options(&self) -> Result<TrackOptions> {
        let l = self.element_length;
        if !(l.is_finite() && (0.01..=50.0).contains(&l)) {
            return Err(Error::Usage {
                flag: "element-length",
                message: format!("must be between 0.01 and 50 m (got {l})"),
            });
        }
        Ok(TrackOptions {
            element_length_m: l,
        })
    }

    /// Simulation options for a track that is `closed` or not, checked.
    pub fn run_options(&self, closed: bool) -> Result<RunOptions> {
        let tol = self.tolerance;
        let start = match self.start {
            Some(StartArg::Standing) => Start::Standing,
            Some(StartArg::Flying) => Start::Flying,
            None if closed => Start::Flying,
            None => Start::Standing,
        };
        let solver = SolverOptions {
            tolerance_mps: tol,
            start,
        };
        solver.validate()?;
        Ok(RunOptions {
            solver,
            ..RunOptions::default()
        })
    }
}
