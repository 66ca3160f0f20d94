//! Plots of a track import (`lapsim track`): the extracted centre line over the original
//! course map (thesis fig. 2-4), and the line under several smoothing widths, zoomed on
//! its tightest section, with the radius trace of each (thesis fig. 2-6, §2.6.2), so the
//! user can choose a width.

use super::{
    err, font, legend, render, render_on, Area, AXIS_PX, LINE, PALETTE, TICK_PX, TITLE_PX,
};
use crate::error::Result;
use crate::input::tracks::{Loaded, MapImage};
use crate::track::source::{build, Built, Processing, Smoothing};
use crate::track::Track;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Height of the title band above the map, px.
const BAND_PX: u32 = 64;
/// Largest overlay side, px.
const MAX_SIDE_PX: f64 = 1600.0;
/// Half-width of the zoom window of the smoothing plot, m.
const ZOOM_M: f64 = 25.0;
/// Radii above this are clipped in the radius trace, m.
const RADIUS_CLIP_M: f64 = 100.0;
/// One colour per smoothing width: grey for none, then the segment palette.
const WIDTHS: [RGBColor; 5] = [
    RGBColor(150, 150, 150),
    PALETTE[0],
    PALETTE[2],
    PALETTE[3],
    PALETTE[4],
];

/// The extracted, smoothed centre line drawn over the (lightened) course map.
pub fn points_overlay_png(map: &MapImage, built: &Built) -> Result<Vec<u8>> {
    let f = (MAX_SIDE_PX / map.width.max(map.height) as f64).clamp(1e-6, 1.0);
    let w = ((map.width as f64 * f).round() as u32).max(1000);
    let f = w as f64 / map.width as f64;
    let img_h = ((map.height as f64 * f).round() as u32).max(1);
    let h = img_h + BAND_PX;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    downscale_into(map, f, &mut buf[(w * BAND_PX * 3) as usize..], w, img_h);
    let track = &built.track;
    let to_canvas = |p: nalgebra::Point2<f64>| {
        let q = map.to_px(p);
        (
            (q.x * f).round() as i32,
            (q.y * f).round() as i32 + BAND_PX as i32,
        )
    };
    let line: Vec<(i32, i32)> = built.points_m.iter().map(|&p| to_canvas(p)).collect();
    let title = format!(
        "{}: extracted centre line, {:.0} m, {} ({} points from the image)",
        track.name,
        track.length_m(),
        if track.closed { "closed" } else { "open" },
        map.points_px.len()
    );
    render_on(w, h, buf, |root| {
        let style = font(TITLE_PX.min(28)).pos(Pos::new(HPos::Left, VPos::Center));
        root.draw_text(&title, &style, (16, (BAND_PX / 2) as i32))
            .map_err(err)?;
        let mut path = line.clone();
        if track.closed {
            path.extend(line.first().copied());
        }
        root.draw(&PathElement::new(path, LINE.stroke_width(3)))
            .map_err(err)?;
        let start = to_canvas(track.start);
        root.draw(&Circle::new(
            start,
            10,
            RGBColor(0, 150, 60).stroke_width(4),
        ))
        .map_err(err)?;
        // Direction: the first 80 px of the line from the start, thick, with a head.
        let green = RGBColor(0, 150, 60);
        let mut lead = vec![start];
        let mut run = 0.0;
        for w in line.windows(2) {
            run += (((w[1].0 - w[0].0).pow(2) + (w[1].1 - w[0].1).pow(2)) as f64).sqrt();
            lead.push(w[1]);
            if run >= 80.0 {
                break;
            }
        }
        if lead.len() >= 3 {
            root.draw(&PathElement::new(lead.clone(), green.stroke_width(7)))
                .map_err(err)?;
            let tip = lead[lead.len() - 1];
            let back = lead[lead.len().saturating_sub(4)];
            let (dx, dy) = ((tip.0 - back.0) as f64, (tip.1 - back.1) as f64);
            let l = dx.hypot(dy).max(1e-9);
            let (ux, uy) = (dx / l, dy / l);
            let head = [
                (tip.0 + (14.0 * ux) as i32, tip.1 + (14.0 * uy) as i32),
                (tip.0 + (-10.0 * uy) as i32, tip.1 + (10.0 * ux) as i32),
                (tip.0 + (10.0 * uy) as i32, tip.1 + (-10.0 * ux) as i32),
            ];
            root.draw(&Polygon::new(head.to_vec(), green.filled()))
                .map_err(err)?;
        }
        let label = font(AXIS_PX).pos(Pos::new(HPos::Left, VPos::Bottom));
        root.draw_text("start", &label, (start.0 + 14, start.1 - 10))
            .map_err(err)?;
        if !track.closed {
            if let Some(&end) = line.last() {
                root.draw(&Rectangle::new(
                    [(end.0 - 7, end.1 - 7), (end.0 + 7, end.1 + 7)],
                    BLACK.filled(),
                ))
                .map_err(err)?;
                root.draw_text("finish", &label, (end.0 + 12, end.1 - 8))
                    .map_err(err)?;
            }
        }
        Ok(())
    })
}

