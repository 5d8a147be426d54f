//! `symdyn fmu`: an FMI 2.0 or 3.0 FMU of the model (the library's `symdyn::fmu`).

use std::path::Path;

use super::error::CliError;
use super::loading::{OperatingPoint, load};
use symdyn::fmu::{FmiVersion, FmuError};
use symdyn::output_files;

/// Builds the FMU `out` and says what it holds on stderr.
pub fn run(
    model: &Path,
    params: Option<&Path>,
    at: &OperatingPoint,
    out: &Path,
    force: bool,
    version: FmiVersion,
) -> Result<(), CliError> {
    let opts = output_files::Options::new(force)
        .input("model", Some(model))
        .input("parameter file", params);
    output_files::check_file(out, output_files::FileKind::Fmu, &opts).map_err(FmuError::from)?;
    let loaded = at.apply(load(model, params)?)?;
    let built = symdyn::fmu::build(&loaded, out, &opts, version)?;
    eprintln!(
        "{}: FMI {} Model Exchange and Co-Simulation, {}, GUID {}",
        out.display(),
        version.number(),
        built.library,
        built.guid
    );
    Ok(())
}
