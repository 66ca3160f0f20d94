//! Track stage, the third dimension (issue 17): what lies under and along an element —
//! its grade, vertical curvature, banking, grip and sector.
//!
//! Every element carries a [`Road`]; a flat track's is [`Road::FLAT`], with which every
//! force is computed exactly as on a plane (same arithmetic, same bits). The vehicle
//! models resolve gravity and the turn in the road's plane from it (README: the road).
//!
//! Conventions: the grade θ is positive uphill in the driving direction. The bank φ is
//! positive where the road falls toward the driver's left (a left turn, positive
//! curvature, is banked into; a right turn off-camber). The vertical curvature κ_v is
//! positive in a dip (the road curves up: the tyres are loaded) and negative on a crest.

/// The road under one element, with the trigonometry the force models need computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Road {
    sin_grade: f64,
    cos_grade: f64,
    sin_bank: f64,
    cos_bank: f64,
    vertical_curvature_1pm: f64,
    grip_factor: f64,
    /// Height of the element's end above the start, m.
    pub z_end_m: f64,
    /// Sector of the element, from 0.
    pub sector: u32,
}

impl Default for Road {
    fn default() -> Self {
        Road::FLAT
    }
}

impl Road {
    /// A level, unbanked road at the tyres' own grip, in the first sector.
    pub const FLAT: Road = Road {
        sin_grade: 0.0,
        cos_grade: 1.0,
        sin_bank: 0.0,
        cos_bank: 1.0,
        vertical_curvature_1pm: 0.0,
        grip_factor: 1.0,
        z_end_m: 0.0,
        sector: 0,
    };

    /// A road of grade angle `grade_rad` (positive uphill), bank `bank_rad` (positive
    /// falling to the left), vertical curvature `vertical_curvature_1pm` (positive in a
    /// dip) and μ scaled by `grip_factor`; at height 0, sector 0.
    pub fn new(
        grade_rad: f64,
        bank_rad: f64,
        vertical_curvature_1pm: f64,
        grip_factor: f64,
    ) -> Road {
        Road {
            sin_grade: grade_rad.sin(),
            cos_grade: grade_rad.cos(),
            sin_bank: bank_rad.sin(),
            cos_bank: bank_rad.cos(),
            vertical_curvature_1pm,
            grip_factor,
            ..Road::FLAT
        }
    }

    /// This road at height `z_end_m` (m) and in sector `sector` (from 0).
    pub fn at(self, z_end_m: f64, sector: u32) -> Road {
        Road {
            z_end_m,
            sector,
            ..self
        }
    }

    /// Whether the forces on this road are those of a level, unbanked plane at the tyres'
    /// own grip (its height and sector do not matter).
    pub fn is_flat(&self) -> bool {
        self.sin_grade == 0.0
            && self.sin_bank == 0.0
            && self.vertical_curvature_1pm == 0.0
            && self.grip_factor == 1.0
    }

    /// [`Road::is_flat`] without branches (a −0 angle counts as not flat), for scans.
    #[inline(always)]
    pub(crate) fn is_flat_bits(&self) -> bool {
        (self.sin_grade.to_bits() | self.sin_bank.to_bits() | self.vertical_curvature_1pm.to_bits())
            == 0
            && self.grip_factor.to_bits() == 1f64.to_bits()
    }

    /// Grade angle θ, rad (positive uphill).
    pub fn grade_rad(&self) -> f64 {
        self.sin_grade.atan2(self.cos_grade)
    }

    /// Grade, % (100 tan θ).
    pub fn grade_pct(&self) -> f64 {
        100.0 * self.sin_grade / self.cos_grade
    }

    /// Bank angle φ, rad (positive where the road falls to the left).
    pub fn bank_rad(&self) -> f64 {
        self.sin_bank.atan2(self.cos_bank)
    }

    /// sin θ: the share of gravity along the road (positive uphill, against the car).
    #[inline(always)]
    pub fn sin_grade(&self) -> f64 {
        self.sin_grade
    }

    /// cos θ.
    #[inline(always)]
    pub fn cos_grade(&self) -> f64 {
        self.cos_grade
    }

    /// sin φ.
    #[inline(always)]
    pub fn sin_bank(&self) -> f64 {
        self.sin_bank
    }

    /// cos φ.
    #[inline(always)]
    pub fn cos_bank(&self) -> f64 {
        self.cos_bank
    }

