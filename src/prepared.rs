//! A course prepared once for many cars (thesis §3.5.2): the track segmented and seen by
//! driver vision (none of which depends on the car), then solved for each car variant of a
//! sweep, a sensitivity, the events or a fit. Pure.

use crate::car::CarSpec;
use crate::error::Result;
use crate::lap::Lap;
use crate::segment::Segment;
use crate::solver::{lift_and_coast, LiftAndCoast, Profile, Workspace};
use crate::track::Track;
use crate::vehicle::{Vehicle, VehicleModel};
use crate::RunOptions;

/// A track with its segments and apexes, and the options to solve it with.
pub struct Prepared<'a> {
    track: &'a Track,
    segments: Vec<Segment>,
    /// Element lengths, m, side by side (for [`Prepared::case`]).
    lengths_m: Vec<f64>,
    /// The track is level everywhere ([`Track::is_flat`], asked once).
    flat: bool,
    opts: RunOptions,
}

/// The four numbers of a sweep's row: what a case computes, and nothing more.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseResult {
    /// Lap time, s.
    pub lap_time_s: f64,
    /// Highest speed anywhere, m/s.
    pub max_speed_mps: f64,
    /// Energy drawn by the motor over the lap, kWh.
    pub energy_kwh: f64,
    /// Highest power at the motor, kW.
    pub max_power_kw: f64,
}

impl CaseResult {
    /// The result, if every number in it is finite (otherwise the lap is one that cannot
    /// be computed, as [`crate::lap::Summary::computed`] says).
    pub fn computed(self) -> Result<CaseResult> {
        for (what, v) in [
            ("lap time", self.lap_time_s),
            ("maximum speed", self.max_speed_mps),
            ("energy", self.energy_kwh),
            ("maximum power", self.max_power_kw),
        ] {
            if !v.is_finite() {
                return Err(crate::Error::Unfinishable {
                    message: format!("its {what} cannot be computed (got {v})"),
                });
            }
        }
        Ok(self)
    }
}

impl<'a> Prepared<'a> {
    /// Segment the track and mark its apexes once.
    pub fn new(track: &'a Track, opts: RunOptions) -> Self {
        let mut segments = crate::segment::split(track, &opts.segment);
        crate::vision::mark_apexes(track, &mut segments);
        Prepared {
            track,
            segments,
            lengths_m: track.elements.iter().map(|e| e.length_m).collect(),
            flat: track.is_flat(),
            opts,
        }
    }

    /// The track.
    pub fn track(&self) -> &Track {
        self.track
    }

    /// `car`'s lap with every element's results (for events, plots and logs).
    pub fn lap(&self, ws: &mut Workspace, car: &CarSpec) -> Result<Lap> {
        crate::with_vehicle!(&Vehicle::new(car), |vehicle| {
            let profile = self.solve(ws, vehicle)?;
            Lap::new(self.track, self.segments.clone(), profile, vehicle).computed()
        })
    }

    /// The lap of a built `vehicle` with every element's results, entered at `entry_mps`
    /// where given (a lap of a stint after the first), else started as the options say;
    /// with `coast`, lifting and coasting before every braking point.
    pub fn lap_with(
        &self,
        ws: &mut Workspace,
        vehicle: &Vehicle,
        entry_mps: Option<f64>,
        coast: Option<LiftAndCoast>,
    ) -> Result<Lap> {
        let tol = self.opts.solver.tolerance_mps;
        crate::with_vehicle!(vehicle, |v| {
            let profile = match entry_mps {
                None => self.solve(ws, v)?,
                Some(entry) => ws.solve_entered(self.track, &self.segments, v, tol, entry)?,
            };
            match coast {
                None => Lap::new(self.track, self.segments.clone(), profile, v).computed(),
                Some(plan) => {
                    let mut profile = profile.clone();
                    lift_and_coast(self.track, v, tol, &mut profile, plan);
                    Lap::new(self.track, self.segments.clone(), &profile, v).computed()
                }
            }
        })
    }

