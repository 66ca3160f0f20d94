//! `lapsim compare`: a simulated lap beside a logged one (thesis §3.4), and with `--fit`
//! the grip and power factors that close the gap.

use super::{load, on_lap, print_stdout};
use crate::cli::{CompareArgs, Format};
use lapsim::compare::{self, Comparison, Fit};
use lapsim::error::{Error, Result};
use lapsim::logged::SpeedLog;
use lapsim::output::{self, plot};
use lapsim::prepared::Prepared;
use lapsim::solver::Workspace;
use serde::Serialize;

#[derive(Serialize)]
struct Json<'a> {
    /// `null` where it cannot be computed (a constant speed on either side).
    correlation: Option<f64>,
    correlation_ci95: Option<[f64; 2]>,
    speed_rmse_mps: f64,
    lap_time_sim_s: f64,
    lap_time_log_s: f64,
    samples: usize,
    shift_m: f64,
    car: &'a str,
    track: &'a str,
    log: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    fit: Option<FitJson>,
    /// Time gained or lost per sector (absent on a track of one sector).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    sectors: Vec<compare::SectorDelta>,
}

#[derive(Serialize)]
struct FitJson {
    grip_factor: f64,
    power_factor: f64,
    grip_determined: bool,
    power_determined: bool,
    speed_rmse_mps: f64,
    correlation: Option<f64>,
    lap_time_sim_s: f64,
    lap_time_error_s: f64,
}

/// Compare, optionally fit, print, write plots and the fitted car.
pub fn run(args: &CompareArgs) -> Result<()> {
    let l = load(&args.case)?;
    let (log, log_path) = match (&args.log, &l.log) {
        (Some(path), _) => (lapsim::input::log_csv::load(path)?, path.clone()),
        (None, Some(log)) => (log.clone(), args.case.track.track.clone()),
        (None, None) => {
            return Err(Error::Usage {
                flag: "log",
                message: format!(
                    "{} has no logged speed: pass --log FILE (a CSV of distance and speed) or a GPS log with a speed column as --track",
                    args.case.track.track.display()
                ),
            })
        }
    };
    let car = &l.car;
    let course = Prepared::new(&l.track, l.opts);
    let lap = course
        .lap(&mut Workspace::new(), car)
        .map_err(on_lap(&args.case))?;
    let no_overlap = || Error::Parse {
        path: log_path.clone(),
        line: None,
        message: format!(
            "fewer than ten samples fall on the {:.0} m lap, even shifted by up to {} m",
            l.track.length_m(),
            compare::MAX_SHIFT_M
        ),
    };
    let cmp = compare::compare(&lap, &log).ok_or_else(no_overlap)?;
    check_finite(&cmp, &log_path)?;
    let sectors = compare::sector_deltas(&lap, &cmp);
    let fitted = if args.fit || args.fit_save.is_some() {
        Some(compare::fit(&course, car, &log)?.ok_or_else(no_overlap)?)
    } else {
        None
    };
    if let Some(f) = &fitted {
        check_finite(&f.after, &log_path)?;
    }
    let log_name = log_path.file_name().map_or_else(
        || log_path.display().to_string(),
        |n| n.to_string_lossy().into(),
    );
    let title = format!("{} on {} vs {log_name}", car.name, l.track.name);
    let mut files: Vec<(&str, Vec<u8>)> = Vec::new();
    if !args.output.no_plots {
        let shifted = SpeedLog {
            distance_m: log.distance_m.iter().map(|d| d + cmp.shift_m).collect(),
            ..log.clone()
        };
        files.push((
            "compare_speed.png",
            plot::velocity_png(
                &lap,
                &title,
                &plot::lap_timing(&lap),
                plot::VelocityAxis::Distance,
                Some(&shifted),
            )?,
        ));
        files.push((
            "compare_delta.png",
            plot::delta_png(&cmp, &title, &plot::sector_starts_m(&lap))?,
        ));
    }
    if let (Some(path), Some(f)) = (&args.fit_save, &fitted) {
        output::write_file(
            path,
            fitted_car_toml(car, f, &log_path.display().to_string())?.as_bytes(),
        )?;
    }
    if !files.is_empty() {
        output::write_files(&args.output.out_dir(crate::cli::DEFAULT_OUT), &files)?;
    }
    let json = Json {
        correlation: cmp.correlation.ok().map(|c| c.r),
        correlation_ci95: cmp.correlation.ok().map(|c| [c.ci95.0, c.ci95.1]),
        speed_rmse_mps: cmp.speed_rmse_mps,
        lap_time_sim_s: cmp.lap_time_sim_s,
        lap_time_log_s: cmp.lap_time_log_s,
        samples: cmp.samples,
        shift_m: cmp.shift_m,
        car: &car.name,
        track: &l.track.name,
        log: &log.source,
        fit: fitted.as_ref().map(|f| FitJson {
            grip_factor: f.grip_factor,
            power_factor: f.power_factor,
            grip_determined: f.grip_determined,
            power_determined: f.power_determined,
            speed_rmse_mps: f.after.speed_rmse_mps,
            correlation: f.after.correlation.ok().map(|c| c.r),
            lap_time_sim_s: f.after.lap_time_sim_s,
            lap_time_error_s: f.after.lap_time_sim_s - f.after.lap_time_log_s,
        }),
        sectors,
    };
    print_stdout(&match args.output.format {
        Format::Json => serde_json::to_string_pretty(&json).expect("comparison JSON") + "\n",
        Format::Text => text(&cmp, fitted.as_ref(), &title, &json.sectors),
    })
}

