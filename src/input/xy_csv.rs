//! Input edge: surveyed centre lines and race lines as x, y in metres (MODEL.md §2), e.g.
//! TUM's `# x_m,y_m,w_tr_right_m,w_tr_left_m` and EPFL's `x,y,right_width,left_width`;
//! extra columns are ignored. Also the small CSV table reader the other CSV importers
//! share ([`Table`]).

use super::ImportOptions;
use crate::error::{Error, Result};
use crate::track::source::{Geometry, RoadSample, SurfaceSource, TrackSource};
use crate::track::MAX_COORDINATE_M;
use nalgebra::Point2;
use std::path::{Path, PathBuf};

/// Column names taken as x and y (after lower-casing and dropping a leading `#`).
const X: [&str; 5] = ["x_m", "x", "x [m]", "x (m)", "east_m"];
const Y: [&str; 5] = ["y_m", "y", "y [m]", "y (m)", "north_m"];

/// Read an x/y centre line. Closure is left to the builder unless `opts.closed` says.
pub fn load(path: &Path, opts: &ImportOptions) -> Result<TrackSource> {
    from_table(Table::read(path)?, opts)
}

/// [`load`] from the file's bytes; `path` names the file in messages and the track.
pub fn parse(path: &Path, bytes: &[u8], opts: &ImportOptions) -> Result<TrackSource> {
    from_table(Table::parse(path, bytes)?, opts)
}

/// [`load`] from a table already read.
pub(crate) fn from_table(table: Table, opts: &ImportOptions) -> Result<TrackSource> {
    let mut notes = Vec::new();
    let (x_col, y_col) = match &table.header {
        Some(_) => (
            table
                .column(&X)
                .ok_or_else(|| table.missing("an x column", &X))?,
            table
                .column(&Y)
                .ok_or_else(|| table.missing("a y column", &Y))?,
        ),
        None => {
            notes.push("no header: columns 1 and 2 read as x and y in metres".into());
            (0, 1)
        }
    };
    let road = table.road_columns(&Z, false);
    let mut labels = SectorLabels::default();
    let mut points = Vec::with_capacity(table.rows.len());
    let mut samples = Vec::new();
    for row in &table.rows {
        let p = Point2::new(
            table.coordinate_m(row, x_col)?,
            table.coordinate_m(row, y_col)?,
        );
        points.push(p);
        if road.any() {
            samples.push(table.road_sample(row, &road, &mut labels, p)?);
        }
    }
    Ok(TrackSource {
        name: table.name(),
        geometry: Geometry::Points(points),
        closed: opts.closed,
        log: None,
        notes,
        position_noise_m: None,
        surface: road.any().then(|| SurfaceSource::Points(vec![samples])),
    })
}

/// One data row of a [`Table`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Row {
    /// 1-based line in the file.
    pub line: usize,
    /// Trimmed cells.
    pub cells: Vec<String>,
}

/// A delimited text table: an optional header row and data rows with their line numbers.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Table {
    /// The file.
    pub path: PathBuf,
    /// Header names as written (trimmed, a leading `#` dropped), if the first row is not
    /// all numbers.
    pub header: Option<Vec<String>>,
    /// Data rows (blank lines skipped).
    pub rows: Vec<Row>,
}

impl Table {
    /// Read a table: a UTF-8 byte-order mark is skipped; the delimiter is a comma, else a
    /// tab, else a semicolon, else runs of spaces, as the first line has it.
    pub fn read(path: &Path) -> Result<Table> {
        Table::parse(path, &super::text::read_bytes(path)?)
    }

