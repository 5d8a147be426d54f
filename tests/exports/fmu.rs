//! `symdyn fmu` checked by its real consumer, FMPy, in the interpreter `SYMDYN_PYTHON`
//! (`.ci/run` sets it to a virtual environment with `requirements-ci.txt`), else
//! `python3`. For the quarter car and the planter, as FMI 2.0 and as FMI 3.0 FMUs:
//! `validate_fmu` reports nothing, and FMPy's simulations of a step and of a sine on the
//! terrain input with the largest E1 column agree with symdyn's exact discretization
//! (`symdyn::analysis::compute::sim`) relative to each output's largest value (floored at 1e-3 of
//! the run's largest): Co-Simulation to 1e-9, Model Exchange with CVode to 1e-8 (rtol
//! 1e-10 for the step, 1e-11 for the sine, see [`rtol`]; the states' nominal values scale
//! CVode's absolute tolerance). FMPy sets inputs
//! at communication points only, in Model Exchange too, so both references hold the input
//! over each interval (the FMU's Co-Simulation step is that zero-order hold, exactly);
//! in Co-Simulation FMPy records y after a step with the step's input still set.
//! A tunable parameter set through FMPy changes
//! the result as symdyn's does. Without FMPy the test fails under CI and is skipped
//! (loudly) elsewhere.

use crate::support::export::{MODELS, consumer_missing, derivation, equilibrium_json, state_space};
use model_dsl::ParamValues;
use nalgebra::{DMatrix, DVector};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex, OnceLock};
use symdyn::analysis::compute::sim::{Discretization, simulate};

const DRIVER: &str = "tests/support/fmpy_driver.py";
/// Communication and output interval [s], and number of samples (1 s).
const H: f64 = 2e-3;
const STEPS: usize = 501;

use crate::support::export::python_interpreter as interpreter;

fn fmpy_present(python: &str) -> bool {
    match Command::new(python).args(["-c", "import fmpy"]).output() {
        Err(e) => consumer_missing(&format!("Python ({python})"), &e.to_string()),
        Ok(out) if !out.status.success() => {
            consumer_missing("fmpy", String::from_utf8_lossy(&out.stderr).trim())
        }
        Ok(_) => return true,
    }
    false
}

