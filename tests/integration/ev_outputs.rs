//! The electric car's outputs (issue 18): velocity.csv's accumulator columns, `lapsim run`'s
//! one-lap stint in its summary, and `lapsim events`' endurance CSVs, report and
//! `endurance_energy.png`. The pack's numbers are checked against what the CSV's own
//! columns add up to and against the car file's figures (capacity, resistance, the rules'
//! limit times the efficiencies), not against the program's other outputs alone.

use crate::common::{lapsim, repo, temp_dir};
use lapsim::car::CarSpec;
use std::collections::HashMap;
use std::path::Path;

/// The five columns issue 18 appends to velocity.csv, in order (the thermal model's
/// temperature follows them, empty without it).
const PACK_COLUMNS: [&str; 5] = [
    "soc",
    "pack_voltage_v",
    "pack_current_a",
    "battery_power_kw",
    "regen_kw",
];

const EV: &str = "cars/ev_endurance.toml";

fn ev() -> CarSpec {
    lapsim::input::load_car(&repo(EV)).unwrap()
}

/// A CSV by column name: header and rows of text cells.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    at: HashMap<String, usize>,
}

impl Table {
    fn read(path: &Path) -> Table {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(r.len(), header.len(), "{}: row {i}", path.display());
        }
        let at = header
            .iter()
            .enumerate()
            .map(|(i, h)| (h.clone(), i))
            .collect();
        Table { header, rows, at }
    }

    fn col(&self, name: &str) -> Vec<f64> {
        let i = self.at[name];
        self.rows
            .iter()
            .map(|r| {
                r[i].parse()
                    .unwrap_or_else(|_| panic!("{name}: not a number: {:?}", r[i]))
            })
            .collect()
    }

    fn cells(&self, name: &str) -> Vec<&str> {
        let i = self.at[name];
        self.rows.iter().map(|r| r[i].as_str()).collect()
    }
}

/// What a velocity CSV's pack columns add up to, by its own columns.
struct PackSums {
    /// Σ battery_power_kw · dt, kWh.
    battery_kwh: f64,
    /// Σ regen_kw · dt, kWh.
    regen_kwh: f64,
    /// Σ I² R dt, kWh, R the pack's from the car file.
    loss_kwh: f64,
}

/// Check a velocity CSV's pack columns of `car` (starting at `soc_start`) against
/// themselves: the state of charge at the end of each row is the start's less ∫ I dt over
/// the capacity (summed from the current and time columns), V·I is the power, it falls
/// where power leaves the pack and rises only with regeneration, and regeneration comes
/// only while braking. Returns what the columns add up to.
fn check_pack_columns(t: &Table, car: &CarSpec, soc_start: f64) -> PackSums {
    let a = car.accumulator.as_ref().unwrap();
    let capacity_c = a.cell_capacity_ah * a.cells_parallel * 3600.0;
    let r_ohm = a.cell_resistance_ohm * a.cells_series / a.cells_parallel;
    let (time, soc, v, i, p, regen, force) = (
        t.col("time_s"),
        t.col("soc"),
        t.col("pack_voltage_v"),
        t.col("pack_current_a"),
        t.col("battery_power_kw"),
        t.col("regen_kw"),
        t.col("force_n"),
    );
    let mut charge_c = 0.0;
    let (mut before_t, mut before_soc) = (0.0, soc_start);
    let mut sums = PackSums {
        battery_kwh: 0.0,
        regen_kwh: 0.0,
        loss_kwh: 0.0,
    };
    let (mut rises, mut regen_rows) = (0, 0);
    for k in 0..t.rows.len() {
        let dt = time[k] - before_t;
        before_t = time[k];
        charge_c += i[k] * dt;
        let integrated = soc_start - charge_c / capacity_c;
        // One element moves the state of charge by up to about 1e-4 here.
        assert!(
            (soc[k] - integrated).abs() < 2e-6,
            "row {k}: soc {} against {integrated} from ∫ I dt",
            soc[k]
        );
        // Four decimals of volts, amps and kilowatts.
        let rounding_kw = (v[k].abs() + i[k].abs()) * 5e-5 / 1000.0 + 5e-5;
        assert!(
            (v[k] * i[k] / 1000.0 - p[k]).abs() <= 1.01 * rounding_kw,
            "row {k}: {} V × {} A against {} kW",
            v[k],
            i[k],
            p[k]
        );
        if p[k] > 0.0 {
            assert!(soc[k] <= before_soc, "row {k}: power out, soc rose");
        }
        if soc[k] > before_soc {
            rises += 1;
            assert!(
                regen[k] > 0.0 && p[k] < 0.0,
                "row {k}: soc rose without regeneration ({} kW, regen {} kW)",
                p[k],
                regen[k]
            );
        }
        assert!(regen[k] >= 0.0);
        if regen[k] > 0.0 {
            regen_rows += 1;
            assert!(force[k] < 0.0, "row {k}: regeneration while not braking");
        }
        before_soc = soc[k];
        sums.battery_kwh += p[k] * dt / 3600.0;
        sums.regen_kwh += regen[k] * dt / 3600.0;
        sums.loss_kwh += i[k] * i[k] * r_ohm * dt / 3.6e6;
    }
    // The car regenerates (regen_fraction 1 on the rear axle), and braking from speed
    // puts charge back.
    assert!(
        regen_rows > 10 && rises > 10,
        "{regen_rows} regen rows, {rises} rises"
    );
    sums
}

