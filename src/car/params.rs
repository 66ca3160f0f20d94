//! The car's parameters as one table (issues 15 and 16): every key of a car file with its
//! unit, its range, its default and its accessors on the typed [`CarSpec`].
//!
//! The car file's range checks ([`CarSpec::validate`]), `--set`, `sweep --vary`,
//! `sensitivity`, `events --vary` and `compare --fit` all go through [`PARAMS`], so the
//! checks exist once and a new car parameter is one line of that table:
//!
//! ```text
//! opt!("chassis.cg_height_m", "m", Range::Between(0.0, 10.0), chassis, chassis_mut, cg_height_m, |_| Some(0.0)),
//! ```
//!
//! (a key, its unit, its range, the section and field on [`CarSpec`], and its value when
//! the file does not give it). Setting a key of an absent section (`[chassis]`,
//! `[brakes]`, `[tire.front]`) creates the section. Rules between keys (a tyre model and
//! the keys it needs, one gear ratio or a gearbox) are [`super::rules`]. Pure: no TOML, no
//! text parsing (reading `KEY=VALUE` is [`crate::input::overrides`]).

use super::axle::{Driven, Fuel, PowertrainKind};
use super::{
    AccumulatorSpec, AeroSpec, AxleTireSpec, BiasKind, BrakesSpec, CarSpec, ChassisSpec,
    InvalidKey, PowerLimitAt, PowertrainSpec, TireModelKind, TireSpec,
};
use std::fmt;

/// A parameter's value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number in the parameter's unit.
    Number(f64),
    /// A line of text (the car's name, a file name).
    Text(String),
    /// `[x, y]` points (the torque curve).
    Points(Vec<[f64; 2]>),
    /// One of the parameter's named choices (`linear`).
    Choice(&'static str),
    /// A list of numbers (the gear ratios).
    List(Vec<f64>),
}

impl fmt::Display for Value {
    /// Numbers as their shortest exact decimal (`250`, `0.3`), so one value has one text.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Number(v) => write!(f, "{v}"),
            Value::Text(s) => f.write_str(s),
            Value::Choice(s) => f.write_str(s),
            Value::Points(points) => {
                f.write_str("[")?;
                for (i, [x, y]) in points.iter().enumerate() {
                    let comma = if i == 0 { "" } else { ", " };
                    write!(f, "{comma}[{x}, {y}]")?;
                }
                f.write_str("]")
            }
            Value::List(list) => {
                f.write_str("[")?;
                for (i, x) in list.iter().enumerate() {
                    let comma = if i == 0 { "" } else { ", " };
                    write!(f, "{comma}{x}")?;
                }
                f.write_str("]")
            }
        }
    }
}

/// The values a number parameter may take (always finite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// `lo ≤ x ≤ hi`.
    Between(f64, f64),
    /// `lo < x ≤ hi`.
    AboveAtMost(f64, f64),
    /// `x > lo`.
    Above(f64),
    /// `0 < x ≤ 1` (an efficiency).
    Share,
}

impl Range {
    /// Whether `x` is in the range (NaN never is).
    pub fn contains(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Range::Between(lo, hi) => (lo..=hi).contains(&x),
                Range::AboveAtMost(lo, hi) => x > lo && x <= hi,
                Range::Above(lo) => x > lo,
                Range::Share => x > 0.0 && x <= 1.0,
            }
    }

    /// What the range expects, in words, with the unit (`between 1 and 100000 kg`).
    pub fn expected(self, unit: &str) -> String {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        match self {
            Range::Between(lo, hi) => format!("between {lo} and {hi}{unit}"),
            Range::AboveAtMost(lo, hi) => format!("> {lo} and at most {hi}{unit}"),
            Range::Above(lo) => format!("> {lo}{unit}"),
            Range::Share => "in (0, 1]".into(),
        }
    }
}

/// An enum of the car file written as one of a few names (`model = "linear"`): the names
/// are the file's, the same as serde's.
pub trait Named: Sized + Copy + 'static {
    /// Every name, in the order the errors list them.
    const NAMES: &'static [&'static str];
    /// The value's name.
    fn name(self) -> &'static str;
    /// The value of a name.
    fn from_name(name: &str) -> Option<Self>;
}

/// `Named` for a file enum: its variants and their names.
macro_rules! named {
    ($ty:ty { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl Named for $ty {
            const NAMES: &'static [&'static str] = &[$($name),+];
            fn name(self) -> &'static str {
                match self {
                    $(<$ty>::$variant => $name),+
                }
            }
            fn from_name(name: &str) -> Option<Self> {
                match name {
                    $($name => Some(<$ty>::$variant),)+
                    _ => None,
                }
            }
        }
    };
}

named!(TireModelKind { Constant => "constant", Linear => "linear", MagicFormula => "magic_formula" });
named!(Driven { All => "all", Rear => "rear", Front => "front" });
named!(PowertrainKind { Electric => "electric", Combustion => "combustion" });
named!(Fuel { Gasoline => "gasoline", E85 => "e85" });
named!(BiasKind { Ideal => "ideal" });
named!(PowerLimitAt { Accumulator => "accumulator", Motor => "motor" });

/// What a parameter holds, with its typed accessors. A getter returns `None` where the
/// car file leaves the key out and it has no default (`tire.mu` on a car with linear
/// tyres, `brakes.bias_front` on a car with ideal bias), else the file's value or the
/// default the model uses (`Some(0.0)` for `chassis.cg_height_m` on a single mass).
#[derive(Clone, Copy)]
pub enum Kind {
    /// A finite number in `range`, in `unit`.
    Number {
        /// Unit, as written after a value (`kg`, `m²`; empty for a ratio).
        unit: &'static str,
        /// Allowed values.
        range: Range,
        /// Read it (with its default).
        get: fn(&CarSpec) -> Option<f64>,
        /// Write it.
        set: fn(&mut CarSpec, f64),
    },
    /// A line of text that must not be empty.
    Text {
        /// Read it.
        get: fn(&CarSpec) -> Option<&str>,
        /// Write it.
        set: fn(&mut CarSpec, String),
    },
    /// A list of `[x, y]` points.
    Points {
        /// What one point is, e.g. `[rpm, N·m]`.
        unit: &'static str,
        /// Refuse an impossible list: what is wrong.
        check: fn(&[[f64; 2]]) -> Result<(), String>,
        /// Read it.
        get: fn(&CarSpec) -> &[[f64; 2]],
        /// Write it.
        set: fn(&mut CarSpec, Vec<[f64; 2]>),
    },
    /// One of a few names.
    Choice {
        /// Every name it may take.
        choices: &'static [&'static str],
        /// Read it (with its default).
        get: fn(&CarSpec) -> Option<&'static str>,
        /// Write it (a name of `choices`).
        set: fn(&mut CarSpec, &'static str),
    },
    /// A list of numbers, each in `range`.
    List {
        /// Unit of each number.
        unit: &'static str,
        /// Allowed values of each number.
        range: Range,
        /// Refuse an impossible list (beyond its numbers' range): what is wrong.
        check: fn(&[f64]) -> Result<(), String>,
        /// Read it.
        get: fn(&CarSpec) -> Option<&[f64]>,
        /// Write it.
        set: fn(&mut CarSpec, Vec<f64>),
    },
}

