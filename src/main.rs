//! `lapsim` binary: parse the command line, run the pipeline, print, and map errors to
//! exit codes (2 for bad input or usage, 1 for anything else). Never a backtrace.

mod cli;

use clap::Parser;
use cli::{Cli, Command, Format, RunArgs};
use lapsim::error::{Error, Result};
use lapsim::output::{self, summary::RunInfo};
use lapsim::solver::Start;
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    std::panic::set_hook(Box::new(|info| {
        eprintln!("lapsim: internal error (please report): {info}");
    }));
    match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("lapsim: error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
        Err(_) => ExitCode::from(1),
    }
}

/// Help and version go to stdout with exit 0; a usage error is one line on stderr
/// (clap's message and its tip, if any) with exit code 2.
fn usage_error(e: clap::Error) -> ExitCode {
    if !e.use_stderr() {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        let _ = e.print();
        return ExitCode::from(2);
    }
    let rendered = e.render().to_string();
    let mut parts: Vec<&str> = rendered
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more information")
        })
        .collect();
    if let Some(first) = parts.first_mut() {
        *first = first.strip_prefix("error: ").unwrap_or(first);
    }
    eprintln!("lapsim: error: {} (see lapsim --help)", parts.join("; "));
    ExitCode::from(2)
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run(args) => run_lap(&args),
    }
}

/// `lapsim run`: load, simulate, write files, print the summary.
fn run_lap(args: &RunArgs) -> Result<()> {
    let track_opts = args.track_options()?;
    check_default(&args.car, cli::DEFAULT_CAR, "car")?;
    check_default(&args.track, cli::DEFAULT_TRACK, "track")?;
    let car = lapsim::input::load_car(&args.car)?;
    let track = lapsim::input::load_track(&args.track, &track_opts)?;
    let opts = args.run_options(track.closed)?;
    let lap = lapsim::simulate(&car, &track, &opts)?;
    let info = RunInfo {
        car: car.name.clone(),
        track: track.name.clone(),
        start: match opts.solver.start {
            Start::Standing => "standing",
            Start::Flying => "flying",
        },
        closed: track.closed,
        element_length_m: track_opts.element_length_m,
        tolerance_mps: opts.solver.tolerance_mps,
    };
    let json = output::summary::json_text(&lap, &info);
    let mut files = vec![
        ("velocity.csv", output::csv::velocity_csv(&lap)),
        ("summary.json", json.clone().into_bytes()),
    ];
    if !args.no_plots {
        files.extend(output::plot::all(
            &lap,
            &track,
            &format!("{} on {}", info.car, info.track),
        )?);
    }
    let written = output::write_files(&args.out, &files)?;
    let text = match args.format {
        Format::Json => json,
        Format::Text => {
            let files: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
            format!(
                "{}wrote         {}\n",
                output::summary::text(&lap, &info),
                files.join(", ")
            )
        }
    };
    print_stdout(&text);
    Ok(())
}

/// A default file that is not where it should be: say how to name one instead.
fn check_default(path: &std::path::Path, default: &str, flag: &'static str) -> Result<()> {
    if path == std::path::Path::new(default) && !path.exists() {
        return Err(Error::Usage {
            flag,
            message: format!("the default {flag} file {default} is not here: run from the lapsim folder or pass --{flag} FILE"),
        });
    }
    Ok(())
}

/// Print to stdout; a closed pipe (`lapsim run | head`) is not an error.
fn print_stdout(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
}
