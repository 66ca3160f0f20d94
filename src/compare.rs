//! Comparison with a logged lap (thesis §3.4): align the log with the simulation by
//! distance, then the Pearson correlation of simulated and logged speed with its 95 %
//! bounds (Fisher z), the speed RMSE, both lap times and the distance-resolved time delta.
//! Pure: a solved lap and a log in, numbers out.

use crate::lap::Lap;
use crate::logged::SpeedLog;

/// How far, m, a log may be shifted along the track to line up with the simulation.
pub const MAX_SHIFT_M: f64 = 25.0;

/// Pearson correlation of simulated and logged speed with its 95 % confidence bounds
/// (Fisher z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correlation {
    /// The correlation, in [−1, 1].
    pub r: f64,
    /// Its 95 % bounds.
    pub ci95: (f64, f64),
}

/// Why a correlation cannot be computed: it needs speeds that vary on both sides (on a
/// steady circle both are constant). Reported as undefined, never as a made-up 0 or NaN.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Undefined {
    /// Every logged speed compared is the same.
    LoggedConstant,
    /// Every simulated speed compared is the same.
    SimulatedConstant,
    /// Both vary, yet the sums overflow (speeds far beyond any car's).
    NotANumber,
}

impl Undefined {
    /// The reason in words, for reports.
    pub fn reason(self) -> &'static str {
        match self {
            Undefined::LoggedConstant => "the logged speed is constant",
            Undefined::SimulatedConstant => "the simulated speed is constant",
            Undefined::NotANumber => "it is not a number",
        }
    }
}

/// The result of comparing a simulated lap with a logged one.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Correlation of simulated and logged speed, or why it has none.
    pub correlation: std::result::Result<Correlation, Undefined>,
    /// Root-mean-square speed difference, m/s.
    pub speed_rmse_mps: f64,
    /// Simulated lap time, s.
    pub lap_time_sim_s: f64,
    /// Logged lap time over the same stretch, s.
    pub lap_time_log_s: f64,
    /// Log samples compared.
    pub samples: usize,
    /// Distance added to the log's to line it up, m.
    pub shift_m: f64,
    /// (distance m, simulated speed m/s, logged speed m/s, time delta sim − log s), per sample.
    pub trace: Vec<[f64; 4]>,
}

/// Simulated speed and time at `distance_m` along the lap (linear between nodes).
fn sim_at(lap: &Lap, distance_m: f64) -> (f64, f64) {
    let rows = &lap.elements;
    let i = rows.partition_point(|r| r.distance_m < distance_m);
    let Some(r) = rows.get(i) else {
        let last = rows.last().expect("a lap has elements");
        return (last.v_out_mps, last.time_s);
    };
    let (d0, t0) = if i == 0 {
        (0.0, 0.0)
    } else {
        (rows[i - 1].distance_m, rows[i - 1].time_s)
    };
    let f = ((distance_m - d0) / (r.distance_m - d0).max(1e-12)).clamp(0.0, 1.0);
    let v = r.v_in_mps + f * (r.v_out_mps - r.v_in_mps);
    // Time within the element at constant acceleration is close to linear for short elements.
    (v, t0 + f * (r.time_s - t0))
}

/// Pearson correlation of two equally long series; `None` where it is undefined (fewer
/// than two samples, either series constant, or sums that overflow).
pub fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() < 2 || a.len() != b.len() {
        return None;
    }
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    let r = sab / (saa * sbb).sqrt();
    (saa > 0.0 && sbb > 0.0 && r.is_finite()).then(|| r.clamp(-1.0, 1.0))
}

/// 95 % bounds of a correlation `r` from `n` samples, by Fisher's z.
pub fn fisher_ci95(r: f64, n: usize) -> (f64, f64) {
    if n <= 3 {
        return (-1.0, 1.0);
    }
    let z = r.clamp(-1.0 + 1e-15, 1.0 - 1e-15).atanh();
    let half = 1.959_963_985 / ((n - 3) as f64).sqrt();
    // Rounding near |r| = 1 must not leave r outside its own bounds.
    ((z - half).tanh().min(r), (z + half).tanh().max(r))
}

/// Pairs (log index, simulated speed) for the log shifted by `shift_m`, inside the lap.
fn pairs(lap: &Lap, log: &SpeedLog, shift_m: f64) -> Vec<(usize, f64, f64)> {
    let length = lap.summary.distance_m;
    (0..log.len())
        .filter_map(|i| {
            let d = log.distance_m[i] + shift_m;
            (0.0..=length).contains(&d).then(|| {
                let (v, t) = sim_at(lap, d);
                (i, v, t)
            })
        })
        .collect()
}

fn correlation_at(lap: &Lap, log: &SpeedLog, shift_m: f64) -> f64 {
    let p = pairs(lap, log, shift_m);
    if p.len() < 10 {
        return f64::NEG_INFINITY;
    }
    let sim: Vec<f64> = p.iter().map(|x| x.1).collect();
    let logged: Vec<f64> = p.iter().map(|x| log.speed_mps[x.0]).collect();
    pearson(&sim, &logged).unwrap_or(f64::NEG_INFINITY)
}

