//! Loading a model for analysis: the state space, the coordinates, the mass matrix (for
//! modal energy shares) and the kind of each input.
//!
//! Sources:
//! - a `.json` file as written by `symdyn derive --format json`, read through its schema
//!   type [`DeriveJson`] (the numeric matrices, and the declarations: units, input kinds);
//!   the state space is recomputed from the matrices so that it is consistent with them;
//! - a [`LinearSystem`] built in code with its [`ModelDeclarations`]
//!   ([`Model::from_linear_system`]).
//!
//! Input kinds (a displacement input enters V and D; a force input enters through virtual
//! work) and units are always stated by the source, never guessed.

use std::path::Path;

use model_dsl::matrices::MATRICES;
use model_dsl::output::{DeriveJson, ModelDeclarations};
use model_dsl::{LinearSystem, StateSpace};
use nalgebra::DMatrix;

pub use model_dsl::model::InputKind;

#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub coordinates: Vec<String>,
    /// Unit of each coordinate (empty when unknown).
    pub coordinate_units: Vec<String>,
    pub system: Option<LinearSystem>,
    pub ss: StateSpace,
    pub input_kinds: Vec<InputKind>,
    /// Parameter values used, if known.
    pub parameters: Vec<(String, f64)>,
    pub notes: Vec<String>,
}

fn numeric_error(sys: &LinearSystem, e: model_dsl::NumericError) -> String {
    match e {
        model_dsl::NumericError::MassNotPositiveDefinite { coordinate } => format!(
            "the mass matrix is not positive definite (row of `{}`)",
            sys.coordinates
                .get(coordinate)
                .map(String::as_str)
                .unwrap_or("?")
        ),
        model_dsl::NumericError::MassNotSymmetric { row, col } => format!(
            "the mass matrix is not symmetric at ({}, {})",
            sys.coordinates.get(row).map(String::as_str).unwrap_or("?"),
            sys.coordinates.get(col).map(String::as_str).unwrap_or("?")
        ),
        other => other.to_string(),
    }
}

impl Model {
    /// A model of a numeric system and what its model declares (names' units, input
    /// kinds); `declarations.name` names it.
    pub fn from_linear_system(
        sys: LinearSystem,
        declarations: &ModelDeclarations,
    ) -> Result<Model, String> {
        check_system(&sys)?;
        let ss = sys.state_space().map_err(|e| numeric_error(&sys, e))?;
        let declared_inputs: Vec<&str> = declarations
            .inputs
            .iter()
            .map(|u| u.name.as_str())
            .collect();
        let declared_coords: Vec<&str> = declarations
            .coordinates
            .iter()
            .map(|c| c.name.as_str())
            .collect();
        if declared_inputs != sys.inputs || declared_coords != sys.coordinates {
            return Err(format!(
                "the declarations name coordinates {declared_coords:?} and inputs {declared_inputs:?}, \
                 the system {:?} and {:?}",
                sys.coordinates, sys.inputs
            ));
        }
        Ok(Model {
            name: declarations.name.clone(),
            coordinates: sys.coordinates.clone(),
            coordinate_units: declarations
                .coordinates
                .iter()
                .map(|c| c.unit.clone())
                .collect(),
            system: Some(sys),
            ss,
            input_kinds: declarations.inputs.iter().map(|u| u.kind).collect(),
            parameters: Vec::new(),
            notes: Vec::new(),
        })
    }

    /// Unit of coordinate `i` as the model declares it (empty when it declares none).
    pub fn unit(&self, i: usize) -> String {
        self.coordinate_units.get(i).cloned().unwrap_or_default()
    }

    pub fn mass(&self) -> Option<&DMatrix<f64>> {
        self.system.as_ref().map(|s| &s.m)
    }

    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.ss.inputs.iter().position(|n| n == name)
    }

    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.ss.states.iter().position(|n| n == name)
    }

    /// Loads the JSON written by `symdyn derive --format json`; the file's stem (without
    /// `.derive`) names the model.
    pub fn from_json_file(path: &Path) -> Result<Model, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read model {}: {e}", path.display()))?;
        let json: DeriveJson = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not a derive JSON file: {e}", path.display()))?;
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("model")
            .trim_end_matches(".derive");
        Model::from_derive_json(&json, name).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// A model of a derive JSON document, named `name`.
    pub fn from_derive_json(json: &DeriveJson, name: &str) -> Result<Model, String> {
        let sys = json.linear_system().map_err(|e| e.to_string())?;
        let mut model = Model::from_linear_system(sys, &json.model)?;
        model.name = name.to_string();
        model.parameters = json
            .parameters
            .iter()
            .map(|(k, x)| (k.clone(), *x))
            .collect();
        Ok(model)
    }
}

/// Shapes and finiteness of the matrices.
pub fn check_system(sys: &LinearSystem) -> Result<(), String> {
    let (n, m) = (sys.n_coordinates(), sys.n_inputs());
    if n == 0 {
        return Err("the model has no coordinates".into());
    }
    for spec in &MATRICES {
        let (name, mat) = (spec.symbol, sys.matrix(spec.kind));
        let (r, c) = (spec.rows.size(n, m), spec.cols.size(n, m));
        if mat.nrows() != r || mat.ncols() != c {
            return Err(format!(
                "matrix {name} is {}×{}, expected {r}×{c}",
                mat.nrows(),
                mat.ncols()
            ));
        }
        if mat.iter().any(|x| !x.is_finite()) {
            return Err(format!("matrix {name} has a non-finite entry"));
        }
    }
    Ok(())
}

/// Loads and derives a `.sdm` model with `model-dsl`, at its default parameter values or
/// with `--params FILE` applied. Input kinds and coordinate units come from the model.
pub fn from_sdm(path: &Path, params: Option<&Path>) -> Result<Model, String> {
    let der = model_dsl::derive_file(path).map_err(|e| e.to_string())?;
    let values = match params {
        Some(p) => model_dsl::read_param_file(p).map_err(|e| e.to_string())?,
        None => model_dsl::ParamValues::new(),
    };
    let sys = der.linear_system(&values).map_err(|e| e.to_string())?;
    check_system(&sys)?;
    let ss = sys.state_space().map_err(|e| numeric_error(&sys, e))?;
    let input_kinds = der
        .model
        .inputs
        .iter()
        .map(|i| match i.kind {
            model_dsl::model::InputKind::Displacement => InputKind::Displacement,
            model_dsl::model::InputKind::Force => InputKind::Force,
        })
        .collect();
    let all = der.param_values(&values).map_err(|e| e.to_string())?;
    let mut notes = Vec::new();
    if let Some(p) = params {
        notes.push(format!(
            "parameter values from `{}` override the model's defaults: {}",
            p.display(),
            values
                .iter()
                .map(|(k, v)| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(Model {
        name: der.model.name.clone(),
        coordinates: sys.coordinates.clone(),
        coordinate_units: der.model.coords.iter().map(|c| c.unit.clone()).collect(),
        system: Some(sys),
        ss,
        input_kinds,
        parameters: all.into_iter().collect(),
        notes,
    })
}
