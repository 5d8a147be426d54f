//! How a command gets its model: the one loading path, warnings printed, and the
//! operating point of `derive`, `emit` and `fmu`.

use std::path::Path;

use symdyn::Loaded;

use super::error::CliError;

/// Loads a model through the one loading path and prints its warnings on stderr.
pub fn load(model: &Path, params: Option<&Path>) -> Result<Loaded, CliError> {
    let loaded = symdyn::load(model, params)?;
    for w in loaded.rendered_warnings() {
        eprintln!("{w}");
    }
    Ok(loaded)
}

/// Where `derive`, `emit` and `fmu` linearize the model.
#[derive(clap::Args)]
pub struct OperatingPoint {
    /// Coordinates held at the operating point: their rows and columns leave the
    /// equations (exact for the linearization), so generated code and FMUs have only the
    /// others; names in the model stay valid.
    #[arg(long, value_delimiter = ',', value_name = "COORD[,COORD…]")]
    pub freeze: Vec<String>,
    /// Linearize at the static equilibrium q* instead of q = 0: G(q*) = 0 with the inputs
    /// at zero, found by Newton's method from q = 0. `derive` reports q*; in `emit` and
    /// `fmu` q*_i is the default of the parameter `<coordinate>_eq`.
    #[arg(long)]
    pub equilibrium: bool,
}

impl OperatingPoint {
    /// `loaded` at this operating point: at equilibrium if asked, then frozen.
    /// Warns when that point is q = 0 and not a static equilibrium ([`warn_unbalanced`]).
    pub fn apply(&self, loaded: Loaded) -> Result<Loaded, CliError> {
        let loaded = at_equilibrium(loaded, self.equilibrium)?.frozen(&self.freeze)?;
        warn_unbalanced(&loaded);
        Ok(loaded)
    }
}

/// Prints on stderr the warning that the model is linearized at q = 0, which is not a
/// static equilibrium, when its matrices depend on q
/// ([`model_dsl::numeric`]).
pub fn warn_unbalanced(loaded: &Loaded) {
    if let Some(w) = loaded.derivation.unbalanced_warning(&loaded.values) {
        eprintln!("{}", w.render(loaded.derivation.file.as_deref()));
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
