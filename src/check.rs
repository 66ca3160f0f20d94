//! Lap-time regression checks for CI: a list of cases with expected lap times and
//! tolerances, judged, and reported as a table or JUnit XML. Pure: the binary reads the
//! file, runs the cases and writes the reports.

use serde::Deserialize;
use std::path::PathBuf;

/// A check file: `[[case]]` tables.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckFile {
    /// The cases, in order.
    #[serde(default)]
    pub case: Vec<CheckCase>,
}

/// How a case's lap begins, as written in a check file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartSpec {
    /// From rest.
    Standing,
    /// Already moving.
    Flying,
}

/// One regression case.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckCase {
    /// Name shown in reports.
    pub name: String,
    /// Car file, relative to the check file.
    pub car: PathBuf,
    /// Track file, relative to the check file.
    pub track: PathBuf,
    /// `--set` overrides, `KEY=VALUE`.
    #[serde(default)]
    pub set: Vec<String>,
    /// Start mode (default: standing on an open track, flying on a circuit).
    #[serde(default)]
    pub start: Option<StartSpec>,
    /// Element length, m (default 0.5).
    #[serde(default)]
    pub element_length_m: Option<f64>,
    /// Distance-step tolerance, m/s (default 0.001).
    #[serde(default)]
    pub tolerance_mps: Option<f64>,
    /// Expected lap time, s; absent on a new case (`--update` fills it in).
    #[serde(default)]
    pub lap_time_s: Option<f64>,
    /// Allowed change, percent of the expected lap time.
    pub tolerance_pct: f64,
}

/// The verdict on one case.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Within tolerance.
    Holds,
    /// Outside tolerance.
    Moved,
    /// No expected value yet.
    New,
    /// The case could not run (the message says why).
    Error(String),
}

/// A case's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Case name.
    pub name: String,
    /// Expected lap time, s.
    pub expected_s: Option<f64>,
    /// Simulated lap time, s.
    pub got_s: Option<f64>,
    /// Allowed change, %.
    pub tolerance_pct: f64,
    /// Wall time of the case, s.
    pub seconds: f64,
    /// The verdict.
    pub verdict: Verdict,
}

impl Outcome {
    /// Judge a simulated lap time (or the error that stopped it) against the case.
    pub fn judge(case: &CheckCase, got: Result<f64, String>, seconds: f64) -> Outcome {
        let verdict = match (&got, case.lap_time_s) {
            (Err(e), _) => Verdict::Error(e.clone()),
            (Ok(_), None) => Verdict::New,
            (Ok(t), Some(expected)) if change_pct(*t, expected).abs() <= case.tolerance_pct => {
                Verdict::Holds
            }
            (Ok(_), Some(_)) => Verdict::Moved,
        };
        Outcome {
            name: case.name.clone(),
            expected_s: case.lap_time_s,
            got_s: got.ok(),
            tolerance_pct: case.tolerance_pct,
            seconds,
            verdict,
        }
    }

    /// Change from expected, %.
    pub fn change_pct(&self) -> Option<f64> {
        Some(change_pct(self.got_s?, self.expected_s?))
    }
}

fn change_pct(got: f64, expected: f64) -> f64 {
    100.0 * (got - expected) / expected
}

/// The readable table.
pub fn table(outcomes: &[Outcome]) -> String {
    let mut s = format!(
        "{:<32}{:>12}{:>12}{:>10}{:>8}  status\n",
        "case", "expected s", "got s", "change", "allowed"
    );
    let num = |v: Option<f64>, d: usize| v.map_or("-".to_string(), |v| format!("{v:.d$}"));
    for o in outcomes {
        let status = match &o.verdict {
            Verdict::Holds => "ok".to_string(),
            Verdict::Moved => "MOVED".to_string(),
            Verdict::New => "new (no lap_time_s yet)".to_string(),
            Verdict::Error(e) => format!("error: {e}"),
        };
        s.push_str(&format!(
            "{:<32}{:>12}{:>12}{:>9}%{:>7}%  {status}\n",
            o.name,
            num(o.expected_s, 3),
            num(o.got_s, 3),
            num(o.change_pct(), 3),
            o.tolerance_pct
        ));
    }
    let moved = outcomes
        .iter()
        .filter(|o| o.verdict != Verdict::Holds)
        .count();
    s.push_str(&format!(
        "{} cases, {} hold, {moved} do not\n",
        outcomes.len(),
        outcomes.len() - moved
    ));
    s
}

