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
    /// `auto`, `Gaussian M m` or `none`.
    smoothing: String,
    /// The position noise the estimator used, m (auto only; a course map's pixel noise).
    position_noise_m: Option<f64>,
    /// The estimator's bandwidth, m (auto only; a course map's blur).
    smoothing_bandwidth_m: Option<f64>,
    /// The logged channel the curvature came from (auto, a log with one).
    curvature_from: Option<String>,
    /// How much the default car's lap time could move from the geometry, s (auto only;
    /// a course map at auto or 0).
    lap_time_geometry_s: Option<f64>,
    notes: &'a [String],
    /// Climb, grades, banking, grip range and the number of sectors.
    road: lapsim::track::sectors::RoadSummary,
    /// The sectors in driving order: where each begins and ends, m.
    sectors: Vec<Sector>,
}

/// One sector of the track.
#[derive(Debug, Serialize)]
struct Sector {
    /// From 1.
    sector: u32,
    /// `S1`, `S2`, …
    name: String,
    start_m: f64,
    end_m: f64,
}

/// Load, summarise, write the files.
pub fn run(args: &TrackCmdArgs) -> Result<()> {
    let opts = args.track.options()?;
    super::check_default(&args.track.track, crate::cli::DEFAULT_TRACK, "track")?;
    let loaded = lapsim::input::tracks::load(&super::shipped(&args.track.track, "tracks"), &opts)?;
    note(&loaded.built.notes);
    let track = &args.track.with_sectors(loaded.built.track.clone())?;
    let starts = track.sector_starts_m();
    let sectors: Vec<Sector> = starts
        .iter()
        .enumerate()
        .map(|(i, &(sector, start_m))| Sector {
            sector: sector + 1,
            name: format!("S{}", sector + 1),
            start_m,
            end_m: starts.get(i + 1).map_or(track.length_m(), |s| s.1),
        })
        .collect();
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
        smoothing_m: loaded.processing.smoothing.gaussian_m(),
        smoothing: loaded.processing.smoothing.to_string(),
        position_noise_m: loaded.built.fit.as_ref().map(|f| f.noise_m),
        smoothing_bandwidth_m: loaded.built.fit.as_ref().map(|f| f.bandwidth_m),
        curvature_from: loaded
            .built
            .fit
            .as_ref()
            .and_then(|f| f.curvature_from.clone()),
        lap_time_geometry_s: geometry_error(&loaded),
        notes: &loaded.built.notes,
        road: track.road_summary(),
        sectors,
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
                "track         {} ({})\nlength        {:.1} m\nlayout        {}\nelements      {} of {:.3} m\nsegments      {}\ntightest      R {} at {:.1} m\nsmoothing     {}\n{}{}wrote         {}\n",
                summary.track,
                summary.file,
                summary.length_m,
                if summary.closed { "closed circuit" } else { "open course" },
                summary.elements,
                summary.element_length_m,
                summary.segments,
                if tightest.is_finite() { format!("{tightest:.2} m") } else { "∞ (all straight)".into() },
                at,
                match &loaded.built.fit {
                    Some(f) if loaded.map.is_some() => format!(
                        "map: the stroke's centre line, blur {:.1} m (pixel noise {:.2} m), steps of curvature put back",
                        f.bandwidth_m, f.noise_m
                    ),
                    // A log without positions: the channel is the whole track.
                    Some(f) if matches!(&loaded.source.geometry, lapsim::track::source::Geometry::Logged { laps, .. } if laps.is_empty()) => format!(
                        "auto: no positions, kernel {:.1} m; curvature from {}",
                        f.bandwidth_m,
                        f.curvature_from.as_deref().unwrap_or("a logged channel")
                    ),
                    Some(f) => format!(
                        "auto: position noise {:.2} m ({}), bandwidth {:.1} m, {} pass{}{}",
                        f.noise_m,
                        if f.noise_from_source { "from the source" } else { "estimated" },
                        f.bandwidth_m,
                        f.passes,
                        if f.passes == 1 { "" } else { "es" },
                        f.curvature_from.as_ref().map_or(String::new(), |c| format!("; curvature from {c}"))
                    ),
                    None => summary.smoothing.clone(),
                },
                summary.lap_time_geometry_s.map_or(String::new(), |g| format!(
                    "geometry      ±{g:.3} s lap time ({}, from the geometry's uncertainty)\n",
                    crate::cli::DEFAULT_CAR
                )),
                road_text(&summary),
                files.join(", ")
            )
        }
    };
    print_stdout(&text)
}

/// The road's lines of the text summary: climb, grades, banking and grip (not on a level
/// road at the tyres' grip), and the sectors (where there is more than one).
fn road_text(s: &Summary) -> String {
    let mut text = String::new();
    if let Some(road) = s.road.text() {
        text.push_str(&format!("road          {road}\n"));
    }
    if s.sectors.len() > 1 {
        let list: Vec<String> = s
            .sectors
            .iter()
            .map(|x| format!("{} {:.1}–{:.1} m", x.name, x.start_m, x.end_m))
            .collect();
        text.push_str(&format!("sectors       {}\n", list.join(", ")));
    }
    text
}

/// The geometry error bar with the default car, where the estimator ran (or a course
/// map's own extraction) and the car file is here.
fn geometry_error(loaded: &Loaded) -> Option<f64> {
    let fit = loaded.built.fit.as_ref()?;
    let car = lapsim::input::load_car(std::path::Path::new(crate::cli::DEFAULT_CAR)).ok()?;
    let track = &loaded.built.track;
    let opts = lapsim::RunOptions {
        solver: lapsim::solver::SolverOptions {
            start: if track.closed {
                lapsim::solver::Start::Flying
            } else {
                lapsim::solver::Start::Standing
            },
            ..Default::default()
        },
        ..Default::default()
    };
    let lap = lapsim::simulate(&car, track, &opts).ok()?;
    lapsim::geometry_error_s(&car, fit, lap.summary.lap_time_s, &opts)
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
    if loaded.map.is_some()
        || loaded.source.log.is_some()
        || loaded.built.fit.is_some()
        || loaded.processing.smoothing.gaussian_m() > 0.0
    {
        out.push(("smoothing.png", output::plot::smoothing_png(loaded)?));
    }
    Ok(out)
}
