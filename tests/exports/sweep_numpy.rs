//! `symdyn sweep`'s numbers against NumPy (issue 9.6): 24 Monte Carlo samples of the
//! planter's worked example (`models/shallot_planter.sweep.toml`, FRF of zt, z1, z2 to
//! q1..q4), exported by `sweep::export` and recomputed by `tools/numpy_sweep_bench.py
//! --check-only` (A and B built in NumPy, `numpy.linalg.eigvals`, `numpy.linalg.solve` per
//! frequency, each peak refined by golden-section search between its grid neighbours):
//! eigenvalues to 1e-8 of |λ|max, peak frequencies to 1e-6, peak magnitudes to
//! 1e-9 relative. The interpreter is `SYMDYN_PYTHON` (`.ci/run`'s venv), else `python3`;
//! without NumPy the test fails under CI and is skipped (loudly) elsewhere.

use std::path::Path;
use std::process::Command;

use symdyn::sweep::spec::read_spec;
use symdyn::sweep::{SweepPlan as Plan, export, samples};

#[test]
fn numpy_recomputes_the_planter_sweep_samples() {
    let python = crate::support::export::python_interpreter();
    match Command::new(&python).args(["-c", "import numpy"]).output() {
        Err(e) => return crate::support::export::consumer_missing("Python", &e.to_string()),
        Ok(o) if !o.status.success() => {
            return crate::support::export::consumer_missing(
                "numpy",
                String::from_utf8_lossy(&o.stderr).trim(),
            );
        }
        Ok(_) => {}
    }
    let loaded = symdyn::load(Path::new("models/shallot_planter.sdm"), None).unwrap();
    let ps = loaded.derivation.parametric();
    let spec = read_spec(Path::new("models/shallot_planter.sweep.toml")).unwrap();
    let list = samples(&spec, 24);
    let plan = Plan::new(&spec, &ps);
    let json = export::samples_json(&ps, &plan, &list).unwrap();
    assert_eq!(json["samples"][0]["peaks"].as_array().unwrap().len(), 3);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("samples.json");
    std::fs::write(&file, json.to_string()).unwrap();
    let out = Command::new(&python)
        .arg("tools/numpy_sweep_bench.py")
        .arg(&file)
        .arg("--check-only")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("checked 24 samples against symdyn"),
        "{stdout}"
    );
}
