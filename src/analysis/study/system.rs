//! Loading a model for analysis: the state space, the coordinates, the mass matrix (for
//! modal energy shares) and the kind of each input.
//!
//! Sources:
//! - a `.json` file as written by `symdyn derive --format json`, read through its schema
//!   type [`DeriveJson`] (the numeric matrices, and the declarations: units, input kinds);
//!   the state space is recomputed from the matrices so that it is consistent with them;
//! - a [`LinearSystem`] built in code with its [`ModelDeclarations`]
//!   ([`System::from_linear_system`]).
//!
//! Input kinds (a displacement input enters V and D; a force input enters through virtual
//! work) and units are always stated by the source, never guessed.

use std::path::{Path, PathBuf};

use model_dsl::matrices::{MATRICES, Space};
use model_dsl::number_style::Style;
use model_dsl::numeric::{LinearSystem, StateSpace};
use model_dsl::output::{DeriveJson, DeriveJsonError, ModelDeclarations};
use nalgebra::DMatrix;
use thiserror::Error;

use crate::Loaded;

use model_dsl::InputKind;

/// What the analysis works on: a numeric linear model in state-space form, with the
/// names and units of its coordinates and inputs, each input's kind, and (when known) the
/// second-order matrices and the parameter values it was evaluated at. (Not the
/// symbolic `model_dsl::Model`, nor the generated code's `Model`.)
#[derive(Clone, Debug)]
pub struct System {
    /// The model's name.
    pub name: String,
    /// Coordinate names, in order (the first states).
    pub coordinates: Vec<String>,
    /// Unit of each coordinate (empty when unknown).
    pub coordinate_units: Vec<String>,
    /// Unit of each input (empty when unknown).
    pub input_units: Vec<String>,
    /// The second-order matrices M, C, K, E0, E1, G, when known.
    pub system: Option<LinearSystem>,
    /// The state-space form.
    pub ss: StateSpace,
    /// The kind of each input.
    pub input_kinds: Vec<InputKind>,
    /// Parameter values used, if known.
    pub parameters: Vec<(String, f64)>,
    /// Notes for the report on how the system was obtained (assumptions, overrides).
    pub notes: Vec<String>,
    /// The static equilibrium it is linearized at (`--equilibrium`); `None` at q = 0.
    pub operating_point: Option<model_dsl::OperatingPoint>,
    /// The symbolic form it was evaluated from (a `.sdm` model), at the same operating
    /// point: what the sensitivities differentiate.
    pub symbolic: Option<std::sync::Arc<Symbolic>>,
    /// Linearized at q = 0, which is not a static equilibrium, with matrices that depend
    /// on q (`.sdm` models only; the report's header says so).
    pub unbalanced: Option<model_dsl::numeric::Unbalanced>,
}

/// A [`System`]'s symbolic form: the parametric system (with its operating point) and
/// the parameter values overriding its defaults.
#[derive(Clone, Debug)]
pub struct Symbolic {
    /// The symbolic matrices and the operating point.
    pub system: model_dsl::numeric::ParametricSystem,
    /// The values from the parameter file (without q*).
    pub values: model_dsl::ParamValues,
}

