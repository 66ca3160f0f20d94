//! The accumulator over a whole endurance (issue 18; beyond the thesis, whose car has no
//! battery model): state of charge, and the power at the pack's terminals with the
//! regeneration into it, against distance, every lap's end marked.

use super::{err, font, legend, render, Area, LINE, TICK_PX};
use crate::error::Result;
use crate::lap::Lap;
use crate::stint::PackRow;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A lap's end.
const LAP_END: RGBColor = RGBColor(120, 120, 120);
/// Regeneration, drawn below zero.
const REGEN: RGBColor = RGBColor(40, 160, 60);
/// Each lap's mean power at the terminals.
const MEAN: RGBColor = RGBColor(20, 20, 20);
/// The state of charge.
const SOC: RGBColor = RGBColor(200, 90, 20);

/// The run's numbers the plot needs beside its rows.
pub struct EnergyRun<'a> {
    /// The whole run, every lap (distances from its start).
    pub lap: &'a Lap,
    /// The pack along every element of `lap`.
    pub pack: &'a [PackRow],
    /// State of charge at the start.
    pub soc_start: f64,
    /// Where each lap ends, m from the start, in order.
    pub lap_ends_m: &'a [f64],
    /// Each lap's energy out of the pack net of regeneration, kWh, and its time, s (for
    /// its mean power).
    pub lap_energy: &'a [(f64, f64)],
}

/// `endurance_energy.png`: the state of charge (top) and the power at the pack's
/// terminals with regeneration drawn below zero and each lap's mean (bottom) against
/// distance, lap ends marked and numbered; titled "`title` — `timing`".
pub fn endurance_energy_png(run: &EnergyRun, title: &str, timing: &str) -> Result<Vec<u8>> {
    let caption = format!("{title} — {timing}");
    render(|root| draw(root, run, &caption))
}

fn draw(root: &Area, run: &EnergyRun, caption: &str) -> Result<(), String> {
    let n = run.lap.elements.len().min(run.pack.len());
    if n == 0 {
        return Err("no elements to plot".into());
    }
    let (w, _) = root.dim_in_pixel();
    let style = font(super::title_px(root, caption, w)).pos(Pos::new(HPos::Center, VPos::Top));
    root.draw_text(caption, &style, ((w / 2) as i32, 16))
        .map_err(err)?;
    let body = root.margin(60, 0, 0, 0);
    let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 * 2 / 5);
    let km = |i: usize| run.lap.elements[i].distance_m / 1000.0;
    let x_max = km(n - 1).max(1e-9);
    let ends_km: Vec<f64> = run.lap_ends_m.iter().map(|d| d / 1000.0).collect();

    // State of charge, %.
    let mut soc_chart = ChartBuilder::on(&top)
        .margin(24)
        .margin_top(8)
        .x_label_area_size(40)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..x_max, 0.0..105.0)
        .map_err(err)?;
    super::mesh(&mut soc_chart, "", "State of charge [%]")?;
    let boundaries = |top_y: f64, bottom_y: f64| {
        ends_km
            .iter()
            .filter(|&&x| x < x_max * (1.0 - 1e-9))
            .map(move |&x| {
                PathElement::new(vec![(x, bottom_y), (x, top_y)], LAP_END.stroke_width(2))
            })
            .collect::<Vec<_>>()
    };
    soc_chart
        .draw_series(boundaries(105.0, 0.0))
        .map_err(err)?
        .label("lap end")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], LAP_END.stroke_width(2)));
    // Lap numbers at the middle of each lap, along the top.
    let label = font(TICK_PX).pos(Pos::new(HPos::Center, VPos::Top));
    let mut start_km = 0.0;
    let numbers: Vec<_> = ends_km
        .iter()
        .enumerate()
        .map(|(k, &end)| {
            let mid = 0.5 * (start_km + end);
            start_km = end;
            Text::new(format!("{}", k + 1), (mid, 104.0), label.clone())
        })
        .collect();
    soc_chart.draw_series(numbers).map_err(err)?;
    let soc: Vec<(f64, f64)> = std::iter::once((0.0, 100.0 * run.soc_start))
        .chain((0..n).map(|i| (km(i), 100.0 * run.pack[i].soc)))
        .collect();
    soc_chart
        .draw_series(LineSeries::new(soc, SOC.stroke_width(3)))
        .map_err(err)?
        .label("state of charge")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], SOC.stroke_width(3)));
    legend(&mut soc_chart, SeriesLabelPosition::LowerLeft)?;

    // Power at the terminals, kW: regeneration below zero.
    let p_max = run.pack[..n]
        .iter()
        .map(|r| r.battery_power_kw)
        .fold(1.0, f64::max);
    let r_max = run.pack[..n].iter().map(|r| r.regen_kw).fold(0.0, f64::max);
    // Room above the trace for the legend.
    let (y_lo, y_hi) = (-(r_max * 1.15).max(0.05 * p_max), p_max * 1.4);
    let mut power = ChartBuilder::on(&bottom)
        .margin(24)
        .margin_top(4)
        .x_label_area_size(70)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..x_max, y_lo..y_hi)
        .map_err(err)?;
    super::mesh(&mut power, "Distance [km]", "Power at the pack [kW]")?;
    power.draw_series(boundaries(y_hi, y_lo)).map_err(err)?;
    power
        .draw_series(LineSeries::new(
            (0..n).map(|i| (km(i), run.pack[i].battery_power_kw)),
            LINE.mix(0.6).stroke_width(1),
        ))
        .map_err(err)?
        .label("out of the pack (net)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], LINE.stroke_width(2)));
    power
        .draw_series((0..n).filter(|&i| run.pack[i].regen_kw > 0.0).map(|i| {
            let x = km(i);
            PathElement::new(
                vec![(x, 0.0), (x, -run.pack[i].regen_kw)],
                REGEN.stroke_width(1),
            )
        }))
        .map_err(err)?
        .label("regeneration in (below 0)")
        .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], REGEN.filled()));
    // Each lap's mean power: a step at its height across the lap.
    let mut from_km = 0.0;
    let mut steps = Vec::with_capacity(2 * ends_km.len());
    for (&end, &(kwh, s)) in ends_km.iter().zip(run.lap_energy) {
        let mean_kw = if s > 0.0 { 3600.0 * kwh / s } else { 0.0 };
        steps.push((from_km, mean_kw));
        steps.push((end.min(x_max), mean_kw));
        from_km = end;
    }
    power
        .draw_series(LineSeries::new(steps, MEAN.stroke_width(3)))
        .map_err(err)?
        .label("lap mean")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], MEAN.stroke_width(3)));
    legend(&mut power, SeriesLabelPosition::UpperRight)?;
    Ok(())
}
