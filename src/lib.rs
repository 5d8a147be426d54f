//! symdyn: the CLI's library — model loading, the analysis of linearized models, and the
//! comparison of two models (`symdyn diff`).

#![warn(missing_docs)]

pub mod analysis;
pub mod calibrate;
pub mod calibration_note;
pub mod diff;
pub mod fmu;
pub mod limits;
pub mod load;
pub mod output_files;
pub mod progress;
pub mod sweep;

pub use load::{Loaded, load};

/// An error and its causes, outermost first, joined by `: ` (a cause whose text the message
/// already contains is not repeated; a cause rendered as a diagnostic loses its leading
/// `error: `, which the CLI prints once, before the whole chain). This is how the CLI prints
/// every error.
pub fn error_chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let rendered = c.to_string();
        let s = rendered.strip_prefix("error: ").unwrap_or(&rendered);
        if !text.contains(s) {
            text.push_str(": ");
            text.push_str(s);
        }
        cause = c.source();
    }
    text
}

#[cfg(test)]
mod tests {
    use super::error_chain;

    /// A cause rendered as a diagnostic (`error: …`) is joined without its `error: `.
    #[test]
    fn a_diagnostic_cause_is_joined_without_its_error_prefix() {
        let cause = model_dsl::Error::message("`m` has base motion");
        let e = crate::fmu::FmuError::Emit(cause);
        assert_eq!(error_chain(&e), "the code emitter: `m` has base motion\n");
    }
}