    /// [`Table::read`] from the file's bytes; `path` is used in messages only.
    pub fn parse(path: &Path, bytes: &[u8]) -> Result<Table> {
        let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        let text = std::str::from_utf8(bytes).map_err(|e| Error::Parse {
            path: path.into(),
            line: Some(
                1 + bytes[..e.valid_up_to()]
                    .iter()
                    .filter(|&&b| b == b'\n')
                    .count(),
            ),
            message: "is not UTF-8 text".into(),
        })?;
        let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
        let delimiter = [b',', b'\t', b';']
            .into_iter()
            .find(|&d| first.as_bytes().contains(&d));
        let mut records: Vec<Row> = Vec::new();
        match delimiter {
            Some(d) => {
                let mut reader = csv::ReaderBuilder::new()
                    .delimiter(d)
                    .has_headers(false)
                    .flexible(true)
                    .trim(csv::Trim::All)
                    .from_reader(text.as_bytes());
                for record in reader.records() {
                    let record = record.map_err(|e| Error::Parse {
                        path: path.into(),
                        line: e.position().map(|p| p.line() as usize),
                        message: format!("cannot read the row: {e}"),
                    })?;
                    let line = record.position().map_or(0, |p| p.line() as usize);
                    let cells: Vec<String> = record.iter().map(str::to_string).collect();
                    if cells.iter().all(String::is_empty) {
                        continue;
                    }
                    records.push(Row { line, cells });
                }
            }
            None => {
                for (i, l) in text.lines().enumerate() {
                    if !l.trim().is_empty() {
                        records.push(Row {
                            line: i + 1,
                            cells: l.split_whitespace().map(str::to_string).collect(),
                        });
                    }
                }
            }
        }
        let is_header = records.first().is_some_and(|r| {
            r.cells[0].starts_with('#')
                || r.cells
                    .iter()
                    .any(|c| !c.is_empty() && c.parse::<f64>().is_err())
        });
        let header = if is_header {
            let r = records.remove(0);
            Some(
                r.cells
                    .iter()
                    .enumerate()
                    .map(|(i, c)| {
                        let c = if i == 0 { c.trim_start_matches('#') } else { c };
                        c.trim().to_string()
                    })
                    .collect(),
            )
        } else {
            None
        };
        Ok(Table {
            path: path.into(),
            header,
            rows: records,
        })
    }

    /// The file name, for the track's name.
    pub fn name(&self) -> String {
        self.path.file_name().map_or_else(
            || self.path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    }

    /// Header names lower-cased, for matching.
    pub fn lower(&self) -> Vec<String> {
        self.header
            .iter()
            .flatten()
            .map(|h| h.to_lowercase())
            .collect()
    }

    /// The first column named (case-insensitively) as one of `names`, in their order.
    pub fn column(&self, names: &[&str]) -> Option<usize> {
        let lower = self.lower();
        names.iter().find_map(|n| lower.iter().position(|h| h == n))
    }

    /// Display name of column `col` (its header, or its 1-based number).
    pub fn column_name(&self, col: usize) -> String {
        match self.header.as_ref().and_then(|h| h.get(col)) {
            Some(h) => format!("`{h}`"),
            None => format!("no. {}", col + 1),
        }
    }

    /// The error for a missing column: what was expected and what the file has.
    pub fn missing(&self, what: &str, expected: &[&str]) -> Error {
        Error::Parse {
            path: self.path.clone(),
            line: Some(1),
            message: format!(
                "no {what} (expected a column named {}; the file has {})",
                expected.join(", "),
                self.columns_list()
            ),
        }
    }

    /// The header as a list for messages.
    pub fn columns_list(&self) -> String {
        match &self.header {
            Some(h) if !h.is_empty() => format!("columns {}", h.join(", ")),
            _ => format!(
                "no header and {} columns",
                self.rows.first().map_or(0, |r| r.cells.len())
            ),
        }
    }

    /// The error for a bad cell: its line, its column and what was expected.
    pub fn bad_cell(&self, row: &Row, col: usize, expected: &str) -> Error {
        let found = row.cells.get(col).map_or_else(
            || match row.cells.len() {
                1 => "the row has only 1 cell".to_string(),
                n => format!("the row has only {n} cells"),
            },
            |c| format!("found `{c}`"),
        );
        Error::Parse {
            path: self.path.clone(),
            line: Some(row.line),
            message: format!(
                "column {}: expected {expected}, {found}",
                self.column_name(col)
            ),
        }
    }

    /// Cell `col` of `row` as a finite number, or an error naming the line and column.
    pub fn number(&self, row: &Row, col: usize) -> Result<f64> {
        row.cells
            .get(col)
            .and_then(|c| c.parse::<f64>().ok())
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.bad_cell(row, col, "a number"))
    }