    /// Vertical curvature κ_v, 1/m (positive in a dip, negative on a crest).
    #[inline(always)]
    pub fn vertical_curvature_1pm(&self) -> f64 {
        self.vertical_curvature_1pm
    }

    /// The factor on the tyres' μ (1: their own grip).
    #[inline(always)]
    pub fn grip_factor(&self) -> f64 {
        self.grip_factor
    }

    /// Gravity's share into the road, cos θ cos φ (1 on the flat).
    #[inline(always)]
    pub fn normal_gravity(&self) -> f64 {
        self.cos_grade * self.cos_bank
    }

    /// Gravity's share across the road toward the left, cos θ sin φ (0 on the flat).
    #[inline(always)]
    pub fn lateral_gravity(&self) -> f64 {
        self.cos_grade * self.sin_bank
    }

    /// The normal acceleration per speed² that a turn of `curvature_1pm` (signed) and the
    /// vertical curvature add, 1/m: v² times this presses the car into the road
    /// (κ sin φ + κ_v cos φ; 0 on the flat). The turn's acceleration is horizontal and the
    /// vertical curvature's is in the vertical plane: the bank tilts the road's normal
    /// away from both.
    #[inline(always)]
    pub fn normal_curvature_1pm(&self, curvature_1pm: f64) -> f64 {
        curvature_1pm * self.sin_bank + self.vertical_curvature_1pm * self.cos_bank
    }

    /// The lateral acceleration per speed² (toward the left, in the road's plane) that the
    /// tyres must give for a turn of `curvature_1pm` (signed), 1/m: κ cos φ − κ_v sin φ
    /// (κ on the flat).
    #[inline(always)]
    pub fn lateral_curvature_1pm(&self, curvature_1pm: f64) -> f64 {
        curvature_1pm * self.cos_bank - self.vertical_curvature_1pm * self.sin_bank
    }
}

impl Road {
    /// Whether two neighbouring elements' roads may be merged into one element: the same
    /// sector and grip factor, and no step in grade (0.5 %), bank (0.5°) or vertical
    /// curvature (a 1 km radius) between them — a line across which nothing jumps.
    pub fn joins(&self, next: &Road) -> bool {
        self.sector == next.sector
            && self.grip_factor == next.grip_factor
            && (self.sin_grade - next.sin_grade).abs() <= 0.005
            && (self.sin_bank - next.sin_bank).abs() <= 0.5f64.to_radians()
            && (self.vertical_curvature_1pm - next.vertical_curvature_1pm).abs() <= 1e-3
    }

    /// The road of an element made of this one (`length_m`) and the `next` one
    /// (`next_length_m`): their angles and vertical curvature averaged by length, the
    /// next one's end height and sector. Two flat roads merge into a flat one.
    pub fn merged(&self, length_m: f64, next: &Road, next_length_m: f64) -> Road {
        if self.is_flat() && next.is_flat() {
            return *next;
        }
        let w = length_m / (length_m + next_length_m);
        let mean = |a: f64, b: f64| w * a + (1.0 - w) * b;
        Road::new(
            mean(self.grade_rad(), next.grade_rad()),
            mean(self.bank_rad(), next.bank_rad()),
            mean(self.vertical_curvature_1pm, next.vertical_curvature_1pm),
            mean(self.grip_factor, next.grip_factor),
        )
        .at(next.z_end_m, next.sector)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_road_has_no_gravity_off_the_normal_and_no_curvature() {
        let r = Road::new(0.0, 0.0, 0.0, 1.0);
        assert!(r.is_flat());
        assert_eq!(r, Road::FLAT);
        assert_eq!(r.normal_gravity(), 1.0);
        assert_eq!(r.lateral_gravity(), 0.0);
        assert_eq!(r.normal_curvature_1pm(0.1), 0.0);
    }

    #[test]
    fn a_three_percent_grade_reads_back() {
        let r = Road::new(0.03f64.atan(), 0.0, 0.0, 1.0);
        assert!((r.grade_pct() - 3.0).abs() < 1e-12);
        assert!(!r.is_flat());
        let b = Road::new(0.0, 10f64.to_radians(), 0.0, 1.0);
        assert!((b.bank_rad().to_degrees() - 10.0).abs() < 1e-12);
        // A left turn on a road falling to the left is pressed into it.
        assert!(b.normal_curvature_1pm(0.1) > 0.0);
        assert!(b.normal_curvature_1pm(-0.1) < 0.0);
    }
}
