//! Command-line interface (binary only): clap definitions and their translation into the
//! library's options. The only module that knows about flags.

use clap::{Parser, Subcommand, ValueEnum};
use lapsim::car::Override;
use lapsim::error::{Error, Result};
use lapsim::input::{GpsOptions, MapOptions, Scale, TrackOptions};
use lapsim::solver::{SolverOptions, Start};
use lapsim::RunOptions;
use std::path::PathBuf;

/// Default car file.
pub const DEFAULT_CAR: &str = "cars/my20.toml";
/// Default track file.
pub const DEFAULT_TRACK: &str = "tracks/fsae_autocross.png";
/// Default endurance course of `lapsim events`.
pub const DEFAULT_ENDURANCE: &str = "tracks/fsae_endurance.toml";
/// Default rules year of `lapsim events`.
pub const DEFAULT_RULES: &str = "rules/fsae-2021.toml";
/// Default field (reference results) of `lapsim events`.
pub const DEFAULT_FIELD: &str = "fields/fsae-michigan-2019.toml";
/// Output folder of `run`, `track` and `compare` when `--out` is not given.
pub const DEFAULT_OUT: &str = "out";
/// Output folder of `events` when `--out` is not given.
pub const DEFAULT_EVENTS_OUT: &str = "out/events";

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
    /// Run a grid of car variants in parallel; one CSV row per case.
    Sweep(SweepArgs),
    /// Print the lap-time change per unit of mass, CdA, ClA, μ, power and gear ratio.
    Sensitivity(SensitivityArgs),
    /// Run regression cases from a file; exit 1 when a lap time moved (for CI).
    Check(CheckArgs),
    /// Import a track and check it: write track.csv (x_m, y_m, distance_m, radius_m and the
    /// road's z_m, grade_pct, bank_deg, grip_factor, sector) and,
    /// for a course map, the extraction plots; print length, layout and tightest radius.
    Track(TrackCmdArgs),
    /// Compare a simulated lap with a logged one: correlation, RMSE, lap times; --fit
    /// calibrates grip and power.
    Compare(CompareArgs),
    /// The five FSAE dynamic events and their points: acceleration, skidpad, autocross,
    /// endurance and efficiency; --vary and --sensitivity give what a change is worth.
    Events(EventsArgs),
    /// The car's g-g-v envelope: write ggv.csv (v_mps, a_y_mps2, a_x_max_mps2,
    /// a_x_min_mps2) and ggv.png (g-g curves at several speeds).
    Ggv(GgvArgs),
}