/// Why a model could not be loaded for analysis.
#[derive(Debug, Error)]
pub enum SystemError {
    /// The `.sdm` model or its parameter file has an error (rendered with file:line:col).
    #[error(transparent)]
    Dsl(#[from] model_dsl::Error),
    /// The model file is not there.
    #[error("model file {} does not exist", .0.display())]
    Missing(PathBuf),
    /// `--params` with a derived JSON file.
    #[error("--params needs a `.sdm` model: a derived JSON file has numeric matrices only")]
    ParamsNeedSdm,
    /// `--sensitivities` with a derived JSON file.
    #[error("--sensitivities needs a `.sdm` model: a derived JSON file has numeric matrices only")]
    SensitivitiesNeedSdm,
    /// The model file could not be read.
    #[error("cannot read model {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a derive JSON document (not JSON, or a key missing or malformed).
    #[error("{}: not a derive JSON file", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's error (it names the key and the line).
        #[source]
        source: serde_json::Error,
    },
    /// An error in a derived JSON file.
    #[error("{}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        #[source]
        source: Box<SystemError>,
    },
    /// The derive JSON's matrices or names are inconsistent.
    #[error(transparent)]
    Schema(#[from] DeriveJsonError),
    /// The declarations name other coordinates or inputs than the system.
    #[error(
        "the declarations name coordinates {declared_coordinates:?} and inputs \
         {declared_inputs:?}, the system {coordinates:?} and {inputs:?}"
    )]
    Declarations {
        /// Coordinates declared.
        declared_coordinates: Vec<String>,
        /// Inputs declared.
        declared_inputs: Vec<String>,
        /// The system's coordinates.
        coordinates: Vec<String>,
        /// The system's inputs.
        inputs: Vec<String>,
    },
    /// The model has no coordinates.
    #[error("the model has no coordinates")]
    NoCoordinates,
    /// A matrix has the wrong shape.
    #[error("matrix {matrix} is {rows}×{cols}, expected {expected_rows}×{expected_cols}")]
    Shape {
        /// The matrix (a symbol of the matrix table).
        matrix: &'static str,
        /// Its rows.
        rows: usize,
        /// Its columns.
        cols: usize,
        /// The rows it should have.
        expected_rows: usize,
        /// The columns it should have.
        expected_cols: usize,
    },
    /// A matrix has a NaN or infinite entry, named by its coordinates and inputs
    /// (`K[z1, phi1]`).
    #[error("{0} is not a finite number")]
    NonFinite(String),
    /// The linear system has no state-space form (from `model-dsl`, which names the
    /// coordinates and states the error refers to).
    #[error("{0}")]
    StateSpace(model_dsl::numeric::NumericError),
    /// `--freeze` names something that cannot be frozen.
    #[error(transparent)]
    Freeze(#[from] model_dsl::reduce::FreezeError),
    /// `--equilibrium` found no rest position.
    #[error(transparent)]
    Equilibrium(#[from] model_dsl::numeric::EquilibriumError),
    /// `--equilibrium` with a derived JSON file.
    #[error("--equilibrium needs a `.sdm` model: a derived JSON file has numeric matrices only")]
    EquilibriumNeedsSdm,
    /// Freezing needs the second-order matrices, which this system lacks.
    #[error("coordinates can be frozen only in a system whose M, C, K, E0, E1 and G are known")]
    FreezeNeedsMatrices,
}

fn state_space(sys: &LinearSystem) -> Result<StateSpace, SystemError> {
    sys.state_space().map_err(SystemError::StateSpace)
}

impl System {
    /// The system of linear matrices built in code, with what its model declares (the
    /// units of its coordinates and inputs, each input's kind); `declarations.name`
    /// names it.
    pub fn from_linear_system(
        sys: LinearSystem,
        declarations: &ModelDeclarations,
    ) -> Result<System, SystemError> {
        check_system(&sys)?;
        let ss = state_space(&sys)?;
        let declared_coordinates: Vec<String> = declarations
            .coordinates
            .iter()
            .map(|c| c.name.clone())
            .collect();
        let declared_inputs: Vec<String> =
            declarations.inputs.iter().map(|u| u.name.clone()).collect();
        if declared_coordinates != sys.coordinates || declared_inputs != sys.inputs {
            return Err(SystemError::Declarations {
                declared_coordinates,
                declared_inputs,
                coordinates: sys.coordinates.clone(),
                inputs: sys.inputs.clone(),
            });
        }
        Ok(System {
            name: declarations.name.clone(),
            coordinates: sys.coordinates.clone(),
            coordinate_units: declarations
                .coordinates
                .iter()
                .map(|c| c.unit.clone())
                .collect(),
            input_units: declarations.inputs.iter().map(|u| u.unit.clone()).collect(),
            system: Some(sys),
            ss,
            input_kinds: declarations.inputs.iter().map(|u| u.kind).collect(),
            parameters: Vec::new(),
            notes: Vec::new(),
            operating_point: None,
            symbolic: None,
            unbalanced: None,
        })
    }

    /// Unit of coordinate `i` as the model declares it (empty when it declares none).
    pub fn unit(&self, i: usize) -> String {
        self.coordinate_units.get(i).cloned().unwrap_or_default()
    }

    /// Unit of input `i` (empty when unknown).
    pub fn input_unit(&self, i: usize) -> String {
        self.input_units.get(i).cloned().unwrap_or_default()
    }

    /// The mass matrix, when known.
    pub fn mass(&self) -> Option<&DMatrix<f64>> {
        self.system.as_ref().map(|s| &s.m)
    }

    /// The index of the input `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.ss.inputs.iter().position(|n| n == name)
    }

    /// The index of the output (state) `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.ss.states.iter().position(|n| n == name)
    }

    /// Loads the JSON written by `symdyn derive --format json`; the file's stem (without
    /// `.derive`) names the model.
    pub fn from_json_file(path: &Path) -> Result<System, SystemError> {
        System::from_json_document(path, &System::read_derive_json(path)?)
    }

    /// The document of a derive JSON file, not yet checked.
    pub fn read_derive_json(path: &Path) -> Result<DeriveJson, SystemError> {
        let text = model_dsl::input::read_text(path, "derive JSON file")
            .map_err(|e| SystemError::Dsl(e.into()))?;
        serde_json::from_str(&text).map_err(|source| SystemError::Json {
            path: path.to_path_buf(),
            source,
        })
    }

    /// The system of the derive JSON document `json` read from `path` (which names it).
    pub fn from_json_document(path: &Path, json: &DeriveJson) -> Result<System, SystemError> {
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("model")
            .trim_end_matches(".derive");
        System::from_derive_json(json, name).map_err(|e| SystemError::InFile {
            path: path.to_path_buf(),
            source: Box::new(e),
        })
    }

    /// The system of a derive JSON document, named `name`.
    pub fn from_derive_json(json: &DeriveJson, name: &str) -> Result<System, SystemError> {
        let sys = json.linear_system()?;
        let mut system = System::from_linear_system(sys, &json.model)?;
        system.name = name.to_string();
        system.parameters = json
            .parameters
            .iter()
            .map(|(k, x)| (k.clone(), *x))
            .collect();
        Ok(system)
    }
}