/// Area-average `map` by factor `f` into the RGB buffer `out` (`w` × `h`), lightened
/// halfway to white so the drawn line stands out; transparent pixels are white.
fn downscale_into(map: &MapImage, f: f64, out: &mut [u8], w: u32, h: u32) {
    let inv = 1.0 / f;
    for oy in 0..h as usize {
        let y0 = (oy as f64 * inv) as usize;
        let y1 = (((oy + 1) as f64 * inv).ceil() as usize).clamp(y0 + 1, map.height);
        for ox in 0..w as usize {
            let x0 = (ox as f64 * inv) as usize;
            let x1 = (((ox + 1) as f64 * inv).ceil() as usize).clamp(x0 + 1, map.width);
            let (mut sum, mut n) = ([0u32; 3], 0u32);
            for y in y0.min(map.height - 1)..y1 {
                for x in x0.min(map.width - 1)..x1 {
                    let i = 4 * (y * map.width + x);
                    let a = u32::from(map.rgba[i + 3]);
                    for (c, total) in sum.iter_mut().enumerate() {
                        *total += (u32::from(map.rgba[i + c]) * a + 255 * (255 - a)) / 255;
                    }
                    n += 1;
                }
            }
            let o = 3 * (oy * w as usize + ox);
            for c in 0..3 {
                let v = sum[c] / n.max(1);
                out[o + c] = ((v + 255) / 2) as u8;
            }
        }
    }
}

/// The smoothing compared: none, Gaussians of 1, 2 and 4 m, auto, and the chosen one.
fn widths(chosen: Smoothing) -> Vec<Smoothing> {
    let mut w: Vec<Smoothing> = [0.0, 1.0, 2.0, 4.0]
        .into_iter()
        .map(|sigma_m| Smoothing::Gaussian { sigma_m })
        .collect();
    w.push(Smoothing::Auto);
    if !w.contains(&chosen) {
        w.push(chosen);
    }
    w
}

/// The line under several smoothing widths around its tightest section: the shapes
/// overlaid on the left, the radius traces on the right.
pub fn smoothing_png(loaded: &Loaded) -> Result<Vec<u8>> {
    let chosen = loaded.processing.smoothing;
    let mut failed = Vec::new();
    let builds: Vec<(Smoothing, Track)> = widths(chosen)
        .into_iter()
        .filter_map(|s| {
            if s == chosen {
                return Some((s, loaded.built.track.clone()));
            }
            let p = Processing {
                smoothing: s,
                ..loaded.processing
            };
            let b = build(loaded.source.clone(), &p).ok().map(|b| (s, b.track));
            if b.is_none() {
                failed.push(label(s, chosen));
            }
            b
        })
        .collect();
    let main = &loaded.built.track;
    let (e_min, _) = main
        .elements
        .iter()
        .enumerate()
        .map(|(i, e)| (i, e.curvature_1pm.abs()))
        .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
    let centre = main.elements[e_min].end;
    let used = match &loaded.built.fit {
        // A course map: its own extraction, not the estimator.
        Some(f) if loaded.map.is_some() => format!(
            "used: the map's centre line, blur {:.1} m, pixel noise {:.2} m",
            f.bandwidth_m, f.noise_m
        ),
        Some(f) => format!(
            "used: auto, noise {:.2} m, bandwidth {:.1} m",
            f.noise_m, f.bandwidth_m
        ),
        None => format!("used: {chosen}"),
    };
    let title = format!(
        "{}: smoothing around the tightest section ({:.0} m from the start); {used}",
        main.name, main.elements[e_min].end_distance_m
    );
    render(|root| {
        let (w, _) = root.dim_in_pixel();
        let style = font(super::title_px(root, &title, w)).pos(Pos::new(HPos::Center, VPos::Top));
        root.draw_text(&title, &style, ((w / 2) as i32, 16))
            .map_err(err)?;
        if !failed.is_empty() {
            let note = format!(
                "{}: the line folds back on itself, no track",
                failed.join(", ")
            );
            let style = font(TICK_PX).pos(Pos::new(HPos::Center, VPos::Bottom));
            let (w, h) = root.dim_in_pixel();
            root.draw_text(&note, &style, ((w / 2) as i32, h as i32 - 6))
                .map_err(err)?;
        }
        let body = root.margin(70, 30, 10, 10);
        let (left, right) = body.split_horizontally(700);
        draw_shapes(&left, &builds, centre, chosen)?;
        draw_radii(&right, &builds, centre, chosen)
    })
}

