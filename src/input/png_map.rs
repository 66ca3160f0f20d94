//! Input edge: PNG course maps (thesis §2.6.2; MODEL.md §2). Decodes the image (with a
//! size guard), merges flags with the sidecar, and hands the pixels to the pure
//! extraction ([`crate::track::raster`]); then pixels → metres (y flipped so the track
//! reads as drawn) and the common build path.

use super::sidecar::{self, parse_colour};
use super::tracks::{
    check_color_tolerance, named, processing, Loaded, MapImage, Scale, TrackOptions,
};
use crate::error::{Error, Result};
use crate::track::estimate::{map_wander_tolerance_m, straights_and_arcs, MAP_RUN_FLOOR_1PM2};
use crate::track::raster::{self, Image, RasterOptions};
use crate::track::resample::{length_m, resample_spline};
use crate::track::smooth::gaussian;
use crate::track::source::{build, Built, Geometry, TrackSource};
use crate::track::source::{GeometryFit, MAP_ERROR_FACTOR, MAP_ERROR_FLOOR, MAP_TWIN_BLUR};
use crate::track::Track;
use nalgebra::Point2;
use std::path::Path;

/// Largest image decoded, pixels (a 10 000 × 5 000 map); guards memory against a
/// hostile or mistaken file before any pixel is decoded; the extraction's own limit.
pub const MAX_PIXELS: u64 = raster::MAX_PIXELS as u64;
/// Largest width or height, px.
pub const MAX_SIDE_PX: u32 = 30_000;

/// Read a course map and build its track.
pub fn load(path: &Path, opts: &TrackOptions, side: &sidecar::Found) -> Result<Loaded> {
    from_bytes(path, &super::text::read_bytes(path)?, opts, side)
}