/// Refuse a comparison with a number that is not finite (the correlation's own gaps
/// are [`compare::Undefined`], reported as undefined).
fn check_finite(c: &Comparison, log: &std::path::Path) -> Result<()> {
    let numbers = [
        ("speed RMSE", c.speed_rmse_mps),
        ("simulated lap time", c.lap_time_sim_s),
        ("logged lap time", c.lap_time_log_s),
        ("shift", c.shift_m),
    ];
    if let Some((what, v)) = numbers.iter().find(|(_, v)| !v.is_finite()) {
        return Err(Error::Parse {
            path: log.into(),
            line: None,
            message: format!("the {what} cannot be computed against this log (got {v})"),
        });
    }
    Ok(())
}

fn text(
    c: &Comparison,
    fit: Option<&Fit>,
    title: &str,
    sectors: &[compare::SectorDelta],
) -> String {
    let correlation = match c.correlation {
        Ok(r) => format!(
            "{:>9.4}   (95 % bounds {:.4} – {:.4})",
            r.r, r.ci95.0, r.ci95.1
        ),
        Err(why) => format!("{:>9}   ({})", "undefined", why.reason()),
    };
    let mut s = format!(
        "{title}\n\
         samples          {:>9}   (log shifted {:+.2} m to line up)\n\
         correlation      {correlation}\n\
         speed RMSE       {:>9.3} m/s\n\
         lap time         {:>9.3} s simulated, {:.3} s logged ({:+.3} s)\n",
        c.samples,
        c.shift_m,
        c.speed_rmse_mps,
        c.lap_time_sim_s,
        c.lap_time_log_s,
        c.lap_time_sim_s - c.lap_time_log_s
    );
    for (i, d) in sectors.iter().enumerate() {
        s.push_str(&format!(
            "{label:<17}{name:<4}{t:>+9.3} s   ({sim:.3} s simulated, {log:.3} s logged; {a:.1} to {b:.1} m)\n",
            label = if i == 0 { "sectors" } else { "" },
            name = d.name,
            t = d.delta_s,
            sim = d.time_sim_s,
            log = d.time_log_s,
            a = d.start_m,
            b = d.end_m,
        ));
    }
    if let Some(f) = fit {
        let pinned = |ok: bool| {
            if ok {
                ""
            } else {
                "  (not pinned down by this log)"
            }
        };
        let r = |c: &Comparison| match c.correlation {
            Ok(r) => format!("{:.4}", r.r),
            Err(_) => "undefined".to_string(),
        };
        s.push_str(&format!(
            "fit\n\
             grip factor      {:>9.3}{}\n\
             power factor     {:>9.3}{}\n\
             speed RMSE       {:>9.3} m/s (was {:.3})\n\
             correlation      {:>9} (was {})\n\
             lap time error   {:>+9.3} s (was {:+.3})\n",
            f.grip_factor,
            pinned(f.grip_determined),
            f.power_factor,
            pinned(f.power_determined),
            f.after.speed_rmse_mps,
            f.before.speed_rmse_mps,
            r(&f.after),
            r(&f.before),
            f.after.lap_time_sim_s - f.after.lap_time_log_s,
            f.before.lap_time_sim_s - f.before.lap_time_log_s
        ));
    }
    s
}

/// The car file with the fitted factors applied, commented.
fn fitted_car_toml(car: &lapsim::car::CarSpec, f: &Fit, log: &str) -> Result<String> {
    let mut car = car.with(&f.overrides)?;
    car.name = format!("{} (fitted)", car.name);
    let body = toml::to_string(&car).map_err(|e| Error::Internal {
        message: format!("car TOML: {e}"),
    })?;
    Ok(format!(
        "# Calibrated by `lapsim compare --fit` against {log}:\n\
         # grip factor {:.4}, power factor {:.4} (RMSE {:.3} → {:.3} m/s).\n{body}",
        f.grip_factor, f.power_factor, f.before.speed_rmse_mps, f.after.speed_rmse_mps
    ))
}
