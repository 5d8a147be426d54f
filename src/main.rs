//! The `symdyn` command line.

use clap::{CommandFactory, Parser, Subcommand, ValueEnum};
use model_dsl::output::{Eigenvalues, Format, RenderOptions, count, render_with};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use symdyn::Loaded;
use symdyn::analysis::AnalysisError;

/// Why a command failed; printed with its causes by [`symdyn::error_chain`].
#[derive(Debug, thiserror::Error)]
enum CliError {
    /// The model, its parameters or its numbers (rendered with file:line:col).
    #[error(transparent)]
    Model(#[from] model_dsl::Error),
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// `--freeze` names something that cannot be frozen.
    #[error(transparent)]
    Freeze(#[from] model_dsl::reduce::FreezeError),
    /// `--equilibrium` found no rest position.
    #[error(transparent)]
    Equilibrium(#[from] model_dsl::numeric::equilibrium::EquilibriumError),
    /// `symdyn diff` failed (exit code 2, as the `diff` tool's).
    #[error(transparent)]
    Diff(#[from] symdyn::diff::DiffError),
    #[error(transparent)]
    Calibrate(#[from] symdyn::calibrate::CalibrateError),
    #[error(transparent)]
    Sweep(#[from] symdyn::sweep::cli::SweepError),
    /// `symdyn fmu` could not build the FMU.
    #[error("cannot build the FMU")]
    Fmu(#[from] symdyn::fmu::FmuError),
    #[error("--runtime `{path}`")]
    Runtime {
        path: String,
        #[source]
        source: syn::Error,
    },
    /// The emitter produced tokens that are not a Rust file (a bug of the emitter).
    #[error("the emitted module does not parse as Rust")]
    EmittedCode(#[source] syn::Error),
}

/// What `symdyn fmu --help` says after the options: the variables and how each
/// interface advances the state.
const FMU_HELP: &str = "\
Variables: every parameter (causality parameter, variability tunable, with its unit and
description), the inputs, the outputs y = [q ; dot(q)], the states x[...] and their
derivatives der(x[...]).

Stepping: Co-Simulation uses the exact zero-order-hold discretization of the state
space, x+ = Phi x + Gamma u with [Phi Gamma; 0 I] = exp([A B; 0 0] h), the inputs held
at their values at the start of each communication step (Phi and Gamma recomputed when
h or a parameter changes). Model Exchange gives dx/dt = A x + B u to the importer's
integrator. The state is symdyn's, x = [q ; dot(q) - inv(M) E1 u], so the inputs' rates
(a terrain input's u') are never needed and the outputs equal symdyn's state space.

Binary: binaries/linux64/<model>.so (darwin64, win64 on those hosts), compiled with
rustc --crate-type cdylib -C opt-level=2; no crate is downloaded. Without a rustc the
command fails with exit code 1.";

/// The exit codes, shown by `--help`.
const EXIT_CODES: &str = "\
Exit codes:
  0  success
  1  an error in an input (model, parameter, study or derive JSON file, output directory);
     the message starts with `error:` and names the file, line and column where there is one
  2  a usage error (unknown option, missing argument)
`symdyn diff` follows the `diff` tool instead: 0 equal, 1 different, 2 any error.

Input files must be regular files of at most 16 MiB, in UTF-8.";

#[derive(Parser)]
#[command(
    name = "symdyn",
    version,
    about = "Linearized multibody vibration models from energies",
    after_help = EXIT_CODES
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
    /// A MATLAB / GNU Octave script (`.m`).
    Matlab,
    /// A Python module (NumPy; python-control if installed).
    Python,
}

/// `derive --eigenvalues[=WHEN]`, as `--color[=WHEN]` of other tools: one option that
/// forces either way.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum EigenvaluesArg {
    /// Up to 400 states (always with `--sensitivities`).
    Auto,
    /// At any size.
    Always,
    /// Never (not with `--sensitivities`, which needs them).
    Never,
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
        #[command(flatten)]
        at: OperatingPoint,
        /// Also compute dλ/dp of every eigenvalue for every parameter, from the symbolic
        /// derivatives of the matrix entries (JSON key `sensitivities`; text and Markdown
        /// list per mode the parameters with the largest (p/|λ|)·dλ/dp).
        #[arg(long)]
        sensitivities: bool,
        /// The eigenvalues of A, and the modal table and stability verdict made from them.
        /// `auto`: up to 400 states (their cost grows with the cube of the states: 0.05 s
        /// at 400, 5 s at 2000), and above that a line (JSON: `"eigenvalues": null` and
        /// `eigenvalues_omitted`) says they are omitted and how to get them. `--eigenvalues`
        /// alone is `always`; `--eigenvalues=never` omits them at any size.
        #[arg(
            long,
            value_enum,
            value_name = "WHEN",
            default_value = "auto",
            num_args = 0..=1,
            require_equals = true,
            default_missing_value = "always"
        )]
        eigenvalues: EigenvaluesArg,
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
        #[command(flatten)]
        at: OperatingPoint,
    },
    /// Vibration analysis and report: stability, free and forced time responses, RMS/peak,
    /// frequency response, the study's claims (report.md, CSV, summary.json, figures).
    Analyze(symdyn::analysis::cli::AnalyzeArgs),
    /// Compare the derived equations of two models, or of a model file and the same file at
    /// a git revision: declarations, parameter values, matrix entries (old and new symbolic
    /// forms with values), and the modes matched by MAC.
    #[command(after_help = symdyn::diff::cli::DIFF_EXIT_CODES)]
    Diff(symdyn::diff::cli::DiffArgs),
    /// Adjust chosen parameters within bounds so that eigenvalue targets are met
    /// (Levenberg–Marquardt in log-parameters on the symbolic sensitivities); writes a
    /// parameter file that `derive`, `analyze` and `check` accept.
    Calibrate(symdyn::calibrate::cli::CalibrateArgs),
    /// Eigenvalue metrics, FRF peaks and (optionally) a study case's RMS and peaks over a
    /// grid or Monte Carlo sample of parameter values, on every core: DIR/sweep.csv (one
    /// row per sample) and DIR/figures/.
    Sweep(symdyn::sweep::cli::SweepArgs),
    /// Build an FMI 2.0 FMU (Model Exchange and Co-Simulation) of the model: the generated
    /// Rust compiled by the host's rustc ($RUSTC, else PATH) with an FMI C ABI, and a
    /// modelDescription.xml with every parameter tunable.
    #[command(after_help = FMU_HELP)]
    Fmu {
        model: PathBuf,
        /// Parameter values (TOML or JSON): the FMU's start values of the parameters.
        #[arg(long)]
        params: Option<PathBuf>,
        #[command(flatten)]
        at: OperatingPoint,
        /// The FMU to write (`NAME.fmu`).
        #[arg(long)]
        out: PathBuf,
    },
    /// Check a model: parse, validate and derive it; print warnings; print nothing else.
    Check {
        model: PathBuf,
        #[arg(long)]
        params: Option<PathBuf>,
    },
}

/// Loads a model through the one loading path and prints its warnings on stderr.
fn load(model: &Path, params: Option<&Path>) -> Result<Loaded, CliError> {
    let loaded = symdyn::load(model, params)?;
    for w in loaded.rendered_warnings() {
        eprintln!("{w}");
    }
    Ok(loaded)
}

/// Where `derive`, `emit` and `fmu` linearize the model.
#[derive(clap::Args)]
struct OperatingPoint {
    /// Coordinates held at the operating point: their rows and columns leave the
    /// equations (exact for the linearization), so generated code and FMUs have only the
    /// others; names in the model stay valid.
    #[arg(long, value_delimiter = ',', value_name = "COORD[,COORD…]")]
    freeze: Vec<String>,
    /// Linearize at the static equilibrium q* instead of q = 0: G(q*) = 0 with the inputs
    /// at zero, found by Newton's method from q = 0. `derive` reports q*; in `emit` and
    /// `fmu` q*_i is the default of the parameter `<coordinate>_eq`.
    #[arg(long)]
    equilibrium: bool,
}

impl OperatingPoint {
    /// `loaded` at this operating point: at equilibrium if asked, then frozen.
    fn apply(&self, loaded: Loaded) -> Result<Loaded, CliError> {
        Ok(at_equilibrium(loaded, self.equilibrium)?.frozen(&self.freeze)?)
    }
}

/// The model at its static equilibrium if `equilibrium` is set.
fn at_equilibrium(loaded: Loaded, equilibrium: bool) -> Result<Loaded, CliError> {
    Ok(if equilibrium {
        loaded.at_equilibrium()?
    } else {
        loaded
    })
}

fn run(cli: Cli) -> Result<ExitCode, CliError> {
    match cli.command {
        Command::Derive {
            model,
            format,
            params,
            at,
            sensitivities,
            eigenvalues,
        } => {
            if sensitivities && eigenvalues == EigenvaluesArg::Never {
                Cli::command()
                    .error(
                        clap::error::ErrorKind::ArgumentConflict,
                        "`--sensitivities` needs the eigenvalues: it cannot be used with `--eigenvalues=never`",
                    )
                    .exit();
            }
            let progress = symdyn::progress::Transient::new("derive: parse and derive", false);
            let loaded = at.apply(load(&model, params.as_deref())?)?;
            progress.stage("derive: numbers and output");
            let format = match format {
                FormatArg::Text => Format::Text,
                FormatArg::Latex => Format::Latex,
                FormatArg::Markdown => Format::Markdown,
                FormatArg::Json => Format::Json,
                FormatArg::Matlab => Format::Matlab,
                FormatArg::Python => Format::Python,
            };
            let eigenvalues = match eigenvalues {
                EigenvaluesArg::Auto => Eigenvalues::Auto,
                EigenvaluesArg::Always => Eigenvalues::Always,
                EigenvaluesArg::Never => Eigenvalues::Never,
            };
            let options = RenderOptions {
                sensitivities,
                eigenvalues,
            };
            let out = render_with(&loaded.derivation, &loaded.values, format, options)?;
            drop(progress);
            print!("{out}");
            Ok(ExitCode::SUCCESS)
        }
        Command::Emit {
            model,
            scalar,
            runtime,
            at,
        } => {
            let loaded = at.apply(load(&model, None)?)?;
            let runtime =
                syn::parse_str::<syn::Path>(&runtime).map_err(|source| CliError::Runtime {
                    path: runtime.clone(),
                    source,
                })?;
            let opts = model_dsl::emit::Options {
                scalar: scalar.into(),
                runtime: model_dsl::emit::Runtime::at(quote::ToTokens::to_token_stream(&runtime)),
                ..Default::default()
            };
            let tokens = model_dsl::emit::emit(&loaded.derivation, &opts)?;
            let file = syn::parse2::<syn::File>(tokens).map_err(CliError::EmittedCode)?;
            print!("{}", prettyplease::unparse(&file));
            Ok(ExitCode::SUCCESS)
        }
        Command::Analyze(args) => {
            symdyn::analysis::cli::run(&args)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Diff(args) => match symdyn::diff::cli::run(&args)? {
            symdyn::diff::cli::Outcome::Equal => Ok(ExitCode::SUCCESS),
            symdyn::diff::cli::Outcome::Differ => Ok(ExitCode::from(1)),
        },
        Command::Calibrate(args) => {
            symdyn::calibrate::cli::run(&args)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Sweep(args) => {
            symdyn::sweep::cli::run(&args)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Fmu {
            model,
            params,
            at,
            out,
        } => {
            let loaded = at.apply(load(&model, params.as_deref())?)?;
            let built = symdyn::fmu::build(&loaded, &out)?;
            eprintln!(
                "{}: FMI 2.0 Model Exchange and Co-Simulation, {}, GUID {}",
                out.display(),
                built.library,
                built.guid
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Check { model, params } => {
            let progress = symdyn::progress::Transient::new("check: parse and derive", false);
            let loaded = load(&model, params.as_deref())?;
            // The checks of the numeric matrices, on their nonzero entries (no dense n×n).
            progress.stage("check: the numeric matrices");
            loaded.derivation.check_numbers(&loaded.values)?;
            drop(progress);
            let m = &loaded.derivation.model;
            eprintln!(
                "{}: ok: model `{}`, {}, {}, {}; M is positive definite",
                model.display(),
                m.name,
                count(m.coords.len(), "coordinate"),
                count(m.inputs.len(), "input"),
                count(m.params.len(), "parameter")
            );
            if let Some(u) = &m.units {
                eprintln!("units: {} of {} terms checked", u.checked, u.total);
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            let mut msg = symdyn::error_chain(&e);
            // Every message starts with `error:`, whichever stage wrote it.
            if !msg.starts_with("error:") {
                msg.insert_str(0, "error: ");
            }
            eprint!("{msg}");
            if !msg.ends_with('\n') {
                eprintln!();
            }
            match e {
                CliError::Diff(_) => ExitCode::from(2),
                _ => ExitCode::FAILURE,
            }
        }
    }
}
