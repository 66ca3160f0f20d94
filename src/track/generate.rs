//! Generated tracks, the thesis' "debugging map creator" (thesis §2.6.2; MODEL.md §2):
//! straights, constant-radius arcs and half-sine variable-radius turns laid end to end
//! from the origin heading along +x, or a typed-in list of points.
//!
//! Pieces become elements straight from their exact geometry: each piece is cut into
//! whole elements of about the element length, so element boundaries fall on the joins
//! and every element carries its own exact turning over its length (MODEL.md §3).

use super::resample::resample;
use super::{Element, Track};
use crate::car::InvalidKey;
use nalgebra::{Point2, Vector2};
use serde::Deserialize;
use std::f64::consts::PI;

/// Which way a turn goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Turn {
    /// Counter-clockwise.
    Left,
    /// Clockwise.
    Right,
}

impl Turn {
    fn sign(self) -> f64 {
        match self {
            Turn::Left => 1.0,
            Turn::Right => -1.0,
        }
    }
}

/// One piece of a generated track.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Piece {
    /// A straight line.
    Straight {
        /// Length, m.
        length_m: f64,
    },
    /// A constant-radius turn.
    Arc {
        /// Radius of the driven line, m.
        radius_m: f64,
        /// Heading change, degrees (> 0).
        angle_deg: f64,
        /// Direction.
        turn: Turn,
    },
    /// A turn whose curvature rises and falls as a half sine over its length: the
    /// tightest radius, mid-turn, is 2·length / (π · angle in rad).
    Sine {
        /// Arc length of the turn, m.
        length_m: f64,
        /// Heading change, degrees (> 0).
        angle_deg: f64,
        /// Direction.
        turn: Turn,
    },
}

/// A generated-track file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// Display name.
    pub name: String,
    /// A circuit: the pieces must end where they began.
    #[serde(default)]
    pub closed: bool,
    /// Pieces in driving order (`[[piece]]` tables).
    #[serde(default)]
    pub piece: Vec<Piece>,
    /// Alternatively, the centre line as `[x, y]` points in metres; resampled.
    #[serde(default)]
    pub points_m: Option<Vec<[f64; 2]>>,
}

/// The number of elements `length_m` makes, refused (by `key`) when it is not finite or
/// over [`super::MAX_ELEMENTS`] — checked before anything is allocated.
fn check_count(length_m: f64, element_length_m: f64, key: &str) -> Result<usize, InvalidKey> {
    let n = (length_m / element_length_m).round();
    if !(n.is_finite() && n <= super::MAX_ELEMENTS as f64) {
        return Err(bad(
            key.into(),
            format!(
                "{length_m:.0} m at {element_length_m} m per element is more than {} elements",
                super::MAX_ELEMENTS
            ),
        ));
    }
    Ok((n as usize).max(1))
}

/// Largest gap, m, between the end of a closed piece list and its start.
pub const MAX_CLOSING_GAP_M: f64 = 1.0;

fn bad(key: String, message: String) -> InvalidKey {
    InvalidKey { key, message }
}

impl Piece {
    /// Length along the driven line, m.
    pub fn length_m(&self) -> f64 {
        match *self {
            Piece::Straight { length_m } | Piece::Sine { length_m, .. } => length_m,
            Piece::Arc {
                radius_m,
                angle_deg,
                ..
            } => radius_m * angle_deg.to_radians(),
        }
    }

    fn validate(&self, index: usize) -> Result<(), InvalidKey> {
        let key = |name: &str| format!("piece[{index}].{name}");
        let positive = |name: &str, v: f64, max: f64| {
            if v.is_finite() && v > 0.0 && v <= max {
                Ok(())
            } else {
                Err(bad(
                    key(name),
                    format!("must be > 0 and at most {max} (got {v})"),
                ))
            }
        };
        match *self {
            Piece::Straight { length_m } => positive("length_m", length_m, 1.0e6),
            Piece::Arc {
                radius_m,
                angle_deg,
                ..
            } => {
                positive("radius_m", radius_m, 1.0e6)?;
                positive("angle_deg", angle_deg, 3600.0)
            }
            Piece::Sine {
                length_m,
                angle_deg,
                ..
            } => {
                positive("length_m", length_m, 1.0e6)?;
                positive("angle_deg", angle_deg, 3600.0)
            }
        }
    }

