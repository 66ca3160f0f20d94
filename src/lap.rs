//! The solved lap: what the car does at every element, and the summary (thesis §2.7 and
//! objective 1: "maximum speed, maximum power, and total power consumed"; MODEL.md §5).
//!
//! Pure: built from the track, the solved [`Profile`] and the vehicle model.

use crate::segment::Segment;
use crate::solver::{Mode, Profile, SolveStats};
use crate::track::Track;
use crate::vehicle::{Limit, VehicleModel};

/// What the car does over one element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementResult {
    /// Element index, from 0.
    pub element: usize,
    /// Segment index, from 0.
    pub segment: usize,
    /// The solver mode that set this element.
    pub mode: Mode,
    /// Position of the element's end, m.
    pub x_m: f64,
    /// Position of the element's end, m.
    pub y_m: f64,
    /// Distance from the start to the element's end, m.
    pub distance_m: f64,
    /// Turn radius, m (∞ on a straight).
    pub radius_m: f64,
    /// Speed entering the element, m/s.
    pub v_in_mps: f64,
    /// Average speed, (v_in + v_out)/2, m/s.
    pub v_ave_mps: f64,
    /// Speed leaving the element, m/s.
    pub v_out_mps: f64,
    /// Time from the start to the element's end, s.
    pub time_s: f64,
    /// Longitudinal acceleration, (v_out² − v_in²)/(2d), m/s² (drag included).
    pub a_long_mps2: f64,
    /// Lateral acceleration v_ave²/R, m/s², positive turning left.
    pub a_lat_mps2: f64,
    /// Longitudinal tyre force, m·a_long + drag (and rolling resistance and the grade's
    /// pull m g sin θ), N: positive drives, negative brakes.
    pub force_n: f64,
    /// Power at the motor, kW (0 when braking).
    pub power_kw: f64,
    /// Energy drawn by the motor from the start to the element's end, kJ.
    pub energy_kj: f64,
    /// Gear at the average speed, 1 = first (a single-gear car is always in 1).
    pub gear: usize,
    /// Motor (engine) speed at the average speed, rpm.
    pub motor_rpm: f64,
    /// What limits the car on the element ([`VehicleModel::operating`]).
    pub limit: Limit,
    /// Normal load on the front axle at the element's speed and accelerations, N.
    pub fz_front_n: f64,
    /// Normal load on the rear axle, N.
    pub fz_rear_n: f64,
    /// Height of the element's end above the start, m.
    pub z_m: f64,
    /// Grade, % (100 tan θ, positive uphill).
    pub grade_pct: f64,
    /// Bank, degrees (positive where the road falls to the left).
    pub bank_deg: f64,
    /// The factor on the tyres' μ.
    pub grip_factor: f64,
    /// Sector, from 0 ([`crate::track::Road::sector`]; `velocity.csv` counts from 1).
    pub sector: u32,
}

/// The headline numbers of a lap.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Lap time, s.
    pub lap_time_s: f64,
    /// Lap length, m.
    pub distance_m: f64,
    /// Highest speed anywhere, m/s.
    pub max_speed_mps: f64,
    /// Lowest element-average speed, m/s (element averages, so a standing start does not
    /// report 0: it reports the first element's average).
    pub min_speed_mps: f64,
    /// Distance over lap time, m/s.
    pub mean_speed_mps: f64,
    /// Highest power at the motor, kW.
    pub max_power_kw: f64,
    /// Energy drawn by the motor over the lap, kWh.
    pub energy_kwh: f64,
    /// Number of segments.
    pub segments: usize,
    /// Number of elements.
    pub elements: usize,
}

/// A solved lap.
#[derive(Debug, Clone, PartialEq)]
pub struct Lap {
    /// One row per element, in driving order.
    pub elements: Vec<ElementResult>,
    /// Headline numbers.
    pub summary: Summary,
    /// The segments with their apexes.
    pub segments: Vec<Segment>,
    /// Work the solver did.
    pub stats: SolveStats,
}

