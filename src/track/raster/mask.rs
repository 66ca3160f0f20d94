//! Track stage: the colour mask of a course map and its connected pieces (thesis §2.6.2).
//!
//! The mask is a byte grid one pixel larger than the image on every side (the border is
//! never track), so the 8 neighbours of any track pixel can be read without bounds checks.

use super::Image;

/// Flag bit: the pixel is track (foreground).
pub(super) const FG: u8 = 1;
/// Flag bit: scratch mark (queued for thinning, visited while tracing).
pub(super) const MARK: u8 = 2;

/// A padded binary grid.
pub(super) struct Grid {
    /// Padded width, px (image width + 2).
    pub stride: usize,
    /// Flags per padded pixel.
    pub px: Vec<u8>,
}

impl Grid {
    /// Offsets of the 8 neighbours in ring order E, NE, N, NW, W, SW, S, SE (even = 4-neighbours).
    pub fn ring(&self) -> [isize; 8] {
        let s = self.stride as isize;
        [1, 1 - s, -s, -s - 1, -1, s - 1, s, s + 1]
    }

    /// Image coordinates of the centre of padded pixel `i` (x right, y down).
    pub fn centre(&self, i: usize) -> [f64; 2] {
        let (x, y) = (i % self.stride, i / self.stride);
        [x as f64 - 0.5, y as f64 - 0.5]
    }

    /// Bit `k` set for each foreground neighbour `k` (ring order) of pixel `i`.
    pub fn code(&self, i: usize, ring: &[isize; 8]) -> u8 {
        let mut c = 0u8;
        for (k, &o) in ring.iter().enumerate() {
            if self.px[i.wrapping_add_signed(o)] & FG != 0 {
                c |= 1 << k;
            }
        }
        c
    }
}

/// Squared RGB distance between two colours.
fn distance2(a: [u8; 3], b: [u8; 3]) -> u32 {
    (0..3)
        .map(|k| {
            let d = a[k] as i32 - b[k] as i32;
            (d * d) as u32
        })
        .sum()
}

/// The grid of pixels within `tolerance` of `colour` (transparent pixels are never track)
/// and the list of their padded indices in scan order.
pub(super) fn mask(img: &Image, colour: [u8; 3], tolerance: f64) -> (Grid, Vec<u32>) {
    let stride = img.width + 2;
    let mut px = vec![0u8; stride * (img.height + 2)];
    let limit = if tolerance.is_nan() {
        0
    } else {
        (tolerance.clamp(0.0, 442.0).powi(2)).floor() as u32
    };
    let mut list = Vec::new();
    for y in 0..img.height {
        let row = &img.rgba[y * img.width * 4..(y + 1) * img.width * 4];
        for (x, p) in row.chunks_exact(4).enumerate() {
            if p[3] >= 128 && distance2([p[0], p[1], p[2]], colour) <= limit {
                let i = (y + 1) * stride + x + 1;
                px[i] = FG;
                list.push(i as u32);
            }
        }
    }
    (Grid { stride, px }, list)
}

/// The 8-connected pieces of the mask.
pub(super) struct Pieces {
    /// Padded index of every track pixel, ascending.
    pub index: Vec<u32>,
    /// The piece of each pixel in `index`.
    pub piece: Vec<u32>,
    /// Pixels per piece.
    pub area: Vec<usize>,
}

impl Pieces {
    /// The piece of track pixel `i`.
    pub fn of(&self, i: usize) -> usize {
        match self.index.binary_search(&(i as u32)) {
            Ok(k) => self.piece[k] as usize,
            Err(_) => 0,
        }
    }
}

/// Label the 8-connected pieces of the mask (uses and then clears the MARK bit).
pub(super) fn pieces(grid: &mut Grid, list: &[u32]) -> Pieces {
    let ring = grid.ring();
    let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(list.len());
    let mut area = Vec::new();
    let mut stack = Vec::new();
    for &seed in list {
        if grid.px[seed as usize] & MARK != 0 {
            continue;
        }
        let label = area.len() as u32;
        let mut count = 0usize;
        grid.px[seed as usize] |= MARK;
        stack.push(seed as usize);
        while let Some(i) = stack.pop() {
            pairs.push((i as u32, label));
            count += 1;
            for &o in &ring {
                let j = i.wrapping_add_signed(o);
                if grid.px[j] & (FG | MARK) == FG {
                    grid.px[j] |= MARK;
                    stack.push(j);
                }
            }
        }
        area.push(count);
    }
    for &i in list {
        grid.px[i as usize] &= !MARK;
    }
    pairs.sort_unstable();
    Pieces {
        index: pairs.iter().map(|p| p.0).collect(),
        piece: pairs.iter().map(|p| p.1).collect(),
        area,
    }
}

