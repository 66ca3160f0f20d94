//! Test fixture (not library API): a handbook-style course map of a generated track, as
//! PNG bytes, and the sidecar TOML that tells the image importer how to read it back.
//! Shared by the integration tests and the examples through `#[path]`; it draws the
//! shipped `tracks/fsae_autocross.png` and the maps of known geometry the tests import.
//!
//! The map is drawn the way event handbooks draw autocross courses: a thick course line
//! in one saturated colour over a light grid, with turn numbers, a start arrow, a
//! finish mark, a title and a scale bar in other colours. The course colour is used for
//! nothing else, and nothing is drawn over the line (labels, cones and gate marks keep
//! clear of it), so an importer that keeps only that colour sees the whole course and
//! nothing but the course. Pure: the caller writes the bytes.

#![allow(dead_code)]

use lapsim::error::{Error, Result};
use lapsim::track::generate::{Piece, TrackSpec, Turn};
use nalgebra::{Point2, Vector2};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;
use std::sync::Once;

/// The course line's colour, #D62728: appears nowhere else on the map.
pub const TRACK_COLOR: [u8; 3] = [0xD6, 0x27, 0x28];
/// RGB distance from [`TRACK_COLOR`] the importer counts as course (no other colour on
/// the map comes within it).
pub const COLOR_TOLERANCE: u32 = 60;
/// Width of the course line, px.
pub const LINE_WIDTH_PX: f64 = 10.0;
/// Gaussian smoothing width written to the sidecar, m: none. The importer centres the
/// line on its anti-aliased edges, which leaves no pixel steps worth a false corner;
/// imported so, the map laps within 0.02 % of the pieces it is drawn from, where 1 m of
/// smoothing would flatten the slalom (a ±0.8 m weave) and take 1.8 % off the lap.
pub const SMOOTHING_M: f64 = 0.0;
/// Largest image side and area, px (about 2000 × 1400): the scale is the finest round
/// value at which the whole map fits.
pub const MAX_SIDE_PX: u32 = 2000;
/// See [`MAX_SIDE_PX`].
pub const MAX_AREA_PX: u64 = 2000 * 1400;

/// Spacing of the points the line is drawn through, m.
const SAMPLE_M: f64 = 0.25;
/// Grid spacing and labelled-grid spacing, m.
const GRID_M: f64 = 10.0;
const MAJOR_GRID_M: f64 = 50.0;
/// Round scales tried, finest first, m/px.
const SCALES: [f64; 16] = [
    0.1, 0.125, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 5.0, 10.0, 20.0,
];
/// Title, subtitle and footer-note font sizes, px; where the footer's note may begin.
const TITLE_FONT_PX: u32 = 40;
const SUBTITLE_FONT_PX: u32 = 24;
const NOTE_FONT_PX: u32 = 19;
const FOOTER_LEFT_PX: u32 = 430;
/// Bands above and below the map, and the margin between the course and the map's edge, px.
const TITLE_BAND_PX: u32 = 110;
const FOOTER_BAND_PX: u32 = 70;
const MARGIN_PX: u32 = 80;
/// Free space kept around the course line for labels and marks, px.
const CLEARANCE_PX: f64 = 7.0;
/// Length of the scale bar, m.
const SCALE_BAR_M: f64 = 20.0;
/// A turn of at least this heading change is a hairpin, degrees.
const HAIRPIN_DEG: f64 = 150.0;

const FONT: &str = "lapsim-course-map";
const GRID: RGBColor = RGBColor(226, 226, 226);
const MAJOR_GRID: RGBColor = RGBColor(196, 196, 196);
const GRID_TEXT: RGBColor = RGBColor(110, 110, 110);
const START: RGBColor = RGBColor(30, 150, 50);
const LABEL: RGBColor = RGBColor(25, 55, 125);
const CONE: RGBColor = RGBColor(255, 140, 0);
const INK: RGBColor = RGBColor(20, 20, 20);

/// What a course map says besides the track itself.
#[derive(Debug, Clone, Copy)]
pub struct MapText<'a> {
    /// Title line at the top of the map.
    pub title: &'a str,
    /// Track name written to the sidecar.
    pub name: &'a str,
    /// File name of the PNG, for the sidecar's header.
    pub png_file: &'a str,
    /// Where the pieces came from, for the footer and the sidecar's header.
    pub source: &'a str,
    /// What drew the map, for the same.
    pub drawn_by: &'a str,
}

/// The text of the shipped map `tracks/fsae_autocross.png`, drawn from
/// `tracks/autocross.toml` by `examples/draw_fsae_autocross.rs`.
pub const FSAE_AUTOCROSS: MapText<'static> = MapText {
    title: "FSAE autocross — lapsim sample course, not an event course",
    name: "FSAE autocross (course map)",
    png_file: "fsae_autocross.png",
    source: "tracks/autocross.toml",
    drawn_by: "examples/draw_fsae_autocross.rs",
};

/// A drawn course map.
#[derive(Debug, Clone)]
pub struct CourseMap {
    /// The encoded image.
    pub png: Vec<u8>,
    /// The sidecar TOML (scale, start pixel, colour), ready to write beside the PNG.
    pub sidecar: String,
    /// Image width and height, px.
    pub size_px: (u32, u32),
    /// Metres per pixel, exact.
    pub scale_m_per_px: f64,
    /// Pixel (x right, y down) of the start of the course.
    pub start_px: (u32, u32),
}

