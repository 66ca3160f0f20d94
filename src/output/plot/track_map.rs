//! The track drawn in metres at equal scale: coloured by speed from red (slowest) to green
//! (fastest) with a colour bar (thesis §2.7.2, fig. 3-11), or by segment with the apexes
//! marked (thesis fig. 2-9).

use super::{
    err, font, legend, render_on, speed_colour, Area, AXIS_PX, PALETTE, SIZE_PX, TICK_PX, TITLE_PX,
};
use crate::error::Result;
use crate::lap::Lap;
use crate::track::Track;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

const TITLE_AREA_PX: u32 = 56;
const MARGIN_PX: u32 = 24;
const X_LABELS_PX: u32 = 70;
const Y_LABELS_PX: u32 = 100;
const TRACK_WIDTH_PX: u32 = 6;

/// x and y ranges, padded so that one metre is as many pixels in x as in y on a plot
/// area of `w` × `h` px.
fn equal_ranges(track: &Track, w: u32, h: u32) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let (x0, x1, y0, y1) = bounds(track);
    let pad = 0.05 * (x1 - x0).max(y1 - y0).max(1.0);
    let (mut dx, mut dy) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let aspect = w as f64 / h as f64;
    if dx / dy < aspect {
        dx = dy * aspect;
    } else {
        dy = dx / aspect;
    }
    (cx - dx / 2.0..cx + dx / 2.0, cy - dy / 2.0..cy + dy / 2.0)
}

/// Bounding box of the track's points: (x0, x1, y0, y1), m.
fn bounds(track: &Track) -> (f64, f64, f64, f64) {
    std::iter::once(track.start)
        .chain(track.elements.iter().map(|e| e.end))
        .fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(x0, x1, y0, y1), p| (x0.min(p.x), x1.max(p.x), y0.min(p.y), y1.max(p.y)),
        )
}

/// Canvas width for a map of `track` at the plots' height, px: as wide as the track at
/// equal scale needs (plus `extra_px` beside the map, and room for the title), so a
/// square course does not leave a third of a wide canvas empty; at most [`SIZE_PX`]'s.
fn fitted_width(track: &Track, extra_px: u32, title: &str) -> u32 {
    let (x0, x1, y0, y1) = bounds(track);
    let span = (x1 - x0).max(y1 - y0).max(1.0);
    let (dx, dy) = (x1 - x0 + 0.1 * span, y1 - y0 + 0.1 * span);
    let plot_h = SIZE_PX.1 - (2 * MARGIN_PX + TITLE_AREA_PX + X_LABELS_PX);
    let plot_w = (plot_h as f64 * dx / dy).ceil() as u32;
    let title_px = title.chars().count() as u32 * TITLE_PX * 6 / 10 + 2 * MARGIN_PX;
    (plot_w + 2 * MARGIN_PX + Y_LABELS_PX + extra_px)
        .max(title_px)
        .clamp(SIZE_PX.1, SIZE_PX.0)
}

/// Draw on a white canvas `w` px wide and the plots' height.
fn render_map(w: u32, draw: impl FnOnce(&Area) -> Result<(), String>) -> Result<Vec<u8>> {
    let h = SIZE_PX.1;
    render_on(w, h, vec![255u8; (w * h * 3) as usize], draw)
}

/// Arrowheads along the line, one about every tenth of its length (none at the very
/// start, where the start mark is), pointing the way the car drives.
fn direction_arrows(chart: &mut MapChart, track: &Track) -> Result<(), String> {
    let n = track.elements.len();
    if n < 20 {
        return Ok(());
    }
    let (xr, _) = (chart.x_range(), chart.y_range());
    let plot_w = chart.plotting_area().dim_in_pixel().0.max(1) as f64;
    let m_per_px = (xr.end - xr.start) / plot_w;
    let size_m = 14.0 * m_per_px;
    let arrows = (1..10).map(|k| {
        let e = k * n / 10;
        let (a, b) = (track.element_start(e), track.elements[e].end);
        let d = (b - a) / (b - a).norm().max(1e-12);
        let normal = nalgebra::Vector2::new(-d.y, d.x);
        let tip = b + d * size_m;
        let left = b - d * (0.3 * size_m) + normal * (0.6 * size_m);
        let right = b - d * (0.3 * size_m) - normal * (0.6 * size_m);
        Polygon::new(
            vec![(tip.x, tip.y), (left.x, left.y), (right.x, right.y)],
            BLACK.filled(),
        )
    });
    chart.draw_series(arrows).map_err(err)?;
    Ok(())
}

type MapChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A chart on `area` under a title, with equal axis scale and metre labels.
fn map_chart<'a, 'b>(
    area: &'a Area<'b>,
    track: &Track,
    caption: &str,
) -> Result<MapChart<'a, 'b>, String> {
    let (w, h) = area.dim_in_pixel();
    let top = MARGIN_PX + TITLE_AREA_PX;
    let plot_w = w.saturating_sub(2 * MARGIN_PX + Y_LABELS_PX).max(1);
    let plot_h = h.saturating_sub(top + MARGIN_PX + X_LABELS_PX).max(1);
    let (xr, yr) = equal_ranges(track, plot_w, plot_h);
    if !caption.is_empty() {
        draw_title(area, caption)?;
    }
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN_PX)
        .margin_top(top)
        .x_label_area_size(X_LABELS_PX)
        .y_label_area_size(Y_LABELS_PX)
        .build_cartesian_2d(xr, yr)
        .map_err(err)?;
    super::mesh(&mut chart, "x [m]", "y [m]")?;
    Ok(chart)
}

fn element_line(track: &Track, e: usize, colour: RGBColor) -> PathElement<(f64, f64)> {
    let (a, b) = (track.element_start(e), track.elements[e].end);
    PathElement::new(
        vec![(a.x, a.y), (b.x, b.y)],
        colour.stroke_width(TRACK_WIDTH_PX),
    )
}

/// A title centred at the top of `area`, smaller where it would not fit.
fn draw_title(area: &Area, caption: &str) -> Result<(), String> {
    let w = area.dim_in_pixel().0;
    let px = super::title_px(area, caption, w);
    let style = font(px).pos(Pos::new(HPos::Center, VPos::Top));
    area.draw_text(caption, &style, ((w / 2) as i32, MARGIN_PX as i32))
        .map_err(err)
}

/// Room a start or finish label needs beside its mark, px.
const LABEL_ROOM_PX: i32 = 140;
/// Marks closer than this share one label, px.
const SHARED_LABEL_PX: i32 = 40;

/// A label beside a mark: its text and which side of the mark it is on.
#[derive(Debug, Clone, PartialEq)]
struct Label {
    text: &'static str,
    /// True for the right of the mark (where there is room), false for the left.
    right: bool,
}

/// The labels of the start (at `start_px`) and of the finish of an open track (at
/// `finish_px`) on a plot spanning `plot_x_px`: each on the right of its mark unless that
/// would run past the plot's right edge; one "start / finish" where the finish is at the
/// start (laps of a circuit driven as one run), not two labels over each other.
fn end_labels(
    start_px: (i32, i32),
    finish_px: Option<(i32, i32)>,
    plot_x_px: std::ops::Range<i32>,
) -> (Label, Option<Label>) {
    let right = |x: i32| x + LABEL_ROOM_PX <= plot_x_px.end;
    let near = |(ax, ay): (i32, i32), (bx, by): (i32, i32)| {
        (ax - bx).abs() < SHARED_LABEL_PX && (ay - by).abs() < SHARED_LABEL_PX
    };
    match finish_px {
        Some(f) if near(start_px, f) => (
            Label {
                text: "start / finish",
                right: start_px.0 + 2 * LABEL_ROOM_PX <= plot_x_px.end,
            },
            None,
        ),
        Some(f) => (
            Label {
                text: "start",
                right: right(start_px.0),
            },
            Some(Label {
                text: "finish",
                right: right(f.0),
            }),
        ),
        None => (
            Label {
                text: "start",
                right: right(start_px.0),
            },
            None,
        ),
    }
}

/// `label` beside the mark at `at`, above it (`vpos` Bottom) or below it (Top).
fn draw_label(
    chart: &mut MapChart,
    label: &Label,
    at: (f64, f64),
    vpos: VPos,
) -> Result<(), String> {
    let (text, hpos) = if label.right {
        (format!("  {}", label.text), HPos::Left)
    } else {
        (format!("{}  ", label.text), HPos::Right)
    };
    let style = font(AXIS_PX).pos(Pos::new(hpos, vpos));
    chart
        .draw_series([Text::new(text, at, style)])
        .map_err(err)?;
    Ok(())
}

/// The start: a black ring and a label; on an open track, the finish too (a square).
fn mark_start(chart: &mut MapChart, track: &Track) -> Result<(), String> {
    let s = (track.start.x, track.start.y);
    chart
        .draw_series([Circle::new(s, 11, BLACK.stroke_width(3))])
        .map_err(err)?;
    let end = match track.closed {
        true => None,
        false => track.elements.last().map(|e| (e.end.x, e.end.y)),
    };
    if let Some(end) = end {
        chart
            .draw_series([
                EmptyElement::at(end) + Rectangle::new([(-8, -8), (8, 8)], BLACK.filled())
            ])
            .map_err(err)?;
    }
    let (start_label, finish_label) = end_labels(
        chart.backend_coord(&s),
        end.map(|p| chart.backend_coord(&p)),
        chart.plotting_area().get_pixel_range().0,
    );
    draw_label(chart, &start_label, s, VPos::Bottom)?;
    if let (Some(label), Some(end)) = (finish_label, end) {
        draw_label(chart, &label, end, VPos::Top)?;
    }
    Ok(())
}

