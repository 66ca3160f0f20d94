//! The binary's commands (binary only): each loads its inputs through the library's input
//! edge, runs the pure pipeline, and writes or prints the results.

pub mod check;
pub mod compare;
pub mod run;
pub mod sensitivity;
pub mod sweep;

use crate::cli::{self, CaseArgs};
use lapsim::error::{Error, Result};
use lapsim::input::{CarBase, Override};
use lapsim::solver::Start;
use lapsim::track::Track;
use lapsim::RunOptions;
use std::io::Write;
use std::path::Path;

/// The inputs of a command, loaded and checked.
pub struct Loaded {
    /// The car file.
    pub base: CarBase,
    /// `--set` overrides.
    pub overrides: Vec<Override>,
    /// The track.
    pub track: Track,
    /// Solver and segmenter options.
    pub opts: RunOptions,
}

/// Load car and track as `case` names them.
pub fn load(case: &CaseArgs) -> Result<Loaded> {
    let track_opts = case.track_options()?;
    let overrides = case.overrides()?;
    check_default(&case.car, cli::DEFAULT_CAR, "car")?;
    check_default(&case.track, cli::DEFAULT_TRACK, "track")?;
    let base = CarBase::load(&case.car)?;
    base.with(&overrides)?;
    let track = lapsim::input::load_track(&case.track, &track_opts)?;
    let opts = case.run_options(track.closed)?;
    Ok(Loaded {
        base,
        overrides,
        track,
        opts,
    })
}

/// `standing` or `flying`.
pub fn start_name(start: Start) -> &'static str {
    match start {
        Start::Standing => "standing",
        Start::Flying => "flying",
    }
}

/// A default file that is not where it should be: say how to name one instead.
fn check_default(path: &Path, default: &str, flag: &'static str) -> Result<()> {
    if path == Path::new(default) && !path.exists() {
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