/// What a run of pieces is, as a handbook names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeatureKind {
    /// A straight piece.
    Straight,
    /// One turn of less than 150° heading change.
    Turn,
    /// One turn of 150° or more.
    Hairpin,
    /// Two or three linked turns of alternating direction.
    Esses,
    /// Four or more linked turns of alternating direction.
    Slalom,
    /// Linked turns that are none of the above.
    Complex,
}

/// A run of pieces forming one feature of the course.
#[derive(Debug, Clone, PartialEq)]
pub struct Feature {
    /// What it is.
    pub kind: FeatureKind,
    /// The pieces, as indices into the piece list.
    pub pieces: std::ops::Range<usize>,
    /// Distance from the start to the feature's start and end, m.
    pub start_m: f64,
    /// See `start_m`.
    pub end_m: f64,
    /// Smallest driven-line radius of its turns, m (infinite on a straight).
    pub min_radius_m: f64,
    /// Slalom cones (empty otherwise): station of each turn's apex, m from the start,
    /// and the way the car turns round it (the cone stands on that side).
    pub cones: Vec<(f64, Turn)>,
    /// The way its middle turn goes (`None` on a straight): labels go the other side.
    pub turn: Option<Turn>,
}

/// (heading change in degrees, direction, tightest radius) of a turning piece.
fn turn_of(piece: &Piece) -> Option<(f64, Turn, f64)> {
    match *piece {
        Piece::Straight { .. } => None,
        Piece::Arc {
            radius_m,
            angle_deg,
            turn,
        } => Some((angle_deg, turn, radius_m)),
        Piece::Sine {
            length_m,
            angle_deg,
            turn,
        } => Some((
            angle_deg,
            turn,
            2.0 * length_m / (std::f64::consts::PI * angle_deg.to_radians()),
        )),
    }
}

/// The pieces grouped into features: each straight alone, each run of turning pieces as
/// one turn, hairpin, esses or slalom.
pub fn features(spec: &TrackSpec) -> Vec<Feature> {
    let mut out = Vec::new();
    let mut s = 0.0;
    let mut i = 0;
    while i < spec.piece.len() {
        let start_m = s;
        let mut j = i;
        while j < spec.piece.len() && turn_of(&spec.piece[j]).is_some() {
            s += spec.piece[j].length_m();
            j += 1;
        }
        if j == i {
            s += spec.piece[i].length_m();
            out.push(Feature {
                kind: FeatureKind::Straight,
                pieces: i..i + 1,
                start_m,
                end_m: s,
                min_radius_m: f64::INFINITY,
                cones: Vec::new(),
                turn: None,
            });
            i += 1;
            continue;
        }
        let turns: Vec<(f64, Turn, f64)> = spec.piece[i..j].iter().filter_map(turn_of).collect();
        let min_radius_m = turns.iter().map(|t| t.2).fold(f64::INFINITY, f64::min);
        let alternating = turns.windows(2).all(|w| w[0].1 != w[1].1);
        let kind = match turns.len() {
            1 if turns[0].0 >= HAIRPIN_DEG => FeatureKind::Hairpin,
            1 => FeatureKind::Turn,
            2 | 3 if alternating => FeatureKind::Esses,
            _ if alternating => FeatureKind::Slalom,
            _ => FeatureKind::Complex,
        };
        let cones = if kind == FeatureKind::Slalom {
            slalom_cones(&spec.piece[i..j], start_m)
        } else {
            Vec::new()
        };
        out.push(Feature {
            kind,
            pieces: i..j,
            start_m,
            end_m: s,
            min_radius_m,
            cones,
            turn: Some(turns[turns.len() / 2].1),
        });
        i = j;
    }
    out
}

/// Apex stations of a slalom's turns, where its cones stand: mid-turn, except that a
/// first or last turn of about half the others' angle is the second half of a turn, with
/// its apex at its outer end.
fn slalom_cones(pieces: &[Piece], start_m: f64) -> Vec<(f64, Turn)> {
    let mut angles: Vec<f64> = pieces.iter().filter_map(turn_of).map(|t| t.0).collect();
    angles.sort_by(f64::total_cmp);
    let typical = angles[angles.len() / 2];
    let last = pieces.len() - 1;
    let mut s = start_m;
    let mut out = Vec::with_capacity(pieces.len());
    for (k, piece) in pieces.iter().enumerate() {
        let len = piece.length_m();
        let Some((angle, turn, _)) = turn_of(piece) else {
            continue;
        };
        let half = angle < 0.75 * typical;
        let at = match (k, half) {
            (0, true) => s,
            (k, true) if k == last => s + len,
            _ => s + 0.5 * len,
        };
        out.push((at, turn));
        s += len;
    }
    out
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded fonts are valid: a failure here is a build defect, caught by tests.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

fn font(px: u32, bold: bool, colour: RGBColor) -> TextStyle<'static> {
    let style = if bold {
        FontStyle::Bold
    } else {
        FontStyle::Normal
    };
    (FONT, px, style).into_font().color(&colour)
}

fn internal(message: impl std::fmt::Display) -> Error {
    Error::Internal {
        message: format!("course map: {message}"),
    }
}

/// Metres to pixels: pixel centres sit at whole coordinates, y grows down (north up).
#[derive(Debug, Clone, Copy)]
struct Frame {
    scale: f64,
    x0_m: f64,
    y1_m: f64,
    left_px: f64,
    top_px: f64,
}

impl Frame {
    fn px(&self, p: Point2<f64>) -> Vector2<f64> {
        Vector2::new(
            self.left_px + (p.x - self.x0_m) / self.scale,
            self.top_px + (self.y1_m - p.y) / self.scale,
        )
    }
}

