//! `lapsim sweep`: the grid of car variants on all cores, one CSV row per case, written in
//! grid order as soon as every earlier case is done (flushed), so a sweep killed half way
//! keeps its finished rows and `--resume` carries on from them.

use super::load;
use crate::cli::{parse_shard, SweepArgs};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lapsim::error::{Error, Result};
use lapsim::solver::Workspace;
use lapsim::sweep::{self, Sweep, Vary};
use rayon::prelude::*;
use std::collections::HashSet;
use std::fs::OpenOptions;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

/// Cases solved between two flushes of the output.
const CHUNK: usize = 64;

/// Run the sweep.
pub fn run(args: &SweepArgs) -> Result<()> {
    let l = load(&args.case)?;
    let varies = args
        .vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<Result<Vec<_>>>()?;
    let cases = sweep::cases(&varies, args.zip)?;
    let (range, first_shard) = match &args.shard {
        Some(s) => {
            let (k, n) = parse_shard(s)?;
            (sweep::shard(cases.len(), k, n)?, k == 1)
        }
        None => (0..cases.len(), true),
    };
    let header = sweep::header(&varies);
    let key_count = varies.len();
    let (sink, done, empty): (Box<dyn Write>, HashSet<Vec<String>>, bool) = match &args.output {
        None => (Box::new(std::io::stdout()), HashSet::new(), true),
        Some(path) => open_output(path, args.resume, &header, key_count)?,
    };
    let mut out = csv::WriterBuilder::new().flexible(true).from_writer(sink);
    let io_err = |source: csv::Error| Error::Io {
        path: args.output.clone().unwrap_or_else(|| "stdout".into()),
        action: "cannot write",
        source: std::io::Error::other(source.to_string()),
    };
    if first_shard && empty {
        out.write_record(&header).map_err(io_err)?;
    }
    let todo: Vec<usize> = range
        .filter(|&i| {
            !done.contains(
                &cases[i]
                    .iter()
                    .map(|o| o.value.to_string())
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    let prepared = Sweep::new(&l.base, &l.track, l.opts);
    let progress = progress_bar(todo.len() as u64);
    for chunk in todo.chunks(CHUNK) {
        let rows: Vec<Vec<String>> = chunk
            .par_iter()
            .map_init(Workspace::new, |ws, &i| {
                let mut overrides = l.overrides.clone();
                overrides.extend(cases[i].iter().cloned());
                sweep::row(&cases[i], &prepared.run(ws, &overrides))
            })
            .collect();
        for row in rows {
            out.write_record(&row).map_err(io_err)?;
        }
        out.flush().map_err(|e| io_err(e.into()))?;
        progress.inc(chunk.len() as u64);
    }
    progress.finish_and_clear();
    Ok(())
}

/// What `open_output` gives: where to write, the key values of the rows already there,
/// and whether the file is empty (so needs a header).
type Output = (Box<dyn Write>, HashSet<Vec<String>>, bool);

/// Open `path` for the sweep's rows. With `resume`, keep its complete rows (dropping a
/// last line cut short by a kill), return their key values, and append after them.
fn open_output(path: &Path, resume: bool, header: &[String], key_count: usize) -> Result<Output> {
    let io = |action: &'static str| {
        let path = path.to_path_buf();
        move |source| Error::Io {
            path,
            action,
            source,
        }
    };
    if !resume || !path.exists() {
        let file = std::fs::File::create(path).map_err(io("cannot create"))?;
        return Ok((Box::new(file), HashSet::new(), true));
    }
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .map_err(io("cannot open"))?;
    let mut text = String::new();
    file.read_to_string(&mut text).map_err(io("cannot read"))?;
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    file.set_len(complete as u64)
        .map_err(io("cannot truncate"))?;
    file.seek(SeekFrom::End(0)).map_err(io("cannot seek"))?;
    let mut done = HashSet::new();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(&text.as_bytes()[..complete]);
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| Error::Parse {
            path: path.into(),
            line: Some(line + 1),
            message: e.to_string(),
        })?;
        let fields: Vec<String> = record.iter().map(str::to_string).collect();
        if fields == header {
            continue;
        }
        if fields.len() != header.len() {
            return Err(Error::Parse {
                path: path.into(),
                line: Some(line + 1),
                message: format!(
                    "has {} columns, this sweep writes {} ({}): not this sweep's output",
                    fields.len(),
                    header.len(),
                    header.join(",")
                ),
            });
        }
        done.insert(fields[..key_count].to_vec());
    }
    Ok((Box::new(file), done, complete == 0))
}

/// Cases done, rate and time left on stderr; hidden when stderr is not a terminal.
fn progress_bar(total: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} cases  {per_sec}  {eta} left")
    {
        bar.set_style(style);
    }
    bar
}
