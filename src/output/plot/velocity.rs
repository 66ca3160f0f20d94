//! Speed against distance, time or element number (thesis §2.7.1, fig. 3-2 to 3-9), with
//! the segment boundaries and the apexes marked, and the sector lines where the lap has
//! more than one sector.

use super::{err, font, legend, render, Area, APEX, BOUNDARY, LINE, LOGGED};
use crate::error::Result;
use crate::lap::Lap;
use crate::logged::SpeedLog;
use plotters::prelude::*;

/// What the horizontal axis shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VelocityAxis {
    /// Distance from the start, m.
    Distance,
    /// Time from the start, s.
    Time,
    /// Element number.
    Element,
}

impl VelocityAxis {
    fn label(self) -> &'static str {
        match self {
            VelocityAxis::Distance => "Distance [m]",
            VelocityAxis::Time => "Time [s]",
            VelocityAxis::Element => "Element",
        }
    }

    /// Where node `i` (the start of element `i`, or the end of the lap) lies on the axis.
    pub(super) fn node(self, lap: &Lap, i: usize) -> f64 {
        let before = |get: fn(&crate::lap::ElementResult) -> f64| {
            if i == 0 {
                0.0
            } else {
                get(&lap.elements[i - 1])
            }
        };
        match self {
            VelocityAxis::Distance => before(|r| r.distance_m),
            VelocityAxis::Time => before(|r| r.time_s),
            VelocityAxis::Element => i as f64,
        }
    }

    /// Where the middle of element `i` lies on the axis.
    fn middle(self, lap: &Lap, i: usize) -> f64 {
        0.5 * (self.node(lap, i) + self.node(lap, i + 1))
    }
}

/// A velocity plot of `lap`, titled "`title` — `timing`" (`title` names car and track,
/// `timing` what time the lap stands for: [`super::lap_timing`] for a lap); a logged
/// speed, if given, is drawn beside the simulated one (thesis fig. 3-10).
pub fn velocity_png(
    lap: &Lap,
    title: &str,
    timing: &str,
    axis: VelocityAxis,
    log: Option<&SpeedLog>,
) -> Result<Vec<u8>> {
    let caption = format!("{title} — {timing}");
    render(|root| draw(root, lap, &caption, axis, log))
}

/// Where a logged sample at `distance_m` / `time_s` lies on the axis.
fn log_x(axis: VelocityAxis, lap: &Lap, distance_m: f64, time_s: f64) -> f64 {
    match axis {
        VelocityAxis::Distance => distance_m,
        VelocityAxis::Time => time_s,
        VelocityAxis::Element => {
            // Fractional element number by the elements' end distances.
            let i = lap.elements.partition_point(|r| r.distance_m < distance_m);
            let end = |i: usize| {
                if i == 0 {
                    0.0
                } else {
                    lap.elements[i - 1].distance_m
                }
            };
            match lap.elements.get(i) {
                Some(r) => i as f64 + (distance_m - end(i)) / (r.distance_m - end(i)).max(1e-12),
                None => lap.elements.len() as f64,
            }
        }
    }
}

fn draw(
    root: &Area,
    lap: &Lap,
    caption: &str,
    axis: VelocityAxis,
    log: Option<&SpeedLog>,
) -> Result<(), String> {
    let n = lap.elements.len();
    let log_x_max = log.map_or(0.0, |l| {
        let last = l.len().saturating_sub(1);
        if l.is_empty() {
            0.0
        } else {
            log_x(axis, lap, l.distance_m[last], l.time_s[last])
        }
    });
    let x_max = axis.node(lap, n).max(log_x_max).max(1e-9);
    let log_v_max = log.map_or(0.0, |l| l.speed_mps.iter().copied().fold(0.0, f64::max));
    let v_max = lap.summary.max_speed_mps.max(log_v_max).max(1.0) * 1.08;
    let title_px = super::title_px(root, caption, root.dim_in_pixel().0);
    let mut chart = ChartBuilder::on(root)
        .caption(caption, font(title_px))
        .margin(24)
        .x_label_area_size(70)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..x_max, 0.0..v_max)
        .map_err(err)?;
    super::mesh(&mut chart, axis.label(), "Speed [m/s]")?;
    let boundaries = lap.segments.iter().skip(1).map(|s| {
        let x = axis.node(lap, s.first);
        PathElement::new(vec![(x, 0.0), (x, v_max)], BOUNDARY.stroke_width(1))
    });
    chart
        .draw_series(boundaries)
        .map_err(err)?
        .label("segment boundary")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BOUNDARY.stroke_width(2)));
    let sectors: Vec<(f64, String)> = super::sector_nodes(lap)
        .into_iter()
        .map(|(i, name)| (axis.node(lap, i), name))
        .collect();
    super::sector_lines(&mut chart, &sectors, 0.0, (0.0, v_max))?;
    let speed: Vec<(f64, f64)> = std::iter::once((0.0, lap.elements[0].v_in_mps))
        .chain(
            lap.elements
                .iter()
                .enumerate()
                .map(|(i, r)| (axis.node(lap, i + 1), r.v_out_mps)),
        )
        .collect();
    chart
        .draw_series(LineSeries::new(speed, LINE.stroke_width(2)))
        .map_err(err)?
        .label("speed")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], LINE.stroke_width(2)));
    if let Some(log) = log {
        let points: Vec<(f64, f64)> = (0..log.len())
            .map(|i| {
                (
                    log_x(axis, lap, log.distance_m[i], log.time_s[i]),
                    log.speed_mps[i],
                )
            })
            .filter(|&(x, _)| x <= x_max)
            .collect();
        chart
            .draw_series(LineSeries::new(points, LOGGED.stroke_width(2)))
            .map_err(err)?
            .label("logged")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], LOGGED.stroke_width(2)));
    }
    let apexes = lap.segments.iter().filter_map(|s| s.apex).map(|a| {
        Circle::new(
            (axis.middle(lap, a), lap.elements[a].v_ave_mps),
            7,
            APEX.filled(),
        )
    });
    chart
        .draw_series(apexes)
        .map_err(err)?
        .label("apex")
        .legend(|(x, y)| Circle::new((x + 12, y), 7, APEX.filled()));
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    Ok(())
}