/// The course sampled in metres and pixels, with tangents for placing marks.
struct Course {
    px: Vec<Vector2<f64>>,
    /// Half the line width, px.
    half_px: f64,
    step_m: f64,
    /// A circuit: the last point joins the first.
    closed: bool,
    length_m: f64,
}

impl Course {
    fn index(&self, s_m: f64) -> usize {
        ((s_m / self.step_m).round().max(0.0) as usize).min(self.px.len() - 1)
    }
    fn at(&self, s_m: f64) -> Vector2<f64> {
        self.px[self.index(s_m)]
    }
    /// Unit direction of travel at `s_m`, in image coordinates.
    fn tangent(&self, s_m: f64) -> Vector2<f64> {
        let i = self.index(s_m);
        let (a, b) = (i.saturating_sub(2), (i + 2).min(self.px.len() - 1));
        let d = self.px[b] - self.px[a];
        let n = d.norm();
        if n > 0.0 {
            d / n
        } else {
            Vector2::new(1.0, 0.0)
        }
    }
    /// Unit normal to the left of travel (as seen on the map) at `s_m`.
    fn left(&self, s_m: f64) -> Vector2<f64> {
        let t = self.tangent(s_m);
        Vector2::new(t.y, -t.x)
    }
}

/// Pixels already taken (the course and its clearance, labels, marks).
struct Taken {
    w: u32,
    h: u32,
    cells: Vec<bool>,
}

impl Taken {
    fn is_free(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> bool {
        if x0 < 4.0 || y0 < 4.0 || x1 > self.w as f64 - 5.0 || y1 > self.h as f64 - 5.0 {
            return false;
        }
        let (xa, xb) = (x0.floor() as usize, x1.ceil() as usize);
        (y0.floor() as usize..=y1.ceil() as usize).all(|y| {
            !self.cells[y * self.w as usize + xa..=y * self.w as usize + xb].contains(&true)
        })
    }
    fn take(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        let clamp = |v: f64, hi: u32| (v.max(0.0) as usize).min(hi as usize - 1);
        let (xa, xb) = (clamp(x0.floor(), self.w), clamp(x1.ceil(), self.w));
        for y in clamp(y0.floor(), self.h)..=clamp(y1.ceil(), self.h) {
            let row = y * self.w as usize;
            self.cells[row + xa..=row + xb].fill(true);
        }
    }
}

/// Distance squared from `p` to the segment `a`–`b`.
fn dist2(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + t * ab)).norm_squared()
}

/// Paint the course line into the RGB buffer and mark it, with its clearance, as taken:
/// every pixel whose centre is within half the line width of the sampled line.
fn paint_course(buf: &mut [u8], taken: &mut Taken, course: &Course, anti_aliased: bool) {
    let (w, h) = (taken.w as i64, taken.h as i64);
    let half = course.half_px;
    let reach = half + CLEARANCE_PX;
    let n = course.px.len();
    let segments: Vec<(Vector2<f64>, Vector2<f64>)> = if n == 1 {
        vec![(course.px[0], course.px[0])]
    } else {
        let closing = course.closed.then(|| (course.px[n - 1], course.px[0]));
        course
            .px
            .windows(2)
            .map(|s| (s[0], s[1]))
            .chain(closing)
            .collect()
    };
    // Coverage of each pixel by the line (anti-aliased: the share of a pixel-wide box
    // across the edge inside the line; hard: whether the centre is inside), the most of
    // any segment, so overlapping segments do not darken the line.
    let mut cover: std::collections::HashMap<usize, f64> = std::collections::HashMap::new();
    for (a, b) in segments {
        let lo = a.inf(&b).map(|v| (v - reach).floor() as i64);
        let hi = a.sup(&b).map(|v| (v + reach).ceil() as i64);
        for y in lo.y.max(0)..=hi.y.min(h - 1) {
            for x in lo.x.max(0)..=hi.x.min(w - 1) {
                let d2 = dist2(Vector2::new(x as f64, y as f64), a, b);
                let i = (y * w + x) as usize;
                let c = if anti_aliased {
                    (half + 0.5 - d2.sqrt()).clamp(0.0, 1.0)
                } else if d2 <= half * half {
                    1.0
                } else {
                    0.0
                };
                if c > 0.0 {
                    let e = cover.entry(i).or_insert(0.0);
                    *e = e.max(c);
                }
                if d2 <= reach * reach {
                    taken.cells[i] = true;
                }
            }
        }
    }
    for (i, c) in cover {
        for (v, want) in buf[3 * i..3 * i + 3].iter_mut().zip(TRACK_COLOR) {
            *v = (*v as f64 * (1.0 - c) + want as f64 * c).round() as u8;
        }
    }
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn ipt(v: Vector2<f64>) -> (i32, i32) {
    (v.x.round() as i32, v.y.round() as i32)
}

fn draw_err<E: std::fmt::Display>(e: E) -> Error {
    internal(e)
}

/// Bounding box of the course, m: (x min, x max, y min, y max).
fn bounds(points: &[Point2<f64>]) -> (f64, f64, f64, f64) {
    points.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), p| (a.min(p.x), b.max(p.x), c.min(p.y), d.max(p.y)),
    )
}

/// How the course line is drawn: the shipped map's style is the default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapStyle {
    /// Metres per pixel; `None` takes the finest round scale at which the map fits
    /// [`MAX_SIDE_PX`] and [`MAX_AREA_PX`]. A given scale may make a map of up to
    /// [`MAX_FORCED_SIDE_PX`] a side.
    pub scale_m_per_px: Option<f64>,
    /// Width of the course line, px.
    pub line_width_px: f64,
    /// Edges blended into the background by coverage (as most drawing programs do);
    /// else every pixel whose centre is inside the line is the course colour.
    pub anti_aliased: bool,
}