/// The results of every element in order, each with its segment index.
fn rows<'a, V: VehicleModel + ?Sized>(
    track: &'a Track,
    segments: &'a [Segment],
    profile: &'a Profile,
    vehicle: &'a V,
) -> impl Iterator<Item = ElementResult> + 'a {
    let (mut time_s, mut energy_kj) = (0.0, 0.0);
    let indexed = segments
        .iter()
        .enumerate()
        .flat_map(|(si, seg)| seg.elements().map(move |e| (si, e)));
    indexed.map(move |(segment, e)| {
        let el = &track.elements[e];
        let (v_in, v_out) = (profile.v_mps[e], profile.v_mps[e + 1]);
        let v_ave = 0.5 * (v_in + v_out);
        let dt = el.length_m / v_ave;
        let a_long = (v_out * v_out - v_in * v_in) / (2.0 * el.length_m);
        let force_n = vehicle.tyre_force_n(v_ave, a_long, el.curvature_1pm, &el.road);
        let mut op = vehicle.operating(v_ave, a_long, el.curvature_1pm, &el.road);
        if let Some(&band) = profile.held_gear.get(e) {
            (op.gear, op.motor_rpm) = vehicle.held_gear_and_rpm(v_ave, usize::from(band));
        }
        let power_kw = vehicle.motor_power_w(v_ave, force_n) / 1000.0;
        time_s += dt;
        energy_kj += power_kw * dt;
        ElementResult {
            element: e,
            segment,
            mode: profile.mode[e],
            x_m: el.end.x,
            y_m: el.end.y,
            distance_m: el.end_distance_m,
            radius_m: el.radius_m(),
            v_in_mps: v_in,
            v_ave_mps: v_ave,
            v_out_mps: v_out,
            time_s,
            a_long_mps2: a_long,
            a_lat_mps2: v_ave * v_ave * el.curvature_1pm,
            force_n,
            power_kw,
            energy_kj,
            gear: op.gear,
            motor_rpm: op.motor_rpm,
            limit: op.limit,
            fz_front_n: op.fz_front_n,
            fz_rear_n: op.fz_rear_n,
            z_m: el.road.z_end_m,
            grade_pct: el.road.grade_pct(),
            bank_deg: el.road.bank_rad().to_degrees(),
            grip_factor: el.road.grip_factor(),
            sector: el.road.sector,
        }
    })
}

/// The summary of a solved profile without keeping the per-element rows (for sweeps).
pub fn summarize<V: VehicleModel + ?Sized>(
    track: &Track,
    segments: &[Segment],
    profile: &Profile,
    vehicle: &V,
) -> Summary {
    summary_of(
        track.length_m(),
        segments.len(),
        rows(track, segments, profile, vehicle),
    )
}

/// The summary of `rows` (in driving order from the start) over `distance_m`, in
/// `segments` segments: the one computation of a [`Summary`], for a whole lap and for
/// the first elements of one ([`Lap::head`]).
fn summary_of(
    distance_m: f64,
    segments: usize,
    rows: impl Iterator<Item = ElementResult>,
) -> Summary {
    let mut s = Summary {
        lap_time_s: 0.0,
        distance_m,
        max_speed_mps: 0.0,
        min_speed_mps: f64::INFINITY,
        mean_speed_mps: 0.0,
        max_power_kw: 0.0,
        energy_kwh: 0.0,
        segments,
        elements: 0,
    };
    for r in rows {
        s.lap_time_s = r.time_s;
        s.energy_kwh = r.energy_kj / 3600.0;
        s.max_speed_mps = s.max_speed_mps.max(r.v_in_mps).max(r.v_out_mps);
        s.min_speed_mps = s.min_speed_mps.min(r.v_ave_mps);
        s.max_power_kw = s.max_power_kw.max(r.power_kw);
        s.elements += 1;
    }
    s.mean_speed_mps = s.distance_m / s.lap_time_s;
    s
}

/// The error for a number of a lap that could not be computed (NaN or infinite): a lap
/// is reported as one that cannot be driven, never written with such a number.
fn not_computed(what: &str, value: f64) -> crate::Error {
    crate::Error::Unfinishable {
        message: format!("its {what} cannot be computed (got {value})"),
    }
}

impl Summary {
    /// The summary, if every number in it is finite.
    pub fn computed(self) -> crate::Result<Summary> {
        for (what, v) in [
            ("lap time", self.lap_time_s),
            ("distance", self.distance_m),
            ("maximum speed", self.max_speed_mps),
            ("minimum speed", self.min_speed_mps),
            ("mean speed", self.mean_speed_mps),
            ("maximum power", self.max_power_kw),
            ("energy", self.energy_kwh),
        ] {
            if !v.is_finite() {
                return Err(not_computed(what, v));
            }
        }
        Ok(self)
    }
}

