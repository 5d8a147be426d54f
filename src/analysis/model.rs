//! Loading a model for analysis: the state space, the coordinates, the mass matrix (for
//! modal energy shares) and the kind of each input.
//!
//! Sources:
//! - a `.json` file as written by `symdyn derive --format json` (keys `coordinates`,
//!   `inputs`, `matrices.{M,C,K,E0,E1,G}.numeric`; the state space is recomputed from the
//!   matrices so that it is consistent with them; a file with only `state_space` works too);
//! - a [`LinearSystem`] built in code ([`System::from_linear_system`]).
//!
//! Input kinds: a displacement input enters V and D; a force input enters through virtual
//! work. When the source does not say, an input is taken as a force if its E1 column is zero
//! and its E0 column has a single non-zero entry equal to ±1 (Q_i = ±u), otherwise as a
//! displacement; the report says which inputs were classified this way.

use std::path::{Path, PathBuf};

use model_dsl::{LinearSystem, StateSpace};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use thiserror::Error;

use super::error::NumericError;
use crate::Loaded;

pub use model_dsl::model::InputKind;

/// What the analysis works on: a numeric linear model in state-space form, with the
/// names and units of its coordinates and inputs, each input's kind, and (when known) the
/// second-order matrices and the parameter values it was evaluated at. (Not the
/// symbolic `model_dsl::model::Model`, nor the generated code's `Model`.)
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
    /// The second-order matrices M, C, K, E0, E1, G, when known (not for a state-space-only JSON).
    pub system: Option<LinearSystem>,
    /// The state-space form.
    pub ss: StateSpace,
    /// The kind of each input.
    pub input_kinds: Vec<InputKind>,
    /// Parameter values used, if known.
    pub parameters: Vec<(String, f64)>,
    /// Notes for the report on how the system was obtained (assumptions, overrides).
    pub notes: Vec<String>,
}

