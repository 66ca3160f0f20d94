//! Height and speed against distance (issue 17): the road's profile above the speed it
//! lets the car drive, on one distance axis, with the sector lines. Written for a track
//! with height only.

use super::{err, font, render, LINE};
use crate::error::Result;
use crate::lap::Lap;
use plotters::prelude::*;

/// The height line.
const HEIGHT: RGBColor = RGBColor(110, 80, 40);

/// Two panels on one distance axis: the height of the road above the start (top, its
/// total climb in the title) and the speed (bottom), titled "`title` — height and speed,
/// `timing`".
pub fn elevation_png(lap: &Lap, title: &str, timing: &str) -> Result<Vec<u8>> {
    let climb_m: f64 = std::iter::once(0.0)
        .chain(lap.elements.iter().map(|r| r.z_m))
        .collect::<Vec<f64>>()
        .windows(2)
        .map(|w| (w[1] - w[0]).max(0.0))
        .sum();
    let caption = format!("{title} — height and speed, {timing}, climb {climb_m:.1} m");
    render(|root| draw(root, lap, &caption))
}

fn draw(root: &super::Area, lap: &Lap, caption: &str) -> Result<(), String> {
    let title_px = super::title_px(root, caption, root.dim_in_pixel().0);
    let root = root
        .margin(16, 0, 0, 0)
        .titled(caption, font(title_px))
        .map_err(err)?;
    let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 * 45 / 100);
    let x_max = lap.elements.last().map_or(1.0, |r| r.distance_m).max(1e-9);
    let sectors = super::sector_starts_m(lap);

    let height: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
        .chain(lap.elements.iter().map(|r| (r.distance_m, r.z_m)))
        .collect();
    let (z0, z1) = height
        .iter()
        .fold((0.0_f64, 0.0_f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let pad = 0.1 * (z1 - z0).max(1.0);
    let (z0, z1) = (z0 - pad, z1 + pad);
    let mut chart = ChartBuilder::on(&top)
        .margin(24)
        .margin_bottom(8)
        .x_label_area_size(40)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..x_max, z0..z1)
        .map_err(err)?;
    super::mesh(&mut chart, "", "Height above the start [m]")?;
    super::sector_lines(&mut chart, &sectors, 0.0, (z0, z1))?;
    // No legend over the profile, which may run anywhere: the axis says what it is.
    chart
        .draw_series(LineSeries::new(height, HEIGHT.stroke_width(2)))
        .map_err(err)?;

    let v_max = lap.summary.max_speed_mps.max(1.0) * 1.08;
    let mut chart = ChartBuilder::on(&bottom)
        .margin(24)
        .margin_top(8)
        .x_label_area_size(70)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..x_max, 0.0..v_max)
        .map_err(err)?;
    super::mesh(&mut chart, "Distance [m]", "Speed [m/s]")?;
    super::sector_lines(&mut chart, &sectors, 0.0, (0.0, v_max))?;
    let speed: Vec<(f64, f64)> = lap
        .elements
        .first()
        .map(|r| (0.0, r.v_in_mps))
        .into_iter()
        .chain(lap.elements.iter().map(|r| (r.distance_m, r.v_out_mps)))
        .collect();
    chart
        .draw_series(LineSeries::new(speed, LINE.stroke_width(2)))
        .map_err(err)?
        .label("speed")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], LINE.stroke_width(2)));
    super::legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    Ok(())
}