/// Flags of `lapsim ggv`.
#[derive(Debug, clap::Args)]
pub struct GgvArgs {
    /// Car file (TOML).
    #[arg(long, value_name = "FILE", default_value = DEFAULT_CAR)]
    pub car: PathBuf,
    /// Override a car value by its dotted key (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Flags of `lapsim events`.
#[derive(Debug, clap::Args)]
pub struct EventsArgs {
    /// Car file (TOML).
    #[arg(long, value_name = "FILE", default_value = DEFAULT_CAR)]
    pub car: PathBuf,
    /// Override a car value by its dotted key (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// The autocross course (any track file; a course map reads its NAME.toml sidecar).
    #[arg(long, value_name = "TRACK", default_value = DEFAULT_TRACK)]
    pub autocross: PathBuf,
    /// The endurance course: a circuit.
    #[arg(long, value_name = "TRACK", default_value = DEFAULT_ENDURANCE)]
    pub endurance: PathBuf,
    /// Gaussian smoothing of an imported autocross course, m [default: its sidecar's or
    /// its source's].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub autocross_smoothing: Option<f64>,
    /// Gaussian smoothing of an imported endurance course, m [default: its sidecar's or
    /// its source's].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub endurance_smoothing: Option<f64>,
    /// Endurance laps [default: the whole number nearest the rules' distance].
    #[arg(long, value_name = "N")]
    pub endurance_laps: Option<usize>,
    /// The rules year: event dimensions and scoring formulas.
    #[arg(long, value_name = "FILE.toml", default_value = DEFAULT_RULES)]
    pub rules: PathBuf,
    /// The field: the best times (and efficiency references) points are scored against.
    #[arg(long, value_name = "FILE.toml", default_value = DEFAULT_FIELD)]
    pub field: PathBuf,
    /// Element length, m.
    #[arg(long, value_name = "M", allow_negative_numbers = true, default_value_t = lapsim::DEFAULT_ELEMENT_LENGTH_M)]
    pub element_length: f64,
    /// Distance-step tolerance, m/s.
    #[arg(long, value_name = "MPS", allow_negative_numbers = true, default_value_t = lapsim::solver::DEFAULT_TOLERANCE_MPS)]
    pub tolerance: f64,
    /// Points for each value of a car key: KEY=START:STOP:STEP or KEY=v1,v2,… (repeatable;
    /// a grid, the first outermost).
    #[arg(long, value_name = "KEY=VALUES", conflicts_with_all = ["sensitivity", "energy_budget_kwh"])]
    pub vary: Vec<String>,
    /// Pair the --vary lists instead of running the full grid.
    #[arg(long, requires = "vary")]
    pub zip: bool,
    /// Points per kg, per 0.1 ClA, per 0.1 CdA, per 10 kW and per 0.1 μ (solved to a
    /// tolerance of 1e-6 m/s at least, so that differences are not step noise).
    #[arg(long, conflicts_with = "energy_budget_kwh")]
    pub sensitivity: bool,
    /// Drive endurance within this much energy, kWh (out of the accumulator net of
    /// regeneration for a car with one): the highest flat power limit that fits, and the
    /// energy plan (a power cap and lift-and-coast searched, the faster chosen) with each
    /// one's time, energy, cost per kWh saved and points.
    #[arg(long, value_name = "KWH", allow_negative_numbers = true)]
    pub energy_budget_kwh: Option<f64>,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Where a command writes its files and how it prints its results (`run`, `track`,
/// `compare`, `events`, `ggv`).
#[derive(Debug, clap::Args)]
pub struct OutputArgs {
    /// Folder for the files: run: velocity.csv, summary.json and the plots; track:
    /// track.csv and the plots; compare: the comparison plots; events: events.json and each
    /// event's velocity CSV and plots, not written with --vary or --sensitivity; ggv:
    /// ggv.csv and ggv.png (created if needed) [default: out; for events out/events]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Results format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Do not write the PNG plots.
    #[arg(long)]
    pub no_plots: bool,
}

impl OutputArgs {
    /// `--out`, or the command's `default` folder.
    pub fn out_dir(&self, default: &str) -> PathBuf {
        self.out.clone().unwrap_or_else(|| default.into())
    }
}

/// Flags of `lapsim compare`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// The logged lap: CSV with distance_m and a speed column (speed_mps, speed_kph or
    /// speed_mph), optionally time_s, or a GPS log with a speed column [default: the speed
    /// of a GPS log given as --track].
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Fit grip and power factors that make the simulation match the log.
    #[arg(long)]
    pub fit: bool,
    /// Write the fitted car here (implies --fit).
    #[arg(long, value_name = "FILE.toml")]
    pub fit_save: Option<PathBuf>,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Flags of `lapsim track`.
#[derive(Debug, clap::Args)]
pub struct TrackCmdArgs {
    #[command(flatten)]
    pub track: TrackArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Flags of `lapsim check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The cases: a TOML file of [[case]] tables (paths in it are relative to it).
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Rewrite the expected lap times with the simulated ones.
    #[arg(long)]
    pub update: bool,
    /// Also write a JUnit XML report here.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
}

/// Summary format on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A short readable summary.
    Text,
    /// One JSON object.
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

/// What is simulated: car, overrides, track and the solver's settings.
#[derive(Debug, clap::Args)]
pub struct CaseArgs {
    /// Car file (TOML).
    #[arg(long, value_name = "FILE", default_value = DEFAULT_CAR)]
    pub car: PathBuf,
    /// Override a car value by its dotted key, e.g. mass_kg=250 or aero.cla_m2=3.4
    /// (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    #[command(flatten)]
    pub track: TrackArgs,
    /// Distance-step tolerance, m/s.
    #[arg(long, value_name = "MPS", allow_negative_numbers = true, default_value_t = lapsim::solver::DEFAULT_TOLERANCE_MPS)]
    pub tolerance: f64,
    /// Standing or flying start [default: standing on an open track, flying on a circuit].
    #[arg(long, value_enum)]
    pub start: Option<StartArg>,
}

/// Which track, and how to read it (shared by every command that loads one).
#[derive(Debug, clap::Args)]
pub struct TrackArgs {
    /// Track file: a course map (.png, with its NAME.toml sidecar), a generated track
    /// (.toml), a GPS log, XY centre line, curvature or segment table, or cone map (.csv).
    #[arg(long, value_name = "FILE", default_value = DEFAULT_TRACK)]
    pub track: PathBuf,
    /// Element length, m.
    #[arg(long, value_name = "M", allow_negative_numbers = true, default_value_t = lapsim::DEFAULT_ELEMENT_LENGTH_M)]
    pub element_length: f64,
    /// Smoothing of an imported centre line: `auto` (estimate the noise and fit a line
    /// that keeps corners) or a Gaussian width in m (0 for none) [default: the sidecar's,
    /// else auto].
    #[arg(
        long,
        value_name = "auto|M",
        value_parser = parse_smoothing,
        allow_negative_numbers = true,
        help_heading = "Track import"
    )]
    pub smoothing: Option<SmoothingArg>,
    /// The track is a circuit (where the source cannot tell).
    #[arg(long, conflicts_with = "open", help_heading = "Track import")]
    pub closed: bool,
    /// The track is an open course.
    #[arg(long, help_heading = "Track import")]
    pub open: bool,
    /// Drive the line the other way.
    #[arg(long, help_heading = "Track import")]
    pub reverse: bool,
    /// Course maps: the line's colour.
    #[arg(long, value_name = "#RRGGBB", value_parser = parse_colour, help_heading = "Track import")]
    pub track_color: Option<[u8; 3]>,
    /// Course maps: RGB distance counted as the line's colour [default: 100].
    #[arg(
        long,
        value_name = "D",
        allow_negative_numbers = true,
        help_heading = "Track import"
    )]
    pub color_tolerance: Option<f64>,
    /// Course maps: metres per pixel.
    #[arg(
        long,
        value_name = "M_PER_PX",
        allow_negative_numbers = true,
        conflicts_with = "track_length",
        help_heading = "Track import"
    )]
    pub scale: Option<f64>,
    /// Course maps: scale so the centre line has this length, m.
    #[arg(
        long,
        value_name = "M",
        allow_negative_numbers = true,
        help_heading = "Track import"
    )]
    pub track_length: Option<f64>,
    /// Course maps: start at the line's point nearest this pixel (x right, y down).
    #[arg(long, value_name = "X,Y", value_parser = parse_pixel, allow_hyphen_values = true, help_heading = "Track import")]
    pub start_px: Option<[f64; 2]>,
    /// GPS logs: the latitude column's name.
    #[arg(long, value_name = "NAME", help_heading = "Track import")]
    pub lat_col: Option<String>,
    /// GPS logs: the longitude column's name.
    #[arg(long, value_name = "NAME", help_heading = "Track import")]
    pub lon_col: Option<String>,
    /// GPS logs: which lap, from 1; logs without positions: the logger's lap N of its lap
    /// column [default: the first complete lap].
    #[arg(long, value_name = "N", help_heading = "Track import")]
    pub lap: Option<usize>,
    /// Sectors by distance: where each begins, m along the track, increasing and within
    /// the lap, e.g. 0,300,600 (a first sector from 0 is implied); replaces the track's own.
    #[arg(
        long,
        value_name = "M,M,…",
        allow_hyphen_values = true,
        help_heading = "Track import"
    )]
    pub sectors: Option<String>,
}

/// `--smoothing`: the estimator, or a Gaussian width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SmoothingArg {
    /// `auto`.
    Auto,
    /// A Gaussian width, m.
    Metres(f64),
}

fn parse_smoothing(text: &str) -> std::result::Result<SmoothingArg, String> {
    if text.trim().eq_ignore_ascii_case("auto") {
        return Ok(SmoothingArg::Auto);
    }
    text.trim()
        .parse::<f64>()
        .map(SmoothingArg::Metres)
        .map_err(|_| format!("expected `auto` or a width in m, e.g. 2 (got '{text}')"))
}

fn parse_colour(text: &str) -> std::result::Result<[u8; 3], String> {
    lapsim::input::sidecar::parse_colour(text)
        .ok_or_else(|| format!("expected a colour as '#RRGGBB' (got '{text}')"))
}

fn parse_pixel(text: &str) -> std::result::Result<[f64; 2], String> {
    let bad = || format!("expected a pixel as X,Y, e.g. 120,340 (got '{text}')");
    let (x, y) = text.split_once(',').ok_or_else(bad)?;
    let x: f64 = x.trim().parse().map_err(|_| bad())?;
    let y: f64 = y.trim().parse().map_err(|_| bad())?;
    if x.is_finite() && y.is_finite() {
        Ok([x, y])
    } else {
        Err(bad())
    }
}

/// `--element-length`, checked ([`lapsim::ELEMENT_LENGTH_RANGE_M`]).
pub fn check_element_length(l: f64) -> Result<f64> {
    lapsim::check_element_length(l).map_err(|message| Error::Usage {
        flag: "element-length",
        message,
    })
}

impl TrackArgs {
    /// `--sectors` as distances, m (`None` without the flag); a list that is not numbers
    /// is refused naming the flag.
    pub fn sector_starts(&self) -> Result<Option<Vec<f64>>> {
        let Some(text) = &self.sectors else {
            return Ok(None);
        };
        let bad = |what: &str| {
            Error::Usage {
            flag: "sectors",
            message: format!(
                "expected distances in m along the track separated by commas, e.g. 0,300,600 (got {what})"
            ),
        }
        };
        text.split(',')
            .map(|p| {
                let p = p.trim();
                match p.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(bad(&format!("'{p}' in '{text}'"))),
                }
            })
            .collect::<Result<Vec<f64>>>()
            .map(Some)
    }

    /// `track` with the `--sectors` lines set (as loaded without the flag); distances
    /// that do not fit the track are refused naming the flag.
    pub fn with_sectors(&self, track: lapsim::track::Track) -> Result<lapsim::track::Track> {
        match self.sector_starts()? {
            None => Ok(track),
            Some(starts) => track
                .with_sector_starts(&starts)
                .map_err(|message| Error::Usage {
                    flag: "sectors",
                    message,
                }),
        }
    }

    /// Track-loading options, checked.
    pub fn options(&self) -> Result<TrackOptions> {
        let l = check_element_length(self.element_length)?;
        let usage = |flag: &'static str| move |message: String| Error::Usage { flag, message };
        let scale = match (self.scale, self.track_length) {
            (Some(m), _) => Some(Scale::metres_per_pixel(m).map_err(usage("scale"))?),
            (None, Some(l)) => Some(Scale::track_length(l).map_err(usage("track-length"))?),
            (None, None) => None,
        };
        if let Some(t) = self.color_tolerance {
            lapsim::input::tracks::check_color_tolerance(t).map_err(usage("color-tolerance"))?;
        }
        if self.lap == Some(0) {
            return Err(Error::Usage {
                flag: "lap",
                message: "laps count from 1".into(),
            });
        }
        Ok(TrackOptions {
            element_length_m: l,
            smoothing_m: match self.smoothing {
                Some(SmoothingArg::Metres(m)) => Some(m),
                Some(SmoothingArg::Auto) | None => None,
            },
            closed: match (self.closed, self.open) {
                (true, _) => Some(true),
                (_, true) => Some(false),
                _ => None,
            },
            reverse: self.reverse.then_some(true),
            map: MapOptions {
                track_color: self.track_color,
                color_tolerance: self.color_tolerance,
                scale,
                start_px: self.start_px,
            },
            gps: GpsOptions {
                lat_col: self.lat_col.clone(),
                lon_col: self.lon_col.clone(),
                lap: self.lap,
            },
        })
    }
}

/// Flags of `lapsim run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    #[command(flatten)]
    pub output: OutputArgs,
    /// A logged lap to overlay on the velocity plots: CSV with distance_m and a speed
    /// column (speed_mps, speed_kph or speed_mph), optionally time_s.
    #[arg(long, value_name = "FILE", conflicts_with = "no_plots")]
    pub log: Option<PathBuf>,
    /// Halve the element length (and tighten the step tolerance to match) until the
    /// estimated discretisation error of the lap time is below S seconds.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub lap_tolerance: Option<f64>,
    /// The rules year whose CO2 factors an engine car's fuel is converted with.
    #[arg(long, value_name = "FILE.toml", default_value = DEFAULT_RULES)]
    pub rules: PathBuf,
}

/// Flags of `lapsim sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// A key and its values: KEY=START:STOP:STEP (STOP inclusive) or KEY=v1,v2,v3
    /// (repeatable; the first is the outermost loop of the grid).
    #[arg(long, value_name = "KEY=VALUES", required = true)]
    pub vary: Vec<String>,
    /// Pair the lists (all of one length) instead of running the full grid.
    #[arg(long)]
    pub zip: bool,
    /// Write the CSV here instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Skip the cases already in --output and append the rest.
    #[arg(long, requires = "output")]
    pub resume: bool,
    /// Run only the K-th of N contiguous slices of the grid, e.g. 2/8.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
}

/// Flags of `lapsim sensitivity`.
#[derive(Debug, clap::Args)]
pub struct SensitivityArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Parameter to probe instead of the default six: a number key of the car file,
    /// optionally with its step, e.g. chassis.cg_height_m or chassis.cg_height_m=0.01
    /// (repeatable; the step defaults to 1 % of the value, or 0.01 where it is 0).
    #[arg(long = "param", value_name = "KEY[=STEP]")]
    pub params: Vec<String>,
    /// Table format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

impl CaseArgs {
    /// Simulation options for a track that is `closed` or not, checked.
    pub fn run_options(&self, closed: bool) -> Result<RunOptions> {
        let start = match self.start {
            Some(StartArg::Standing) => Start::Standing,
            Some(StartArg::Flying) => Start::Flying,
            None if closed => Start::Flying,
            None => Start::Standing,
        };
        let solver = SolverOptions {
            tolerance_mps: self.tolerance,
            start,
        };
        solver.validate()?;
        Ok(RunOptions {
            solver,
            ..RunOptions::default()
        })
    }

    /// The `--set` overrides, parsed.
    pub fn overrides(&self) -> Result<Vec<Override>> {
        lapsim::input::overrides::parse_set(&self.set)
    }
}

/// Parse `K/N`.
pub fn parse_shard(text: &str) -> Result<(usize, usize)> {
    let bad = || Error::Usage {
        flag: "shard",
        message: format!("expected K/N, e.g. 2/8 (got `{text}`)"),
    };
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    Ok((
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    ))
}