/// The shift within ±[`MAX_SHIFT_M`] that correlates best: a coarse scan, then a finer one.
fn best_shift(lap: &Lap, log: &SpeedLog) -> f64 {
    let scan = |centre: f64, half: f64, step: f64| {
        let n = (2.0 * half / step).round() as i64;
        (0..=n)
            .map(|k| centre - half + k as f64 * step)
            .map(|s| (s, correlation_at(lap, log, s)))
            .fold((centre, f64::NEG_INFINITY), |best, x| {
                if x.1 > best.1 {
                    x
                } else {
                    best
                }
            })
            .0
    };
    let coarse = scan(0.0, MAX_SHIFT_M, 0.5);
    scan(coarse, 0.5, 0.05)
}

/// Compare `lap` with `log`, lined up by distance. `None` when fewer than ten log samples
/// fall on the lap.
pub fn compare(lap: &Lap, log: &SpeedLog) -> Option<Comparison> {
    let shift_m = best_shift(lap, log);
    let p = pairs(lap, log, shift_m);
    if p.len() < 10 {
        return None;
    }
    let sim: Vec<f64> = p.iter().map(|x| x.1).collect();
    let logged: Vec<f64> = p.iter().map(|x| log.speed_mps[x.0]).collect();
    let constant = |v: &[f64]| v.iter().all(|&x| x == v[0]);
    let correlation = match pearson(&sim, &logged) {
        Some(r) => Ok(Correlation {
            r,
            ci95: fisher_ci95(r, sim.len()),
        }),
        None if constant(&logged) => Err(Undefined::LoggedConstant),
        None if constant(&sim) => Err(Undefined::SimulatedConstant),
        None => Err(Undefined::NotANumber),
    };
    let rmse = (sim
        .iter()
        .zip(&logged)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        / sim.len() as f64)
        .sqrt();
    let (first, last) = (p[0], p[p.len() - 1]);
    let log_t0 = log.time_s[first.0];
    let trace = p
        .iter()
        .map(|&(i, v, t)| {
            let delta = (t - first.2) - (log.time_s[i] - log_t0);
            [log.distance_m[i] + shift_m, v, log.speed_mps[i], delta]
        })
        .collect();
    Some(Comparison {
        correlation,
        speed_rmse_mps: rmse,
        lap_time_sim_s: last.2 - first.2,
        lap_time_log_s: log.time_s[last.0] - log_t0,
        samples: sim.len(),
        shift_m,
        trace,
    })
}

/// The time gained or lost in one sector of the lap against the log.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SectorDelta {
    /// The sector's number as users count, from 1.
    pub sector: u32,
    /// Its name: `S1`, `S2`, …
    pub name: String,
    /// Where it begins on the lap, m.
    pub start_m: f64,
    /// Where it ends, m.
    pub end_m: f64,
    /// Simulated time through the part of it the log covers, s.
    pub time_sim_s: f64,
    /// Logged time through the same stretch, s.
    pub time_log_s: f64,
    /// Simulated less logged, s: positive where the simulation is slower (loses time on
    /// the driver), negative where it gains.
    pub delta_s: f64,
}

/// The time delta of `c`'s trace at `distance_m` (linear between samples, held beyond
/// the first and last).
fn delta_at(c: &Comparison, distance_m: f64) -> f64 {
    let t = &c.trace;
    let i = t.partition_point(|p| p[0] < distance_m);
    if i == 0 {
        return t[0][3];
    }
    let Some(b) = t.get(i) else {
        return t[t.len() - 1][3];
    };
    let a = &t[i - 1];
    let f = ((distance_m - a[0]) / (b[0] - a[0]).max(1e-12)).clamp(0.0, 1.0);
    a[3] + f * (b[3] - a[3])
}

/// The time gained or lost in each sector of `lap` against the log `c` compared it with,
/// over the stretch the log covers (a sector's boundaries are held to it): the time delta
/// at its end less that at its start, so that the sectors' deltas sum to the lap's
/// (`lap_time_sim_s − lap_time_log_s`). Empty for a lap of one sector.
pub fn sector_deltas(lap: &Lap, c: &Comparison) -> Vec<SectorDelta> {
    let sectors = lap.sectors();
    if sectors.len() < 2 || c.trace.is_empty() {
        return Vec::new();
    }
    let (d0, d1) = (c.trace[0][0], c.trace[c.trace.len() - 1][0]);
    let held = |d: f64| d.clamp(d0, d1);
    sectors
        .iter()
        .map(|s| {
            let (a, b) = (held(s.start_m), held(s.end_m));
            let time_sim_s = sim_at(lap, b).1 - sim_at(lap, a).1;
            let delta_s = delta_at(c, b) - delta_at(c, a);
            SectorDelta {
                sector: s.sector,
                name: s.name.clone(),
                start_m: s.start_m,
                end_m: s.end_m,
                time_sim_s,
                time_log_s: time_sim_s - delta_s,
                delta_s,
            }
        })
        .collect()
}

