//! `symdyn check`: parse, validate and derive a model, check its numbers; print only
//! warnings and a one-line summary on stderr.

use model_dsl::output::count;
use std::path::Path;

use super::error::CliError;
use super::loading::{load, warn_unbalanced};

/// Checks `model` at the values of `params`.
pub fn run(model: &Path, params: Option<&Path>) -> Result<(), CliError> {
    let progress = symdyn::progress::Transient::new("check: parse and derive", false);
    let loaded = load(model, params)?;
    // The checks of the numeric matrices, on their nonzero entries (no dense n×n).
    progress.stage("check: the numeric matrices");
    loaded.derivation.check_numbers(&loaded.values)?;
    drop(progress);
    warn_unbalanced(&loaded);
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
    Ok(())
}