/// One car parameter: its dotted key (as in the car file) and what it holds.
#[derive(Clone, Copy)]
pub struct Param {
    /// Dotted key, e.g. `aero.cla_m2`.
    pub key: &'static str,
    /// Type, unit, range and accessors.
    pub kind: Kind,
}

impl fmt::Debug for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Param({})", self.key)
    }
}

impl PartialEq for Param {
    fn eq(&self, other: &Param) -> bool {
        self.key == other.key
    }
}

// The sections of the car, absent ones read as empty and created when written.
static NO_CHASSIS: ChassisSpec = ChassisSpec {
    wheelbase_m: None,
    cg_height_m: None,
    front_weight_fraction: None,
    track_front_m: None,
    track_rear_m: None,
    roll_stiffness_front_fraction: None,
};
static NO_BRAKES: BrakesSpec = BrakesSpec {
    bias_front: None,
    bias: None,
};
static NO_AXLE_TIRE: AxleTireSpec = AxleTireSpec {
    model: None,
    mu: None,
    mu_x: None,
    mu_y: None,
    fz0_n: None,
    dmu_x_dfz_1pn: None,
    dmu_y_dfz_1pn: None,
    tir_file: None,
    grip_scale: None,
    friction_exponent: None,
    tir_peak: None,
};

fn aero(c: &CarSpec) -> &AeroSpec {
    &c.aero
}
fn aero_mut(c: &mut CarSpec) -> &mut AeroSpec {
    &mut c.aero
}
fn tire(c: &CarSpec) -> &TireSpec {
    &c.tire
}
fn tire_mut(c: &mut CarSpec) -> &mut TireSpec {
    &mut c.tire
}
fn front(c: &CarSpec) -> &AxleTireSpec {
    c.tire.front.as_ref().unwrap_or(&NO_AXLE_TIRE)
}
fn front_mut(c: &mut CarSpec) -> &mut AxleTireSpec {
    c.tire.front.get_or_insert_with(Default::default)
}
fn rear(c: &CarSpec) -> &AxleTireSpec {
    c.tire.rear.as_ref().unwrap_or(&NO_AXLE_TIRE)
}
fn rear_mut(c: &mut CarSpec) -> &mut AxleTireSpec {
    c.tire.rear.get_or_insert_with(Default::default)
}
fn powertrain(c: &CarSpec) -> &PowertrainSpec {
    &c.powertrain
}
fn powertrain_mut(c: &mut CarSpec) -> &mut PowertrainSpec {
    &mut c.powertrain
}
fn chassis(c: &CarSpec) -> &ChassisSpec {
    c.chassis.as_ref().unwrap_or(&NO_CHASSIS)
}
fn chassis_mut(c: &mut CarSpec) -> &mut ChassisSpec {
    c.chassis.get_or_insert_with(Default::default)
}
static NO_ACCUMULATOR: AccumulatorSpec = AccumulatorSpec {
    cells_series: f64::NAN,
    cells_parallel: f64::NAN,
    cell_capacity_ah: f64::NAN,
    cell_resistance_ohm: f64::NAN,
    ocv_v: Vec::new(),
    min_cell_voltage_v: None,
    discharge_current_limit_a: None,
    charge_current_limit_a: None,
    max_cell_voltage_v: None,
    initial_soc: None,
    power_limit_at: None,
    heat_capacity_j_per_k: None,
    thermal_resistance_k_per_w: None,
    ambient_temperature_c: None,
    initial_temperature_c: None,
    derate_temperature_c: None,
    max_temperature_c: None,
};
/// The accumulator, if the car has one.
fn pack(c: &CarSpec) -> Option<&AccumulatorSpec> {
    c.accumulator.as_ref()
}
/// The accumulator section for writing: created empty (its required keys NaN, which the
/// checks refuse until they are set) when the car has none.
fn pack_mut(c: &mut CarSpec) -> &mut AccumulatorSpec {
    c.accumulator.get_or_insert_with(|| NO_ACCUMULATOR.clone())
}
fn pack_or_none(c: &CarSpec) -> &AccumulatorSpec {
    pack(c).unwrap_or(&NO_ACCUMULATOR)
}
fn brakes(c: &CarSpec) -> &BrakesSpec {
    c.brakes.as_ref().unwrap_or(&NO_BRAKES)
}
fn brakes_mut(c: &mut CarSpec) -> &mut BrakesSpec {
    c.brakes.get_or_insert_with(Default::default)
}

/// The static front weight share the defaults of λ and a_b follow (default ½).
fn weight_front(c: &CarSpec) -> f64 {
    chassis(c).front_weight_fraction.unwrap_or(0.5)
}

/// A required number parameter: key, unit, range, field path on [`CarSpec`].
macro_rules! number {
    ($key:literal, $unit:literal, $range:expr, $($field:ident).+) => {
        Param {
            key: $key,
            kind: Kind::Number {
                unit: $unit,
                range: $range,
                get: |c| Some(c.$($field).+),
                set: |c, v| c.$($field).+ = v,
            },
        }
    };
}

/// An optional number parameter: key, unit, range, section getters, field, and its value
/// when the file does not give it (`|_| None` for none).
macro_rules! opt {
    ($key:literal, $unit:literal, $range:expr, $sec:ident, $sec_mut:ident, $field:ident, $default:expr) => {
        Param {
            key: $key,
            kind: Kind::Number {
                unit: $unit,
                range: $range,
                get: |c| {
                    let default: fn(&CarSpec) -> Option<f64> = $default;
                    $sec(c).$field.or_else(|| default(c))
                },
                set: |c, v| $sec_mut(c).$field = Some(v),
            },
        }
    };
}

/// A choice parameter: key, its enum, section getters, field, and its default.
macro_rules! choice {
    ($key:literal, $ty:ty, $sec:ident, $sec_mut:ident, $field:ident, $default:expr) => {
        Param {
            key: $key,
            kind: Kind::Choice {
                choices: <$ty as Named>::NAMES,
                get: |c| {
                    let default: fn(&CarSpec) -> Option<$ty> = $default;
                    $sec(c).$field.or_else(|| default(c)).map(Named::name)
                },
                set: |c, v| $sec_mut(c).$field = <$ty as Named>::from_name(v),
            },
        }
    };
}

/// A text parameter: key, field path.
macro_rules! text {
    ($key:literal, $($field:ident).+) => {
        Param {
            key: $key,
            kind: Kind::Text {
                get: |c| Some(&c.$($field).+),
                set: |c, v| c.$($field).+ = v,
            },
        }
    };
}

/// A `.tir` file name: setting it forgets the coefficients read from the old one (the
/// app reads the new file, [`crate::input::car_toml::read_tires`]).
macro_rules! tir_file {
    ($key:literal, $sec:ident, $sec_mut:ident) => {
        Param {
            key: $key,
            kind: Kind::Text {
                get: |c| $sec(c).tir_file.as_deref(),
                set: |c, v| {
                    let s = $sec_mut(c);
                    s.tir_file = Some(v);
                    s.tir_peak = None;
                },
            },
        }
    };
}

/// A list-of-points parameter: key, what a point is, its check, field path.
macro_rules! points {
    ($key:literal, $unit:literal, $check:expr, $($field:ident).+) => {
        Param {
            key: $key,
            kind: Kind::Points {
                unit: $unit,
                check: $check,
                get: |c| &c.$($field).+,
                set: |c, v| c.$($field).+ = v,
            },
        }
    };
}

