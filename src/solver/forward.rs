//! Forward mode (thesis §2.6.5 "Forward Distance Step", eq. 2.16): from the apex (or a
//! straight's entry) to the segment's last element, accelerating flat out. Where that
//! would take the car into an element faster than its limit (a turn that needs more grip
//! than there is), the thesis lets the car shed speed by "negative acceleration"; here the
//! element becomes a constraint and is reached by a braking repair (MODEL.md §5.4).

use super::{Mode, Solver};
use crate::vehicle::VehicleModel;

impl<V: VehicleModel + ?Sized> Solver<'_, V> {
    /// Solve elements `first ..= last` forward from the speed at node `first`.
    pub(super) fn forward(&mut self, first: usize, last: usize) {
        for e in first..=last {
            let reach = self.step_forward(e, self.v[e]);
            self.mode[e] = Mode::Forward;
            let limit = self.node_cap[e + 1];
            if reach <= limit {
                self.v[e + 1] = reach;
            } else {
                self.v[e + 1] = limit;
                self.repair_from(e + 1);
            }
        }
    }
}
