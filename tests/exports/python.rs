//! `derive --format python` run by its real consumers: NumPy and python-control in the
//! interpreter `SYMDYN_PYTHON` (`.ci/run` sets it to a virtual environment with
//! `requirements-ci.txt`), else `python3`. For the quarter car and the planter the
//! module's arrays must equal the derive JSON's (1e-12 relative to each matrix's largest
//! entry), `build(**params)` with a changed parameter must equal symdyn's system at that
//! value, and python-control's poles must equal symdyn's eigenvalues (1e-9). Without the
//! packages the test fails under CI and is skipped (loudly) elsewhere.

use crate::support::export::{
    MODELS, assert_same_eigenvalues, consumer_missing, derivation, state_space, write_export,
};
use model_dsl::ParamValues;
use model_dsl::output::{DeriveJson, Format, render};
use nalgebra::{Complex, DMatrix};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

use crate::support::export::python_interpreter as interpreter;

/// Imports the module and prints, as JSON, its arrays, names, python-control's poles, and
/// `build(NAME=value).A`.
const DRIVER: &str = r#"
import importlib.util, json, sys
spec = importlib.util.spec_from_file_location("exported", sys.argv[1])
m = importlib.util.module_from_spec(spec)
spec.loader.exec_module(m)
poles = m.state_space().poles()
changed = m.build(**{sys.argv[2]: float(sys.argv[3])})
out = {name: getattr(m, name).tolist() for name in "ABCD"}
out["eom"] = {name: getattr(m.eom, name).tolist() for name in ("M", "C", "K", "E0", "E1", "G")}
out["states"], out["inputs"], out["outputs"] = list(m.STATES), list(m.INPUTS), list(m.OUTPUTS)
out["poles"] = [[p.real, p.imag] for p in poles]
out["changed_A"] = changed.A.tolist()
print(json.dumps(out))
"#;

/// Whether the interpreter has numpy and control; reports a missing one.
fn consumers_present(python: &str) -> bool {
    match Command::new(python)
        .args(["-c", "import numpy, control"])
        .output()
    {
        Err(e) => consumer_missing(&format!("Python ({python})"), &e.to_string()),
        Ok(out) if !out.status.success() => consumer_missing(
            "numpy and python-control",
            String::from_utf8_lossy(&out.stderr).trim(),
        ),
        Ok(_) => return true,
    }
    false
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = match v.as_array().unwrap().first() {
        Some(Value::Array(_)) => serde_json::from_value(v.clone()).unwrap(),
        _ => vec![serde_json::from_value(v.clone()).unwrap()],
    };
    let cols = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j])
}

fn rows(m: &[Vec<f64>]) -> DMatrix<f64> {
    let cols = m.first().map_or(0, Vec::len);
    DMatrix::from_fn(m.len(), cols, |i, j| m[i][j])
}

/// `theirs` equals `ours` to 1e-12 of `ours`' largest entry (zeros stay zeros to that).
fn assert_close(theirs: &DMatrix<f64>, ours: &DMatrix<f64>, what: &str) {
    assert_eq!(theirs.shape(), ours.shape(), "{what}: shape");
    let scale = ours.amax().max(f64::MIN_POSITIVE);
    for (k, (t, o)) in theirs.iter().zip(ours.iter()).enumerate() {
        assert!(
            (t - o).abs() <= 1e-12 * scale,
            "{what}: entry {k} (column-major) is {t} in Python, {o} in symdyn"
        );
    }
}

fn check_model(python: &str, dir: &Path, model: &str) {
    let module = write_export(dir, model, Format::Python, "py");
    let der = derivation(model);
    let param = &der.model.params[0];
    let changed_value = 1.5 * param.value;
    let out = Command::new(python)
        .arg("-c")
        .arg(DRIVER)
        .arg(&module)
        .arg(&param.name)
        .arg(format!("{changed_value:?}"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{model}: python failed:\n{stderr}");
    let got: Value = serde_json::from_slice(&out.stdout).unwrap();
    let json: DeriveJson =
        serde_json::from_str(&render(&der, &ParamValues::new(), Format::Json).unwrap()).unwrap();

    let ss = &json.state_space;
    for (name, ours) in [("A", &ss.a), ("B", &ss.b), ("C", &ss.c), ("D", &ss.d)] {
        assert_close(
            &matrix(&got[name]),
            &rows(ours),
            &format!("{model}: {name}"),
        );
    }
    let mats = &json.matrices;
    for (name, ours) in [
        ("M", rows(&mats.m.numeric)),
        ("C", rows(&mats.c.numeric)),
        ("K", rows(&mats.k.numeric)),
        ("E0", rows(&mats.e0.numeric)),
        ("E1", rows(&mats.e1.numeric)),
        ("G", rows(std::slice::from_ref(&mats.g.numeric))),
    ] {
        assert_close(
            &matrix(&got["eom"][name]),
            &ours,
            &format!("{model}: eom.{name}"),
        );
    }
    let names = |key: &str| -> Vec<String> { serde_json::from_value(got[key].clone()).unwrap() };
    assert_eq!(names("states"), json.states, "{model}: STATES");
    assert_eq!(names("outputs"), json.states, "{model}: OUTPUTS");
    assert_eq!(names("inputs"), json.inputs, "{model}: INPUTS");

    let poles: Vec<Vec<f64>> = serde_json::from_value(got["poles"].clone()).unwrap();
    let poles: Vec<Complex<f64>> = poles.iter().map(|p| Complex::new(p[0], p[1])).collect();
    let ours: Vec<Complex<f64>> = json
        .eigenvalues
        .as_ref()
        .unwrap()
        .iter()
        .map(|l| Complex::new(l.re, l.im))
        .collect();
    assert_same_eigenvalues(
        &ours,
        &poles,
        1e-9,
        &format!("{model}: python-control poles"),
    );

    // An edited parameter propagates: build(NAME=value) equals symdyn at that value.
    let overrides = ParamValues::from([(param.name.clone(), changed_value)]);
    let changed = state_space(model, &overrides).a;
    assert!(
        (&changed - rows(&ss.a)).amax() > 0.0,
        "{model}: {} changes A",
        param.name
    );
    assert_close(
        &matrix(&got["changed_A"]),
        &changed,
        &format!("{model}: A at {}", param.name),
    );
}

#[test]
fn numpy_and_python_control_read_the_python_export_as_symdyn_does() {
    let python = interpreter();
    if !consumers_present(&python) {
        return;
    }
    let dir = std::env::temp_dir().join(format!("symdyn-python-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for model in MODELS {
        check_model(&python, &dir, model);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
