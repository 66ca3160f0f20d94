//! The one error type of `lapsim`.
//!
//! Every message names what failed and where: the file, the key or line, and what was
//! expected, on one line, so a shell script or a CI log shows the cause at a glance.
//! [`Error::exit_code`] maps bad input to exit code 2 and everything else to 1.

use std::path::PathBuf;

/// Shorthand for results carrying [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in `lapsim`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {action}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done ("cannot read", "cannot create folder", ...).
        action: &'static str,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// A file is not valid for its format (TOML syntax, an unknown key, a wrong type).
    #[error("{path}:{}{message}", line.map(|l| format!(" line {l}: ")).unwrap_or_else(|| " ".into()))]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line, where the parser gives one.
        line: Option<usize>,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A file whose text a parser refused at a known place (TOML syntax, a wrong type, an
    /// unknown key).
    #[error("{path}: line {line}, column {column}: {message}", path = path.display())]
    ParseAt {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column (in characters).
        column: usize,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A value parsed but is physically or logically impossible.
    #[error("{path}:{} key `{key}`: {message}", line.map(|l| format!(" line {l}:")).unwrap_or_default())]
    InvalidValue {
        /// The file.
        path: PathBuf,
        /// Dotted key, e.g. `powertrain.efficiency`.
        key: String,
        /// 1-based line of the key, where it could be found.
        line: Option<usize>,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A Pacejka `.tir` tyre file that cannot give its peak friction: the file, the line
    /// at fault where there is one, and the coefficient missing or wrong.
    #[error("{}:{} {message}", path.display(), line.map(|l| format!(" line {l}:")).unwrap_or_default())]
    TireFile {
        /// The `.tir` file.
        path: PathBuf,
        /// 1-based line, where one line is at fault.
        line: Option<usize>,
        /// What is missing or wrong, naming the coefficient.
        message: String,
    },
    /// An output folder that is a file.
    #[error("{}: exists and is not a folder", path.display())]
    NotAFolder {
        /// The path.
        path: PathBuf,
    },
    /// A track that cannot be simulated (too short, folded back, not closing, ...).
    #[error("{source_name}: {message}")]
    Track {
        /// The track's file (or name for tracks built in code).
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// A command-line value that is out of range.
    #[error("--{flag}: {message}")]
    Usage {
        /// The flag without its dashes.
        flag: &'static str,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A car setting that cannot be made (a sweep's case, an events variant): the setting
    /// and why. Settings the user typed are [`Error::Usage`] of their flag instead.
    #[error(transparent)]
    Setting(#[from] crate::car::SettingError),
    /// The car cannot complete the lap (no drive force, a corner it cannot take at any speed).
    #[error("the car cannot complete the lap: {message}")]
    Unfinishable {
        /// Where and why.
        message: String,
    },
    /// An electric car's accumulator runs out: in which lap (from 1), how far into it, m,
    /// and how far into the run, km.
    #[error("the car cannot finish: its accumulator is empty in lap {lap} at {at_m:.0} m ({driven_km:.2} km driven)")]
    AccumulatorEmpty {
        /// The lap, from 1.
        lap: usize,
        /// Distance into the lap, m.
        at_m: f64,
        /// Distance into the run, km.
        driven_km: f64,
    },
    /// An electric car's accumulator reaches its temperature limit (its thermal model):
    /// in which lap (from 1), how far into it, m, how far into the run, km, and the limit.
    #[error("the car cannot finish: its accumulator reaches its {max_c} °C limit in lap {lap} at {at_m:.0} m ({driven_km:.2} km driven)")]
    AccumulatorHot {
        /// The lap, from 1.
        lap: usize,
        /// Distance into the lap, m.
        at_m: f64,
        /// Distance into the run, km.
        driven_km: f64,
        /// The limit, °C.
        max_c: f64,
    },
    /// A lap that cannot be driven or computed, with the car and track it was run on.
    #[error("{car} on {track}: {source}", car = car.display(), track = track.display())]
    Lap {
        /// The car file.
        car: PathBuf,
        /// The track file.
        track: PathBuf,
        /// Why ([`Error::Unfinishable`], usually).
        source: Box<Error>,
    },
    /// An event of `lapsim events` that cannot be driven: which event, on which course.
    #[error("{event} on {course}: {source}")]
    Event {
        /// The event's name.
        event: &'static str,
        /// The course's name.
        course: String,
        /// Why ([`Error::Unfinishable`], usually).
        source: Box<Error>,
    },
    /// A bug: an invariant of the solver did not hold. Never caused by input alone.
    #[error("internal error (please report): {message}")]
    Internal {
        /// What did not hold.
        message: String,
    },
}

impl Error {
    /// Process exit code: 2 for bad input or usage, 1 for anything else.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Internal { .. } => 1,
            Error::Lap { source, .. } | Error::Event { source, .. } => source.exit_code(),
            _ => 2,
        }
    }
}

/// Why a course map's image holds no usable line ([`crate::track::raster::extract`]); the
/// importer reports it as [`Error::Track`] naming the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RasterError {
    /// No pixels at all.
    #[error("the image is empty")]
    Empty,
    /// More pixels than the extraction takes.
    #[error(
        "the image has {} pixels, more than the limit of {}",
        crate::track::raster::grouped(*pixels),
        crate::track::raster::grouped(*limit)
    )]
    TooLarge {
        /// Width × height.
        pixels: usize,
        /// The limit, [`crate::track::raster::MAX_PIXELS`].
        limit: usize,
    },
    /// The pixel buffer is shorter than width × height × 4.
    #[error("the image buffer has {bytes} bytes, a {width}×{height} RGBA image needs {needed}")]
    ShortBuffer {
        /// Bytes given.
        bytes: usize,
        /// Width, px.
        width: usize,
        /// Height, px.
        height: usize,
        /// Bytes needed.
        needed: usize,
    },
    /// No pixel is near the track colour.
    #[error(
        "no pixel is within {tolerance} of {}; {common}",
        crate::track::raster::hex(*colour)
    )]
    NoTrackColour {
        /// The colour asked for.
        colour: [u8; 3],
        /// RGB distance allowed.
        tolerance: f64,
        /// The colours there are, as a clause ("the most common colours are …").
        common: String,
    },
    /// Most of the image is the track colour: that is the background.
    #[error(
        "{percent:.0} % of the image is within {tolerance} of {}: that is the background, not a line; \
         give the line's colour or a smaller tolerance",
        crate::track::raster::hex(*colour)
    )]
    Background {
        /// Share of the image, %.
        percent: f64,
        /// The colour asked for.
        colour: [u8; 3],
        /// RGB distance allowed.
        tolerance: f64,
    },
    /// The track colour's pixels do not form a line (specks, a blob, a stub).
    #[error(
        "the track colour's pixels ({} px within {tolerance} of {}) do not form a line",
        crate::track::raster::grouped(*track_px),
        crate::track::raster::hex(*colour)
    )]
    NotALine {
        /// Pixels of the track colour.
        track_px: usize,
        /// The colour asked for.
        colour: [u8; 3],
        /// RGB distance allowed.
        tolerance: f64,
    },
}
