//! Start mode (thesis §2.6.5 "Start Mode", eq. 2.8–2.10): the apex element at the apex
//! speed, all grip lateral except what balances drag, so v_in = v_ave = v_out — unless the
//! max-speed vector says the car cannot be that fast there yet, or the element's exit is
//! slower still (the next element, in the next segment, is tighter) and must be braked for.

use super::{Mode, Solver};
use crate::segment::Segment;
use crate::vehicle::VehicleModel;

impl<V: VehicleModel + ?Sized> Solver<'_, V> {
    /// Set both nodes of the apex element.
    pub(super) fn start(&mut self, seg: &Segment, apex: usize) {
        let v_apex = self.element_cap[apex];
        let v_out = v_apex.min(self.max_speed[apex + 1]);
        let braking = self.step_backward(apex, v_out);
        let v_in = v_apex.min(self.max_speed[apex]).min(braking);
        self.v[apex + 1] = v_out;
        self.mode[apex] = Mode::Start;
        if apex == seg.first {
            // The apex's entry node is the previous segment's exit: lowering it is a
            // discontinuity, repaired backward.
            self.lower(apex, v_in);
        } else {
            self.v[apex] = v_in;
        }
    }
}
