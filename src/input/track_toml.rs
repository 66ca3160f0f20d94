//! Generated-track files (the thesis' debugging map creator): TOML pieces → [`Track`],
//! with what lies under each piece (`grade_pct`, `grade_end_pct`, `z_m`, `bank_deg`,
//! `grip_factor`) and `[[sector]]` lines (issue 17).

use super::text::{invalid, parse_toml, read_text};
use super::TrackOptions;
use crate::car::InvalidKey;
use crate::error::{Error, Result};
use crate::track::generate::{PieceRoad, SectorSpec, TrackSpec, ROAD_KEYS};
use crate::track::surface::{Surface, SurfaceFit};
use crate::track::Track;
use serde::Deserialize;
use std::path::Path;

/// A generated track read: the track (with its road), the road as a surface by distance
/// (for a rebuild), and what [`Track::with_surface`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Generated {
    /// The track.
    pub track: Track,
    /// What lies along it, `None`: a level track.
    pub surface: Option<Surface>,
    /// What the road came to.
    pub fit: Option<SurfaceFit>,
}

/// Read a track TOML and build its elements at the requested element length.
pub fn load(path: &Path, opts: &TrackOptions) -> Result<Track> {
    Ok(load_generated(path, opts)?.track)
}

/// [`load`], with the road beside the track.
pub fn load_generated(path: &Path, opts: &TrackOptions) -> Result<Generated> {
    parse_generated(path, &read_text(path)?, opts)
}

/// [`load`] from the file's text; `path` is used in messages only.
pub fn parse(path: &Path, text: &str, opts: &TrackOptions) -> Result<Track> {
    Ok(parse_generated(path, text, opts)?.track)
}

/// The spec, the road keys of each piece and the sectors: the road keys are taken out of
/// the pieces before the shape is read (whose unknown keys are still refused).
fn read_spec(path: &Path, text: &str) -> Result<(TrackSpec, Vec<PieceRoad>, Vec<SectorSpec>)> {
    let mut table: toml::Table = parse_toml(path, text)?;
    let mut roads = Vec::new();
    let mut any = false;
    if let Some(toml::Value::Array(pieces)) = table.get_mut("piece") {
        for (i, p) in pieces.iter_mut().enumerate() {
            let mut road = PieceRoad::default();
            if let toml::Value::Table(t) = p {
                for k in ROAD_KEYS {
                    let Some(v) = t.remove(k) else { continue };
                    any = true;
                    let number = match v {
                        toml::Value::Float(x) => x,
                        toml::Value::Integer(n) => n as f64,
                        other => {
                            return Err(invalid(
                                path,
                                text,
                                InvalidKey {
                                    key: format!("piece[{}].{k}", i + 1),
                                    message: format!(
                                        "expected a number, found {}",
                                        other.type_str()
                                    ),
                                },
                            ))
                        }
                    };
                    let slot = match k {
                        "grade_pct" => &mut road.grade_pct,
                        "grade_end_pct" => &mut road.grade_end_pct,
                        "z_m" => &mut road.z_m,
                        "bank_deg" => &mut road.bank_deg,
                        _ => &mut road.grip_factor,
                    };
                    *slot = Some(number);
                }
            }
            roads.push(road);
        }
    }
    let sectors = match table.remove("sector") {
        Some(v) => {
            any = true;
            Vec::<SectorSpec>::deserialize(v).map_err(|e| {
                invalid(
                    path,
                    text,
                    InvalidKey {
                        key: "sector".into(),
                        message: format!(
                            "{} (expected [[sector]] tables with start_m and an optional name)",
                            super::text::plain(e.message())
                        ),
                    },
                )
            })?
        }
        None => Vec::new(),
    };
    let spec: TrackSpec = if any {
        TrackSpec::deserialize(toml::Value::Table(table)).map_err(|e| {
            let message = super::text::plain(e.message());
            // The line of an unknown key, where it is written once as `key =`.
            let line = message
                .strip_prefix("unknown field `")
                .and_then(|m| m.split('`').next())
                .and_then(|key| {
                    text.lines().position(|l| {
                        l.trim_start()
                            .strip_prefix(key)
                            .is_some_and(|r| r.trim_start().starts_with('='))
                    })
                })
                .map(|i| i + 1);
            Error::Parse {
                path: path.into(),
                line,
                message,
            }
        })?
    } else {
        parse_toml(path, text)?
    };
    if !any {
        roads.clear();
    }
    Ok((spec, roads, sectors))
}

/// [`load_generated`] from the file's text.
pub fn parse_generated(path: &Path, text: &str, opts: &TrackOptions) -> Result<Generated> {
    let (spec, roads, sectors) = read_spec(path, text)?;
    spec.validate().map_err(|bad| invalid(path, text, bad))?;
    let surface = spec
        .surface(&roads, &sectors, opts.element_length_m)
        .map_err(|bad| invalid(path, text, bad))?;
    let track = if spec.points_m.is_none() {
        // Pieces: elements cut at the joins, from the exact geometry.
        spec.track(opts.element_length_m)
            .map_err(|bad| invalid(path, text, bad))?
    } else {
        let points = spec
            .points(opts.element_length_m)
            .map_err(|bad| invalid(path, text, bad))?;
        Track::from_points(&spec.name, &points, spec.closed).map_err(|e| named(path, e))?
    };
    let Some(surface) = surface else {
        return Ok(Generated {
            track,
            surface: None,
            fit: None,
        });
    };
    let (track, fit) = track
        .with_surface(&surface)
        .map_err(|message| Error::Track {
            source_name: path.display().to_string(),
            message,
        })?;
    Ok(Generated {
        track,
        surface: Some(surface),
        fit,
    })
}

fn named(path: &Path, e: Error) -> Error {
    match e {
        Error::Track { message, .. } => Error::Track {
            source_name: path.display().to_string(),
            message,
        },
        other => other,
    }
}