impl Lap {
    /// The lap, if its summary and every element's numbers are finite (a straight's
    /// radius is infinite, never NaN).
    pub fn computed(self) -> crate::Result<Lap> {
        for r in &self.elements {
            if r.radius_m.is_nan() {
                return Err(not_computed(
                    &format!("radius at element {}", r.element),
                    r.radius_m,
                ));
            }
            for (what, v) in [
                ("position", r.x_m),
                ("position", r.y_m),
                ("distance", r.distance_m),
                ("speed", r.v_in_mps),
                ("speed", r.v_ave_mps),
                ("speed", r.v_out_mps),
                ("time", r.time_s),
                ("acceleration", r.a_long_mps2),
                ("acceleration", r.a_lat_mps2),
                ("force", r.force_n),
                ("power", r.power_kw),
                ("energy", r.energy_kj),
                ("motor speed", r.motor_rpm),
                ("front axle load", r.fz_front_n),
                ("rear axle load", r.fz_rear_n),
                ("height", r.z_m),
                ("grade", r.grade_pct),
                ("bank", r.bank_deg),
                ("grip factor", r.grip_factor),
            ] {
                if !v.is_finite() {
                    return Err(not_computed(&format!("{what} at element {}", r.element), v));
                }
            }
        }
        let summary = self.summary.computed()?;
        Ok(Lap { summary, ..self })
    }
}

impl Lap {
    /// Assemble the per-element results from a solved profile.
    pub fn new<V: VehicleModel + ?Sized>(
        track: &Track,
        segments: Vec<Segment>,
        profile: &Profile,
        vehicle: &V,
    ) -> Lap {
        let elements: Vec<ElementResult> = rows(track, &segments, profile, vehicle).collect();
        let summary = summary_of(track.length_m(), segments.len(), elements.iter().copied());
        Lap {
            elements,
            summary,
            segments,
            stats: profile.stats,
        }
    }
}

/// The time through one sector of a lap: a run of elements in the same sector.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SectorTime {
    /// The sector's number as users count, from 1 (`sector` in `velocity.csv`).
    pub sector: u32,
    /// Its name: `S1`, `S2`, …
    pub name: String,
    /// Where it begins (the start of its first element), m.
    pub start_m: f64,
    /// Where it ends (the end of its last element), m.
    pub end_m: f64,
    /// Time through it: the time at its end less the time at its start, s.
    pub time_s: f64,
    /// Lowest element-average speed in it, m/s (as the summary's `min_speed_mps`).
    pub min_speed_mps: f64,
    /// Highest speed in it, m/s.
    pub max_speed_mps: f64,
}

impl Lap {
    /// The lap's sectors in driving order, one per run of elements in the same
    /// [`ElementResult::sector`] (a lap of one sector: one, the whole lap). Their times
    /// are differences of the elements' cumulative times at their boundaries, so they sum
    /// to the lap time.
    pub fn sectors(&self) -> Vec<SectorTime> {
        let mut out: Vec<SectorTime> = Vec::new();
        let (mut t0, mut d0) = (0.0, 0.0);
        for (i, r) in self.elements.iter().enumerate() {
            let new = i == 0 || self.elements[i - 1].sector != r.sector;
            if new {
                if i > 0 {
                    let p = &self.elements[i - 1];
                    (t0, d0) = (p.time_s, p.distance_m);
                }
                out.push(SectorTime {
                    sector: r.sector + 1,
                    name: format!("S{}", r.sector + 1),
                    start_m: d0,
                    end_m: d0,
                    time_s: 0.0,
                    min_speed_mps: f64::INFINITY,
                    max_speed_mps: 0.0,
                });
            }
            let s = out.last_mut().expect("pushed above");
            s.end_m = r.distance_m;
            s.time_s = r.time_s - t0;
            s.min_speed_mps = s.min_speed_mps.min(r.v_ave_mps);
            s.max_speed_mps = s.max_speed_mps.max(r.v_in_mps).max(r.v_out_mps);
        }
        out
    }
}

