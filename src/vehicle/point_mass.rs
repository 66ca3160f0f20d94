//! The thesis' single-mass model (thesis §2.1, §2.6.5 start mode eq. 2.8–2.9; MODEL.md §1):
//! a friction circle whose radius grows with downforce, drag, and a motor limit.

use super::{Limit, Powertrain, VehicleModel};
use crate::car::CarSpec;
use crate::track::Road;

/// A single mass on one imaginary tyre with constant μ.
#[derive(Debug, Clone, PartialEq)]
pub struct PointMass {
    mass_kg: f64,
    gravity_mps2: f64,
    /// m g, N.
    weight_n: f64,
    mu: f64,
    /// ½ ρ CdA, N/(m/s)².
    k_drag: f64,
    /// ½ ρ ClA, N/(m/s)².
    k_lift: f64,
    powertrain: Powertrain,
    /// Static front weight share (the axle loads reported; no load transfer).
    front_weight_fraction: f64,
}

impl PointMass {
    /// Build from a car spec; call [`CarSpec::validate`] first.
    pub fn new(car: &CarSpec) -> Self {
        Self::with_spec(car, &car.axle_spec())
    }

    /// [`PointMass::new`] with the car's axle parameters already resolved.
    pub(crate) fn with_spec(car: &CarSpec, axle: &crate::car::AxleSpec) -> Self {
        let half_rho = 0.5 * car.aero.air_density_kgpm3;
        let mu = match axle.tire_front.model {
            crate::car::TireModel::Constant { mu } => mu,
            _ => f64::NAN,
        };
        PointMass {
            mass_kg: car.mass_kg,
            gravity_mps2: car.gravity_mps2,
            weight_n: car.mass_kg * car.gravity_mps2,
            mu,
            k_drag: half_rho * car.aero.cda_m2,
            k_lift: half_rho * car.aero.cla_m2,
            powertrain: Powertrain::new(&car.powertrain, car.tire.radius_m),
            front_weight_fraction: axle.front_weight_fraction,
        }
    }

    /// This car with another powertrain (tyre radius `tire_radius_m`).
    pub fn with_powertrain(&self, spec: &crate::car::PowertrainSpec, tire_radius_m: f64) -> Self {
        PointMass {
            powertrain: Powertrain::new(spec, tire_radius_m),
            ..self.clone()
        }
    }

    /// F_t² − F_c² at speed² `v2` on `road`, N² (negative where turning needs more than
    /// the tyres have). In the road's plane (README: the road): the tyres carry
    /// N = m g cos θ cos φ + (m (κ sin φ + κ_v cos φ) + k_L) v² with μ times the grip
    /// factor, and turn with F_y = m (κ cos φ − κ_v sin φ) v² − m g cos θ sin φ; on the
    /// flat, μ (m g + k_L v²) and m κ v².
    #[inline]
    fn spare_grip2(&self, v2: f64, curvature_1pm: f64, road: &Road) -> f64 {
        if road.is_flat() {
            // The same arithmetic without the road's identities (×1, +0).
            let total = (self.mu * (self.weight_n + self.k_lift * v2)).max(0.0);
            let lateral = self.mass_kg * curvature_1pm * v2;
            return total * total - lateral * lateral;
        }
        let k_normal = self.k_lift + self.mass_kg * road.normal_curvature_1pm(curvature_1pm);
        let normal_n = self.weight_n * road.normal_gravity() + k_normal * v2;
        let total = (self.mu * road.grip_factor() * normal_n).max(0.0);
        let lateral = self.mass_kg * road.lateral_curvature_1pm(curvature_1pm) * v2
            - self.weight_n * road.lateral_gravity();
        total * total - lateral * lateral
    }
}

impl VehicleModel for PointMass {
    #[inline]
    fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    #[inline]
    fn drag_n(&self, v_mps: f64) -> f64 {
        self.k_drag * v_mps * v_mps
    }

    #[inline]
    fn grip_n(&self, v_mps: f64) -> f64 {
        (self.mu * (self.weight_n + self.k_lift * v_mps * v_mps)).max(0.0)
    }

    #[inline]
    fn grade_force_n(&self, road: &Road) -> f64 {
        if road.sin_grade() == 0.0 {
            0.0
        } else {
            self.weight_n * road.sin_grade()
        }
    }