/// A required number of `[accumulator]`: key, unit, range, field (none without the
/// section).
macro_rules! pack_number {
    ($key:literal, $unit:literal, $range:expr, $field:ident) => {
        Param {
            key: $key,
            kind: Kind::Number {
                unit: $unit,
                range: $range,
                get: |c| pack(c).map(|a| a.$field),
                set: |c, v| pack_mut(c).$field = v,
            },
        }
    };
}

/// An optional number of `[accumulator]`: key, unit, range, field, its default from the
/// section (none without the section).
macro_rules! pack_opt {
    ($key:literal, $unit:literal, $range:expr, $field:ident, $default:expr) => {
        Param {
            key: $key,
            kind: Kind::Number {
                unit: $unit,
                range: $range,
                get: |c| {
                    let default: fn(&AccumulatorSpec) -> Option<f64> = $default;
                    pack(c).and_then(|a| a.$field.or_else(|| default(a)))
                },
                set: |c, v| pack_mut(c).$field = Some(v),
            },
        }
    };
}

/// Friction coefficients: wide, a typo of 13 for 1.3 is still caught.
const MU: Range = Range::AboveAtMost(0.0, 10.0);
/// Load sensitivity dμ/dF_z, 1/N: a tyre losing 0.1 of μ per 10 N is a unit slip (1/kN).
const DMU_DFZ: Range = Range::Between(-0.01, 0.01);
/// A reference load, N.
const LOAD_N: Range = Range::AboveAtMost(0.0, 1.0e6);
/// `grip_scale`: belts to asphalt (teams use 0.6–0.7), up to 5 for an odd fit.
const GRIP_SCALE: Range = Range::AboveAtMost(0.0, 5.0);
/// Combined-slip exponent: 1 a diamond, 2 the ellipse, large a box.
const EXPONENT: Range = Range::Between(1.0, 20.0);
/// A share of something, both ends allowed.
const FRACTION: Range = Range::Between(0.0, 1.0);

