//! Track stage: a course map image turned into an ordered centre line in pixels (thesis
//! §2.6.2; MODEL.md §2).
//!
//! The thesis picks the pixels of the track colour and chains them nearest-neighbour
//! from a start point. That derails on a thick line (it zig-zags across it) and at a
//! crossing, so here the colour mask is thinned to a one-pixel skeleton, the skeleton
//! becomes a graph of branches, and the graph is walked straight through crossings:
//!
//! 1. mask: pixels within [`RasterOptions::tolerance`] (RGB distance) of the colour;
//! 2. thin to a skeleton (topology-preserving, so no piece breaks or vanishes);
//! 3. graph: whiskers (from a thick line's bumps, arrow heads) pruned, small holes
//!    closed, the two halves of a thick crossing merged;
//! 4. pieces that are not line-like (specks, flags, icons, text) are dropped, ends that
//!    face each other across a small gap are bridged, and the largest connected line is
//!    kept;
//! 5. the walk: at each junction the branch that keeps the direction; the skeleton's
//!    bend into a junction is replaced by a straight join;
//! 6. sub-pixel centring: each point moves across the line to the centroid of its
//!    colour-weighted cross-section (anti-aliased edges carry the sub-pixel position);
//!    then a twiced Gaussian along the line (σ 8 px) takes out the rest of the pixel
//!    staircase without shrinking constant turns.
//!
//! Pure: no files, no printing; the caller decodes the image and converts pixels to
//! metres (y is down here, so a caller flips it: `y_m = (height − y_px) · scale`).

mod centre;
mod graph;
mod mask;
mod thin;
mod walk;

use crate::error::RasterError;
use graph::{dist, polyline_px, Graph, Px, Sizes};
use nalgebra::Point2;

/// Default colour tolerance (RGB distance): a pixel at least about 70 % covered by a
/// saturated line on white passes, a grey grid line or a paler shade (pink) does not.
pub const DEFAULT_TOLERANCE: f64 = 100.0;

/// Largest image accepted, pixels (the caller limits images to this too).
pub const MAX_PIXELS: usize = 50_000_000;

/// An RGBA8 image, row-major, y down.
#[derive(Debug, Clone, Copy)]
pub struct Image<'a> {
    /// Width, px.
    pub width: usize,
    /// Height, px.
    pub height: usize,
    /// 4 bytes per pixel (R, G, B, A), rows top to bottom.
    pub rgba: &'a [u8],
}

/// What to extract and how.
#[derive(Debug, Clone, PartialEq)]
pub struct RasterOptions {
    /// The track colour.
    pub colour: [u8; 3],
    /// Euclidean distance in RGB (0..=441); pixels within it are track.
    pub tolerance: f64,
    /// Image pixel coordinates (x right, y down): a circuit starts at its centre-line
    /// point nearest this, an open course at its end nearest this.
    pub start_px: Option<[f64; 2]>,
    /// Drive the other way (a circuit keeps its start point).
    pub reverse: bool,
    /// Force closed or open; `None` detects it (a loop in the skeleton is a circuit).
    pub closed: Option<bool>,
    /// Metres per pixel, when known: the smoothing along the line is then set in metres
    /// (the length of the shortest feature a course has), else in pixels.
    pub m_per_px: Option<f64>,
}

impl RasterOptions {
    /// Options for a line of `colour`, all else default.
    pub fn new(colour: [u8; 3]) -> RasterOptions {
        RasterOptions {
            colour,
            tolerance: DEFAULT_TOLERANCE,
            start_px: None,
            reverse: false,
            closed: None,
            m_per_px: None,
        }
    }
}

/// The ordered centre line found in an image.
#[derive(Debug, Clone, PartialEq)]
pub struct Extraction {
    /// Ordered centre line in image pixel coordinates (x right, y down); pixel (col, row)
    /// has its centre at (col + 0.5, row + 0.5). A closed line does not repeat its first
    /// point. Points are about 1 px apart.
    pub points_px: Vec<Point2<f64>>,
    /// A circuit (detected, or forced by [`RasterOptions::closed`]).
    pub closed: bool,
    /// What was dropped or bridged, one line each.
    pub notes: Vec<String>,
    /// Pixels of the track colour.
    pub track_px: usize,
    /// Typical line width, px (track area over skeleton length).
    pub line_width_px: f64,
    /// The line's edges are anti-aliased (blended into the background), not hard.
    pub anti_aliased: bool,
    /// Width of the (twiced) Gaussian along the line that took out the pixel
    /// staircase, px.
    pub smoothing_px: f64,
    /// Estimated RMS error of the centre line's points across the line, px.
    pub position_noise_px: f64,
}

