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
/// already contains is not repeated). This is how the CLI prints every error.
pub fn error_chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let s = c.to_string();
        if !text.contains(&s) {
            text.push_str(": ");
            text.push_str(&s);
        }
        cause = c.source();
    }
    text
}