/// Every parameter of a car file, in the order the file's checks run. The bounds are wide
/// (a mass of 10⁶ kg is refused) so that typing slips are caught, not unusual cars.
pub static PARAMS: &[Param] = &[
    text!("name", name),
    number!("mass_kg", "kg", Range::Between(1.0, 1.0e5), mass_kg),
    number!(
        "gravity_mps2",
        "m/s²",
        Range::AboveAtMost(0.0, 100.0),
        gravity_mps2
    ),
    // [chassis] (first: the defaults of λ and a_b are its weight split, checked first)
    opt!(
        "chassis.wheelbase_m",
        "m",
        Range::AboveAtMost(0.0, 50.0),
        chassis,
        chassis_mut,
        wheelbase_m,
        |_| Some(super::axle::DEFAULT_WHEELBASE_M)
    ),
    opt!(
        "chassis.cg_height_m",
        "m",
        Range::Between(0.0, 10.0),
        chassis,
        chassis_mut,
        cg_height_m,
        |_| Some(0.0)
    ),
    opt!(
        "chassis.front_weight_fraction",
        "",
        FRACTION,
        chassis,
        chassis_mut,
        front_weight_fraction,
        |_| Some(0.5)
    ),
    opt!(
        "chassis.track_front_m",
        "m",
        Range::AboveAtMost(0.0, 20.0),
        chassis,
        chassis_mut,
        track_front_m,
        |_| Some(super::axle::DEFAULT_TRACK_M)
    ),
    opt!(
        "chassis.track_rear_m",
        "m",
        Range::AboveAtMost(0.0, 20.0),
        chassis,
        chassis_mut,
        track_rear_m,
        |_| Some(super::axle::DEFAULT_TRACK_M)
    ),
    opt!(
        "chassis.roll_stiffness_front_fraction",
        "",
        FRACTION,
        chassis,
        chassis_mut,
        roll_stiffness_front_fraction,
        |c| Some(weight_front(c))
    ),
    // [aero]
    number!("aero.cda_m2", "m²", Range::Between(0.0, 100.0), aero.cda_m2),
    number!(
        "aero.cla_m2",
        "m²",
        Range::Between(-100.0, 100.0),
        aero.cla_m2
    ),
    number!(
        "aero.air_density_kgpm3",
        "kg/m³",
        Range::AboveAtMost(0.0, 10.0),
        aero.air_density_kgpm3
    ),
    opt!(
        "aero.front_downforce_fraction",
        "",
        FRACTION,
        aero,
        aero_mut,
        front_downforce_fraction,
        |c| Some(weight_front(c))
    ),
    opt!(
        "aero.drag_height_m",
        "m",
        Range::Between(0.0, 10.0),
        aero,
        aero_mut,
        drag_height_m,
        |_| Some(0.0)
    ),
    // [tire]
    choice!(
        "tire.model",
        TireModelKind,
        tire,
        tire_mut,
        model,
        |_| Some(TireModelKind::Constant)
    ),
    opt!("tire.mu", "", MU, tire, tire_mut, mu, |_| None),
    opt!("tire.mu_x", "", MU, tire, tire_mut, mu_x, |_| None),
    opt!("tire.mu_y", "", MU, tire, tire_mut, mu_y, |_| None),
    opt!("tire.fz0_n", "N", LOAD_N, tire, tire_mut, fz0_n, |_| None),
    opt!(
        "tire.dmu_x_dfz_1pn",
        "1/N",
        DMU_DFZ,
        tire,
        tire_mut,
        dmu_x_dfz_1pn,
        |_| Some(0.0)
    ),
    opt!(
        "tire.dmu_y_dfz_1pn",
        "1/N",
        DMU_DFZ,
        tire,
        tire_mut,
        dmu_y_dfz_1pn,
        |_| Some(0.0)
    ),
    tir_file!("tire.tir_file", tire, tire_mut),
    opt!(
        "tire.grip_scale",
        "",
        GRIP_SCALE,
        tire,
        tire_mut,
        grip_scale,
        |_| Some(1.0)
    ),
    opt!(
        "tire.friction_exponent",
        "",
        EXPONENT,
        tire,
        tire_mut,
        friction_exponent,
        |_| Some(2.0)
    ),
    number!(
        "tire.radius_m",
        "m",
        Range::AboveAtMost(0.0, 5.0),
        tire.radius_m
    ),
    // [tire.front]: each key defaults to [tire]'s.
    choice!(
        "tire.front.model",
        TireModelKind,
        front,
        front_mut,
        model,
        |c| Some(c.tire.model.unwrap_or_default())
    ),
    opt!("tire.front.mu", "", MU, front, front_mut, mu, |c| c.tire.mu),
    opt!("tire.front.mu_x", "", MU, front, front_mut, mu_x, |c| c
        .tire
        .mu_x),
    opt!("tire.front.mu_y", "", MU, front, front_mut, mu_y, |c| c
        .tire
        .mu_y),
    opt!(
        "tire.front.fz0_n",
        "N",
        LOAD_N,
        front,
        front_mut,
        fz0_n,
        |c| c.tire.fz0_n
    ),
    opt!(
        "tire.front.dmu_x_dfz_1pn",
        "1/N",
        DMU_DFZ,
        front,
        front_mut,
        dmu_x_dfz_1pn,
        |c| Some(c.tire.dmu_x_dfz_1pn.unwrap_or(0.0))
    ),
    opt!(
        "tire.front.dmu_y_dfz_1pn",
        "1/N",
        DMU_DFZ,
        front,
        front_mut,
        dmu_y_dfz_1pn,
        |c| Some(c.tire.dmu_y_dfz_1pn.unwrap_or(0.0))
    ),
    tir_file!("tire.front.tir_file", front, front_mut),
    opt!(
        "tire.front.grip_scale",
        "",
        GRIP_SCALE,
        front,
        front_mut,
        grip_scale,
        |c| Some(c.tire.grip_scale.unwrap_or(1.0))
    ),
    opt!(
        "tire.front.friction_exponent",
        "",
        EXPONENT,
        front,
        front_mut,
        friction_exponent,
        |c| Some(c.tire.friction_exponent.unwrap_or(2.0))
    ),
    // [tire.rear]: each key defaults to [tire]'s.
    choice!(
        "tire.rear.model",
        TireModelKind,
        rear,
        rear_mut,
        model,
        |c| Some(c.tire.model.unwrap_or_default())
    ),
    opt!("tire.rear.mu", "", MU, rear, rear_mut, mu, |c| c.tire.mu),
    opt!("tire.rear.mu_x", "", MU, rear, rear_mut, mu_x, |c| c
        .tire
        .mu_x),
    opt!("tire.rear.mu_y", "", MU, rear, rear_mut, mu_y, |c| c
        .tire
        .mu_y),
    opt!("tire.rear.fz0_n", "N", LOAD_N, rear, rear_mut, fz0_n, |c| c
        .tire
        .fz0_n),
    opt!(
        "tire.rear.dmu_x_dfz_1pn",
        "1/N",
        DMU_DFZ,
        rear,
        rear_mut,
        dmu_x_dfz_1pn,
        |c| Some(c.tire.dmu_x_dfz_1pn.unwrap_or(0.0))
    ),
    opt!(
        "tire.rear.dmu_y_dfz_1pn",
        "1/N",
        DMU_DFZ,
        rear,
        rear_mut,
        dmu_y_dfz_1pn,
        |c| Some(c.tire.dmu_y_dfz_1pn.unwrap_or(0.0))
    ),
    tir_file!("tire.rear.tir_file", rear, rear_mut),
    opt!(
        "tire.rear.grip_scale",
        "",
        GRIP_SCALE,
        rear,
        rear_mut,
        grip_scale,
        |c| Some(c.tire.grip_scale.unwrap_or(1.0))
    ),
    opt!(
        "tire.rear.friction_exponent",
        "",
        EXPONENT,
        rear,
        rear_mut,
        friction_exponent,
        |c| Some(c.tire.friction_exponent.unwrap_or(2.0))
    ),
    // [powertrain]
    Param {
        key: "powertrain.gear_ratio",
        kind: Kind::Number {
            unit: "",
            range: Range::Above(0.0),
            get: |c| c.powertrain.gear_ratio,
            // One fixed ratio replaces a gearbox.
            set: |c, v| (c.powertrain.gear_ratio, c.powertrain.gear_ratios) = (Some(v), None),
        },
    },
    Param {
        key: "powertrain.gear_ratios",
        kind: Kind::List {
            unit: "",
            range: Range::AboveAtMost(0.0, 1.0e3),
            check: gears,
            get: |c| c.powertrain.gear_ratios.as_deref(),
            // A gearbox replaces one fixed ratio.
            set: |c, v| (c.powertrain.gear_ratio, c.powertrain.gear_ratios) = (None, Some(v)),
        },
    },
    opt!(
        "powertrain.final_drive",
        "",
        Range::AboveAtMost(0.0, 1.0e3),
        powertrain,
        powertrain_mut,
        final_drive,
        |_| Some(1.0)
    ),
    opt!(
        "powertrain.shift_time_s",
        "s",
        Range::Between(0.0, 10.0),
        powertrain,
        powertrain_mut,
        shift_time_s,
        |_| Some(0.0)
    ),
    opt!(
        "powertrain.rotating_inertia_kgm2",
        "kg·m²",
        Range::Between(0.0, 1.0e4),
        powertrain,
        powertrain_mut,
        rotating_inertia_kgm2,
        |_| Some(0.0)
    ),
    choice!(
        "powertrain.driven",
        Driven,
        powertrain,
        powertrain_mut,
        driven,
        |_| Some(Driven::All)
    ),
    choice!(
        "powertrain.kind",
        PowertrainKind,
        powertrain,
        powertrain_mut,
        kind,
        |_| Some(PowertrainKind::Electric)
    ),
    opt!(
        "powertrain.thermal_efficiency",
        "",
        Range::Share,
        powertrain,
        powertrain_mut,
        thermal_efficiency,
        |_| None
    ),
    choice!(
        "powertrain.fuel",
        Fuel,
        powertrain,
        powertrain_mut,
        fuel,
        |c| { (c.powertrain.kind == Some(PowertrainKind::Combustion)).then_some(Fuel::Gasoline) }
    ),
    opt!(
        "powertrain.rolling_resistance",
        "",
        Range::Between(0.0, 1.0),
        powertrain,
        powertrain_mut,
        rolling_resistance,
        |_| Some(0.0)
    ),
    opt!(
        "powertrain.motor_efficiency",
        "",
        Range::Share,
        powertrain,
        powertrain_mut,
        motor_efficiency,
        |_| Some(1.0)
    ),
    opt!(
        "powertrain.inverter_efficiency",
        "",
        Range::Share,
        powertrain,
        powertrain_mut,
        inverter_efficiency,
        |_| Some(1.0)
    ),
    opt!(
        "powertrain.regen_fraction",
        "",
        FRACTION,
        powertrain,
        powertrain_mut,
        regen_fraction,
        |_| Some(0.0)
    ),
    opt!(
        "powertrain.regen_power_kw",
        "kW",
        Range::Between(0.0, 1.0e5),
        powertrain,
        powertrain_mut,
        regen_power_kw,
        |c| Some(c.powertrain.max_power_kw)
    ),
    opt!(
        "powertrain.regen_torque_nm",
        "N·m",
        Range::Between(0.0, 1.0e6),
        powertrain,
        powertrain_mut,
        regen_torque_nm,
        |_| None
    ),
    number!(
        "powertrain.efficiency",
        "",
        Range::Share,
        powertrain.efficiency
    ),
    number!(
        "powertrain.max_power_kw",
        "kW",
        Range::Between(0.0, 1.0e5),
        powertrain.max_power_kw
    ),
    number!(
        "powertrain.max_rpm",
        "rpm",
        Range::AboveAtMost(0.0, 1.0e6),
        powertrain.max_rpm
    ),
    points!(
        "powertrain.torque_curve_nm",
        "[rpm, N·m]",
        torque_curve,
        powertrain.torque_curve_nm
    ),
    // [brakes]: a fixed front share replaces `bias = "ideal"` and back.
    Param {
        key: "brakes.bias_front",
        kind: Kind::Number {
            unit: "",
            range: FRACTION,
            get: |c| brakes(c).bias_front,
            set: |c, v| {
                let b = brakes_mut(c);
                (b.bias_front, b.bias) = (Some(v), None);
            },
        },
    },
    Param {
        key: "brakes.bias",
        kind: Kind::Choice {
            choices: BiasKind::NAMES,
            get: |c| {
                let b = brakes(c);
                b.bias
                    .or(b.bias_front.is_none().then_some(BiasKind::Ideal))
                    .map(Named::name)
            },
            set: |c, v| {
                let b = brakes_mut(c);
                (b.bias_front, b.bias) = (None, BiasKind::from_name(v));
            },
        },
    },
    // [accumulator]: read only where the car has one (an absent section has no values).
    pack_number!(
        "accumulator.cells_series",
        "",
        Range::AboveAtMost(0.0, 1.0e4),
        cells_series
    ),
    pack_number!(
        "accumulator.cells_parallel",
        "",
        Range::AboveAtMost(0.0, 1.0e4),
        cells_parallel
    ),
    pack_number!(
        "accumulator.cell_capacity_ah",
        "A·h",
        Range::AboveAtMost(0.0, 1.0e4),
        cell_capacity_ah
    ),
    pack_number!(
        "accumulator.cell_resistance_ohm",
        "Ω",
        Range::Between(0.0, 10.0),
        cell_resistance_ohm
    ),
    Param {
        key: "accumulator.ocv_v",
        kind: Kind::Points {
            unit: "[soc, V]",
            check: ocv_curve,
            get: |c| &pack_or_none(c).ocv_v,
            set: |c, v| pack_mut(c).ocv_v = v,
        },
    },
    pack_opt!(
        "accumulator.min_cell_voltage_v",
        "V",
        Range::AboveAtMost(0.0, 100.0),
        min_cell_voltage_v,
        |a| { a.ocv_v.iter().map(|p| p[1]).reduce(f64::min) }
    ),
    pack_opt!(
        "accumulator.max_cell_voltage_v",
        "V",
        Range::AboveAtMost(0.0, 100.0),
        max_cell_voltage_v,
        |a| { a.ocv_v.iter().map(|p| p[1]).reduce(f64::max) }
    ),
    pack_opt!(
        "accumulator.discharge_current_limit_a",
        "A",
        Range::AboveAtMost(0.0, 1.0e6),
        discharge_current_limit_a,
        |_| None
    ),
    pack_opt!(
        "accumulator.charge_current_limit_a",
        "A",
        Range::Between(0.0, 1.0e6),
        charge_current_limit_a,
        |_| None
    ),
    pack_opt!("accumulator.initial_soc", "", FRACTION, initial_soc, |_| {
        Some(1.0)
    }),
    pack_opt!(
        "accumulator.heat_capacity_j_per_k",
        "J/K",
        Range::AboveAtMost(0.0, 1.0e9),
        heat_capacity_j_per_k,
        |_| None
    ),
    pack_opt!(
        "accumulator.thermal_resistance_k_per_w",
        "K/W",
        Range::AboveAtMost(0.0, 1.0e6),
        thermal_resistance_k_per_w,
        |_| None
    ),
    pack_opt!(
        "accumulator.ambient_temperature_c",
        "°C",
        Range::Between(-50.0, 100.0),
        ambient_temperature_c,
        |a| { a.heat_capacity_j_per_k.map(|_| 25.0) }
    ),
    pack_opt!(
        "accumulator.initial_temperature_c",
        "°C",
        Range::Between(-50.0, 200.0),
        initial_temperature_c,
        |a| {
            a.heat_capacity_j_per_k
                .map(|_| a.ambient_temperature_c.unwrap_or(25.0))
        }
    ),
    pack_opt!(
        "accumulator.derate_temperature_c",
        "°C",
        Range::Between(-50.0, 200.0),
        derate_temperature_c,
        |a| { a.heat_capacity_j_per_k.map(|_| 50.0) }
    ),
    pack_opt!(
        "accumulator.max_temperature_c",
        "°C",
        Range::Between(-50.0, 200.0),
        max_temperature_c,
        |a| { a.heat_capacity_j_per_k.map(|_| 60.0) }
    ),
    Param {
        key: "accumulator.power_limit_at",
        kind: Kind::Choice {
            choices: PowerLimitAt::NAMES,
            get: |c| pack(c).map(|a| a.power_limit_at.unwrap_or_default().name()),
            set: |c, v| pack_mut(c).power_limit_at = PowerLimitAt::from_name(v),
        },
    },
];