/// The sector lines across the track, each named beside it (`S2`, `S3`, …: the first
/// starts at the start mark); nothing on a track of one sector.
fn mark_sectors(chart: &mut MapChart, track: &Track) -> Result<(), String> {
    let starts = track.sector_starts_m();
    if starts.len() < 2 {
        return Ok(());
    }
    let xr = chart.x_range();
    let plot_w = chart.plotting_area().dim_in_pixel().0.max(1) as f64;
    let half_m = 16.0 * (xr.end - xr.start) / plot_w;
    let mut first = 0;
    for (sector, _) in starts.iter().skip(1) {
        let Some(e) =
            (first..track.elements.len()).find(|&e| track.elements[e].road.sector == *sector)
        else {
            continue;
        };
        first = e;
        let (a, b) = (track.element_start(e), track.elements[e].end);
        let d = (b - a) / (b - a).norm().max(1e-12);
        let n = nalgebra::Vector2::new(-d.y, d.x) * half_m;
        let (p, q) = (a + n, a - n);
        chart
            .draw_series([PathElement::new(
                vec![(p.x, p.y), (q.x, q.y)],
                super::SECTOR.stroke_width(4),
            )])
            .map_err(err)?;
        // The name beyond the line's left end, clear of the track.
        let style = font(AXIS_PX)
            .color(&super::SECTOR)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let t = a + n * 2.2;
        chart
            .draw_series([Text::new(format!("S{}", sector + 1), (t.x, t.y), style)])
            .map_err(err)?;
    }
    Ok(())
}

/// The highest and lowest points of a track with height, each marked (a triangle up,
/// one down) and labelled with its height above the start.
fn mark_heights(chart: &mut MapChart, track: &Track) -> Result<(), String> {
    if !track.has_height() {
        return Ok(());
    }
    let by_z = |a: &&crate::track::Element, b: &&crate::track::Element| {
        a.road.z_end_m.total_cmp(&b.road.z_end_m)
    };
    let (Some(hi), Some(lo)) = (
        track.elements.iter().max_by(by_z),
        track.elements.iter().min_by(by_z),
    ) else {
        return Ok(());
    };
    let plot_x = chart.plotting_area().get_pixel_range().0;
    for (e, up) in [(hi, true), (lo, false)] {
        // A high or low point at the start's own height is the start mark's.
        if e.road.z_end_m.abs() < 0.05 {
            continue;
        }
        let at = (e.end.x, e.end.y);
        let tri = if up {
            vec![(0, -12), (-10, 8), (10, 8)]
        } else {
            vec![(0, 12), (-10, -8), (10, -8)]
        };
        // The label above a high point, below a low one, on the side with room.
        let right = chart.backend_coord(&at).0 + LABEL_ROOM_PX <= plot_x.end;
        let hpos = if right { HPos::Left } else { HPos::Right };
        let vpos = if up { VPos::Bottom } else { VPos::Top };
        let offset = (if right { 12 } else { -12 }, if up { -12 } else { 12 });
        let style = font(TICK_PX).pos(Pos::new(hpos, vpos));
        let text = format!(
            "{} {:+.1} m",
            if up { "high" } else { "low" },
            e.road.z_end_m
        );
        chart
            .draw_series([EmptyElement::at(at)
                + Polygon::new(tri, BLACK.filled())
                + Text::new(text, offset, style)])
            .map_err(err)?;
    }
    Ok(())
}

/// The track coloured by average speed per element, with a colour bar in m/s; titled
/// "`title` — speed on track, `timing`" (see [`super::all`]). The sector lines are
/// drawn across it, and on a track with height its climb is in the title and its highest
/// and lowest points are marked.
pub fn track_speed_png(lap: &Lap, track: &Track, title: &str, timing: &str) -> Result<Vec<u8>> {
    let climb = match track.has_height() {
        true => format!(", climb {:.1} m", track.road_summary().climb_m),
        false => String::new(),
    };
    let caption = format!("{title} — speed on track, {timing}{climb}");
    let w = fitted_width(track, BAR_PX, &caption);
    render_map(w, |root| {
        let (map, bar) = root.split_horizontally(w - BAR_PX);
        let lo = lap.summary.min_speed_mps;
        let hi = lap.elements.iter().map(|r| r.v_ave_mps).fold(lo, f64::max);
        draw_title(root, &caption)?;
        let mut chart = map_chart(&map, track, "")?;
        chart
            .draw_series(
                lap.elements
                    .iter()
                    .map(|r| element_line(track, r.element, speed_colour(r.v_ave_mps, lo, hi))),
            )
            .map_err(err)?;
        direction_arrows(&mut chart, track)?;
        mark_sectors(&mut chart, track)?;
        mark_heights(&mut chart, track)?;
        mark_start(&mut chart, track)?;
        colour_bar(&bar, lo, hi)
    })
}

