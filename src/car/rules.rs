//! The rules between a car file's keys (issue 16), after each key's own range
//! ([`super::params`]): the keys a tyre model needs, one gear ratio or a gearbox, a fixed
//! or the ideal brake bias, what only an engine has. Each refusal names one key.
//!
//! Pure: on the typed [`CarSpec`], for the car loader and for settings alike.

use super::axle::PowertrainKind;
use super::{AxleTireSpec, CarSpec, InvalidKey, TireModelKind};

fn bad(key: impl Into<String>, message: impl Into<String>) -> Result<(), InvalidKey> {
    Err(InvalidKey {
        key: key.into(),
        message: message.into(),
    })
}

/// Every rule between keys, in file order; the first broken one names its key.
pub fn check(car: &CarSpec) -> Result<(), InvalidKey> {
    tires(car)?;
    gearing(car)?;
    engine(car)?;
    brakes(car)?;
    accumulator(car)
}

/// An accumulator needs an electric car, whole numbers of cells, an OCV table from two
/// points, and limits the table can meet (the lowest cell voltage below its highest
/// open-circuit voltage, the highest above its lowest).
fn accumulator(car: &CarSpec) -> Result<(), InvalidKey> {
    let Some(a) = &car.accumulator else {
        // The electric keys count only with a pack: refused rather than ignored.
        let p = &car.powertrain;
        for (key, set) in [
            ("motor_efficiency", p.motor_efficiency.is_some()),
            ("inverter_efficiency", p.inverter_efficiency.is_some()),
            ("regen_fraction", p.regen_fraction.is_some()),
            ("regen_power_kw", p.regen_power_kw.is_some()),
            ("regen_torque_nm", p.regen_torque_nm.is_some()),
        ] {
            if set {
                return Err(InvalidKey {
                    key: format!("powertrain.{key}"),
                    message: "counts only for a car with an [accumulator] (it would be ignored): add the section or remove the key".into(),
                });
            }
        }
        return Ok(());
    };
    let bad = |key: &str, message: String| InvalidKey {
        key: format!("accumulator.{key}"),
        message,
    };
    if car.powertrain.kind == Some(super::PowertrainKind::Combustion) {
        return Err(bad(
            "cells_series",
            "an accumulator needs an electric car (powertrain.kind is \"combustion\")".into(),
        ));
    }
    for (key, n) in [
        ("cells_series", a.cells_series),
        ("cells_parallel", a.cells_parallel),
    ] {
        if n.fract() != 0.0 || n < 1.0 {
            return Err(bad(
                key,
                format!("must be a whole number of cells, at least 1 (got {n})"),
            ));
        }
    }
    if a.ocv_v.len() < 2 {
        return Err(bad(
            "ocv_v",
            format!(
                "needs at least two [soc, V] points, e.g. [[0.0, 3.0], [1.0, 4.2]] (got {})",
                a.ocv_v.len()
            ),
        ));
    }
    let top_v = a.ocv_v.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
    let bottom_v = a.ocv_v.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
    if let Some(v) = a.min_cell_voltage_v {
        if v >= top_v {
            return Err(bad(
                "min_cell_voltage_v",
                format!(
                    "must be below the highest open-circuit voltage of ocv_v, {top_v} V (got {v})"
                ),
            ));
        }
    }
    let derate = a.derate_temperature_c.unwrap_or(50.0);
    let max = a.max_temperature_c.unwrap_or(60.0);
    if a.heat_capacity_j_per_k.is_some() && max <= derate {
        return Err(bad(
            "max_temperature_c",
            format!("must be above derate_temperature_c, {derate} °C (got {max})"),
        ));
    }
    if let Some(v) = a.max_cell_voltage_v {
        if v <= bottom_v {
            return Err(bad(
                "max_cell_voltage_v",
                format!("must be above the lowest open-circuit voltage of ocv_v, {bottom_v} V (got {v})"),
            ));
        }
    }
    Ok(())
}

/// Keys of one tyre table that only some model reads: (key, the model that reads it).
fn model_keys(t: &AxleTireSpec) -> [(&'static str, bool, TireModelKind); 7] {
    use TireModelKind::{Linear, MagicFormula};
    [
        ("mu_x", t.mu_x.is_some(), Linear),
        ("mu_y", t.mu_y.is_some(), Linear),
        ("fz0_n", t.fz0_n.is_some(), Linear),
        ("dmu_x_dfz_1pn", t.dmu_x_dfz_1pn.is_some(), Linear),
        ("dmu_y_dfz_1pn", t.dmu_y_dfz_1pn.is_some(), Linear),
        ("tir_file", t.tir_file.is_some(), MagicFormula),
        ("grip_scale", t.grip_scale.is_some(), MagicFormula),
    ]
}

/// `[tire]`'s own keys as an axle table (to share the per-axle code).
fn base_table(car: &CarSpec) -> AxleTireSpec {
    let t = &car.tire;
    AxleTireSpec {
        model: t.model,
        mu: t.mu,
        mu_x: t.mu_x,
        mu_y: t.mu_y,
        fz0_n: t.fz0_n,
        dmu_x_dfz_1pn: t.dmu_x_dfz_1pn,
        dmu_y_dfz_1pn: t.dmu_y_dfz_1pn,
        tir_file: t.tir_file.clone(),
        grip_scale: t.grip_scale,
        friction_exponent: t.friction_exponent,
        tir_peak: t.tir_peak,
    }
}

fn model_name(m: TireModelKind) -> &'static str {
    use super::params::Named;
    m.name()
}