/// Kinds from the matrices (see the module docs).
pub fn infer_input_kinds(sys: &LinearSystem) -> Vec<InputKind> {
    (0..sys.n_inputs())
        .map(|j| {
            let e1_zero = sys.e1.column(j).iter().all(|&x| x == 0.0);
            let nz: Vec<f64> = sys
                .e0
                .column(j)
                .iter()
                .copied()
                .filter(|&x| x != 0.0)
                .collect();
            if e1_zero && nz.len() == 1 && (nz[0].abs() - 1.0).abs() < 1e-12 {
                InputKind::Force
            } else {
                InputKind::Displacement
            }
        })
        .collect()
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
    /// The model file could not be read.
    #[error("cannot read model {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The file is not JSON.
    #[error("{}: not valid JSON", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's error.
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
    /// A key of the derived JSON is missing or malformed.
    #[error(transparent)]
    Schema(#[from] SchemaError),
    /// The model has no coordinates.
    #[error("the model has no coordinates")]
    NoCoordinates,
    /// A matrix has the wrong shape.
    #[error("matrix {matrix} is {rows}×{cols}, expected {expected_rows}×{expected_cols}")]
    Shape {
        /// The matrix (M, C, K, E0, E1, G).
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
    /// A matrix has a NaN or infinite entry.
    #[error("matrix {0} has a non-finite entry")]
    NonFinite(&'static str),
    /// The state-space form failed.
    #[error(transparent)]
    Numeric(#[from] NumericError),
}

/// A missing or malformed key of a derived JSON file.
#[derive(Debug, Error)]
#[error("{0}")]
pub struct SchemaError(String);

impl From<&str> for SchemaError {
    fn from(s: &str) -> SchemaError {
        SchemaError(s.to_string())
    }
}

impl From<String> for SchemaError {
    fn from(s: String) -> SchemaError {
        SchemaError(s)
    }
}

fn state_space(sys: &LinearSystem) -> Result<StateSpace, SystemError> {
    sys.state_space().map_err(|error| {
        SystemError::Numeric(NumericError::StateSpace {
            error,
            coordinates: sys.coordinates.clone(),
        })
    })
}

impl System {
    /// The system of linear matrices built in code; input kinds are inferred from E0/E1 (see the module docs).
    pub fn from_linear_system(name: &str, sys: LinearSystem) -> Result<System, SystemError> {
        check_system(&sys)?;
        let ss = state_space(&sys)?;
        let input_kinds = infer_input_kinds(&sys);
        let forces: Vec<&str> = input_kinds
            .iter()
            .enumerate()
            .filter(|(_, k)| **k == InputKind::Force)
            .map(|(i, _)| sys.inputs[i].as_str())
            .collect();
        let notes = vec![format!(
            "input kinds inferred from E0/E1 (force = a single ±1 entry in E0 and none in E1): \
             force inputs: {}",
            if forces.is_empty() {
                "none".to_string()
            } else {
                forces.join(", ")
            }
        )];
        Ok(System {
            name: name.to_string(),
            coordinates: sys.coordinates.clone(),
            coordinate_units: vec![String::new(); sys.n_coordinates()],
            input_units: vec![String::new(); sys.n_inputs()],
            system: Some(sys),
            ss,
            input_kinds,
            parameters: Vec::new(),
            notes,
        })
    }

    /// Unit of coordinate `i`: from the model, else guessed from the name ("rad" for
    /// phi/theta/psi…, "m" otherwise).
    pub fn unit(&self, i: usize) -> String {
        match self.coordinate_units.get(i) {
            Some(u) if !u.is_empty() => u.clone(),
            _ => super::figures::unit_guess(&self.coordinates[i]).to_string(),
        }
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

    /// Loads the JSON written by `symdyn derive --format json`.
    pub fn from_json_file(path: &Path) -> Result<System, SystemError> {
        let text = std::fs::read_to_string(path).map_err(|source| SystemError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let v: Value = serde_json::from_str(&text).map_err(|source| SystemError::Json {
            path: path.to_path_buf(),
            source,
        })?;
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("model")
            .trim_end_matches(".derive")
            .to_string();
        let mut model = model_from_json(&v, &name).map_err(|e| SystemError::InFile {
            path: path.to_path_buf(),
            source: Box::new(e),
        })?;
        if let Some(params) = v.get("parameters").and_then(Value::as_object) {
            model.parameters = params
                .iter()
                .filter_map(|(k, x)| x.as_f64().map(|x| (k.clone(), x)))
                .collect();
        }
        Ok(model)
    }
}

/// Shapes and finiteness of the matrices.
pub(crate) fn check_system(sys: &LinearSystem) -> Result<(), SystemError> {
    let (n, m) = (sys.n_coordinates(), sys.n_inputs());
    if n == 0 {
        return Err(SystemError::NoCoordinates);
    }
    let shapes = [
        ("M", &sys.m, n, n),
        ("C", &sys.c, n, n),
        ("K", &sys.k, n, n),
        ("E0", &sys.e0, n, m),
        ("E1", &sys.e1, n, m),
    ];
    for (name, mat, r, c) in shapes {
        if mat.nrows() != r || mat.ncols() != c {
            return Err(SystemError::Shape {
                matrix: name,
                rows: mat.nrows(),
                cols: mat.ncols(),
                expected_rows: r,
                expected_cols: c,
            });
        }
        if mat.iter().any(|x| !x.is_finite()) {
            return Err(SystemError::NonFinite(name));
        }
    }
    if sys.g.len() != n {
        return Err(SystemError::Shape {
            matrix: "G",
            rows: sys.g.len(),
            cols: 1,
            expected_rows: n,
            expected_cols: 1,
        });
    }
    if sys.g.iter().any(|x| !x.is_finite()) {
        return Err(SystemError::NonFinite("G"));
    }
    Ok(())
}

fn strings(v: &Value, key: &str) -> Result<Vec<String>, SchemaError> {
    v.get(key)
        .and_then(Value::as_array)
        .ok_or_else(|| format!("missing array `{key}`"))?
        .iter()
        .map(|x| {
            x.as_str()
                .map(str::to_string)
                .ok_or_else(|| SchemaError(format!("`{key}` must hold strings")))
        })
        .collect()
}

fn matrix(v: &Value, what: &str, rows: usize, cols: usize) -> Result<DMatrix<f64>, SchemaError> {
    let arr = v
        .as_array()
        .ok_or_else(|| format!("`{what}` must be a nested array"))?;
    if arr.len() != rows {
        return Err(format!("`{what}` has {} rows, expected {rows}", arr.len()).into());
    }
    let mut m = DMatrix::zeros(rows, cols);
    for (i, row) in arr.iter().enumerate() {
        let row = row
            .as_array()
            .ok_or_else(|| format!("`{what}` row {i} is not an array"))?;
        if row.len() != cols {
            return Err(format!(
                "`{what}` row {i} has {} entries, expected {cols}",
                row.len()
            )
            .into());
        }
        for (j, x) in row.iter().enumerate() {
            m[(i, j)] = x
                .as_f64()
                .ok_or_else(|| format!("`{what}`[{i}][{j}] is not a number"))?;
        }
    }
    Ok(m)
}

/// A flat array of `len` numbers (G, one entry per coordinate).
fn vector(v: &Value, what: &str, len: usize) -> Result<DVector<f64>, SchemaError> {
    let arr = v
        .as_array()
        .ok_or_else(|| format!("`{what}` must be an array of numbers"))?;
    if arr.len() != len {
        return Err(format!("`{what}` has {} entries, expected {len}", arr.len()).into());
    }
    let mut g = DVector::zeros(len);
    for (i, x) in arr.iter().enumerate() {
        g[i] = x
            .as_f64()
            .ok_or_else(|| format!("`{what}`[{i}] is not a number"))?;
    }
    Ok(g)
}

fn model_from_json(v: &Value, name: &str) -> Result<System, SystemError> {
    let coordinates = strings(v, "coordinates")?;
    let inputs = strings(v, "inputs")?;
    let (n, m) = (coordinates.len(), inputs.len());
    if let Some(mats) = v.get("matrices") {
        let get = |key: &str, rows: usize, cols: usize| -> Result<DMatrix<f64>, SchemaError> {
            let entry = mats
                .get(key)
                .ok_or_else(|| format!("missing `matrices.{key}`"))?;
            let num = entry.get("numeric").unwrap_or(entry);
            matrix(num, &format!("matrices.{key}.numeric"), rows, cols)
        };
        let g = match mats.get("G") {
            Some(g) => {
                let num = g.get("numeric").unwrap_or(g);
                vector(num, "matrices.G.numeric", n)?
            }
            None => DVector::zeros(n),
        };
        let sys = LinearSystem {
            coordinates,
            inputs,
            m: get("M", n, n)?,
            c: get("C", n, n)?,
            k: get("K", n, n)?,
            e0: get("E0", n, m)?,
            e1: get("E1", n, m)?,
            g,
        };
        return System::from_linear_system(name, sys);
    }
    let ssv = v.get("state_space").ok_or(SchemaError::from(
        "neither `matrices` nor `state_space` present",
    ))?;
    let states = strings(v, "states")?;
    let ns = states.len();
    let a = matrix(&ssv["A"], "state_space.A", ns, ns)?;
    let b = matrix(&ssv["B"], "state_space.B", ns, m)?;
    let c = matrix(&ssv["C"], "state_space.C", ns, ns)?;
    let d = matrix(&ssv["D"], "state_space.D", ns, m)?;
    let ss = StateSpace {
        states,
        inputs,
        a,
        b,
        c,
        d,
    };
    Ok(System {
        name: name.to_string(),
        coordinate_units: vec![String::new(); coordinates.len()],
        input_units: vec![String::new(); m],
        coordinates,
        system: None,
        input_kinds: vec![InputKind::Displacement; m],
        ss,
        parameters: Vec::new(),
        notes: vec![
            "only the state space was given: every input is treated as a displacement input, \
             and modal dominance compares raw eigenvector magnitudes"
                .into(),
        ],
    })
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
            model_dsl::model::InputKind::Displacement => InputKind::Displacement,
            model_dsl::model::InputKind::Force => InputKind::Force,
        })
        .collect();
    let all = der.param_values(values)?;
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
    })
}