impl Default for MapStyle {
    fn default() -> Self {
        MapStyle {
            scale_m_per_px: None,
            line_width_px: LINE_WIDTH_PX,
            anti_aliased: false,
        }
    }
}

/// Largest side, px, of a map drawn at a given scale ([`MapStyle::scale_m_per_px`]).
pub const MAX_FORCED_SIDE_PX: u32 = 6000;

/// Draw the course map of `spec` (validated here; refused by its key when invalid) in
/// the shipped map's style.
pub fn course_map(spec: &TrackSpec, text: &MapText) -> Result<CourseMap> {
    course_map_styled(spec, text, &MapStyle::default())
}

impl CourseMap {
    /// The import options a user would give for this map at `m_per_px`: its colour, its
    /// scale and where its start gate is (what its sidecar says); all else default.
    pub fn import_options(&self, m_per_px: f64) -> lapsim::input::TrackOptions {
        use lapsim::input::tracks::{MapOptions, Scale};
        lapsim::input::TrackOptions {
            map: MapOptions {
                track_color: Some(TRACK_COLOR),
                scale: Some(Scale::MetresPerPixel(m_per_px)),
                start_px: Some([self.start_px.0 as f64, self.start_px.1 as f64]),
                ..MapOptions::default()
            },
            ..lapsim::input::TrackOptions::default()
        }
    }
}

/// [`course_map`] with the line drawn in `style`.
pub fn course_map_styled(spec: &TrackSpec, text: &MapText, style: &MapStyle) -> Result<CourseMap> {
    let track_error = |e: lapsim::car::InvalidKey| Error::Track {
        source_name: text.source.to_string(),
        message: format!("{}: {}", e.key, e.message),
    };
    spec.validate().map_err(track_error)?;
    let points = spec.points(SAMPLE_M).map_err(track_error)?;
    let (x0, x1, y0, y1) = bounds(&points);
    let (dx, dy) = (x1 - x0, y1 - y0);
    register_font();
    // The title and the footer's note set the least width.
    let text_w = |t: &str, style: TextStyle| style.font.box_size(t).map(|b| b.0).unwrap_or(0);
    let min_w = 60
        + text_w(text.title, font(TITLE_FONT_PX, true, INK))
            .max(FOOTER_LEFT_PX + text_w(&footer_note(text), font(NOTE_FONT_PX, false, INK)));
    let size = |s: f64| {
        let map_w = ((dx / s).ceil() as u32).saturating_add(2 * MARGIN_PX);
        let map_h = ((dy / s).ceil() as u32).saturating_add(2 * MARGIN_PX);
        (
            map_w.max(min_w),
            map_h,
            TITLE_BAND_PX + map_h + FOOTER_BAND_PX,
        )
    };
    let fits = |s: f64| {
        let (w, _, h) = size(s);
        w <= MAX_SIDE_PX && h <= MAX_SIDE_PX && w as u64 * h as u64 <= MAX_AREA_PX
    };
    let forced = style.scale_m_per_px.filter(|s| s.is_finite() && *s > 0.0);
    if let Some(s) = forced {
        let (w, _, h) = size(s);
        if w > MAX_FORCED_SIDE_PX || h > MAX_FORCED_SIDE_PX {
            return Err(Error::Track {
                source_name: text.source.to_string(),
                message: format!(
                    "the course ({dx:.0} m × {dy:.0} m) at {s} m/px makes a {w} × {h} px map, \
                     over {MAX_FORCED_SIDE_PX} px a side"
                ),
            });
        }
    }
    let Some(scale) = forced.or_else(|| SCALES.iter().copied().find(|&s| fits(s))) else {
        return Err(Error::Track {
            source_name: text.source.to_string(),
            message: format!(
                "the course ({dx:.0} m × {dy:.0} m) and its title do not fit a map of at most \
                 {MAX_SIDE_PX} px a side at {} m/px",
                SCALES[SCALES.len() - 1]
            ),
        });
    };
    let (w, map_h, h) = size(scale);
    let frame = Frame {
        scale,
        x0_m: x0,
        y1_m: y1,
        left_px: ((w as f64 - dx / scale) / 2.0).round(),
        top_px: TITLE_BAND_PX as f64 + ((map_h as f64 - dy / scale) / 2.0).round(),
    };
    let length_m = lapsim::track::resample::length_m(&points, spec.closed);
    let course = Course {
        px: points.iter().map(|&p| frame.px(p)).collect(),
        half_px: style.line_width_px.clamp(0.5, 100.0) / 2.0,
        step_m: length_m / (points.len() - usize::from(!spec.closed)).max(1) as f64,
        closed: spec.closed,
        length_m,
    };
    let start = course.px[0];
    let start_px = (start.x.round() as u32, start.y.round() as u32);
    let feats = features(spec);

    let mut buf = vec![255u8; (w * h * 3) as usize];
    let mut taken = Taken {
        w,
        h,
        cells: vec![false; (w * h) as usize],
    };
    taken.take(0.0, 0.0, w as f64, TITLE_BAND_PX as f64);
    taken.take(0.0, (h - FOOTER_BAND_PX) as f64, w as f64, h as f64);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw_grid(&root, &frame, &mut taken, (w, h))?;
        root.present().map_err(draw_err)?;
    }
    paint_course(&mut buf, &mut taken, &course, style.anti_aliased);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw_header_footer(&root, &course, text, scale, (w, h))?;
        draw_gates(&root, &mut taken, &course, spec)?;
        for &cone in feats.iter().flat_map(|f| &f.cones) {
            draw_cone(&root, &mut taken, &course, cone)?;
        }
        draw_labels(&root, &mut taken, &course, &feats)?;
        root.present().map_err(draw_err)?;
    }
    let image = image::RgbImage::from_raw(w, h, buf).ok_or_else(|| internal("buffer size"))?;
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| internal(format!("PNG encoding: {e}")))?;
    let [r, g, b] = TRACK_COLOR;
    let sidecar = format!(
        "# Sidecar of {png}: how lapsim reads the map (flags override these).\n\
         # Written with the map from {source} by {drawn_by}.\n\
         name = {name}\n\
         track_color = \"#{r:02X}{g:02X}{b:02X}\"      # the course line's colour\n\
         color_tolerance = {COLOR_TOLERANCE}         # RGB distance counted as the course colour\n\
         scale_m_per_px = {scale:?}        # metres per pixel (the renderer knows it exactly)\n\
         start_px = [{sx}, {sy}]        # pixel (x right, y down) nearest the start line\n\
         reverse = false\n\
         closed = {closed}\n\
         smoothing_m = {SMOOTHING_M:?}            # Gaussian smoothing width, m\n",
        png = text.png_file,
        source = text.source,
        drawn_by = text.drawn_by,
        name = toml::Value::String(text.name.into()),
        sx = start_px.0,
        sy = start_px.1,
        closed = spec.closed,
    );
    Ok(CourseMap {
        png,
        sidecar,
        size_px: (w, h),
        scale_m_per_px: scale,
        start_px,
    })
}