    /// `car`'s lap time, top speed, energy and peak power (a sweep's case): the solve and
    /// its row numbers ([`case_result`]), no per-element report. A car with an
    /// accumulator is driven as `lapsim run` drives it, a one-lap stint (slower: its rows
    /// are built to step the pack).
    pub fn case(&self, ws: &mut Workspace, car: &CarSpec) -> Result<CaseResult> {
        if car.accumulator.is_some() {
            // As `lapsim run` drives it: a stint of one lap, at the pack's limit at the
            // lap's lowest state of charge.
            let stint = crate::stint::drive(car, 1, |_, vehicle, entry| {
                self.lap_with(ws, vehicle, entry, None)
            })?;
            let s = &stint.lap.summary;
            return CaseResult {
                lap_time_s: s.lap_time_s,
                max_speed_mps: s.max_speed_mps,
                energy_kwh: s.energy_kwh,
                max_power_kw: s.max_power_kw,
            }
            .computed();
        }
        let vehicle = Vehicle::new(car);
        if !self.flat {
            // The block sums below are the plane's; a road's forces go through the lap.
            let lap = self.lap_with(ws, &vehicle, None, None)?;
            let s = &lap.summary;
            return CaseResult {
                lap_time_s: s.lap_time_s,
                max_speed_mps: s.max_speed_mps,
                energy_kwh: s.energy_kwh,
                max_power_kw: s.max_power_kw,
            }
            .computed();
        }
        crate::with_vehicle!(&vehicle, |vehicle| {
            let profile = self.solve(ws, vehicle)?;
            case_result(&self.lengths_m, &profile.v_mps, vehicle).computed()
        })
    }

    fn solve<'w, V: VehicleModel>(
        &self,
        ws: &'w mut Workspace,
        vehicle: &V,
    ) -> Result<&'w Profile> {
        ws.solve(self.track, &self.segments, vehicle, &self.opts.solver)
    }
}

/// Elements per block of [`case_result`]: their times and energies are computed side by
/// side, then added in driving order (a block's buffer stays in the L1 cache).
const BLOCK: usize = 64;

/// Elements computed together (one AVX register of `f64`, two SSE2 ones).
const LANES: usize = 4;

/// The numbers of [`CaseResult`] from node speeds, element by element as
/// [`crate::lap::Lap`] computes them (average speed, constant acceleration, the vehicle's
/// own force and power), to the same bits, allocating nothing. The time and energy sums
/// are taken in driving order, as the lap's running totals are; the element numbers
/// before them do not depend on one another, so they are computed [`LANES`] at a time
/// (vectorised) into a small buffer first. Maxima do not depend on the order. On an
/// x86-64 CPU with AVX the same code is compiled for AVX (4 elements per instruction):
/// its arithmetic is the same IEEE operations, so its results are the same bits.
fn case_result<V: VehicleModel>(lengths_m: &[f64], v_mps: &[f64], vehicle: &V) -> CaseResult {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked on the line above), all `case_result_avx` needs.
        return unsafe { case_result_avx(lengths_m, v_mps, vehicle) };
    }
    case_result_in_blocks(lengths_m, v_mps, vehicle)
}

/// [`case_result_in_blocks`] compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn case_result_avx<V: VehicleModel>(lengths_m: &[f64], v_mps: &[f64], vehicle: &V) -> CaseResult {
    case_result_in_blocks(lengths_m, v_mps, vehicle)
}

