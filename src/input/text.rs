//! Reading TOML text files with errors that name the file and line.

use crate::car::InvalidKey;
use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use std::path::Path;

/// Largest input file read, bytes (2 GiB): every input is read whole, so a mistaken
/// path (a disk image, a video) is refused with one line instead of filling the memory.
pub const MAX_INPUT_BYTES: u64 = 2 << 30;

/// Read a whole file; a folder given where a file belongs is named as such, and a file
/// over [`MAX_INPUT_BYTES`] is refused before it is read (and never read past the limit,
/// should it grow or be a device).
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    use std::io::Read;
    if path.is_dir() {
        return Err(Error::Parse {
            path: path.into(),
            line: None,
            message: "is a folder, expected a file".into(),
        });
    }
    let io = |source| Error::Io {
        path: path.into(),
        action: "cannot read",
        source,
    };
    let too_big = |bytes: u64| Error::Parse {
        path: path.into(),
        line: None,
        message: format!(
            "is {bytes} bytes, over the limit of {MAX_INPUT_BYTES} bytes (2 GiB) for an input file"
        ),
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    if len > MAX_INPUT_BYTES {
        return Err(too_big(len));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Read a whole file as UTF-8 text.
pub fn read_text(path: &Path) -> Result<String> {
    text_from_bytes(path, read_bytes(path)?)
}

/// A file's bytes as UTF-8 text (no byte-order mark); `path` is used in messages only.
pub fn text_from_bytes(path: &Path, bytes: Vec<u8>) -> Result<String> {
    let parse = |message: &str| Error::Parse {
        path: path.into(),
        line: None,
        message: message.into(),
    };
    if bytes.starts_with(b"\xEF\xBB\xBF") {
        return Err(parse(
            "starts with a UTF-8 byte-order mark: save it as UTF-8 without BOM",
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let line = 1 + e.as_bytes()[..e.utf8_error().valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        Error::Parse {
            path: path.into(),
            line: Some(line),
            message: "is not UTF-8 text".into(),
        }
    })
}

/// A serde message in a user's words: no Rust type names.
pub fn plain(message: &str) -> String {
    let mut m = message.trim().replace('\n', "; ");
    for (rust, words) in [
        ("expected f64", "expected a number"),
        ("expected usize", "expected a whole number"),
        ("expected a sequence", "expected a list"),
    ] {
        m = m.replace(rust, words);
    }
    // "expected struct AeroSpec" → "expected a table".
    while let Some(i) = m.find("expected struct ") {
        let end = m[i + 16..]
            .find(|c: char| !c.is_alphanumeric())
            .map_or(m.len(), |j| i + 16 + j);
        m.replace_range(i..end, "expected a table");
    }
    m
}

/// Parse TOML text into `T`, refusing unknown keys, with the line of the problem.
pub fn parse_toml<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| {
        let message = plain(e.message());
        // A missing key has no line of its own (the parser points at the whole table).
        match e.span() {
            Some(span) if !message.starts_with("missing field") => Error::ParseAt {
                path: path.into(),
                line: line_of(text, span.start),
                column: column_of(text, span.start),
                message,
            },
            _ => Error::Parse {
                path: path.into(),
                line: None,
                message,
            },
        }
    })
}

/// The error for a value that failed validation, with the key's line where it is found.
pub fn invalid(path: &Path, text: &str, bad: InvalidKey) -> Error {
    let line = key_line(text, &bad.key);
    Error::InvalidValue {
        path: path.into(),
        key: bad.key,
        line,
        message: bad.message,
    }
}

fn line_of(text: &str, byte: usize) -> usize {
    1 + text.as_bytes()[..byte.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// 1-based column, in characters, of byte `byte`.
fn column_of(text: &str, byte: usize) -> usize {
    let mut at = byte.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    1 + text[start..at].chars().count()
}

/// 1-based line where a dotted key (`tire.mu`, `piece[3].radius_m`, counting array
/// tables from 1) is set, found by scanning table headers; `None` if not found.
fn key_line(text: &str, dotted: &str) -> Option<usize> {
    let (table, key) = match dotted.rsplit_once('.') {
        Some((t, k)) => (t, k),
        None => ("", dotted),
    };
    let (table_name, index) = match table.split_once('[') {
        Some((name, rest)) => (name, rest.trim_end_matches(']').parse::<usize>().ok()),
        None => (table, None),
    };
    let mut current = String::new();
    let mut count = 0usize;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if let Some(h) = line.strip_prefix("[[").and_then(|l| l.split_once("]]")) {
            current = h.0.trim().to_string();
            if current == table_name {
                count += 1;
            }
            continue;
        }
        if let Some(h) = line.strip_prefix('[').and_then(|l| l.split_once(']')) {
            current = h.0.trim().to_string();
            continue;
        }
        let in_table = current == table_name && index.is_none_or(|n| n == count);
        let sets_key = line
            .strip_prefix(key)
            .is_some_and(|rest| rest.trim_start().starts_with('='));
        if in_table && sets_key {
            return Some(i + 1);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::key_line;

    #[test]
    fn keys_are_found_in_their_tables_and_array_entries() {
        let text = "name = \"x\"\nmass_kg = 1\n[tire]\nmu = 2\n[[piece]]\nlength_m = 1\n[[piece]]\nlength_m = 2\n";
        assert_eq!(key_line(text, "mass_kg"), Some(2));
        assert_eq!(key_line(text, "tire.mu"), Some(4));
        assert_eq!(key_line(text, "piece[2].length_m"), Some(8));
        assert_eq!(key_line(text, "aero.cda_m2"), None);
    }
}
