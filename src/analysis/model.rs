//! Loading a model for analysis: the state space, the coordinates, the mass matrix (for
//! modal energy shares) and the kind of each input.
//!
//! Sources:
//! - a `.json` file as written by `symdyn derive --format json` (keys `coordinates`,
//!   `inputs`, `matrices.{M,C,K,E0,E1,G}.numeric`; the state space is recomputed from the
//!   matrices so that it is consistent with them; a file with only `state_space` works too);
//! - a [`LinearSystem`] built in code ([`Model::from_linear_system`]).
//!
//! Input kinds: a displacement input enters V and D; a force input enters through virtual
//! work. When the source does not say, an input is taken as a force if its E1 column is zero
//! and its E0 column has a single non-zero entry equal to ±1 (Q_i = ±u), otherwise as a
//! displacement; the report says which inputs were classified this way.

use std::path::Path;

use model_dsl::{LinearSystem, StateSpace};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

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
    pub fn from_linear_system(name: &str, sys: LinearSystem) -> Result<Model, String> {
        check_system(&sys)?;
        let ss = sys.state_space().map_err(|e| numeric_error(&sys, e))?;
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
        Ok(Model {
            name: name.to_string(),
            coordinates: sys.coordinates.clone(),
            coordinate_units: vec![String::new(); sys.n_coordinates()],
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

    pub fn mass(&self) -> Option<&DMatrix<f64>> {
        self.system.as_ref().map(|s| &s.m)
    }

    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.ss.inputs.iter().position(|n| n == name)
    }

    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.ss.states.iter().position(|n| n == name)
    }

    /// Loads the JSON written by `symdyn derive --format json`.
    pub fn from_json_file(path: &Path) -> Result<Model, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read model {}: {e}", path.display()))?;
        let v: Value = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not valid JSON: {e}", path.display()))?;
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("model")
            .trim_end_matches(".derive")
            .to_string();
        let mut model =
            model_from_json(&v, &name).map_err(|e| format!("{}: {e}", path.display()))?;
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
pub fn check_system(sys: &LinearSystem) -> Result<(), String> {
    let (n, m) = (sys.n_coordinates(), sys.n_inputs());
    if n == 0 {
        return Err("the model has no coordinates".into());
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

fn strings(v: &Value, key: &str) -> Result<Vec<String>, String> {
    v.get(key)
        .and_then(Value::as_array)
        .ok_or_else(|| format!("missing array `{key}`"))?
        .iter()
        .map(|x| {
            x.as_str()
                .map(str::to_string)
                .ok_or_else(|| format!("`{key}` must hold strings"))
        })
        .collect()
}

fn matrix(v: &Value, what: &str, rows: usize, cols: usize) -> Result<DMatrix<f64>, String> {
    let arr = v
        .as_array()
        .ok_or_else(|| format!("`{what}` must be a nested array"))?;
    if arr.len() != rows {
        return Err(format!("`{what}` has {} rows, expected {rows}", arr.len()));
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
            ));
        }
        for (j, x) in row.iter().enumerate() {
            m[(i, j)] = x
                .as_f64()
                .ok_or_else(|| format!("`{what}`[{i}][{j}] is not a number"))?;
        }
    }
    Ok(m)
}

fn model_from_json(v: &Value, name: &str) -> Result<Model, String> {
    let coordinates = strings(v, "coordinates")?;
    let inputs = strings(v, "inputs")?;
    let (n, m) = (coordinates.len(), inputs.len());
    if let Some(mats) = v.get("matrices") {
        let get = |key: &str, rows: usize, cols: usize| -> Result<DMatrix<f64>, String> {
            let entry = mats
                .get(key)
                .ok_or_else(|| format!("missing `matrices.{key}`"))?;
            let num = entry.get("numeric").unwrap_or(entry);
            matrix(num, &format!("matrices.{key}.numeric"), rows, cols)
        };
        let g = match mats.get("G") {
            Some(g) => {
                let num = g.get("numeric").unwrap_or(g);
                let arr = num
                    .as_array()
                    .ok_or("`matrices.G.numeric` must be an array")?;
                DVector::from_iterator(n, arr.iter().map(|x| x.as_f64().unwrap_or(0.0)))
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
        return Model::from_linear_system(name, sys);
    }
    let ssv = v
        .get("state_space")
        .ok_or("neither `matrices` nor `state_space` present")?;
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
    Ok(Model {
        name: name.to_string(),
        coordinate_units: vec![String::new(); coordinates.len()],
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
