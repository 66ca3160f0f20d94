//! The axle model's outputs on every car (issue 16): velocity.csv's operating columns,
//! `lapsim ggv`, gg.png and ggv.png, an engine car's fuel and CO2, and the efficiency event
//! scored by CO2. Expected values are derived here from the car file's numbers (MODEL.md
//! §1, §8), not taken from the program.

use crate::common::{lapsim, my20, rel, repo, shipped, temp_dir};
use lapsim::car::CarSpec;
use lapsim::output::csv::VELOCITY_COLUMNS;
use lapsim::RunOptions;
use std::path::{Path, PathBuf};

/// Lower heating value of gasoline and ethanol, Btu per US gallon (US DOE AFDC), and the
/// conversion to MJ/L: what the fuel numbers must follow.
const GASOLINE_BTU_PER_GAL: f64 = 116_090.0;
const ETHANOL_BTU_PER_GAL: f64 = 76_330.0;
fn mj_per_l(btu_per_gal: f64) -> f64 {
    btu_per_gal * 1055.05585262 / 3.785411784 / 1e6
}

/// The single mass's longitudinal limits by hand (MODEL.md §1), straight ahead at `v`:
/// (full throttle, full braking) accelerations, m/s².
fn straight_limits(car: &CarSpec, v: f64) -> (f64, f64) {
    let half_rho = 0.5 * car.aero.air_density_kgpm3;
    let (k_d, k_l) = (half_rho * car.aero.cda_m2, half_rho * car.aero.cla_m2);
    let mu = car.tire.mu.expect("constant μ");
    let grip = mu * (car.mass_kg * car.gravity_mps2 + k_l * v * v);
    let p = &car.powertrain;
    let torque = p.torque_curve_nm[0][1];
    assert!(
        p.torque_curve_nm.iter().all(|t| t[1] == torque),
        "flat curve"
    );
    let g = p.gear_ratio.expect("one gear");
    let r = car.tire.radius_m;
    let motor = (torque * g * p.efficiency / r).min(p.max_power_kw * 1e3 * p.efficiency / v);
    let drag = k_d * v * v;
    (
        (motor.min(grip) - drag) / car.mass_kg,
        -(grip + drag) / car.mass_kg,
    )
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

const LIMITS: [&str; 6] = ["grip", "traction", "power", "rpm", "brake", "corner"];

#[test]
fn every_element_reports_gear_rpm_limit_and_axle_loads_that_sum_to_weight_and_downforce() {
    let car = my20();
    let track = shipped("autocross");
    let lap = lapsim::simulate(&car, &track, &RunOptions::default()).unwrap();
    let k_l = 0.5 * car.aero.air_density_kgpm3 * car.aero.cla_m2;
    // rpm = v G / r · 60 / 2π.
    let rpm_per_mps =
        car.powertrain.gear_ratio.unwrap() / car.tire.radius_m * 60.0 / std::f64::consts::TAU;
    let mut seen = std::collections::BTreeSet::new();
    for r in &lap.elements {
        assert_eq!(r.gear, 1, "one gear");
        assert!(LIMITS.contains(&r.limit.name()));
        seen.insert(r.limit.name());
        // A single mass: the normal load is m g + k_L v², split by the static weight
        // (no front_weight_fraction in the file: half each).
        let normal = car.mass_kg * car.gravity_mps2 + k_l * r.v_ave_mps * r.v_ave_mps;
        assert!(
            rel(r.fz_front_n + r.fz_rear_n, normal) < 1e-9,
            "element {}",
            r.element
        );
        assert!(rel(r.fz_front_n, 0.5 * normal) < 1e-9);
        assert!(rel(r.motor_rpm, r.v_ave_mps * rpm_per_mps) < 1e-9);
    }
    // The autocross has full throttle under the power limit, braking at the grip limit
    // and turns held at their limit, and never reaches the 5500 rpm cap (31.5 of 33.5 m/s).
    for limit in ["power", "grip", "corner"] {
        assert!(seen.contains(limit), "{limit} in {seen:?}");
    }
    assert!(!seen.contains("rpm"), "{seen:?}");
}

#[test]
fn velocity_csv_keeps_its_sixteen_columns_and_appends_the_operating_and_pack_ones() {
    let first: [&str; 16] = [
        "element",
        "segment",
        "mode",
        "x_m",
        "y_m",
        "distance_m",
        "radius_m",
        "v_in_mps",
        "v_ave_mps",
        "v_out_mps",
        "time_s",
        "a_long_mps2",
        "a_lat_mps2",
        "force_n",
        "power_kw",
        "energy_kj",
    ];
    // The operating columns (issue 16), then the accumulator's (issue 18), empty for a
    // car without one.
    let appended = [
        "gear",
        "motor_rpm",
        "limit",
        "fz_front_n",
        "fz_rear_n",
        "soc",
        "pack_voltage_v",
        "pack_current_a",
        "battery_power_kw",
        "regen_kw",
        "pack_temperature_c",
        // The road's (issue 17).
        "z_m",
        "grade_pct",
        "bank_deg",
        "grip_factor",
        "sector",
    ];
    let expected: Vec<&str> = first.iter().chain(&appended).copied().collect();
    assert_eq!(VELOCITY_COLUMNS.to_vec(), expected);

    let out = temp_dir("outputs_velocity_csv");
    let o = lapsim(&[
        "run",
        "--track",
        "tracks/top_speed.toml",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out.join("velocity.csv"));
    assert_eq!(header, expected);
    let car = my20();
    let k_l = 0.5 * car.aero.air_density_kgpm3 * car.aero.cla_m2;
    let cap_mps = car.powertrain.max_rpm / 60.0 * std::f64::consts::TAU * car.tire.radius_m
        / car.powertrain.gear_ratio.unwrap();
    let mut limits = std::collections::BTreeSet::new();
    for row in &rows {
        assert_eq!(row.len(), 32);
        assert!(
            row[21..27].iter().all(String::is_empty),
            "my20 has no accumulator"
        );
        assert!(num(&row[16]) >= 1.0, "gear {}", row[16]);
        assert!(LIMITS.contains(&row[18].as_str()), "{}", row[18]);
        limits.insert(row[18].clone());
        let v = num(&row[8]);
        let normal = car.mass_kg * car.gravity_mps2 + k_l * v * v;
        // Three decimals each.
        assert!((num(&row[19]) + num(&row[20]) - normal).abs() < 2e-3);
        // Held at the rpm limit: the speed is the cap.
        if row[18] == "rpm" {
            assert!(rel(v, cap_mps) < 1e-6, "{v} against {cap_mps}");
        }
    }
    // The 1000 m straight: full throttle (power-limited from 16 m/s), then held at the cap.
    assert!(
        limits.contains("power") && limits.contains("rpm"),
        "{limits:?}"
    );
}

#[test]
fn lapsim_ggv_writes_the_envelope_grid_and_its_plot() {
    let out = temp_dir("outputs_ggv");
    let o = lapsim(&["ggv", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out.join("ggv.csv"));
    assert_eq!(
        header,
        ["v_mps", "a_y_mps2", "a_x_max_mps2", "a_x_min_mps2"]
    );
    let car = my20();
    let cap_mps = car.powertrain.max_rpm / 60.0 * std::f64::consts::TAU * car.tire.radius_m
        / car.powertrain.gear_ratio.unwrap();
    let half_rho = 0.5 * car.aero.air_density_kgpm3;
    let (k_d, k_l) = (half_rho * car.aero.cda_m2, half_rho * car.aero.cla_m2);
    let rows: Vec<[f64; 4]> = rows
        .iter()
        .map(|r| [num(&r[0]), num(&r[1]), num(&r[2]), num(&r[3])])
        .collect();
    // Speeds from 2 m/s to the cap in even steps, each with a_y from 0 to its limit.
    let speeds: Vec<f64> = rows.iter().map(|r| r[0]).fold(Vec::new(), |mut s, v| {
        if s.last() != Some(&v) {
            s.push(v);
        }
        s
    });
    assert!(speeds.len() >= 10, "{} speeds", speeds.len());
    assert_eq!(speeds[0], 2.0);
    assert!((speeds.last().unwrap() - cap_mps).abs() < 1e-6);
    let step = speeds[1] - speeds[0];
    assert!(speeds.windows(2).all(|w| (w[1] - w[0] - step).abs() < 2e-6));
    for &v in &speeds {
        let at: Vec<&[f64; 4]> = rows.iter().filter(|r| r[0] == v).collect();
        assert!(at.len() >= 5);
        // a_y = 0: straight-line acceleration and braking by hand.
        assert_eq!(at[0][1], 0.0);
        let (a_max, a_min) = straight_limits(&car, v);
        assert!(
            (at[0][2] - a_max).abs() < 2e-6,
            "v {v}: {} against {a_max}",
            at[0][2]
        );
        assert!(
            (at[0][3] - a_min).abs() < 2e-6,
            "v {v}: {} against {a_min}",
            at[0][3]
        );
        // Even steps in a_y up to the lateral limit, where all grip but what balances drag
        // turns: a_y = √(F_t² − F_drag²)/m, and full throttle only holds the speed.
        let grip = car.tire.mu.unwrap() * (car.mass_kg * car.gravity_mps2 + k_l * v * v);
        let drag = k_d * v * v;
        let limit = (grip * grip - drag * drag).sqrt() / car.mass_kg;
        let last = at.last().unwrap();
        assert!(
            (last[1] - limit).abs() < 2e-6,
            "v {v}: {} against {limit}",
            last[1]
        );
        assert!(
            last[2].abs() < 2e-5,
            "v {v}: a_x_max {} at the limit",
            last[2]
        );
        let dy = at[1][1];
        for (j, r) in at.iter().enumerate() {
            assert!((r[1] - j as f64 * dy).abs() < 2e-5);
            assert!(r[3] <= 0.0 && r[3] <= r[2]);
        }
    }
    let png = decode(&std::fs::read(out.join("ggv.png")).unwrap());
    assert!(colourful(&png) > 3000, "the curves are drawn");
    // The manifest is written last and lists both files.
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    let names: Vec<&str> = manifest["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["ggv.csv", "ggv.png"]);
}

/// A plot decoded: a PNG of the plots' size.
fn decode(png: &[u8]) -> image::RgbImage {
    let img = image::load_from_memory_with_format(png, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    assert_eq!(img.dimensions(), lapsim::output::plot::SIZE_PX);
    let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 90)).count();
    assert!(dark > 2000, "axes and text drawn ({dark} dark pixels)");
    img
}

/// Pixels of a saturated colour (the curves and points, not the grey grid or text).
fn colourful(img: &image::RgbImage) -> usize {
    img.pixels()
        .filter(|p| {
            let (lo, hi) = (p.0.iter().min().unwrap(), p.0.iter().max().unwrap());
            hi - lo > 100
        })
        .count()
}

#[test]
fn run_writes_gg_png_unless_no_plots() {
    let out = temp_dir("outputs_gg");
    let o = lapsim(&[
        "run",
        "--track",
        "tracks/skidpad.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = decode(&std::fs::read(out.join("gg.png")).unwrap());
    assert!(
        colourful(&png) > 3000,
        "points, curves and colour bar drawn"
    );
    let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"gg.png\""));
    let bare = temp_dir("outputs_gg_no_plots");
    let o = lapsim(&[
        "run",
        "--track",
        "tracks/skidpad.toml",
        "--no-plots",
        "--out",
        bare.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(!bare.join("gg.png").exists());
}

/// The shipped car as an engine car: `kind`, `thermal_efficiency` and `fuel` added to its
/// `[powertrain]`, written to `dir`.
fn engine_car(dir: &Path, fuel: &str, thermal_efficiency: Option<f64>) -> PathBuf {
    let text = std::fs::read_to_string(repo("cars/my20.toml")).unwrap();
    let eta = thermal_efficiency.map_or(String::new(), |e| format!("thermal_efficiency = {e}\n"));
    let text = text.replace(
        "[powertrain]\n",
        &format!("[powertrain]\nkind = \"combustion\"\n{eta}fuel = \"{fuel}\"\n"),
    );
    let path = dir.join(format!("engine_{fuel}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn run_json(args: &[&str]) -> serde_json::Value {
    let o = lapsim(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn an_engine_car_reports_the_fuel_its_energy_burns_and_its_co2() {
    let dir = temp_dir("outputs_fuel");
    let track = dir.join("straight.toml");
    std::fs::write(
        &track,
        "name = \"Straight 200 m\"\nclosed = false\n\n[[piece]]\nkind = \"straight\"\nlength_m = 200.0\n",
    )
    .unwrap();
    let out = dir.join("out");
    let (track, out) = (track.to_str().unwrap(), out.to_str().unwrap());
    // CO2 factors of FSAE 2021 D.13.5.1.
    for (fuel, mj_l, co2_per_l) in [
        ("gasoline", mj_per_l(GASOLINE_BTU_PER_GAL), 2.31),
        (
            "e85",
            mj_per_l(0.85 * ETHANOL_BTU_PER_GAL + 0.15 * GASOLINE_BTU_PER_GAL),
            1.65,
        ),
    ] {
        let car = engine_car(&dir, fuel, Some(0.3));
        let car = car.to_str().unwrap();
        let args = ["run", "--car", car, "--track", track, "--no-plots"];
        let json = run_json(&[&args[..], &["--format", "json", "--out", out]].concat());
        let energy_kwh = json["energy_kwh"].as_f64().unwrap();
        assert!(energy_kwh > 0.0);
        // Energy at the engine, over the thermal efficiency, over the fuel's MJ per litre.
        let litres = energy_kwh * 3.6 / 0.3 / mj_l;
        let fuel_l = json["fuel_l"].as_f64().unwrap();
        assert!(
            rel(fuel_l, litres) < 1e-9,
            "{fuel}: {fuel_l} L against {litres} L"
        );
        assert!(rel(json["co2_kg"].as_f64().unwrap(), co2_per_l * litres) < 1e-9);
        assert_eq!(json["fuel"], fuel);
        // The text summary says it beside the energy.
        let o = lapsim(&[&args[..], &["--out", out]].concat());
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            text.lines()
                .any(|l| l.starts_with("fuel") && l.contains(fuel) && l.contains("kg CO2")),
            "{text}"
        );
    }
    // An electric car has none of these keys, and the same energy.
    let json = run_json(&[
        "run",
        "--track",
        track,
        "--no-plots",
        "--format",
        "json",
        "--out",
        out,
    ]);
    for key in ["fuel", "fuel_l", "co2_kg"] {
        assert!(json.get(key).is_none(), "{key}");
    }
}

#[test]
fn an_engine_car_without_its_thermal_efficiency_is_refused_by_key() {
    let dir = temp_dir("outputs_no_eta");
    let car = engine_car(&dir, "gasoline", None);
    for command in ["run", "events"] {
        let o = lapsim(&[
            command,
            "--car",
            car.to_str().unwrap(),
            "--no-plots",
            "--out",
            dir.join("out").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{command}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("engine_gasoline.toml") && err.contains("powertrain.thermal_efficiency"),
            "{err}"
        );
        assert!(!dir.join("out").exists());
    }
}

#[test]
fn the_efficiency_event_scores_an_engine_car_by_its_fuels_co2() {
    use lapsim::energy::EnergySource;
    use lapsim::events::{Competition, Courses};
    use lapsim::input::events_toml::{load_field, load_rules};
    let rules = load_rules(&repo("rules/fsae-2021.toml")).unwrap();
    let field = load_field(&repo("fields/fsae-michigan-2019.toml")).unwrap();
    // The shorter courses: the autocross as generated, two laps of the endurance circuit.
    let courses = Courses::new(
        &rules,
        shipped("autocross"),
        shipped("fsae_endurance"),
        Some(2),
        0.5,
    )
    .unwrap();
    let comp = Competition::new(&courses, &rules, &field, 1e-3).unwrap();
    let dir = temp_dir("outputs_efficiency");
    let engine = lapsim::input::load_car(&engine_car(&dir, "gasoline", Some(0.28))).unwrap();
    let (o, _) = comp
        .run(&mut lapsim::solver::Workspace::new(), &engine)
        .unwrap();
    let e = &o.efficiency;
    let litres = o.endurance.energy_kwh * 3.6 / 0.28 / mj_per_l(GASOLINE_BTU_PER_GAL);
    assert!(rel(e.fuel_l.unwrap(), litres) < 1e-9);
    assert!(rel(e.co2_kg, 2.31 * litres) < 1e-9);
    // An electric car with the same time and the same CO2 (its energy × 0.65 kg/kWh)
    // scores the same.
    let d = &o.endurance;
    let electric = rules.efficiency.score(
        d.time_s,
        d.distance_m / 1000.0,
        e.co2_kg / 0.65,
        EnergySource::Electric,
        &field.endurance,
        &field.efficiency,
    );
    assert!(rel(electric.co2_kg, e.co2_kg) < 1e-12);
    assert!((electric.points - e.points).abs() < 1e-9);
    assert!(rel(electric.factor, e.factor) < 1e-12);
    assert_eq!(electric.fuel_l, None);
    // The electric car's own numbers are unchanged: energy × 0.65.
    let (ev, _) = comp
        .run(&mut lapsim::solver::Workspace::new(), &my20())
        .unwrap();
    assert!(rel(ev.efficiency.co2_kg, 0.65 * ev.endurance.energy_kwh) < 1e-12);
    // The same car burning fuel emits more CO2 than on electricity (2.31 kg per 9 kWh of
    // fuel at 28 % against 0.65 kg per kWh), so it scores less.
    assert!(e.co2_kg > ev.efficiency.co2_kg);
    assert!(e.points <= ev.efficiency.points);
}

#[test]
fn an_axle_cars_loads_carry_its_weight_downforce_and_longitudinal_transfer() {
    // MODEL.md §8 with h_D = 0: F_zf = w_f m g + a_b k_L v² − m a_x h / l, and the two
    // axles always carry m g + k_L v² together.
    let dir = temp_dir("outputs_axle_loads");
    let path = dir.join("axle.toml");
    let text = std::fs::read_to_string(repo("cars/my20.toml"))
        .unwrap()
        .replace(
            "[aero]\n",
            "[chassis]\nwheelbase_m = 1.55\ncg_height_m = 0.30\nfront_weight_fraction = 0.47\n\n\
             [aero]\nfront_downforce_fraction = 0.40\n",
        )
        .replace("[powertrain]\n", "[powertrain]\ndriven = \"rear\"\n");
    std::fs::write(&path, text).unwrap();
    let car = lapsim::input::load_car(&path).unwrap();
    assert_eq!(lapsim::vehicle::Vehicle::new(&car).name(), "axle");
    let lap = lapsim::simulate(&car, &shipped("autocross"), &RunOptions::default()).unwrap();
    let k_l = 0.5 * car.aero.air_density_kgpm3 * car.aero.cla_m2;
    let (m, g) = (car.mass_kg, car.gravity_mps2);
    let mut seen = std::collections::BTreeSet::new();
    for r in &lap.elements {
        let v2 = r.v_ave_mps * r.v_ave_mps;
        let front = 0.47 * m * g + 0.40 * k_l * v2 - m * r.a_long_mps2 * 0.30 / 1.55;
        assert!(rel(r.fz_front_n + r.fz_rear_n, m * g + k_l * v2) < 1e-9);
        assert!(
            (r.fz_front_n - front).abs() < 1e-9 * (m * g),
            "element {}: {} N against {front} N",
            r.element,
            r.fz_front_n
        );
        seen.insert(r.limit.name());
    }
    // A rear-driven car: the launch is traction-limited.
    assert!(seen.contains("traction"), "{seen:?}");
}

#[test]
fn the_engine_cars_gear_and_rpm_follow_its_gearbox() {
    // cars/ice_4cyl.toml: six gears; each row's rpm is its speed through the gear it names,
    // rpm = v · ratio_gear · final_drive / r · 60 / 2π, within the engine's limit.
    let car = lapsim::input::load_car(&repo("cars/ice_4cyl.toml")).unwrap();
    let p = &car.powertrain;
    let ratios = p.gear_ratios.clone().unwrap();
    let final_drive = p.final_drive.unwrap_or(1.0);
    let lap = lapsim::simulate(&car, &shipped("top_speed"), &RunOptions::default()).unwrap();
    let mut gears = std::collections::BTreeSet::new();
    for r in &lap.elements {
        assert!((1..=ratios.len()).contains(&r.gear), "gear {}", r.gear);
        gears.insert(r.gear);
        let rpm = r.v_ave_mps * ratios[r.gear - 1] * final_drive / car.tire.radius_m * 60.0
            / std::f64::consts::TAU;
        assert!(rel(r.motor_rpm, rpm) < 1e-9, "element {}", r.element);
        assert!(r.motor_rpm <= p.max_rpm * (1.0 + 1e-9));
    }
    // From rest to the top of a 1000 m straight it goes up through the gears in order.
    let in_order: Vec<usize> = lap.elements.iter().map(|r| r.gear).collect();
    assert!(in_order.windows(2).all(|w| w[1] >= w[0]), "only upshifts");
    assert!(gears.len() >= 4, "{gears:?}");
}

/// `lapsim sensitivity --param KEY=STEP` probes any number key of the car: its slope is the
/// central difference of the two laps the library simulates with the key moved by the
/// step either way (the same laps, computed through `simulate` rather than the command's
/// prepared course), and a key that is not a number is refused by name.
#[test]
fn sensitivity_probes_an_axle_key_the_user_names() {
    let out = lapsim(&[
        "sensitivity",
        "--car",
        repo("cars/ev_rwd.toml").to_str().unwrap(),
        "--track",
        repo("tracks/u_turn.toml").to_str().unwrap(),
        "--param",
        "chassis.cg_height_m=0.02",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = json["parameters"].as_array().unwrap();
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["key"], "chassis.cg_height_m");
    let slope = rows[0]["lap_time_s_per_unit"].as_f64().unwrap();
    let car = lapsim::input::load_car(&repo("cars/ev_rwd.toml")).unwrap();
    let track = shipped("u_turn");
    let mut opts = RunOptions::default();
    opts.solver.tolerance_mps = 1e-6;
    let lap_at = |h: f64| {
        let moved = car
            .with(&[lapsim::car::Override::number("chassis.cg_height_m", h).unwrap()])
            .unwrap();
        lapsim::simulate(&moved, &track, &opts)
            .unwrap()
            .summary
            .lap_time_s
    };
    let h = car.chassis.as_ref().unwrap().cg_height_m.unwrap();
    let central = (lap_at(h + 0.02) - lap_at(h - 0.02)) / 0.04;
    assert!(
        (slope - central).abs() < 1e-6 * central.abs().max(1.0),
        "{slope} vs {central}"
    );
    let bad = lapsim(&["sensitivity", "--param", "tire.model"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("`tire.model` is not a number"));
}
