//! The analysis's errors: one enum per stage (loading, study, numerics, output), joined in
//! [`AnalysisError`] (the numeric one, which the stages below the report return, in
//! `numeric_error.rs`). Each keeps its cause as `source()`; [`crate::error_chain`] renders an
//! error with its causes (`outer: cause: root cause`), which is what the CLI prints.

use std::error::Error as StdError;
use std::path::PathBuf;

use thiserror::Error;

use super::compute::numeric_error::NumericError;
use super::compute::reduced::ReductionError;
use super::study::StudyError;
use super::study::cost::TooLarge;
use super::study::system::SystemError;

/// Any failure of `symdyn analyze`.
#[derive(Debug, Error)]
pub enum AnalysisError {
    /// Loading or checking the model.
    #[error(transparent)]
    System(#[from] SystemError),
    /// The model is too large for the analysis (its estimate is over a limit).
    #[error("{}", path.display())]
    ModelTooLarge {
        /// The model file.
        path: PathBuf,
        /// The estimate and the limit.
        #[source]
        source: Box<TooLarge>,
    },
    /// Reading or resolving the study file.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// A numeric stage failed.
    #[error(transparent)]
    Numeric(#[from] NumericError),
    /// Writing the report.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Comparing the reduced model (`--freeze`).
    #[error(transparent)]
    Reduction(#[from] ReductionError),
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
    OutDir(#[from] crate::output_files::OutputError),
}
