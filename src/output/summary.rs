//! The run summary: a JSON object (stdout with `--format json`, and `summary.json`) and a
//! short readable text. Pure: values in, text out.

use crate::lap::Lap;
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
}

/// The summary object. The first eleven keys are a stable interface; more may follow.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryJson<'a> {
    /// Lap time, s.
    pub lap_time_s: f64,
    /// Lap length, m.
    pub distance_m: f64,
    /// Highest speed, m/s.
    pub max_speed_mps: f64,
    /// Lowest element-average speed, m/s.
    pub min_speed_mps: f64,
    /// Distance over lap time, m/s.
    pub mean_speed_mps: f64,
    /// Highest motor power, kW.
    pub max_power_kw: f64,
    /// Motor energy over the lap, kWh.
    pub energy_kwh: f64,
    /// Number of segments.
    pub segments: usize,
    /// Number of elements.
    pub elements: usize,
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
}

/// The summary object of a run.
pub fn summary_json<'a>(lap: &Lap, info: &'a RunInfo) -> SummaryJson<'a> {
    let s = &lap.summary;
    SummaryJson {
        lap_time_s: s.lap_time_s,
        distance_m: s.distance_m,
        max_speed_mps: s.max_speed_mps,
        min_speed_mps: s.min_speed_mps,
        mean_speed_mps: s.mean_speed_mps,
        max_power_kw: s.max_power_kw,
        energy_kwh: s.energy_kwh,
        segments: s.segments,
        elements: s.elements,
        car: &info.car,
        track: &info.track,
        start: info.start,
        closed: info.closed,
        element_length_m: info.element_length_m,
        tolerance_mps: info.tolerance_mps,
        lapsim_version: env!("CARGO_PKG_VERSION"),
        overrides: &info.overrides,
    }
}

/// Pretty JSON text of the summary, with a final newline.
pub fn json_text(lap: &Lap, info: &RunInfo) -> String {
    // Serialising plain numbers and strings cannot fail.
    let mut text = serde_json::to_string_pretty(&summary_json(lap, info)).expect("summary JSON");
    text.push('\n');
    text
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
         lap time      {t:9.3} s\n\
         distance      {d:9.1} m   ({el} elements of {len} m, {seg} segments)\n\
         speed         {vmin:9.2} min  {vmean:.2} mean  {vmax:.2} max  m/s\n\
         motor power   {p:9.1} kW max\n\
         energy        {e:9.4} kWh\n",
        car = info.car,
        track = info.track,
        start = info.start,
        t = s.lap_time_s,
        d = s.distance_m,
        el = s.elements,
        len = info.element_length_m,
        seg = s.segments,
        vmin = s.min_speed_mps,
        vmean = s.mean_speed_mps,
        vmax = s.max_speed_mps,
        p = s.max_power_kw,
        e = s.energy_kwh,
    );
    if !info.overrides.is_empty() {
        text.push_str(&format!("overrides     {}\n", info.overrides.join(", ")));
    }
    text
}