fn xml_escape(text: &str) -> String {
    // Control characters other than tab and newline are not allowed in XML 1.0.
    let clean: String = text
        .chars()
        .map(|c| {
            if c.is_control() && c != '\t' && c != '\n' {
                ' '
            } else {
                c
            }
        })
        .collect();
    clean
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A JUnit XML report, one test case per check case.
pub fn junit(outcomes: &[Outcome]) -> String {
    let failures = outcomes
        .iter()
        .filter(|o| matches!(o.verdict, Verdict::Moved | Verdict::New))
        .count();
    let errors = outcomes
        .iter()
        .filter(|o| matches!(o.verdict, Verdict::Error(_)))
        .count();
    let total: f64 = outcomes.iter().map(|o| o.seconds).sum();
    let mut s = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"lapsim check\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{total:.3}\">\n",
        outcomes.len()
    );
    for o in outcomes {
        s.push_str(&format!(
            "  <testcase classname=\"lapsim.check\" name=\"{}\" time=\"{:.3}\"",
            xml_escape(&o.name),
            o.seconds
        ));
        let detail = format!(
            "expected {} s, got {} s, allowed {} %",
            o.expected_s.map_or("none".into(), |v| format!("{v:.6}")),
            o.got_s.map_or("none".into(), |v| format!("{v:.6}")),
            o.tolerance_pct
        );
        match &o.verdict {
            Verdict::Holds => s.push_str("/>\n"),
            Verdict::Moved | Verdict::New => s.push_str(&format!(
                ">\n    <failure message=\"{}\">{}</failure>\n  </testcase>\n",
                if o.verdict == Verdict::New {
                    "no expected lap time yet"
                } else {
                    "lap time moved"
                },
                xml_escape(&detail)
            )),
            Verdict::Error(e) => s.push_str(&format!(
                ">\n    <error message=\"{}\">{}</error>\n  </testcase>\n",
                xml_escape(e),
                xml_escape(&detail)
            )),
        }
    }
    s.push_str("</testsuite>\n");
    s
}

/// A `[[case]]` header line, spaces inside the brackets allowed.
fn is_case_header(line: &str) -> bool {
    let compact: String = line
        .split('#')
        .next()
        .unwrap_or("")
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    compact == "[[case]]"
}

/// `text` with the expected lap time of the `index`-th `[[case]]` (from 0) set to
/// `lap_time_s`: its `lap_time_s = …` line replaced, or added after the table header.
/// Everything else in the file — comments, order, spacing — is kept.
pub fn update_expected(text: &str, index: usize, lap_time_s: f64) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut case = None::<usize>;
    let mut seen = 0;
    let mut done = false;
    let value = format!("lap_time_s = {lap_time_s:.6}");
    for line in text.lines() {
        let t = line.trim_start();
        if is_case_header(t) {
            case = Some(seen);
            seen += 1;
            out.push(line.to_string());
            continue;
        }
        if t.starts_with('[') {
            case = None;
        }
        let is_key = t
            .strip_prefix("lap_time_s")
            .is_some_and(|r| r.trim_start().starts_with('='));
        if case == Some(index) && is_key && !done {
            let indent = &line[..line.len() - t.len()];
            let comment = t
                .find('#')
                .map(|i| format!("  {}", &t[i..]))
                .unwrap_or_default();
            out.push(format!("{indent}{value}{comment}"));
            done = true;
        } else {
            out.push(line.to_string());
        }
    }
    if !done {
        // Insert after the index-th header.
        let mut count = 0;
        if let Some(pos) = out.iter().position(|l| {
            let hit = is_case_header(l.trim_start());
            if hit {
                count += 1;
            }
            hit && count == index + 1
        }) {
            out.insert(pos + 1, value);
        }
    }
    let mut s = out.join("\n");
    if text.ends_with('\n') {
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expected_times_are_replaced_in_place_or_added() {
        let text =
            "# top\n[[case]]\nname = \"a\"\nlap_time_s = 1.0  # old\n\n[[case]]\nname = \"b\"\n";
        let once = update_expected(text, 0, 2.5);
        assert_eq!(once, "# top\n[[case]]\nname = \"a\"\nlap_time_s = 2.500000  # old\n\n[[case]]\nname = \"b\"\n");
        let twice = update_expected(&once, 1, 3.0);
        assert!(
            twice.ends_with("[[case]]\nlap_time_s = 3.000000\nname = \"b\"\n"),
            "{twice}"
        );
    }

    #[test]
    fn junit_counts_failures_and_errors_and_escapes() {
        let case = |name: &str, verdict| Outcome {
            name: name.into(),
            expected_s: Some(1.0),
            got_s: Some(1.1),
            tolerance_pct: 1.0,
            seconds: 0.01,
            verdict,
        };
        let xml = junit(&[
            case("a<b", Verdict::Holds),
            case("c", Verdict::Moved),
            case("d", Verdict::Error("x&y".into())),
        ]);
        assert!(xml.contains("tests=\"3\" failures=\"1\" errors=\"1\""));
        assert!(xml.contains("name=\"a&lt;b\"") && xml.contains("x&amp;y"));
    }
}