/// [`load`] from the image file's bytes; `path` names the map in messages and the sidecar.
pub fn from_bytes(
    path: &Path,
    bytes: &[u8],
    opts: &TrackOptions,
    side: &sidecar::Found,
) -> Result<Loaded> {
    let fail = |message: String| Error::Track {
        source_name: path.display().to_string(),
        message,
    };
    let s = &side.sidecar;
    let side_name = || {
        side.path
            .as_ref()
            .map_or(sidecar::path_for(path), |p| p.clone())
            .display()
            .to_string()
    };
    let (width, height, rgba) = decode_bytes(path, bytes)?;
    let img = Image {
        width,
        height,
        rgba: &rgba,
    };
    let colour = match (opts.map.track_color, &s.track_color) {
        (Some(c), _) => c,
        (None, Some(text)) => parse_colour(text).ok_or_else(|| {
            side.bad(
                "track_color",
                format!("expected a colour as \"#RRGGBB\" (got \"{text}\")"),
            )
        })?,
        (None, None) => {
            return Err(fail(format!(
                "no track colour given: pass --track-color '#RRGGBB' or set track_color in {}; {}",
                side_name(),
                colour_list(&img)
            )))
        }
    };
    let tolerance = match (opts.map.color_tolerance, s.color_tolerance) {
        (Some(t), _) => t,
        (None, Some(t)) => check_color_tolerance(t).map_err(|m| side.bad("color_tolerance", m))?,
        (None, None) => raster::DEFAULT_TOLERANCE,
    };
    let scale = match (opts.map.scale, s.scale_m_per_px, s.track_length_m) {
        (Some(sc), _, _) => sc,
        (None, Some(_), Some(_)) => {
            return Err(side.bad(
                "track_length_m",
                "give scale_m_per_px or track_length_m, not both".into(),
            ))
        }
        (None, Some(m), None) => {
            Scale::metres_per_pixel(m).map_err(|e| side.bad("scale_m_per_px", e))?
        }
        (None, None, Some(l)) => {
            Scale::track_length(l).map_err(|e| side.bad("track_length_m", e))?
        }
        (None, None, None) => {
            return Err(fail(format!(
                "no scale: pass --scale M_PER_PX or --track-length M (an FSAE autocross is about 800 m), \
                 or set scale_m_per_px or track_length_m in {}",
                side_name()
            )))
        }
    };
    let reverse = opts.reverse.or(s.reverse).unwrap_or(false);
    let side_start = match s.start_px.as_deref() {
        None => None,
        Some(&[x, y]) => Some([x, y]),
        Some(other) => {
            return Err(side.bad(
                "start_px",
                format!("expected a pixel as [x, y] (got {} numbers)", other.len()),
            ))
        }
    };
    let start_px = opts.map.start_px.or(side_start);
    if let Some([x, y]) = start_px {
        if !(x.is_finite() && y.is_finite()) {
            return Err(fail(format!("the start pixel ({x}, {y}) is not a number")));
        }
    }
    let mut processing = processing(opts, side)?;
    // The extraction already smooths along the line as far as the scale and the edges
    // need (src/track/raster): auto adds no fit (it would round corners). What the
    // extraction's smoothing spread, the straights-and-arcs stage puts back (a step of
    // curvature where it keeps the turning), unless a further Gaussian is asked for:
    // it is the extraction's own, so it runs at auto and at 0 alike.
    if processing.smoothing == crate::track::source::Smoothing::Auto {
        processing.smoothing = crate::track::source::Smoothing::Gaussian { sigma_m: 0.0 };
    }
    let sharpen = processing.smoothing.gaussian_m() == 0.0;
    let ropts = RasterOptions {
        colour,
        tolerance,
        start_px,
        reverse,
        closed: processing.closed,
        m_per_px: match scale {
            Scale::MetresPerPixel(m) => Some(m),
            Scale::TrackLength(_) => None,
        },
    };
    let found = raster::extract(&img, &ropts).map_err(|e| fail(e.to_string()))?;
    // Noise in the track colour can leave a scrap of "line": a course is long.
    let line_px = crate::track::resample::length_m(&found.points_px, found.closed);
    let side_px = width.max(height) as f64;
    if line_px < 0.1 * side_px {
        return Err(fail(format!(
            "the longest line of the track colour is only {line_px:.0} px long in a {width} × {height} px image \
             (of {} px of that colour): not a course line; check --track-color and --color-tolerance",
            found.track_px
        )));
    }
    let name = s.name.clone().unwrap_or_else(|| file_stem(path));
    let to_m = |m_per_px: f64| -> Vec<Point2<f64>> {
        found
            .points_px
            .iter()
            .map(|p| Point2::new(p.x * m_per_px, (height as f64 - p.y) * m_per_px))
            .collect()
    };
    let mut notes: Vec<String> = found.notes.clone();
    if found.closed && start_px.is_none() && !reverse {
        notes.push(
            "a loop starts at its leftmost point and runs anticlockwise as drawn: --reverse for clockwise, --start-px X,Y for another start".into(),
        );
    }
    let source_at = |m_per_px: f64| TrackSource {
        name: name.clone(),
        geometry: Geometry::Points(to_m(m_per_px)),
        closed: Some(found.closed),
        log: None,
        notes: notes.clone(),
        position_noise_m: Some(found.position_noise_px * m_per_px),
        surface: None,
    };
    let mut m_per_px = match scale {
        Scale::MetresPerPixel(m) => m,
        Scale::TrackLength(l) => {
            let px = crate::track::resample::length_m(&found.points_px, found.closed);
            if px <= 0.0 {
                return Err(fail("the extracted line has no length".into()));
            }
            l / px
        }
    };
    let blur_at =
        |m_per_px: f64| (found.smoothing_px * m_per_px).max(crate::track::estimate::MIN_BLUR_M);
    let build_at = |m_per_px: f64| -> Result<Built> {
        let mut built = build(source_at(m_per_px), &processing).map_err(|e| named(path, e))?;
        if sharpen {
            let blur_m = blur_at(m_per_px);
            // Runs of at least twice the blur (measured on the 302 maps of
            // examples/map_accuracy.rs: within 1 % 216 -> 250, median 0.57 % -> 0.17 %,
            // against runs of one blur; shorter runs can leave a terrace beside a step).
            built.track = straights_and_arcs(
                &built.track,
                blur_m,
                2.0 * blur_m,
                MAP_RUN_FLOOR_1PM2,
                Some(map_wander_tolerance_m(m_per_px)),
            );
        }
        Ok(built)
    };
    let mut built = build_at(m_per_px)?;
    if let Scale::TrackLength(l) = scale {
        // The smoothed, resampled line is shorter than the pixel staircase: rescale until
        // it has the asked length (smoothing is in metres, so this takes two rounds).
        for _ in 0..3 {
            let got = built.track.length_m();
            if (got / l - 1.0).abs() < 1e-4 {
                break;
            }
            m_per_px *= l / got;
            built = build_at(m_per_px)?;
        }
        built
            .notes
            .push(format!("scaled to {l} m: {m_per_px:.4} m per pixel"));
    }
    // The error bar's twin: the line under a further Gaussian of MAP_TWIN_BLUR times the
    // blur, its steps put back the same way (scaled to the asked length, as the import
    // would scale it).
    if sharpen {
        let (closed, el) = (built.track.closed, processing.element_length_m);
        let blur_m = blur_at(m_per_px);
        let wider_blur_m = (1.0 + MAP_TWIN_BLUR * MAP_TWIN_BLUR).sqrt() * blur_m;
        let mut line = gaussian(&built.points_m, closed, MAP_TWIN_BLUR * blur_m, el);
        if let Scale::TrackLength(l) = scale {
            let got = length_m(&line, closed);
            if got > 0.0 {
                line.iter_mut().for_each(|p| p.coords *= l / got);
            }
        }
        let wider = Track::from_points(
            &built.track.name,
            &resample_spline(&line, closed, el),
            closed,
        )
        .ok()
        .map(|t| {
            straights_and_arcs(
                &t,
                wider_blur_m,
                2.0 * wider_blur_m,
                MAP_RUN_FLOOR_1PM2,
                Some(map_wander_tolerance_m(m_per_px)),
            )
        });
        built.fit = Some(GeometryFit {
            noise_m: found.position_noise_px * m_per_px,
            noise_from_source: true,
            bandwidth_m: blur_m,
            passes: 1,
            wider,
            curvature_from: None,
            error_floor: MAP_ERROR_FLOOR,
            error_factor: MAP_ERROR_FACTOR,
        });
    }
    Ok(Loaded {
        source: source_at(m_per_px),
        processing,
        built,
        map: Some(MapImage {
            width,
            height,
            rgba,
            points_px: found.points_px,
            m_per_px,
        }),
    })
}

