//! Flying lap on a circuit (MODEL.md §5): the speed at the line is the same when the lap
//! starts and when it ends, and braking for a corner just after the line happens before
//! it, at the end of the lap.
//!
//! Start from the fastest the car may be at the line, solve the lap, hold the end to the
//! start speed (a braking repair), and start again from the lower of the two ends, until
//! nothing changes. Each pass can only lower speeds, so this converges to the greatest
//! periodic profile, usually in two or three passes.

use super::Solver;
use crate::segment::Segment;
use crate::vehicle::VehicleModel;

/// Most passes before accepting the profile (the change then is far below tolerance).
const MAX_PASSES: u32 = 60;

impl<V: VehicleModel + ?Sized> Solver<'_, V> {
    /// Solve a closed track for a flying lap.
    pub(super) fn solve_periodic(&mut self, segments: &[Segment]) {
        let n = self.mode.len();
        let mut v_line = self.node_cap[0];
        loop {
            self.solve_open(segments, v_line);
            self.lower(n, v_line);
            let next = self.v[0].min(self.v[n]);
            if v_line - next <= 1e-3 * self.tol || self.stats.passes >= MAX_PASSES {
                self.v[0] = next;
                self.v[n] = next;
                return;
            }
            v_line = next;
        }
    }
}
