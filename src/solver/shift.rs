//! Gear shifts (MODEL.md §8 "Gears"): an upshift costs `shift_time_s` without drive, spent
//! over the distance v·t_shift after the shift point. Applied after the four modes, as a
//! forward repair that only lowers speeds (a slower car can always brake for what lies
//! ahead, so the profile stays drivable).
//!
//! One walk over the elements in order, holding a gear (first: the best gear at the start):
//! - an element whose speed rises (by more than 1e-9 relative) with a higher best gear at
//!   its exit shifts up one gear there, unless a shift is still coasting; the car then
//!   coasts (−drag − rolling) over v·t_shift from that node, an element only partly inside
//!   it getting the blend f·coast + (1 − f)·full throttle by the fraction f of its length
//!   inside, and then drives at full throttle; node speeds are the lower of this re-drive
//!   and the solved profile, and the re-drive ends where it meets the profile again;
//! - an element that slows harder than coasting would (the brakes are on) shifts down,
//!   free, to the best gear at its exit. (A shift's own coasting must not shift down, or
//!   a car would shift up and down for ever around a shift speed.)
//!
//! Upshifts during a re-drive are charged in turn, so every gear of a straight costs its
//! shift.

use super::{step, Solver};
use crate::vehicle::VehicleModel;

/// Relative change of speed below which an element neither rises nor falls (a speed held
/// at an apex wobbles by about 1e-11 m/s).
const HELD: f64 = 1e-9;

impl<V: VehicleModel + ?Sized> Solver<'_, V> {
    /// Lower the solved profile by every upshift's lost drive.
    pub(super) fn apply_shifts(&mut self) {
        let shift_s = self.vehicle.shift_time_s();
        if shift_s <= 0.0 || self.vehicle.upshift_speeds_mps().is_empty() {
            return;
        }
        let (vehicle, inv_m, tol) = (self.vehicle, self.inv_mass, self.tol);
        let ups = vehicle.upshift_speeds_mps();
        let mut stats = self.stats.step;
        let mut gear = self.gear_index(self.v[0]);
        let mut coast_left_m = 0.0_f64;
        let mut redrive = false;
        // The last re-driven step's acceleration: the next step's first guess.
        let mut a_guess = 0.0;
        self.held_gear.resize(self.mode.len(), 0);
        for e in 0..self.mode.len() {
            let el = &self.track.elements[e];
            if redrive {
                let inside = (coast_left_m / el.length_m).clamp(0.0, 1.0);
                let (k, road) = (el.curvature_1pm, &el.road);
                let accel = |x: f64| {
                    let coast = vehicle.coast_force_n(x, k, road);
                    let full = vehicle.accel_force_n(x, k, road);
                    (inside * coast + (1.0 - inside) * full) * inv_m
                };
                let (reach, a) =
                    step::solve(self.v[e], el.length_m, a_guess, tol, &mut stats, accel);
                a_guess = a;
                coast_left_m = (coast_left_m - el.length_m).max(0.0);
                if reach >= self.v[e + 1] {
                    // Met the profile (or a braking zone, where the drive is moot).
                    redrive = false;
                    coast_left_m = 0.0;
                } else {
                    self.v[e + 1] = reach;
                }
            }
            let (v0, v1) = (self.v[e], self.v[e + 1]);
            let brakes = super::brakes(vehicle, inv_m, v0, v1, el);
            if brakes {
                // Down to the best gear at the exit: min(gear, the gear index of v1).
                while gear > 0 && v1 < ups[gear - 1] {
                    gear -= 1;
                }
            }
            // Driven in the gear held over it (an upshift at its exit counts from the next).
            self.held_gear[e] = gear.min(u8::MAX as usize) as u8;
            if !brakes
                && coast_left_m == 0.0
                && v1 > v0 * (1.0 + HELD)
                && gear < ups.len()
                && v1 >= ups[gear]
            {
                gear += 1;
                coast_left_m = v1 * shift_s;
                redrive = true;
            }
        }
        self.stats.step = stats;
    }

    /// Index of the best gear at `v_mps`: how many upshift speeds it has passed.
    fn gear_index(&self, v_mps: f64) -> usize {
        self.vehicle
            .upshift_speeds_mps()
            .partition_point(|&up| up <= v_mps)
    }
}
