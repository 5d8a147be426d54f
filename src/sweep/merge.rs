//! `symdyn sweep merge DIR… --out DIR`: the shards of one sweep ([`super::shard`]) joined
//! into the output one run writes, byte for byte: sweep.csv is the header and every
//! shard's rows in sample order; the figures and the summary are made from its numbers
//! (each written as the shortest text that reads back as the same `f64`).
//!
//! Refused, before anything is written: a directory without [`RECORD`], a record that is
//! not a shard's or does not match its own shard number, shards of different sweeps
//! (another model, spec, study file, option, sample count, N or symdyn: by the hashes and
//! fields each shard records), the same shard twice, a missing shard, a sweep.csv that is
//! not the shard's rows. Each at the key or line it is about, rustc-style.

use std::path::{Path, PathBuf};
use std::time::Instant;

use thiserror::Error;

use super::output::{FigureData, WriteError, write_file};
use super::shard::{RECORD, Shard, ShardRecord};
use crate::analysis::study::locate;
use crate::output_files::{self, DirKind, OutDir};

/// The arguments of `symdyn sweep merge`.
#[derive(clap::Args, Debug, Clone)]
pub struct MergeArgs {
    /// The shards' output directories (`sweep --shard K/N --out DIR`), in any order.
    #[arg(required = true, num_args = 1..)]
    pub dirs: Vec<PathBuf>,
    /// Output directory (sweep.csv, figures/); replaced only if symdyn wrote it, never one
    /// of the shards.
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Replace the previous sweep at --out even if a file in it was changed since, or it
    /// is another command's output (files symdyn did not write are never removed).
    #[arg(long)]
    pub force: bool,
    /// No summary on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// Why shards cannot be merged.
#[derive(Debug, Error)]
pub enum MergeError {
    /// A directory holds no shard record.
    #[error(
        "{}: not a shard of a sweep (no {RECORD}); shards are written by `symdyn sweep MODEL \
         --spec FILE --shard K/N --out DIR`",
        .0.display()
    )]
    NotAShard(PathBuf),
    /// A file cannot be read.
    #[error("cannot read {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// What is wrong, at its place in a shard's file (rendered rustc-style).
    #[error("{0}")]
    Located(String),
    /// The output directory.
    #[error(transparent)]
    Out(#[from] crate::output_files::OutputError),
    /// Writing sweep.csv or a figure.
    #[error(transparent)]
    Output(#[from] WriteError),
    /// Shards are missing.
    #[error(
        "shard{} {} of {count} missing: the merge needs every shard of the sweep (run it with \
         `--shard K/{count}` for each)",
        if missing.len() > 1 { "s" } else { "" },
        missing.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(", ")
    )]
    Missing {
        /// The missing K.
        missing: Vec<usize>,
        /// N.
        count: usize,
    },
}

/// One shard as read: its directory, record and files' text.
struct Part {
    dir: PathBuf,
    record_path: PathBuf,
    record_text: String,
    record: ShardRecord,
    csv_path: PathBuf,
    csv: String,
}

fn read(path: &Path) -> Result<String, MergeError> {
    std::fs::read(path)
        .and_then(|b| String::from_utf8(b).map_err(std::io::Error::other))
        .map_err(|source| MergeError::Read {
            path: path.to_path_buf(),
            source,
        })
}

/// `message` at `key` of the record (its whole text when the key is missing).
fn at_key(p: &Part, key: &str, message: String) -> MergeError {
    let span = locate::key_span(&p.record_text, key, None, false).unwrap_or(0..0);
    MergeError::Located(locate::rendered_at(
        span,
        message,
        &p.record_path,
        &p.record_text,
    ))
}