    #[inline]
    fn accel_force_n(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> f64 {
        // min(√(F_t² − F_c²), F_motor) − drag − m g sin θ, taking the root only when grip
        // limits.
        let v2 = v_mps * v_mps;
        let motor = self.powertrain.drive_force_n(v_mps);
        let spare2 = self.spare_grip2(v2, curvature_1pm, road);
        let drive = if motor * motor <= spare2 {
            motor
        } else {
            spare2.max(0.0).sqrt()
        };
        drive - self.k_drag * v2 - self.grade_force_n(road)
    }

    #[inline]
    fn brake_force_n(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> f64 {
        // The brakes can always lock the tyres (thesis assumption 4): grip-limited only.
        // Grip left for braking after turning, √(F_t² − F_c²) (0 when the turn alone
        // needs more than the tyres have), plus drag and the grade.
        let v2 = v_mps * v_mps;
        (self.spare_grip2(v2, curvature_1pm, road).max(0.0).sqrt()
            + self.k_drag * v2
            + self.grade_force_n(road))
        .max(0.0)
    }

    #[inline]
    fn apex_speed_mps(&self, curvature_1pm: f64, road: &Road) -> f64 {
        if road.is_flat() {
            // F_t² = F_c² + F_drag² with N = m g + k_L v² has the closed form
            // v² = μ m g / (√((m κ)² + k_D²) − μ k_L)  (MODEL.md §1).
            let m_k = self.mass_kg * curvature_1pm;
            let denominator =
                (m_k * m_k + self.k_drag * self.k_drag).sqrt() - self.mu * self.k_lift;
            if denominator <= 0.0 {
                return f64::INFINITY;
            }
            return (self.mu * self.mass_kg * self.gravity_mps2 / denominator).sqrt();
        }
        // On a road (README: the road), with u = v²: (A + B u)² = (C u − D)² +
        // (E u + F)², the grip circle against the turn and the drag plus the grade at
        // a_x = 0.
        let mu = self.mu * road.grip_factor();
        let a = mu * self.weight_n * road.normal_gravity();
        let b = mu * (self.k_lift + self.mass_kg * road.normal_curvature_1pm(curvature_1pm));
        let c = self.mass_kg * road.lateral_curvature_1pm(curvature_1pm);
        let d = self.weight_n * road.lateral_gravity();
        let (e, f) = (self.k_drag, self.grade_force_n(road));
        super::first_infeasible_speed(a, b, c, d, e, f)
    }
    #[inline]
    fn speed_cap_mps(&self) -> f64 {
        self.powertrain.speed_cap_mps()
    }

    #[inline]
    fn motor_power_w(&self, v_mps: f64, tyre_force_n: f64) -> f64 {
        let wheel_w = (tyre_force_n * v_mps)
            .max(0.0)
            .min(self.powertrain.wheel_power_w());
        wheel_w / self.powertrain.efficiency()
    }

    fn lateral_limit_mps2(&self, v_mps: f64) -> f64 {
        let v2 = v_mps * v_mps;
        let total = self.grip_n(v_mps);
        let drag = self.k_drag * v2;
        (total * total - drag * drag).max(0.0).sqrt() / self.mass_kg
    }

    fn drive_limit(&self, v_mps: f64, curvature_1pm: f64, road: &Road) -> Limit {
        let motor = self.powertrain.drive_force_n(v_mps);
        if motor * motor <= self.spare_grip2(v_mps * v_mps, curvature_1pm, road) {
            Limit::Power
        } else {
            Limit::Traction
        }
    }

    fn gear_and_rpm(&self, v_mps: f64) -> (usize, f64) {
        (1, self.powertrain.motor_rpm(v_mps))
    }

    fn axle_loads_n(&self, v_mps: f64, _a_x_mps2: f64, a_y_mps2: f64, road: &Road) -> (f64, f64) {
        // a_y = v²κ: the turn's share into a banked road is a_y sin φ, the dip's v²κ_v cos φ.
        let v2 = v_mps * v_mps;
        let normal = self.weight_n * road.normal_gravity()
            + self.k_lift * v2
            + self.mass_kg
                * (a_y_mps2 * road.sin_bank()
                    + v2 * road.vertical_curvature_1pm() * road.cos_bank());
        let front = self.front_weight_fraction * normal;
        (front, normal - front)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn my20() -> PointMass {
        PointMass::new(&crate::car::my20())
    }

    #[test]
    fn skidpad_apex_speed_is_the_thesis_number() {
        // MODEL.md §6: R = 9.125 m gives 11.185 m/s (to the rounding it is quoted with;
        // the closed form gives 11.18510).
        let v = my20().apex_speed_mps(1.0 / 9.125, &crate::track::Road::FLAT);
        assert!((v - 11.185).abs() <= 0.0005, "{v}");
    }

    #[test]
    fn at_the_apex_speed_grip_balances_turning_and_drag_exactly() {
        let car = my20();
        for r in [4.5, 9.125, 25.0, 60.0] {
            let v = car.apex_speed_mps(1.0 / r, &crate::track::Road::FLAT);
            let lateral = car.mass_kg * v * v / r;
            let need = lateral.hypot(car.drag_n(v));
            assert!((need - car.grip_n(v)).abs() < 1e-6 * need, "R={r}");
            // So full throttle just holds the speed there.
            assert!(
                car.accel_force_n(v, 1.0 / r, &crate::track::Road::FLAT)
                    .abs()
                    < 1e-6 * need,
                "R={r}"
            );
        }
    }

    #[test]
    fn downforce_outgrowing_the_turn_gives_no_apex_limit() {
        // μ k_L = 2.24 > √((m/R)² + k_D²) once R ≳ 139 m for this car.
        let car = my20();
        assert!(car
            .apex_speed_mps(1.0 / 200.0, &crate::track::Road::FLAT)
            .is_infinite());
        assert!(car
            .apex_speed_mps(0.0, &crate::track::Road::FLAT)
            .is_infinite());
        assert!(car
            .apex_speed_mps(1.0 / 100.0, &crate::track::Road::FLAT)
            .is_finite());
    }

    #[test]
    fn braking_is_stronger_than_accelerating() {
        let car = my20();
        for v in [1.0, 10.0, 20.0, 30.0] {
            assert!(
                car.brake_force_n(v, 0.0, &crate::track::Road::FLAT)
                    > car.accel_force_n(v, 0.0, &crate::track::Road::FLAT),
                "v={v}"
            );
        }
    }

    #[test]
    fn motor_power_never_exceeds_the_limit_at_full_throttle() {
        let car = my20();
        for v in [1.0, 10.0, 23.0, 25.0, 33.0] {
            let f = car.accel_force_n(v, 0.0, &crate::track::Road::FLAT) + car.drag_n(v);
            assert!(car.motor_power_w(v, f) <= 80_000.0 * (1.0 + 1e-12), "v={v}");
        }
    }
}
