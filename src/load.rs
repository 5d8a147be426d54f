//! The one way a model is loaded: read and derive the `.sdm` file, read the parameter
//! file, and keep the model's warnings for the caller to print. The CLI's `derive`,
//! `check`, `emit` and `analyze` all go through [`load`].

use std::path::Path;

use model_dsl::{Derivation, Diagnostic, ParamValues};

/// A derived model, the parameter values overriding its defaults, and its warnings.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The model and its symbolic linearization.
    pub derivation: Derivation,
    /// Values from the parameter file (empty without one); they override the defaults.
    pub values: ParamValues,
    /// The model's warnings (e.g. a parameter that is never used).
    pub warnings: Vec<Diagnostic>,
}

impl Loaded {
    /// The same model linearized at its static equilibrium q* at these parameter values
    /// ([`model_dsl::numeric::equilibrium`]).
    pub fn at_equilibrium(
        mut self,
    ) -> Result<Loaded, model_dsl::numeric::equilibrium::EquilibriumError> {
        self.derivation = self.derivation.at_equilibrium(&self.values)?.0;
        Ok(self)
    }

    /// The same model with the coordinates `names` frozen at the operating point
    /// ([`model_dsl::reduce`]); the parameter values and warnings stay.
    pub fn frozen(mut self, names: &[String]) -> Result<Loaded, model_dsl::reduce::FreezeError> {
        self.derivation = self.derivation.frozen(names)?;
        Ok(self)
    }

    /// The warnings rendered rustc-style against the source the derivation kept.
    pub fn rendered_warnings(&self) -> Vec<String> {
        let file = self.derivation.file.as_deref();
        self.warnings.iter().map(|w| w.render(file)).collect()
    }
}

/// Reads and derives the model file `model`, and the parameter file `params` if given.
/// Errors are `model-dsl`'s diagnostics (rendered with file:line:col).
pub fn load(model: &Path, params: Option<&Path>) -> Result<Loaded, model_dsl::Error> {
    with_params(model_dsl::derive_file(model)?, params)
}

/// [`load`] for a model's text that is not a file of its own (e.g. `git show REV:path`);
/// `name` is what error messages call it.
pub fn load_source(
    name: &str,
    text: &str,
    params: Option<&Path>,
) -> Result<Loaded, model_dsl::Error> {
    with_params(model_dsl::derive_source(name, text)?, params)
}

fn with_params(derivation: Derivation, params: Option<&Path>) -> Result<Loaded, model_dsl::Error> {
    let values = match params {
        Some(p) => {
            let file = model_dsl::ParamFile::read(p)?;
            file.check_names(&derivation.model)?;
            file.values
        }
        None => ParamValues::new(),
    };
    let warnings = derivation.model.warnings.clone();
    Ok(Loaded {
        derivation,
        values,
        warnings,
    })
}