/// Setting one key of a pair replaces the other (a gearbox or one ratio, a fixed bias or
/// the ideal one): the pairs, for what a setting changes.
pub const REPLACES: &[(&str, &str)] = &[
    ("powertrain.gear_ratio", "powertrain.gear_ratios"),
    ("brakes.bias_front", "brakes.bias"),
];

/// The parameter of a dotted key.
pub fn find(key: &str) -> Option<&'static Param> {
    PARAMS.iter().find(|p| p.key == key)
}

/// Every key, comma-separated (for "expected one of" messages).
pub fn keys() -> String {
    PARAMS.iter().map(|p| p.key).collect::<Vec<_>>().join(", ")
}

/// `"a", "b"` for "expected one of" messages.
fn quoted(choices: &[&str]) -> String {
    choices
        .iter()
        .map(|c| format!("\"{c}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Param {
    /// The number this parameter holds on `car` (the file's value or its default); `None`
    /// for a parameter that is not a number or a number the car has no value for.
    pub fn number_of(&self, car: &CarSpec) -> Option<f64> {
        match self.kind {
            Kind::Number { get, .. } => get(car),
            _ => None,
        }
    }

    /// The number this parameter holds on `car`, or why there is none, in one line (what
    /// `sensitivity` differences around).
    pub fn number_on(&self, car: &CarSpec) -> Result<f64, String> {
        match self.kind {
            Kind::Number { get, .. } => get(car).ok_or_else(|| {
                format!(
                    "`{}` has no value on this car: its car file does not set it and it has no default",
                    self.key
                )
            }),
            _ => Err(format!("`{}` is not a number", self.key)),
        }
    }

    /// The unit (`kg`; `[rpm, N·m]` for a point of a curve; empty for a ratio or text).
    pub fn unit(&self) -> &'static str {
        match self.kind {
            Kind::Number { unit, .. } | Kind::Points { unit, .. } | Kind::List { unit, .. } => unit,
            Kind::Text { .. } | Kind::Choice { .. } => "",
        }
    }

    /// The parameter's value on `car` (with its default); `None` where it has none.
    pub fn get(&self, car: &CarSpec) -> Option<Value> {
        match self.kind {
            Kind::Number { get, .. } => get(car).map(Value::Number),
            Kind::Text { get, .. } => get(car).map(|s| Value::Text(s.to_string())),
            Kind::Points { get, .. } => Some(Value::Points(get(car).to_vec())),
            Kind::Choice { get, .. } => get(car).map(Value::Choice),
            Kind::List { get, .. } => get(car).map(|l| Value::List(l.to_vec())),
        }
    }

    /// What the parameter holds, in words (for a value of the wrong type).
    pub fn expects(&self) -> String {
        match self.kind {
            Kind::Number { unit, range, .. } => format!("a number {}", range.expected(unit)),
            Kind::Text { .. } => "a line of text".into(),
            Kind::Points { unit, .. } => format!("a list of {unit} points"),
            Kind::Choice { choices, .. } => format!("one of {}", quoted(choices)),
            Kind::List { unit, range, .. } => {
                format!("a list of numbers {}", range.expected(unit))
            }
        }
    }

    /// Refuse an impossible value on `car`: the key and what was expected. A key the car
    /// does not set passes (which keys a car needs is [`super::rules`]).
    pub fn check(&self, car: &CarSpec) -> Result<(), InvalidKey> {
        let bad = |message: String| {
            Err(InvalidKey {
                key: self.key.into(),
                message,
            })
        };
        let number = |v: f64, unit: &str, range: Range| {
            if !v.is_finite() {
                Err(format!("must be a finite number (got {v})"))
            } else if !range.contains(v) {
                Err(format!("must be {} (got {v})", range.expected(unit)))
            } else {
                Ok(())
            }
        };
        match self.kind {
            Kind::Number {
                unit, range, get, ..
            } => match get(car) {
                Some(v) => number(v, unit, range).or_else(bad),
                None => Ok(()),
            },
            Kind::Text { get, .. } if get(car).is_some_and(|s| s.trim().is_empty()) => {
                bad("must not be empty".into())
            }
            Kind::Text { .. } | Kind::Choice { .. } => Ok(()),
            Kind::Points { check, get, .. } => check(get(car)).or_else(bad),
            Kind::List {
                unit,
                range,
                check,
                get,
                ..
            } => match get(car) {
                Some(list) => list
                    .iter()
                    .enumerate()
                    .try_for_each(|(i, &v)| {
                        number(v, unit, range).map_err(|m| format!("entry {}: {m}", i + 1))
                    })
                    .and_then(|()| check(list))
                    .or_else(bad),
                None => Ok(()),
            },
        }
    }

    /// Write `value` on `car` without checking its range ([`Param::check`] does that);
    /// a value of the wrong type, or a name that is not a choice, is refused with what the
    /// parameter holds.
    pub fn set(&self, car: &mut CarSpec, value: Value) -> Result<(), String> {
        match (self.kind, value) {
            (Kind::Number { set, .. }, Value::Number(v)) => set(car, v),
            (Kind::Text { set, .. }, Value::Text(v)) => set(car, v),
            (Kind::Points { set, .. }, Value::Points(v)) => set(car, v),
            (Kind::List { set, .. }, Value::List(v)) => set(car, v),
            (Kind::Choice { choices, set, .. }, v @ (Value::Choice(_) | Value::Text(_))) => {
                let name = match &v {
                    Value::Choice(s) => *s,
                    Value::Text(s) => s.as_str(),
                    _ => "",
                };
                match choices.iter().find(|c| **c == name) {
                    Some(c) => set(car, c),
                    None => return Err(format!("`{}` is {}, not `{v}`", self.key, self.expects())),
                }
            }
            (_, v) => return Err(format!("`{}` is {}, not `{v}`", self.key, self.expects())),
        }
        Ok(())
    }

    /// The value of this choice parameter named `name` (for text read from a flag).
    pub fn choice(&self, name: &str) -> Option<Value> {
        match self.kind {
            Kind::Choice { choices, .. } => choices
                .iter()
                .find(|c| **c == name)
                .map(|c| Value::Choice(c)),
            _ => None,
        }
    }
}

/// A car setting that cannot be made: what was given and why, in one line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct SettingError {
    /// What is wrong and what was expected, naming the setting.
    pub message: String,
}

