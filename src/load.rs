//! The one way a model is loaded: read and derive the `.sdm` file, read the parameter
//! file, and keep the model's warnings for the caller to print. The CLI's `derive`,
//! `check`, `emit` and `analyze` all go through [`load`].
//!
//! A [`Loaded`] model is also where it is linearized, once for every command: q = 0 or
//! the static equilibrium q* ([`Loaded::at_equilibrium`]), and the coordinates frozen
//! there ([`Loaded::frozen`]). [`Loaded::at`] says what was asked; the derivation's
//! `operating_point` holds q* and the whole model's symbolic G and K there, so that
//! a command evaluating the model at other parameter values gets q* re-solved for them
//! ([`Loaded::operating_values`]) instead of rebuilding the operating point.

use std::path::Path;

use model_dsl::numeric::NewtonError;
use model_dsl::numeric::ParametricSystem;
use model_dsl::{Derivation, Diagnostic, ParamValues};

/// A derived model, the parameter values overriding its defaults, its warnings, and where
/// it is linearized.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The model and its symbolic linearization (at [`at`](Self::at)).
    pub derivation: Derivation,
    /// Values from the parameter file (empty without one); they override the defaults.
    pub values: ParamValues,
    /// The model's warnings (e.g. a parameter that is never used).
    pub warnings: Vec<Diagnostic>,
    /// Where [`derivation`](Self::derivation) is linearized, as asked.
    pub at: At,
}

/// Where a model is linearized, as a command asked: at q = 0 or at its static
/// equilibrium, and the coordinates held there.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct At {
    /// At the static equilibrium q* (`--equilibrium`).
    pub equilibrium: bool,
    /// The coordinates frozen at the operating point (`--freeze`), in the order given.
    pub frozen: Vec<String>,
}

impl Loaded {
    /// The same model linearized at its static equilibrium q* at these parameter values
    /// ([`model_dsl::numeric`]).
    pub fn at_equilibrium(mut self) -> Result<Loaded, model_dsl::numeric::EquilibriumError> {
        self.derivation = self.derivation.at_equilibrium(&self.values)?.0;
        self.at.equilibrium = true;
        Ok(self)
    }

    /// The same model with the coordinates `names` frozen at the operating point
    /// ([`model_dsl::reduce`]); the parameter values and warnings stay.
    pub fn frozen(mut self, names: &[String]) -> Result<Loaded, model_dsl::reduce::FreezeError> {
        self.derivation = self.derivation.frozen(names)?;
        self.at.frozen.extend(names.iter().cloned());
        Ok(self)
    }

    /// The operating point, when linearized at q* (`--equilibrium`).
    pub fn operating_point(&self) -> Option<&model_dsl::OperatingPoint> {
        self.derivation.operating_point.as_ref()
    }

    /// The `Send + Sync` symbolic form, with the operating point.
    pub fn parametric(&self) -> ParametricSystem {
        self.derivation.parametric()
    }

    /// The values to evaluate the model at for the user's `overrides` (of every
    /// parameter but q*): at an operating point with q* re-solved for them
    /// ([`ParametricSystem::operating_values`]), else `overrides` unchanged.
    pub fn operating_values(&self, overrides: &ParamValues) -> Result<ParamValues, NewtonError> {
        self.derivation.operating_values(overrides)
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
            let file = model_dsl::numeric::ParamFile::read(p)?;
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
        at: At::default(),
    })
}