/// The light grid every 10 m over the map band, darker and labelled every 50 m, in
/// metres from the start.
fn draw_grid(root: &Area, frame: &Frame, taken: &mut Taken, (w, h): (u32, u32)) -> Result<()> {
    let (top, bottom) = (TITLE_BAND_PX as i32, (h - FOOTER_BAND_PX) as i32 - 1);
    let s = frame.scale;
    let x_at = |px: f64| frame.x0_m + (px - frame.left_px) * s;
    let y_at = |py: f64| frame.y1_m - (py - frame.top_px) * s;
    let label = font(17, false, GRID_TEXT);
    let is_major = |m: f64| (m / MAJOR_GRID_M).round() * MAJOR_GRID_M == m;
    let first = (x_at(0.0) / GRID_M).ceil() as i64;
    let last = (x_at(w as f64 - 1.0) / GRID_M).floor() as i64;
    for k in first..=last {
        let m = k as f64 * GRID_M;
        let x = frame.px(Point2::new(m, 0.0)).x.round() as i32;
        let colour = if is_major(m) { MAJOR_GRID } else { GRID };
        root.draw(&PathElement::new(vec![(x, top), (x, bottom)], colour))
            .map_err(draw_err)?;
        if is_major(m) {
            let t = format!("{m:.0} m");
            let style = label.pos(Pos::new(HPos::Left, VPos::Bottom));
            root.draw(&Text::new(t, (x + 4, bottom - 3), style))
                .map_err(draw_err)?;
            taken.take(
                x as f64,
                bottom as f64 - 24.0,
                x as f64 + 60.0,
                bottom as f64,
            );
        }
    }
    let first = (y_at(bottom as f64) / GRID_M).ceil() as i64;
    let last = (y_at(top as f64) / GRID_M).floor() as i64;
    for k in first..=last {
        let m = k as f64 * GRID_M;
        let y = frame.px(Point2::new(0.0, m)).y.round() as i32;
        let colour = if is_major(m) { MAJOR_GRID } else { GRID };
        root.draw(&PathElement::new(vec![(0, y), (w as i32 - 1, y)], colour))
            .map_err(draw_err)?;
        if is_major(m) {
            let t = format!("{m:.0} m");
            let style = label.pos(Pos::new(HPos::Left, VPos::Bottom));
            root.draw(&Text::new(t, (4, y - 3), style))
                .map_err(draw_err)?;
            taken.take(0.0, y as f64 - 24.0, 64.0, y as f64);
        }
    }
    let frame_style = ShapeStyle::from(&MAJOR_GRID).stroke_width(1);
    root.draw(&Rectangle::new(
        [(0, top), (w as i32 - 1, bottom)],
        frame_style,
    ))
    .map_err(draw_err)?;
    Ok(())
}

