//! Flying lap on a circuit (MODEL.md §5): the speed at the line is the same when the lap
//! starts and when it ends, and braking for a corner just after the line happens before
//! it, at the end of the lap.
//!
//! A pass solves the lap from a line speed `v` with the end held to `v` (a braking
//! repair); it "holds" when neither end had to drop below `v`. The greatest periodic
//! profile is the pass from the largest line speed that holds. Usually a few passes of
//! `v ← min(start, end)` from the fastest the car may be at the line find it (each pass
//! only lowers speeds, and once a corner binds the lap forgets where it began); when that
//! settles slowly — a car that cannot hold its speed anywhere, so the line speed creeps
//! down lap after lap — bisection on the line speed finishes the search. The profile
//! returned is always one whole, consistent pass.

use super::Solver;
use crate::segment::Segment;
use crate::vehicle::VehicleModel;

/// Passes of the plain iteration before switching to bisection.
const ITERATION_PASSES: u32 = 6;
/// Bisection halvings at most (the interval starts below 10⁴ m/s).
const BISECTION_PASSES: u32 = 60;

impl<V: VehicleModel + ?Sized> Solver<'_, V> {
    /// Solve a closed track for a flying lap.
    pub(super) fn solve_periodic(&mut self, segments: &[Segment]) {
        let eps = 1e-3 * self.tol;
        let mut v_line = self.node_cap[0];
        for _ in 0..ITERATION_PASSES {
            let reached = self.periodic_pass(segments, v_line);
            if reached >= v_line - eps {
                return self.close_lap();
            }
            v_line = reached;
        }
        // v_line does not hold; 0 always does (the car stands at the line).
        let (mut lo, mut hi) = (0.0, v_line);
        for _ in 0..BISECTION_PASSES {
            if hi - lo <= eps {
                break;
            }
            let mid = 0.5 * (lo + hi);
            if self.periodic_pass(segments, mid) >= mid - eps {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.periodic_pass(segments, lo);
        self.close_lap();
    }

    /// One pass from line speed `v_line` with the end held to it; returns the lower of
    /// the two ends' speeds.
    fn periodic_pass(&mut self, segments: &[Segment], v_line: f64) -> f64 {
        let n = self.mode.len();
        self.solve_open(segments, v_line);
        self.lower(n, v_line);
        self.v[0].min(self.v[n])
    }

    /// Make the two ends of a pass that holds exactly equal (they differ by at most a
    /// thousandth of the tolerance).
    fn close_lap(&mut self) {
        let n = self.mode.len();
        let v = self.v[0].min(self.v[n]);
        self.v[0] = v;
        self.v[n] = v;
    }
}