fn file_stem(path: &Path) -> String {
    path.file_stem().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

/// "the most common colours are #.. (12.3 %), ..." for messages.
fn colour_list(img: &Image) -> String {
    let found = raster::common_colours(img, 6);
    if found.is_empty() {
        return "the image has only its background colour".into();
    }
    format!(
        "the most common colours are {}",
        raster::colour_list(&found)
    )
}

/// Decode a PNG to RGBA8, refusing images over [`MAX_PIXELS`] before decoding them.
pub fn decode(path: &Path) -> Result<(usize, usize, Vec<u8>)> {
    decode_bytes(path, &super::text::read_bytes(path)?)
}

/// [`decode`] from the file's bytes; `path` is used in messages only.
pub fn decode_bytes(path: &Path, bytes: &[u8]) -> Result<(usize, usize, Vec<u8>)> {
    let bad = |message: String| Error::Parse {
        path: path.into(),
        line: None,
        message,
    };
    // The size is in the header (IHDR, the first chunk): checked before the decoder
    // allocates anything.
    let (w, h) = match bytes.get(..24) {
        Some(head) if head.starts_with(b"\x89PNG\r\n\x1a\n") && &head[12..16] == b"IHDR" => (
            u32::from_be_bytes([head[16], head[17], head[18], head[19]]),
            u32::from_be_bytes([head[20], head[21], head[22], head[23]]),
        ),
        _ => return Err(bad("is not a readable PNG image (no PNG header)".into())),
    };
    if w > MAX_SIDE_PX || h > MAX_SIDE_PX || u64::from(w) * u64::from(h) > MAX_PIXELS {
        return Err(bad(format!(
            "the image is {w} × {h} px, over the limit of {MAX_PIXELS} pixels ({MAX_SIDE_PX} px a side): scale it down"
        )));
    }
    let mut reader =
        image::ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Png);
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE_PX);
    limits.max_image_height = Some(MAX_SIDE_PX);
    limits.max_alloc = Some(MAX_PIXELS * 16);
    reader.limits(limits);
    let img = reader
        .decode()
        .map_err(|e| bad(format!("is not a readable PNG image ({e})")))?;
    let rgba = img.into_rgba8();
    Ok((w as usize, h as usize, rgba.into_raw()))
}
