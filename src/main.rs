//! The `symdyn` command line: parses the arguments and dispatches to one module per
//! command ([`command`] for `derive`, `emit`, `check`, `fmu`; the library's `cli` modules
//! for `analyze`, `diff`, `calibrate`, `sweep`).

mod command;

/// mimalloc instead of glibc's malloc: the symbolic engine allocates a node per
/// expression, and glibc's malloc and free were a quarter of the instructions of
/// `symdyn check` (BENCHMARKS.md, "Instruction counts").
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

use command::derive::{DeriveOptions, EigenvaluesArg, FormatArg};
use command::emit::ScalarArg;
use command::error::CliError;
use command::help::{EXIT_CODES, FMU_HELP};
use command::loading::OperatingPoint;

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
    /// Build an FMI 2.0 or 3.0 FMU (Model Exchange and Co-Simulation) of the model: the
    /// generated Rust compiled by the host's rustc ($RUSTC, else PATH) with an FMI C ABI,
    /// and a modelDescription.xml with every parameter tunable.
    #[command(after_help = FMU_HELP)]
    Fmu {
        model: PathBuf,
        /// Parameter values (TOML or JSON): the FMU's start values of the parameters.
        #[arg(long)]
        params: Option<PathBuf>,
        #[command(flatten)]
        at: OperatingPoint,
        /// The FMU to write (`NAME.fmu`); replaced only if symdyn wrote it, never the
        /// model or the parameter file.
        #[arg(long)]
        out: PathBuf,
        /// Replace any regular file at --out (never an input or a symbolic link).
        #[arg(long)]
        force: bool,
        /// The FMI version: 2 (FMI 2.0) or 3 (FMI 3.0).
        #[arg(long, value_enum, default_value = "2")]
        fmi_version: symdyn::fmu::FmiVersion,
    },
    /// Check a model: parse, validate and derive it; print warnings; print nothing else.
    Check {
        model: PathBuf,
        #[arg(long)]
        params: Option<PathBuf>,
    },
}

/// Runs the command: one call per command.
fn run(cli: Cli) -> Result<ExitCode, CliError> {
    match cli.command {
        Command::Derive {
            model,
            format,
            params,
            at,
            sensitivities,
            eigenvalues,
        } => command::derive::run(DeriveOptions {
            model: &model,
            format,
            params: params.as_deref(),
            at: &at,
            sensitivities,
            eigenvalues,
        })?,
        Command::Emit {
            model,
            scalar,
            runtime,
            at,
        } => command::emit::run(&model, scalar, &runtime, &at)?,
        Command::Analyze(args) => symdyn::analysis::cli::run(&args)?,
        Command::Diff(args) => {
            return Ok(match symdyn::diff::cli::run(&args)? {
                symdyn::diff::cli::Outcome::Equal => ExitCode::SUCCESS,
                symdyn::diff::cli::Outcome::Differ => ExitCode::from(1),
            });
        }
        Command::Calibrate(args) => symdyn::calibrate::cli::run(&args)?,
        Command::Sweep(args) => symdyn::sweep::cli::run(&args)?,
        Command::Fmu {
            model,
            params,
            at,
            out,
            force,
            fmi_version,
        } => command::fmu::run(&model, params.as_deref(), &at, &out, force, fmi_version)?,
        Command::Check { model, params } => command::check::run(&model, params.as_deref())?,
    }
    Ok(ExitCode::SUCCESS)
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
            e.exit_code()
        }
    }
}