/// The colour as `#RRGGBB`.
pub fn hex(c: [u8; 3]) -> String {
    format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2])
}

/// Colours as `#RRGGBB (12.3 %), …` for a message.
pub fn colour_list(colours: &[([u8; 3], f64)]) -> String {
    colours
        .iter()
        .map(|(c, share)| format!("{} ({:.1} %)", hex(*c), share * 100.0))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The most common colours with their share of the image (a fraction, 0–1), the
/// background (the most common colour) left out; saturated colours first. Shades are
/// binned at 5 bits per channel and each bin reported as its mean colour.
pub fn common_colours(img: &Image, count: usize) -> Vec<([u8; 3], f64)> {
    mask::common_colours(img, count)
}

/// A whole number with thin groups of three ("1 240").
pub(crate) fn grouped(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (k, ch) in s.chars().enumerate() {
        if k > 0 && (s.len() - k).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(ch);
    }
    out
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// The ordered centre line of the track colour's pixels.
///
/// Errors ([`RasterError`], one sentence each): an empty, oversized or short buffer; no
/// pixel of the colour; the colour covering most of the image; no line-like piece.
pub fn extract(img: &Image, opts: &RasterOptions) -> Result<Extraction, RasterError> {
    let n = img.width.saturating_mul(img.height);
    if img.width == 0 || img.height == 0 {
        return Err(RasterError::Empty);
    }
    if n > MAX_PIXELS {
        return Err(RasterError::TooLarge {
            pixels: n,
            limit: MAX_PIXELS,
        });
    }
    if img.rgba.len() < n * 4 {
        return Err(RasterError::ShortBuffer {
            bytes: img.rgba.len(),
            width: img.width,
            height: img.height,
            needed: n * 4,
        });
    }
    let (mut grid, list) = mask::mask(img, opts.colour, opts.tolerance);
    let track_px = list.len();
    if track_px == 0 {
        let common = common_colours(img, 6);
        return Err(RasterError::NoTrackColour {
            colour: opts.colour,
            tolerance: opts.tolerance,
            common: if common.is_empty() {
                "the image has a single colour".to_string()
            } else {
                format!("the most common colours are {}", colour_list(&common))
            },
        });
    }
    if track_px * 2 > n {
        return Err(RasterError::Background {
            percent: 100.0 * track_px as f64 / n as f64,
            colour: opts.colour,
            tolerance: opts.tolerance,
        });
    }
    let anti_aliased = mask::soft_edges(img, &grid, &list, opts.colour, opts.tolerance) >= 0.25;
    let pieces = mask::pieces(&mut grid, &list);
    let skeleton = thin::thin(&mut grid, &list);
    let mut g = Graph::build(&mut grid, &skeleton, &pieces);
    drop(grid);
    let not_a_line = || RasterError::NotALine {
        track_px,
        colour: opts.colour,
        tolerance: opts.tolerance,
    };

    // Line width from the piece with the longest skeleton: area over length.
    let n_pieces = pieces.area.len();
    let piece_len = |g: &Graph| {
        let mut len = vec![0.0; n_pieces];
        for e in g.edges.iter().filter(|e| e.alive) {
            len[g.nodes[e.a].piece] += e.len_px;
        }
        len
    };
    let raw = piece_len(&g);
    let longest = (0..n_pieces)
        .max_by(|&a, &b| raw[a].total_cmp(&raw[b]).then(b.cmp(&a)))
        .ok_or_else(not_a_line)?;
    if raw[longest] < 2.0 {
        return Err(not_a_line());
    }
    let width_px = (pieces.area[longest] as f64 / raw[longest]).max(1.0);
    let sizes = Sizes::for_width(width_px);
    g.simplify(&sizes);

    // Line-like pieces (long for their area: length / width ≥ 8) may be bridged.
    let len = piece_len(&g);
    let line_like: Vec<bool> = (0..n_pieces)
        .map(|p| len[p] >= 3.0 * width_px + 6.0 && len[p] * len[p] >= 8.0 * pieces.area[p] as f64)
        .collect();
    let bridges = g.bridge(&sizes, &line_like);
    let mut notes: Vec<String> = bridges
        .iter()
        .map(|(gap, at)| format!("bridged a {gap:.0} px gap at ({:.0}, {:.0})", at[0], at[1]))
        .collect();

    // The largest connected line is the track.
    let (group, n_groups) = g.groups();
    let mut group_len = vec![0.0; n_groups];
    for e in g.edges.iter().filter(|e| e.alive) {
        group_len[group[g.find(e.a)]] += e.len_px;
    }
    let main = (0..n_groups)
        .max_by(|&a, &b| group_len[a].total_cmp(&group_len[b]).then(b.cmp(&a)))
        .ok_or_else(not_a_line)?;
    if group_len[main] < (4.0 * width_px).max(10.0) {
        return Err(not_a_line());
    }
    let mut kept = vec![false; n_pieces];
    for (k, node) in g.nodes.iter().enumerate() {
        if group[g.find(k)] == main {
            kept[node.piece] = true;
        }
    }
    notes.extend(dropped_notes(
        &pieces.area,
        &kept,
        &line_like,
        &len,
        width_px,
    ));

    g.mark_junctions(&sizes, width_px);
    // Walk it from the start end (open) or from a deterministic node (a loop).
    let deg = g.degrees();
    let in_main = |k: usize| g.find(k) == k && group[k] == main;
    let ends: Vec<usize> = (0..g.nodes.len())
        .filter(|&k| in_main(k) && deg[k] == 1)
        .collect();
    let looped = ends.is_empty();
    let closed = opts.closed.unwrap_or(looped);
    let key = |p: Px| (p[0], p[1]);
    let start = if looped {
        (0..g.nodes.len())
            .filter(|&k| in_main(k) && deg[k] > 0)
            .min_by(|&a, &b| {
                key(g.nodes[a].pos)
                    .partial_cmp(&key(g.nodes[b].pos))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
    } else {
        match opts.start_px {
            Some(s) => ends
                .iter()
                .copied()
                .min_by(|&a, &b| dist(g.nodes[a].pos, s).total_cmp(&dist(g.nodes[b].pos, s))),
            // The end nearest the image's left edge (then the top).
            None => ends.iter().copied().min_by(|&a, &b| {
                key(g.nodes[a].pos)
                    .partial_cmp(&key(g.nodes[b].pos))
                    .unwrap_or(std::cmp::Ordering::Equal)
            }),
        }
    }
    .ok_or_else(not_a_line)?;
    let steps = walk::walk(&g, start, &sizes, None);
    // Crossings (four branches) the walk passed: each is driven straight through, twice.
    let crossings: Vec<Px> = (0..g.nodes.len())
        .filter(|&k| in_main(k) && deg[k] == 4)
        .map(|k| g.nodes[k].pos)
        .collect();
    if let Some(at) = crossings.first() {
        notes.push(format!(
            "drove straight through {} (the continuation that turns least), e.g. at ({:.0}, {:.0}): \
             the line crosses itself there",
            plural(crossings.len(), "crossing", "crossings"),
            at[0],
            at[1]
        ));
    }
    let walked: f64 = steps.iter().map(|s| g.edges[s.edge].len_px).sum();
    let left = group_len[main] - walked;
    let unused = (0..g.edges.len())
        .filter(|&k| g.edges[k].alive && group[g.find(g.edges[k].a)] == main)
        .count()
        .saturating_sub(steps.len());
    if unused > 0 && left > sizes.spur_px {
        notes.push(format!(
            "left out {} of {left:.0} px in all that the walk (straight through crossings) \
             does not pass",
            plural(unused, "side branch", "side branches")
        ));
    }
    let (line, joined) = walk::assemble(&g, &steps, &sizes, looped);
    let line = centre::refine(
        img,
        opts.colour,
        opts.tolerance,
        &line,
        &joined,
        looped,
        width_px,
    );
    let mut line = walk::uniform(&line, looped, 1.0);
    if !looped {
        // (Within the cap of a stroke's end the cross-section is the cap's: the centring
        // pulled the last points sideways by up to half a width, and the smoothing, which
        // keeps the end point, bent them into a hook: +2.4 % on a lap ending on a straight
        // drawn 1 m wide at 0.05 m/px.)
        walk::straighten_ends(&mut line, width_px);
    }
    let edge_px = edge_noise_px(width_px, anti_aliased);
    let sigma_px = smoothing_px(width_px, edge_px, opts.m_per_px);
    let mut pts = walk::smooth_twice(&line, looped, sigma_px);
    if pts.len() < 3 {
        return Err(not_a_line());
    }

    if looped {
        // Start at the point nearest start_px, else the leftmost (then topmost) point;
        // anticlockwise as drawn unless reversed.
        let i0 = match opts.start_px {
            Some(s) => nearest(&pts, s),
            None => (0..pts.len())
                .min_by(|&a, &b| {
                    key(pts[a])
                        .partial_cmp(&key(pts[b]))
                        .unwrap_or(std::cmp::Ordering::Equal)
                })
                .unwrap_or(0),
        };
        pts.rotate_left(i0);
        // Shoelace with y down: positive is clockwise as drawn.
        let area: f64 = (0..pts.len())
            .map(|i| {
                let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        if (area > 0.0) != opts.reverse {
            pts[1..].reverse();
        }
    } else if opts.reverse {
        pts.reverse();
    }
    if let Some(s) = opts.start_px {
        let d = dist(pts[0], s);
        if d > 3.0 * width_px + 3.0 {
            notes.push(if looped {
                    format!(
                        "the start ({:.0}, {:.0}) is {d:.0} px from the line; it starts at ({:.0}, {:.0})",
                        s[0], s[1], pts[0][0], pts[0][1]
                    )
                } else {
                    format!(
                        "an open course starts at an end: the end nearer ({:.0}, {:.0}) is ({:.0}, {:.0}), {d:.0} px away",
                        s[0], s[1], pts[0][0], pts[0][1]
                    )
                });
        }
    }
    debug_assert!(polyline_px(&pts) > 0.0);
    Ok(Extraction {
        points_px: pts.iter().map(|p| Point2::new(p[0], p[1])).collect(),
        closed,
        notes,
        track_px,
        line_width_px: width_px,
        anti_aliased,
        smoothing_px: sigma_px,
        // What is left of the edge noise after the smoothing along the line: a
        // Gaussian of σ px averages about 2√π σ pixels; the staircase is correlated
        // along the line, so half of that counts.
        position_noise_px: edge_px / (std::f64::consts::PI.sqrt() * sigma_px).max(1.0).sqrt(),
    })
}

/// RMS error of a cross-section's mid-point, px, before any smoothing along the line.
/// A hard edge is only known to the pixel (uniform over one: 1/√12 px) and the centre
/// averages two edges (÷√2); an anti-aliased edge carries its position in the coverage,
/// finer than that; but what the centring leaves of it (sampling, tangent errors) laps
/// best treated as 0.1 px (measured: examples/map_accuracy.rs). A hairline
/// (under 2 px) has no edge of its own: its pixels are the whole line.
fn edge_noise_px(width_px: f64, anti_aliased: bool) -> f64 {
    let hard = (1.0 / 12f64).sqrt();
    if width_px < 2.0 {
        hard
    } else if anti_aliased {
        0.1
    } else {
        hard / 2f64.sqrt()
    }
}

/// Gaussian width along the line (twiced, so constant turns keep their radius), px.
///
/// The centring leaves the staircase of the edges: a cross-section's mid-point is off by
/// up to `edge_px` at wavelengths of 1/slope pixels. A Gaussian of σ takes a ripple of
/// amplitude A and any wavelength to a curvature of at most about 0.5 A / (e σ²) per
/// pixel, i.e. 0.18 (A / 0.25 px) · scale / σ_m² per metre: σ_m is chosen to bring that
/// to 0.01 /m (a false R 100 m on a straight, 5 % of a R 4.6 m hairpin), and at most
/// 2 m (which still keeps a R 4.6 m hairpin's radius, twiced). With no scale (a map
/// scaled to a track length), 8 px (14 px for a hairline).
fn smoothing_px(width_px: f64, edge_px: f64, m_per_px: Option<f64>) -> f64 {
    match m_per_px.filter(|m| m.is_finite() && *m > 0.0) {
        Some(m) => {
            let sigma_m = (0.184 * (edge_px / 0.25) * m / 0.01).sqrt().min(2.0);
            (sigma_m / m).clamp(2.0, 60.0)
        }
        None => {
            if width_px < 2.0 {
                14.0
            } else {
                8.0
            }
        }
    }
}

/// Index of the point nearest `s`.
fn nearest(pts: &[Px], s: Px) -> usize {
    (0..pts.len())
        .min_by(|&a, &b| dist(pts[a], s).total_cmp(&dist(pts[b], s)))
        .unwrap_or(0)
}

/// One line for the pieces left out: specks and blobs (icons, text), then line pieces
/// that no gap bridge joins to the track.
fn dropped_notes(
    area: &[usize],
    kept: &[bool],
    line_like: &[bool],
    len: &[f64],
    width_px: f64,
) -> Vec<String> {
    let speck = (2.0 * width_px * width_px).max(16.0);
    let (mut specks, mut blobs, mut small_px) = (0, 0, 0);
    let (mut lines, mut line_px, mut longest) = (0, 0, 0.0f64);
    for p in (0..area.len()).filter(|&p| !kept[p]) {
        if line_like[p] {
            lines += 1;
            line_px += area[p];
            longest = longest.max(len[p]);
        } else {
            if (area[p] as f64) < speck {
                specks += 1;
            } else {
                blobs += 1;
            }
            small_px += area[p];
        }
    }
    let mut notes = Vec::new();
    if specks + blobs > 0 {
        let what = match (specks, blobs) {
            (0, b) => plural(b, "blob", "blobs"),
            (k, 0) => plural(k, "speck", "specks"),
            (k, b) => format!(
                "{} and {}",
                plural(k, "speck", "specks"),
                plural(b, "blob", "blobs")
            ),
        };
        notes.push(format!(
            "dropped {what} (flags, icons, text) of {} px in all",
            grouped(small_px)
        ));
    }
    if lines > 0 {
        notes.push(format!(
            "dropped {} of {} px that do not join the track (the longest {longest:.0} px long)",
            plural(lines, "line piece", "line pieces"),
            grouped(line_px)
        ));
    }
    notes
}

#[cfg(test)]
mod tests {
    use super::*;

    const RED: [u8; 3] = [255, 0, 0];

    fn white(w: usize, h: usize) -> Vec<u8> {
        vec![255; w * h * 4]
    }

    fn put(buf: &mut [u8], w: usize, x: usize, y: usize, c: [u8; 3]) {
        buf[(y * w + x) * 4..][..3].copy_from_slice(&c);
    }

    fn run(w: usize, h: usize, buf: &[u8], opts: &RasterOptions) -> Result<Extraction, String> {
        extract(
            &Image {
                width: w,
                height: h,
                rgba: buf,
            },
            opts,
        )
        .map_err(|e| e.to_string())
    }

    /// A ring of radius `r` px, `t` px thick, hard-edged.
    fn ring(w: usize, h: usize, r: f64, t: f64) -> Vec<u8> {
        let mut b = white(w, h);
        let c = [w as f64 / 2.0, h as f64 / 2.0];
        for y in 0..h {
            for x in 0..w {
                let d = (x as f64 + 0.5 - c[0]).hypot(y as f64 + 0.5 - c[1]);
                if (d - r).abs() <= t / 2.0 {
                    put(&mut b, w, x, y, RED);
                }
            }
        }
        b
    }

    #[test]
    fn degenerate_images_give_errors_not_panics() {
        let o = RasterOptions::new(RED);
        assert!(run(0, 0, &[], &o).unwrap_err().contains("empty"));
        assert!(run(10, 10, &[0; 12], &o).unwrap_err().contains("buffer"));
        let big = Image {
            width: 1 << 20,
            height: 1 << 20,
            rgba: &[],
        };
        assert!(matches!(
            extract(&big, &o),
            Err(RasterError::TooLarge { .. })
        ));
        assert!(extract(&big, &o).unwrap_err().to_string().contains("limit"));
        let huge = Image {
            width: usize::MAX,
            height: 3,
            rgba: &[],
        };
        assert!(extract(&huge, &o).is_err());
        // No track colour: the message lists the colours there are.
        let mut b = white(20, 10);
        put(&mut b, 20, 3, 3, [0, 0, 255]);
        let e = run(20, 10, &b, &o).unwrap_err();
        assert!(e.starts_with("no pixel is within 100 of #FF0000"), "{e}");
        assert!(e.contains("#0000FF"), "{e}");
        // All track colour, a single pixel, a 1 px wide image, a short stub.
        let all = [255, 0, 0, 255].repeat(50 * 40);
        assert!(run(50, 40, &all, &o).unwrap_err().contains("background"));
        let mut one = white(9, 9);
        put(&mut one, 9, 4, 4, RED);
        assert!(run(9, 9, &one, &o)
            .unwrap_err()
            .contains("do not form a line"));
        let mut column = white(1, 200);
        for y in 20..100 {
            put(&mut column, 1, 0, y, RED);
        }
        let ex = run(1, 200, &column, &o).unwrap();
        assert!(!ex.closed);
        let len: f64 = ex.points_px.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        assert!((len - 79.0).abs() < 3.0, "{len}");
        assert!(
            ex.points_px[0].y < 25.0,
            "starts at the top: {}",
            ex.points_px[0]
        );
        let mut stub = white(30, 30);
        for x in 10..13 {
            put(&mut stub, 30, x, 10, RED);
        }
        assert!(run(30, 30, &stub, &o).is_err());
        // Odd options.
        let r = ring(80, 80, 30.0, 4.0);
        for tolerance in [f64::NAN, -5.0, 1e9] {
            let _ = run(
                80,
                80,
                &r,
                &RasterOptions {
                    tolerance,
                    ..o.clone()
                },
            );
        }
        let _ = run(
            80,
            80,
            &r,
            &RasterOptions {
                start_px: Some([f64::NAN, 1e300]),
                ..o.clone()
            },
        );
    }

    #[test]
    fn random_noise_never_panics() {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        for size in [(1, 1), (2, 3), (17, 5), (64, 48)] {
            for density in [0.05, 0.3, 0.6] {
                let (w, h) = size;
                let mut b = white(w, h);
                for y in 0..h {
                    for x in 0..w {
                        state ^= state << 13;
                        state ^= state >> 7;
                        state ^= state << 17;
                        if (state % 1000) as f64 / 1000.0 < density {
                            put(&mut b, w, x, y, RED);
                        }
                    }
                }
                let _ = run(w, h, &b, &RasterOptions::new(RED));
            }
        }
    }

    #[test]
    fn a_ring_is_a_closed_line_of_its_circumference() {
        let r = ring(200, 160, 60.0, 5.0);
        let ex = run(200, 160, &r, &RasterOptions::new(RED)).unwrap();
        assert!(ex.closed);
        assert!(ex.notes.is_empty(), "{:?}", ex.notes);
        let p = &ex.points_px;
        let len: f64 = (0..p.len())
            .map(|i| (p[(i + 1) % p.len()] - p[i]).norm())
            .sum();
        let want = 2.0 * std::f64::consts::PI * 60.0;
        assert!((len - want).abs() < 0.01 * want, "{len} vs {want}");
        for q in p {
            let d = (q.x - 100.0).hypot(q.y - 80.0);
            assert!((d - 60.0).abs() < 0.6, "{q} is {d} px from the centre");
        }
        // Starts at the leftmost point, anticlockwise as drawn (y down: first step down).
        assert!(p[0].x < 41.0 && p[5].y > p[0].y, "{} {}", p[0], p[5]);
        // Forced open: same points, not closed; reverse keeps the start.
        let rev = run(
            200,
            160,
            &r,
            &RasterOptions {
                reverse: true,
                ..RasterOptions::new(RED)
            },
        )
        .unwrap();
        assert_eq!(rev.points_px[0], p[0]);
        assert!(rev.points_px[5].y < p[0].y);
    }

    #[test]
    fn common_colours_skip_the_background_and_list_saturated_first() {
        let (w, h) = (100, 100);
        let mut b = white(w, h);
        for y in 0..h {
            for x in 0..w {
                if x % 10 == 0 {
                    put(&mut b, w, x, y, [180, 180, 180]);
                } else if y == 50 {
                    put(&mut b, w, x, y, [230, 10, 10]);
                }
            }
        }
        let c = common_colours(
            &Image {
                width: w,
                height: h,
                rgba: &b,
            },
            5,
        );
        assert_eq!(c.len(), 2, "{c:?}");
        assert_eq!(hex(c[0].0), "#E60A0A");
        assert!((c[0].1 - 0.009).abs() < 1e-9, "{c:?}");
        assert_eq!(hex(c[1].0), "#B4B4B4");
        assert_eq!(colour_list(&c[..1]), "#E60A0A (0.9 %)");
        assert_eq!(grouped(1240), "1 240");
        assert_eq!(grouped(12), "12");
    }
}
