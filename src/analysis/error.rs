//! The analysis's errors: one enum per stage (loading, study, numerics, output), joined in
//! [`AnalysisError`]. Each keeps its cause as `source()`; [`crate::error_chain`] renders an
//! error with its causes (`outer: cause: root cause`), which is what the CLI prints.

use std::error::Error as StdError;
use std::path::PathBuf;

use thiserror::Error;

pub use super::model::SystemError;
pub use super::study::StudyError;

/// Any failure of `symdyn analyze`.
#[derive(Debug, Error)]
pub enum AnalysisError {
    /// Loading or checking the model.
    #[error(transparent)]
    System(#[from] SystemError),
    /// Reading or resolving the study file.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// A numeric stage failed.
    #[error(transparent)]
    Numeric(#[from] NumericError),
    /// Writing the report.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// A numeric failure, of the state-space form or of a stage of the analysis. Every
/// numeric message of the analysis is written here, in this enum's `Display`.
#[derive(Debug, Error)]
pub enum NumericError {
    /// The linear system has no state-space form (from `model-dsl`); the coordinates name
    /// the rows the error refers to.
    #[error("{}", describe_state_space(.error, .coordinates))]
    StateSpace {
        /// The failure as `model-dsl` reports it (by index).
        error: model_dsl::NumericError,
        /// The coordinate names, to name the rows.
        coordinates: Vec<String>,
    },
    /// The eigenvalues of A cannot be computed (the iteration failed).
    #[error("the eigenvalues of A cannot be computed: check the model's parameters")]
    Eigenvalues(#[source] model_dsl::NumericError),
    /// exp(A·h) overflowed.
    #[error("the matrix exponential of A·h is not finite")]
    ExponentialNotFinite,
    /// The free response from one coordinate overflowed.
    #[error("the free response from {coordinate} is not finite (strongly unstable model?)")]
    FreeResponseNotFinite {
        /// The perturbed coordinate.
        coordinate: String,
    },
    /// The response to an excitation case overflowed.
    #[error("the {case} response is not finite (unstable model?)")]
    CaseNotFinite {
        /// The case's name.
        case: &'static str,
    },
    /// jωI − A is singular at a grid frequency.
    #[error("jωI − A is singular on the frequency grid (an undamped mode on the grid?)")]
    FrfSingular,
}

/// `model-dsl`'s numeric error with the coordinates named instead of numbered.
fn describe_state_space(e: &model_dsl::NumericError, coordinates: &[String]) -> String {
    let name = |i: &usize| coordinates.get(*i).map(String::as_str).unwrap_or("?");
    match e {
        model_dsl::NumericError::MassNotPositiveDefinite { coordinate } => format!(
            "the mass matrix is not positive definite (row of `{}`)",
            name(coordinate)
        ),
        model_dsl::NumericError::MassNotSymmetric { row, col } => format!(
            "the mass matrix is not symmetric at ({}, {})",
            name(row),
            name(col)
        ),
        other => other.to_string(),
    }
}

/// Writing the report's files.
#[derive(Debug, Error)]
pub enum OutputError {
    /// A file could not be written.
    #[error("cannot write {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// summary.json could not be serialized.
    #[error("cannot serialize summary.json")]
    Json(#[from] serde_json::Error),
    /// A figure could not be drawn.
    #[error("figure {stem}")]
    Figure {
        /// The figure's file stem.
        stem: &'static str,
        /// The drawing backend's error.
        #[source]
        source: Box<dyn StdError + Send + Sync>,
    },
    /// The thread drawing the figures panicked.
    #[error("the figure thread panicked")]
    FigureThreadPanicked,
    /// Preparing or replacing the output directory failed.
    #[error(transparent)]
    OutDir(#[from] super::outdir::OutDirError),
}