fn label(s: Smoothing, chosen: Smoothing) -> String {
    let base = match s {
        Smoothing::Auto => "auto".to_string(),
        Smoothing::Gaussian { sigma_m } if sigma_m > 0.0 => format!("σ = {sigma_m} m"),
        Smoothing::Gaussian { .. } => "no smoothing".to_string(),
    };
    if s == chosen {
        format!("{base} (used)")
    } else {
        base
    }
}

fn near(p: nalgebra::Point2<f64>, c: nalgebra::Point2<f64>) -> bool {
    (p.x - c.x).abs() <= ZOOM_M && (p.y - c.y).abs() <= ZOOM_M
}

fn draw_shapes(
    area: &Area,
    builds: &[(Smoothing, Track)],
    c: nalgebra::Point2<f64>,
    chosen: Smoothing,
) -> Result<(), String> {
    let (w, h) = area.dim_in_pixel();
    let aspect = (w.saturating_sub(110)) as f64 / (h.saturating_sub(90)).max(1) as f64;
    let (dx, dy) = if aspect >= 1.0 {
        (ZOOM_M * aspect, ZOOM_M)
    } else {
        (ZOOM_M, ZOOM_M / aspect)
    };
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(c.x - dx..c.x + dx, c.y - dy..c.y + dy)
        .map_err(err)?;
    super::mesh(&mut chart, "x [m]", "y [m]")?;
    for (k, (s, t)) in builds.iter().enumerate() {
        let colour = WIDTHS[k % WIDTHS.len()];
        // The line inside the window, as runs of consecutive points (a line that leaves
        // and re-enters the window is not joined across the gap).
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        let mut all = t.points();
        if t.closed {
            all.push(t.start);
        }
        for p in all {
            if near(p, c) {
                runs.last_mut().expect("one run").push((p.x, p.y));
            } else if !runs.last().expect("one run").is_empty() {
                runs.push(Vec::new());
            }
        }
        let width = if *s == chosen { 4 } else { 2 };
        chart
            .draw_series(
                runs.into_iter()
                    .map(|r| PathElement::new(r, colour.stroke_width(width))),
            )
            .map_err(err)?
            .label(label(*s, chosen))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(4))
            });
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)
}

/// A smoothing width, its tightest radius in the window, and its radius trace.
type Trace = (Smoothing, f64, Vec<(f64, f64)>);

fn draw_radii(
    area: &Area,
    builds: &[(Smoothing, Track)],
    c: nalgebra::Point2<f64>,
    chosen: Smoothing,
) -> Result<(), String> {
    // Each build's distance, measured from its element nearest the zoom centre.
    let traces: Vec<Trace> = builds
        .iter()
        .map(|(s, t)| {
            let (i0, _) = t
                .elements
                .iter()
                .enumerate()
                .map(|(i, e)| (i, (e.end - c).norm()))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            let d0 = t.elements[i0].end_distance_m;
            let l = t.length_m();
            // On a circuit, distance wraps around the line.
            let rel = |d: f64| {
                let x = d - d0;
                if t.closed && x > 0.5 * l {
                    x - l
                } else if t.closed && x < -0.5 * l {
                    x + l
                } else {
                    x
                }
            };
            let mut pts: Vec<(f64, f64)> = t
                .elements
                .iter()
                .map(|e| (rel(e.end_distance_m), e.radius_m().min(RADIUS_CLIP_M)))
                .filter(|p| p.0.abs() <= 2.0 * ZOOM_M)
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let tightest = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            (*s, tightest, pts)
        })
        .collect();
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_left(30)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(-2.0 * ZOOM_M..2.0 * ZOOM_M, 0.0..1.4 * RADIUS_CLIP_M)
        .map_err(err)?;
    super::mesh(
        &mut chart,
        "distance from the tightest point [m]",
        format!("radius [m] (clipped at {RADIUS_CLIP_M:.0})"),
    )?;
    for (k, (s, tightest, pts)) in traces.into_iter().enumerate() {
        let colour = WIDTHS[k % WIDTHS.len()];
        let width = if s == chosen { 4 } else { 2 };
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(width)))
            .map_err(err)?
            .label(format!("{}: tightest {tightest:.1} m", label(s, chosen)))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(4))
            });
    }
    legend(&mut chart, SeriesLabelPosition::UpperMiddle)
}
