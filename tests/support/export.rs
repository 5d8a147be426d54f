//! What the export tests share: the models, symdyn's own state space and frequency
//! response (a direct complex solve, independent of the scripts), and the CI rule for a
//! missing consumer.

#![allow(dead_code)]

use model_dsl::output::{Format, render};
use model_dsl::{Derivation, ParamValues, derive_file};
use nalgebra::{Complex, DMatrix};
use std::path::{Path, PathBuf};

/// The models every export is checked on.
pub const MODELS: [&str; 2] = ["quarter_car", "shallot_planter"];

pub fn derivation(model: &str) -> Derivation {
    derive_file(Path::new(&format!("models/{model}.sdm"))).unwrap()
}

/// Writes `model`'s export in `format` to `dir/NAME.ext` and returns the path.
pub fn write_export(dir: &Path, model: &str, format: Format, ext: &str) -> PathBuf {
    let text = render(&derivation(model), &ParamValues::new(), format).unwrap();
    let path = dir.join(format!("{model}.{ext}"));
    std::fs::write(&path, text).unwrap();
    path
}

/// symdyn's state space at `overrides`.
pub fn state_space(model: &str, overrides: &ParamValues) -> model_dsl::numeric::StateSpace {
    let sys = derivation(model).linear_system(overrides).unwrap();
    sys.state_space().unwrap()
}

/// `|H(jω)|` for every output i and input j: H = C (jωI − A)⁻¹ B + D.
pub fn frf_magnitudes(ss: &model_dsl::numeric::StateSpace, w: f64) -> DMatrix<f64> {
    let c = |m: &DMatrix<f64>| m.map(|x| Complex::new(x, 0.0));
    let n = ss.a.nrows();
    let lhs = DMatrix::from_diagonal_element(n, n, Complex::new(0.0, w)) - c(&ss.a);
    let x = lhs.lu().solve(&c(&ss.b)).expect("jωI − A is regular");
    (c(&ss.c) * x + c(&ss.d)).map(|h| h.norm())
}

/// Pairs each eigenvalue of `ours` with the nearest unused one of `theirs` and checks
/// them to `tol`·max(1, max|λ|).
pub fn assert_same_eigenvalues(
    ours: &[Complex<f64>],
    theirs: &[Complex<f64>],
    tol: f64,
    what: &str,
) {
    assert_eq!(ours.len(), theirs.len(), "{what}: number of eigenvalues");
    let scale = ours.iter().map(|l| l.norm()).fold(1.0, f64::max);
    let mut unused: Vec<Complex<f64>> = theirs.to_vec();
    for l in ours {
        let (k, d) = unused
            .iter()
            .map(|t| (t - l).norm())
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            d <= tol * scale,
            "{what}: λ = {l} differs by {d:e} from {}",
            unused[k]
        );
        unused.remove(k);
    }
}

/// A consumer (Octave, Python's packages) is missing: under CI (`CI` set) that fails the
/// test, because `.ci/run` installs it; locally the test is skipped with a loud message.
pub fn consumer_missing(what: &str, why: &str) {
    assert!(
        std::env::var_os("CI").is_none(),
        "{what} not available under CI ({why}): .ci/run must install it"
    );
    eprintln!("\n!!! SKIPPED: {what} not available ({why}); this test checks nothing here !!!\n");
}

/// The Python that runs the exports: `SYMDYN_PYTHON` (`.ci/run`'s venv), else `python3`.
pub fn python_interpreter() -> String {
    std::env::var("SYMDYN_PYTHON").unwrap_or_else(|_| "python3".to_string())
}

/// A fresh, empty scratch directory `symdyn-PREFIX-NAME-PID` under the system's temporary
/// directory: a consumer runs there, so that any file it creates is seen.
pub fn scratch(prefix: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("symdyn-{prefix}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The model file at `path` printed in `format`, at its declared parameter values.
pub fn render_model(path: &str, format: Format) -> String {
    render(
        &derive_file(Path::new(path)).unwrap(),
        &ParamValues::new(),
        format,
    )
    .unwrap()
}

/// The models of issue 20 that rest away from q = 0 (`tests/fixtures/operating_point/`),
/// each with a parameter and a value of it that moves q*.
pub const EQUILIBRIUM_MODELS: [(&str, &str, f64); 3] = [
    ("hanging_carrier", "th0", 0.7),
    ("hardening_spring", "k3", 2e6),
    ("half_car", "a", 1.3),
];

/// The path of an operating-point fixture.
pub fn operating_point_model(model: &str) -> String {
    format!("tests/fixtures/operating_point/{model}.sdm")
}

/// `symdyn derive MODEL --equilibrium [--freeze F] [--params FILE] --format FORMAT`'s
/// output, the parameter file (`NAME = value`) written into `dir` when `change` is given.
pub fn derive_at_equilibrium(
    dir: &Path,
    model: &str,
    freeze: Option<&str>,
    change: Option<(&str, f64)>,
    format: &str,
) -> String {
    let mut args = vec![
        "derive".to_string(),
        operating_point_model(model),
        "--equilibrium".to_string(),
        "--format".to_string(),
        format.to_string(),
    ];
    if let Some(f) = freeze {
        args.extend(["--freeze".to_string(), f.to_string()]);
    }
    if let Some((name, value)) = change {
        let file = dir.join(format!("{model}-{name}.toml"));
        std::fs::write(&file, format!("{name} = {value:?}\n")).unwrap();
        args.extend(["--params".to_string(), file.display().to_string()]);
    }
    let out = crate::support::cli::symdyn_ok(&args);
    String::from_utf8(out.stdout).unwrap()
}

/// The derive JSON of [`derive_at_equilibrium`].
pub fn equilibrium_json(
    dir: &Path,
    model: &str,
    freeze: Option<&str>,
    change: Option<(&str, f64)>,
) -> model_dsl::output::DeriveJson {
    serde_json::from_str(&derive_at_equilibrium(dir, model, freeze, change, "json")).unwrap()
}

/// The eigenvalues of a derive JSON.
pub fn json_eigenvalues(json: &model_dsl::output::DeriveJson) -> Vec<Complex<f64>> {
    let eig = json.eigenvalues.as_ref().expect("eigenvalues");
    eig.iter().map(|l| Complex::new(l.re, l.im)).collect()
}
