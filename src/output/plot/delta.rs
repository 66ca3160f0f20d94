//! The time delta of a simulated lap against a logged one, along the distance (thesis
//! §3.4): where the model gains or loses time on the driver.

use super::{err, font, render, LINE, TITLE_PX};
use crate::compare::Comparison;
use crate::error::Result;
use plotters::prelude::*;

/// Simulated minus logged time against distance; below zero the model is ahead. The
/// `sectors` (where each begins, m, and its name: [`super::sector_starts_m`]) are drawn
/// as lines.
pub fn delta_png(cmp: &Comparison, title: &str, sectors: &[(f64, String)]) -> Result<Vec<u8>> {
    render(|root| {
        let trace = &cmp.trace;
        let (d0, d1) = (
            trace[0][0],
            trace[trace.len() - 1][0].max(trace[0][0] + 1e-9),
        );
        let (lo, hi) = trace
            .iter()
            .fold((0.0_f64, 0.0_f64), |(a, b), t| (a.min(t[3]), b.max(t[3])));
        let pad = 0.08 * (hi - lo).max(0.1);
        let r = match cmp.correlation {
            Ok(c) => format!("{:.3}", c.r),
            Err(_) => "undefined".into(),
        };
        let caption = format!(
            "{title} — time delta (sim − log), r = {r}, RMSE {:.2} m/s",
            cmp.speed_rmse_mps
        );
        let mut chart = ChartBuilder::on(root)
            .caption(caption, font(TITLE_PX))
            .margin(24)
            .x_label_area_size(70)
            .y_label_area_size(90)
            .build_cartesian_2d(d0..d1, (lo - pad)..(hi + pad))
            .map_err(err)?;
        super::mesh(&mut chart, "Distance [m]", "Time delta [s]")?;
        // The sectors the trace reaches; one begun before its first sample is named at
        // the left edge.
        let inside: Vec<(f64, String)> = sectors
            .iter()
            .filter(|(x, _)| *x <= d1)
            .map(|(x, name)| (x.max(d0), name.clone()))
            .collect();
        super::sector_lines(&mut chart, &inside, d0, (lo - pad, hi + pad))?;
        chart
            .draw_series([PathElement::new(
                vec![(d0, 0.0), (d1, 0.0)],
                BLACK.stroke_width(1),
            )])
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                trace.iter().map(|t| (t[0], t[3])),
                LINE.stroke_width(2),
            ))
            .map_err(err)?;
        Ok(())
    })
}
