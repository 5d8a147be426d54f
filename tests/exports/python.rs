//! `derive --format python` run by its real consumers: NumPy and python-control in the
//! interpreter `SYMDYN_PYTHON` (`.ci/run` sets it to a virtual environment with
//! `requirements-ci.txt`), else `python3`. For the quarter car and the planter the
//! module's arrays must equal the derive JSON's (1e-12 relative to each matrix's largest
//! entry), `build(**params)` with a changed parameter must equal symdyn's system at that
//! value, and python-control's poles must equal symdyn's eigenvalues (1e-9). Without the
//! packages the test fails under CI and is skipped (loudly) elsewhere.

use crate::support::export::{
    EQUILIBRIUM_MODELS, MODELS, assert_same_eigenvalues, consumer_missing, derivation,
    derive_at_equilibrium, equilibrium_json, json_eigenvalues, operating_point_model, state_space,
    write_export,
};
use model_dsl::output::{DeriveJson, Format, render};
use model_dsl::{ParamValues, derive_file};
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

/// Imports the module and prints, as JSON, `build(NAME=value)`'s eigenvalues, eom.G, A
/// and q*, the module's own q*, its PARAMETERS, and what `build()` says to a q*.
const EQUILIBRIUM_DRIVER: &str = r#"
import importlib.util, json, sys
import numpy as np
spec = importlib.util.spec_from_file_location("exported", sys.argv[1])
m = importlib.util.module_from_spec(spec)
spec.loader.exec_module(m)
s = m.build(**{sys.argv[2]: float(sys.argv[3])})
out = {
    "eig": [[l.real, l.imag] for l in np.linalg.eigvals(s.A)],
    "G": s.eom.G.tolist(),
    "A": s.A.tolist(),
    "q": s.equilibrium,
    "default_q": {k: v.value for k, v in m.EQUILIBRIUM.items()},
    "parameters": {k: list(v) for k, v in m.PARAMETERS.items()},
}
try:
    m.build(**{next(iter(m.EQUILIBRIUM)): 0.0})
    out["held"] = None
except TypeError as e:
    out["held"] = str(e)
print(json.dumps(out))
"#;

/// `|theirs − ours| ≤ tol · max(1, max|ours|)` entry by entry.
fn assert_near(theirs: &DMatrix<f64>, ours: &DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(theirs.shape(), ours.shape(), "{what}: shape");
    let scale = ours.amax().max(1.0);
    let d = (theirs - ours).amax();
    assert!(
        d <= tol * scale,
        "{what}: differs by {d:e}\n{theirs}\n{ours}"
    );
}