    /// Cell `col` of `row` as a coordinate in metres: a number at most
    /// [`MAX_COORDINATE_M`] from the origin (a mistyped exponent would otherwise make a
    /// line of astronomical length), or an error naming the line and column.
    pub fn coordinate_m(&self, row: &Row, col: usize) -> Result<f64> {
        let v = self.number(row, col)?;
        if v.abs() <= MAX_COORDINATE_M {
            Ok(v)
        } else {
            Err(self.bad_cell(
                row,
                col,
                &format!("a coordinate at most {MAX_COORDINATE_M:e} m from the origin"),
            ))
        }
    }
}

/// Column names of heights in x/y lines and curvature tables, m.
pub(crate) const Z: [&str; 6] = ["z_m", "z", "elevation_m", "height_m", "z [m]", "z (m)"];
/// Column names of bank, degrees (positive: the road falls to the left).
pub(crate) const BANK: [&str; 3] = ["bank_deg", "bank [deg]", "banking_deg"];
/// Column names of the grip factor.
pub(crate) const GRIP: [&str; 2] = ["grip_factor", "grip"];
/// Column names of the sector.
pub(crate) const SECTOR: [&str; 2] = ["sector", "sector_id"];

/// The third-dimension columns a table has (each optional), with the factor of the
/// height column to metres.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct RoadColumns {
    pub z: Option<(usize, f64)>,
    pub grade_pct: Option<usize>,
    pub bank_deg: Option<usize>,
    pub grip_factor: Option<usize>,
    pub sector: Option<usize>,
}

impl RoadColumns {
    /// Whether the table has any.
    pub fn any(&self) -> bool {
        self.z.is_some()
            || self.grade_pct.is_some()
            || self.bank_deg.is_some()
            || self.grip_factor.is_some()
            || self.sector.is_some()
    }
}

/// Sector labels as a table writes them (`1`, `S2`, `sector 3`), numbered from 0 in the
/// order they first appear.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct SectorLabels(Vec<String>);

impl SectorLabels {
    /// The number of `label`.
    pub fn number(&mut self, label: &str) -> u32 {
        match self.0.iter().position(|l| l == label) {
            Some(i) => i as u32,
            None => {
                self.0.push(label.to_string());
                (self.0.len() - 1) as u32
            }
        }
    }
}

impl Table {
    /// The third-dimension columns among `z_names` (heights, m, or with a unit in the
    /// name: `(ft)`), `grade_pct` (where `grade` is true), bank, grip and sector.
    pub(crate) fn road_columns(&self, z_names: &[&str], grade: bool) -> RoadColumns {
        let z = self.column(z_names).map(|c| {
            let name = self.lower()[c].clone();
            let feet = name.contains("(ft)") || name.contains("[ft]") || name.ends_with("_ft");
            (c, if feet { 0.3048 } else { 1.0 })
        });
        RoadColumns {
            z,
            grade_pct: if grade {
                self.column(&["grade_pct", "grade [%]", "grade (%)"])
            } else {
                None
            },
            bank_deg: self.column(&BANK),
            grip_factor: self.column(&GRIP),
            sector: self.column(&SECTOR),
        }
    }