    /// Position and heading `s` metres into the piece from `(p0, heading0)`. Sine turns
    /// are integrated (composite Simpson) from `from = (s_from, p_from)`, a point already
    /// known on this piece, so sampling a piece costs O(its length).
    fn at(&self, p0: Point2<f64>, h0: f64, s: f64, from: (f64, Point2<f64>)) -> (Point2<f64>, f64) {
        match *self {
            Piece::Straight { .. } => (p0 + s * Vector2::new(h0.cos(), h0.sin()), h0),
            Piece::Arc { radius_m, turn, .. } => {
                let sg = turn.sign();
                let h = h0 + sg * s / radius_m;
                let p = p0 + sg * radius_m * Vector2::new(h.sin() - h0.sin(), h0.cos() - h.cos());
                (p, h)
            }
            Piece::Sine {
                length_m,
                angle_deg,
                turn,
            } => {
                let k_max = PI * angle_deg.to_radians() / (2.0 * length_m);
                let heading = |u: f64| {
                    h0 + turn.sign() * k_max * length_m / PI * (1.0 - (PI * u / length_m).cos())
                };
                let (s_from, p_from) = from;
                let span = s - s_from;
                // Sub-steps of about 1 cm, at least 4 and at most 64 per sample span (even).
                let n = (((span / 0.01).ceil() as usize).clamp(4, 64) + 1) & !1;
                let du = span / n as f64;
                let mut sum = Vector2::zeros();
                for i in 0..=n {
                    let w = if i == 0 || i == n {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    let h = heading(s_from + i as f64 * du);
                    sum += w * Vector2::new(h.cos(), h.sin());
                }
                (p_from + sum * (du / 3.0), heading(s))
            }
        }
    }
}

impl TrackSpec {
    /// Check every piece; keys are reported as `piece[N].key` counting from 1.
    pub fn validate(&self) -> Result<(), InvalidKey> {
        match (&self.points_m, self.piece.is_empty()) {
            (Some(_), false) => {
                return Err(bad(
                    "points_m".into(),
                    "give either [[piece]] tables or points_m, not both".into(),
                ))
            }
            (None, true) => {
                return Err(bad(
                    "piece".into(),
                    "the track has no pieces: add [[piece]] tables (or a points_m list)".into(),
                ))
            }
            _ => {}
        }
        for (i, piece) in self.piece.iter().enumerate() {
            piece.validate(i + 1)?;
        }
        Ok(())
    }

    /// Total length of the pieces, m.
    pub fn length_m(&self) -> f64 {
        self.piece.iter().map(Piece::length_m).sum()
    }