impl SettingError {
    /// The error as a command-line flag's (`--set`, `--vary`), for settings the user typed.
    pub fn on_flag(self, flag: &'static str) -> crate::Error {
        crate::Error::Usage {
            flag,
            message: self.message,
        }
    }
}

/// One car setting: a parameter and its new value (`--set mass_kg=250`, a sweep's case).
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The parameter.
    pub param: &'static Param,
    /// Its value, of the parameter's type.
    pub value: Value,
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.param.key, self.value)
    }
}

impl Override {
    /// A number setting of the parameter `key` (for settings made in code).
    pub fn number(key: &str, value: f64) -> Result<Override, SettingError> {
        let param = find(key).ok_or_else(|| SettingError {
            message: format!(
                "`{key}` is not a car parameter (expected one of {})",
                keys()
            ),
        })?;
        Ok(Override {
            param,
            value: Value::Number(value),
        })
    }

    /// Make the setting on `car` and check the value; an error names the setting.
    pub fn apply(&self, car: &mut CarSpec) -> Result<(), SettingError> {
        let named = |message: String| SettingError {
            message: format!("{self}: {message}"),
        };
        self.param.set(car, self.value.clone()).map_err(named)?;
        self.param
            .check(car)
            .map_err(|bad| named(format!("key `{}`: {}", bad.key, bad.message)))
    }
}

impl CarSpec {
    /// The car with `overrides` made in order, each checked as it is made, then the rules
    /// between keys checked on the result (`tire.model=linear` needs `mu_x`, ...).
    pub fn with(&self, overrides: &[Override]) -> Result<CarSpec, SettingError> {
        let mut car = self.clone();
        for o in overrides {
            o.apply(&mut car)?;
        }
        if !overrides.is_empty() {
            super::rules::check(&car).map_err(|bad| SettingError {
                message: format!(
                    "{}: key `{}`: {}",
                    overrides
                        .iter()
                        .map(|o| o.to_string())
                        .collect::<Vec<_>>()
                        .join(", "),
                    bad.key,
                    bad.message
                ),
            })?;
        }
        Ok(car)
    }
}

/// The keys that hold a friction coefficient, per table: what scales the car's grip.
const GRIP_KEYS: &[&str] = &[
    "tire.mu",
    "tire.mu_x",
    "tire.mu_y",
    "tire.grip_scale",
    "tire.front.mu",
    "tire.front.mu_x",
    "tire.front.mu_y",
    "tire.front.grip_scale",
    "tire.rear.mu",
    "tire.rear.mu_x",
    "tire.rear.mu_y",
    "tire.rear.grip_scale",
];

impl CarSpec {
    /// The settings that multiply every friction coefficient the car file gives by
    /// `factor` (μ, μ_x, μ_y, `grip_scale` in each tyre table), and `tire.grip_scale` from
    /// its default 1 where a magic formula axle has none: `compare --fit`'s grip factor on
    /// any tyre model. A load sensitivity dμ/dF_z is left as it is.
    pub fn grip_scaled(&self, factor: f64) -> Vec<Override> {
        let t = &self.tire;
        let axle = |a: &Option<AxleTireSpec>| {
            let a = a.as_ref();
            [
                a.and_then(|a| a.mu),
                a.and_then(|a| a.mu_x),
                a.and_then(|a| a.mu_y),
                a.and_then(|a| a.grip_scale),
            ]
        };
        let [fm, fx, fy, fg] = axle(&t.front);
        let [rm, rx, ry, rg] = axle(&t.rear);
        let given = [
            t.mu,
            t.mu_x,
            t.mu_y,
            t.grip_scale,
            fm,
            fx,
            fy,
            fg,
            rm,
            rx,
            ry,
            rg,
        ];
        let mf = |a: &Option<AxleTireSpec>| {
            a.as_ref().and_then(|a| a.model).or(t.model) == Some(TireModelKind::MagicFormula)
        };
        let no_scale = t.grip_scale.is_none() && fg.is_none() && rg.is_none();
        let mut out: Vec<Override> = GRIP_KEYS
            .iter()
            .zip(given)
            .filter_map(|(key, v)| {
                Some(Override {
                    param: find(key)?,
                    value: Value::Number(v? * factor),
                })
            })
            .collect();
        if no_scale && (mf(&t.front) || mf(&t.rear)) {
            out.extend(find("tire.grip_scale").map(|param| Override {
                param,
                value: Value::Number(factor),
            }));
        }
        out
    }
}

