//! The `analyze` subcommand: `symdyn analyze MODEL --out DIR [--study FILE] [--params FILE]`.
//!
//! MODEL is a `.sdm` model file (derived with `model-dsl`) or the JSON written by
//! `symdyn derive --format json`. Without `--study`, a file `STEM.study.toml` next to the
//! model is used if it exists (e.g. `models/shallot_planter.study.toml` for
//! `models/shallot_planter.sdm`); otherwise every study key takes its default and the
//! model-derived defaults are listed in the report. `--no-study` forces the defaults.

use model_dsl::number_style::Style;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::compute::Stages;
use super::compute::analyze;
use super::error::{AnalysisError, OutputError};
use super::report;
use super::study::StudyError;
use super::study::system::System;
use super::study::system::SystemError;
use super::study::{self, StudyFile};
use crate::output_files::{self, DirKind, OutDir};

#[derive(clap::Args, Debug, Clone)]
/// The arguments of `symdyn analyze`.
pub struct AnalyzeArgs {
    /// Model file: `.sdm` source, or the JSON of `symdyn derive --format json`.
    pub model: PathBuf,
    /// Output directory: created, or replaced if it holds a previous symdyn report,
    /// unchanged, and nothing else (a directory with other files is refused).
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Replace the previous report at --out even if a file in it was changed since, or it
    /// is another command's output (files symdyn did not write are never removed).
    #[arg(long)]
    pub force: bool,
    /// Study file (TOML); default: `STEM.study.toml` beside the model, if present.
    #[arg(long)]
    pub study: Option<PathBuf>,
    /// Ignore any study file beside the model and use the defaults.
    #[arg(long, conflicts_with = "study")]
    pub no_study: bool,
    /// Parameter values overriding the model's defaults (TOML or JSON, name → value).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Also analyze the model with these coordinates held at the operating point, and
    /// compare it with the full model in the report: modes, and RMS and peaks of the
    /// remaining outputs in every case.
    #[arg(long, value_delimiter = ',', value_name = "COORD[,COORD…]")]
    pub freeze: Vec<String>,
    /// Linearize at the static equilibrium q* (G(q*) = 0, inputs at zero; Newton's method
    /// from q = 0) instead of q = 0; the report gives q* (the static deflections).
    #[arg(long)]
    pub equilibrium: bool,
    /// Add a section on which parameters move the slowest mode, the mode each coordinate
    /// dominates and each coordinate's FRF peak (dλ/dp and d|H|/dp from the symbolic
    /// derivatives of the matrix entries; needs a `.sdm` model).
    #[arg(long)]
    pub sensitivities: bool,
    /// Show and write every output: above 40 outputs the report shows only the study's
    /// free-response coordinates and the 10 largest peaks of each unit, and the
    /// time-series and FRF CSV files hold only those (`rms_peak.csv` and `summary.json`
    /// always hold every output).
    #[arg(long)]
    pub all_outputs: bool,
    /// No progress output on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The study file beside a model: `dir/STEM.study.toml`.
pub fn sibling_study(model: &Path) -> Option<PathBuf> {
    let stem = model.file_stem()?.to_str()?;
    let p = model.with_file_name(format!("{stem}.study.toml"));
    p.is_file().then_some(p)
}

/// Loads a model by its extension: a derived JSON file, or a `.sdm` file through
/// [`crate::load()`]. Returns the model and its warnings, rendered (none for JSON).
pub fn load_model(
    path: &Path,
    params: Option<&Path>,
) -> Result<(System, Vec<String>), SystemError> {
    load_model_at(path, params, false)
}

/// [`load_model`], at the static equilibrium if `equilibrium` is set (`.sdm` models only).
pub fn load_model_at(
    path: &Path,
    params: Option<&Path>,
    equilibrium: bool,
) -> Result<(System, Vec<String>), SystemError> {
    load_model_checked(path, params, equilibrium, |_| Ok(()))
}

/// [`load_model_at`], calling `check` with the model's sizes before its dense matrices are
/// built (the cost estimate of [`study::cost::check_sizes`]).
pub fn load_model_checked<E: From<SystemError>>(
    path: &Path,
    params: Option<&Path>,
    equilibrium: bool,
    check: impl FnOnce(study::cost::Sizes) -> Result<(), E>,
) -> Result<(System, Vec<String>), E> {
    if !path.exists() {
        return Err(SystemError::Missing(path.to_path_buf()).into());
    }
    match path.extension().and_then(|e| e.to_str()) {
        Some("json") => {
            if params.is_some() {
                return Err(SystemError::ParamsNeedSdm.into());
            }
            if equilibrium {
                return Err(SystemError::EquilibriumNeedsSdm.into());
            }
            let json = System::read_derive_json(path)?;
            check(study::cost::Sizes {
                coordinates: json.coordinates.len(),
                inputs: json.inputs.len(),
                parameters: json.parameters.len(),
            })?;
            Ok((System::from_json_document(path, &json)?, Vec::new()))
        }
        _ => {
            let mut loaded = crate::load(path, params).map_err(SystemError::from)?;
            let m = &loaded.derivation.model;
            check(study::cost::Sizes {
                coordinates: m.coords.len(),
                inputs: m.inputs.len(),
                parameters: m.params.len(),
            })?;
            if equilibrium {
                loaded = loaded.at_equilibrium().map_err(SystemError::from)?;
            }
            let model = super::study::system::from_loaded(&loaded, params)?;
            let mut warnings = loaded.rendered_warnings();
            let file = loaded.derivation.file.as_deref();
            warnings.extend(
                (loaded.derivation.unbalanced_warning(&loaded.values)).map(|w| w.render(file)),
            );
            Ok((model, warnings))
        }
    }
}

/// The study of `args`: `--study`, the file beside the model, or the defaults.
fn study_of(args: &AnalyzeArgs) -> Result<(StudyFile, Option<PathBuf>), StudyError> {
    Ok(match (&args.study, args.no_study) {
        (Some(p), _) => (study::read_study(p)?, Some(p.clone())),
        (None, true) => (StudyFile::default(), None),
        (None, false) => match sibling_study(&args.model) {
            Some(p) => (study::read_study(&p)?, Some(p)),
            None => (StudyFile::default(), None),
        },
    })
}

/// The model of `args`, refused before its dense matrices are built when the run's
/// estimate is over a limit ([`study::cost::check_sizes`]): at the study key that sets the
/// cost, or with the model's size.
fn load_within_limits(
    args: &AnalyzeArgs,
    file: &StudyFile,
) -> Result<(System, Vec<String>), AnalysisError> {
    let check = |sizes| {
        study::cost::check_sizes(file, sizes, args.sensitivities).map_err(|e| match e {
            study::cost::TooLarge::Study(e) => AnalysisError::from(match &file.text {
                Some(t) => study::locate::locate(e, &t.0, &t.1),
                None => e,
            }),
            model => AnalysisError::ModelTooLarge {
                path: args.model.clone(),
                source: Box::new(model),
            },
        })
    };
    load_model_checked(&args.model, args.params.as_deref(), args.equilibrium, check)
}

/// The sensitivity section's numbers: the `.sdm` model's symbolic form at `--params`, at
/// the operating point the model was analysed at (the same [`System`], never reloaded).
fn sensitivities(
    model: &System,
    results: &super::compute::Results,
) -> Result<super::compute::sensitivity::SensitivityReport, AnalysisError> {
    let Some(symbolic) = &model.symbolic else {
        return Err(SystemError::SensitivitiesNeedSdm.into());
    };
    super::compute::sensitivity::compute(&symbolic.system, &symbolic.values, model, results)
        .map_err(|e| super::compute::numeric_error::NumericError::Sensitivities(e).into())
}

/// Runs the whole analysis and writes the report; progress goes to stderr.
pub fn run(args: &AnalyzeArgs) -> Result<(), AnalysisError> {
    let t0 = Instant::now();
    let quiet = args.quiet;
    let mut progress = |msg: &str| {
        if !quiet {
            eprintln!("{msg}");
        }
    };
    let mut stages = Stages::new(&mut progress).with_spinner(crate::progress::spinner(quiet));
    stages.say(&format!("symdyn analyze {}", args.model.display()));

    // Check the output directory first: a bad --out should fail before any work; it is
    // created only once the inputs are read.
    let out_opts = output_files::Options::new(args.force);
    output_files::check_dir(&args.out, DirKind::Report, &out_opts).map_err(OutputError::from)?;

    // The study first: the run's estimate needs it before the model's matrices exist.
    let (file, source) = study_of(args)?;
    stages.start("load model");
    let (model, warnings) = load_within_limits(args, &file)?;
    // Warnings are not progress: printed even with --quiet, like `check` does.
    for w in &warnings {
        eprintln!("{w}");
    }
    // A bad --freeze fails before any work.
    if !args.freeze.is_empty() {
        model.frozen(&args.freeze)?;
    }

    stages.start("study");
    let plan = study::resolve_outputs(&file, source, &model, args.all_outputs)?;
    match &plan.source {
        Some(p) => stages.say(&format!("  study file {}", p.display())),
        None => stages.say("  no study file: using defaults derived from the model"),
    }

    let out = OutDir::prepare(&args.out, DirKind::Report, &out_opts).map_err(OutputError::from)?;
    let mut results = analyze(&model, &plan, &mut stages)?;
    if !args.freeze.is_empty() {
        stages.start("reduced model (--freeze)");
        results.reduction = Some(super::compute::reduced::compare(
            &model,
            &plan,
            &results,
            &args.freeze,
        )?);
    }
    if args.sensitivities {
        stages.start("sensitivities");
        results.sensitivities = Some(sensitivities(&model, &results)?);
    }

    stages.start("figures + CSV (2 threads)");
    let (fig_ms, csv_ms) = report::write_figures_and_csvs(&out.tmp, &model, &plan, &results)?;
    stages.finish();
    for (stage, ms) in [
        ("  of which figures (PNG + SVG)", fig_ms),
        ("  of which CSV files", csv_ms),
    ] {
        stages.say(&format!("  {stage:<28} {:>9} ms", Style::Fixed(1).of(ms)));
        stages.timings.push(super::compute::Timing {
            stage: stage.trim().to_string(),
            ms,
        });
    }
    results.timings = stages.timings.clone();

    stages.start("report.md + summary.json");
    report::write_report(&out.tmp, &model, &plan, &results)?;
    stages.start("move into place");
    let dest = out.out.clone();
    out.commit().map_err(OutputError::from)?;
    stages.finish();
    stages.clear();
    stages.say(&format!(
        "wrote {} in {} ms: max Re λ = {} 1/s{}",
        dest.join("report.md").display(),
        Style::Fixed(0).of(t0.elapsed().as_secs_f64() * 1e3),
        Style::Fixed(4).of(results.max_re),
        claims_tally(&results.claims)
    ));
    Ok(())
}

/// `, 4 of 9 claims hold` for the last line; nothing for a study without claims.
fn claims_tally(claims: &[super::compute::claim_verdicts::Claim]) -> String {
    if claims.is_empty() {
        return String::new();
    }
    let holding = claims.iter().filter(|c| c.holds == Some(true)).count();
    format!(", {holding} of {} claims hold", claims.len())
}
