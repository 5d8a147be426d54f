//! The `symdyn` command line.

use clap::{Parser, Subcommand, ValueEnum};
use model_dsl::output::{Format, count, render};
use model_dsl::{Derivation, ParamValues};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "symdyn",
    version,
    about = "Linearized multibody vibration models from energies"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum FormatArg {
    Text,
    Latex,
    Markdown,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
enum ScalarArg {
    F64,
    F32,
}

impl From<ScalarArg> for model_dsl::emit::Scalar {
    fn from(s: ScalarArg) -> Self {
        match s {
            ScalarArg::F64 => model_dsl::emit::Scalar::F64,
            ScalarArg::F32 => model_dsl::emit::Scalar::F32,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Derive and print the linearized equations (M, C, K, E0, E1, G, state space).
    Derive {
        /// Model file (`.sdm`).
        model: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: FormatArg,
        /// Parameter values overriding the model's defaults (TOML or JSON, name → number).
        #[arg(long)]
        params: Option<PathBuf>,
    },
    /// Print the generated `no_std` Rust module (what `symdyn_codegen::include_model!` expands to).
    Emit {
        model: PathBuf,
        /// Scalar type of the generated code.
        #[arg(long, value_enum, default_value = "f64")]
        scalar: ScalarArg,
        /// Path of the module providing libm's functions. `::symdyn_codegen::rt` also
        /// provides the model-independent support (RK4, probing); with any other path,
        /// e.g. `::libm` for a crate that depends on `libm` instead of `symdyn-codegen`,
        /// the support is emitted into the module.
        #[arg(long, default_value = "::symdyn_codegen::rt")]
        runtime: String,
    },
    /// Vibration analysis and report: stability, free and forced time responses, RMS/peak,
    /// frequency response, the paper's claims (report.md, CSV, summary.json, figures).
    Analyze(symdyn::analysis::cli::AnalyzeArgs),
    /// Check a model: parse, validate and derive it; print warnings; print nothing else.
    Check {
        model: PathBuf,
        #[arg(long)]
        params: Option<PathBuf>,
    },
}

fn load(model: &Path, params: Option<&Path>) -> Result<(Derivation, ParamValues), String> {
    let der = model_dsl::derive_file(model).map_err(|e| e.to_string())?;
    // The derivation keeps the source it was read from: render against it, no re-read.
    for w in &der.model.warnings {
        eprintln!("{}", w.render(der.file.as_deref()));
    }
    let values = match params {
        Some(p) => model_dsl::read_param_file(p).map_err(|e| e.to_string())?,
        None => ParamValues::new(),
    };
    Ok((der, values))
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Derive {
            model,
            format,
            params,
        } => {
            let (der, values) = load(&model, params.as_deref())?;
            let format = match format {
                FormatArg::Text => Format::Text,
                FormatArg::Latex => Format::Latex,
                FormatArg::Markdown => Format::Markdown,
                FormatArg::Json => Format::Json,
            };
            let out = render(&der, &values, format).map_err(|e| e.to_string())?;
            print!("{out}");
            Ok(())
        }
        Command::Emit {
            model,
            scalar,
            runtime,
        } => {
            let der = model_dsl::derive_file(&model).map_err(|e| e.to_string())?;
            let runtime = syn::parse_str::<syn::Path>(&runtime)
                .map_err(|e| format!("--runtime `{runtime}`: {e}"))?;
            let opts = model_dsl::emit::Options {
                scalar: scalar.into(),
                runtime: model_dsl::emit::Runtime::at(quote::ToTokens::to_token_stream(&runtime)),
                ..Default::default()
            };
            let tokens = model_dsl::emit::emit(&der, &opts).map_err(|e| e.to_string())?;
            let file = syn::parse2::<syn::File>(tokens).map_err(|e| e.to_string())?;
            print!("{}", prettyplease::unparse(&file));
            Ok(())
        }
        Command::Analyze(args) => symdyn::analysis::cli::run(&args),
        Command::Check { model, params } => {
            let (der, values) = load(&model, params.as_deref())?;
            let sys = der.linear_system(&values).map_err(|e| e.to_string())?;
            let m = &der.model;
            eprintln!(
                "{}: ok: model `{}`, {}, {}, {}; M is positive definite",
                model.display(),
                m.name,
                count(sys.coordinates.len(), "coordinate"),
                count(sys.inputs.len(), "input"),
                count(m.params.len(), "parameter")
            );
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprint!("{msg}");
            if !msg.ends_with('\n') {
                eprintln!();
            }
            ExitCode::FAILURE
        }
    }
}
