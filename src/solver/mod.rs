//! Solver stage: the four-mode distance-step velocity solver (thesis §2.6.5; MODEL.md §5).
//!
//! Segments are solved in order. In each: the apex speed (`start`), braking steps back
//! from the apex (`backward`) capped by the max-speed vector from the segment's entry
//! (`max_speed`), accelerating steps on from the apex (`forward`), and braking repairs
//! (`backward_only`) wherever a segment begins slower than the previous one ended, or a
//! turn after the apex needs a lower speed than the car would reach. Speeds live on the
//! nodes between elements, so v_out(n) = v_in(n + 1) holds by construction.
//!
//! Where the thesis departs from physics, MODEL.md decides: an element the car would
//! reach too fast becomes a constraint reached by braking, and every speed is capped by
//! the element's apex speed and the rpm limit. The result is the greatest profile the car
//! can drive, so it does not depend on where the segments are cut. No I/O here.

mod backward;
mod backward_only;
pub mod coast;
mod forward;
mod max_speed;
mod periodic;
mod shift;
mod start;
pub mod step;

use crate::error::{Error, Result};
use crate::segment::Segment;
use crate::track::{Element, Track};
use crate::vehicle::VehicleModel;
pub use coast::{lift_and_coast, LiftAndCoast};
pub use step::StepStats;

/// Default tolerance on the distance-step remainder, m/s (the thesis used 0.1).
pub const DEFAULT_TOLERANCE_MPS: f64 = 1e-3;

/// An element driven slower than this on average (0.5 m would take 50 s) means the car
/// has effectively stopped: the lap is reported as one it cannot complete.
pub const MIN_SPEED_MPS: f64 = 0.01;

/// Deceleration beyond coasting that counts as braking, m/s².
const BRAKING_MPS2: f64 = 1e-3;

/// Whether element `el` driven from `v0_mps` to `v1_mps` slows harder than coasting
/// would (the brakes are on): (v1² − v0²)/(2d) < coast − margin, without a division (the
/// shift pass and lift-and-coast both ask).
#[inline]
fn brakes<V: VehicleModel + ?Sized>(
    vehicle: &V,
    inv_mass: f64,
    v0_mps: f64,
    v1_mps: f64,
    el: &Element,
) -> bool {
    // On the level (or uphill) coasting slows the car, so braking needs a falling speed;
    // down a descent the brakes may hold a speed or let it rise more slowly.
    (v1_mps < v0_mps || el.road.sin_grade() < 0.0) && {
        let coast_mps2 =
            vehicle.coast_force_n(0.5 * (v0_mps + v1_mps), el.curvature_1pm, &el.road) * inv_mass;
        v1_mps * v1_mps - v0_mps * v0_mps < 2.0 * el.length_m * (coast_mps2 - BRAKING_MPS2)
    }
}

/// How the lap begins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// From rest at the first point.
    Standing,
    /// Already moving: on a circuit the speed at the line is the same at both ends of
    /// the lap; on an open track the car crosses the line as fast as it can be there.
    Flying,
}

/// Options of the solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Remainder below which a distance step counts as solved, m/s.
    pub tolerance_mps: f64,
    /// Standing or flying start.
    pub start: Start,
}

/// Tolerances the solver accepts, m/s: below 1e-9 the remainder is lost in rounding.
pub const TOLERANCE_RANGE_MPS: std::ops::RangeInclusive<f64> = 1e-9..=1.0;

impl SolverOptions {
    /// Refuse a tolerance outside [`TOLERANCE_RANGE_MPS`].
    pub fn validate(&self) -> Result<()> {
        let tol = self.tolerance_mps;
        if tol.is_finite() && TOLERANCE_RANGE_MPS.contains(&tol) {
            Ok(())
        } else {
            Err(Error::Usage {
                flag: "tolerance",
                message: format!("must be between 1e-9 and 1 m/s (got {tol})"),
            })
        }
    }
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            tolerance_mps: DEFAULT_TOLERANCE_MPS,
            start: Start::Standing,
        }
    }
}

/// The solver mode that last set an element's speeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The apex element, in pure lateral acceleration.
    Start,
    /// Braking towards the apex.
    Backward,
    /// Accelerating away from the apex (or along a straight).
    Forward,
    /// Braking repair overwriting a faster, earlier solution.
    BackwardOnly,
    /// Coasting before a braking point (the lift-and-coast energy strategy).
    Coast,
}

impl Mode {
    /// Name as written in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Start => "start",
            Mode::Backward => "backward",
            Mode::Forward => "forward",
            Mode::BackwardOnly => "backward_only",
            Mode::Coast => "coast",
        }
    }
}

