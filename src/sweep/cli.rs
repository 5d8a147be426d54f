//! The `sweep` subcommand: `symdyn sweep MODEL --spec FILE [--samples N] --out DIR [-q]`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use model_dsl::number_style::Style;
use thiserror::Error;

use super::spec::{self, Design, MAX_SAMPLES, SpecError, SpecProblem};
use super::{
    Metrics, SampleError, SweepPlan, figures, grid_size, run as run_samples, samples, swept_names,
    time_domain,
};
use crate::output_files::{self, DirKind, OutDir, OutputError};

#[derive(clap::Args, Debug, Clone)]
/// The arguments of `symdyn sweep`.
pub struct SweepArgs {
    /// Model file (`.sdm`).
    pub model: PathBuf,
    /// Sweep spec (TOML): design, seed, parameter distributions, sets, FRF outputs, and
    /// optionally `[time_domain]`: RMS and peaks of outputs in a study case per sample.
    #[arg(long)]
    pub spec: PathBuf,
    /// Monte Carlo samples (overrides the spec's `samples`; a grid has its own count).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Linearize every sample at its static equilibrium q*, re-solved for the sample's
    /// values (Newton's method, as `derive --equilibrium`, warm started at the defaults' q*).
    #[arg(long)]
    pub equilibrium: bool,
    /// Output directory (sweep.csv, figures/); replaced only if symdyn wrote it.
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Replace the previous sweep at --out even if a file in it was changed since, or it
    /// is another command's output (files symdyn did not write are never removed).
    #[arg(long)]
    pub force: bool,
    /// No progress bar or summary on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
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
    Equilibrium(#[from] model_dsl::numeric::equilibrium::EquilibriumError),
    /// The output directory.
    #[error(transparent)]
    Out(#[from] OutputError),
    /// Writing a file.
    #[error("cannot write {path}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The time-domain case.
    #[error(transparent)]
    TimeDomain(#[from] super::time_domain::TimeDomainError),
    /// A figure.
    #[error("figure {path}: {message}")]
    Figure {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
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

fn csv(
    r: &[Result<Metrics, SampleError>],
    s: &[super::Sample],
    names: &[String],
    sets: &[String],
    columns: &[String],
) -> String {
    let mut o = String::from("sample");
    for n in sets.iter().chain(names).chain(columns) {
        let _ = write!(o, ",{n}");
    }
    o.push_str(",error\n");
    let num = |x: f64| Style::Exact.format(x);
    for (i, (res, sample)) in r.iter().zip(s).enumerate() {
        let _ = write!(o, "{i}");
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

/// Into `dir`: a histogram of each metric `(file stem, axis label, per-sample values)`, and
/// each metric but the peaks against each swept parameter.
fn write_figures(
    dir: &std::path::Path,
    list: &[super::Sample],
    names: &[String],
    metrics: &[(String, String, Vec<f64>)],
) -> Result<(), SweepError> {
    let fig = |p: PathBuf, r: Result<(), Box<dyn std::error::Error + Send + Sync>>| {
        r.map_err(|e| SweepError::Figure {
            path: p.display().to_string(),
            message: e.to_string(),
        })
    };
    for (stem, label, values) in metrics {
        let file = |text: String| dir.join(format!("{}.png", model_dsl::names::file_stem(&text)));
        let hist = file(format!("{stem}_histogram"));
        fig(hist.clone(), figures::histogram(&hist, label, values))?;
        if stem.ends_with("_peak") {
            continue;
        }
        for name in names {
            let x: Vec<f64> = list
                .iter()
                .map(|s| s.values.get(name).copied().unwrap_or(f64::NAN))
                .collect();
            let p = file(format!("{stem}_vs_{name}"));
            fig(p.clone(), figures::scatter(&p, name, label, &x, values))?;
        }
    }
    Ok(())
}

/// Runs the sweep and writes DIR/sweep.csv and DIR/figures/.
pub fn run(args: &SweepArgs) -> Result<(), SweepError> {
    let t0 = Instant::now();
    let out_opts = output_files::Options::new(args.force);
    output_files::check_dir(&args.out, DirKind::Sweep, &out_opts)?;
    let mut loaded = crate::load(&args.model, None)?;
    if args.equilibrium {
        loaded = loaded.at_equilibrium()?;
    }
    if !args.quiet {
        for w in loaded.rendered_warnings() {
            eprintln!("{w}");
        }
    }
    let spec = spec::read_spec(&args.spec)?;
    let ps = loaded.derivation.parametric();
    let params: Vec<String> = ps.user_parameters();
    let invalid = |what: SpecProblem| what.locate(&spec, &args.spec);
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
    let mut time_steps = None;
    if let Some(t) = &spec.time_domain {
        let study = time_domain::study_path(t, &args.spec, &args.model);
        let case = time_domain::TimeDomain::new(t, study, &loaded)?;
        time_steps = Some(case.steps());
        plan = plan.with_time_domain(case);
    }
    // The estimate before any sample is drawn or the output directory made.
    spec::check_cost(&spec, n, 2 * ps.coordinates.len(), time_steps).map_err(invalid)?;
    let out = OutDir::prepare(&args.out, DirKind::Sweep, &out_opts)?;
    let list = samples(&spec, n as usize);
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
    let path = out.tmp.join("sweep.csv");
    let text = csv(&results, &list, &names, &sets, &columns);
    output_files::write_new(&path, text).map_err(|source| SweepError::Write {
        path: path.display().to_string(),
        source,
    })?;
    let max_re: Vec<f64> = results
        .iter()
        .map(|r| r.as_ref().map_or(f64::NAN, |m| m.max_re))
        .collect();
    let mut metrics = vec![(
        "max_re".to_string(),
        "max Re λ [1/s]".to_string(),
        max_re.clone(),
    )];
    for (k, column) in time.iter().enumerate() {
        let values = results
            .iter()
            .map(|r| {
                r.as_ref().map_or(f64::NAN, |m| {
                    let (rms, peak) = m.time[k / 2];
                    if k % 2 == 0 { rms } else { peak }
                })
            })
            .collect();
        metrics.push((column.clone(), column.clone(), values));
    }
    write_figures(&out.tmp.join("figures"), &list, &names, &metrics)?;
    out.commit()?;
    if !args.quiet {
        let failed = results.iter().filter(|r| r.is_err()).count();
        let ok: Vec<f64> = max_re.iter().copied().filter(|x| x.is_finite()).collect();
        let (lo, hi) = ok
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        eprintln!(
            "wrote {} ({} samples, {failed} failed) in {:.0} ms: max Re λ from {lo:.4} to {hi:.4} 1/s",
            args.out.join("sweep.csv").display(),
            list.len(),
            t0.elapsed().as_secs_f64() * 1e3
        );
    }
    Ok(())
}