/// Title and subtitle above the map; scale bar, north arrow and key below it.
fn draw_header_footer(
    root: &Area,
    course: &Course,
    text: &MapText,
    scale: f64,
    (w, h): (u32, u32),
) -> Result<()> {
    let left = Pos::new(HPos::Left, VPos::Center);
    root.draw(&Text::new(
        text.title,
        (30, 40),
        font(TITLE_FONT_PX, true, INK).pos(left),
    ))
    .map_err(draw_err)?;
    let kind = if course.closed {
        "circuit, driven from the green arrow"
    } else {
        "open course, driven from the green arrow to the chequered finish"
    };
    let sub = format!(
        "{:.0} m, {kind}; grid {GRID_M:.0} m, north up",
        course.length_m
    );
    root.draw(&Text::new(
        sub,
        (30, 84),
        font(SUBTITLE_FONT_PX, false, INK).pos(left),
    ))
    .map_err(draw_err)?;

    let y = (h - FOOTER_BAND_PX / 2) as i32;
    let bar = (SCALE_BAR_M / scale).round() as i32;
    let x0 = 30;
    root.draw(&Rectangle::new(
        [(x0, y - 4), (x0 + bar, y + 4)],
        INK.filled(),
    ))
    .map_err(draw_err)?;
    root.draw(&Rectangle::new(
        [(x0 + bar / 2, y - 3), (x0 + bar, y + 3)],
        WHITE.filled(),
    ))
    .map_err(draw_err)?;
    for x in [x0, x0 + bar / 2, x0 + bar] {
        root.draw(&PathElement::new(
            vec![(x, y - 10), (x, y + 10)],
            INK.stroke_width(2),
        ))
        .map_err(draw_err)?;
    }
    let t = format!("{SCALE_BAR_M:.0} m");
    root.draw(&Text::new(
        t,
        (x0 + bar + 16, y),
        font(24, true, INK).pos(left),
    ))
    .map_err(draw_err)?;

    let nx = x0 + bar + 130;
    root.draw(&Polygon::new(
        vec![
            (nx, y - 22),
            (nx - 10, y + 8),
            (nx, y + 2),
            (nx + 10, y + 8),
        ],
        INK.filled(),
    ))
    .map_err(draw_err)?;
    root.draw(&Text::new(
        "N",
        (nx + 18, y - 6),
        font(24, true, INK).pos(left),
    ))
    .map_err(draw_err)?;

    let note = footer_note(text);
    let right = Pos::new(HPos::Right, VPos::Center);
    root.draw(&Text::new(
        note,
        (w as i32 - 30, y),
        font(NOTE_FONT_PX, false, GRID_TEXT).pos(right),
    ))
    .map_err(draw_err)?;
    Ok(())
}

/// The footer's note: where the map came from.
fn footer_note(text: &MapText) -> String {
    format!(
        "Drawn by lapsim from {} ({}); cones schematic, set beside the line",
        text.source, text.drawn_by
    )
}

/// Corners of a rectangle along `t` (length `a0..a1`) and across it (`b0..b1`) from `o`.
fn quad(
    o: Vector2<f64>,
    t: Vector2<f64>,
    n: Vector2<f64>,
    a: (f64, f64),
    b: (f64, f64),
) -> Vec<(i32, i32)> {
    [(a.0, b.0), (a.1, b.0), (a.1, b.1), (a.0, b.1)]
        .iter()
        .map(|&(u, v)| ipt(o + u * t + v * n))
        .collect()
}

fn take_points(taken: &mut Taken, pts: &[(i32, i32)], pad: f64) {
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for &(x, y) in pts {
        (x0, y0) = (x0.min(x as f64), y0.min(y as f64));
        (x1, y1) = (x1.max(x as f64), y1.max(y as f64));
    }
    taken.take(x0 - pad, y0 - pad, x1 + pad, y1 + pad);
}

/// The start gate (green bars either side of the line) with an arrow along the first
/// metres, and the finish gate (chequered bars) at the end of an open course.
fn draw_gates(root: &Area, taken: &mut Taken, course: &Course, spec: &TrackSpec) -> Result<()> {
    let half = course.half_px;
    let gate = (half + 3.0, half + 25.0);
    let (o, t, n) = (course.px[0], course.tangent(0.0), course.left(0.0));
    for side in [1.0, -1.0] {
        let Some(outer) = bar_reach(course, o, side * n, gate) else {
            continue;
        };
        let bar = quad(o, t, side * n, (-3.0, 3.0), (gate.0, outer));
        take_points(taken, &bar, 2.0);
        root.draw(&Polygon::new(bar, START.filled()))
            .map_err(draw_err)?;
    }
    // The arrow runs beside the first metres, on whichever side is free.
    let len = 70.0;
    let off = half + 18.0;
    let arrow = |side: f64| {
        let shaft = quad(o, t, side * n, (12.0, len - 18.0), (off - 3.5, off + 3.5));
        let tip = o + len * t + side * off * n;
        let head = vec![
            ipt(tip),
            ipt(tip - 22.0 * t + 11.0 * n),
            ipt(tip - 22.0 * t - 11.0 * n),
        ];
        (shaft, head)
    };
    let free = |side: f64| {
        let (s, hd) = arrow(side);
        let pts: Vec<_> = s.iter().chain(&hd).collect();
        let (x0, x1) = pts.iter().fold((f64::MAX, f64::MIN), |a, p| {
            (a.0.min(p.0 as f64), a.1.max(p.0 as f64))
        });
        let (y0, y1) = pts.iter().fold((f64::MAX, f64::MIN), |a, p| {
            (a.0.min(p.1 as f64), a.1.max(p.1 as f64))
        });
        taken.is_free(x0, y0, x1, y1)
    };
    // Never over the course: where neither side is free of labels and clearance, a side
    // whose arrow keeps off the line itself, else no arrow (the start of a tight turn).
    let off_line = |side: f64| {
        let (s, hd) = arrow(side);
        let mut pts: Vec<Vector2<f64>> = Vec::new();
        for w in s.windows(2).chain(std::iter::once(&[s[3], s[0]][..])) {
            for k in 0..=8 {
                let t = k as f64 / 8.0;
                let (a, b) = (w[0], w[1]);
                pts.push(Vector2::new(
                    a.0 as f64 + t * (b.0 - a.0) as f64,
                    a.1 as f64 + t * (b.1 - a.1) as f64,
                ));
            }
        }
        pts.extend(hd.iter().map(|p| Vector2::new(p.0 as f64, p.1 as f64)));
        pts.iter()
            .all(|q| course.px.iter().all(|p| (p - q).norm() > half + 2.0))
    };
    let side = if free(-1.0) || (!free(1.0) && off_line(-1.0)) {
        Some(-1.0)
    } else if free(1.0) || off_line(1.0) {
        Some(1.0)
    } else {
        None
    };
    if let Some(side) = side {
        let (shaft, head) = arrow(side);
        take_points(taken, &shaft, 2.0);
        take_points(taken, &head, 2.0);
        root.draw(&Polygon::new(shaft, START.filled()))
            .map_err(draw_err)?;
        root.draw(&Polygon::new(head, START.filled()))
            .map_err(draw_err)?;
    }
    place_text(root, taken, "START", font(26, true, START), o, -t)?;

    if spec.closed {
        return Ok(());
    }
    let end_s = course.length_m;
    let (o, t, n) = (
        *course.px.last().unwrap_or(&o),
        course.tangent(end_s),
        course.left(end_s),
    );
    let sq = 5.5;
    for side in [1.0, -1.0] {
        if bar_reach(course, o, side * n, (gate.0, gate.0 + 4.0 * sq)) != Some(gate.0 + 4.0 * sq) {
            continue;
        }
        let mut all = Vec::new();
        for row in 0..2 {
            for col in 0..4 {
                let a = (-sq + row as f64 * sq, row as f64 * sq);
                let b0 = gate.0 + col as f64 * sq;
                let corners = quad(o, t, side * n, a, (b0, b0 + sq));
                let colour = if (row + col) % 2 == 0 { INK } else { WHITE };
                all.extend(corners.iter().copied());
                root.draw(&Polygon::new(corners, colour.filled()))
                    .map_err(draw_err)?;
            }
        }
        let frame = quad(o, t, side * n, (-sq, sq), (gate.0, gate.0 + 4.0 * sq));
        let mut closed = frame.clone();
        closed.push(frame[0]);
        root.draw(&PathElement::new(closed, INK))
            .map_err(draw_err)?;
        take_points(taken, &all, 2.0);
    }
    place_text(root, taken, "FINISH", font(26, true, INK), o, t)
}

