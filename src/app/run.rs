//! `lapsim run`: one lap, its summary, CSV, JSON and plots. A car with an accumulator
//! drives its lap as a stint of one lap ([`lapsim::stint::drive`]): at the pack's power
//! limit, with its state of charge and energy along the lap in `velocity.csv` and the
//! summary.

use super::{load, on_lap, print_stdout, start_name};
use crate::cli::{Format, RunArgs};
use lapsim::error::{Error, Result};
use lapsim::output::{self, summary::RunInfo};
use lapsim::track::MAX_ELEMENTS;

/// Load, simulate, write files, print the summary.
pub fn run(args: &RunArgs) -> Result<()> {
    if let Some(goal_s) = args.lap_tolerance.filter(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(Error::Usage {
            flag: "lap-tolerance",
            message: format!("must be a time above 0 s (got {goal_s})"),
        });
    }
    let l = load(&args.case)?;
    let log = match args.log.as_deref() {
        Some(path) => Some(lapsim::input::log_csv::load(path)?),
        None => l.log.clone(),
    };
    let car = l.car.clone();
    let source = super::energy_source(&args.case, &car)?;
    let co2 = match source {
        lapsim::energy::EnergySource::Electric => None,
        lapsim::energy::EnergySource::Engine { .. } => {
            super::check_default(&args.rules, crate::cli::DEFAULT_RULES, "rules")?;
            let rules =
                lapsim::input::events_toml::load_rules(&super::shipped(&args.rules, "rules"))?;
            Some(rules.efficiency.co2_factors())
        }
    };
    let refined = refine(args, &car, l.track, l.opts)?;
    let (lap, track, opts) = (refined.lap, refined.track, refined.opts);
    let pack = refined.stint.as_ref().map(|s| s.pack.as_slice());
    let l = super::Loaded { track, opts, ..l };
    let info = RunInfo {
        car: car.name.clone(),
        track: l.track.name.clone(),
        start: start_name(l.opts.solver.start),
        closed: l.track.closed,
        element_length_m: refined.element_length_m,
        tolerance_mps: l.opts.solver.tolerance_mps,
        overrides: l.overrides.iter().map(|o| o.to_string()).collect(),
        lap_time_error_s: refined.error_s,
        lap_tolerance_s: args.lap_tolerance,
        lap_time_geometry_s: l
            .fit
            .as_ref()
            .and_then(|f| lapsim::geometry_error_s(&car, f, lap.summary.lap_time_s, &l.opts)),
        fuel: co2.and_then(|factors| {
            output::summary::FuelUse::of(source, lap.summary.energy_kwh, &factors)
        }),
        vehicle_model: lapsim::vehicle::Vehicle::name_for(&car),
        accumulator: refined.stint.as_ref().map(output::summary::PackUse::of),
        road: l.track.road_summary(),
    };
    let json = output::summary::json_text(&lap, &info);
    let mut files = vec![
        ("velocity.csv", output::csv::velocity_csv_with(&lap, pack)),
        ("summary.json", json.clone().into_bytes()),
    ];
    if !args.output.no_plots {
        let title = format!("{} on {}", info.car, info.track);
        let timing = output::plot::lap_timing(&lap);
        files.extend(output::plot::all(
            &lap,
            &l.track,
            &title,
            &timing,
            log.as_ref(),
        )?);
        let vehicle = lapsim::vehicle::Vehicle::new(&car);
        let curves = lapsim::with_vehicle!(&vehicle, |v| output::ggv::plot_curves(v));
        files.push((
            "gg.png",
            output::plot::gg_png(&lap, &curves, &title, &timing, car.gravity_mps2)?,
        ));
    }
    let written = output::write_files(&args.output.out_dir(crate::cli::DEFAULT_OUT), &files)?;
    let text = match args.output.format {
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

/// A lap solved finely enough: the one asked for, or with `--lap-tolerance`, the first on
/// halved elements (and a step tolerance to match) whose estimated error is below it.
struct Refined {
    lap: lapsim::lap::Lap,
    /// A car with an accumulator: the lap as a stint of one, with the pack along it.
    stint: Option<lapsim::stint::Stint>,
    track: lapsim::track::Track,
    opts: lapsim::RunOptions,
    element_length_m: f64,
    error_s: f64,
}

/// Shortest element `--lap-tolerance` refines to, m (the `--element-length` floor).
const FINEST_ELEMENT_M: f64 = match lapsim::ELEMENT_LENGTH_RANGE_M {
    lapsim::car::params::Range::Between(lo, _) => lo,
    _ => 0.01,
};

/// A solved lap, its estimated error (s) and, with an accumulator, its stint.
type Solved = (lapsim::lap::Lap, f64, Option<lapsim::stint::Stint>);

fn refine(
    args: &RunArgs,
    car: &lapsim::car::CarSpec,
    track: lapsim::track::Track,
    opts: lapsim::RunOptions,
) -> Result<Refined> {
    let solve = |track: &lapsim::track::Track, opts: &lapsim::RunOptions| -> Result<Solved> {
        let mut vehicle = lapsim::vehicle::Vehicle::new(car);
        let stint = match car.accumulator {
            None => None,
            Some(_) => {
                let prepared = lapsim::prepared::Prepared::new(track, *opts);
                let mut ws = lapsim::solver::Workspace::new();
                let stint = lapsim::stint::drive(car, 1, |_, vehicle, entry| {
                    prepared.lap_with(&mut ws, vehicle, entry, None)
                })
                .map_err(on_lap(&args.case))?;
                // The error is estimated for the car at the limit the lap was driven at.
                if let Some(l) = stint.laps.first() {
                    vehicle = vehicle.with_max_power_kw(car, l.motor_power_limit_kw);
                }
                Some(stint)
            }
        };
        lapsim::with_vehicle!(&vehicle, |v| {
            let lap = match &stint {
                Some(s) => s.lap.clone(),
                None => lapsim::simulate_with(v, track, opts).map_err(on_lap(&args.case))?,
            };
            let error_s =
                lapsim::lap_time_error_s(v, track, opts, &lap).map_err(on_lap(&args.case))?;
            Ok((lap, error_s, stint))
        })
    };
    let mut element_length_m = args.case.track.element_length;
    let (mut track, mut opts) = (track, opts);
    let (mut lap, mut error_s, mut stint) = solve(&track, &opts)?;
    if let Some(goal_s) = args.lap_tolerance {
        // A speed error below δv everywhere moves the lap by less than δv / v_mean of it:
        // a tenth of the goal goes to the steps, the rest to the elements.
        let asked_mps = opts.solver.tolerance_mps;
        let step_mps = |lap: &lapsim::lap::Lap| {
            let s = &lap.summary;
            (0.1 * goal_s * s.mean_speed_mps / s.lap_time_s).clamp(1e-9, asked_mps)
        };
        loop {
            let tolerance_mps = step_mps(&lap);
            let converged = error_s <= goal_s && opts.solver.tolerance_mps <= tolerance_mps;
            let finer_m = 0.5 * element_length_m;
            if converged || finer_m < FINEST_ELEMENT_M || track.elements.len() * 2 > MAX_ELEMENTS {
                if !converged {
                    super::note(&[format!(
                        "--lap-tolerance {goal_s} s not reached: {error_s:.2e} s at the finest elements allowed ({element_length_m} m)"
                    )]);
                }
                super::note(&[format!(
                    "--lap-tolerance {goal_s} s: {element_length_m} m elements, step tolerance {:.1e} m/s, estimated error {error_s:.2e} s",
                    opts.solver.tolerance_mps
                )]);
                break;
            }
            if error_s > goal_s {
                element_length_m = finer_m;
                track = super::load_track_at(&args.case, element_length_m)?;
            }
            opts.solver.tolerance_mps = opts.solver.tolerance_mps.min(tolerance_mps);
            (lap, error_s, stint) = solve(&track, &opts)?;
        }
    }
    Ok(Refined {
        lap,
        stint,
        track,
        opts,
        element_length_m,
        error_s,
    })
}
