//! The run summary: a JSON object (stdout with `--format json`, and `summary.json`) and a
//! short readable text. Pure: values in, text out.

use crate::lap::{Lap, SectorTime, Summary};
use crate::track::sectors::RoadSummary;
use serde::Serialize;

/// What was run, beside the lap's numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// Car name.
    pub car: String,
    /// Track name.
    pub track: String,
    /// `standing` or `flying`.
    pub start: &'static str,
    /// Whether the track is a circuit.
    pub closed: bool,
    /// Element length used, m.
    pub element_length_m: f64,
    /// Distance-step tolerance used, m/s.
    pub tolerance_mps: f64,
    /// `--set` overrides applied to the car file, as `KEY=VALUE`.
    pub overrides: Vec<String>,
    /// Estimated discretisation error of the lap time, s ([`crate::lap_time_error_s`]).
    pub lap_time_error_s: f64,
    /// The lap tolerance asked for with `--lap-tolerance`, s, if any.
    pub lap_tolerance_s: Option<f64>,
    /// How much the lap time could move from the geometry's uncertainty, s (`None` for
    /// exact geometry or an explicit `--smoothing`, except 0 on a course map).
    pub lap_time_geometry_s: Option<f64>,
    /// An engine car's fuel and CO2 over the lap (`None` for an electric car).
    pub fuel: Option<FuelUse>,
    /// The vehicle model that solved it: `single_mass` or `axle`
    /// ([`crate::vehicle::Vehicle::name`]).
    pub vehicle_model: &'static str,
    /// An electric car's accumulator over the lap (`None` without one).
    pub accumulator: Option<PackUse>,
    /// What the road does along the track: climb, grades, banking, grip
    /// ([`crate::track::Track::road_summary`]).
    pub road: RoadSummary,
}

/// An electric car's accumulator over a run of one lap (a one-lap stint,
/// [`crate::stint::drive`]): its state of charge and where the energy went.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PackUse {
    /// State of charge at the start, 0 to 1.
    pub soc_start: f64,
    /// State of charge at the end, 0 to 1.
    pub soc_end: f64,
    /// The power limit at the motor the lap was driven at (the pack's where it is lower
    /// than the car's), kW.
    pub motor_power_limit_kw: f64,
    /// Out of the terminals net of regeneration, regeneration in, at the motor, lost in
    /// the pack, chemical: kWh.
    pub energy: crate::stint::EnergyBalance,
}

impl PackUse {
    /// The accumulator over a stint's laps (one for `lapsim run`).
    pub fn of(stint: &crate::stint::Stint) -> PackUse {
        PackUse {
            soc_start: stint.soc_start,
            soc_end: stint.laps.last().map_or(stint.soc_start, |l| l.soc_end),
            motor_power_limit_kw: stint
                .laps
                .iter()
                .map(|l| l.motor_power_limit_kw)
                .fold(f64::NAN, f64::min),
            energy: stint.energy,
        }
    }
}

/// The fuel an engine car burns over a lap, and its CO2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuelUse {
    /// Which fuel.
    pub fuel: crate::car::Fuel,
    /// Fuel burnt, L: the engine's energy / thermal efficiency / the fuel's energy per litre.
    pub fuel_l: f64,
    /// CO2 of that fuel by the rules' factor, kg.
    pub co2_kg: f64,
}

impl FuelUse {
    /// The fuel and CO2 of delivering `energy_kwh` at the shaft from `source` (`None` for an
    /// electric car), CO2 by `factors`.
    pub fn of(
        source: crate::energy::EnergySource,
        energy_kwh: f64,
        factors: &crate::energy::Co2Factors,
    ) -> Option<FuelUse> {
        Some(FuelUse {
            fuel: source.fuel()?,
            fuel_l: source.fuel_l(energy_kwh)?,
            co2_kg: factors.co2_kg(source, energy_kwh),
        })
    }
}

/// The summary object: the lap's [`Summary`] (its keys first, then `car` and `track`:
/// the eleven keys scripts rely on), then what was run. Keys are only ever added.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryJson<'a> {
    /// Lap time, distance, speeds, power, energy, segment and element counts.
    #[serde(flatten)]
    pub lap: &'a Summary,
    /// Car name.
    pub car: &'a str,
    /// Track name.
    pub track: &'a str,
    /// `standing` or `flying`.
    pub start: &'a str,
    /// Whether the track is a circuit.
    pub closed: bool,
    /// Element length, m.
    pub element_length_m: f64,
    /// Distance-step tolerance, m/s.
    pub tolerance_mps: f64,
    /// Version of lapsim that computed this.
    pub lapsim_version: &'a str,
    /// `--set` overrides applied to the car file.
    pub overrides: &'a [String],
    /// Estimated discretisation error of the lap time, s.
    pub lap_time_error_s: f64,
    /// The lap tolerance asked for, s (`null` without `--lap-tolerance`).
    pub lap_tolerance_s: Option<f64>,
    /// How much the lap time could move from the geometry's uncertainty, s (null for
    /// exact geometry or an explicit `--smoothing`, except 0 on a course map).
    pub lap_time_geometry_s: Option<f64>,
    /// The vehicle model: `single_mass` or `axle`.
    pub vehicle_model: &'a str,
    /// An engine car's fuel, `gasoline` or `e85` (absent for an electric car).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fuel: Option<&'static str>,
    /// An engine car's fuel over the lap, L (absent for an electric car).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fuel_l: Option<f64>,
    /// An engine car's CO2 over the lap, kg (absent for an electric car).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub co2_kg: Option<f64>,
    /// A car with an accumulator: its state of charge and energy balance (absent
    /// without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accumulator: Option<PackUse>,
    /// Climb, grades, banking, grip range and the number of sectors.
    pub road: RoadSummary,
    /// The sectors in driving order with their times ([`Lap::sectors`]; one, the whole
    /// lap, on a track without sectors).
    pub sectors: Vec<SectorTime>,
}

