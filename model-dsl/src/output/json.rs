//! JSON with the keys fixed by the spec: `coordinates`, `inputs`, `states`, `parameters`,
//! `matrices` (`M`, `C`, `K`, `E0`, `E1`, `G`, each `{symbolic, numeric, units}`; `units`
//! is the unit of each entry as text, `null` where a coordinate or input has none),
//! `state_space` (`A`, `B`, `C`, `D`) and `eigenvalues` (`[{re, im}]`).

use super::{Report, display};
use crate::matrices::{ExprMatrix, MATRICES, MatrixSpec};
use nalgebra::DMatrixView;
use serde_json::{Value, json};

fn num(x: f64) -> Value {
    json!(if x == 0.0 { 0.0 } else { x })
}

/// A matrix as an array of rows; a vector (one column, `vector`) as a flat array.
fn array(rows: usize, cols: usize, vector: bool, cell: impl Fn(usize, usize) -> Value) -> Value {
    if vector {
        return Value::Array((0..rows).map(|i| cell(i, 0)).collect());
    }
    Value::Array(
        (0..rows)
            .map(|i| Value::Array((0..cols).map(|j| cell(i, j)).collect()))
            .collect(),
    )
}

fn numeric(a: DMatrixView<f64>, vector: bool) -> Value {
    array(a.nrows(), a.ncols(), vector, |i, j| num(a[(i, j)]))
}

fn symbolic(mat: &ExprMatrix, vector: bool) -> Value {
    array(mat.rows, mat.cols, vector, |i, j| {
        json!(display(&mat.get(i, j)).to_string())
    })
}

/// The unit of every entry (`null` where a coordinate or input has no unit), shaped
/// like `symbolic`.
fn units(r: &Report, spec: &MatrixSpec) -> Value {
    let (n, m) = (r.der.model.coords.len(), r.der.model.inputs.len());
    let (rows, cols) = (spec.rows.size(n, m), spec.cols.size(n, m));
    array(rows, cols, spec.is_vector(), |i, j| {
        let u = r.der.model.units.as_ref().and_then(|u| u.entry(spec, i, j));
        u.map_or(Value::Null, |d| json!(d.to_string()))
    })
}

/// The JSON document as a value.
pub fn json_value(r: &Report) -> Value {
    let (l, s) = (&r.der.lin, &r.sys);
    let matrices: serde_json::Map<String, Value> = MATRICES
        .iter()
        .map(|spec| {
            let v = spec.is_vector();
            let entry = json!({
                "symbolic": symbolic(l.matrix(spec.kind), v),
                "numeric": numeric(s.matrix(spec.kind), v),
                "units": units(r, spec),
            });
            (spec.symbol.to_string(), entry)
        })
        .collect();
    let ss = |a: &nalgebra::DMatrix<f64>| numeric(a.as_view(), false);
    json!({
        "coordinates": s.coordinates,
        "inputs": s.inputs,
        "states": r.ss.states,
        "parameters": r.values,
        "matrices": matrices,
        "state_space": {
            "A": ss(&r.ss.a),
            "B": ss(&r.ss.b),
            "C": ss(&r.ss.c),
            "D": ss(&r.ss.d),
        },
        "eigenvalues": r.eigenvalues.iter().map(|l| json!({"re": num(l.re), "im": num(l.im)})).collect::<Vec<_>>(),
    })
}

pub(super) fn render(r: &Report) -> String {
    let mut s = serde_json::to_string_pretty(&json_value(r)).expect("JSON of numbers and strings");
    s.push('\n');
    s
}
