//! Sectors by distance and what the road does along a track (issue 17): the timing lines
//! `--sectors 0,300,600` sets on a loaded track, and the climb, grades, banking and grip a
//! track reports (`lapsim track`, the run summary, the plots).
//!
//! An element belongs to the sector in which it starts: a sector asked to start at `s`
//! begins at the first element boundary at or after `s` (within one element, 0.5 m by
//! default). Elements are not split at the lines, so the lap solved is the same with or
//! without sectors.

use super::Track;

/// Distances (m) below this apart are the same point: an element starting within it of a
/// sector line starts on it.
const SAME_POINT_M: f64 = 1e-9;

impl Track {
    /// Where each element starts, m from the start line.
    fn element_starts_m(&self) -> impl Iterator<Item = f64> + '_ {
        std::iter::once(0.0).chain(self.elements.iter().map(|e| e.end_distance_m))
    }

    /// This track with sectors starting at `starts_m` (m along the track): each element's
    /// [`super::Road::sector`] is the last sector whose start is at or before the
    /// element's own start. The first start must be 0 or is implied (a list beginning
    /// above 0 gets a first sector from the start line); the starts must increase, lie
    /// within the lap, and be at least one element apart (every sector has an element).
    /// The message of an error says what was wrong and what was expected.
    pub fn with_sector_starts(mut self, starts_m: &[f64]) -> Result<Track, String> {
        let length_m = self.length_m();
        if starts_m.is_empty() {
            return Err("expected distances in m along the track, e.g. 0,300,600".into());
        }
        if let Some(s) = starts_m.iter().find(|s| !s.is_finite()) {
            return Err(format!("expected finite distances in m (got {s})"));
        }
        if starts_m[0] < 0.0 {
            return Err(format!(
                "the first sector starts at 0 m (the start line); got {} m",
                starts_m[0]
            ));
        }
        let mut starts: Vec<f64> = Vec::with_capacity(starts_m.len() + 1);
        if starts_m[0] > 0.0 {
            starts.push(0.0);
        }
        starts.extend_from_slice(starts_m);
        if let Some(w) = starts.windows(2).find(|w| w[1] <= w[0]) {
            return Err(format!(
                "expected increasing distances: {} m comes after {} m",
                w[1], w[0]
            ));
        }
        if let Some(&s) = starts.iter().find(|&&s| s >= length_m) {
            return Err(format!(
                "a sector starting at {s} m is beyond the lap: expected distances below its {length_m:.1} m"
            ));
        }
        let starts_el: Vec<f64> = self.element_starts_m().collect();
        let mut sector = 0usize;
        for (e, &at) in self.elements.iter_mut().zip(&starts_el) {
            while sector + 1 < starts.len() && at >= starts[sector + 1] - SAME_POINT_M {
                sector += 1;
            }
            e.road.sector = sector as u32;
        }
        // Every sector must hold an element: the one after each line's.
        let mut seen = vec![false; starts.len()];
        for e in &self.elements {
            seen[e.road.sector as usize] = true;
        }
        if let Some(k) = seen.iter().position(|s| !s) {
            return Err(format!(
                "the sector starting at {} m holds no element (the next starts at {} m): expected starts at least one element ({:.2} m) apart",
                starts[k],
                starts.get(k + 1).copied().unwrap_or(length_m),
                length_m / self.elements.len().max(1) as f64
            ));
        }
        Ok(self)
    }

    /// Where each sector begins, m (the start of its first element), in driving order:
    /// one entry per run of elements in the same sector (`[0.0]` for a track of one).
    pub fn sector_starts_m(&self) -> Vec<(u32, f64)> {
        let mut out: Vec<(u32, f64)> = Vec::new();
        for (e, at) in self.elements.iter().zip(self.element_starts_m()) {
            if out.last().is_none_or(|&(s, _)| s != e.road.sector) {
                out.push((e.road.sector, at));
            }
        }
        out
    }

    /// Whether the track has height: an element off level ground (a height or a grade).
    pub fn has_height(&self) -> bool {
        self.elements
            .iter()
            .any(|e| e.road.z_end_m != 0.0 || e.road.sin_grade() != 0.0)
    }

    /// What the road does along the track: climb, grades, banking, grip and sectors.
    pub fn road_summary(&self) -> RoadSummary {
        let mut s = RoadSummary {
            climb_m: 0.0,
            descent_m: 0.0,
            min_z_m: 0.0,
            max_z_m: 0.0,
            max_grade_pct: 0.0,
            min_grade_pct: 0.0,
            steepest_grade_pct: 0.0,
            max_bank_deg: 0.0,
            min_grip_factor: 1.0,
            max_grip_factor: 1.0,
            sectors: self.sector_starts_m().len(),
        };
        if let Some(first) = self.elements.first() {
            s.min_grip_factor = first.road.grip_factor();
            s.max_grip_factor = first.road.grip_factor();
        }
        let mut z = 0.0;
        for e in &self.elements {
            let dz = e.road.z_end_m - z;
            if dz > 0.0 {
                s.climb_m += dz;
            } else {
                s.descent_m -= dz;
            }
            z = e.road.z_end_m;
            s.min_z_m = s.min_z_m.min(z);
            s.max_z_m = s.max_z_m.max(z);
            let g = e.road.grade_pct();
            s.max_grade_pct = s.max_grade_pct.max(g);
            s.min_grade_pct = s.min_grade_pct.min(g);
            let b = e.road.bank_rad().to_degrees();
            if b.abs() > s.max_bank_deg.abs() {
                s.max_bank_deg = b;
            }
            s.min_grip_factor = s.min_grip_factor.min(e.road.grip_factor());
            s.max_grip_factor = s.max_grip_factor.max(e.road.grip_factor());
        }
        s.steepest_grade_pct = s.max_grade_pct.max(-s.min_grade_pct);
        s
    }
}