fn read_part(dir: &Path) -> Result<Part, MergeError> {
    let record_path = dir.join(RECORD);
    if !record_path.is_file() {
        return Err(MergeError::NotAShard(dir.to_path_buf()));
    }
    let record_text = read(&record_path)?;
    let record: ShardRecord = toml::from_str(&record_text).map_err(|e| {
        let message = format!("not a shard record: {}", e.message());
        let span = e.span().unwrap_or(0..0);
        MergeError::Located(locate::rendered_at(
            span,
            message,
            &record_path,
            &record_text,
        ))
    })?;
    let csv_path = dir.join("sweep.csv");
    let csv = read(&csv_path)?;
    let part = Part {
        dir: dir.to_path_buf(),
        record_path,
        record_text,
        record,
        csv_path,
        csv,
    };
    let r = &part.record;
    let Ok(shard) = format!("{}/{}", r.shard, r.shards).parse::<Shard>() else {
        let m = format!("shard {}/{} is not K/N with 1 ≤ K ≤ N", r.shard, r.shards);
        return Err(at_key(&part, "shard", m));
    };
    let range = shard.range(r.samples);
    if (r.first_sample, r.end_sample) != (range.start, range.end) {
        let m = format!(
            "samples {} to {} are not shard {}/{} of {} samples (that is samples {} to {})",
            r.first_sample, r.end_sample, r.shard, r.shards, r.samples, range.start, range.end
        );
        return Err(at_key(&part, "first_sample", m));
    }
    Ok(part)
}

/// Refuses `p` when it is not of the same sweep as `first`, at the key that differs.
fn same_sweep(first: &Part, p: &Part) -> Result<(), MergeError> {
    let (a, b) = (&first.record, &p.record);
    let fields: [(&str, &str, String, String); 9] = [
        (
            "model_sha256",
            "the model file",
            a.model_sha256.clone(),
            b.model_sha256.clone(),
        ),
        (
            "spec_sha256",
            "the spec (or its study file)",
            a.spec_sha256.clone(),
            b.spec_sha256.clone(),
        ),
        (
            "shards",
            "the number of shards",
            a.shards.to_string(),
            b.shards.to_string(),
        ),
        (
            "samples",
            "the number of samples",
            a.samples.to_string(),
            b.samples.to_string(),
        ),
        (
            "equilibrium",
            "--equilibrium",
            a.equilibrium.to_string(),
            b.equilibrium.to_string(),
        ),
        (
            "symdyn",
            "the symdyn version",
            a.symdyn.clone(),
            b.symdyn.clone(),
        ),
        ("sets", "the sets", a.sets.to_string(), b.sets.to_string()),
        (
            "parameters",
            "the swept parameters",
            a.parameters.join(", "),
            b.parameters.join(", "),
        ),
        (
            "time_columns",
            "the time-domain columns",
            a.time_columns.join(", "),
            b.time_columns.join(", "),
        ),
    ];
    for (key, what, ours, theirs) in fields {
        if ours != theirs {
            let m = format!(
                "{what} differs from that of {}: shards of different sweeps cannot be merged \
                 (`{key}` is {theirs} here, {ours} there)",
                first.record_path.display()
            );
            return Err(at_key(p, key, m));
        }
    }
    Ok(())
}

/// The shards of one sweep, each once, all of them, in shard order.
fn ordered(mut parts: Vec<Part>) -> Result<Vec<Part>, MergeError> {
    for p in &parts[1..] {
        same_sweep(&parts[0], p)?;
    }
    parts.sort_by_key(|p| p.record.shard);
    for w in parts.windows(2) {
        if w[0].record.shard == w[1].record.shard {
            let m = format!(
                "shard {}/{} is also {}: its samples would be merged twice",
                w[1].record.shard,
                w[1].record.shards,
                w[0].dir.display()
            );
            return Err(at_key(&w[1], "shard", m));
        }
    }
    let count = parts[0].record.shards;
    let missing: Vec<usize> = (1..=count)
        .filter(|k| parts.iter().all(|p| p.record.shard != *k))
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing { missing, count });
    }
    Ok(parts)
}

/// The records of CSV text: fields split at commas outside quotes, `""` an escaped quote;
/// with each record's byte offset.
fn records(text: &str) -> Vec<(usize, Vec<String>)> {
    let (mut out, mut fields, mut field) = (Vec::new(), Vec::new(), String::new());
    let (mut quoted, mut start) = (false, 0);
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek().is_some_and(|(_, c)| *c == '"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => quoted = false,
            (false, '"') => quoted = true,
            (false, ',') => fields.push(std::mem::take(&mut field)),
            (false, '\n') => {
                fields.push(std::mem::take(&mut field));
                out.push((start, std::mem::take(&mut fields)));
                start = i + 1;
            }
            (_, c) => field.push(c),
        }
    }
    if start < text.len() {
        fields.push(field);
        out.push((start, fields));
    }
    out
}