/// Shapes and finiteness of the matrices.
pub(crate) fn check_system(sys: &LinearSystem) -> Result<(), SystemError> {
    let (n, m) = (sys.n_coordinates(), sys.n_inputs());
    if n == 0 {
        return Err(SystemError::NoCoordinates);
    }
    for spec in &MATRICES {
        let (name, mat) = (spec.symbol, sys.matrix(spec.kind));
        let (r, c) = (spec.rows.size(n, m), spec.cols.size(n, m));
        if mat.nrows() != r || mat.ncols() != c {
            return Err(SystemError::Shape {
                matrix: name,
                rows: mat.nrows(),
                cols: mat.ncols(),
                expected_rows: r,
                expected_cols: c,
            });
        }
        if let Some(k) = mat.iter().position(|x| !x.is_finite()) {
            // Column-major, as nalgebra stores it.
            let (i, j) = (k % r, k / r);
            let name = |space: Space, at: usize| match space {
                Space::Coordinates => sys.coordinates.get(at).map_or("?", String::as_str),
                Space::Inputs => sys.inputs.get(at).map_or("?", String::as_str),
                Space::One => "",
            };
            let label = spec.entry_label(name(spec.rows, i), name(spec.cols, j));
            return Err(SystemError::NonFinite(label));
        }
    }
    Ok(())
}

/// The model of a loaded `.sdm` file at its parameter values (the defaults, overridden by
/// those read from `params`, the file named in the notes). Input kinds and coordinate
/// units come from the model.
pub fn from_loaded(loaded: &Loaded, params: Option<&Path>) -> Result<System, SystemError> {
    let (der, values) = (&loaded.derivation, &loaded.values);
    let sys = der.linear_system(values)?;
    check_system(&sys)?;
    let ss = state_space(&sys)?;
    let input_kinds = der
        .model
        .inputs
        .iter()
        .map(|i| match i.kind {
            model_dsl::InputKind::Displacement => InputKind::Displacement,
            model_dsl::InputKind::Force => InputKind::Force,
        })
        .collect();
    let all = der.param_values(values)?;
    let mut notes = Vec::new();
    if let Some(note) = params.and_then(|p| Some((p, crate::calibration_note::read(p)?))) {
        notes.push(crate::calibration_note::describe(note.0, &note.1));
    }
    if let Some(p) = params {
        notes.push(format!(
            "parameter values from `{}` override the model's defaults: {}",
            p.display(),
            values
                .iter()
                .map(|(k, v)| format!("{k} = {}", Style::Exact.of(*v)))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(System {
        name: der.model.name.clone(),
        coordinates: sys.coordinates.clone(),
        coordinate_units: der.model.coords.iter().map(|c| c.unit.clone()).collect(),
        input_units: der.model.inputs.iter().map(|i| i.unit.clone()).collect(),
        system: Some(sys),
        ss,
        input_kinds,
        parameters: all.into_iter().collect(),
        notes,
        operating_point: der.operating_point.clone(),
        symbolic: Some(std::sync::Arc::new(Symbolic {
            system: loaded.parametric(),
            values: values.clone(),
        })),
        unbalanced: der.unbalanced(values),
    })
}
