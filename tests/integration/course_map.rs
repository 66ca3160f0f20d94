//! The shipped course map `tracks/fsae_autocross.png` and its sidecar are current (drawn
//! from `tracks/autocross.toml` by today's code) and readable: the course in its own
//! colour, one line from the start pixel, at the sidecar's scale, north up.

use crate::common::repo;
use crate::map_fixture::{
    course_map, CourseMap, COLOR_TOLERANCE, FSAE_AUTOCROSS, MAX_AREA_PX, MAX_SIDE_PX, TRACK_COLOR,
};
use lapsim::track::generate::TrackSpec;

const REGENERATE: &str = "run `cargo run --release --example draw_fsae_autocross` and commit";

fn spec() -> TrackSpec {
    toml::from_str(&std::fs::read_to_string(repo("tracks/autocross.toml")).unwrap()).unwrap()
}

fn rendered() -> CourseMap {
    course_map(&spec(), &FSAE_AUTOCROSS).unwrap()
}

fn decode(png: &[u8]) -> image::RgbImage {
    image::load_from_memory_with_format(png, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8()
}

fn shipped_png() -> image::RgbImage {
    decode(&std::fs::read(repo("tracks/fsae_autocross.png")).unwrap())
}

fn sidecar() -> toml::Table {
    std::fs::read_to_string(repo("tracks/fsae_autocross.toml"))
        .unwrap()
        .parse()
        .unwrap()
}

fn is_course(p: [u8; 3], colour: [u8; 3], tolerance: u32) -> bool {
    let d2: u32 = p
        .iter()
        .zip(colour)
        .map(|(&a, b)| (a as i32 - b as i32).pow(2) as u32)
        .sum();
    d2 <= tolerance * tolerance
}

#[test]
fn the_shipped_map_and_sidecar_are_what_the_code_draws() {
    let map = rendered();
    let now = decode(&map.png);
    let shipped = shipped_png();
    assert_eq!(shipped.dimensions(), now.dimensions(), "{REGENERATE}");
    let differing = shipped
        .pixels()
        .zip(now.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(
        differing, 0,
        "pixels differ from a fresh render: {REGENERATE}"
    );
    let text = std::fs::read_to_string(repo("tracks/fsae_autocross.toml")).unwrap();
    assert_eq!(text, map.sidecar, "{REGENERATE}");
}

#[test]
fn the_sidecar_has_exactly_the_keys_the_importer_reads() {
    let table = sidecar();
    let mut keys: Vec<&str> = table.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "closed",
            "color_tolerance",
            "name",
            "reverse",
            "scale_m_per_px",
            "smoothing_m",
            "start_px",
            "track_color"
        ]
    );
    assert_eq!(table["track_color"].as_str(), Some("#D62728"));
    assert_eq!(
        table["color_tolerance"].as_integer(),
        Some(COLOR_TOLERANCE.into())
    );
    assert_eq!(table["closed"].as_bool(), Some(false));
    assert_eq!(table["reverse"].as_bool(), Some(false));
    assert!(table["scale_m_per_px"].as_float().is_some_and(|s| s > 0.0));
    assert_eq!(
        table["smoothing_m"].as_float(),
        Some(crate::map_fixture::SMOOTHING_M)
    );
}

#[test]
fn the_course_is_one_line_in_its_own_colour_from_the_start_pixel_at_scale_north_up() {
    let img = shipped_png();
    let table = sidecar();
    let (w, h) = img.dimensions();
    assert!(w <= MAX_SIDE_PX && h <= MAX_SIDE_PX && (w as u64 * h as u64) <= MAX_AREA_PX);
    assert!(w >= 1000 && h >= 1000, "{w} x {h}: a crisp map");
    let scale = table["scale_m_per_px"].as_float().unwrap();
    let start = table["start_px"].as_array().unwrap();
    let (sx, sy) = (
        start[0].as_integer().unwrap() as u32,
        start[1].as_integer().unwrap() as u32,
    );

    // The colour appears only on the course: nothing else comes within the tolerance.
    let near = img
        .pixels()
        .filter(|p| is_course(p.0, TRACK_COLOR, COLOR_TOLERANCE))
        .count();
    let exact = img.pixels().filter(|p| p.0 == TRACK_COLOR).count();
    assert_eq!(
        near, exact,
        "only the course line is near the course colour"
    );
    let spec = spec();
    let expected = spec.length_m() / scale * 10.0;
    assert!(
        (exact as f64 - expected).abs() < 0.15 * expected,
        "{exact} course pixels, about {expected:.0} expected for a 10 px line"
    );

    // One connected line, reached from the start pixel.
    assert_eq!(
        img.get_pixel(sx, sy).0,
        TRACK_COLOR,
        "start pixel on the course"
    );
    let mut seen = vec![false; (w * h) as usize];
    let mut stack = vec![(sx, sy)];
    seen[(sy * w + sx) as usize] = true;
    let mut reached = 0;
    while let Some((x, y)) = stack.pop() {
        reached += 1;
        for (dx, dy) in [
            (-1, -1),
            (0, -1),
            (1, -1),
            (-1, 0),
            (1, 0),
            (-1, 1),
            (0, 1),
            (1, 1),
        ] {
            let (nx, ny) = (x as i64 + dx, y as i64 + dy);
            if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                continue;
            }
            let (nx, ny) = (nx as u32, ny as u32);
            let i = (ny * w + nx) as usize;
            if !seen[i] && img.get_pixel(nx, ny).0 == TRACK_COLOR {
                seen[i] = true;
                stack.push((nx, ny));
            }
        }
    }
    assert_eq!(
        reached, exact,
        "every course pixel is connected to the start"
    );

    // Scale and orientation: every sampled point of the truth, placed from the start pixel
    // at the sidecar's scale with y up, is on the line.
    let pts = spec.points(1.0).unwrap();
    let off: Vec<_> = pts
        .iter()
        .map(|p| {
            let d = p - pts[0];
            (
                (sx as f64 + d.x / scale).round() as u32,
                (sy as f64 - d.y / scale).round() as u32,
            )
        })
        .filter(|&(x, y)| x >= w || y >= h || img.get_pixel(x, y).0 != TRACK_COLOR)
        .collect();
    assert!(
        off.is_empty(),
        "{} points off the line, e.g. {:?}",
        off.len(),
        off.first()
    );
}
