//! Backward mode (thesis §2.6.5 "Backward Distance Step", eq. 2.11–2.15): from the apex
//! back to the segment's first element, braking as hard as the grip left after turning
//! allows, each speed capped by the max-speed vector and the element limits.

use super::{Mode, Solver};
use crate::segment::Segment;
use crate::vehicle::VehicleModel;

impl<V: VehicleModel + ?Sized> Solver<'_, V> {
    /// Solve the elements `seg.first .. apex` backwards from the apex's entry speed.
    pub(super) fn backward(&mut self, seg: &Segment, apex: usize) {
        for e in (seg.first..apex).rev() {
            let braking = self.step_backward(e, self.v[e + 1]);
            let v_in = braking.min(self.max_speed[e]).min(self.node_cap[e]);
            self.mode[e] = Mode::Backward;
            if e == seg.first {
                self.lower(e, v_in);
            } else {
                self.v[e] = v_in;
            }
        }
    }
}
