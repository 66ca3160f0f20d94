//! Start mode (thesis §2.6.5 "Start Mode", eq. 2.8–2.10): the apex element at the apex
//! speed, all grip lateral except what balances drag, so v_in = v_ave = v_out — unless the
//! element's exit is slower still (the next element, in the next segment, is tighter) and
//! must be braked for. Where the car cannot reach the apex speed from the segment's entry,
//! the max-speed vector lowers it afterwards.

use super::{Mode, Solver};
use crate::vehicle::VehicleModel;

impl<V: VehicleModel + ?Sized> Solver<'_, V> {
    /// Set the apex element's exit node and return its entry speed.
    pub(super) fn start(&mut self, apex: usize) -> f64 {
        let v_apex = self.vehicle.element_cap_mps(
            self.track.elements[apex].curvature_1pm,
            &self.track.elements[apex].road,
        );
        let v_out = v_apex.min(self.node_cap[apex + 1]);
        let v_in_limit = v_apex.min(self.node_cap[apex]);
        self.v[apex + 1] = v_out;
        self.mode[apex] = Mode::Start;
        self.step_backward(apex, v_out, v_in_limit)
    }
}
