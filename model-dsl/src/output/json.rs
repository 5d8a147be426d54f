//! JSON with the keys fixed by the spec: `coordinates`, `inputs`, `states`, `parameters`,
//! `matrices` (`M`, `C`, `K`, `E0`, `E1`, `G`, each `{symbolic, numeric}`),
//! `state_space` (`A`, `B`, `C`, `D`) and `eigenvalues` (`[{re, im}]`).

use super::{Report, display};
use crate::derive::SymMatrix;
use nalgebra::DMatrix;
use serde_json::{Value, json};

fn num(x: f64) -> Value {
    json!(if x == 0.0 { 0.0 } else { x })
}

fn numeric(a: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..a.nrows())
            .map(|i| Value::Array((0..a.ncols()).map(|j| num(a[(i, j)])).collect()))
            .collect(),
    )
}

fn symbolic(mat: &SymMatrix) -> Value {
    Value::Array(
        (0..mat.rows)
            .map(|i| {
                Value::Array(
                    (0..mat.cols)
                        .map(|j| json!(display(&mat.get(i, j)).to_string()))
                        .collect(),
                )
            })
            .collect(),
    )
}

/// The JSON document as a value.
pub fn json_value(r: &Report) -> Value {
    let l = &r.der.lin;
    let s = &r.sys;
    let g_sym: Vec<Value> = l
        .static_load
        .iter()
        .map(|e| json!(display(e).to_string()))
        .collect();
    let g_num: Vec<Value> = s.g.iter().map(|x| num(*x)).collect();
    json!({
        "coordinates": s.coordinates,
        "inputs": s.inputs,
        "states": r.ss.states,
        "parameters": r.values,
        "matrices": {
            "M": { "symbolic": symbolic(&l.mass), "numeric": numeric(&s.m) },
            "C": { "symbolic": symbolic(&l.damping), "numeric": numeric(&s.c) },
            "K": { "symbolic": symbolic(&l.stiffness), "numeric": numeric(&s.k) },
            "E0": { "symbolic": symbolic(&l.input_stiffness), "numeric": numeric(&s.e0) },
            "E1": { "symbolic": symbolic(&l.input_damping), "numeric": numeric(&s.e1) },
            "G": { "symbolic": g_sym, "numeric": g_num },
        },
        "state_space": {
            "A": numeric(&r.ss.a),
            "B": numeric(&r.ss.b),
            "C": numeric(&r.ss.c),
            "D": numeric(&r.ss.d),
        },
        "eigenvalues": r.eigenvalues.iter().map(|l| json!({"re": num(l.re), "im": num(l.im)})).collect::<Vec<_>>(),
    })
}

pub(super) fn render(r: &Report) -> String {
    let mut s = serde_json::to_string_pretty(&json_value(r)).expect("JSON of numbers and strings");
    s.push('\n');
    s
}