/// Counts of the solver's work.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolveStats {
    /// Distance steps and force evaluations.
    pub step: StepStats,
    /// Elements rewritten by backward-only repairs.
    pub repaired_elements: u64,
    /// Passes over the lap (more than one only for a flying lap on a circuit).
    pub passes: u32,
}

/// The solved speeds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Profile {
    /// Speed at each node, m/s: node `i` is where element `i` begins, node `n` where the
    /// last element ends. Element `i` has v_in = `v_mps[i]`, v_out = `v_mps[i + 1]`.
    pub v_mps: Vec<f64>,
    /// The mode that set each element.
    pub mode: Vec<Mode>,
    /// The gear each element is driven in, as the shift pass held it (an index into
    /// [`crate::vehicle::VehicleModel::upshift_speeds_mps`]' bands: 0 below the first);
    /// empty for a car without shifts, whose gear is the best at its speed.
    pub held_gear: Vec<u8>,
    /// Work done.
    pub stats: SolveStats,
}

/// Solve the velocity profile of `track` split into `segments` (with apexes marked).
/// Segments must cover the elements in order, each once. For many solves (sweeps), use a
/// [`Workspace`], which allocates nothing once its buffers have grown.
pub fn solve<V: VehicleModel + ?Sized>(
    track: &Track,
    segments: &[Segment],
    vehicle: &V,
    opts: &SolverOptions,
) -> Result<Profile> {
    let mut ws = Workspace::default();
    ws.solve(track, segments, vehicle, opts)?;
    Ok(ws.profile)
}

/// Buffers reused from one solve to the next.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    node_cap: Vec<f64>,
    /// The elements' curvatures side by side, then their speed limits (the node caps of a
    /// flat track are computed from them, vectorised).
    curvature: Vec<f64>,
    profile: Profile,
}

impl Workspace {
    /// An empty workspace; its buffers grow to the largest track solved in it.
    pub fn new() -> Self {
        Self::default()
    }

    /// Solve as [`solve`] does, into this workspace's buffers; the profile stays here.
    pub fn solve<V: VehicleModel + ?Sized>(
        &mut self,
        track: &Track,
        segments: &[Segment],
        vehicle: &V,
        opts: &SolverOptions,
    ) -> Result<&Profile> {
        self.solve_with(track, segments, vehicle, opts, None)
    }

    /// Solve an open `track` entered at `v_entry_mps` (capped by the first node's limit):
    /// a lap of a stint, which begins at the speed the lap before it crossed the line.
    pub fn solve_entered<V: VehicleModel + ?Sized>(
        &mut self,
        track: &Track,
        segments: &[Segment],
        vehicle: &V,
        tolerance_mps: f64,
        v_entry_mps: f64,
    ) -> Result<&Profile> {
        let opts = SolverOptions {
            tolerance_mps,
            start: Start::Standing,
        };
        self.solve_with(track, segments, vehicle, &opts, Some(v_entry_mps))
    }

    fn solve_with<V: VehicleModel + ?Sized>(
        &mut self,
        track: &Track,
        segments: &[Segment],
        vehicle: &V,
        opts: &SolverOptions,
        entry_mps: Option<f64>,
    ) -> Result<&Profile> {
        check_segments(track, segments)?;
        opts.validate()?;
        // One pass gathers the curvatures and finds whether the track is flat.
        let mut curvature = std::mem::take(&mut self.curvature);
        curvature.clear();
        let mut flat = true;
        curvature.extend(track.elements.iter().map(|e| {
            flat &= e.road.is_flat_bits();
            e.curvature_1pm
        }));
        self.curvature = curvature;
        if flat {
            // The plane's forces, compiled with the road known flat.
            let plane = crate::vehicle::OnPlane(vehicle);
            return self.solve_on(track, segments, &plane, opts, entry_mps, true);
        }
        self.solve_on(track, segments, vehicle, opts, entry_mps, false)
    }

    fn solve_on<V: VehicleModel + ?Sized>(
        &mut self,
        track: &Track,
        segments: &[Segment],
        vehicle: &V,
        opts: &SolverOptions,
        entry_mps: Option<f64>,
        flat: bool,
    ) -> Result<&Profile> {
        // A flying lap of a circuit joins its end to its start. Any other lap of a
        // circuit goes on past the line too: it crosses it no faster than the car can
        // still brake for what follows (MODEL.md §5).
        let periodic = entry_mps.is_none() && opts.start == Start::Flying && track.closed;
        let mut s = Solver::new(track, vehicle, opts.tolerance_mps, self, flat, periodic);
        match (entry_mps, opts.start, track.closed) {
            (Some(v), _, _) => s.solve_open(segments, v),
            (None, Start::Standing, _) => s.solve_open(segments, 0.0),
            (None, Start::Flying, false) => s.solve_open(segments, s.sustainable_speed(0)),
            (None, Start::Flying, true) => s.solve_periodic(segments),
        }
        s.apply_shifts();
        let moving = s.check_moving();
        s.finish(self);
        moving.map(|()| &self.profile)
    }
}