/// `message` at byte `at` of a shard's sweep.csv.
fn at_csv(p: &Part, at: usize, message: String) -> MergeError {
    let end = p.csv[at..].find('\n').map_or(p.csv.len(), |e| at + e);
    MergeError::Located(locate::rendered_at(at..end, message, &p.csv_path, &p.csv))
}

/// The merged CSV and what the figures are made of, from the shards in order.
fn merge_csv(parts: &[Part]) -> Result<(String, FigureData), MergeError> {
    let r = &parts[0].record;
    let header_end = parts[0].csv.find('\n').map_or(0, |e| e + 1);
    let header = &parts[0].csv[..header_end];
    let columns: Vec<&str> = header.trim_end().split(',').collect();
    let column = |name: &str| columns.iter().position(|c| *c == name);
    let params: Vec<usize> = (0..r.parameters.len()).map(|j| 1 + r.sets + j).collect();
    let plotted: Vec<Option<usize>> = std::iter::once("max_re")
        .chain(r.time_columns.iter().map(String::as_str))
        .map(column)
        .collect();
    let mut text = header.to_string();
    let mut x: Vec<Vec<f64>> = vec![Vec::new(); params.len()];
    let mut y: Vec<Vec<f64>> = vec![Vec::new(); plotted.len()];
    let mut failed = 0;
    for p in parts {
        if !p.csv.starts_with(header) {
            let m = format!("the header differs from {}'s", parts[0].csv_path.display());
            return Err(at_csv(p, 0, m));
        }
        let rows = records(&p.csv[header_end..]);
        let expected = p.record.first_sample..p.record.end_sample;
        if rows.len() != expected.len() {
            let m = format!(
                "{} rows, but shard {}/{} has {} samples ({} to {})",
                rows.len(),
                p.record.shard,
                p.record.shards,
                expected.len(),
                expected.start,
                expected.end
            );
            return Err(at_csv(p, 0, m));
        }
        for ((at, row), i) in rows.iter().zip(expected) {
            if row.len() != columns.len() || row[0] != i.to_string() {
                let m = format!(
                    "not row {i} of the sweep ({} columns expected)",
                    columns.len()
                );
                return Err(at_csv(p, header_end + at, m));
            }
            let num = |k: usize| row[k].parse::<f64>().unwrap_or(f64::NAN);
            for (xs, &k) in x.iter_mut().zip(&params) {
                xs.push(num(k));
            }
            for (ys, k) in y.iter_mut().zip(&plotted) {
                ys.push(k.map_or(f64::NAN, num));
            }
            failed += usize::from(row.last().is_some_and(|e| !e.is_empty()));
        }
        text.push_str(&p.csv[header_end..]);
    }
    let params = r.parameters.iter().cloned().zip(x).collect();
    let mut y = y.into_iter();
    let mut data = FigureData::new(params, y.next().unwrap_or_default(), failed);
    for (c, values) in r.time_columns.iter().zip(y) {
        data.metrics.push((c.clone(), c.clone(), values));
    }
    Ok((text, data))
}

/// Merges the shards into `--out` (module docs).
pub fn run(args: &MergeArgs) -> Result<(), MergeError> {
    let t0 = Instant::now();
    let mut opts = output_files::Options::new(args.force);
    for d in &args.dirs {
        opts = opts.input("shard", Some(d));
    }
    output_files::check_dir(&args.out, DirKind::Sweep, &opts)?;
    let parts = args
        .dirs
        .iter()
        .map(|d| read_part(d))
        .collect::<Result<Vec<_>, _>>()?;
    let parts = ordered(parts)?;
    let (text, data) = merge_csv(&parts)?;
    let out = OutDir::prepare(&args.out, DirKind::Sweep, &opts)?;
    write_file(&out.tmp.join("sweep.csv"), text)?;
    data.write(&out.tmp.join("figures"))?;
    out.commit()?;
    if !args.quiet {
        eprintln!("{}", data.summary(&args.out, t0));
    }
    Ok(())
}
