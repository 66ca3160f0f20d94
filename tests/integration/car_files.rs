//! The shipped car files and the `.tir` reader (issue 16): every shipped car loads and
//! passes validation, the axle-model cars resolve to what their files say, a `.tir` file
//! is read relative to its car file, and the built-in cars include the new ones.

use crate::common::{repo, temp_dir};
use lapsim::car::{BrakeBias, Driven, MagicFormulaPeak, TireModel};
use lapsim::input::load_car;

#[test]
fn every_shipped_car_loads_and_is_valid() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(repo("cars")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let car = load_car(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(car.validate(), Ok(()), "{}", path.display());
            names.push(path.file_name().unwrap().to_string_lossy().into_owned());
        }
    }
    names.sort();
    assert_eq!(
        names,
        [
            "ev_endurance.toml",
            "ev_rwd.toml",
            "ice_4cyl.toml",
            "my20.toml",
            "terps_ev.toml"
        ]
    );
}

#[test]
fn the_single_mass_cars_stay_single_masses_and_the_axle_cars_are_not() {
    for name in ["my20", "terps_ev"] {
        let car = load_car(&repo(&format!("cars/{name}.toml"))).unwrap();
        assert!(car.axle_spec().is_single_mass(), "{name}");
    }
    let ev = load_car(&repo("cars/ev_rwd.toml")).unwrap().axle_spec();
    assert!(!ev.is_single_mass());
    assert_eq!(ev.driven, Driven::Rear);
    assert_eq!(ev.brake_bias, BrakeBias::Front(0.65));
    assert_eq!(ev.gearing.overall_ratios, vec![3.455]);
    assert!(matches!(ev.tire_rear.model, TireModel::Linear { fz0_n, .. } if fz0_n == 660.0));
    let ice = load_car(&repo("cars/ice_4cyl.toml")).unwrap();
    let axle = ice.axle_spec();
    assert_eq!(axle.gearing.overall_ratios.len(), 6);
    // Overall ratio = gear × final drive, from first gear down.
    assert!((axle.gearing.overall_ratios[0] - 2.75 * 6.333).abs() < 1e-12);
    assert!(axle.gearing.overall_ratios.windows(2).all(|w| w[1] < w[0]));
    assert_eq!(axle.gearing.shift_time_s, 0.08);
    // The restricted engine's curve peaks in power near 56 kW (75 hp), below max_power_kw.
    let peak_kw = ice
        .powertrain
        .torque_curve_nm
        .iter()
        .map(|[rpm, nm]| rpm * nm * std::f64::consts::TAU / 60.0 / 1000.0)
        .fold(0.0, f64::max);
    assert!((54.0..58.0).contains(&peak_kw), "{peak_kw}");
    assert!(peak_kw < ice.powertrain.max_power_kw);
}

#[test]
fn a_tir_file_is_read_relative_to_its_car_file() {
    let car = load_car(&repo("tests/data/car_mf.toml")).unwrap();
    // The coefficients as the shipped illustrative file writes them.
    let peak = MagicFormulaPeak {
        fnomin_n: 800.0,
        pdx1: 2.6,
        pdx2: -0.25,
        pdy1: 2.5,
        pdy2: -0.3,
        lmux: 1.0,
        lmuy: 1.0,
    };
    assert_eq!(car.tire.tir_peak, Some(peak));
    let axle = car.axle_spec();
    for tire in [axle.tire_front, axle.tire_rear] {
        assert_eq!(
            tire.model,
            TireModel::MagicFormula {
                peak,
                grip_scale: 0.6
            }
        );
    }
    // The loaded car names the file by its absolute path: written out elsewhere (as
    // `compare --fit-save` does), it still finds it.
    let elsewhere = temp_dir("car_mf_written_elsewhere").join("car.toml");
    std::fs::write(&elsewhere, toml::to_string(&car).unwrap()).unwrap();
    assert_eq!(load_car(&elsewhere).unwrap().tire.tir_peak, Some(peak));
    // The same file from another folder: the path is the car file's, not the current one.
    let dir = temp_dir("car_mf_elsewhere");
    let text = std::fs::read_to_string(repo("tests/data/car_mf.toml")).unwrap();
    let tir = repo("cars/fsae_10in_illustrative.tir");
    std::fs::write(dir.join("t.tir"), std::fs::read(&tir).unwrap()).unwrap();
    let moved = text.replace("../../cars/fsae_10in_illustrative.tir", "t.tir");
    std::fs::write(dir.join("car.toml"), moved).unwrap();
    assert_eq!(
        load_car(&dir.join("car.toml")).unwrap().tire.tir_peak,
        Some(peak)
    );
}