/// How far a gate bar from `o` along unit `dir` may reach, up to `gate.1`, before it
/// comes within the clearance of another part of the course (a gate is never drawn over
/// the line); `None` when not even `gate.0 + 4` px is free.
fn bar_reach(course: &Course, o: Vector2<f64>, dir: Vector2<f64>, gate: (f64, f64)) -> Option<f64> {
    let mut reach = None;
    let mut b = gate.0;
    while b <= gate.1 + 1e-9 {
        let q = o + b * dir;
        // The course's own end is `b` away (and `b` is past its clearance); anything
        // nearer is another part of it.
        let near = course
            .px
            .iter()
            .map(|p| (p - q).norm())
            .fold(f64::INFINITY, f64::min);
        if near < b - 1.0 {
            break;
        }
        reach = Some(b);
        b += 1.0;
    }
    reach
        .filter(|&r| r >= gate.0 + 4.0)
        .map(|r| if r + 1.0 > gate.1 { gate.1 } else { r })
}

/// A slalom cone at station `s`, beside the line on the inside of the turn round it.
fn draw_cone(
    root: &Area,
    taken: &mut Taken,
    course: &Course,
    (s, turn): (f64, Turn),
) -> Result<()> {
    let side = if turn == Turn::Left { 1.0 } else { -1.0 };
    let r = 6.0;
    let c = course.at(s) + side * (course.half_px + 3.0 + r) * course.left(s);
    taken.take(c.x - r - 2.0, c.y - r - 2.0, c.x + r + 2.0, c.y + r + 2.0);
    root.draw(&Circle::new(ipt(c), r as i32, CONE.filled()))
        .map_err(draw_err)?;
    root.draw(&Circle::new(ipt(c), r as i32, INK.stroke_width(1)))
        .map_err(draw_err)?;
    Ok(())
}

/// Turn numbers in circles (with "Hairpin", "Esses" or "Slalom" beside them) off the
/// outside of each turn, where they clear the line and each other.
fn draw_labels(root: &Area, taken: &mut Taken, course: &Course, feats: &[Feature]) -> Result<()> {
    let mut number = 0;
    for f in feats {
        let word = match f.kind {
            FeatureKind::Straight => continue,
            FeatureKind::Turn | FeatureKind::Complex => "",
            FeatureKind::Hairpin => "Hairpin",
            FeatureKind::Esses => "Esses",
            FeatureKind::Slalom => "Slalom",
        };
        number += 1;
        let mid = 0.5 * (f.start_m + f.end_m);
        // North up keeps left turns left on the map: the outside is the other side.
        let left = course.left(mid);
        let out = if f.turn == Some(Turn::Left) {
            -left
        } else {
            left
        };
        let label = if word.is_empty() {
            number.to_string()
        } else {
            format!("{number} {word}")
        };
        place_badge(root, taken, &label, course.at(mid), out)?;
    }
    Ok(())
}

/// Candidate centres around `anchor`, nearest first, within 75° of `dir`, then all round.
fn candidates(anchor: Vector2<f64>, dir: Vector2<f64>, extent: f64) -> Vec<Vector2<f64>> {
    let base = dir.y.atan2(dir.x);
    let mut out = Vec::new();
    for wide in [false, true] {
        let max_deg: i32 = if wide { 180 } else { 75 };
        for r in (0..40).map(|k| LINE_WIDTH_PX / 2.0 + CLEARANCE_PX + extent + 4.0 * k as f64) {
            for k in 0..=max_deg / 15 {
                for sign in [1.0, -1.0] {
                    let a = base + sign * (15 * k) as f64 * std::f64::consts::PI / 180.0;
                    out.push(anchor + r * Vector2::new(a.cos(), a.sin()));
                }
            }
        }
    }
    out
}