/// Width of the speed plot's colour bar, px.
pub(super) const BAR_PX: u32 = 160;

pub(super) fn colour_bar(area: &Area, lo: f64, hi: f64) -> Result<(), String> {
    let hi = if hi > lo { hi } else { lo + 1.0 };
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN_PX)
        .margin_top(MARGIN_PX + 50)
        .x_label_area_size(X_LABELS_PX)
        .y_label_area_size(0)
        .right_y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(err)?
        .set_secondary_coord(0.0..1.0, lo..hi);
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .disable_y_axis()
        .x_labels(0)
        .y_labels(0)
        .draw()
        .map_err(err)?;
    chart
        .configure_secondary_axes()
        .set_tick_mark_size(LabelAreaPosition::Right, 10)
        .y_desc("Speed [m/s]")
        .axis_desc_style(font(AXIS_PX))
        .label_style(font(TICK_PX))
        .x_label_formatter(&super::tick)
        .y_label_formatter(&super::tick)
        .draw()
        .map_err(err)?;
    let steps = 200;
    let dv = (hi - lo) / steps as f64;
    chart
        .draw_series((0..steps).map(|i| {
            let v = lo + i as f64 * dv;
            Rectangle::new(
                [(0.0, v), (1.0, v + dv * 1.01)],
                speed_colour(v + 0.5 * dv, lo, hi).filled(),
            )
        }))
        .map_err(err)?;
    Ok(())
}

/// The track with each segment in its own colour and each apex marked.
pub fn segments_png(lap: &Lap, track: &Track, title: &str) -> Result<Vec<u8>> {
    let apexes = lap.segments.iter().filter(|s| s.apex.is_some()).count();
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "es" });
    let caption = format!(
        "{title} — {} segment{}, {}",
        lap.segments.len(),
        if lap.segments.len() == 1 { "" } else { "s" },
        plural(apexes, "apex")
    );
    render_map(fitted_width(track, 0, &caption), |root| {
        let mut chart = map_chart(root, track, &caption)?;
        for (i, seg) in lap.segments.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            chart
                .draw_series(seg.elements().map(|e| element_line(track, e, colour)))
                .map_err(err)?;
        }
        let marks = lap.segments.iter().filter_map(|s| s.apex).map(|a| {
            let p = track.elements[a].end;
            Cross::new((p.x, p.y), 9, BLACK.stroke_width(3))
        });
        chart
            .draw_series(marks)
            .map_err(err)?
            .label("apex")
            .legend(|(x, y)| Cross::new((x + 10, y), 9, BLACK.stroke_width(3)));
        // Each segment's number (its `segment` in velocity.csv) beside its middle.
        let numbers = lap.segments.iter().enumerate().map(|(i, seg)| {
            let r = seg.elements();
            let mid = (r.start() + r.end()) / 2;
            let p = track.elements[mid].end;
            let style = font(TICK_PX).pos(Pos::new(HPos::Left, VPos::Bottom));
            Text::new(format!(" {i}"), (p.x, p.y), style)
        });
        chart.draw_series(numbers).map_err(err)?;
        direction_arrows(&mut chart, track)?;
        mark_start(&mut chart, track)?;
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_finish_at_the_plot_edge_is_labelled_on_its_left() {
        // The acceleration straight: start at the left, finish at the right edge.
        let (start, finish) = end_labels((130, 450), Some((1500, 450)), 120..1560);
        assert!(start.right && start.text == "start");
        let finish = finish.expect("an open track has a finish label");
        assert!(!finish.right && finish.text == "finish");
        // With room on the right, the label goes there.
        let (_, finish) = end_labels((130, 450), Some((900, 450)), 120..1560);
        assert!(finish.unwrap().right);
    }

    #[test]
    fn a_finish_at_the_start_shares_one_label() {
        // Laps of a circuit as one open run end where they start.
        let (start, finish) = end_labels((800, 380), Some((803, 378)), 120..1300);
        assert_eq!(start.text, "start / finish");
        assert_eq!(finish, None);
        // A closed track has no finish at all.
        let (start, finish) = end_labels((800, 380), None, 120..1300);
        assert_eq!((start.text, finish), ("start", None));
    }
}