fn check_segments(track: &Track, segments: &[Segment]) -> Result<()> {
    let n = track.elements.len();
    let mut next = 0;
    for seg in segments {
        let apex_ok = seg.apex.is_none_or(|a| seg.elements().contains(&a));
        if seg.first != next || seg.last < seg.first || seg.last >= n || !apex_ok {
            return Err(Error::Internal {
                message: format!("bad segment {seg:?} (expected to start at {next})"),
            });
        }
        next = seg.last + 1;
    }
    if next != n {
        return Err(Error::Internal {
            message: format!("segments end at element {next} of {n}"),
        });
    }
    Ok(())
}

/// Working state of one solve.
struct Solver<'a, V: ?Sized> {
    track: &'a Track,
    vehicle: &'a V,
    tol: f64,
    /// 1 / mass, 1/kg.
    inv_mass: f64,
    /// Speed limit of each node: the lower of its two elements' limits (each element's
    /// the lower of its apex speed and the rpm cap).
    node_cap: Vec<f64>,
    /// Node speeds being solved.
    v: Vec<f64>,
    mode: Vec<Mode>,
    /// The shift pass's gear per element (empty without shifts).
    held_gear: Vec<u8>,
    stats: SolveStats,
    /// Changes of speed over the last steps each way: the next steps' first guesses.
    guess_accel: Predictor,
    guess_decel: Predictor,
}

/// Each flat element's curvature replaced by its speed limit, in place. A function of its
/// own so that the buffer is known to alias nothing (the vehicle's numbers stay in
/// registers and the loop is vectorised).
#[inline]
fn flat_element_caps<V: VehicleModel + ?Sized>(vehicle: &V, curvature_to_cap: &mut [f64]) {
    for x in curvature_to_cap.iter_mut() {
        *x = vehicle.element_cap_mps(*x, &crate::track::Road::FLAT);
    }
}

/// What a distance step needs besides its element: copied out of the [`Solver`] so that
/// the modes' loops keep it in registers while they write the profile.
struct Physics<'a, V: ?Sized> {
    vehicle: &'a V,
    inv_mass: f64,
    tol: f64,
}

impl<V: VehicleModel + ?Sized> Physics<'_, V> {
    /// Accelerating step over element `el` (index `e`) from `v_in_mps`, wanted up to
    /// `limit_mps`: the speed at its end or `limit_mps`, whichever is lower.
    #[inline(always)]
    fn forward(
        &self,
        el: &Element,
        e: usize,
        v_in_mps: f64,
        limit_mps: f64,
        pred: &mut Predictor,
        stats: &mut StepStats,
    ) -> f64 {
        let (vehicle, k, inv_m) = (self.vehicle, el.curvature_1pm, self.inv_mass);
        let road = &el.road;
        let accel = |v: f64| vehicle.accel_force_n(v, k, road) * inv_m;
        let guess = v_in_mps + pred.predict();
        let (d, tol) = (el.length_m, self.tol);
        let (v, free, _) = step::solve_capped(v_in_mps, d, guess, limit_mps, tol, stats, accel);
        pred.record(e, free - v_in_mps);
        v
    }

    /// Braking step over element `el` (index `e`) backwards from `v_out_mps`, wanted up
    /// to `limit_mps`: the speed at its start or `limit_mps`, whichever is lower.
    #[inline(always)]
    fn backward(
        &self,
        el: &Element,
        e: usize,
        v_out_mps: f64,
        limit_mps: f64,
        pred: &mut Predictor,
        stats: &mut StepStats,
    ) -> f64 {
        let (vehicle, k, inv_m) = (self.vehicle, el.curvature_1pm, self.inv_mass);
        let road = &el.road;
        let decel = |v: f64| vehicle.brake_force_n(v, k, road) * inv_m;
        let guess = v_out_mps + pred.predict();
        let (d, tol) = (el.length_m, self.tol);
        let (v, free, _) = step::solve_capped(v_out_mps, d, guess, limit_mps, tol, stats, decel);
        pred.record(e, free - v_out_mps);
        v
    }
}