/// A colour is saturated (not white, grey or black) when its channels differ by this much.
const SATURATED: u8 = 64;

/// The most common colours (5 bits per channel, reported as the mean of each bin) with
/// their share of the opaque pixels, the background (the most common bin, or the
/// transparency where most of the image is transparent) left out.
/// Saturated colours come first, since a course line is rarely grey.
pub(super) fn common_colours(img: &Image, count: usize) -> Vec<([u8; 3], f64)> {
    let n = img.width.saturating_mul(img.height);
    if n == 0 || img.rgba.len() < n.saturating_mul(4) {
        return Vec::new();
    }
    let mut bins = vec![[0u64; 4]; 1 << 15];
    let mut opaque = 0u64;
    for p in img.rgba[..n * 4].chunks_exact(4) {
        if p[3] < 128 {
            continue;
        }
        opaque += 1;
        let b = ((p[0] as usize >> 3) << 10) | ((p[1] as usize >> 3) << 5) | (p[2] as usize >> 3);
        let bin = &mut bins[b];
        bin[0] += 1;
        bin[1] += p[0] as u64;
        bin[2] += p[1] as u64;
        bin[3] += p[2] as u64;
    }
    let mut found: Vec<([u8; 3], u64)> = bins
        .iter()
        .filter(|b| b[0] > 0)
        .map(|b| {
            let mean = |s: u64| (s as f64 / b[0] as f64).round() as u8;
            ([mean(b[1]), mean(b[2]), mean(b[3])], b[0])
        })
        .collect();
    found.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    // The background is the most common opaque colour, unless most of the image is
    // transparent: then the transparency is the background and every colour is listed.
    if !found.is_empty() && opaque * 2 >= n as u64 {
        found.remove(0);
    }
    let saturated =
        |c: &[u8; 3]| c.iter().max().unwrap_or(&0) - c.iter().min().unwrap_or(&0) >= SATURATED;
    // Stable sort keeps the count order within each group; a saturated colour needs
    // 0.05 % of the image to be listed early (anti-aliasing leaves many rare shades).
    found.sort_by_key(|(c, k)| !(saturated(c) && k * 2000 >= opaque));
    // Anti-aliased shades of one colour count as that colour: a shade within 60 of a
    // colour already listed adds to its share instead of taking a place in the list.
    let mut listed: Vec<([u8; 3], u64)> = Vec::new();
    for (c, k) in found {
        let near = |d: &[u8; 3]| {
            let sq: i32 = (0..3).map(|i| (c[i] as i32 - d[i] as i32).pow(2)).sum();
            sq <= 60 * 60
        };
        match listed.iter_mut().find(|(d, _)| near(d)) {
            Some(entry) => entry.1 += k,
            None => listed.push((c, k)),
        }
    }
    listed
        .into_iter()
        .take(count)
        .map(|(c, k)| (c, k as f64 / opaque.max(1) as f64))
        .collect()
}

/// Share of the background pixels along the mask's edge (4-neighbours of a track pixel)
/// whose colour is part-way to the track colour (within twice the tolerance): about half
/// of them on an anti-aliased line, none on a hard-edged one.
pub(super) fn soft_edges(
    img: &Image,
    grid: &Grid,
    list: &[u32],
    colour: [u8; 3],
    tolerance: f64,
) -> f64 {
    let ring = grid.ring();
    let soft = if tolerance.is_nan() {
        0
    } else {
        ((2.0 * tolerance).clamp(0.0, 442.0).powi(2)).floor() as u32
    };
    let (mut edge, mut partial) = (0usize, 0usize);
    for &i in list.iter().step_by(3) {
        for k in (0..8).step_by(2) {
            let j = (i as usize).wrapping_add_signed(ring[k]);
            if grid.px[j] & FG != 0 {
                continue;
            }
            let (x, y) = (j % grid.stride, j / grid.stride);
            if x == 0 || y == 0 || x > img.width || y > img.height {
                continue;
            }
            let p = &img.rgba[((y - 1) * img.width + x - 1) * 4..][..4];
            edge += 1;
            if p[3] >= 128 && distance2([p[0], p[1], p[2]], colour) <= soft {
                partial += 1;
            }
        }
    }
    if edge == 0 {
        0.0
    } else {
        partial as f64 / edge as f64
    }
}