/// [`case_result`] for any CPU, inlined into each caller so that it is compiled for the
/// caller's instruction set.
#[inline(always)]
fn case_result_in_blocks<V: VehicleModel>(
    lengths_m: &[f64],
    v_mps: &[f64],
    vehicle: &V,
) -> CaseResult {
    // Element time (s) and the power (kW) it draws, exactly as `Lap::new` has them.
    let element = |l: f64, v_in: f64, v_out: f64| {
        let v_ave = 0.5 * (v_in + v_out);
        let dt = l / v_ave;
        let a_long = (v_out * v_out - v_in * v_in) / (2.0 * l);
        let force_n = vehicle.tyre_force_n(v_ave, a_long, 0.0, &crate::track::Road::FLAT);
        (dt, vehicle.motor_power_w(v_ave, force_n) / 1000.0)
    };
    let n = lengths_m.len().min(v_mps.len().saturating_sub(1));
    let (ls, v_ins) = (&lengths_m[..n], &v_mps[..n]);
    let v_outs = v_mps.get(1..n + 1).unwrap_or_default();
    // Each element's time (s), energy (kJ) and power (kW) in a block.
    let (mut dt_s, mut de_kj, mut p_kw) = ([0.0f64; BLOCK], [0.0f64; BLOCK], [0.0f64; BLOCK]);
    let (mut time_s, mut energy_kj) = (0.0, 0.0);
    let mut max_power_kw = [0.0f64; LANES];
    for ((l_b, vi_b), vo_b) in ls
        .chunks(BLOCK)
        .zip(v_ins.chunks(BLOCK))
        .zip(v_outs.chunks(BLOCK))
    {
        let m = l_b.len();
        let (dt_s, de_kj, p_kw) = (&mut dt_s[..m], &mut de_kj[..m], &mut p_kw[..m]);
        let inputs = l_b.iter().zip(vi_b).zip(vo_b);
        let outputs = dt_s.iter_mut().zip(de_kj.iter_mut()).zip(p_kw.iter_mut());
        for (((&l, &v_in), &v_out), ((dt_o, de_o), p_o)) in inputs.zip(outputs) {
            let (dt, p) = element(l, v_in, v_out);
            (*dt_o, *de_o, *p_o) = (dt, p * dt, p);
        }
        for (&dt, &de) in dt_s.iter().zip(de_kj.iter()) {
            time_s += dt;
            energy_kj += de;
        }
        lanes_max(&mut max_power_kw, p_kw);
    }
    let mut max_speed_mps = [0.0f64; LANES];
    lanes_max(&mut max_speed_mps, v_mps);
    CaseResult {
        lap_time_s: time_s,
        max_speed_mps: lanes_max(&mut max_speed_mps, &[]),
        energy_kwh: energy_kj / 3600.0,
        max_power_kw: lanes_max(&mut max_power_kw, &[]),
    }
}

/// Raise each of `lanes` to the largest of `xs` in its lane (`>` keeps the larger and
/// skips NaN, as `f64::max` does) and return the largest over the lanes (of
/// finite numbers, the largest of all, in any order).
#[inline(always)]
fn lanes_max(lanes: &mut [f64; LANES], xs: &[f64]) -> f64 {
    let (chunks, rest) = xs.as_chunks::<LANES>();
    for c in chunks {
        for k in 0..LANES {
            if c[k] > lanes[k] {
                lanes[k] = c[k];
            }
        }
    }
    for &x in rest {
        if x > lanes[0] {
            lanes[0] = x;
        }
    }
    lanes
        .iter()
        .fold(0.0, |m: f64, &x| if x > m { x } else { m })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::generate::TrackSpec;

    fn track(text: &str) -> Track {
        let spec: TrackSpec = toml::from_str(text).unwrap();
        Track::from_points(&spec.name, &spec.points(0.5).unwrap(), spec.closed).unwrap()
    }

    /// A sweep's case is the lap's summary without the per-element report: the same four
    /// numbers, to the last bit, on an open course and a circuit, for the single mass and
    /// an axle-model car, by the code this CPU runs (AVX on most x86-64) and by the
    /// portable code (SSE2 or no vector unit).
    #[test]
    fn a_case_is_the_summary_of_the_whole_lap() {
        let ev_rwd: CarSpec = toml::from_str(include_str!("../cars/ev_rwd.toml")).unwrap();
        for car in [crate::car::my20(), ev_rwd] {
            for (text, start) in [
                (
                    include_str!("../tracks/autocross.toml"),
                    crate::solver::Start::Standing,
                ),
                (
                    include_str!("../tracks/oval.toml"),
                    crate::solver::Start::Flying,
                ),
            ] {
                let t = track(text);
                let mut opts = RunOptions::default();
                opts.solver.start = start;
                let course = Prepared::new(&t, opts);
                let mut ws = Workspace::new();
                let case = course.case(&mut ws, &car).unwrap();
                let vehicle = Vehicle::new(&car);
                let profile = course.solve(&mut ws, &vehicle).unwrap();
                let portable = case_result_in_blocks(&course.lengths_m, &profile.v_mps, &vehicle);
                let s = course.lap(&mut ws, &car).unwrap().summary;
                let summary = CaseResult {
                    lap_time_s: s.lap_time_s,
                    max_speed_mps: s.max_speed_mps,
                    energy_kwh: s.energy_kwh,
                    max_power_kw: s.max_power_kw,
                };
                assert_eq!(case, summary, "{} {}", car.name, t.name);
                assert_eq!(portable, summary, "portable: {} {}", car.name, t.name);
            }
        }
    }
}
