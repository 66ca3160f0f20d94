//! Gears (MODEL.md §8 "Gears"): the motor's drive force through each gear, and the best
//! gear at each road speed: the one that gives the most force within the rpm limit.
//!
//! The best gear is piecewise constant in speed. Its changes are found once per car (on a
//! fine grid, each refined by bisection), so that a force is one gear lookup and one
//! gear's torque curve, exact between the changes.

use super::Powertrain;
use crate::car::PowertrainSpec;

/// Samples of the speed range used to find where the best gear changes.
const SCAN_POINTS: usize = 2048;

/// A gearbox: one [`Powertrain`] per gear and where each is the best.
#[derive(Debug, Clone, PartialEq)]
pub struct Gearbox {
    /// Each gear's motor limit, first gear first.
    gears: Vec<Powertrain>,
    /// `(from speed m/s, gear index)`: gear `index` is the best from that speed up to the
    /// next entry's; the first entry starts at 0.
    bands: Vec<(f64, usize)>,
    /// Speeds at which the best gear goes up, m/s, increasing.
    upshift_mps: Vec<f64>,
    /// Overall ratio of each gear.
    ratios: Vec<f64>,
    /// Road speed at the rpm limit in the top gear, m/s.
    speed_cap_mps: f64,
    /// The best gear's torque-limited force as straight pieces over road speed, `(from
    /// m/s, a, b)` with force a + b·v, the band changes and the torque curves' points
    /// merged: the envelope is exact and a lookup is one piece.
    pieces: Vec<(f64, f64, f64)>,
    /// The first piece at the start of each of [`CELLS`] even cells up to the speed cap.
    cell_piece: Vec<u32>,
    /// Cells per m/s.
    cells_per_mps: f64,
}

/// Even speed cells of the piece lookup.
const CELLS: usize = 1024;

impl Gearbox {
    /// Build from a validated spec (its `overall_ratios`) and the tyre radius (m).
    pub fn new(spec: &PowertrainSpec, tire_radius_m: f64) -> Self {
        let ratios = spec.overall_ratios();
        let gears: Vec<Powertrain> = ratios
            .iter()
            .map(|&ratio| {
                let one = PowertrainSpec {
                    gear_ratio: Some(ratio),
                    gear_ratios: None,
                    final_drive: None,
                    ..spec.clone()
                };
                Powertrain::new(&one, tire_radius_m)
            })
            .collect();
        let speed_cap_mps = gears
            .iter()
            .map(Powertrain::speed_cap_mps)
            .fold(0.0, f64::max);
        let mut gearbox = Gearbox {
            gears,
            bands: vec![(0.0, 0)],
            upshift_mps: Vec::new(),
            ratios,
            speed_cap_mps,
            pieces: Vec::new(),
            cell_piece: Vec::new(),
            cells_per_mps: 0.0,
        };
        gearbox.find_bands();
        gearbox.merge_pieces();
        gearbox
    }

    /// The best gear's pieces, band by band, and the cells that find them.
    fn merge_pieces(&mut self) {
        let mut pieces = Vec::new();
        for (b, &(from, g)) in self.bands.iter().enumerate() {
            let to = self.bands.get(b + 1).map_or(f64::INFINITY, |n| n.0);
            let gear = self.gears[g].force_pieces();
            for (k, &(start, a, slope)) in gear.iter().enumerate() {
                let end = gear.get(k + 1).map_or(f64::INFINITY, |n| n.0);
                if end <= from || start >= to {
                    continue;
                }
                let start = if pieces.is_empty() {
                    f64::NEG_INFINITY
                } else {
                    start.max(from)
                };
                pieces.push((start, a, slope));
            }
        }
        let top = self.speed_cap_mps.max(1e-9);
        self.cells_per_mps = CELLS as f64 / top;
        let mut k = 0;
        self.cell_piece = (0..=CELLS)
            .map(|c| {
                let v = c as f64 / self.cells_per_mps;
                while k + 1 < pieces.len() && pieces[k + 1].0 <= v {
                    k += 1;
                }
                k as u32
            })
            .collect();
        self.pieces = pieces;
    }

