//! The `sweep` subcommand: `symdyn sweep MODEL --spec FILE [--samples N] --out DIR [-q]`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use model_dsl::format::Style;
use thiserror::Error;

use super::spec::{self, Design, MAX_SAMPLES, SpecError};
use super::{Metrics, Plan, figures, grid_size, run as run_samples, samples, swept_names};
use crate::analysis::outdir::{OutDir, OutDirError};

#[derive(clap::Args, Debug, Clone)]
/// The arguments of `symdyn sweep`.
pub struct SweepArgs {
    /// Model file (`.sdm`).
    pub model: PathBuf,
    /// Sweep spec (TOML): design, seed, parameter distributions, sets, FRF outputs.
    #[arg(long)]
    pub spec: PathBuf,
    /// Monte Carlo samples (overrides the spec's `samples`; a grid has its own count).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Output directory (sweep.csv, figures/); replaced only if symdyn wrote it.
    #[arg(long, short = 'o')]
    pub out: PathBuf,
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
    /// The output directory.
    #[error(transparent)]
    Out(#[from] OutDirError),
    /// Writing a file.
    #[error("cannot write {path}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A figure.
    #[error("figure {path}: {message}")]
    Figure {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
}

fn csv(
    r: &[Result<Metrics, String>],
    s: &[super::Sample],
    names: &[String],
    sets: &[String],
    outs: &[String],
) -> String {
    let mut o = String::from("sample");
    for n in sets.iter().chain(names) {
        let _ = write!(o, ",{n}");
    }
    o.push_str(",max_re,min_zeta,f1_hz");
    for out in outs {
        let _ = write!(o, ",{out}_peak_hz,{out}_peak_mag");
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
                for (f, h) in &m.peaks {
                    let _ = write!(o, ",{},{}", num(*f), num(*h));
                }
                o.push_str(",\n");
            }
            Err(e) => {
                o.push_str(&",".repeat(3 + 2 * outs.len()));
                let _ = writeln!(o, ",\"{}\"", e.replace('"', "\"\"").replace('\n', " "));
            }
        }
    }
    o
}

/// Runs the sweep and writes DIR/sweep.csv and DIR/figures/.
pub fn run(args: &SweepArgs) -> Result<(), SweepError> {
    let t0 = Instant::now();
    let loaded = crate::load(&args.model, None)?;
    if !args.quiet {
        for w in loaded.rendered_warnings() {
            eprintln!("{w}");
        }
    }
    let spec = spec::read_spec(&args.spec)?;
    let ps = loaded.derivation.parametric();
    let params: Vec<String> = ps.defaults.keys().cloned().collect();
    let invalid = |what: String| SpecError::Invalid {
        path: args.spec.display().to_string(),
        what,
    };
    spec.check(&params, &ps.coordinates, &ps.inputs)
        .map_err(invalid)?;
    let n = match spec.design {
        Design::MonteCarlo => args.samples.unwrap_or(spec.samples) as f64,
        Design::Grid => grid_size(&spec),
    };
    if !(1.0..=MAX_SAMPLES as f64).contains(&n) {
        return Err(invalid(format!(
            "{n} samples: between 1 and {MAX_SAMPLES} are allowed"
        ))
        .into());
    }
    let out = OutDir::prepare(&args.out)?;
    let list = samples(&spec, n as usize);
    let plan = Plan::new(&spec, &ps);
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
    let path = out.tmp.join("sweep.csv");
    std::fs::write(&path, csv(&results, &list, &names, &sets, &outs)).map_err(|source| {
        SweepError::Write {
            path: path.display().to_string(),
            source,
        }
    })?;
    let max_re: Vec<f64> = results
        .iter()
        .map(|r| r.as_ref().map_or(f64::NAN, |m| m.max_re))
        .collect();
    let fig = |p: PathBuf, r: Result<(), Box<dyn std::error::Error + Send + Sync>>| {
        r.map_err(|e| SweepError::Figure {
            path: p.display().to_string(),
            message: e.to_string(),
        })
    };
    let hist = out.tmp.join("figures").join("max_re_histogram.png");
    fig(
        hist.clone(),
        figures::histogram(&hist, "max Re λ [1/s]", &max_re),
    )?;
    for name in &names {
        let x: Vec<f64> = list
            .iter()
            .map(|s| s.values.get(name).copied().unwrap_or(f64::NAN))
            .collect();
        let p = out
            .tmp
            .join("figures")
            .join(format!("max_re_vs_{name}.png"));
        fig(
            p.clone(),
            figures::scatter(&p, name, "max Re λ [1/s]", &x, &max_re),
        )?;
    }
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