#[test]
fn run_of_an_electric_car_is_a_one_lap_stint_with_its_pack_in_the_csv_and_summary() {
    let out = temp_dir("ev_outputs_run");
    let o = lapsim(&[
        "run",
        "--car",
        EV,
        "--track",
        "tracks/autocross.toml",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = Table::read(&out.join("velocity.csv"));
    assert_eq!(&t.header[21..26], PACK_COLUMNS);
    assert_eq!(t.header[26], "pack_temperature_c");
    assert_eq!(t.header[20], "fz_rear_n");
    let car = ev();
    let soc_start = car.accumulator.as_ref().unwrap().initial_soc.unwrap_or(1.0);
    let sums = check_pack_columns(&t, &car, soc_start);

    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let a = &json["accumulator"];
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    assert_eq!(f(&a["soc_start"]), soc_start);
    let soc = t.col("soc");
    assert!((f(&a["soc_end"]) - soc.last().unwrap()).abs() < 1e-8);
    let e = &a["energy"];
    // The sums of the CSV's rounded columns: to a few parts in a million of the lap's.
    for (key, sum) in [
        ("battery_kwh", sums.battery_kwh),
        ("regen_kwh", sums.regen_kwh),
        ("pack_loss_kwh", sums.loss_kwh),
    ] {
        assert!(
            (f(&e[key]) - sum).abs() < 1e-5 * f(&e["battery_kwh"]),
            "{key}: {} against {sum} summed from velocity.csv",
            f(&e[key])
        );
    }
    // The chemical energy is what reached the terminals plus the heat in the resistance.
    assert!(
        (f(&e["chemical_kwh"]) - f(&e["battery_kwh"]) - f(&e["pack_loss_kwh"])).abs()
            < 1e-4 * f(&e["chemical_kwh"])
    );
    // The lap is driven at no more than the rules' 80 kW at the accumulator times the
    // inverter's and the motor's efficiency, and at most that at the motor.
    let p = &car.powertrain;
    let rules_kw = p.max_power_kw * p.motor_efficiency.unwrap() * p.inverter_efficiency.unwrap();
    let limit_kw = f(&a["motor_power_limit_kw"]);
    assert!(limit_kw <= rules_kw + 1e-9, "{limit_kw} kW");
    assert!(t.col("power_kw").iter().all(|&kw| kw <= limit_kw + 1e-3));

    let text = String::from_utf8_lossy(&o.stdout);
    let line = |label: &str| {
        text.lines()
            .find(|l| l.starts_with(label))
            .unwrap_or_else(|| panic!("no `{label}` line in\n{text}"))
    };
    assert!(line("accumulator").contains(&format!(
        "{:.4} kWh out of the pack, net of {:.4} kWh regeneration",
        f(&e["battery_kwh"]),
        f(&e["regen_kwh"])
    )));
    assert!(line("charge").contains(&format!(
        "{:.1} % to {:.1} % state of charge (power limit {limit_kw:.2} kW at the motor)",
        100.0 * soc_start,
        100.0 * f(&a["soc_end"])
    )));
}

#[test]
fn events_of_an_electric_car_carry_its_pack_through_endurance_and_plot_it() {
    let out = temp_dir("ev_outputs_events");
    let o = lapsim(&[
        "events",
        "--car",
        EV,
        "--endurance-laps",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("events.json")).unwrap()).unwrap();
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let d = &json["endurance"];
    let a = &d["accumulator"];
    let laps = d["laps"].as_array().unwrap();
    assert_eq!(laps.len(), 2);

    // The endurance CSV: every row with the pack, which adds up lap over lap.
    let car = ev();
    let t = Table::read(&out.join("endurance/velocity.csv"));
    assert_eq!(&t.header[21..26], PACK_COLUMNS);
    assert_eq!(t.header[26], "pack_temperature_c");
    let sums = check_pack_columns(&t, &car, f(&a["soc_start"]));
    let e = &a["energy"];
    assert!((f(&e["battery_kwh"]) - sums.battery_kwh).abs() < 1e-5 * sums.battery_kwh);
    assert!((f(&e["regen_kwh"]) - sums.regen_kwh).abs() < 1e-5 * sums.battery_kwh);
    let lap_sum: f64 = laps.iter().map(|l| f(&l["energy_kwh"])).sum();
    assert!((lap_sum - f(&e["battery_kwh"])).abs() < 1e-9);
    // Each lap's end state of charge is the CSV's at the lap's last element.
    let (distance, soc) = (t.col("distance_m"), t.col("soc"));
    let lap_m = distance.last().unwrap() / 2.0;
    let first_lap_end = distance.iter().position(|&x| x > lap_m - 0.01).unwrap();
    assert!((soc[first_lap_end] - f(&laps[0]["soc_end"])).abs() < 1e-8);
    assert!((soc.last().unwrap() - f(&laps[1]["soc_end"])).abs() < 1e-8);
    assert_eq!(f(&a["soc_end"]), f(&laps[1]["soc_end"]));
    // The pack's limit falls as it empties, under the rules' 80 kW × 0.97 × 0.95 at the
    // motor (a 144s3p pack of 20 mΩ cells at 135 A gives about 64 kW at its terminals).
    let rules_kw = 80.0 * 0.97 * 0.95;
    assert!((f(&json["rules_motor_power_limit_kw"]) - rules_kw).abs() < 1e-9);
    let limits: Vec<f64> = laps.iter().map(|l| f(&l["motor_power_limit_kw"])).collect();
    assert!(limits[1] <= limits[0] && limits[0] < rules_kw, "{limits:?}");

    // The other events have no pack: their cells are empty.
    let accel = Table::read(&out.join("acceleration/velocity.csv"));
    for c in PACK_COLUMNS {
        assert!(accel.cells(c).iter().all(|s| s.is_empty()), "{c}");
    }
    // laps.csv: the three columns after energy, as in the JSON.
    let lc = Table::read(&out.join("endurance/laps.csv"));
    assert_eq!(
        lc.header,
        [
            "lap",
            "time_s",
            "energy_kwh",
            "soc_end",
            "regen_kwh",
            "motor_power_limit_kw"
        ]
    );
    for (k, l) in laps.iter().enumerate() {
        assert!((lc.col("soc_end")[k] - f(&l["soc_end"])).abs() < 1e-8);
        assert!((lc.col("motor_power_limit_kw")[k] - f(&l["motor_power_limit_kw"])).abs() < 1e-4);
    }

    // The report.
    let text = String::from_utf8_lossy(&o.stdout);
    let printed: Vec<&str> = text.lines().collect();
    let accumulator = printed
        .iter()
        .find(|l| l.starts_with("accumulator"))
        .unwrap();
    assert!(
        accumulator.contains(&format!(
            "charge {:.1} % to {:.1} %; {:.3} kWh out of the pack net of {:.3} kWh regeneration, {:.3} kWh lost",
            100.0 * f(&a["soc_start"]),
            100.0 * f(&a["soc_end"]),
            f(&e["battery_kwh"]),
            f(&e["regen_kwh"]),
            f(&e["pack_loss_kwh"])
        )),
        "{accumulator}"
    );
    let power = printed
        .iter()
        .find(|l| l.starts_with("power limit"))
        .unwrap();
    assert!(
        power.contains(&format!(
            "below the rules' {rules_kw:.2} kW at the motor from lap 1"
        )) && power.contains(&format!(
            "lowest {:.2} kW in lap 2 (its voltage sags)",
            limits[1]
        )),
        "{power}"
    );
    for l in laps {
        let row = format!(
            "{:<6}{:>11}{:>12}",
            l["lap"].as_u64().unwrap(),
            format!("{:.3} s", f(&l["time_s"])),
            format!("{:.3} kWh", f(&l["energy_kwh"]))
        );
        let found = printed
            .iter()
            .find(|p| p.starts_with(&row))
            .unwrap_or_else(|| {
                panic!("no row `{row}` in\n{text}");
            });
        assert!(found.contains(&format!("{:.1} %", 100.0 * f(&l["soc_end"]))));
        assert!(found.ends_with(&format!("{:.2} kW  sag", f(&l["motor_power_limit_kw"]))));
    }

    // The plot: whole, of the plots' size, with the state of charge and regeneration
    // drawn in their colours.
    let img = image::open(out.join("endurance/endurance_energy.png"))
        .unwrap()
        .to_rgb8();
    assert_eq!(img.dimensions(), (1600, 900));
    let count = |c: [u8; 3]| img.pixels().filter(|p| p.0 == c).count();
    assert!(count([200, 90, 20]) > 2000, "state of charge line");
    assert!(count([40, 160, 60]) > 200, "regeneration");
    // The one lap end inside the run (two laps of equal length): a line down both panels
    // in the middle of the plot.
    let (w, h) = img.dimensions();
    let lap_end_columns: Vec<u32> = (0..w)
        .filter(|&x| {
            (0..h)
                .filter(|&y| img.get_pixel(x, y).0 == [120, 120, 120])
                .count()
                > 300
        })
        .collect();
    assert!(
        !lap_end_columns.is_empty()
            && lap_end_columns.windows(2).all(|c| c[1] == c[0] + 1)
            && lap_end_columns
                .iter()
                .all(|&x| (0.4..0.6).contains(&(x as f64 / w as f64))),
        "lap end lines at {lap_end_columns:?}"
    );
    let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    assert!(manifest.contains("endurance/endurance_energy.png"));
}

#[test]
fn events_without_plots_write_no_energy_plot_and_a_car_without_a_pack_no_pack() {
    let out = temp_dir("ev_outputs_no_plot");
    let o = lapsim(&[
        "events",
        "--car",
        EV,
        "--endurance-laps",
        "1",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.join("endurance/endurance_energy.png").exists());
    let t = Table::read(&out.join("endurance/velocity.csv"));
    assert!(t.cells("soc").iter().all(|s| !s.is_empty()));
    let out = temp_dir("ev_outputs_my20");
    let o = lapsim(&[
        "events",
        "--endurance-laps",
        "1",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        !text.contains("accumulator") && !text.contains("power limit"),
        "{text}"
    );
    let t = Table::read(&out.join("endurance/velocity.csv"));
    assert_eq!(&t.header[21..26], PACK_COLUMNS);
    assert_eq!(t.header[26], "pack_temperature_c");
    for c in PACK_COLUMNS {
        assert!(t.cells(c).iter().all(|s| s.is_empty()), "{c}");
    }
}
