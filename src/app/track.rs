//! `lapsim track`: import a track and show what the simulation would run on (the
//! processed points as CSV, a summary, and for a course map the extraction plots), so a
//! user can check a track before simulating on it.

use super::{note, print_stdout};
use crate::cli::{Format, TrackCmdArgs};
use lapsim::error::Result;
use lapsim::input::tracks::Loaded;
use lapsim::output;
use serde::Serialize;

/// What `lapsim track` prints.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    track: &'a str,
    file: String,
    length_m: f64,
    closed: bool,
    elements: usize,
    element_length_m: f64,
    segments: usize,
    tightest_radius_m: f64,
    tightest_at_m: f64,
    smoothing_m: f64,
    notes: &'a [String],
}

/// Load, summarise, write the files.
pub fn run(args: &TrackCmdArgs) -> Result<()> {
    let opts = args.track.options()?;
    super::check_default(&args.track.track, crate::cli::DEFAULT_TRACK, "track")?;
    let loaded = lapsim::input::tracks::load(&super::shipped(&args.track.track, "tracks"), &opts)?;
    note(&loaded.built.notes);
    let track = &loaded.built.track;
    let segments = lapsim::segment::split(track, &Default::default()).len();
    let (tightest, at) = track
        .elements
        .iter()
        .map(|e| (e.radius_m(), e.end_distance_m))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
    let summary = Summary {
        track: &track.name,
        file: args.track.track.display().to_string(),
        length_m: track.length_m(),
        closed: track.closed,
        elements: track.elements.len(),
        element_length_m: track.length_m() / track.elements.len() as f64,
        segments,
        tightest_radius_m: tightest,
        tightest_at_m: at,
        smoothing_m: loaded.processing.smoothing_m,
        notes: &loaded.built.notes,
    };
    let mut files = vec![("track.csv", output::csv::track_csv(track))];
    if !args.output.no_plots {
        files.extend(plots(&loaded)?);
    }
    let written = output::write_files(&args.output.out_dir(crate::cli::DEFAULT_OUT), &files)?;
    let text = match args.output.format {
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&summary).expect("plain data");
            s.push('\n');
            s
        }
        Format::Text => {
            let files: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
            format!(
                "track         {} ({})\nlength        {:.1} m\nlayout        {}\nelements      {} of {:.3} m\nsegments      {}\ntightest      R {} at {:.1} m\nsmoothing     {}\nwrote         {}\n",
                summary.track,
                summary.file,
                summary.length_m,
                if summary.closed { "closed circuit" } else { "open course" },
                summary.elements,
                summary.element_length_m,
                summary.segments,
                if tightest.is_finite() { format!("{tightest:.2} m") } else { "∞ (all straight)".into() },
                at,
                if summary.smoothing_m > 0.0 { format!("{} m", summary.smoothing_m) } else { "none".into() },
                files.join(", ")
            )
        }
    };
    print_stdout(&text)
}

/// The import plots: for a course map, the extracted line over the image and the
/// smoothing comparison.
fn plots(loaded: &Loaded) -> Result<Vec<(&'static str, Vec<u8>)>> {
    let mut out = Vec::new();
    if let Some(map) = &loaded.map {
        out.push((
            "points_overlay.png",
            output::plot::points_overlay_png(map, &loaded.built)?,
        ));
    }
    if loaded.map.is_some() || loaded.source.log.is_some() || loaded.processing.smoothing_m > 0.0 {
        out.push(("smoothing.png", output::plot::smoothing_png(loaded)?));
    }
    Ok(out)
}
