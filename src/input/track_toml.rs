//! Generated-track files (the thesis' debugging map creator): TOML pieces → [`Track`].

use super::text::{invalid, parse_toml, read_text};
use super::TrackOptions;
use crate::error::{Error, Result};
use crate::track::generate::TrackSpec;
use crate::track::Track;
use std::path::Path;

/// Read a track TOML and build its elements at the requested element length.
pub fn load(path: &Path, opts: &TrackOptions) -> Result<Track> {
    parse(path, &read_text(path)?, opts)
}

/// [`load`] from the file's text; `path` is used in messages only.
pub fn parse(path: &Path, text: &str, opts: &TrackOptions) -> Result<Track> {
    let spec: TrackSpec = parse_toml(path, text)?;
    spec.validate().map_err(|bad| invalid(path, text, bad))?;
    if spec.points_m.is_none() {
        // Pieces: elements cut at the joins, from the exact geometry.
        return spec
            .track(opts.element_length_m)
            .map_err(|bad| invalid(path, text, bad));
    }
    let points = spec
        .points(opts.element_length_m)
        .map_err(|bad| invalid(path, text, bad))?;
    Track::from_points(&spec.name, &points, spec.closed).map_err(|e| match e {
        Error::Track { message, .. } => Error::Track {
            source_name: path.display().to_string(),
            message,
        },
        other => other,
    })
}