impl Lap {
    /// Time (s) and motor energy (kWh) from the start to `distance_m` along the lap, for
    /// splits between nodes (a timed lap inside a longer run, a staged start). Within an
    /// element the acceleration is constant, as the distance step assumes, so the time
    /// to a point in it is 2x / (v_in + v(x)) with v(x)² = v_in² + 2·a·x. Distances
    /// outside the lap are clamped to it.
    pub fn at_distance(&self, distance_m: f64) -> (f64, f64) {
        let Some(last) = self.elements.last() else {
            return (0.0, 0.0);
        };
        let s = distance_m.clamp(0.0, last.distance_m);
        let e = self
            .elements
            .partition_point(|r| r.distance_m < s)
            .min(self.elements.len() - 1);
        let r = &self.elements[e];
        let (t0, e0_kj, s0) = match e {
            0 => (0.0, 0.0, 0.0),
            _ => {
                let p = &self.elements[e - 1];
                (p.time_s, p.energy_kj, p.distance_m)
            }
        };
        let x = (s - s0).max(0.0);
        let v_x = (r.v_in_mps * r.v_in_mps + 2.0 * r.a_long_mps2 * x)
            .max(0.0)
            .sqrt();
        let dt = if x > 0.0 {
            2.0 * x / (r.v_in_mps + v_x)
        } else {
            0.0
        };
        (t0 + dt, (e0_kj + r.power_kw * dt) / 3600.0)
    }

    /// Append `next` (driven after this lap ends) as one run: its elements, segments,
    /// distances, times and energies go on from this lap's end; the summary is the whole
    /// run's.
    pub fn append(&mut self, next: &Lap) {
        let (n, segs) = (self.elements.len(), self.segments.len());
        let (d0, t0, e0) = self
            .elements
            .last()
            .map_or((0.0, 0.0, 0.0), |r| (r.distance_m, r.time_s, r.energy_kj));
        self.elements
            .extend(next.elements.iter().map(|r| ElementResult {
                element: r.element + n,
                segment: r.segment + segs,
                distance_m: r.distance_m + d0,
                time_s: r.time_s + t0,
                energy_kj: r.energy_kj + e0,
                ..*r
            }));
        self.segments.extend(next.segments.iter().map(|s| Segment {
            first: s.first + n,
            last: s.last + n,
            apex: s.apex.map(|a| a + n),
            ..*s
        }));
        // The whole run's summary from the two (what `summary_of` gives over all rows).
        let (a, b) = (self.summary, next.summary);
        let last = self.elements.last().copied();
        self.summary = Summary {
            lap_time_s: last.map_or(0.0, |r| r.time_s),
            distance_m: d0 + b.distance_m,
            max_speed_mps: a.max_speed_mps.max(b.max_speed_mps),
            min_speed_mps: a.min_speed_mps.min(b.min_speed_mps),
            mean_speed_mps: 0.0,
            max_power_kw: a.max_power_kw.max(b.max_power_kw),
            energy_kwh: last.map_or(0.0, |r| r.energy_kj / 3600.0),
            segments: self.segments.len(),
            elements: self.elements.len(),
        };
        self.summary.mean_speed_mps = self.summary.distance_m / self.summary.lap_time_s;
        let (a, b) = (&mut self.stats, &next.stats);
        a.step.steps += b.step.steps;
        a.step.evaluations += b.step.evaluations;
        a.step.bisections += b.step.bisections;
        a.repaired_elements += b.repaired_elements;
        a.passes += b.passes;
    }

    /// The first `elements` elements of this lap as a lap of their own (the first laps
    /// of an endurance run, for plots a 22 km trace would crowd): rows as they are,
    /// segments cut at the end, the summary over those rows.
    pub fn head(&self, elements: usize) -> Lap {
        Lap {
            elements: self.elements[..elements.min(self.elements.len())].to_vec(),
            segments: self.segments.clone(),
            ..*self
        }
        .truncated(elements)
    }

    /// [`Lap::head`] of this lap without copying its rows.
    pub fn truncated(mut self, elements: usize) -> Lap {
        let n = elements.min(self.elements.len());
        self.elements.truncate(n);
        self.segments.retain(|s| s.first < n);
        for s in &mut self.segments {
            s.last = s.last.min(n - 1);
            s.apex = s.apex.filter(|&a| a < n);
        }
        let distance_m = self.elements.last().map_or(0.0, |r| r.distance_m);
        self.summary = summary_of(
            distance_m,
            self.segments.len(),
            self.elements.iter().copied(),
        );
        self
    }
}