/// `models/MODEL.sdm` as an FMI `version` FMU, built once per test process and shared by
/// the tests that only read it (each build is a `rustc` run of about 3 s). The files live
/// in this process's own folder under cargo's test scratch directory; the folders of
/// processes that have ended are removed.
fn shared_fmu(model: &str, version: &str) -> PathBuf {
    type Builds = Mutex<BTreeMap<(String, String), Arc<OnceLock<PathBuf>>>>;
    static BUILDS: OnceLock<Builds> = OnceLock::new();
    let slot = BUILDS
        .get_or_init(Default::default)
        .lock()
        .unwrap()
        .entry((model.to_string(), version.to_string()))
        .or_default()
        .clone();
    slot.get_or_init(|| {
        let scratch = Path::new(env!("CARGO_TARGET_TMPDIR"));
        remove_ended_processes_fmus(scratch);
        let dir = scratch.join(format!("shared-fmus-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fmu = dir.join(format!("{model}-{version}.fmu"));
        let _ = std::fs::remove_file(&fmu);
        build_fmu_version(model, &fmu, version);
        fmu
    })
    .clone()
}

/// `shared-fmus-PID` folders in `scratch` whose process has ended (Linux's /proc tells).
fn remove_ended_processes_fmus(scratch: &Path) {
    let Ok(entries) = std::fs::read_dir(scratch) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(|n| n.strip_prefix("shared-fmus-")) else {
            continue;
        };
        let ended = Path::new("/proc/self").exists() && !Path::new("/proc").join(pid).exists();
        if ended && pid.bytes().all(|b| b.is_ascii_digit()) {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// `symdyn fmu models/MODEL.sdm --fmi-version VERSION --out OUT`.
fn build_fmu_version(model: &str, out: &Path, version: &str) {
    let status = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args([
            "fmu",
            &format!("models/{model}.sdm"),
            "--fmi-version",
            version,
            "--out",
        ])
        .arg(out)
        .status()
        .unwrap();
    assert!(
        status.success(),
        "symdyn fmu {model} --fmi-version {version}"
    );
}

/// One FMPy run and its reference.
struct Run {
    kind: &'static str,
    u: Vec<f64>,
    overrides: ParamValues,
}

/// y by symdyn, as FMPy records it for `kind` (row k = sample k, columns the outputs).
fn reference(model: &str, run: &Run) -> DMatrix<f64> {
    let ss = state_space(model, &run.overrides);
    let (n, m) = (ss.a.nrows(), ss.b.ncols());
    let disc = Discretization::new(&ss.a, &ss.b, H);
    let x0 = DVector::zeros(n);
    // FMPy sets the inputs at the communication points only, in both interfaces (its
    // CVode right-hand side does not interpolate them): a zero-order hold, Γ = Γ1
    // (g0 + g1 multiply u_k when u_{k+1} = u_k).
    let hold = Discretization {
        h: H,
        phi: disc.phi.clone(),
        g0: &disc.g0 + &disc.g1,
        g1: DMatrix::zeros(n, m),
    };
    let mut y = simulate(&ss, &hold, &x0, Some(&run.u), STEPS);
    if run.kind == "CoSimulation" {
        // FMPy records y_k after the step, with the input of step k − 1 still set.
        for k in 1..STEPS {
            let now = DVector::from_column_slice(&run.u[k * m..(k + 1) * m]);
            let held = DVector::from_column_slice(&run.u[(k - 1) * m..k * m]);
            let fix = &ss.d * (held - now);
            for (i, f) in fix.iter().enumerate() {
                y[k * n + i] += f;
            }
        }
    }
    DMatrix::from_row_slice(STEPS, n, &y)
}

/// CVode's relative tolerance for a run: 1e-10, and 1e-11 for a varying input, which
/// FMPy gives Model Exchange as 500 input events (CVode restarts at order 1 after each:
/// the sine's error is 2.8e-8 at 1e-10).
fn rtol(r: &Run) -> f64 {
    if r.u.windows(2).any(|w| w[0] != w[1]) {
        1e-11
    } else {
        1e-10
    }
}

/// FMPy's recorded outputs of every run.
fn fmpy_runs(python: &str, fmu: &Path, model: &str, runs: &[Run]) -> Vec<DMatrix<f64>> {
    let ss = state_space(model, &ParamValues::new());
    fmpy_runs_of(python, fmu, model, (&ss.inputs, &ss.states), runs)
}

/// [`fmpy_runs`] with the FMU's (inputs, outputs) named.
fn fmpy_runs_of(
    python: &str,
    fmu: &Path,
    model: &str,
    (inputs, outputs): (&[String], &[String]),
    runs: &[Run],
) -> Vec<DMatrix<f64>> {
    let time: Vec<f64> = (0..STEPS).map(|k| k as f64 * H).collect();
    let spec = json!({
        "fmu": fmu,
        "inputs": inputs,
        "outputs": outputs,
        "runs": runs.iter().map(|r| json!({
            "type": r.kind,
            "time": time,
            "u": r.u,
            "interval": H,
            "rtol": rtol(r),
            // A varying input is given as steps (see the driver) to Model Exchange, where
            // FMPy would otherwise change it between the integrator's evaluations.
            "held": r.kind == "ModelExchange" && r.u.windows(2).any(|w| w[0] != w[1]),
            "start_values": r.overrides,
        })).collect::<Vec<_>>(),
    });
    let spec_path = fmu.with_extension("json");
    std::fs::write(&spec_path, spec.to_string()).unwrap();
    let out = Command::new(python)
        .arg(DRIVER)
        .arg(&spec_path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "FMPy failed on {model}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["problems"], json!([]), "validate_fmu on {model}");
    v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let t: Vec<f64> = serde_json::from_value(r["time"].clone()).unwrap();
            assert_eq!(t.len(), STEPS, "{model}: samples");
            for (k, tk) in t.iter().enumerate() {
                assert!(
                    (tk - k as f64 * H).abs() < 1e-9,
                    "{model}: time {k} is {tk}"
                );
            }
            let cols: Vec<Vec<f64>> = serde_json::from_value(r["y"].clone()).unwrap();
            DMatrix::from_fn(STEPS, cols.len(), |k, i| cols[i][k])
        })
        .collect()
}

/// |theirs − ours| ≤ tol · scale per output, scale its largest |ours|, floored at 1e-3 of
/// the run's largest. Returns the worst relative error and its output.
fn assert_agree(
    theirs: &DMatrix<f64>,
    ours: &DMatrix<f64>,
    names: &[String],
    what: &str,
    tol: f64,
) -> (f64, String) {
    let floor = 1e-3 * ours.amax();
    let mut worst = (0.0f64, String::new());
    for (i, name) in names.iter().enumerate() {
        let scale = ours.column(i).amax().max(floor);
        let err = (theirs.column(i) - ours.column(i)).amax() / scale;
        if err > worst.0 {
            worst = (err, name.clone());
        }
        assert!(
            err <= tol,
            "{what}: output {name} differs by {err:e} relative (tolerance {tol:e})"
        );
    }
    worst
}

/// The input whose E1 column is largest: the terrain input whose rate matters.
fn terrain_input(model: &str) -> usize {
    let sys = derivation(model)
        .linear_system(&ParamValues::new())
        .unwrap();
    (0..sys.e1.ncols())
        .max_by(|&a, &b| sys.e1.column(a).amax().total_cmp(&sys.e1.column(b).amax()))
        .unwrap()
}

/// The first parameter whose unit is `N/m` and a value 1.5 times its default.
fn stiffness(model: &str) -> ParamValues {
    let der = derivation(model);
    let p = der.model.params.iter().find(|p| p.unit == "N/m").unwrap();
    ParamValues::from([(p.name.clone(), 1.5 * p.value)])
}

fn check_model(python: &str, model: &str, version: &str) {
    let fmu = shared_fmu(model, version);
    let ss = state_space(model, &ParamValues::new());
    let m = ss.b.ncols();
    let j = terrain_input(model);
    let signal = |f: &dyn Fn(f64) -> f64| {
        let mut u = vec![0.0; STEPS * m];
        for k in 0..STEPS {
            u[k * m + j] = f(k as f64 * H);
        }
        u
    };
    let step = signal(&|_| 0.01);
    let sine = signal(&|t| 0.01 * (2.0 * std::f64::consts::PI * 3.0 * t).sin());
    let run = |kind, u: &Vec<f64>, overrides: ParamValues| Run {
        kind,
        u: u.clone(),
        overrides,
    };
    let runs = [
        run("ModelExchange", &step, ParamValues::new()),
        run("CoSimulation", &step, ParamValues::new()),
        run("ModelExchange", &sine, ParamValues::new()),
        run("CoSimulation", &sine, ParamValues::new()),
        run("CoSimulation", &step, stiffness(model)),
        run("ModelExchange", &sine, stiffness(model)),
    ];
    let results = fmpy_runs(python, &fmu, model, &runs);
    for (k, (r, theirs)) in runs.iter().zip(&results).enumerate() {
        let ours = reference(model, r);
        let tol = if r.kind == "CoSimulation" { 1e-9 } else { 1e-8 };
        let worst = assert_agree(
            theirs,
            &ours,
            &ss.states,
            &format!("{model} FMI {version} run {k} ({})", r.kind),
            tol,
        );
        eprintln!(
            "{model} FMI {version} run {k} ({}): worst relative error {:.2e} ({})",
            r.kind, worst.0, worst.1
        );
    }
    // The changed stiffness changes the response, in FMPy as in symdyn.
    let changed = (&results[4] - &results[1]).amax() / results[1].amax();
    assert!(
        changed > 1e-3,
        "{model}: the stiffness changed the step response by {changed:e}"
    );
}

/// FMPy validates and simulates each model's FMU of `version` as symdyn does.
fn fmpy_checks_the_fmus(version: &str) {
    let python = interpreter();
    if !fmpy_present(&python) {
        return;
    }
    for model in MODELS {
        check_model(&python, model, version);
    }
}

// One test per FMI version, so that the two, the longest of the exports, run side by side.
#[test]
fn fmpy_validates_and_simulates_the_fmi2_fmus_as_symdyn_does() {
    fmpy_checks_the_fmus("2");
}

#[test]
fn fmpy_validates_and_simulates_the_fmi3_fmus_as_symdyn_does() {
    fmpy_checks_the_fmus("3");
}

/// Base motion (issue 23): the pendulum on a driven base as FMI 2.0 and 3.0. The FMU's
/// inputs are the base displacement `ub` and its rate `der(ub)`, both set by FMPy (a sine
/// and its derivative, sampled and held); the outputs y = C x + D u + D1 u̇ agree with
/// symdyn's state space under the same hold: Co-Simulation (its exact zero-order hold) to
/// 1e-9, Model Exchange (CVode, rtol 1e-11) to 1e-9 too. The run without the rate input differs
/// (the rate reaches the outputs).
#[test]
fn a_base_motion_fmu_reads_the_input_rates() {
    let python = interpreter();
    if !fmpy_present(&python) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let model = "tests/fixtures/base_motion/pendulum_cart.sdm";
    let ss = model_dsl::derive_file(Path::new(model))
        .unwrap()
        .linear_system(&ParamValues::new())
        .unwrap()
        .state_space()
        .unwrap();
    assert!(ss.d1.amax() > 0.0, "D1 ≠ 0");
    let n = ss.a.nrows();
    let w = 2.0 * std::f64::consts::PI * 3.0;
    let samples =
        |f: &dyn Fn(f64) -> f64| -> Vec<f64> { (0..STEPS).map(|k| f(k as f64 * H)).collect() };
    let (u, ud) = (
        samples(&|t| 0.01 * (w * t).sin()),
        samples(&|t| 0.01 * w * (w * t).cos()),
    );
    let inputs = vec!["ub".to_string(), "der(ub)".to_string()];
    let fmu_u: Vec<f64> = u.iter().zip(&ud).flat_map(|(a, b)| [*a, *b]).collect();
    let without_rate: Vec<f64> = u.iter().flat_map(|a| [*a, 0.0]).collect();
    // x_{k+1} = Φ x_k + Γ u_k, y_k = C x_k + D u_k + D1 u̇_k (held: Γ = g0 + g1); in
    // Co-Simulation y_k is recorded with the inputs of step k − 1.
    let disc = Discretization::new(&ss.a, &ss.b, H);
    let gamma = &disc.g0 + &disc.g1;
    let reference = |co_simulation: bool| {
        let mut x = DVector::zeros(n);
        let mut y = DMatrix::zeros(STEPS, n);
        for k in 0..STEPS {
            let j = if co_simulation {
                k.saturating_sub(1)
            } else {
                k
            };
            let yk = &ss.c * &x + &ss.d * u[j] + &ss.d1 * ud[j];
            y.row_mut(k).copy_from(&yk.transpose());
            x = &disc.phi * &x + &gamma * u[k];
        }
        y
    };
    for version in ["2", "3"] {
        let fmu = dir.path().join(format!("pendulum_cart-{version}.fmu"));
        let status = Command::new(env!("CARGO_BIN_EXE_symdyn"))
            .args(["fmu", model, "--fmi-version", version, "--out"])
            .arg(&fmu)
            .status()
            .unwrap();
        assert!(
            status.success(),
            "symdyn fmu {model} --fmi-version {version}"
        );
        let run = |kind, u: &Vec<f64>| Run {
            kind,
            u: u.clone(),
            overrides: ParamValues::new(),
        };
        let runs = [
            run("ModelExchange", &fmu_u),
            run("CoSimulation", &fmu_u),
            run("CoSimulation", &without_rate),
        ];
        let results = fmpy_runs_of(&python, &fmu, model, (&inputs, &ss.states), &runs);
        for (k, (r, theirs)) in runs.iter().zip(&results).take(2).enumerate() {
            let co = r.kind == "CoSimulation";
            let what = format!("pendulum_cart FMI {version} run {k} ({})", r.kind);
            let tol = 1e-9;
            let worst = assert_agree(theirs, &reference(co), &ss.states, &what, tol);
            eprintln!("{what}: worst relative error {:.2e} ({})", worst.0, worst.1);
        }
        let rate_effect = (&results[2] - &results[1]).amax() / results[1].amax();
        assert!(
            rate_effect > 1e-2,
            "der(ub) changed the outputs by {rate_effect:e}"
        );
    }
}

#[test]
fn the_fmu_is_the_same_bytes_each_time() {
    let dir = tempfile::tempdir().unwrap();
    // Two builds: the shared one (its own process, its own scratch folder) and this one.
    let (a, b) = (shared_fmu("quarter_car", "2"), dir.path().join("b.fmu"));
    build_fmu_version("quarter_car", &b, "2");
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
}

#[test]
fn a_missing_compiler_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(["fmu", "models/quarter_car.sdm", "--out"])
        .arg(dir.path().join("q.fmu"))
        .env("RUSTC", "/nonexistent/rustc")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no Rust compiler") && err.contains("/nonexistent/rustc"),
        "{err}"
    );
    assert!(!dir.path().join("q.fmu").exists());
}

/// Values that leave the planter without a finite state space (issue 19; `derive` refuses
/// them: a body mass of 1e-320 makes M⁻¹K infinite, a tyre stiffness of 1e308 overflows
/// K): fmi2SetReal returns fmi2Error through FMPy, logs through FMPy's logger a message
/// that names the parameter, and keeps the old value, so the derivatives stay finite; a
/// normal value is still set.
#[test]
fn fmpy_sees_parameters_without_a_finite_result_refused_and_named() {
    let python = interpreter();
    if !fmpy_present(&python) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let fmu = shared_fmu("shallot_planter", "2");
    let values = [("m1", 1e-320), ("kwf", 1e308), ("kwf", 36e3)];
    let spec = json!({ "fmu": fmu, "values": values });
    let spec_path = dir.path().join("refusals.json");
    std::fs::write(&spec_path, spec.to_string()).unwrap();
    let out = Command::new(&python)
        .arg("tests/support/fmpy_refusals.py")
        .arg(&spec_path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "FMPy failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let runs = v.as_array().unwrap();
    for (run, (name, value)) in runs.iter().zip(values) {
        let log = run["log"].to_string();
        let finite = run["derivatives"]
            .as_array()
            .is_some_and(|d| d.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)));
        assert!(
            finite,
            "{name} = {value:e}: derivatives {}",
            run["derivatives"]
        );
        if value == 36e3 {
            assert_eq!(run["status"], 0, "{name} = {value:e}: {log}");
            assert_eq!(run["value"], 36e3);
            continue;
        }
        assert_eq!(run["status"], 3, "{name} = {value:e}: fmi2Error");
        let refused = format!("fmi2SetReal: {name} = {value:?} is refused");
        assert!(
            log.contains(&refused) && log.contains("is not finite"),
            "{name} = {value:e}: {log}"
        );
        assert_ne!(run["value"], value, "{name} is kept");
    }
}

