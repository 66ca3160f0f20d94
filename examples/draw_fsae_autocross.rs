//! Draws `tracks/fsae_autocross.png`, a handbook-style map of the generated autocross
//! course `tracks/autocross.toml`, and its sidecar `tracks/fsae_autocross.toml` (scale,
//! start pixel, course colour) that tells the image importer how to read it back.
//!
//! The course has the features of an FSAE autocross (rules D.8): straights of at most
//! 60 m, constant turns of 23–44 m diameter (and one tighter 90° corner of 18 m), two
//! hairpins (12 m and 14 m diameter on the driven line, more than the 9 m minimum
//! outside diameter), esses, a slalom of five cones 8.9 m apart (7.62–12.19 m allowed),
//! about 825 m, open (start and finish apart). It is a lapsim sample course, not an
//! event course. The map is drawn from exactly that piece list, so tests can compare a
//! track imported from the image with the generated truth;
//! `tests/integration/course_map.rs` checks that the shipped files are current.
//!
//! Drawn (by the fixture `tests/common/course_map.rs`): a 10 px red (#D62728) course line at 0.2 m/px
//! (1470 × 1734 px), north up, over a light-grey 10 m grid; a green start gate and arrow,
//! a chequered finish, numbered turns, orange slalom cones beside the line, a title and a
//! 20 m scale bar, none of them in the course colour or over the line.
//!
//! Run with `cargo run --release --example draw_fsae_autocross`; it also prints the
//! course's features against the rules.

#[path = "../tests/common/course_map.rs"]
mod course_map;

use course_map::{FeatureKind, FSAE_AUTOCROSS as TEXT};
use lapsim::track::generate::TrackSpec;
use std::path::Path;

fn main() -> lapsim::Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let source = root.join(TEXT.source);
    let text = std::fs::read_to_string(&source).map_err(|e| lapsim::Error::Io {
        path: source.clone(),
        action: "cannot read",
        source: e,
    })?;
    let spec: TrackSpec = toml::from_str(&text).map_err(|e| lapsim::Error::Parse {
        path: source.clone(),
        line: None,
        message: e.message().to_string(),
    })?;
    let map = course_map::course_map(&spec, &TEXT)?;
    let png = root.join("tracks/fsae_autocross.png");
    let sidecar = root.join("tracks/fsae_autocross.toml");
    lapsim::output::write_file(&png, &map.png)?;
    lapsim::output::write_file(&sidecar, map.sidecar.as_bytes())?;
    println!(
        "{}: {} x {} px at {} m/px, {} kB; start pixel {:?}",
        png.display(),
        map.size_px.0,
        map.size_px.1,
        map.scale_m_per_px,
        map.png.len() / 1024,
        map.start_px
    );
    println!("{}", sidecar.display());
    report(&spec);
    Ok(())
}

/// The course's features beside the FSAE rule limits.
fn report(spec: &TrackSpec) {
    println!(
        "{:.1} m, {}",
        spec.length_m(),
        if spec.closed { "closed" } else { "open" }
    );
    for f in course_map::features(spec) {
        let length = f.end_m - f.start_m;
        let d = 2.0 * f.min_radius_m;
        let (what, ok) = match f.kind {
            FeatureKind::Straight => (format!("straight {length:.1} m"), length <= 60.0),
            FeatureKind::Turn => (
                format!("turn, {d:.1} m diameter"),
                (23.0..=45.0).contains(&d),
            ),
            FeatureKind::Hairpin => (format!("hairpin, {d:.1} m diameter"), d >= 9.0),
            FeatureKind::Esses | FeatureKind::Complex => {
                (format!("{:?}, {d:.1} m diameter", f.kind), d >= 9.0)
            }
            FeatureKind::Slalom => {
                let n = f.cones.len();
                // Cones stand in a straight line: spacing along the line through the end
                // apexes (the car's line at the first and last cone).
                let step = 0.05;
                let pts = spec.points(step).unwrap_or_default();
                let at = |s: f64| pts.get((s / step).round() as usize).copied();
                let spacing = match (f.cones.first(), f.cones.last()) {
                    (Some(a), Some(b)) if n > 1 => match (at(a.0), at(b.0)) {
                        (Some(p), Some(q)) => (q - p).norm() / (n - 1) as f64,
                        _ => 0.0,
                    },
                    _ => 0.0,
                };
                (
                    format!("slalom, {n} cones {spacing:.2} m apart"),
                    (7.62..=12.19).contains(&spacing),
                )
            }
        };
        println!(
            "  {:>6.1}–{:>6.1} m  pieces {:>2}–{:>2}  {what}{}",
            f.start_m,
            f.end_m,
            f.pieces.start + 1,
            f.pieces.end,
            if ok {
                ""
            } else {
                "  <-- outside the rule range"
            }
        );
    }
}