/// A label: a circled number and, after it, any word, placed where it is free.
fn place_badge(
    root: &Area,
    taken: &mut Taken,
    label: &str,
    anchor: Vector2<f64>,
    dir: Vector2<f64>,
) -> Result<()> {
    let (num, word) = label.split_once(' ').unwrap_or((label, ""));
    let r = 19.0;
    let word_style = font(24, true, LABEL);
    let (ww, _) = if word.is_empty() {
        (0, 0)
    } else {
        root.estimate_text_size(word, &word_style)
            .map_err(draw_err)?
    };
    let width = 2.0 * r
        + if word.is_empty() {
            0.0
        } else {
            8.0 + ww as f64
        };
    let (hw, hh) = (width / 2.0 + 3.0, r + 3.0);
    let extent = hw.min(hh);
    let Some(c) = candidates(anchor, dir, extent)
        .into_iter()
        .find(|c| taken.is_free(c.x - hw, c.y - hh, c.x + hw, c.y + hh))
    else {
        return Ok(());
    };
    taken.take(
        c.x - hw - 6.0,
        c.y - hh - 6.0,
        c.x + hw + 6.0,
        c.y + hh + 6.0,
    );
    let circle = Vector2::new(c.x - width / 2.0 + r, c.y);
    root.draw(&Circle::new(ipt(circle), r as i32, WHITE.filled()))
        .map_err(draw_err)?;
    root.draw(&Circle::new(ipt(circle), r as i32, LABEL.stroke_width(3)))
        .map_err(draw_err)?;
    let centre = Pos::new(HPos::Center, VPos::Center);
    // DejaVu's digits sit a little high of the centre plotters gives them.
    root.draw(&Text::new(
        num.to_string(),
        ipt(circle + Vector2::new(0.0, 2.0)),
        font(24, true, LABEL).pos(centre),
    ))
    .map_err(draw_err)?;
    if !word.is_empty() {
        let at = ipt(Vector2::new(circle.x + r + 8.0, c.y));
        root.draw(&Text::new(
            word.to_string(),
            at,
            word_style.pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(draw_err)?;
    }
    Ok(())
}

/// Text placed where it is free near `anchor`, preferably towards `dir`.
fn place_text(
    root: &Area,
    taken: &mut Taken,
    text: &str,
    style: TextStyle,
    anchor: Vector2<f64>,
    dir: Vector2<f64>,
) -> Result<()> {
    let (tw, th) = root.estimate_text_size(text, &style).map_err(draw_err)?;
    let (hw, hh) = (tw as f64 / 2.0 + 3.0, th as f64 / 2.0 + 3.0);
    let Some(c) = candidates(anchor, dir, hw.min(hh))
        .into_iter()
        .find(|c| taken.is_free(c.x - hw, c.y - hh, c.x + hw, c.y + hh))
    else {
        return Ok(());
    };
    taken.take(
        c.x - hw - 4.0,
        c.y - hh - 4.0,
        c.x + hw + 4.0,
        c.y + hh + 4.0,
    );
    let centre = Pos::new(HPos::Center, VPos::Center);
    root.draw(&Text::new(text.to_string(), ipt(c), style.pos(centre)))
        .map_err(draw_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: MapText<'static> = MapText {
        title: "t",
        name: "n",
        png_file: "t.png",
        source: "t.toml",
        drawn_by: "a test",
    };

    fn draw(toml_text: &str) -> Result<CourseMap> {
        let spec: TrackSpec = toml::from_str(toml_text).unwrap();
        course_map(&spec, &TEXT)
    }

    fn pixel(map: &CourseMap, (x, y): (u32, u32)) -> [u8; 3] {
        let img = image::load_from_memory(&map.png).unwrap().to_rgb8();
        img.get_pixel(x, y).0
    }

    #[test]
    fn every_shipped_track_draws_with_its_start_on_the_line() {
        for (name, text) in [
            ("skidpad", include_str!("../../tracks/skidpad.toml")),
            ("oval", include_str!("../../tracks/oval.toml")),
            ("slalom", include_str!("../../tracks/slalom.toml")),
            (
                "acceleration",
                include_str!("../../tracks/acceleration.toml"),
            ),
            (
                "u_turn_variable",
                include_str!("../../tracks/u_turn_variable.toml"),
            ),
        ] {
            let map = draw(text).unwrap();
            assert_eq!(pixel(&map, map.start_px), TRACK_COLOR, "{name}");
            assert!(map.size_px.0 <= MAX_SIDE_PX && map.size_px.1 <= MAX_SIDE_PX);
        }
    }

    #[test]
    fn a_course_too_large_to_draw_is_refused_not_drawn() {
        let e =
            draw("name = \"x\"\n[[piece]]\nkind = \"straight\"\nlength_m = 900000.0").unwrap_err();
        assert!(e.to_string().contains("do not fit"), "{e}");
    }

    #[test]
    fn the_slalom_cones_stand_at_the_apexes() {
        let f = features(&toml::from_str(include_str!("../../tracks/autocross.toml")).unwrap());
        let slalom = f.iter().find(|f| f.kind == FeatureKind::Slalom).unwrap();
        let sides: Vec<Turn> = slalom.cones.iter().map(|c| c.1).collect();
        use Turn::{Left as L, Right as R};
        assert_eq!(sides, [R, L, R, L, R]);
        assert!((slalom.cones[0].0 - slalom.start_m).abs() < 1e-9);
        assert!((slalom.cones[4].0 - slalom.end_m).abs() < 1e-9);
    }
}
