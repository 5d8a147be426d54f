//! The `analyze` subcommand: `symdyn analyze MODEL --out DIR [--study FILE] [--params FILE]`.
//!
//! MODEL is a `.sdm` model file (derived with `model-dsl`) or the JSON written by
//! `symdyn derive --format json`. Without `--study`, a file `STEM.study.toml` next to the
//! model is used if it exists (e.g. `models/shallot_planter.study.toml` for
//! `models/shallot_planter.sdm`); otherwise every study key takes its default and the
//! model-derived defaults are listed in the report. `--no-study` forces the defaults.

use model_dsl::format::Style;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::error::{AnalysisError, OutputError, SystemError};
use super::outdir::OutDir;
use super::report;
use super::study::{self, StudyFile};
use super::{Stages, System, analyze};

#[derive(clap::Args, Debug, Clone)]
/// The arguments of `symdyn analyze`.
pub struct AnalyzeArgs {
    /// Model file: `.sdm` source, or the JSON of `symdyn derive --format json`.
    pub model: PathBuf,
    /// Output directory: created, or replaced if it holds a previous symdyn report and
    /// nothing else (a directory with other files is refused).
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Study file (TOML); default: `STEM.study.toml` beside the model, if present.
    #[arg(long)]
    pub study: Option<PathBuf>,
    /// Ignore any study file beside the model and use the defaults.
    #[arg(long, conflicts_with = "study")]
    pub no_study: bool,
    /// Parameter values overriding the model's defaults (TOML or JSON, name → value).
    #[arg(long)]
    pub params: Option<PathBuf>,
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
    if !path.exists() {
        return Err(SystemError::Missing(path.to_path_buf()));
    }
    match path.extension().and_then(|e| e.to_str()) {
        Some("json") => {
            if params.is_some() {
                return Err(SystemError::ParamsNeedSdm);
            }
            Ok((System::from_json_file(path)?, Vec::new()))
        }
        _ => {
            let loaded = crate::load(path, params)?;
            let model = super::model::from_loaded(&loaded, params)?;
            Ok((model, loaded.rendered_warnings()))
        }
    }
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
    let mut stages = Stages::new(&mut progress);
    stages.say(&format!("symdyn analyze {}", args.model.display()));

    // Check the output directory first: a bad --out should fail before any work.
    let out = OutDir::prepare(&args.out).map_err(OutputError::from)?;

    stages.start("load model");
    let (model, warnings) = load_model(&args.model, args.params.as_deref())?;
    // Warnings are not progress: printed even with --quiet, like `check` does.
    for w in &warnings {
        eprintln!("{w}");
    }

    stages.start("study");
    let (file, source): (StudyFile, Option<PathBuf>) = match (&args.study, args.no_study) {
        (Some(p), _) => (study::read_study(p)?, Some(p.clone())),
        (None, true) => (StudyFile::default(), None),
        (None, false) => match sibling_study(&args.model) {
            Some(p) => (study::read_study(&p)?, Some(p)),
            None => (StudyFile::default(), None),
        },
    };
    let plan = study::resolve(&file, source, &model)?;
    match &plan.source {
        Some(p) => stages.say(&format!("  study file {}", p.display())),
        None => stages.say("  no study file: using defaults derived from the model"),
    }

    let mut results = analyze(&model, &plan, &mut stages)?;

    stages.start("figures + CSV (2 threads)");
    let (fig_ms, csv_ms) = report::write_figures_and_csvs(&out.tmp, &model, &plan, &results)?;
    stages.finish();
    for (stage, ms) in [
        ("  of which figures (PNG + SVG)", fig_ms),
        ("  of which CSV files", csv_ms),
    ] {
        stages.say(&format!("  {stage:<28} {:>9} ms", Style::Fixed(1).of(ms)));
        stages.timings.push(super::Timing {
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
fn claims_tally(claims: &[super::claims::Claim]) -> String {
    if claims.is_empty() {
        return String::new();
    }
    let holding = claims.iter().filter(|c| c.holds == Some(true)).count();
    format!(", {holding} of {} claims hold", claims.len())
}
