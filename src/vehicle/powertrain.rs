//! Motor limit (thesis §2.6.5 "Motor Limit"; MODEL.md §1): torque curve, gearing and
//! efficiency turned into the largest drive force at the tyre, with the power cap and the
//! rpm speed cap.

use crate::car::PowertrainSpec;

/// Drive force limit of a motor through a fixed gear.
#[derive(Debug, Clone, PartialEq)]
pub struct Powertrain {
    /// The torque curve through the gear and efficiency: `(road speed m/s, drive force at
    /// the tyre N)` pairs, speed strictly increasing.
    force_curve: Vec<(f64, f64)>,
    /// Power limit at the wheel (η·P_max), W.
    wheel_power_w: f64,
    /// Drivetrain efficiency.
    efficiency: f64,
    /// Road speed at the rpm limit, m/s.
    speed_cap_mps: f64,
    /// Motor rpm per m/s of road speed.
    rpm_per_mps: f64,
    /// When the torque curve is flat (the common case): its drive force, N, and the speed
    /// above which the power limit binds instead, m/s.
    flat: Option<(f64, f64)>,
}

impl Powertrain {
    /// Build from a validated spec and the tyre radius (m).
    pub fn new(spec: &PowertrainSpec, tire_radius_m: f64) -> Self {
        let ratio = spec.first_overall_ratio();
        let rpm_to_mps = std::f64::consts::TAU / 60.0 * tire_radius_m / ratio;
        let nm_to_n = ratio * spec.efficiency / tire_radius_m;
        let first_nm = spec.torque_curve_nm.first().map_or(0.0, |p| p[1]);
        let flat = spec.torque_curve_nm.iter().all(|p| p[1] == first_nm);
        Powertrain {
            flat: flat.then(|| {
                let force = first_nm * nm_to_n;
                let power = spec.max_power_kw * 1000.0 * spec.efficiency;
                if power <= 0.0 {
                    (0.0, f64::INFINITY)
                } else if force <= 0.0 {
                    (force, f64::INFINITY)
                } else {
                    (force, power / force)
                }
            }),
            force_curve: spec
                .torque_curve_nm
                .iter()
                .map(|&[rpm, nm]| (rpm * rpm_to_mps, nm * nm_to_n))
                .collect(),
            wheel_power_w: spec.max_power_kw * 1000.0 * spec.efficiency,
            efficiency: spec.efficiency,
            speed_cap_mps: spec.max_rpm * rpm_to_mps,
            rpm_per_mps: 1.0 / rpm_to_mps,
        }
    }

    /// Road speed at the motor's rpm limit, m/s.
    #[inline]
    pub fn speed_cap_mps(&self) -> f64 {
        self.speed_cap_mps
    }

    /// Motor speed at road speed `v_mps`, rpm.
    pub fn motor_rpm(&self, v_mps: f64) -> f64 {
        v_mps * self.rpm_per_mps
    }

    /// The torque-limited drive force as straight pieces over road speed: `(from m/s,
    /// a N, b N/(m/s))` with force a + b·v from each `from` to the next (the first from
    /// −∞, the last to ∞), before the power limit.
    pub fn force_pieces(&self) -> Vec<(f64, f64, f64)> {
        let c = &self.force_curve;
        let mut pieces = vec![(f64::NEG_INFINITY, c[0].1, 0.0)];
        for w in c.windows(2) {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            let b = (y1 - y0) / (x1 - x0);
            pieces.push((x0, y0 - b * x0, b));
        }
        if let Some(&(x, y)) = c.last() {
            pieces.push((x, y, 0.0));
        }
        pieces
    }

    /// The power limit at the wheel, η·P_max, W.
    #[inline]
    pub fn wheel_power_w(&self) -> f64 {
        self.wheel_power_w
    }

    /// Drivetrain efficiency.
    pub fn efficiency(&self) -> f64 {
        self.efficiency
    }

    /// Largest drive force at the tyre at road speed `v_mps`: the torque curve (linear
    /// between points, held beyond the ends) through the gear, and never more than the
    /// power limit allows, N.
    #[inline]
    pub fn drive_force_n(&self, v_mps: f64) -> f64 {
        if let Some((force, corner_mps)) = self.flat {
            return if v_mps <= corner_mps {
                force
            } else {
                self.wheel_power_w / v_mps
            };
        }
        let torque_limited = interpolate(&self.force_curve, v_mps);
        if self.wheel_power_w <= 0.0 {
            0.0
        } else if torque_limited * v_mps <= self.wheel_power_w {
            torque_limited
        } else {
            self.wheel_power_w / v_mps
        }
    }
}

/// Piecewise-linear interpolation, constant beyond the ends; `points` is non-empty with
/// strictly increasing x.
fn interpolate(points: &[(f64, f64)], x: f64) -> f64 {
    let i = points.partition_point(|&(px, _)| px < x);
    if i == 0 {
        return points[0].1;
    }
    if i == points.len() {
        return points[i - 1].1;
    }
    let (x0, y0) = points[i - 1];
    let (x1, y1) = points[i];
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(curve: Vec<[f64; 2]>) -> PowertrainSpec {
        PowertrainSpec {
            gear_ratio: Some(3.933),
            gear_ratios: None,
            final_drive: None,
            shift_time_s: None,
            rotating_inertia_kgm2: None,
            driven: None,
            kind: None,
            thermal_efficiency: None,
            fuel: None,
            rolling_resistance: None,
            motor_efficiency: None,
            inverter_efficiency: None,
            regen_fraction: None,
            regen_power_kw: None,
            regen_torque_nm: None,
            efficiency: 0.99,
            max_power_kw: 80.0,
            max_rpm: 5500.0,
            torque_curve_nm: curve,
        }
    }

    #[test]
    fn speed_cap_is_the_rpm_limit_at_the_road() {
        let p = Powertrain::new(&spec(vec![[0.0, 200.0]]), 0.2286);
        // 5500 rpm · 2π/60 · 0.2286 m / 3.933 = 33.477 m/s (MODEL.md §6).
        assert!(
            (p.speed_cap_mps() - 33.4766).abs() < 1e-3,
            "{}",
            p.speed_cap_mps()
        );
    }

    #[test]
    fn flat_torque_then_constant_power() {
        let p = Powertrain::new(&spec(vec![[0.0, 200.0], [5500.0, 200.0]]), 0.2286);
        let f0 = 200.0 * 3.933 * 0.99 / 0.2286;
        assert!((p.drive_force_n(0.0) - f0).abs() < 1e-9);
        assert!((p.drive_force_n(5.0) - f0).abs() < 1e-9);
        // Above the corner speed the motor delivers η·80 kW at the wheel.
        let v = 30.0;
        assert!((p.drive_force_n(v) * v - 0.99 * 80_000.0).abs() < 1e-6);
    }

    #[test]
    fn torque_curve_is_linear_between_points_and_held_beyond() {
        let pts = [(1.0, 10.0), (3.0, 30.0)];
        assert_eq!(interpolate(&pts, 0.0), 10.0);
        assert_eq!(interpolate(&pts, 2.0), 20.0);
        assert_eq!(interpolate(&pts, 9.0), 30.0);
        assert_eq!(interpolate(&[(0.0, 5.0)], 7.0), 5.0);
    }
}
