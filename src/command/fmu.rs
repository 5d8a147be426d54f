//! `symdyn fmu`: an FMI 2.0 FMU of the model (the library's `symdyn::fmu`).

use std::path::Path;

use super::error::CliError;
use super::loading::{OperatingPoint, load};

/// Builds the FMU `out` and says what it holds on stderr.
pub fn run(
    model: &Path,
    params: Option<&Path>,
    at: &OperatingPoint,
    out: &Path,
) -> Result<(), CliError> {
    let loaded = at.apply(load(model, params)?)?;
    let built = symdyn::fmu::build(&loaded, out)?;
    eprintln!(
        "{}: FMI 2.0 Model Exchange and Co-Simulation, {}, GUID {}",
        out.display(),
        built.library,
        built.guid
    );
    Ok(())
}
