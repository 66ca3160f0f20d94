use super::{Mode, Solver};
use crate::segment::Segment;
use crate::vehicle::VehicleModel;

impl<V: VehicleModel + ?Sized> Solver<'_, V> {
    /// Solve the nodes `seg.first + 1 ..= apex` backwards from the apex's entry speed
    /// `v_apex_in_mps`; returns the speed for the segment's first node, which is the
    /// previous segment's exit and is lowered (with a repair) by the caller.
    pub(super) fn backward(&mut self, seg: &Segment, apex: usize, v_apex_in_mps: f64) -> f64 {
        let (physics, track, first) = (self.physics(), self.track, seg.first);
        let (mut pred, mut stats) = (self.guess_decel, self.stats.step);
        let mut v_next = v_apex_in_mps;
        let steps = track.elements[first..apex]
            .iter()
            .zip(&self.node_cap[first..apex])
            .zip(&mut self.v[first + 1..=apex])
            .zip(&mut self.mode[first..apex]);
        for (e, (((el, &limit), v_out), mode)) in (first..apex).zip(steps).rev() {
            *v_out = v_next;
            v_next = physics.backward(el, e, v_next, limit, &mut pred, &mut stats);
            *mode = Mode::Backward;
        }
        (self.guess_decel, self.stats.step) = (pred, stats);
        v_next
    }

    /// Cap the end of a circuit's lap that goes on (not a flying lap, whose end is its
    /// start) by the braking envelope of the lap that follows: braking backwards from
    /// every node's limit over the whole lap gives the fastest the car may cross the
    /// line and still make every corner after it. (Capping by the first element alone
    /// made a standing lap started 0.1 m before a corner 2 % faster than one started at
    /// it: it crossed the line too fast to take the corner.) One more backward pass of the lap (a standing
    /// lap of `tracks/fsae_endurance.toml` solves in 0.22 ms, its flying lap in 0.24 ms:
    /// `cargo bench --bench lapsim -- "solve: endurance"`); flying laps, open courses and
    /// the events' stints (run on open tracks) do not make it.
    pub(super) fn cap_line_by_what_follows(&mut self) {
        let (physics, track) = (self.physics(), self.track);
        let n = track.elements.len();
        let (mut pred, mut stats) = (self.guess_decel, self.stats.step);
        let mut v = self.node_cap[n];
        for (e, el) in track.elements.iter().enumerate().rev() {
            v = physics.backward(el, e, v, self.node_cap[e], &mut pred, &mut stats);
        }
        (self.guess_decel, self.stats.step) = (pred, stats);
        self.node_cap[n] = self.node_cap[n].min(v);
    }
}
