//! The binary's commands (binary only): each loads its inputs through the library's input
//! edge, runs the pure pipeline, and writes or prints the results.

pub mod builtin;
pub mod check;
pub mod compare;
pub mod events;
pub mod ggv;
pub mod run;
pub mod sensitivity;
pub mod sweep;
pub mod track;

use crate::cli::{self, CaseArgs};
use lapsim::car::{CarSpec, Override};
use lapsim::error::{Error, Result};
use lapsim::solver::Start;
use lapsim::track::Track;
use lapsim::RunOptions;
use std::io::Write;
use std::path::Path;

/// The inputs of a command, loaded and checked.
pub struct Loaded {
    /// The car: its file with the `--set` settings made.
    pub car: CarSpec,
    /// The `--set` settings.
    pub overrides: Vec<Override>,
    /// The track.
    pub track: Track,
    /// Solver and segmenter options.
    pub opts: RunOptions,
    /// The speed the track's own source logged (a GPS log with a speed column).
    pub log: Option<lapsim::logged::SpeedLog>,
    /// What the geometry estimator chose, where it ran (for the geometry error bar).
    pub fit: Option<lapsim::track::source::GeometryFit>,
}

/// Load car and track as `case` names them.
pub fn load(case: &CaseArgs) -> Result<Loaded> {
    let track_opts = case.track.options()?;
    let overrides = case.overrides()?;
    check_default(&case.car, cli::DEFAULT_CAR, "car")?;
    check_default(&case.track.track, cli::DEFAULT_TRACK, "track")?;
    let car = lapsim::input::load_car_with(&shipped(&case.car, "cars"), &overrides)?;
    let track = lapsim::input::tracks::load(&shipped(&case.track.track, "tracks"), &track_opts)?;
    note(&track.built.notes);
    let log = track.built.log;
    let fit = track.built.fit;
    let track = case.track.with_sectors(track.built.track)?;
    let opts = case.run_options(track.closed)?;
    Ok(Loaded {
        car,
        overrides,
        track,
        opts,
        log,
        fit,
    })
}

/// The track `case` names, built again at another element length (its notes were shown
/// when it was first loaded).
pub fn load_track_at(case: &CaseArgs, element_length_m: f64) -> Result<Track> {
    let track_opts = lapsim::input::TrackOptions {
        element_length_m,
        ..case.track.options()?
    };
    let loaded =
        lapsim::input::tracks::load(&resolve(&case.track.track, "tracks", true), &track_opts)?;
    case.track.with_sectors(loaded.built.track)
}

/// A lap's error with the car and track files it was run on, so that "the car cannot
/// complete the lap" names what to look at.
pub fn on_lap(case: &CaseArgs) -> impl Fn(Error) -> Error + '_ {
    move |e| match e {
        Error::Unfinishable { .. }
        | Error::AccumulatorEmpty { .. }
        | Error::AccumulatorHot { .. }
        | Error::Internal { .. } => Error::Lap {
            car: case.car.clone(),
            track: case.track.track.clone(),
            source: Box::new(e),
        },
        other => other,
    }
}

/// Where the car `case` names gets its energy; a combustion car without a usable thermal
/// efficiency is refused naming its file, the key and its line.
pub fn energy_source(case: &CaseArgs, car: &CarSpec) -> Result<lapsim::energy::EnergySource> {
    match lapsim::energy::EnergySource::of(car) {
        Ok(source) => Ok(source),
        Err(_) => {
            let path = resolve(&case.car, "cars", true);
            lapsim::input::events_toml::energy_source(car, &path)
        }
    }
}

/// Print an importer's notes (what it assumed or dropped) to stderr.
pub fn note(notes: &[String]) {
    for n in notes {
        eprintln!("note: {n}");
    }
}

/// `standing` or `flying`.
pub fn start_name(start: Start) -> &'static str {
    match start {
        Start::Standing => "standing",
        Start::Flying => "flying",
    }
}

/// A bare file name that is not here but is one of the shipped files (`--track
/// fsae_autocross.png`, `--car my20.toml`) means that file: the one in the lapsim folder
/// when run from there, else the built-in copy ([`builtin`]). A file on disk of that name
/// wins, with a note when it is not the shipped one.
pub fn shipped(path: &Path, folder: &str) -> std::path::PathBuf {
    resolve(path, folder, false)
}

/// [`shipped`], with its notes (`quiet`: none).
fn resolve(path: &Path, folder: &str, quiet: bool) -> std::path::PathBuf {
    let say = |text: String| {
        if !quiet {
            eprintln!("{text}");
        }
    };
    let built_in = builtin::find(path, folder);
    if path.exists() {
        if let Some((name, bytes)) = built_in {
            if path.is_file() && std::fs::read(path).is_ok_and(|b| b != bytes) {
                say(format!(
                    "note: using {} from this folder, not the built-in {name}",
                    path.display()
                ));
            }
        }
        return path.to_path_buf();
    }
    let in_folder = Path::new(folder).join(path);
    if path.components().count() == 1 && in_folder.is_file() {
        say(format!("note: using the shipped {}", in_folder.display()));
        return in_folder;
    }
    match built_in.and_then(|(name, _)| Some((name, builtin::materialize(name)?))) {
        Some((name, at)) => {
            if path.components().count() == 1 {
                say(format!("note: using the built-in {name}"));
            }
            at
        }
        None => path.to_path_buf(),
    }
}

/// A default file that is neither where it should be nor built in (nor writable to the
/// cache): say how to name one instead.
pub fn check_default(path: &Path, default: &str, flag: &'static str) -> Result<()> {
    if path == Path::new(default) && !path.exists() && builtin::find(path, "").is_none() {
        return Err(Error::Usage {
            flag,
            message: format!(
                "the default {flag} file {default} is not here: run from the lapsim folder or pass --{flag} FILE"
            ),
        });
    }
    Ok(())
}

/// Print to stdout; a closed pipe (`lapsim run | head`) is not an error, anything else
/// (a full disk behind a redirect) is.
pub fn print_stdout(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::Io {
            path: "stdout".into(),
            action: "cannot write",
            source: e,
        }),
        _ => Ok(()),
    }
}
