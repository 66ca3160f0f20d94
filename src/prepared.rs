//! A course prepared once for many cars (thesis §3.5.2): the track segmented and seen by
//! driver vision (none of which depends on the car), then solved for each car variant of a
//! sweep, a sensitivity, the events or a fit. Pure.

use crate::car::CarSpec;
use crate::error::Result;
use crate::lap::Lap;
use crate::segment::Segment;
use crate::solver::{Profile, Workspace};
use crate::track::Track;
use crate::vehicle::{PointMass, VehicleModel};
use crate::RunOptions;

/// A track with its segments and apexes, and the options to solve it with.
pub struct Prepared<'a> {
    track: &'a Track,
    segments: Vec<Segment>,
    /// Element lengths, m, side by side (for [`Prepared::case`]).
    lengths_m: Vec<f64>,
    /// Element curvatures, 1/m, side by side (for [`Prepared::case`]).
    curvatures_1pm: Vec<f64>,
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
            curvatures_1pm: track.elements.iter().map(|e| e.curvature_1pm).collect(),
            opts,
        }
    }

    /// The track.
    pub fn track(&self) -> &Track {
        self.track
    }

    /// `car`'s lap with every element's results (for events, plots and logs).
    pub fn lap(&self, ws: &mut Workspace, car: &CarSpec) -> Result<Lap> {
        let vehicle = PointMass::new(car);
        let profile = self.solve(ws, &vehicle)?;
        Lap::new(self.track, self.segments.clone(), profile, &vehicle).computed()
    }

    /// `car`'s lap time, top speed, energy and peak power (a sweep's case): the solve and
    /// one pass over its speeds, no per-element report.
    pub fn case(&self, ws: &mut Workspace, car: &CarSpec) -> Result<CaseResult> {
        let vehicle = PointMass::new(car);
        let profile = self.solve(ws, &vehicle)?;
        case_result(
            &self.lengths_m,
            &self.curvatures_1pm,
            &profile.v_mps,
            &vehicle,
        )
        .computed()
    }

    fn solve<'w>(&self, ws: &'w mut Workspace, vehicle: &PointMass) -> Result<&'w Profile> {
        ws.solve(self.track, &self.segments, vehicle, &self.opts.solver)
    }
}

/// The numbers of [`CaseResult`] from node speeds, element by element as
/// [`crate::lap::Lap`] computes them (average speed, constant acceleration, the vehicle's
/// own force and power), to the same bits. Two passes: each element's time and power
/// (independent of each other, so the compiler vectorises it), then the sums and maxima
/// in element order.
fn case_result<V: VehicleModel>(
    lengths_m: &[f64],
    curvatures_1pm: &[f64],
    v_mps: &[f64],
    vehicle: &V,
) -> CaseResult {
    let v_out = v_mps.get(1..).unwrap_or_default();
    let per_element: Vec<[f64; 2]> = lengths_m
        .iter()
        .zip(curvatures_1pm)
        .zip(v_mps)
        .zip(v_out)
        .map(|(((&l, &k), &v_in), &v_out)| {
            let v_ave = 0.5 * (v_in + v_out);
            let a_long = (v_out * v_out - v_in * v_in) / (2.0 * l);
            let force_n = crate::lap::step_force_n(vehicle, v_ave, a_long, k);
            let power_w = vehicle.motor_power_w(v_ave, force_n);
            [l / v_ave, power_w / 1000.0]
        })
        .collect();
    let (mut time_s, mut energy_kj, mut max_power_kw) = (0.0, 0.0, 0.0);
    for &[dt, p] in &per_element {
        time_s += dt;
        energy_kj += p * dt;
        // `>` keeps the larger and skips NaN, as `f64::max` does.
        if p > max_power_kw {
            max_power_kw = p;
        }
    }
    let max_speed_mps = v_mps.iter().fold(0.0, |m, &v| if v > m { v } else { m });
    CaseResult {
        lap_time_s: time_s,
        max_speed_mps,
        energy_kwh: energy_kj / 3600.0,
        max_power_kw,
    }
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
    /// numbers, to the last bit, on an open course and a circuit.
    #[test]
    fn a_case_is_the_summary_of_the_whole_lap() {
        let car = crate::car::my20();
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
            let s = course.lap(&mut ws, &car).unwrap().summary;
            assert_eq!(
                case,
                CaseResult {
                    lap_time_s: s.lap_time_s,
                    max_speed_mps: s.max_speed_mps,
                    energy_kwh: s.energy_kwh,
                    max_power_kw: s.max_power_kw,
                },
                "{}",
                t.name
            );
        }
    }
}
