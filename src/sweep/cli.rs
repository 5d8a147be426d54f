//! The `sweep` subcommand: `symdyn sweep MODEL --spec FILE [--samples N] --out DIR [-q]`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use model_dsl::number_style::Style;
use thiserror::Error;

use super::output::{FigureData, write_file};
use super::shard::{self, Shard, ShardRecord};
use super::spec::{self, Design, MAX_SAMPLES, SpecError, SpecProblem};
use super::{
    Metrics, SampleError, SweepPlan, grid_size, run as run_samples, swept_names, time_domain,
};
use crate::output_files::{self, DirKind, OutDir, OutputError};

#[derive(clap::Args, Debug, Clone)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
/// The arguments of `symdyn sweep`.
pub struct SweepArgs {
    /// `merge`: join the shards of a sweep.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// Model file (`.sdm`).
    #[arg(required = true)]
    pub model: Option<PathBuf>,
    /// Sweep spec (TOML): design, seed, parameter distributions, sets, FRF outputs, and
    /// optionally `[time_domain]`: RMS and peaks of outputs in a study case per sample.
    #[arg(long, required = true)]
    pub spec: Option<PathBuf>,
    /// Monte Carlo samples (overrides the spec's `samples`; a grid has its own count).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Linearize every sample at its static equilibrium q*, re-solved for the sample's
    /// values (Newton's method, as `derive --equilibrium`, warm started at the defaults' q*).
    #[arg(long)]
    pub equilibrium: bool,
    /// Only part K of N of the samples (1 ≤ K ≤ N; samples ⌊(K−1)S/N⌋ to ⌊KS/N⌋ − 1 of S):
    /// DIR/sweep.csv holds their rows as one run numbers them, DIR/shard.toml records the
    /// part; `symdyn sweep merge` joins the N directories into the output of one run.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Output directory (sweep.csv, figures/); replaced only if symdyn wrote it.
    #[arg(long, short = 'o', required = true)]
    pub out: Option<PathBuf>,
    /// Replace the previous sweep at --out even if a file in it was changed since, or it
    /// is another command's output (files symdyn did not write are never removed).
    #[arg(long)]
    pub force: bool,
    /// No progress bar or summary on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The subcommands of `symdyn sweep`.
#[derive(clap::Subcommand, Debug, Clone)]
pub enum SweepCommand {
    /// Join the output directories of `symdyn sweep --shard K/N` (every K of one N, of the
    /// same model, spec and options) into the output one run gives: the same sweep.csv and
    /// figures, byte for byte.
    Merge(super::merge::MergeArgs),
}

/// Why a sweep failed.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The model.
    #[error(transparent)]
    Model(#[from] model_dsl::Error),
    /// The spec file.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// No static equilibrium at the defaults (`--equilibrium`).
    #[error(transparent)]
    Equilibrium(#[from] model_dsl::numeric::EquilibriumError),
    /// The output directory.
    #[error(transparent)]
    Out(#[from] OutputError),
    /// The time-domain case.
    #[error(transparent)]
    TimeDomain(#[from] super::time_domain::TimeDomainError),
    /// Writing sweep.csv, shard.toml or a figure.
    #[error(transparent)]
    Output(#[from] super::output::WriteError),
    /// Arguments clap requires were missing (not reached: clap checks them first).
    #[error("sweep: MODEL, --spec and --out are required")]
    Usage,
    /// `sweep merge`.
    #[error(transparent)]
    Merge(#[from] super::merge::MergeError),
}

/// The CSV's metric columns after the parameters: eigenvalue metrics, FRF peaks, then the
/// time-domain columns `CASE_OUT_rms`, `CASE_OUT_peak`.
fn metric_columns(outs: &[String], time: &[String]) -> Vec<String> {
    let mut c: Vec<String> = ["max_re", "min_zeta", "f1_hz"].map(String::from).to_vec();
    for out in outs {
        c.push(format!("{out}_peak_hz"));
        c.push(format!("{out}_peak_mag"));
    }
    c.extend(time.iter().cloned());
    c
}

/// `CASE_OUT_rms`, `CASE_OUT_peak` for each time-domain output, in spec order.
fn time_columns(spec: &spec::Spec) -> Vec<String> {
    spec.time_domain.as_ref().map_or(Vec::new(), |t| {
        t.outputs
            .iter()
            .flat_map(|o| {
                [
                    format!("{}_{o}_rms", t.case),
                    format!("{}_{o}_peak", t.case),
                ]
            })
            .collect()
    })
}

/// The CSV's header line: `sample`, the sets, the swept parameters, the metrics, `error`.
fn csv_header(names: &[String], sets: &[String], columns: &[String]) -> String {
    let mut o = String::from("sample");
    for n in sets.iter().chain(names).chain(columns) {
        let _ = write!(o, ",{n}");
    }
    o.push_str(",error\n");
    o
}

/// The CSV's rows, the first numbered `first` (a shard's first sample).
fn csv_rows(
    r: &[Result<Metrics, SampleError>],
    s: &[super::Sample],
    names: &[String],
    columns: &[String],
    first: usize,
) -> String {
    let mut o = String::new();
    let num = |x: f64| Style::Exact.format(x);
    for (i, (res, sample)) in r.iter().zip(s).enumerate() {
        let _ = write!(o, "{}", first + i);
        for label in &sample.options {
            let _ = write!(o, ",\"{}\"", label.replace('"', "\"\""));
        }
        for n in names {
            let _ = write!(
                o,
                ",{}",
                sample.values.get(n).map_or(String::new(), |v| num(*v))
            );
        }
        match res {
            Ok(m) => {
                let _ = write!(o, ",{},{},{}", num(m.max_re), num(m.min_zeta), num(m.f1_hz));
                for (a, b) in m.peaks.iter().chain(&m.time) {
                    let _ = write!(o, ",{},{}", num(*a), num(*b));
                }
                o.push_str(",\n");
            }
            Err(e) => {
                o.push_str(&",".repeat(columns.len()));
                let e = e.to_string();
                let _ = writeln!(o, ",\"{}\"", e.replace('"', "\"\"").replace('\n', " "));
            }
        }
    }
    o
}

/// The paths `clap` requires when there is no subcommand.
fn paths(args: &SweepArgs) -> Result<(&PathBuf, &PathBuf, &PathBuf), SweepError> {
    match (&args.model, &args.spec, &args.out) {
        (Some(m), Some(s), Some(o)) => Ok((m, s, o)),
        _ => Err(SweepError::Usage),
    }
}

/// Runs the sweep (or `merge`) and writes DIR/sweep.csv and DIR/figures/ (a shard:
/// DIR/sweep.csv of its rows and DIR/shard.toml).
pub fn run(args: &SweepArgs) -> Result<(), SweepError> {
    if let Some(SweepCommand::Merge(m)) = &args.command {
        return Ok(super::merge::run(m)?);
    }
    let t0 = Instant::now();
    let (model, spec_path, out_path) = paths(args)?;
    let out_opts = output_files::Options::new(args.force);
    output_files::check_dir(out_path, DirKind::Sweep, &out_opts)?;
    let mut loaded = crate::load(model, None)?;
    if args.equilibrium {
        loaded = loaded.at_equilibrium()?;
    }
    if !args.quiet {
        for w in loaded.rendered_warnings() {
            eprintln!("{w}");
        }
    }
    let spec = spec::read_spec(spec_path)?;
    let ps = loaded.derivation.parametric();
    let params: Vec<String> = ps.user_parameters();
    let invalid = |what: SpecProblem| what.locate(&spec, spec_path);
    spec.check(&params, &ps.coordinates, &ps.inputs)
        .map_err(invalid)?;
    let n = match spec.design {
        Design::MonteCarlo => args.samples.unwrap_or(spec.samples) as f64,
        Design::Grid => grid_size(&spec),
    };
    if !(1.0..=MAX_SAMPLES as f64).contains(&n) {
        return Err(invalid(SpecProblem::SampleCount(n)).into());
    }
    let mut plan = SweepPlan::new(&spec, &ps);
    let (mut time_steps, mut study) = (None, None);
    if let Some(t) = &spec.time_domain {
        study = time_domain::study_path(t, spec_path, model);
        let case = time_domain::TimeDomain::new(t, study.clone(), &loaded)?;
        time_steps = Some(case.steps());
        plan = plan.with_time_domain(case);
    }
    let range = args.shard.map_or(0..n as usize, |s| s.range(n as usize));
    // The estimate before any sample is drawn or the output directory made.
    spec::check_cost(
        &spec,
        range.len() as f64,
        2 * ps.coordinates.len(),
        time_steps,
    )
    .map_err(invalid)?;
    let out = OutDir::prepare(out_path, DirKind::Sweep, &out_opts)?;
    let list = super::samples_in(&spec, n as usize, range.clone());
    let bar = crate::progress::bar(
        list.len() as u64,
        args.quiet,
        "{bar:40} {pos}/{len} samples, {elapsed} (eta {eta})",
    );
    let results = run_samples(&ps, &plan, &list, &|| bar.inc(1));
    bar.finish_and_clear();
    let names = swept_names(&spec);
    let sets: Vec<String> = spec.set.iter().map(|s| s.name.clone()).collect();
    let outs: Vec<String> = spec.frf.as_ref().map_or(Vec::new(), |f| f.outputs.clone());
    let time = time_columns(&spec);
    let columns = metric_columns(&outs, &time);
    let mut text = csv_header(&names, &sets, &columns);
    text.push_str(&csv_rows(&results, &list, &names, &columns, range.start));
    write_file(&out.tmp.join("sweep.csv"), text)?;
    let data = FigureData::of_results(&results, &list, &names, &time);
    let Some(part) = args.shard else {
        data.write(&out.tmp.join("figures"))?;
        out.commit()?;
        if !args.quiet {
            eprintln!("{}", data.summary(out_path, t0));
        }
        return Ok(());
    };
    let record = ShardRecord {
        shard: part.index,
        shards: part.count,
        first_sample: range.start,
        end_sample: range.end,
        samples: n as usize,
        symdyn: env!("CARGO_PKG_VERSION").to_string(),
        model_sha256: shard::sha256(&[&shard::file_bytes(Some(model))]),
        spec_sha256: shard::sha256(&[
            spec.text.as_ref().map_or(&[][..], |t| t.1.as_bytes()),
            &shard::file_bytes(study.as_deref()),
        ]),
        equilibrium: args.equilibrium,
        sets: sets.len(),
        parameters: names,
        time_columns: time,
    };
    write_file(&out.tmp.join(shard::RECORD), record.text())?;
    out.commit()?;
    if !args.quiet {
        let which = match range.len() {
            0 => "no samples".to_string(),
            _ => format!("samples {} to {}", range.start, range.end - 1),
        };
        eprintln!(
            "shard {}/{}, {which} of {n}: {}",
            part.index,
            part.count,
            data.summary(out_path, t0)
        );
    }
    Ok(())
}
