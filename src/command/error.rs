//! The binary's error type: why a command failed, and its exit code.

use symdyn::analysis::error::AnalysisError;

/// Why a command failed; printed with its causes by [`symdyn::error_chain`].
#[derive(Debug, thiserror::Error)]
pub enum CliError {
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
    Equilibrium(#[from] model_dsl::numeric::EquilibriumError),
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

impl CliError {
    /// The process's exit code for this error: 2 for `symdyn diff` (as the `diff` tool's),
    /// 1 otherwise.
    pub fn exit_code(&self) -> std::process::ExitCode {
        match self {
            CliError::Diff(_) => std::process::ExitCode::from(2),
            _ => std::process::ExitCode::FAILURE,
        }
    }
}
