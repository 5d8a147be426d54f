//! The derive JSON is one schema (`model_dsl::output::DeriveJson`): what `symdyn derive
//! --format json` writes is what `symdyn analyze` reads, and the analysis of the JSON is
//! the analysis of the model file.

use model_dsl::InputKind;
use model_dsl::output::DeriveJson;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn symdyn(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    out
}

/// summary.json without its timings (they differ run to run).
fn summary(dir: &Path) -> Value {
    let mut v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("timings_ms");
    v
}

#[test]
fn analyze_of_the_derive_json_is_analyze_of_the_model_file() {
    let dir = tempfile::tempdir().unwrap();
    let derived = symdyn(&["derive", "models/shallot_planter.sdm", "--format", "json"]);
    assert!(derived.status.success());
    let json_path = dir.path().join("shallot_planter.json");
    std::fs::write(&json_path, &derived.stdout).unwrap();

    // The schema type reads it, and it states what readers used to guess.
    let json: DeriveJson = serde_json::from_slice(&derived.stdout).unwrap();
    let kinds = json.input_kinds();
    assert_eq!(kinds.len(), 10);
    assert!(kinds[..9].iter().all(|k| *k == InputKind::Displacement));
    assert_eq!(kinds[9], InputKind::Force);
    assert_eq!(json.model.inputs[9].unit, "N*m");
    assert_eq!(
        json.coordinate_units(),
        ["m", "rad", "rad", "m", "rad", "rad", "m", "rad"]
    );

    let (from_json, from_sdm) = (dir.path().join("a"), dir.path().join("b"));
    let study = "models/shallot_planter.study.toml";
    let a = symdyn(&[
        "analyze",
        "--quiet",
        json_path.to_str().unwrap(),
        "--study",
        study,
        "--out",
        from_json.to_str().unwrap(),
    ]);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let b = symdyn(&[
        "analyze",
        "--quiet",
        "models/shallot_planter.sdm",
        "--out",
        from_sdm.to_str().unwrap(),
    ]);
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));

    let (a, b) = (summary(&from_json), summary(&from_sdm));
    let eig = a["eigenvalues"].as_array().unwrap();
    assert_eq!(eig.len(), 16);
    // The numbers round-trip exactly through the JSON, so the eigenvalues are equal.
    assert_eq!(a["eigenvalues"], b["eigenvalues"]);
    for (l, d) in eig.iter().zip(json.eigenvalues.as_ref().unwrap()) {
        assert_eq!(
            (l["re"].as_f64(), l["im"].as_f64()),
            (Some(d.re), Some(d.im))
        );
    }
    // And so is everything else the analysis reports.
    assert_eq!(a, b);
}

#[test]
fn a_json_without_the_declarations_is_an_error_that_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let derived = symdyn(&["derive", "models/quarter_car.sdm", "--format", "json"]);
    let mut v: Value = serde_json::from_slice(&derived.stdout).unwrap();
    v.as_object_mut().unwrap().remove("model");
    let path = dir.path().join("qc.json");
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    let out = dir.path().join("out");
    let r = symdyn(&[
        "analyze",
        "--quiet",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("missing field `model`"), "{err}");
    assert!(!out.exists());
}

/// `derive --format html` writes the review page (its contents are checked in
/// model-dsl's printers tests): one document, every entry anchored.
#[test]
fn derive_writes_the_review_page() {
    let o = symdyn(&["derive", "models/shallot_planter.sdm", "--format", "html"]);
    assert!(o.status.success());
    let page = String::from_utf8(o.stdout).unwrap();
    assert!(page.starts_with("<!DOCTYPE html>\n") && page.ends_with("</html>\n"));
    assert!(page.contains("<tr id=\"K-z1-phi1\">"));
    assert!(page.contains("<a href=\"#L163\">models/shallot_planter.sdm:163</a>"));
}