    /// The track's elements, each piece cut into `round(length / element_length_m)` (at
    /// least one) equal elements, so that no element straddles a join. Each element's
    /// curvature is its exact heading change over its length: 1/R on an arc, 0 on a
    /// straight, the mean across a sine turn's element. A circuit's last element ends at
    /// the start. Refuses too many elements, a circuit that does not close, and an element
    /// that turns by more than 90° (a radius far below the element length), by key.
    /// Call [`TrackSpec::validate`] first; a `points_m` line goes through
    /// [`TrackSpec::points`] and [`Track::from_points`] instead.
    pub fn track(&self, element_length_m: f64) -> Result<Track, InvalidKey> {
        let total = self.length_m();
        check_count(total, element_length_m, "piece")?;
        let counts: Vec<usize> = self
            .piece
            .iter()
            .map(|p| ((p.length_m() / element_length_m).round() as usize).max(1))
            .collect();
        let n: usize = counts.iter().sum();
        if n > super::MAX_ELEMENTS {
            return Err(bad(
                "piece".into(),
                format!(
                    "{total:.0} m at {element_length_m} m per element is more than {} elements",
                    super::MAX_ELEMENTS
                ),
            ));
        }
        let mut elements: Vec<Element> = Vec::with_capacity(n);
        let (mut p0, mut h0, mut s0) = (Point2::origin(), 0.0_f64, 0.0);
        for (index, (piece, &count)) in self.piece.iter().zip(&counts).enumerate() {
            let len = piece.length_m();
            let step = len / count as f64;
            let mut from = (0.0, p0);
            let mut heading_before = h0;
            for k in 1..=count {
                let s = if k == count { len } else { k as f64 * step };
                let (p, h) = piece.at(p0, h0, s, from);
                let turn = h - heading_before;
                if turn.abs() > 0.5 * PI {
                    return Err(bad(
                        format!("piece[{}]", index + 1),
                        format!(
                            "turns {:.0}° within one {step:.3} m element: a radius this tight needs a shorter --element-length",
                            turn.abs().to_degrees()
                        ),
                    ));
                }
                let k_1pm = turn / step;
                elements.push(Element {
                    length_m: step,
                    curvature_1pm: if k_1pm.abs() < super::STRAIGHT_CURVATURE_1PM {
                        0.0
                    } else {
                        k_1pm
                    },
                    end_distance_m: s0 + s,
                    end: p,
                    road: super::Road::FLAT,
                });
                from = (s, p);
                heading_before = h;
            }
            (p0, h0, s0) = (from.1, heading_before, s0 + len);
        }
        if self.closed {
            let gap = p0.coords.norm();
            if gap > MAX_CLOSING_GAP_M {
                return Err(self.open_gap(p0, gap));
            }
            if let Some(last) = elements.last_mut() {
                last.end = Point2::origin();
            }
        }
        let track = Track {
            name: self.name.clone(),
            closed: self.closed,
            start: Point2::origin(),
            elements,
        };
        track
            .check_no_fold()
            .map_err(|message| bad("piece".into(), message))?;
        Ok(track)
    }

    fn open_gap(&self, end: Point2<f64>, gap: f64) -> InvalidKey {
        bad(
            "closed".into(),
            format!(
                "the pieces end {gap:.2} m from the start (at x = {:.2}, y = {:.2} m), more than \
                 {MAX_CLOSING_GAP_M} m: a circuit must end where it began",
                end.x, end.y
            ),
        )
    }