/// Predicts a step's change of speed (far end minus known end) from the last two steps
/// taken in the same direction by linear extrapolation: forces change smoothly along the
/// track, and where they do not (a new pass, a turn's entry) the step's own iteration
/// corrects the guess. A step that does not follow on from the last one (a new run of
/// steps elsewhere) starts the extrapolation afresh: its successor is predicted by its
/// change alone.
#[derive(Debug, Clone, Copy, Default)]
struct Predictor {
    last: f64,
    before: f64,
    /// Element of the last step.
    at: usize,
}

impl Predictor {
    #[inline]
    fn predict(&self) -> f64 {
        2.0 * self.last - self.before
    }

    #[inline]
    fn record(&mut self, e: usize, dv: f64) {
        let follows = e.wrapping_sub(self.at).wrapping_add(1) <= 2;
        self.before = if follows { self.last } else { dv };
        self.last = dv;
        self.at = e;
    }
}

impl<'a, V: VehicleModel + ?Sized> Solver<'a, V> {
    /// Set up a solve in the buffers of `ws` (taken for the solve, given back by
    /// [`Solver::finish`]); nothing is allocated when they are already large enough. On a
    /// `flat` track `ws.curvature` holds the elements' curvatures. On a circuit the line's
    /// first node also takes the last element's limit, and its last node the first
    /// element's on a `periodic` lap, else the braking envelope of the lap after it.
    fn new(
        track: &'a Track,
        vehicle: &'a V,
        tol: f64,
        ws: &mut Workspace,
        flat: bool,
        periodic: bool,
    ) -> Self {
        let n = track.elements.len();
        // One pass: each node takes the lower of the limits of the elements either side
        // (the rpm cap beyond the ends).
        let mut node_cap = std::mem::take(&mut ws.node_cap);
        node_cap.clear();
        let mut before = vehicle.speed_cap_mps();
        if flat {
            // Each element's cap (a map, vectorised), then each node the lower of its two.
            flat_element_caps(vehicle, &mut ws.curvature);
            node_cap.extend(ws.curvature.iter().map(|&here| {
                let cap = before.min(here);
                before = here;
                cap
            }));
        } else {
            node_cap.extend(track.elements.iter().map(|el| {
                let here = vehicle.element_cap_mps(el.curvature_1pm, &el.road);
                let cap = before.min(here);
                before = here;
                cap
            }));
        }
        node_cap.push(before.min(vehicle.speed_cap_mps()));
        if track.closed {
            // The line follows the last element on every lap of a circuit; only a
            // flying lap's end is its start (any other ends where the car can still
            // brake for what follows: `cap_line_by_what_follows`).
            node_cap[0] = node_cap[0].min(node_cap[n]);
            if periodic {
                node_cap[n] = node_cap[0];
            }
        }
        // Every node and element is written by the pass before it is read: no clearing.
        let mut v = std::mem::take(&mut ws.profile.v_mps);
        v.resize(n + 1, 0.0);
        let mut mode = std::mem::take(&mut ws.profile.mode);
        mode.resize(n, Mode::Forward);
        let mut held_gear = std::mem::take(&mut ws.profile.held_gear);
        held_gear.clear();
        let mut solver = Solver {
            track,
            vehicle,
            tol,
            inv_mass: 1.0 / vehicle.mass_kg(),
            node_cap,
            v,
            mode,
            held_gear,
            stats: SolveStats::default(),
            guess_accel: Predictor::default(),
            guess_decel: Predictor::default(),
        };
        if track.closed && !periodic {
            solver.cap_line_by_what_follows();
        }
        solver
    }

    /// Give the buffers back to the workspace, the solved profile in it.
    fn finish(self, ws: &mut Workspace) {
        ws.node_cap = self.node_cap;
        ws.profile = Profile {
            v_mps: self.v,
            mode: self.mode,
            held_gear: self.held_gear,
            stats: self.stats,
        };
    }

    /// One pass over the lap from `v_start_mps` at the first node.
    fn solve_open(&mut self, segments: &[Segment], v_start_mps: f64) {
        self.stats.passes += 1;
        self.v[0] = v_start_mps.min(self.node_cap[0]);
        for seg in segments {
            self.solve_segment(seg);
        }
    }

    /// The four modes on one segment whose entry speed (its first node) is already set.
    fn solve_segment(&mut self, seg: &Segment) {
        match seg.apex {
            Some(apex) => {
                let entry_mps = self.v[seg.first];
                let v_apex_in = self.start(apex);
                let v_first = self.backward(seg, apex, v_apex_in);
                self.cap_by_max_speed(seg, apex, entry_mps);
                // The first node is the previous segment's exit: lowering it is a
                // discontinuity, repaired backward.
                self.lower(seg.first, v_first);
                self.forward(apex + 1, seg.last);
            }
            None => self.forward(seg.first, seg.last),
        }
    }