    /// The third dimension of `row` at `at`: each present column read and checked (a
    /// height within 10 km, a grade within ±30 %, a bank within ±45°, a grip factor above
    /// 0 and at most 2), or an error naming the line, the column and what was expected.
    pub(crate) fn road_sample(
        &self,
        row: &Row,
        cols: &RoadColumns,
        labels: &mut SectorLabels,
        at: Point2<f64>,
    ) -> Result<RoadSample> {
        use crate::track::surface::{MAX_BANK_DEG, MAX_GRADE, MAX_GRIP_FACTOR};
        let within = |col: usize, lo: f64, hi: f64, expected: &str| -> Result<f64> {
            let v = row
                .cells
                .get(col)
                .and_then(|c| c.parse::<f64>().ok())
                .filter(|v| v.is_finite() && *v >= lo && *v <= hi);
            v.ok_or_else(|| self.bad_cell(row, col, expected))
        };
        let z_m = match cols.z {
            Some((c, f)) => {
                Some(f * within(c, -1.0e4 / f, 1.0e4 / f, "a height within 10 km (m)")?)
            }
            None => None,
        };
        let bank_deg = match cols.bank_deg {
            Some(c) => Some(within(
                c,
                -MAX_BANK_DEG,
                MAX_BANK_DEG,
                &format!("a bank within ±{MAX_BANK_DEG}° (degrees, positive falling to the left)"),
            )?),
            None => None,
        };
        let grip_factor = match cols.grip_factor {
            Some(c) => {
                let g = within(
                    c,
                    f64::MIN_POSITIVE,
                    MAX_GRIP_FACTOR,
                    &format!("a grip factor above 0 and at most {MAX_GRIP_FACTOR}"),
                )?;
                Some(g)
            }
            None => None,
        };
        let sector = match cols.sector {
            Some(c) => match row.cells.get(c).map(|s| s.trim()).filter(|s| !s.is_empty()) {
                Some(label) => Some(labels.number(label)),
                None => return Err(self.bad_cell(row, c, "a sector (a number or a name)")),
            },
            None => None,
        };
        if let Some(c) = cols.grade_pct {
            within(
                c,
                -100.0 * MAX_GRADE,
                100.0 * MAX_GRADE,
                &format!("a grade within ±{:.0} %", 100.0 * MAX_GRADE),
            )?;
        }
        Ok(RoadSample {
            at,
            z_m,
            bank_deg,
            grip_factor,
            sector,
        })
    }

    /// A cell of a grade column, %: checked as [`Table::road_sample`] does.
    pub(crate) fn grade_pct(&self, row: &Row, col: usize) -> Result<f64> {
        use crate::track::surface::MAX_GRADE;
        row.cells
            .get(col)
            .and_then(|c| c.parse::<f64>().ok())
            .filter(|v| v.is_finite() && v.abs() <= 100.0 * MAX_GRADE)
            .ok_or_else(|| {
                self.bad_cell(
                    row,
                    col,
                    &format!("a grade within ±{:.0} %", 100.0 * MAX_GRADE),
                )
            })
    }
}

#[cfg(test)]
mod road_tests {
    use super::*;

    fn table(text: &str) -> Table {
        Table::parse(Path::new("t.csv"), text.as_bytes()).unwrap()
    }

    #[test]
    fn road_columns_are_read_with_their_units_and_sector_labels_numbered() {
        let t = table(
            "x_m,y_m,Altitude (ft),Sector,grip_factor\n0,0,10,S1,1\n1,0,20,S2,0.5\n2,0,30,S1,1\n",
        );
        let cols = t.road_columns(&["altitude (ft)"], false);
        let mut labels = SectorLabels::default();
        let got: Vec<RoadSample> = t
            .rows
            .iter()
            .map(|r| {
                t.road_sample(r, &cols, &mut labels, Point2::origin())
                    .unwrap()
            })
            .collect();
        assert!((got[1].z_m.unwrap() - 6.096).abs() < 1e-12);
        assert_eq!(
            got.iter().map(|r| r.sector.unwrap()).collect::<Vec<_>>(),
            vec![0, 1, 0]
        );
        assert_eq!(got[1].grip_factor, Some(0.5));
        assert_eq!(got[0].bank_deg, None);
    }

    #[test]
    fn a_bad_road_cell_names_its_line_and_column() {
        let t = table("x_m,y_m,bank_deg\n0,0,0\n1,0,inf\n");
        let cols = t.road_columns(&Z, false);
        let mut labels = SectorLabels::default();
        let err = t
            .road_sample(&t.rows[1], &cols, &mut labels, Point2::origin())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("line 3") && err.contains("`bank_deg`"),
            "{err}"
        );
    }
}