/// The summary object of a run.
pub fn summary_json<'a>(lap: &'a Lap, info: &'a RunInfo) -> SummaryJson<'a> {
    SummaryJson {
        lap: &lap.summary,
        car: &info.car,
        track: &info.track,
        start: info.start,
        closed: info.closed,
        element_length_m: info.element_length_m,
        tolerance_mps: info.tolerance_mps,
        lapsim_version: env!("CARGO_PKG_VERSION"),
        overrides: &info.overrides,
        lap_time_error_s: info.lap_time_error_s,
        lap_tolerance_s: info.lap_tolerance_s,
        lap_time_geometry_s: info.lap_time_geometry_s,
        vehicle_model: info.vehicle_model,
        fuel: info.fuel.map(|f| crate::energy::fuel_name(f.fuel)),
        fuel_l: info.fuel.map(|f| f.fuel_l),
        co2_kg: info.fuel.map(|f| f.co2_kg),
        accumulator: info.accumulator,
        road: info.road,
        sectors: lap.sectors(),
    }
}

/// Pretty JSON text of the summary, with a final newline.
pub fn json_text(lap: &Lap, info: &RunInfo) -> String {
    // Serialising plain numbers and strings cannot fail.
    let mut text = serde_json::to_string_pretty(&summary_json(lap, info)).expect("summary JSON");
    text.push('\n');
    text
}

/// A small positive number to two significant figures (at least three decimals).
fn two_figures(x: f64) -> String {
    let decimals = if x > 0.0 && x.is_finite() {
        (1.0 - x.log10().floor()).clamp(3.0, 12.0) as usize
    } else {
        3
    };
    format!("{x:.decimals$}")
}

/// A short readable summary.
pub fn text(lap: &Lap, info: &RunInfo) -> String {
    let s = &lap.summary;
    let kind = if info.closed {
        "circuit"
    } else {
        "open course"
    };
    let mut text = format!(
        "{car} on {track} ({kind}, {start} start)\n\
         lap time      {t:9.3} s   (± {err} s discretisation{tol})\n\
         distance      {d:9.1} m   ({el} elements of {len} m, {seg} segment{plural})\n\
         speed         {vmin:9.2} min  {vmean:.2} mean  {vmax:.2} max  m/s\n\
         {power_label}{p:9.1} kW max\n\
         energy        {e:9.4} kWh\n",
        car = info.car,
        track = info.track,
        start = info.start,
        t = s.lap_time_s,
        err = two_figures(info.lap_time_error_s),
        tol = info
            .lap_tolerance_s
            .map_or(String::new(), |t| format!(", asked {t} s")),
        d = s.distance_m,
        el = s.elements,
        len = info.element_length_m,
        seg = s.segments,
        plural = if s.segments == 1 { "" } else { "s" },
        vmin = s.min_speed_mps,
        vmean = s.mean_speed_mps,
        vmax = s.max_speed_mps,
        power_label = if info.fuel.is_some() {
            "engine power  "
        } else {
            "motor power   "
        },
        p = s.max_power_kw,
        e = s.energy_kwh,
    );
    if info.vehicle_model != "single_mass" {
        text.push_str(&format!(
            "model         {:>9}     (load transfer, tyres per axle, driven axle, gears: a g-g-v table)\n",
            info.vehicle_model
        ));
    }
    if let Some(f) = info.fuel {
        text.push_str(&format!(
            "fuel          {l:9.4} L   {fuel}, {co2:.3} kg CO2\n",
            l = f.fuel_l,
            fuel = crate::energy::fuel_name(f.fuel),
            co2 = f.co2_kg,
        ));
    }
    if let Some(a) = info.accumulator {
        let e = &a.energy;
        text.push_str(&format!(
            "accumulator   {b:9.4} kWh out of the pack, net of {r:.4} kWh regeneration; {l:.4} kWh lost in its resistance\n\
             charge        {s0:9.1} % to {s1:.1} % state of charge (power limit {kw:.2} kW at the motor)\n",
            b = e.battery_kwh,
            r = e.regen_kwh,
            l = e.pack_loss_kwh,
            s0 = 100.0 * a.soc_start,
            s1 = 100.0 * a.soc_end,
            kw = a.motor_power_limit_kw,
        ));
    }
    if let Some(g) = info.lap_time_geometry_s {
        text.push_str(&format!(
            "geometry      ±{g:.3} s   (how far the lap time could move from the track's estimated shape)\n"
        ));
    }
    if let Some(road) = info.road.text() {
        text.push_str(&format!("road          {road}\n"));
    }
    text.push_str(&sector_table(&lap.sectors()));
    if !info.overrides.is_empty() {
        text.push_str(&format!("overrides     {}\n", info.overrides.join(", ")));
    }
    text
}

/// The sector lines of a run's summary: each sector's time, where it lies and its speeds;
/// nothing for a lap of one sector.
pub fn sector_table(sectors: &[SectorTime]) -> String {
    if sectors.len() < 2 {
        return String::new();
    }
    let mut text = String::new();
    for (i, s) in sectors.iter().enumerate() {
        text.push_str(&format!(
            "{label:<14}{name:<4}{t:>9.3} s   {a:7.1} to {b:7.1} m   speed {lo:.2} to {hi:.2} m/s\n",
            label = if i == 0 { "sectors" } else { "" },
            name = s.name,
            t = s.time_s,
            a = s.start_m,
            b = s.end_m,
            lo = s.min_speed_mps,
            hi = s.max_speed_mps,
        ));
    }
    text
}