    /// The centre line sampled every `element_length_m` (as near as divides the length).
    /// Closed tracks do not repeat the start point. Call [`TrackSpec::validate`] first.
    pub fn points(&self, element_length_m: f64) -> Result<Vec<Point2<f64>>, InvalidKey> {
        if let Some(points) = &self.points_m {
            let pts: Vec<_> = points.iter().map(|&[x, y]| Point2::new(x, y)).collect();
            let length = super::resample::length_m(&pts, self.closed);
            check_count(length, element_length_m, "points_m")?;
            return Ok(resample(&pts, self.closed, element_length_m));
        }
        let total = self.length_m();
        let n = check_count(total, element_length_m, "piece")?;
        let step = total / n as f64;
        let mut out = Vec::with_capacity(n + 1);
        let (mut p0, mut h0, mut s0) = (Point2::origin(), 0.0_f64, 0.0);
        let mut k = 0;
        for piece in &self.piece {
            let len = piece.length_m();
            let mut from = (0.0, p0);
            while k < n && (k as f64 * step) < s0 + len {
                let s = k as f64 * step - s0;
                let (p, _) = piece.at(p0, h0, s, from);
                from = (s, p);
                out.push(p);
                k += 1;
            }
            let (p_end, h_end) = piece.at(p0, h0, len, from);
            (p0, h0, s0) = (p_end, h_end, s0 + len);
        }
        if self.closed {
            let gap = (p0 - out[0]).norm();
            if gap > MAX_CLOSING_GAP_M {
                return Err(self.open_gap(p0, gap));
            }
        } else {
            out.push(p0);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> TrackSpec {
        let spec: TrackSpec = toml::from_str(text).unwrap();
        spec.validate().unwrap();
        spec
    }

    #[test]
    fn a_circle_of_four_quarter_arcs_closes_on_itself() {
        let s = spec(
            r#"name = "c"
            closed = true
            [[piece]]
            kind = "arc"
            radius_m = 10.0
            angle_deg = 270.0
            turn = "left"
            [[piece]]
            kind = "arc"
            radius_m = 10.0
            angle_deg = 90.0
            turn = "left""#,
        );
        let pts = s.points(0.5).unwrap();
        assert_eq!(pts.len(), (20.0 * PI / 0.5).round() as usize);
        for p in &pts {
            assert!((p - Point2::new(0.0, 10.0)).norm() - 10.0 < 1e-9);
        }
    }

    #[test]
    fn a_sine_turn_turns_by_its_angle_with_the_tightest_radius_mid_way() {
        let s = spec(
            r#"name = "s"
            [[piece]]
            kind = "sine"
            length_m = 45.0
            angle_deg = 180.0
            turn = "right""#,
        );
        let pts = s.points(0.5).unwrap();
        let n = pts.len() - 1;
        let end_dir = pts[n] - pts[n - 1];
        assert!(
            end_dir.x < 0.0 && (end_dir.y / end_dir.norm()).abs() < 1e-3,
            "heads back along -x"
        );
        // Tightest radius 2L/(π·π) = 9.119 m for 45 m and 180°.
        let mid = n / 2;
        let r = 1.0 / crate::track::curvature(pts[mid - 1], pts[mid], pts[mid + 1]);
        assert!((r + 2.0 * 45.0 / (PI * PI)).abs() < 0.01, "{r}");
    }

    #[test]
    fn unknown_piece_keys_and_kinds_are_refused() {
        let extra = r#"name = "x"
            [[piece]]
            kind = "straight"
            length_m = 5.0
            radius_m = 3.0"#;
        assert!(toml::from_str::<TrackSpec>(extra).is_err());
        let kind = r#"name = "x"
            [[piece]]
            kind = "spiral"
            length_m = 5.0"#;
        assert!(toml::from_str::<TrackSpec>(kind).is_err());
    }

    fn road(grade_pct: Option<f64>, z_m: Option<f64>) -> PieceRoad {
        PieceRoad {
            grade_pct,
            z_m,
            ..PieceRoad::default()
        }
    }

    #[test]
    fn piece_heights_integrate_the_grades_and_a_circuit_must_come_back_down() {
        let s = spec(
            r#"name = "c"
            closed = true
            [[piece]]
            kind = "arc"
            radius_m = 10.0
            angle_deg = 180.0
            turn = "left"
            [[piece]]
            kind = "arc"
            radius_m = 10.0
            angle_deg = 180.0
            turn = "left""#,
        );
        let half = 10.0 * PI;
        // Up 2 % and down 2 %: back at the start's height.
        let up_down = [road(Some(2.0), None), road(None, Some(0.0))];
        let surface = s.surface(&up_down, &[], 0.5).unwrap().unwrap();
        let z = &surface.heights[0];
        let top = z.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!((top - 0.02 * half).abs() < 1e-9, "{top}");
        assert!(z.last().unwrap().1.abs() < 1e-12);
        // Up both halves: 1.26 m above the start, refused by the key `closed`.
        let up_up = [road(Some(2.0), None), road(Some(2.0), None)];
        assert_eq!(s.surface(&up_up, &[], 0.5).unwrap_err().key, "closed");
        // A height and a grade on one piece is refused by the height's key.
        let both = [road(Some(2.0), Some(1.0)), road(None, None)];
        assert_eq!(s.surface(&both, &[], 0.5).unwrap_err().key, "piece[1].z_m");
    }

    #[test]
    fn sectors_number_from_zero_at_the_start_line() {
        let s = spec(
            r#"name = "s"
            [[piece]]
            kind = "straight"
            length_m = 100.0"#,
        );
        let at = |m: f64| SectorSpec {
            name: None,
            start_m: m,
        };
        let surface = s.surface(&[], &[at(60.0), at(30.0)], 0.5).unwrap().unwrap();
        assert_eq!(surface.sectors, vec![(0.0, 0), (30.0, 1), (60.0, 2)]);
        let from_zero = s.surface(&[], &[at(0.0), at(50.0)], 0.5).unwrap().unwrap();
        assert_eq!(from_zero.sectors, vec![(0.0, 0), (50.0, 1)]);
        assert_eq!(
            s.surface(&[], &[at(100.0)], 0.5).unwrap_err().key,
            "sector[1].start_m"
        );
        assert!(s.surface(&[], &[], 0.5).unwrap().is_none());
    }

    #[test]
    fn a_circuit_that_does_not_close_is_refused_by_key() {
        let s = spec(
            r#"name = "x"
            closed = true
            [[piece]]
            kind = "straight"
            length_m = 50.0"#,
        );
        assert_eq!(s.points(0.5).unwrap_err().key, "closed");
    }
}

/// The keys of a `[[piece]]` table that say what lies under it (beside its shape).
pub const ROAD_KEYS: [&str; 5] = [
    "grade_pct",
    "grade_end_pct",
    "z_m",
    "bank_deg",
    "grip_factor",
];

/// What lies under one generated piece (issue 17): all optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PieceRoad {
    /// Grade at the piece's start, % (positive uphill); constant along it unless
    /// `grade_end_pct` is given.
    pub grade_pct: Option<f64>,
    /// Grade at the piece's end, %: the grade changes linearly along the piece (a vertical
    /// curve of constant κ_v: a crest or a dip).
    pub grade_end_pct: Option<f64>,
    /// Height at the piece's end, m (instead of a grade: the grade that gets there).
    pub z_m: Option<f64>,
    /// Bank, degrees: on an arc or a sine turn, positive banks INTO the turn; on a
    /// straight, positive falls to the left.
    pub bank_deg: Option<f64>,
    /// Factor on μ over the piece.
    pub grip_factor: Option<f64>,
}

/// A `[[sector]]` table: a sector line at `start_m` (plan-view distance, m).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectorSpec {
    /// Its name, for the reader.
    #[serde(default)]
    pub name: Option<String>,
    /// Where it starts, m from the start line.
    pub start_m: f64,
}

impl TrackSpec {
    /// The road under the pieces (`roads`, one per piece, or none) and the sector lines:
    /// heights at every element node of [`TrackSpec::track`] (exact: a constant grade is
    /// linear, a vertical curve quadratic), bank and grip per piece, sectors from their
    /// starts. `None` when nothing is given. Refuses, by key, a grade beyond ±30 %, a bank
    /// beyond ±45°, a grip factor outside (0, 2], `z_m` beside a grade, sectors out of the
    /// track or at one distance, and a circuit that does not end at its start's height
    /// (within 1 m, spread along the lap).
    pub fn surface(
        &self,
        roads: &[PieceRoad],
        sectors: &[SectorSpec],
        element_length_m: f64,
    ) -> Result<Option<super::surface::Surface>, InvalidKey> {
        use super::surface::{Surface, MAX_BANK_DEG, MAX_GRADE, MAX_GRIP_FACTOR};
        let mut surface = Surface {
            heights_exact: true,
            ..Surface::default()
        };
        let total_m = match &self.points_m {
            Some(p) => {
                let pts: Vec<_> = p.iter().map(|&[x, y]| Point2::new(x, y)).collect();
                super::resample::length_m(&pts, self.closed)
            }
            None => self.length_m(),
        };
        for (i, r) in roads.iter().enumerate() {
            let key = |k: &str| format!("piece[{}].{k}", i + 1);
            let check = |k: &str, v: Option<f64>, lo: f64, hi: f64, what: &str| match v {
                Some(v) if !(v.is_finite() && v >= lo && v <= hi) => {
                    Err(bad(key(k), format!("expected {what} (got {v})")))
                }
                _ => Ok(()),
            };
            let g = 100.0 * MAX_GRADE;
            let grade_what = format!("a grade within ±{g:.0} %");
            check("grade_pct", r.grade_pct, -g, g, &grade_what)?;
            check("grade_end_pct", r.grade_end_pct, -g, g, &grade_what)?;
            check("z_m", r.z_m, -1.0e4, 1.0e4, "a height within 10 km (m)")?;
            check(
                "bank_deg",
                r.bank_deg,
                -MAX_BANK_DEG,
                MAX_BANK_DEG,
                &format!("a bank within ±{MAX_BANK_DEG}°"),
            )?;
            check(
                "grip_factor",
                r.grip_factor,
                f64::MIN_POSITIVE,
                MAX_GRIP_FACTOR,
                &format!("a grip factor above 0 and at most {MAX_GRIP_FACTOR}"),
            )?;
            if r.z_m.is_some() && (r.grade_pct.is_some() || r.grade_end_pct.is_some()) {
                return Err(bad(
                    key("z_m"),
                    "give a piece's height at its end (z_m) or its grade (grade_pct), not both"
                        .into(),
                ));
            }
        }
        let any = |f: &dyn Fn(&PieceRoad) -> bool| roads.iter().any(f);
        if !roads.is_empty() && self.points_m.is_none() {
            let heights =
                any(&|r| r.grade_pct.is_some() || r.grade_end_pct.is_some() || r.z_m.is_some());
            let banked = any(&|r| r.bank_deg.is_some());
            let grip = any(&|r| r.grip_factor.is_some());
            let mut z_nodes = vec![(0.0, 0.0)];
            let (mut s0, mut z0) = (0.0, 0.0);
            for (i, piece) in self.piece.iter().enumerate() {
                let r = roads.get(i).cloned().unwrap_or_default();
                let len = piece.length_m();
                let (g0, g1) = match r.z_m {
                    Some(z) => ((z - z0) / len, (z - z0) / len),
                    None => {
                        let g0 = r.grade_pct.unwrap_or(0.0) / 100.0;
                        (g0, r.grade_end_pct.map_or(g0, |g| g / 100.0))
                    }
                };
                if (g0.abs().max(g1.abs())) > MAX_GRADE {
                    return Err(bad(
                        format!("piece[{}].z_m", i + 1),
                        format!(
                            "climbs at {:.1} % to get there; expected at most ±{:.0} %",
                            100.0 * g0,
                            100.0 * MAX_GRADE
                        ),
                    ));
                }
                let count = ((len / element_length_m).round() as usize).max(1);
                let step = len / count as f64;
                if heights {
                    for k in 1..=count {
                        let u = if k == count { len } else { k as f64 * step };
                        z_nodes.push((s0 + u, z0 + g0 * u + (g1 - g0) * u * u / (2.0 * len)));
                    }
                }
                if banked {
                    let b = r.bank_deg.unwrap_or(0.0)
                        * match piece {
                            Piece::Straight { .. } => 1.0,
                            Piece::Arc { turn, .. } | Piece::Sine { turn, .. } => turn.sign(),
                        };
                    surface.bank_deg.extend([(s0, b), (s0 + len, b)]);
                }
                if grip {
                    surface.grip.push((s0, r.grip_factor.unwrap_or(1.0)));
                }
                z0 += g0 * len + 0.5 * (g1 - g0) * len;
                s0 += len;
            }
            if heights {
                if self.closed && z0.abs() > MAX_CLOSING_GAP_M {
                    return Err(bad(
                        "closed".into(),
                        format!(
                            "the pieces end {z0:.2} m {} where they began, more than {MAX_CLOSING_GAP_M} m: a circuit must end at its start's height",
                            if z0 > 0.0 { "above" } else { "below" }
                        ),
                    ));
                }
                surface.heights = vec![z_nodes];
            }
        }
        let mut starts: Vec<(usize, f64)> = sectors
            .iter()
            .enumerate()
            .map(|(i, s)| (i, s.start_m))
            .collect();
        for &(i, s) in &starts {
            if !(s.is_finite() && s >= 0.0 && s < total_m) {
                return Err(bad(
                    format!("sector[{}].start_m", i + 1),
                    format!("expected a distance from 0 to the track's {total_m:.1} m (got {s})"),
                ));
            }
        }
        starts.sort_by(|a, b| a.1.total_cmp(&b.1));
        if let Some(w) = starts.windows(2).find(|w| w[1].1 == w[0].1) {
            return Err(bad(
                format!("sector[{}].start_m", w[1].0 + 1),
                format!("two sectors start at {} m", w[1].1),
            ));
        }
        if !starts.is_empty() {
            let offset = u32::from(starts[0].1 > 0.0);
            if offset == 1 {
                surface.sectors.push((0.0, 0));
            }
            for (k, &(_, s)) in starts.iter().enumerate() {
                surface.sectors.push((s, k as u32 + offset));
            }
        }
        Ok((!surface.is_empty()).then_some(surface))
    }
}