    /// Whether gear `g` may turn at `v_mps` (within its rpm limit).
    fn allowed(&self, g: usize, v_mps: f64) -> bool {
        v_mps <= self.gears[g].speed_cap_mps()
    }

    /// The best gear at `v_mps` by trying every gear (the reference the bands are made
    /// from): the most force among the gears within their rpm limit, the higher gear on a
    /// tie; the top gear beyond every limit.
    fn best_by_search(&self, v_mps: f64) -> usize {
        let mut best: Option<(usize, f64)> = None;
        for g in 0..self.gears.len() {
            if !self.allowed(g, v_mps) {
                continue;
            }
            let f = self.gears[g].drive_force_n(v_mps);
            if best.is_none_or(|(_, bf)| f >= bf) {
                best = Some((g, f));
            }
        }
        best.map_or(self.gears.len() - 1, |(g, _)| g)
    }

    /// Where the best gear changes: scan, then bisect each change to 1e-9 m/s.
    fn find_bands(&mut self) {
        if self.gears.len() < 2 {
            return;
        }
        let top = self.speed_cap_mps;
        let dv = top / SCAN_POINTS as f64;
        let mut bands = vec![(0.0, self.best_by_search(0.0))];
        let mut prev_v = 0.0;
        for i in 1..=SCAN_POINTS {
            let v = (i as f64 * dv).min(top);
            let g = self.best_by_search(v);
            let current = bands.last().map_or(0, |b| b.1);
            if g != current {
                let (mut lo, mut hi) = (prev_v, v);
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if hi - lo < 1e-9 || mid <= lo || mid >= hi {
                        break;
                    }
                    if self.best_by_search(mid) == current {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                bands.push((hi, g));
            }
            prev_v = v;
        }
        self.upshift_mps = bands
            .windows(2)
            .filter(|w| w[1].1 > w[0].1)
            .map(|w| w[1].0)
            .collect();
        self.bands = bands;
    }

    /// Index (0 = first) of the best gear at `v_mps`.
    #[inline]
    pub fn best_gear(&self, v_mps: f64) -> usize {
        let mut g = self.bands[0].1;
        for &(from, gear) in &self.bands[1..] {
            if v_mps < from {
                break;
            }
            g = gear;
        }
        g
    }

    /// Largest drive force at the tyre at `v_mps` in the best gear, N: the merged piece
    /// there, never more than the power limit allows.
    #[inline]
    pub fn drive_force_n(&self, v_mps: f64) -> f64 {
        if let [one] = self.gears.as_slice() {
            // One gear: its own limit, with the flat-curve fast path.
            return one.drive_force_n(v_mps);
        }
        let cell = ((v_mps * self.cells_per_mps).clamp(0.0, CELLS as f64)) as i32 as usize;
        let mut k = self.cell_piece[cell.min(CELLS)] as usize;
        while k + 1 < self.pieces.len() && self.pieces[k + 1].0 <= v_mps {
            k += 1;
        }
        let (_, a, b) = self.pieces[k];
        let torque_limited = a + b * v_mps;
        let wheel_w = self.wheel_power_w();
        if wheel_w <= 0.0 {
            0.0
        } else if torque_limited * v_mps <= wheel_w {
            torque_limited
        } else {
            wheel_w / v_mps
        }
    }

    /// Road speed at the rpm limit in the top gear, m/s.
    pub fn speed_cap_mps(&self) -> f64 {
        self.speed_cap_mps
    }

    /// Speeds at which the best gear goes up, m/s, increasing.
    pub fn upshift_speeds_mps(&self) -> &[f64] {
        &self.upshift_mps
    }

    /// The best gear (1 = first) and the motor speed in it at `v_mps`, rpm.
    pub fn gear_and_rpm(&self, v_mps: f64) -> (usize, f64) {
        let g = self.best_gear(v_mps);
        (g + 1, self.gears[g].motor_rpm(v_mps))
    }

    /// The power limit at the wheel, η·P_max, W.
    #[inline]
    pub fn wheel_power_w(&self) -> f64 {
        self.gears[0].wheel_power_w()
    }

    /// The gear (1 = first) of the `band`-th entry of the best-gear sequence and the motor
    /// rpm in it at `v_mps`.
    pub fn band_gear_and_rpm(&self, v_mps: f64, band: usize) -> (usize, f64) {
        let g = self.bands[band.min(self.bands.len() - 1)].1;
        (g + 1, self.gears[g].motor_rpm(v_mps))
    }

    /// Drivetrain efficiency.
    pub fn efficiency(&self) -> f64 {
        self.gears[0].efficiency()
    }

    /// Overall ratio of each gear.
    pub fn ratios(&self) -> &[f64] {
        &self.ratios
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(ratios: Vec<f64>, curve: Vec<[f64; 2]>, kw: f64) -> PowertrainSpec {
        PowertrainSpec {
            gear_ratio: None,
            gear_ratios: Some(ratios),
            final_drive: Some(3.0),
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
            efficiency: 0.9,
            max_power_kw: kw,
            max_rpm: 12_000.0,
            torque_curve_nm: curve,
        }
    }

    #[test]
    fn flat_torque_shifts_up_at_each_gears_rpm_limit() {
        // With a flat torque curve and no power cap, a lower gear always gives more force,
        // so it is kept to its rpm limit: v = rpm·2π/60·r / ratio.
        let r = 0.25;
        let g = Gearbox::new(&spec(vec![3.0, 2.0, 1.5], vec![[0.0, 50.0]], 1.0e4), r);
        let cap = |ratio: f64| 12_000.0 * std::f64::consts::TAU / 60.0 * r / (ratio * 3.0);
        let ups = g.upshift_speeds_mps();
        assert_eq!(ups.len(), 2);
        assert!((ups[0] - cap(3.0)).abs() < 1e-6, "{ups:?}");
        assert!((ups[1] - cap(2.0)).abs() < 1e-6, "{ups:?}");
        assert!((g.speed_cap_mps() - cap(1.5)).abs() < 1e-9);
        // First gear's force below its limit: T·G·η/r.
        let f1 = 50.0 * 9.0 * 0.9 / r;
        assert!((g.drive_force_n(1.0) - f1).abs() < 1e-9);
        assert_eq!(g.gear_and_rpm(0.5 * ups[0]).0, 1);
        assert_eq!(g.gear_and_rpm(0.5 * (ups[0] + ups[1])).0, 2);
    }

    /// The merged pieces give each speed the force of its best gear, as trying every gear
    /// does (to rounding), across band changes and torque-curve points.
    #[test]
    fn the_merged_envelope_is_the_best_gear_at_every_speed() {
        let curve = vec![[0.0, 40.0], [8000.0, 60.0], [12_000.0, 30.0]];
        let g = Gearbox::new(&spec(vec![3.0, 2.2, 1.6, 1.2], curve, 45.0), 0.25);
        for i in 0..5000 {
            let v = i as f64 * g.speed_cap_mps() / 4000.0;
            let best = g.gears[g.best_gear(v)].drive_force_n(v);
            let merged = g.drive_force_n(v);
            assert!(
                (merged - best).abs() <= 1e-9 * best.max(1.0),
                "v {v}: {merged} vs {best}"
            );
        }
    }

    #[test]
    fn a_peaky_engine_shifts_where_the_next_gear_gives_more() {
        // Torque falls from 8000 to 12000 rpm: the shift comes where the next gear's force
        // (at its lower rpm, higher torque) overtakes, before the rpm limit.
        let r = 0.25;
        let curve = vec![[0.0, 40.0], [8000.0, 60.0], [12_000.0, 30.0]];
        let g = Gearbox::new(&spec(vec![3.0, 2.0], curve, 1.0e4), r);
        let up = g.upshift_speeds_mps()[0];
        let f1 = g.gears[0].drive_force_n(up);
        let f2 = g.gears[1].drive_force_n(up);
        assert!((f1 - f2).abs() < 1e-3 * f1, "{f1} {f2}");
        assert!(up < g.gears[0].speed_cap_mps());
    }
}
