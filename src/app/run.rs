//! `lapsim run`: one lap, its summary, CSV, JSON and plots.

use super::{load, on_lap, print_stdout, start_name};
use crate::cli::{Format, RunArgs};
use lapsim::error::Result;
use lapsim::output::{self, summary::RunInfo};

/// Load, simulate, write files, print the summary.
pub fn run(args: &RunArgs) -> Result<()> {
    let l = load(&args.case)?;
    let log = match args.log.as_deref() {
        Some(path) => Some(lapsim::input::log_csv::load(path)?),
        None => l.log.clone(),
    };
    let car = l.base.with(&l.overrides)?;
    let lap = lapsim::simulate(&car, &l.track, &l.opts).map_err(on_lap(&args.case))?;
    let info = RunInfo {
        car: car.name.clone(),
        track: l.track.name.clone(),
        start: start_name(l.opts.solver.start),
        closed: l.track.closed,
        element_length_m: args.case.track.element_length,
        tolerance_mps: l.opts.solver.tolerance_mps,
        overrides: l.overrides.iter().map(|o| o.to_string()).collect(),
        lap_time_geometry_s: l
            .fit
            .as_ref()
            .and_then(|f| lapsim::geometry_error_s(&car, f, lap.summary.lap_time_s, &l.opts)),
    };
    let json = output::summary::json_text(&lap, &info);
    let mut files = vec![
        ("velocity.csv", output::csv::velocity_csv(&lap)),
        ("summary.json", json.clone().into_bytes()),
    ];
    if !args.no_plots {
        let title = format!("{} on {}", info.car, info.track);
        files.extend(output::plot::all(&lap, &l.track, &title, log.as_ref())?);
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
    print_stdout(&text)?;
    Ok(())
}