/// Each axle's model has the keys it needs (from its own table or `[tire]`); a key of the
/// linear or magic formula model in a car that names no model at all is a forgotten
/// `model = ...` and refused.
fn tires(car: &CarSpec) -> Result<(), InvalidKey> {
    let base = base_table(car);
    let empty = AxleTireSpec::default();
    let axles = [
        ("front", car.tire.front.as_ref().unwrap_or(&empty)),
        ("rear", car.tire.rear.as_ref().unwrap_or(&empty)),
    ];
    let no_model = base.model.is_none() && axles.iter().all(|(_, a)| a.model.is_none());
    if no_model {
        let tables = [("tire".to_string(), &base)]
            .into_iter()
            .chain(axles.iter().map(|(n, a)| (format!("tire.{n}"), *a)));
        for (table, t) in tables {
            if let Some((key, _, model)) = model_keys(t).into_iter().find(|(_, set, _)| *set) {
                return bad(
                    format!("{table}.{key}"),
                    format!(
                        "is a key of the {} tyre model, but the car names no model (constant μ is the default): add model = \"{}\" to [tire]",
                        model_name(model).replace('_', " "),
                        model_name(model)
                    ),
                );
            }
        }
    }
    for (axle, over) in axles {
        let model = over.model.or(base.model).unwrap_or_default();
        let table = if over.model.is_some() {
            format!("tire.{axle}")
        } else {
            "tire".to_string()
        };
        let needs: &[(&str, bool)] = match model {
            TireModelKind::Constant => &[("mu", over.mu.or(base.mu).is_some())],
            TireModelKind::Linear => &[
                ("mu_x", over.mu_x.or(base.mu_x).is_some()),
                ("mu_y", over.mu_y.or(base.mu_y).is_some()),
                ("fz0_n", over.fz0_n.or(base.fz0_n).is_some()),
            ],
            TireModelKind::MagicFormula => &[(
                "tir_file",
                over.tir_file.is_some() || base.tir_file.is_some(),
            )],
        };
        if let Some((key, _)) = needs.iter().find(|(_, given)| !given) {
            let place = if table == "tire" {
                "[tire]".to_string()
            } else {
                format!("[{table}] or [tire]")
            };
            return bad(
                format!("{table}.{key}"),
                format!(
                    "missing: the {} tyre model ({axle} axle) needs `{key}` in {place}",
                    model_name(model).replace('_', " ")
                ),
            );
        }
    }
    Ok(())
}

/// One fixed `gear_ratio` or a gearbox `gear_ratios`, not both, not neither.
fn gearing(car: &CarSpec) -> Result<(), InvalidKey> {
    let p = &car.powertrain;
    match (p.gear_ratio, &p.gear_ratios) {
        (Some(_), Some(_)) => bad(
            "powertrain.gear_ratios",
            "give one fixed `gear_ratio` or a gearbox `gear_ratios`, not both",
        ),
        (None, None) => bad(
            "powertrain.gear_ratio",
            "missing: give `gear_ratio` (one fixed ratio, motor turns per wheel turn) or `gear_ratios` (a gearbox, with `final_drive`)",
        ),
        _ => Ok(()),
    }
}

/// A combustion car has a thermal efficiency; an electric car has neither it nor a fuel.
fn engine(car: &CarSpec) -> Result<(), InvalidKey> {
    let p = &car.powertrain;
    match p.kind.unwrap_or_default() {
        PowertrainKind::Combustion if p.thermal_efficiency.is_none() => bad(
            "powertrain.thermal_efficiency",
            "missing: a combustion car (kind = \"combustion\") needs its thermal efficiency, fuel energy to shaft energy (e.g. 0.27)",
        ),
        PowertrainKind::Electric if p.thermal_efficiency.is_some() => bad(
            "powertrain.thermal_efficiency",
            "only a combustion car has one: add kind = \"combustion\" to [powertrain] (the default is electric)",
        ),
        PowertrainKind::Electric if p.fuel.is_some() => bad(
            "powertrain.fuel",
            "only a combustion car has one: add kind = \"combustion\" to [powertrain] (the default is electric)",
        ),
        _ => Ok(()),
    }
}