/// A torque curve: at least one point, finite, rpm ≥ 0 and strictly increasing, torque ≥ 0.
fn torque_curve(curve: &[[f64; 2]]) -> Result<(), String> {
    if curve.is_empty() {
        return Err("must hold at least one [rpm, N·m] point".into());
    }
    for (i, &[rpm, nm]) in curve.iter().enumerate() {
        let n = i + 1;
        if !rpm.is_finite() || !nm.is_finite() {
            return Err(format!(
                "point {n} must be finite numbers (got [{rpm}, {nm}])"
            ));
        }
        if rpm < 0.0 {
            return Err(format!("point {n}: rpm must be ≥ 0 (got {rpm})"));
        }
        if nm < 0.0 {
            return Err(format!("point {n}: torque must be ≥ 0 N·m (got {nm})"));
        }
        if i > 0 && rpm <= curve[i - 1][0] {
            return Err(format!(
                "rpm must increase from point to point (point {n} has {rpm} after {})",
                curve[i - 1][0]
            ));
        }
    }
    Ok(())
}

/// An open-circuit voltage table: `[soc, V]` points, soc in [0, 1] strictly increasing,
/// voltages positive and never falling as the charge rises. (An empty table is the absent
/// section's; a present section needs two points, [`super::rules`] says so.)
fn ocv_curve(curve: &[[f64; 2]]) -> Result<(), String> {
    for (i, &[soc, v]) in curve.iter().enumerate() {
        let n = i + 1;
        if !soc.is_finite() || !v.is_finite() {
            return Err(format!(
                "point {n} must be finite numbers (got [{soc}, {v}])"
            ));
        }
        if !(0.0..=1.0).contains(&soc) {
            return Err(format!(
                "point {n}: the state of charge must be from 0 to 1 (got {soc})"
            ));
        }
        if v <= 0.0 {
            return Err(format!("point {n}: the voltage must be > 0 V (got {v})"));
        }
        if i > 0 && soc <= curve[i - 1][0] {
            return Err(format!(
                "the state of charge must increase from point to point (point {n} has {soc} after {})",
                curve[i - 1][0]
            ));
        }
        if i > 0 && v < curve[i - 1][1] {
            return Err(format!(
                "the voltage must not fall as the charge rises (point {n} has {v} V after {} V)",
                curve[i - 1][1]
            ));
        }
    }
    Ok(())
}

