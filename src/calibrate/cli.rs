//! The `calibrate` subcommand.

use std::path::PathBuf;

use super::{CalibrateError, ClaimStudy, calibrate_with, note, targets};
use crate::analysis::{error::AnalysisError, study};
use crate::output_files::{self, FileKind, OutFile};

#[derive(clap::Args, Debug, Clone)]
/// The arguments of `symdyn calibrate`.
pub struct CalibrateArgs {
    /// Model file (`.sdm`).
    pub model: PathBuf,
    /// Targets file (TOML): `[[adjust]]` parameters with bounds, `[[target]]` quantities
    /// (`max_re`, `real_part`, `frequency`, `damping_ratio` of the mode a coordinate
    /// dominates; `frf_peak`: the peak frequency from an input to an output; `claim_margin`:
    /// a study claim holds with a margin, its Jacobian by central differences of the
    /// time-domain analysis).
    #[arg(long)]
    pub targets: PathBuf,
    /// Study file for `claim_margin` targets (default: `STEM.study.toml` beside the model).
    #[arg(long)]
    pub study: Option<PathBuf>,
    /// Starting parameter values (TOML or JSON); they are kept in the output file.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Calibrate the model linearized at its static equilibrium q*, re-solved at every
    /// iterate (Newton's method, as `derive --equilibrium`); the targets' derivatives are
    /// total (q* moves with the parameters).
    #[arg(long)]
    pub equilibrium: bool,
    /// The parameter file to write (TOML; `derive`, `analyze`, `check` accept it).
    /// Replaced only if symdyn calibrate wrote it and it is unchanged (its last line is
    /// the seal); never the model, the targets or the study file.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace any regular file at --out (never an input or a symbolic link).
    #[arg(long)]
    pub force: bool,
    /// No iteration log on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// Runs the calibration and writes the parameter file.
pub fn run(args: &CalibrateArgs) -> Result<(), CalibrateError> {
    let out_opts = output_options(args);
    output_files::check_file(&args.out, FileKind::Parameters, &out_opts)?;
    let mut loaded = crate::load(&args.model, args.params.as_deref())?;
    if args.equilibrium {
        loaded = loaded.at_equilibrium()?;
    }
    let t = targets::read_targets(&args.targets)?;
    let ps = loaded.derivation.parametric();
    let study = claim_study(args, &loaded, &t)?;
    let result = calibrate_with(&ps, &loaded.values, &t, study.as_ref())?;
    if !args.quiet {
        eprintln!("iteration   cost (½|r|²)    max |relative residual|   μ");
        for it in &result.iterations {
            eprintln!(
                "{:>9}   {:<14.6e}  {:<24.6e}  {:.1e}",
                it.number, it.cost, it.max_residual, it.mu
            );
        }
        for (target, reached) in t.target.iter().zip(&result.reached) {
            eprintln!("target {}: reached {reached:.10}", target.describe());
        }
        for (name, v) in &result.values {
            eprintln!("  {name} = {v}");
        }
        if !result.at_bounds.is_empty() {
            eprintln!("at a bound: {}", result.at_bounds.join(", "));
        }
    }
    let text = note::parameter_file(
        &loaded.derivation.model.name,
        &args.targets,
        &t,
        &loaded.values,
        &result,
    );
    OutFile::prepare(&args.out, FileKind::Parameters, &out_opts)?
        .write_all(output_files::seal(&text).as_bytes())?;
    if !result.converged {
        eprintln!(
            "warning: not every target was met within the bounds; {} written with the best values found",
            args.out.display()
        );
    }
    Ok(())
}

/// What `--out` may replace: never the model, the targets or the study file (the
/// starting `--params` file may be replaced by its calibration when symdyn wrote it).
fn output_options(args: &CalibrateArgs) -> output_files::Options {
    let beside = crate::analysis::cli::sibling_study(&args.model);
    output_files::Options::new(args.force)
        .input("model", Some(&args.model))
        .input("targets file", Some(&args.targets))
        .input("study file", args.study.as_deref().or(beside.as_deref()))
}

/// The study that claim-margin targets need (none without such targets): `--study`, or the
/// study file beside the model; the model as `analyze --params` loads it.
fn claim_study(
    args: &CalibrateArgs,
    loaded: &crate::Loaded,
    t: &targets::Targets,
) -> Result<Option<ClaimStudy>, CalibrateError> {
    let needed = t
        .target
        .iter()
        .any(|q| matches!(q, targets::Quantity::ClaimMargin { .. }));
    if !needed {
        return Ok(None);
    }
    let source = args
        .study
        .clone()
        .or_else(|| crate::analysis::cli::sibling_study(&args.model))
        .ok_or(CalibrateError::NoStudy)?;
    let analysis = |e: AnalysisError| CalibrateError::Start(e.into());
    let file = study::read_study(&source).map_err(|e| analysis(e.into()))?;
    let model = crate::analysis::study::system::from_loaded(loaded, args.params.as_deref())
        .map_err(|e| analysis(e.into()))?;
    Ok(Some(ClaimStudy {
        model,
        file,
        source: Some(source),
    }))
}
