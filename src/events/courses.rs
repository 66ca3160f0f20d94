//! The courses the rules define by their dimensions: the acceleration straight with its
//! staging, and the skidpad's figure eight driven as a track (entry, two laps right, two
//! left, exit), with where the timed laps begin and end. Pure.

use super::rules::{AccelerationRules, SkidpadRules};
use crate::error::{Error, Result};
use crate::track::generate::{Piece, TrackSpec, Turn};
use crate::track::Track;

fn build(spec: &TrackSpec, element_length_m: f64) -> Result<Track> {
    spec.track(element_length_m).map_err(|bad| Error::Track {
        source_name: spec.name.clone(),
        message: format!("{}: {}", bad.key, bad.message),
    })
}

/// The acceleration run: the staging distance, then the timed length, in a straight line.
pub fn acceleration(rules: &AccelerationRules, element_length_m: f64) -> Result<Track> {
    let spec = TrackSpec {
        name: format!("Acceleration {} m", rules.length_m),
        closed: false,
        piece: vec![Piece::Straight {
            length_m: rules.staging_m + rules.length_m,
        }],
        points_m: None,
    };
    build(&spec, element_length_m)
}

/// Where timing starts and stops on the acceleration run, m from the car's staged front.
pub fn acceleration_window(rules: &AccelerationRules) -> (f64, f64) {
    (rules.staging_m, rules.staging_m + rules.length_m)
}

fn skidpad_spec(rules: &SkidpadRules) -> TrackSpec {
    let r = rules.path_radius_m();
    let circle = |turn| Piece::Arc {
        radius_m: r,
        angle_deg: 720.0,
        turn,
    };
    TrackSpec {
        name: "Skidpad figure eight".into(),
        closed: false,
        piece: vec![
            Piece::Straight {
                length_m: rules.entry_m,
            },
            circle(Turn::Right),
            circle(Turn::Left),
            Piece::Straight {
                length_m: rules.exit_m,
            },
        ],
        points_m: None,
    }
}

/// The figure eight: from rest along the entry straight into the crossing, two laps of
/// the right circle, two of the left (the circles touch at the crossing, so the line runs
/// straight on from one into the other), then out along the exit straight.
pub fn skidpad(rules: &SkidpadRules, element_length_m: f64) -> Result<Track> {
    build(&skidpad_spec(rules), element_length_m)
}

/// Where the two timed laps (the second of each circle) begin and end on `track` built by
/// [`skidpad`], m. The sampled line is a few parts in 10⁴ shorter than the pieces (chords
/// of the arcs), so the pieces' distances are scaled to it.
pub fn skidpad_windows(rules: &SkidpadRules, track: &Track) -> [(f64, f64); 2] {
    let spec = skidpad_spec(rules);
    let scale = track.length_m() / spec.length_m();
    let lap = 2.0 * std::f64::consts::PI * rules.path_radius_m();
    let at = |laps: f64| (rules.entry_m + laps * lap) * scale;
    [(at(1.0), at(2.0)), (at(3.0), at(4.0))]
}