/// Gear ratios: at least one, first gear first, each taller than the one before (its
/// ratio strictly smaller), so that "the next gear" is an upshift.
fn gears(ratios: &[f64]) -> Result<(), String> {
    if ratios.is_empty() {
        return Err("must hold at least one gear ratio".into());
    }
    for (i, pair) in ratios.windows(2).enumerate() {
        if pair[1] >= pair[0] {
            return Err(format!(
                "gears go from first (largest ratio) to top (smallest), each ratio strictly below the one before (gear {} has {} after {})",
                i + 2,
                pair[1],
                pair[0]
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The test car that sets every key of a car file once.
    fn every_key() -> CarSpec {
        toml::from_str(include_str!("../../tests/data/car_every_key.toml")).unwrap()
    }

    /// Every key of the car file is in the table, once, and each accessor reads and writes
    /// exactly the file's value of its key (checked through the file's own serialisation,
    /// not the accessors): a setting changes its key and, for the pairs of
    /// [`REPLACES`], removes the other one, nothing else.
    #[test]
    fn the_table_is_the_car_file_key_for_key() {
        fn leaves(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
            for (k, v) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                match v {
                    toml::Value::Table(inner) => leaves(&key, inner, out),
                    _ => out.push(key),
                }
            }
        }
        let car = every_key();
        let file = toml::Table::try_from(&car).unwrap();
        let mut file_keys = Vec::new();
        leaves("", &file, &mut file_keys);
        let mut table_keys: Vec<String> = PARAMS.iter().map(|p| p.key.to_string()).collect();
        file_keys.sort();
        table_keys.sort();
        assert_eq!(file_keys, table_keys);
        // The file's text holds every key too (no key only serialisation knows).
        let text: toml::Table =
            toml::from_str(include_str!("../../tests/data/car_every_key.toml")).unwrap();
        let mut text_keys = Vec::new();
        leaves("", &text, &mut text_keys);
        text_keys.sort();
        assert_eq!(text_keys, table_keys);
        let lookup = |t: &toml::Table, key: &str| {
            let mut v = Some(toml::Value::Table(t.clone()));
            for part in key.split('.') {
                v = v.and_then(|v| v.as_table().and_then(|t| t.get(part)).cloned());
            }
            v
        };
        let partner = |key: &str| {
            REPLACES.iter().find_map(|&(a, b)| match key {
                k if k == a => Some(b),
                k if k == b => Some(a),
                _ => None,
            })
        };
        for p in PARAMS {
            let mut changed = car.clone();
            let value = match p.kind {
                Kind::Number { get, .. } => Value::Number(get(&car).unwrap() + 0.125),
                Kind::Text { .. } => Value::Text("other".into()),
                Kind::Points { .. } => Value::Points(vec![[0.0, 1.0], [2.0, 3.0]]),
                Kind::List { .. } => Value::List(vec![5.0, 4.0]),
                Kind::Choice { choices, get, .. } => {
                    let now = get(&car);
                    Value::Choice(choices.iter().find(|c| Some(**c) != now).unwrap_or(&""))
                }
            };
            if value == Value::Choice("") {
                // `bias` has one choice: set it again (it still removes `bias_front`).
                p.set(&mut changed, Value::Choice("ideal")).unwrap();
            } else {
                p.set(&mut changed, value.clone()).unwrap();
                assert_eq!(p.get(&changed), Some(value), "{}", p.key);
            }
            let after = toml::Table::try_from(&changed).unwrap();
            for k in &file_keys {
                let same = lookup(&file, k) == lookup(&after, k);
                let expected_same = k != p.key && partner(p.key) != Some(k.as_str());
                let unchanged_choice = k == p.key && p.key == "brakes.bias";
                assert_eq!(
                    same,
                    expected_same || unchanged_choice,
                    "{} changed {k}",
                    p.key
                );
                if partner(p.key) == Some(k.as_str()) {
                    assert_eq!(lookup(&after, k), None, "{} removes {k}", p.key);
                }
            }
        }
    }

    #[test]
    fn choices_are_the_serde_names_of_the_enums() {
        fn same<T: Named + serde::Serialize + serde::de::DeserializeOwned + PartialEq>() {
            for name in T::NAMES {
                let v = T::from_name(name).unwrap();
                assert_eq!(v.name(), *name);
                let toml_v = toml::Value::try_from(v).unwrap();
                assert_eq!(toml_v.as_str(), Some(*name));
            }
            assert!(T::from_name("nope").is_none());
        }
        same::<TireModelKind>();
        same::<Driven>();
        same::<PowertrainKind>();
        same::<Fuel>();
        same::<BiasKind>();
    }

    #[test]
    fn absent_keys_read_as_their_defaults_or_as_no_value() {
        let car = super::super::my20();
        let number = |key: &str| find(key).unwrap().number_of(&car);
        assert_eq!(number("chassis.cg_height_m"), Some(0.0));
        assert_eq!(number("chassis.front_weight_fraction"), Some(0.5));
        assert_eq!(number("aero.front_downforce_fraction"), Some(0.5));
        assert_eq!(number("chassis.roll_stiffness_front_fraction"), Some(0.5));
        assert_eq!(
            number("tire.front.mu"),
            Some(1.3),
            "an axle inherits [tire]"
        );
        assert_eq!(number("tire.friction_exponent"), Some(2.0));
        assert_eq!(number("powertrain.final_drive"), Some(1.0));
        assert_eq!(number("brakes.bias_front"), None);
        assert_eq!(number("tire.mu_x"), None);
        assert_eq!(number("powertrain.thermal_efficiency"), None);
        let e = find("brakes.bias_front")
            .unwrap()
            .number_on(&car)
            .unwrap_err();
        assert!(
            e.contains("`brakes.bias_front` has no value on this car"),
            "{e}"
        );
        let choice = |key: &str| find(key).unwrap().get(&car);
        assert_eq!(choice("tire.model"), Some(Value::Choice("constant")));
        assert_eq!(choice("powertrain.driven"), Some(Value::Choice("all")));
        assert_eq!(choice("brakes.bias"), Some(Value::Choice("ideal")));
        assert_eq!(
            choice("powertrain.fuel"),
            None,
            "an electric car burns none"
        );
        assert_eq!(choice("powertrain.gear_ratios"), None);
        // The defaults are the axle model's: the resolved spec agrees with the table.
        let axle = car.axle_spec();
        assert_eq!(Some(axle.wheelbase_m), number("chassis.wheelbase_m"));
        assert_eq!(Some(axle.track_front_m), number("chassis.track_front_m"));
        assert_eq!(Some(axle.track_rear_m), number("chassis.track_rear_m"));
        assert!(axle.is_single_mass());
    }

    #[test]
    fn setting_a_key_of_an_absent_section_creates_it() {
        let car = super::super::my20();
        assert!(car.chassis.is_none() && car.brakes.is_none() && car.tire.rear.is_none());
        let set = |key: &str, value: Value| Override {
            param: find(key).unwrap(),
            value,
        };
        let c = car
            .with(&[
                set("chassis.cg_height_m", Value::Number(0.3)),
                set("brakes.bias_front", Value::Number(0.6)),
                set("tire.rear.mu", Value::Number(1.5)),
                set("powertrain.driven", Value::Choice("rear")),
            ])
            .unwrap();
        assert_eq!(c.chassis.unwrap().cg_height_m, Some(0.3));
        assert_eq!(c.brakes.unwrap().bias_front, Some(0.6));
        assert_eq!(c.tire.rear.unwrap().mu, Some(1.5));
        assert_eq!(c.powertrain.driven, Some(Driven::Rear));
        assert_eq!(c.tire.front, None);
    }

    #[test]
    fn ranges_say_what_they_expect() {
        assert_eq!(
            Range::Between(1.0, 1.0e5).expected("kg"),
            "between 1 and 100000 kg"
        );
        assert_eq!(
            Range::AboveAtMost(0.0, 10.0).expected(""),
            "> 0 and at most 10"
        );
        assert!(!Range::Above(0.0).contains(0.0) && Range::Above(0.0).contains(1e-300));
        assert!(Range::Share.contains(1.0) && !Range::Share.contains(0.0));
        assert!(!Range::Between(-1.0, 1.0).contains(f64::NAN));
    }

    #[test]
    fn a_setting_names_itself_and_refuses_a_value_out_of_range_or_of_the_wrong_type() {
        let car = super::super::my20();
        let heavy = Override::number("mass_kg", 250.0).unwrap();
        assert_eq!(heavy.to_string(), "mass_kg=250");
        assert_eq!(car.with(&[heavy]).unwrap().mass_kg, 250.0);
        let e = car
            .with(&[Override::number("mass_kg", -1.0).unwrap()])
            .unwrap_err();
        assert!(
            e.message
                .starts_with("mass_kg=-1: key `mass_kg`: must be between 1"),
            "{e}"
        );
        let wrong = Override {
            param: find("name").unwrap(),
            value: Value::Number(3.0),
        };
        assert!(car
            .with(&[wrong])
            .unwrap_err()
            .message
            .contains("a line of text"));
        assert!(Override::number("wing_kg", 1.0).is_err());
        let e = car
            .with(&[Override::number("chassis.front_weight_fraction", 1.2).unwrap()])
            .unwrap_err();
        assert!(
            e.message
                .contains("key `chassis.front_weight_fraction`: must be between 0 and 1"),
            "{e}"
        );
        let not_a_model = Override {
            param: find("tire.model").unwrap(),
            value: Value::Text("pacejka".into()),
        };
        let e = car.with(&[not_a_model]).unwrap_err();
        assert!(
            e.message
                .contains(r#"one of "constant", "linear", "magic_formula", not `pacejka`"#),
            "{e}"
        );
        let rising = Override {
            param: find("powertrain.gear_ratios").unwrap(),
            value: Value::List(vec![2.0, 2.5]),
        };
        let e = car.with(&[rising]).unwrap_err();
        assert!(
            e.message.contains("key `powertrain.gear_ratios`") && e.message.contains("gear 2"),
            "{e}"
        );
        let negative = Override {
            param: find("powertrain.gear_ratios").unwrap(),
            value: Value::List(vec![2.0, -1.0]),
        };
        let e = car.with(&[negative]).unwrap_err();
        assert!(e.message.contains("entry 2: must be > 0"), "{e}");
    }

    #[test]
    fn grip_scaling_multiplies_every_friction_coefficient_the_car_gives() {
        let keys = |c: &CarSpec| {
            c.grip_scaled(0.5)
                .iter()
                .map(|o| o.to_string())
                .collect::<Vec<_>>()
        };
        assert_eq!(keys(&super::super::my20()), ["tire.mu=0.65"]);
        let mut linear = super::super::my20();
        linear.tire.model = Some(TireModelKind::Linear);
        (linear.tire.mu, linear.tire.mu_x, linear.tire.mu_y) = (None, Some(1.6), Some(1.4));
        linear.tire.rear = Some(AxleTireSpec {
            mu_y: Some(1.2),
            ..Default::default()
        });
        assert_eq!(
            keys(&linear),
            ["tire.mu_x=0.8", "tire.mu_y=0.7", "tire.rear.mu_y=0.6"]
        );
        let mut mf = super::super::my20();
        mf.tire.front = Some(AxleTireSpec {
            model: Some(TireModelKind::MagicFormula),
            ..Default::default()
        });
        assert_eq!(keys(&mf), ["tire.mu=0.65", "tire.grip_scale=0.5"]);
    }

    #[test]
    fn a_gearbox_replaces_one_ratio_and_back() {
        let car = super::super::my20();
        let gearbox = Override {
            param: find("powertrain.gear_ratios").unwrap(),
            value: Value::List(vec![3.0, 2.0]),
        };
        let c = car.with(&[gearbox]).unwrap();
        assert_eq!(c.powertrain.gear_ratio, None);
        assert_eq!(c.powertrain.overall_ratios(), vec![3.0, 2.0]);
        let one = c
            .with(&[Override::number("powertrain.gear_ratio", 4.0).unwrap()])
            .unwrap();
        assert_eq!(one.powertrain.gear_ratios, None);
        assert_eq!(one.powertrain.overall_ratios(), vec![4.0]);
    }
}