/// Bounds of the fitted factors: grip (μ) and motor power, as fractions of the car file's.
pub const GRIP_FACTOR_RANGE: (f64, f64) = (0.5, 1.2);
/// See [`GRIP_FACTOR_RANGE`].
pub const POWER_FACTOR_RANGE: (f64, f64) = (0.3, 1.2);

/// Scale factors fitted so that the simulation matches a logged lap.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// μ of the fitted car over the car file's.
    pub grip_factor: f64,
    /// Motor power of the fitted car over the car file's.
    pub power_factor: f64,
    /// Whether the log pins the grip factor down (the speed error changes with it).
    pub grip_determined: bool,
    /// Whether the log pins the power factor down (a lap that never reaches the power
    /// limit says nothing about it).
    pub power_determined: bool,
    /// The comparison before fitting.
    pub before: Comparison,
    /// The comparison with the fitted factors.
    pub after: Comparison,
    /// The settings that make the fitted car (`tire.mu` or the friction keys of its tyre
    /// model, [`crate::car::CarSpec::grip_scaled`]; `powertrain.max_power_kw`).
    pub overrides: Vec<crate::car::Override>,
}

/// Minimum of `f` on `[lo, hi]` by golden-section search (24 rounds: 1e-5 of the range).
fn golden(lo: f64, hi: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (lo, hi);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..24 {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// Fit grip and power factors that minimise the speed RMSE against `log`, within
/// [`GRIP_FACTOR_RANGE`] and [`POWER_FACTOR_RANGE`], by alternating golden-section
/// searches, on `course` from `car` (the car file with `--set` made).
pub fn fit(
    course: &crate::prepared::Prepared,
    car: &crate::car::CarSpec,
    log: &SpeedLog,
) -> crate::Result<Option<Fit>> {
    use crate::car::Override;
    let mut ws = crate::solver::Workspace::new();
    let overrides = |g: f64, p: f64| -> crate::Result<Vec<Override>> {
        let mut settings = car.grip_scaled(g);
        settings.push(Override::number(
            "powertrain.max_power_kw",
            car.powertrain.max_power_kw * p,
        )?);
        Ok(settings)
    };
    let mut run = |g: f64, p: f64| -> Option<Comparison> {
        let fitted = car.with(&overrides(g, p).ok()?).ok()?;
        let lap = course.lap(&mut ws, &fitted).ok()?;
        compare(&lap, log)
    };
    let Some(before) = run(1.0, 1.0) else {
        return Ok(None);
    };
    let mut rmse = |g: f64, p: f64| run(g, p).map_or(f64::INFINITY, |c| c.speed_rmse_mps);
    let (mut g, mut p) = (1.0, 1.0);
    for _ in 0..3 {
        g = golden(GRIP_FACTOR_RANGE.0, GRIP_FACTOR_RANGE.1, |x| rmse(x, p));
        p = golden(POWER_FACTOR_RANGE.0, POWER_FACTOR_RANGE.1, |x| rmse(g, x));
    }
    let best = rmse(g, p);
    // A factor is pinned down when moving it 10 % either way worsens the fit noticeably.
    let matters = |a: f64, b: f64| a.min(b) > best * 1.005 + 1e-6;
    let grip_determined = matters(rmse(g * 0.9, p), rmse(g * 1.1, p));
    let power_determined = matters(rmse(g, p * 0.9), rmse(g, p * 1.1));
    let Some(after) = run(g, p) else {
        return Ok(None);
    };
    Ok(Some(Fit {
        grip_factor: g,
        power_factor: p,
        grip_determined,
        power_determined,
        before,
        after,
        overrides: overrides(g, p)?,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pearson_and_fisher_bounds_match_hand_values() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert!((pearson(&a, &[2.0, 4.0, 6.0, 8.0, 10.0]).unwrap() - 1.0).abs() < 1e-12);
        assert!((pearson(&a, &[5.0, 4.0, 3.0, 2.0, 1.0]).unwrap() + 1.0).abs() < 1e-12);
        // x against x² about 0 has no linear part: exactly 0, a defined correlation.
        let x = [-2.0, -1.0, 0.0, 1.0, 2.0];
        assert_eq!(pearson(&x, &x.map(|v| v * v)), Some(0.0));
        // r = 0.8067 from 10 000 samples: bounds close around it (thesis §3.4 reports
        // 0.8028–0.8105 for its own sample count).
        let (lo, hi) = fisher_ci95(0.8067, 10_000);
        assert!(lo < 0.8067 && hi > 0.8067 && hi - lo < 0.02, "{lo} {hi}");
        let z = 0.8067_f64.atanh();
        assert!((lo - (z - 1.959963985 / (9997.0_f64).sqrt()).tanh()).abs() < 1e-12);
    }

    /// A constant series has no correlation with anything: `None`, not 0.
    #[test]
    fn a_constant_series_has_no_correlation() {
        let a = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(pearson(&a, &[7.0; 4]), None);
        assert_eq!(pearson(&[7.0; 4], &a), None);
        assert_eq!(pearson(&[1.0], &[2.0]), None);
        assert_eq!(pearson(&[0.0, 1e300], &[0.0, 1e300]), None, "overflow");
    }
}
