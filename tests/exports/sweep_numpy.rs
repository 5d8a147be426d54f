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

/// Issue 23: a sample of a base-motion model carries its E2 (`E2` key); a model without
/// base motion has no `E2` key, its samples as before.
#[test]
fn the_export_carries_e2_only_with_base_motion() {
    let dir = tempfile::tempdir().unwrap();
    let spec_path = dir.path().join("shear.sweep.toml");
    std::fs::write(
        &spec_path,
        "design = \"grid\"\n[[parameter]]\nname = \"k1\"\ndistribution = \"list\"\n\
         values = [2.5e8, 3.0e8]\n[frf]\ninputs = [\"xg\"]\noutputs = [\"FLOOR3\"]\n\
         f_min = 0.5\nf_max = 20.0\npoints = 50\n",
    )
    .unwrap();
    for (model, floor3, with_e2) in [
        ("shear_relative", "y3", true),
        ("shear_absolute", "x3", false),
    ] {
        let text = std::fs::read_to_string(&spec_path)
            .unwrap()
            .replace("FLOOR3", floor3);
        let spec_file = dir.path().join(format!("{model}.sweep.toml"));
        std::fs::write(&spec_file, text).unwrap();
        let path = format!("tests/fixtures/base_motion/{model}.sdm");
        let loaded = symdyn::load(Path::new(&path), None).unwrap();
        let ps = loaded.derivation.parametric();
        let spec = read_spec(&spec_file).unwrap();
        let list = samples(&spec, 2);
        let plan = Plan::new(&spec, &ps);
        let json = export::samples_json(&ps, &plan, &list).unwrap();
        let sample = &json["samples"][0];
        assert_eq!(sample.get("E2").is_some(), with_e2, "{model}: {sample}");
        if with_e2 {
            // E2 = −M·1: −m1, −m2, −m3 for the one input.
            let e2: Vec<Vec<f64>> = serde_json::from_value(sample["E2"].clone()).unwrap();
            assert_eq!(e2, vec![vec![-2.0e5], vec![-1.8e5], vec![-1.5e5]]);
        }
        let keys: Vec<&String> = sample.as_object().unwrap().keys().collect();
        let mut want = vec!["C", "E0", "E1", "K", "M", "eigenvalues", "peaks"];
        if with_e2 {
            want.insert(3, "E2");
        }
        assert_eq!(keys, want, "{model}");
    }
}
