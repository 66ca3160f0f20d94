//! Plots (thesis §2.7): the figures a team reads a lap by, as PNG bytes.
//!
//! Pure formatting at the output edge: each function takes the solved [`Lap`] and the
//! [`Track`] and returns encoded PNG bytes; [`crate::output::write_files`] writes them.
//! Text is drawn with DejaVu Sans embedded in the binary (no system font library; its
//! licence is `DejaVu-LICENSE.txt` beside this file). Shared sizes, colours and fonts
//! live here.

mod delta;
mod elevation;
mod energy;
mod gg;
mod import;
mod track_map;
mod velocity;

pub use delta::delta_png;
pub use elevation::elevation_png;
pub use energy::{endurance_energy_png, EnergyRun};
pub use gg::{gg_png, ggv_png};
pub use import::{points_overlay_png, smoothing_png};
pub use track_map::{segments_png, track_speed_png};
pub use velocity::{velocity_png, VelocityAxis};

use crate::error::{Error, Result};
use crate::lap::Lap;
use crate::logged::SpeedLog;
use crate::track::Track;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;

/// Image size of every plot, px: reads on a laptop and in a report.
pub const SIZE_PX: (u32, u32) = (1600, 900);
/// Font family registered for all text.
const FONT: &str = "sans-serif";
/// Title, axis-description and tick-label font sizes, px.
const TITLE_PX: u32 = 34;
const AXIS_PX: u32 = 26;
const TICK_PX: u32 = 21;
/// The speed line, and markers of apexes and segment boundaries.
const LINE: RGBColor = RGBColor(31, 90, 180);
const APEX: RGBColor = RGBColor(200, 30, 30);
const BOUNDARY: RGBColor = RGBColor(170, 170, 170);
/// Ten distinguishable colours for segments, cycled.
pub(super) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
/// A logged speed beside the simulated one.
const LOGGED: RGBColor = RGBColor(240, 140, 0);
/// Sector lines and their names.
pub(super) const SECTOR: RGBColor = RGBColor(120, 50, 160);

/// The plots of a run: (file name, PNG bytes), in a fixed order (`elevation.png` last,
/// only for a track with height); a logged speed, where known, is overlaid on the
/// velocity plots. `title` names car and course; `timing`
/// says what time the plotted lap stands for, after the title of the velocity and speed
/// plots: [`lap_timing`] for a lap, or what an event scores and which part of its run
/// is shown (an acceleration run is timed from the line, not from staging).
pub fn all(
    lap: &Lap,
    track: &Track,
    title: &str,
    timing: &str,
    log: Option<&SpeedLog>,
) -> Result<Vec<(&'static str, Vec<u8>)>> {
    let velocity = |axis| velocity_png(lap, title, timing, axis, log);
    let mut files = vec![
        ("velocity_distance.png", velocity(VelocityAxis::Distance)?),
        ("velocity_time.png", velocity(VelocityAxis::Time)?),
        ("velocity_element.png", velocity(VelocityAxis::Element)?),
        (
            "track_speed.png",
            track_speed_png(lap, track, title, timing)?,
        ),
        ("segments.png", segments_png(lap, track, title)?),
    ];
    // Height and speed along the lap, for a track that is not level (none for a flat one:
    // the default run stays as fast as it was).
    if track.has_height() {
        files.push(("elevation.png", elevation_png(lap, title, timing)?));
    }
    Ok(files)
}

/// Where each sector of `lap` begins, as (node index: the start of that element, name
/// `S1`, `S2`, …); empty for a lap of one sector (no lines are drawn for it).
pub fn sector_nodes(lap: &Lap) -> Vec<(usize, String)> {
    let mut out: Vec<(usize, String)> = Vec::new();
    for (i, r) in lap.elements.iter().enumerate() {
        if i == 0 || lap.elements[i - 1].sector != r.sector {
            out.push((i, format!("S{}", r.sector + 1)));
        }
    }
    if out.len() < 2 {
        out.clear();
    }
    out
}

/// Where each sector of `lap` begins on the distance axis, m, with its name; empty for a
/// lap of one sector.
pub fn sector_starts_m(lap: &Lap) -> Vec<(f64, String)> {
    sector_nodes(lap)
        .into_iter()
        .map(|(i, name)| (VelocityAxis::Distance.node(lap, i), name))
        .collect()
}

