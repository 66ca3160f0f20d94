//! Max-speed vector (thesis §2.6.5 "Maximum Speed Vector"): the fastest the car could be
//! at each node of a segment, accelerating flat out from the segment's entry speed, capped
//! by every element's speed limit. The start and backward modes are capped by it, so no
//! speed before the apex exceeds what the car could have reached there. It is built up to
//! the apex only: after the apex the forward mode accelerates from a speed no higher than
//! the vector's, so the vector could never bind there.

use super::Solver;
use crate::segment::Segment;
use crate::vehicle::VehicleModel;

impl<V: VehicleModel + ?Sized> Solver<'_, V> {
    /// Fill `max_speed` for the nodes `seg.first ..= apex + 1`.
    pub(super) fn fill_max_speed(&mut self, seg: &Segment, apex: usize) {
        self.max_speed[seg.first] = self.v[seg.first];
        for e in seg.first..=apex {
            let reach = self.step_forward(e, self.max_speed[e]);
            self.max_speed[e + 1] = reach.min(self.node_cap[e + 1]);
        }
    }
}