/// A fixed front share or the ideal bias, not both.
fn brakes(car: &CarSpec) -> Result<(), InvalidKey> {
    match &car.brakes {
        Some(b) if b.bias_front.is_some() && b.bias.is_some() => bad(
            "brakes.bias",
            "give a fixed `bias_front` or `bias = \"ideal\"`, not both",
        ),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::super::{my20, AxleTireSpec, BiasKind, BrakesSpec, TireModelKind};
    use super::*;

    type Spoil = fn(&mut CarSpec);

    /// Each rule refuses by its key, saying what is needed; the car it starts from is
    /// valid, so each refusal is the rule's.
    #[test]
    fn each_rule_names_its_key() {
        let linear = |c: &mut CarSpec| {
            c.tire.model = Some(TireModelKind::Linear);
            (c.tire.mu_x, c.tire.mu_y, c.tire.fz0_n) = (Some(1.6), Some(1.5), Some(700.0));
        };
        let cases: Vec<(Spoil, &str, &str)> = vec![
            (|c| c.tire.mu = None, "tire.mu", "constant tyre model"),
            (
                |c| {
                    c.tire.model = Some(TireModelKind::Linear);
                    c.tire.mu_x = Some(1.6);
                },
                "tire.mu_y",
                "linear tyre model (front axle) needs `mu_y`",
            ),
            (
                |c| {
                    c.tire.rear = Some(AxleTireSpec {
                        model: Some(TireModelKind::MagicFormula),
                        ..Default::default()
                    })
                },
                "tire.rear.tir_file",
                "in [tire.rear] or [tire]",
            ),
            (
                |c| c.tire.mu_x = Some(1.5),
                "tire.mu_x",
                "add model = \"linear\"",
            ),
            (
                |c| {
                    c.tire.front = Some(AxleTireSpec {
                        grip_scale: Some(0.6),
                        ..Default::default()
                    })
                },
                "tire.front.grip_scale",
                "add model = \"magic_formula\"",
            ),
            (
                |c| c.powertrain.gear_ratios = Some(vec![3.0, 2.0]),
                "powertrain.gear_ratios",
                "not both",
            ),
            (
                |c| c.powertrain.gear_ratio = None,
                "powertrain.gear_ratio",
                "missing",
            ),
            (
                |c| c.powertrain.kind = Some(PowertrainKind::Combustion),
                "powertrain.thermal_efficiency",
                "needs its thermal efficiency",
            ),
            (
                |c| c.powertrain.thermal_efficiency = Some(0.3),
                "powertrain.thermal_efficiency",
                "only a combustion car",
            ),
            (
                |c| c.powertrain.fuel = Some(super::super::Fuel::E85),
                "powertrain.fuel",
                "only a combustion car",
            ),
            (
                |c| {
                    c.brakes = Some(BrakesSpec {
                        bias_front: Some(0.6),
                        bias: Some(BiasKind::Ideal),
                    })
                },
                "brakes.bias",
                "not both",
            ),
        ];
        for (spoil, key, says) in cases {
            let mut car = my20();
            spoil(&mut car);
            let bad = car.validate().expect_err(key);
            assert_eq!(bad.key, key, "{}", bad.message);
            assert!(bad.message.contains(says), "{key}: {}", bad.message);
        }
        // What the rules allow: a linear car without μ, an axle on its own model
        // inheriting [tire]'s keys, an engine with its efficiency.
        let mut car = my20();
        linear(&mut car);
        car.tire.mu = None;
        assert_eq!(car.validate(), Ok(()));
        car.tire.front = Some(AxleTireSpec {
            model: Some(TireModelKind::Constant),
            mu: Some(1.4),
            ..Default::default()
        });
        assert_eq!(car.validate(), Ok(()));
        car.powertrain.kind = Some(PowertrainKind::Combustion);
        car.powertrain.thermal_efficiency = Some(0.27);
        assert_eq!(car.validate(), Ok(()));
    }

    /// A setting that breaks a rule is refused by the settings and the key.
    #[test]
    fn settings_are_held_to_the_rules() {
        let o = crate::input::overrides::parse("tire.model=linear").unwrap();
        let e = my20().with(&[o]).unwrap_err().message;
        assert_eq!(
            e,
            "tire.model=linear: key `tire.mu_x`: missing: the linear tyre model (front axle) needs `mu_x` in [tire]"
        );
        let o = crate::input::overrides::parse("powertrain.kind=combustion").unwrap();
        let t = crate::input::overrides::parse("powertrain.thermal_efficiency=0.3").unwrap();
        assert!(my20().with(std::slice::from_ref(&o)).is_err());
        assert!(my20().with(&[o, t]).is_ok());
    }
}