    /// What a step needs besides the element and the predictor.
    #[inline(always)]
    fn physics(&self) -> Physics<'a, V> {
        Physics {
            vehicle: self.vehicle,
            inv_mass: self.inv_mass,
            tol: self.tol,
        }
    }

    /// Accelerating step over element `e` from `v_in_mps`, wanted up to `limit_mps`: the
    /// speed at its end or `limit_mps`, whichever is lower.
    #[inline(always)]
    fn step_forward(&mut self, e: usize, v_in_mps: f64, limit_mps: f64) -> f64 {
        let (physics, el) = (self.physics(), &self.track.elements[e]);
        let (pred, stats) = (&mut self.guess_accel, &mut self.stats.step);
        physics.forward(el, e, v_in_mps, limit_mps, pred, stats)
    }

    /// Braking step over element `e` backwards from `v_out_mps`, wanted up to
    /// `limit_mps`: the speed at its start or `limit_mps`, whichever is lower.
    #[inline(always)]
    fn step_backward(&mut self, e: usize, v_out_mps: f64, limit_mps: f64) -> f64 {
        let (physics, el) = (self.physics(), &self.track.elements[e]);
        let (pred, stats) = (&mut self.guess_decel, &mut self.stats.step);
        physics.backward(el, e, v_out_mps, limit_mps, pred, stats)
    }

    /// The fastest the car can hold on element `e`: its limit, or lower where full
    /// throttle cannot beat drag there (found by bisection on the accelerating force).
    fn sustainable_speed(&self, e: usize) -> f64 {
        let (k, road) = (
            self.track.elements[e].curvature_1pm,
            &self.track.elements[e].road,
        );
        let cap = self.vehicle.element_cap_mps(k, road);
        if self.vehicle.accel_force_n(cap, k, road) >= 0.0 {
            return cap;
        }
        let (mut lo, mut hi) = (0.0, cap);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if self.vehicle.accel_force_n(mid, k, road) >= 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// A standstill anywhere means the lap never ends.
    fn check_moving(&self) -> Result<()> {
        // Branch-free scan first (the common case: nothing stops); then find where.
        let average = |e: usize| 0.5 * (self.v[e] + self.v[e + 1]);
        let slow = self
            .v
            .windows(2)
            .fold(false, |any, w| any | (0.5 * (w[0] + w[1]) < MIN_SPEED_MPS));
        if !slow {
            return Ok(());
        }
        for e in 0..self.mode.len() {
            if average(e) < MIN_SPEED_MPS {
                let el = &self.track.elements[e];
                let why = if self.node_cap[e].min(self.node_cap[e + 1]) < MIN_SPEED_MPS {
                    format!(
                        "its road at element {} ({:.1} m) is steeper (grade or bank) than its grip can hold at any speed",
                        e, el.end_distance_m
                    )
                } else if e == 0 {
                    "it has no drive force from standstill (check max_power_kw and torque_curve_nm)"
                        .to_string()
                } else {
                    format!(
                        "it comes to a stop at element {} ({:.1} m): drag outgrows the drive force",
                        e, el.end_distance_m
                    )
                };
                return Err(Error::Unfinishable { message: why });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::Road;
    use nalgebra::Point2;

    #[test]
    fn holding_a_speed_down_a_descent_is_braking_and_on_the_level_is_not() {
        let car = crate::vehicle::PointMass::new(&crate::car::my20());
        let inv_m = 1.0 / car.mass_kg();
        let mut el = Element {
            length_m: 0.5,
            curvature_1pm: 0.0,
            end_distance_m: 0.5,
            end: Point2::new(0.5, 0.0),
            road: Road::FLAT,
        };
        assert!(!brakes(&car, inv_m, 15.0, 15.0, &el));
        // 10 % down: coasting gains about 0.98 m/s² less drag; holding 15 m/s brakes.
        el.road = Road::new(-0.1f64.atan(), 0.0, 0.0, 1.0);
        assert!(brakes(&car, inv_m, 15.0, 15.0, &el));
        // Gaining speed as fast as coasting would is not braking.
        let a = car.coast_force_n(15.0, 0.0, &el.road) * inv_m;
        let v1 = (15.0f64 * 15.0 + 2.0 * 0.5 * a).sqrt();
        assert!(!brakes(&car, inv_m, 15.0, v1, &el));
    }
}