/// `lapsim --car NAME` finds the new cars built in, from an empty folder.
#[test]
fn the_new_cars_are_built_in() {
    let dir = temp_dir("builtin_axle_cars");
    for name in ["ev_rwd.toml", "ice_4cyl.toml"] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_lapsim"))
            .current_dir(&dir)
            .env("XDG_CACHE_HOME", dir.join("cache"))
            .args(["run", "--car", name, "--track", "nope.toml"])
            .output()
            .unwrap();
        // The car loads (from the cache); the run stops at the track that is not there.
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(&format!("note: using the built-in cars/{name}"))
                && err.contains("error: nope.toml: cannot read"),
            "{name}: {err}"
        );
        let cached = std::fs::read_dir(dir.join("cache/lapsim"))
            .unwrap()
            .map(|v| v.unwrap().path().join("cars").join(name))
            .any(|p| p.exists());
        assert!(cached, "{name}");
    }
}

/// Each tyre table reads its own file: `[tire.rear]`'s `tir_file` gives the rear axle its
/// coefficients, the front keeps `[tire]`'s; a setting that changes a file forgets the old
/// coefficients until the new file is read, never falling back to another table's.
#[test]
fn each_axle_reads_its_own_tir_file_and_a_setting_reads_the_new_one() {
    let dir = temp_dir("tir_per_axle");
    let tir = |pdy1: f64| {
        format!(
            "[VERTICAL]\nFNOMIN = 900\n[LONGITUDINAL_COEFFICIENTS]\nPDX1 = 2.4\nPDX2 = -0.2\n\
             [LATERAL_COEFFICIENTS]\nPDY1 = {pdy1}\nPDY2 = -0.3\n"
        )
    };
    std::fs::write(dir.join("front.tir"), tir(2.0)).unwrap();
    std::fs::write(dir.join("rear.tir"), tir(3.0)).unwrap();
    std::fs::write(dir.join("other.tir"), tir(2.5)).unwrap();
    let text = std::fs::read_to_string(repo("cars/my20.toml"))
        .unwrap()
        .replace(
            "mu = 1.3",
            "model = \"magic_formula\"\ntir_file = \"front.tir\"",
        )
        + "\n[tire.rear]\ntir_file = \"rear.tir\"\n";
    std::fs::write(dir.join("car.toml"), text).unwrap();
    let car = load_car(&dir.join("car.toml")).unwrap();
    let pdy1 = |c: &lapsim::car::CarSpec| {
        let a = c.axle_spec();
        [a.tire_front, a.tire_rear].map(|t| match t.model {
            TireModel::MagicFormula { peak, .. } => peak.pdy1,
            other => panic!("{other:?}"),
        })
    };
    assert_eq!(pdy1(&car), [2.0, 3.0]);
    let other = dir.join("other.tir");
    let setting =
        lapsim::input::overrides::parse(&format!("tire.rear.tir_file={}", other.display()))
            .unwrap();
    let unread = car.with(std::slice::from_ref(&setting)).unwrap();
    assert!(pdy1(&unread)[1].is_nan(), "not the front's coefficients");
    let read = lapsim::input::car_toml::with_settings(&car, &[setting]).unwrap();
    assert_eq!(pdy1(&read), [2.0, 2.5]);
}

/// Every shipped car completes every shipped track (TOML tracks; the course map is the
/// default run's and covered by the CLI tests), with a lap no shorter than the track at the
/// car's top speed allows.
#[test]
fn every_shipped_car_completes_every_shipped_track() {
    let cars = ["my20", "terps_ev", "ev_rwd", "ice_4cyl"];
    let tracks = [
        "acceleration",
        "autocross",
        "fsae_endurance",
        "oval",
        "skidpad",
        "slalom",
        "top_speed",
        "u_turn",
        "u_turn_variable",
    ];
    for car_name in cars {
        let car = load_car(&repo(&format!("cars/{car_name}.toml"))).unwrap();
        for track_name in tracks {
            let track = crate::common::shipped(track_name);
            let lap = lapsim::simulate(&car, &track, &lapsim::RunOptions::default())
                .unwrap_or_else(|e| panic!("{car_name} on {track_name}: {e}"));
            let s = &lap.summary;
            assert!(
                s.lap_time_s.is_finite() && s.lap_time_s >= s.distance_m / s.max_speed_mps,
                "{car_name} on {track_name}: {} s",
                s.lap_time_s
            );
            assert!((s.distance_m - track.length_m()).abs() < 1e-6 * track.length_m());
        }
    }
}