/// What the road does along a track ([`Track::road_summary`]); all zero and a grip
/// factor of 1 on a level track of one sector.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RoadSummary {
    /// Total ascent: the sum of every rise in height, m.
    pub climb_m: f64,
    /// Total descent, m (on a circuit, equal to the climb).
    pub descent_m: f64,
    /// Lowest point relative to the start, m.
    pub min_z_m: f64,
    /// Highest point relative to the start, m.
    pub max_z_m: f64,
    /// Steepest uphill grade, % (0 where the road never climbs).
    pub max_grade_pct: f64,
    /// Steepest downhill grade, % (negative; 0 where the road never falls).
    pub min_grade_pct: f64,
    /// Steepest grade either way, % (its magnitude).
    pub steepest_grade_pct: f64,
    /// The largest bank, degrees, with its sign (positive: the road falls to the left).
    pub max_bank_deg: f64,
    /// Lowest factor on μ.
    pub min_grip_factor: f64,
    /// Highest factor on μ.
    pub max_grip_factor: f64,
    /// Number of sectors.
    pub sectors: usize,
}

impl RoadSummary {
    /// One line of text: climb, steepest grade, largest bank and grip range; `None` on a
    /// level road at the tyres' own grip.
    pub fn text(&self) -> Option<String> {
        let level = self.climb_m == 0.0
            && self.descent_m == 0.0
            && self.steepest_grade_pct == 0.0
            && self.max_bank_deg == 0.0
            && self.min_grip_factor == 1.0
            && self.max_grip_factor == 1.0;
        if level {
            return None;
        }
        let mut parts: Vec<String> = Vec::new();
        if self.climb_m != 0.0 || self.descent_m != 0.0 || self.steepest_grade_pct != 0.0 {
            parts.push(format!(
                "climb {:.1} m (heights {:+.1} to {:+.1} m), grades {:+.1} to {:+.1} %",
                self.climb_m, self.min_z_m, self.max_z_m, self.min_grade_pct, self.max_grade_pct
            ));
        }
        if self.max_bank_deg != 0.0 {
            parts.push(format!("bank up to {:.1}°", self.max_bank_deg.abs()));
        }
        if self.min_grip_factor != 1.0 || self.max_grip_factor != 1.0 {
            parts.push(if self.min_grip_factor == self.max_grip_factor {
                format!("grip factor {:.2}", self.min_grip_factor)
            } else {
                format!(
                    "grip factor {:.2} to {:.2}",
                    self.min_grip_factor, self.max_grip_factor
                )
            });
        }
        Some(parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use crate::track::{Road, Track};
    use nalgebra::Point2;

    /// A 100 m straight of 200 elements of 0.5 m.
    fn straight() -> Track {
        let pts: Vec<Point2<f64>> = (0..=200)
            .map(|i| Point2::new(0.5 * i as f64, 0.0))
            .collect();
        Track::from_points("straight", &pts, false).unwrap()
    }

    #[test]
    fn an_element_belongs_to_the_sector_it_starts_in() {
        let t = straight().with_sector_starts(&[0.0, 30.0, 60.2]).unwrap();
        // Element k starts at 0.5 k: 30 m is element 60's start; 60.2 m lies inside
        // element 120 (60–60.5 m), so sector 3 begins with element 121 at 60.5 m.
        assert_eq!(t.elements[59].road.sector, 0);
        assert_eq!(t.elements[60].road.sector, 1);
        assert_eq!(t.elements[120].road.sector, 1);
        assert_eq!(t.elements[121].road.sector, 2);
        let starts: Vec<(u32, f64)> = t.sector_starts_m();
        assert_eq!(starts.len(), 3);
        assert_eq!(starts[0], (0, 0.0));
        assert_eq!(starts[1].0, 1);
        assert!((starts[1].1 - 30.0).abs() < 1e-9);
        assert!((starts[2].1 - 60.5).abs() < 1e-9);
        // A first start above 0 implies one at the line.
        let t = straight().with_sector_starts(&[50.0]).unwrap();
        assert_eq!(t.sector_starts_m().len(), 2);
    }

    #[test]
    fn bad_sector_lists_are_refused_saying_what_was_expected() {
        for (starts, words) in [
            (&[0.0, 60.0, 30.0][..], "increasing"),
            (&[0.0, 30.0, 30.0][..], "increasing"),
            (&[0.0, 100.0][..], "beyond the lap"),
            (&[0.0, 150.0][..], "beyond the lap"),
            (&[-5.0, 30.0][..], "starts at 0 m"),
            (&[0.0, f64::NAN][..], "finite"),
            (&[0.0, 30.1, 30.2][..], "holds no element"),
            (&[][..], "expected distances"),
        ] {
            let e = straight().with_sector_starts(starts).unwrap_err();
            assert!(e.contains(words), "{starts:?}: {e}");
        }
    }

    #[test]
    fn the_climb_is_the_sum_of_the_rises() {
        let mut t = straight();
        // Up 2 m over the first 40 m (5 %), down 3 m over the next 60 m (−5 %).
        let up = Road::new(0.05f64.atan(), 0.0, 0.0, 1.0);
        let down = Road::new((-0.05f64).atan(), 0.1, 0.0, 0.8);
        for (k, e) in t.elements.iter_mut().enumerate() {
            let s = e.end_distance_m;
            e.road = if k < 80 {
                up.at(0.05 * s, 0)
            } else {
                down.at(2.0 - 0.05 * (s - 40.0), 0)
            };
        }
        assert!(t.has_height());
        let r = t.road_summary();
        assert!((r.climb_m - 2.0).abs() < 1e-9, "{r:?}");
        assert!((r.descent_m - 3.0).abs() < 1e-9);
        assert!((r.max_z_m - 2.0).abs() < 1e-9 && (r.min_z_m + 1.0).abs() < 1e-9);
        assert!((r.max_grade_pct - 5.0).abs() < 1e-9 && (r.min_grade_pct + 5.0).abs() < 1e-9);
        assert!((r.max_bank_deg - 0.1f64.to_degrees()).abs() < 1e-9);
        assert_eq!((r.min_grip_factor, r.max_grip_factor), (0.8, 1.0));
        assert_eq!(
            r.text().unwrap(),
            "climb 2.0 m (heights -1.0 to +2.0 m), grades -5.0 to +5.0 %, bank up to 5.7°, grip factor 0.80 to 1.00"
        );
        // Only what is not neutral is said.
        let mut grip = straight();
        grip.elements[10].road = Road::new(0.0, 0.0, 0.0, 0.9);
        assert_eq!(
            grip.road_summary().text().unwrap(),
            "grip factor 0.90 to 1.00"
        );
        let flat = straight();
        assert!(!flat.has_height());
        assert_eq!(flat.road_summary().text(), None);
        assert_eq!(flat.road_summary().sectors, 1);
    }
}