/// The module `derive --equilibrium [--freeze F]` writes, run at a changed parameter.
fn run_equilibrium_module(python: &str, dir: &Path, model: &str, freeze: Option<&str>) -> Value {
    let (_, name, value) = EQUILIBRIUM_MODELS.iter().find(|m| m.0 == model).unwrap();
    let module = dir.join(format!("{model}_{}.py", freeze.unwrap_or("all")));
    let text = derive_at_equilibrium(dir, model, freeze, None, "python");
    std::fs::write(&module, text).unwrap();
    let out = Command::new(python)
        .arg("-c")
        .arg(EQUILIBRIUM_DRIVER)
        .arg(&module)
        .arg(name)
        .arg(format!("{value:?}"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{model}: python failed:\n{stderr}");
    serde_json::from_slice(&out.stdout).unwrap()
}

/// q* of a derive JSON as the module names it (`x` → `x_eq`).
fn held(json: &DeriveJson) -> Vec<(String, f64)> {
    let point = json.operating_point.as_ref().expect("operating_point");
    point.iter().map(|(c, x)| (format!("{c}_eq"), *x)).collect()
}

/// Issue 20, point 3: `build(th0=0.7)` of the hanging carrier's module (and a changed
/// parameter of each operating-point model) solves q* again: its eigenvalues, A, G and q*
/// equal `symdyn derive --equilibrium --params` at that value (1e-9; G there is 0, not the
/// old q*'s −0.15 N·m), and differ from the old q*'s. `PARAMETERS` holds value, unit and
/// description; the parameters holding q* are not build()'s.
#[test]
fn build_solves_the_static_equilibrium_again_for_a_changed_parameter() {
    let python = interpreter();
    if !consumers_present(&python) {
        return;
    }
    let dir = crate::support::export::scratch("python-equilibrium", "all");
    for (model, name, value) in EQUILIBRIUM_MODELS {
        let got = run_equilibrium_module(&python, &dir, model, None);
        let base = equilibrium_json(&dir, model, None, None);
        let changed = equilibrium_json(&dir, model, None, Some((name, value)));
        let eig: Vec<Vec<f64>> = serde_json::from_value(got["eig"].clone()).unwrap();
        let eig: Vec<Complex<f64>> = eig.iter().map(|l| Complex::new(l[0], l[1])).collect();
        let what = format!("{model}: build({name}={value})");
        assert_same_eigenvalues(&json_eigenvalues(&changed), &eig, 1e-9, &what);
        let moved = json_eigenvalues(&base)
            .iter()
            .zip(json_eigenvalues(&changed))
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(
            moved > 1e-6,
            "{what}: the old q* gives other eigenvalues ({moved:e})"
        );
        assert_near(
            &matrix(&got["A"]),
            &rows(&changed.state_space.a),
            1e-9,
            &what,
        );
        let g = rows(std::slice::from_ref(&changed.matrices.g.numeric));
        assert_near(&matrix(&got["G"]), &g, 1e-9, &format!("{what}: G"));
        for (key, reference) in [("q", &changed), ("default_q", &base)] {
            for (p, x) in held(reference) {
                let theirs = got[key][&p].as_f64().unwrap();
                assert!(
                    (theirs - x).abs() <= 1e-12 * x.abs().max(1e-3),
                    "{what}: {key} {p} = {theirs}, symdyn {x}"
                );
            }
        }
        let refused = got["held"].as_str().unwrap_or_default();
        assert!(
            refused.contains("hold the static equilibrium q*"),
            "{what}: {refused}"
        );
        let params = got["parameters"].as_object().unwrap();
        assert!(
            params.keys().all(|k| !k.ends_with("_eq")),
            "{what}: {params:?}"
        );
        let der = derive_file(Path::new(&operating_point_model(model))).unwrap();
        assert_eq!(params.len(), der.model.params.len(), "{what}: PARAMETERS");
        for p in &der.model.params {
            assert_eq!(
                params[&p.name],
                serde_json::json!([p.value, p.unit, p.doc]),
                "{what}: PARAMETERS[{}]",
                p.name
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// With `--freeze th`, build(th0=0.7) still solves the whole model's q*: th* moves as in
/// the unfrozen model, and the reduced model's eigenvalues equal `derive --equilibrium
/// --freeze th --params` there (1e-9).
#[test]
fn build_of_a_frozen_module_solves_the_whole_models_equilibrium() {
    let python = interpreter();
    if !consumers_present(&python) {
        return;
    }
    let dir = crate::support::export::scratch("python-equilibrium", "frozen");
    let change = Some(("th0", 0.7));
    let got = run_equilibrium_module(&python, &dir, "hanging_carrier", Some("th"));
    let frozen = equilibrium_json(&dir, "hanging_carrier", Some("th"), change);
    let whole = equilibrium_json(&dir, "hanging_carrier", None, change);
    let eig: Vec<Vec<f64>> = serde_json::from_value(got["eig"].clone()).unwrap();
    let eig: Vec<Complex<f64>> = eig.iter().map(|l| Complex::new(l[0], l[1])).collect();
    assert_same_eigenvalues(&json_eigenvalues(&frozen), &eig, 1e-9, "frozen th");
    for (p, x) in held(&whole) {
        let theirs = got["q"][&p].as_f64().unwrap();
        assert!(
            (theirs - x).abs() <= 1e-12,
            "frozen th: {p} = {theirs}, symdyn {x}"
        );
    }
    // k1 = 0 leaves x no restoring force at q = 0, where Newton's method starts: a
    // ValueError that names the coordinate, as symdyn's error does.
    let module = dir.join("hanging_carrier_th.py");
    let out = Command::new(&python)
        .arg("-c")
        .arg(format!(
            "import importlib.util\n\
             spec = importlib.util.spec_from_file_location('m', {:?})\n\
             m = importlib.util.module_from_spec(spec)\nspec.loader.exec_module(m)\n\
             m.build(k1=0.0)\n",
            module.display().to_string()
        ))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "build(k1=0.0) succeeded");
    assert!(
        stderr.contains(
            "ValueError: no static equilibrium: the stiffness K is singular at x = 0.000000e+00"
        ) && stderr.contains("coordinate `x` has no restoring force there"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Imports a base-motion module and prints its A, B, C, D, D1 and eom.E2 as JSON.
const BASE_MOTION_DRIVER: &str = r#"
import importlib.util, json, sys
spec = importlib.util.spec_from_file_location("exported", sys.argv[1])
m = importlib.util.module_from_spec(spec)
spec.loader.exec_module(m)
out = {name: getattr(m, name).tolist() for name in ("A", "B", "C", "D", "D1")}
out["E2"] = m.eom.E2.tolist()
out["poles"] = [[p.real, p.imag] for p in m.state_space().poles()]
print(json.dumps(out))
"#;

/// Issue 23: the Python export of a model with base motion builds E2 and the state space
/// of symdyn's (x = [q − P u ; q̇ − P u̇ − F u], D, and D1 the feedthrough of u̇), equal to
/// symdyn's to 1e-12, on the shear building and the driven pendulum.
#[test]
fn python_export_of_base_motion_agrees_with_symdyn() {
    let python = interpreter();
    if !consumers_present(&python) {
        return;
    }
    let dir = crate::support::export::scratch("python-base-motion", "all");
    for model in ["shear_relative", "pendulum_cart"] {
        let der = derive_file(Path::new(&format!(
            "tests/fixtures/base_motion/{model}.sdm"
        )))
        .unwrap();
        let module = dir.join(format!("{model}.py"));
        let text = render(&der, &ParamValues::new(), Format::Python).unwrap();
        std::fs::write(&module, text).unwrap();
        let out = Command::new(&python)
            .arg("-c")
            .arg(BASE_MOTION_DRIVER)
            .arg(&module)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{model}: python failed:\n{stderr}");
        let got: Value = serde_json::from_slice(&out.stdout).unwrap();
        let sys = der.linear_system(&ParamValues::new()).unwrap();
        let ss = sys.state_space().unwrap();
        assert!(ss.d1.amax() > 0.0, "{model}: D1 is the feedthrough of u'");
        for (name, ours) in [
            ("A", &ss.a),
            ("B", &ss.b),
            ("C", &ss.c),
            ("D", &ss.d),
            ("D1", &ss.d1),
            ("E2", &sys.e2),
        ] {
            assert_close(&matrix(&got[name]), ours, &format!("{model}: {name}"));
        }
        let poles: Vec<Vec<f64>> = serde_json::from_value(got["poles"].clone()).unwrap();
        let poles: Vec<Complex<f64>> = poles.iter().map(|p| Complex::new(p[0], p[1])).collect();
        let ours = ss.eigenvalues().unwrap();
        assert_same_eigenvalues(&ours, &poles, 1e-9, &format!("{model}: poles"));
    }
}