/// The sector lines of a chart: a vertical line at each `x` from `y0` to `y1` (none at
/// the chart's left edge, `x_min`), its name beside its top, and one legend entry.
fn sector_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    marks: &[(f64, String)],
    x_min: f64,
    (y0, y1): (f64, f64),
) -> Result<(), String> {
    if marks.is_empty() {
        return Ok(());
    }
    let lines = marks
        .iter()
        .filter(|(x, _)| *x > x_min)
        .map(|(x, _)| PathElement::new(vec![(*x, y0), (*x, y1)], SECTOR.stroke_width(2)));
    chart
        .draw_series(lines)
        .map_err(err)?
        .label("sector line")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], SECTOR.stroke_width(2)));
    let style = font(TICK_PX)
        .color(&SECTOR)
        .pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Left,
            plotters::style::text_anchor::VPos::Top,
        ));
    let names = marks
        .iter()
        .map(|(x, name)| Text::new(format!(" {name}"), (*x, y1), style.clone()));
    chart.draw_series(names).map_err(err)?;
    Ok(())
}

/// The timing phrase of a plotted lap that is the whole of what is timed: `lap 49.045 s`.
pub fn lap_timing(lap: &Lap) -> String {
    format!("lap {:.3} s", lap.summary.lap_time_s)
}

/// Room kept clear beside a title at each side of the image, px (the plots' margin).
const TITLE_SIDE_PX: u32 = 24;

/// The title font size at which `caption` fits `width_px` (less a margin each side): the
/// usual size, or smaller for a long caption, so that no title is cut at the edges.
fn title_px(area: &Area, caption: &str, width_px: u32) -> u32 {
    let room = width_px.saturating_sub(2 * TITLE_SIDE_PX) as f64;
    let at_full = area
        .estimate_text_size(caption, &font(TITLE_PX))
        .map_or(0, |(w, _)| w) as f64;
    if at_full <= room || at_full <= 0.0 {
        TITLE_PX
    } else {
        ((TITLE_PX as f64 * room / at_full).floor() as u32).max(TICK_PX)
    }
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is valid: a failure here is a build defect, caught by tests.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

fn font(px: u32) -> TextStyle<'static> {
    (FONT, px).into_font().into()
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Draw with `draw` on a white canvas of [`SIZE_PX`] and encode it as PNG.
fn render(draw: impl FnOnce(&Area) -> Result<(), String>) -> Result<Vec<u8>> {
    let (w, h) = SIZE_PX;
    render_on(w, h, vec![255u8; (w * h * 3) as usize], draw)
}

/// Draw with `draw` over `buf` (RGB8, `w` × `h`) and encode it as PNG.
fn render_on(
    w: u32,
    h: u32,
    mut buf: Vec<u8>,
    draw: impl FnOnce(&Area) -> Result<(), String>,
) -> Result<Vec<u8>> {
    register_font();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root).map_err(|message| Error::Internal {
            message: format!("plotting: {message}"),
        })?;
        root.present().map_err(|e| Error::Internal {
            message: format!("plotting: {e}"),
        })?;
    }
    let image = image::RgbImage::from_raw(w, h, buf).ok_or_else(|| Error::Internal {
        message: "plot buffer size".into(),
    })?;
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| Error::Internal {
            message: format!("PNG encoding: {e}"),
        })?;
    Ok(png)
}

/// The legend box of a chart, in one style for every plot.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(font(TICK_PX))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}

/// The grid, axis descriptions and tick labels of a chart, in one style for every plot.
fn mesh<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    x_desc: impl Into<String>,
    y_desc: impl Into<String>,
) -> Result<(), String> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .axis_desc_style(font(AXIS_PX))
        .label_style(font(TICK_PX))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(err)
}

/// A tick label: whole numbers without decimals (element 200, 100 m), tenths with one,
/// others with two (a time delta's 0.05 s steps are not all labelled 0.1).
fn tick(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else if (10.0 * v - (10.0 * v).round()).abs() < 1e-9 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// Turn any plotters error into text.
fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Colour of a speed between `lo` (red) and `hi` (green), through yellow.
pub fn speed_colour(v: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let (r, g) = if t < 0.5 {
        (1.0, 2.0 * t)
    } else {
        (2.0 * (1.0 - t), 1.0)
    };
    RGBColor((215.0 * r) as u8 + 20, (175.0 * g) as u8 + 20, 30)
}