/// Issue 20, point 3: an FMU built with `--equilibrium` solves q* again when a parameter is
/// set through FMI (here after initialization, in event mode, a tunable change). FMPy
/// validates it (the parameters holding q* are calculatedParameters); setting th0 = 0.7
/// moves q* to `symdyn derive --equilibrium --params`'s there (1e-9), the derivatives
/// at a state x are that derive's A·x and the directional derivatives its A (1e-9
/// relative); setting a q* parameter, or values
/// that Newton's method cannot start from (k1 = 0: no restoring force on x at q = 0), is fmi2Error with a log line
/// that says why, and q* stays.
#[test]
fn an_equilibrium_fmu_solves_q_star_again_when_a_parameter_is_set() {
    let python = interpreter();
    if !fmpy_present(&python) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let model = "hanging_carrier";
    let fmu = dir.path().join(format!("{model}.fmu"));
    let source = crate::support::export::operating_point_model(model);
    let status = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(["fmu", &source, "--equilibrium", "--out"])
        .arg(&fmu)
        .status()
        .unwrap();
    assert!(status.success(), "symdyn fmu --equilibrium {model}");
    let changed = equilibrium_json(dir.path(), model, None, Some(("th0", 0.7)));
    let base = equilibrium_json(dir.path(), model, None, None);
    let point = changed.operating_point.clone().unwrap();
    let held: Vec<String> = point.keys().map(|c| format!("{c}_eq")).collect();
    let x = [1e-3, 2e-2, -5e-3, 0.1];
    let runs = json!([[["th0", 0.7]], [["x_eq", 0.1]], [["k1", 0.0], ["k3", 1e5]],]);
    let spec = json!({ "fmu": fmu, "held": held, "x": x, "runs": runs });
    let spec_path = dir.path().join("equilibrium.json");
    std::fs::write(&spec_path, spec.to_string()).unwrap();
    let out = Command::new(&python)
        .arg("tests/support/fmpy_equilibrium.py")
        .arg(&spec_path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "FMPy failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["problems"], json!([]), "validate_fmu");
    let runs = v["runs"].as_array().unwrap();
    let numbers = |v: &Value| -> Vec<f64> { serde_json::from_value(v.clone()).unwrap() };
    let q_base: Vec<f64> = base
        .operating_point
        .clone()
        .unwrap()
        .values()
        .copied()
        .collect();

    // th0 = 0.7: q* and ẋ = A x there.
    let th0 = &runs[0];
    assert_eq!(th0["statuses"], json!([0]), "{}", th0["log"]);
    for ((h, theirs), ours) in held.iter().zip(numbers(&th0["held"])).zip(point.values()) {
        assert!(
            (theirs - ours).abs() <= 1e-9 * ours.abs(),
            "{h} = {theirs} in the FMU, {ours} in symdyn"
        );
    }
    let a = DMatrix::from_fn(4, 4, |i, j| changed.state_space.a[i][j]);
    let want = &a * DVector::from_column_slice(&x);
    let got = DVector::from_vec(numbers(&th0["derivatives"]));
    let d = (&got - &want).amax();
    assert!(
        d <= 1e-9 * want.amax(),
        "ẋ = {got} in the FMU, A x = {want}"
    );
    // The directional derivatives are that A too: at the q* solved again.
    let rows: Vec<Vec<f64>> = serde_json::from_value(th0["jacobian"].clone()).unwrap();
    let jac = DMatrix::from_fn(4, 4, |i, j| rows[i][j]);
    let off = (&jac - &a).amax();
    assert!(
        off <= 1e-9 * a.amax(),
        "directional derivatives {jac} in the FMU, A = {a}"
    );
    let old = DMatrix::from_fn(4, 4, |i, j| base.state_space.a[i][j]);
    let moved = (&old * DVector::from_column_slice(&x) - &want).amax();
    assert!(moved > 1e3 * d, "the old q*'s A gives other derivatives");

    // A q* parameter is calculated.
    let set_q = &runs[1];
    assert_eq!(set_q["statuses"], json!([3]));
    let log = set_q["log"].to_string();
    assert!(
        log.contains("x_eq is the static equilibrium q* of `x`") && log.contains("cannot be set"),
        "{log}"
    );
    assert_eq!(numbers(&set_q["held"]), numbers(&set_q["before"]));

    // k1 = 0 leaves x no restoring force at q = 0, where Newton's method starts (as
    // symdyn's does): refused, the old values kept; k3 = 1e5 is then set, and moves x*.
    let none = &runs[2];
    assert_eq!(none["statuses"], json!([3, 0]), "{}", none["log"]);
    let log = none["log"].to_string();
    assert!(
        log.contains("fmi2SetReal: k1 = 0.0 is refused: no static equilibrium")
            && log.contains("the stiffness K is singular at x = 0.000000e0")
            && log.contains("coordinate `x` has no restoring force there"),
        "{log}"
    );
    let ix = held.iter().position(|h| h == "x_eq").unwrap();
    let kept = numbers(&none["held"]);
    assert!(
        kept[ix] > q_base[ix],
        "k3 = 1e5 lowers the carrier: {kept:?}"
    );
    assert!(
        none["derivatives"].as_array().is_some(),
        "the refused value leaves a model"
    );
}

/// `symdyn derive models/MODEL.sdm --format json [--params FILE]`'s state space, the
/// parameter file (`NAME = value`) written into `dir` when `change` is given.
fn derive_state_space(dir: &Path, model: &str, change: Option<(&str, f64)>) -> DMatrix<f64> {
    let mut args = vec![
        "derive".to_string(),
        format!("models/{model}.sdm"),
        "--format".to_string(),
        "json".to_string(),
    ];
    if let Some((name, value)) = change {
        let file = dir.join(format!("{model}-{name}.toml"));
        std::fs::write(&file, format!("{name} = {value:?}\n")).unwrap();
        args.extend(["--params".to_string(), file.display().to_string()]);
    }
    let out = crate::support::cli::symdyn_ok(&args);
    let json: model_dsl::output::DeriveJson = serde_json::from_slice(&out.stdout).unwrap();
    let ss = &json.state_space;
    // [A B ; C D]: the unknowns [ẋ ; y] by the knowns [x ; u].
    let (n, m) = (ss.a.len(), ss.b.first().map_or(0, Vec::len));
    DMatrix::from_fn(2 * n, n + m, |i, j| match (i < n, j < n) {
        (true, true) => ss.a[i][j],
        (true, false) => ss.b[i][j - n],
        (false, true) => ss.c[i - n][j],
        (false, false) => ss.d[i - n][j - n],
    })
}

/// The largest |theirs − ours| relative to ours' largest entry.
fn matrix_error(theirs: &Value, ours: &DMatrix<f64>) -> f64 {
    let rows: Vec<Vec<f64>> = serde_json::from_value(theirs.clone()).unwrap();
    assert_eq!(rows.len(), ours.nrows(), "rows");
    let theirs = DMatrix::from_fn(ours.nrows(), ours.ncols(), |i, j| rows[i][j]);
    (theirs - ours).amax() / ours.amax()
}

/// Point 2 and 3 of issue 22, through FMPy, for the quarter car and the planter as FMI 2.0
/// and 3.0 FMUs: the directional derivatives of [ẋ ; y] by [x ; u] (one unit seed per
/// known) are `derive --format json`'s [A B ; C D] = J to 1e-12 in both interfaces, FMI
/// 3.0's adjoint derivatives Jᵀ (one unit seed per unknown); the stiffness set to 1.5 times its value through FMI
/// after initialization gives `derive --params`'s matrices there (and they differ from the
/// first); an FMU state taken after 10 Co-Simulation steps replays the next 20 steps bit
/// for bit, set directly and after serialization, freeing and deserialization.
#[test]
fn fmpy_gets_exact_derivatives_and_round_trips_the_fmu_state() {
    let python = interpreter();
    if !fmpy_present(&python) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for model in MODELS {
        let ss = state_space(model, &ParamValues::new());
        let base = derive_state_space(dir.path(), model, None);
        let change = stiffness(model).into_iter().next().unwrap();
        let changed = derive_state_space(dir.path(), model, Some((&change.0, change.1)));
        assert!(
            (&changed - &base).amax() > 1e-6 * base.amax(),
            "{model}: {change:?} changes A"
        );
        for version in ["2", "3"] {
            let fmu = shared_fmu(model, version);
            let spec = json!({
                "fmu": fmu,
                "states": ss.states,
                "inputs": ss.inputs,
                "change": [change.0, change.1],
            });
            let spec_path = dir.path().join(format!("{model}-{version}.json"));
            std::fs::write(&spec_path, spec.to_string()).unwrap();
            let out = Command::new(&python)
                .arg("tests/support/fmpy_fmi.py")
                .arg(&spec_path)
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "FMPy failed on {model} FMI {version}:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let v: Value = serde_json::from_slice(&out.stdout).unwrap();
            let what = format!("{model} FMI {version}");
            assert_eq!(v["problems"], json!([]), "validate_fmu on {what}");
            assert_eq!(v["version"], if version == "2" { "2.0" } else { "3.0" });
            for kind in ["ModelExchange", "CoSimulation"] {
                let run = &v[kind];
                let err = matrix_error(&run["jacobian"], &base);
                assert!(
                    err <= 1e-12,
                    "{what} {kind}: directional derivatives {err:e} off"
                );
                let err = matrix_error(&run["changed"], &changed);
                assert!(err <= 1e-12, "{what} {kind}: after {change:?}: {err:e} off");
                if version == "3" {
                    // Row i is Jᵀ eᵢ: J's row i.
                    let err = matrix_error(&run["adjoint"], &base);
                    assert!(
                        err <= 1e-12,
                        "{what} {kind}: adjoint derivatives {err:e} off"
                    );
                }
                eprintln!("{what} {kind}: directional derivatives exact to 1e-12");
            }
            let state = &v["CoSimulation"]["state"];
            assert_eq!(state["replayed"], state["straight"], "{what}: SetFMUState");
            assert_eq!(
                state["deserialized"], state["straight"],
                "{what}: serialized"
            );
            assert!(state["bytes"].as_u64().unwrap() > 0);
        }
    }
}
