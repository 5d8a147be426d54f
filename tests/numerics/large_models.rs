//! Large models (issue 11): above `DENSE_LIMIT` coordinates the derive JSON writes the
//! matrices by their nonzero entries, `symdyn analyze` reads that form back to the same
//! system, and the state space (M⁻¹ through faer's Cholesky factor above 100 coordinates)
//! equals nalgebra's dense computation to 1e-12 relative.

use crate::support::chain::chain_text;
use crate::support::cli::symdyn_ok;
use model_dsl::matrices::MatrixKind;
use model_dsl::output::{DENSE_LIMIT, DeriveJson, Format, render};
use model_dsl::{Derivation, ParamValues, canned};
use nalgebra::DMatrix;
use symdyn::analysis::study::system::System;

fn chain(n: usize) -> Derivation {
    Derivation::from_model(canned::mass_spring_damper(n)).unwrap()
}

fn json(der: &Derivation) -> (String, DeriveJson) {
    let text = render(der, &ParamValues::new(), Format::Json).unwrap();
    let doc = serde_json::from_str(&text).unwrap();
    (text, doc)
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm().max(f64::MIN_POSITIVE)
}

#[test]
fn a_small_model_keeps_the_dense_keys_only() {
    let (text, doc) = json(&chain(DENSE_LIMIT));
    assert!(!text.contains("\"sparse\""));
    assert_eq!(doc.matrices.k.numeric.len(), DENSE_LIMIT);
    assert_eq!(doc.state_space.a.len(), 2 * DENSE_LIMIT);
}

#[test]
fn a_large_model_is_written_sparse_and_read_back_to_the_same_system() {
    let n = DENSE_LIMIT + 1;
    let der = chain(n);
    let (text, doc) = json(&der);
    assert!(
        !text.contains("\"numeric\": [\n        ["),
        "no dense matrix rows"
    );
    let k = doc.matrices.k.sparse.as_ref().unwrap();
    assert_eq!((k.rows, k.cols), (n, n));
    // A chain's K is tridiagonal: 3n − 2 entries, each with its symbolic form and unit.
    assert_eq!(k.entries.len(), 3 * n - 2);
    assert_eq!(k.symbolic.as_ref().unwrap().len(), k.entries.len());
    // The canned chain is built without declared units: every unit is unknown, as the
    // dense form writes it.
    assert_eq!(k.units.as_ref().unwrap(), &vec![None; k.entries.len()]);
    assert!(doc.matrices.k.symbolic.is_none() && doc.matrices.k.units.is_none());

    let sys = der.linear_system(&ParamValues::new()).unwrap();
    let back = doc.linear_system().unwrap();
    for kind in MatrixKind::ALL {
        assert_eq!(back.matrix(kind), sys.matrix(kind), "{kind:?}");
    }
    let ss = sys.state_space().unwrap();
    let sparse = doc.state_space.sparse.as_ref().unwrap();
    let mut a = DMatrix::zeros(sparse.a.rows, sparse.a.cols);
    for &(i, j, v) in &sparse.a.entries {
        a[(i, j)] = v;
    }
    assert_eq!(a, ss.a);
    assert!(doc.state_space.a.is_empty());
    // analyze reads it: the same system as from the model itself.
    let from_json = System::from_derive_json(&doc, "chain").unwrap();
    assert_eq!(from_json.ss.a, ss.a);
}

#[test]
fn a_sparse_entry_outside_its_shape_is_an_error() {
    let (_, mut doc) = json(&chain(DENSE_LIMIT + 1));
    doc.matrices.m.sparse.as_mut().unwrap().entries[0].0 = 500;
    assert_eq!(
        doc.linear_system().unwrap_err().to_string(),
        "`matrices.M.sparse` has an entry at (500, 0), outside its 101×101"
    );
    let (_, mut doc) = json(&chain(DENSE_LIMIT + 1));
    doc.matrices.c.sparse.as_mut().unwrap().rows = 3;
    assert!(doc.linear_system().is_err());
}

#[test]
fn the_faer_state_space_equals_the_dense_nalgebra_one() {
    // 150 coordinates: M⁻¹ through faer. The reference: nalgebra's Cholesky solve.
    let sys = chain(150).linear_system(&ParamValues::new()).unwrap();
    let ss = sys.state_space().unwrap();
    let chol = sys.m.clone().cholesky().unwrap();
    let n = 150;
    let minv_k = chol.solve(&sys.k);
    let minv_c = chol.solve(&sys.c);
    let minv_e1 = chol.solve(&sys.e1);
    let minv_e0 = chol.solve(&(&sys.e0 - &sys.c * &minv_e1));
    assert!(rel(&ss.a.view((n, 0), (n, n)).into(), &(-minv_k)) < 1e-12);
    assert!(rel(&ss.a.view((n, n), (n, n)).into(), &(-minv_c)) < 1e-12);
    assert!(rel(&ss.b.view((n, 0), (n, 1)).into(), &minv_e0) < 1e-12);
}

/// Above 200 states the eigenvalues come from faer, whose blocked reductions sum in an
/// order set by its task count: that count is fixed, so the derive JSON is the same bytes
/// whatever the number of threads (here 1 and 3).
#[test]
fn a_large_derivation_is_the_same_bytes_on_any_number_of_threads() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("chain.sdm");
    std::fs::write(&model, chain_text(150)).unwrap();
    let derive = |threads: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_symdyn"))
            .args(["derive", "--format", "json"])
            .arg(&model)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    };
    let one = derive("1");
    assert!(String::from_utf8_lossy(&one).contains("\"sparse\""));
    assert!(
        one == derive("3"),
        "the JSON differs between 1 and 3 threads"
    );
}

/// Runs `symdyn derive` on `model` with `args`; the output, checked for success.
fn derive_cli(model: &std::path::Path, args: &[&str]) -> String {
    let mut all: Vec<&std::ffi::OsStr> = vec!["derive".as_ref(), model.as_os_str()];
    all.extend(args.iter().map(std::ffi::OsStr::new));
    String::from_utf8(symdyn_ok(&all).stdout).unwrap()
}

/// Above `EIGENVALUE_LIMIT` states `derive` omits the eigenvalues and says so in every
/// format; `--eigenvalues` gives them, equal to the state space's own.
#[test]
fn derive_omits_the_eigenvalues_of_a_300_mass_chain_unless_asked() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("chain.sdm");
    std::fs::write(&model, chain_text(300)).unwrap();

    let doc: DeriveJson = serde_json::from_str(&derive_cli(&model, &["--format", "json"])).unwrap();
    assert_eq!(doc.eigenvalues, None);
    let why = doc.eigenvalues_omitted.unwrap();
    assert!(
        why.contains("600 states") && why.contains("`symdyn derive --eigenvalues`"),
        "{why}"
    );
    let raw: serde_json::Value =
        serde_json::from_str(&derive_cli(&model, &["--format", "json"])).unwrap();
    assert!(raw["eigenvalues"].is_null(), "written as null");
    for format in ["text", "markdown", "latex"] {
        let out = derive_cli(&model, &["--format", format]);
        assert_eq!(out.matches("omitted: 600 states").count(), 1, "{format}");
        assert!(
            !out.contains("max Re") && !out.contains("lambda_{1}"),
            "{format}"
        );
    }
}

/// `--eigenvalues` gives the 300-mass chain's 600 eigenvalues, equal to the state space's
/// own. Ignored by default: faer is unoptimized in the test profile, where this takes
/// minutes (`cargo test --release --test numerics large_models -- --ignored`).
#[test]
#[ignore]
fn derive_gives_the_eigenvalues_of_a_300_mass_chain_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("chain.sdm");
    std::fs::write(&model, chain_text(300)).unwrap();
    let forced: DeriveJson =
        serde_json::from_str(&derive_cli(&model, &["--format", "json", "--eigenvalues"])).unwrap();
    assert_eq!(forced.eigenvalues_omitted, None);
    let sys = model_dsl::derive_file(&model)
        .unwrap()
        .linear_system(&ParamValues::new())
        .unwrap();
    let reference = sys.state_space().unwrap().eigenvalues().unwrap();
    let got = forced.eigenvalues.unwrap();
    assert_eq!(got.len(), 600);
    for (g, l) in got.iter().zip(&reference) {
        assert_eq!((g.re, g.im), (l.re, l.im));
    }
    let text = derive_cli(&model, &["--eigenvalues=always"]);
    assert!(text.contains("max Re(lambda) = ") && !text.contains("omitted"));
}

/// The limit is on the states: 400 get their eigenvalues, 402 do not. Ignored by default,
/// as the test above (400 states' eigenvalues in the unoptimized test profile).
#[test]
#[ignore]
fn the_eigenvalue_limit_is_400_states() {
    use model_dsl::output::{EIGENVALUE_LIMIT, RenderOptions, render_with};
    assert_eq!(EIGENVALUE_LIMIT, 400);
    let doc = |n: usize| -> DeriveJson {
        let text = render_with(
            &chain(n),
            &ParamValues::new(),
            Format::Json,
            RenderOptions::default(),
        )
        .unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let at = doc(EIGENVALUE_LIMIT / 2);
    assert_eq!(at.eigenvalues.map(|l| l.len()), Some(EIGENVALUE_LIMIT));
    assert_eq!(at.eigenvalues_omitted, None);
    let above = doc(EIGENVALUE_LIMIT / 2 + 1);
    assert_eq!(above.eigenvalues, None);
    assert!(above.eigenvalues_omitted.unwrap().contains("402 states"));
}

/// `--eigenvalues=never` omits them for a small model too, with nothing else changed; it
/// conflicts with `--sensitivities`, which needs them.
#[test]
fn never_omits_the_eigenvalues_of_a_small_model() {
    let model = std::path::Path::new("models/quarter_car.sdm");
    let json = |args: &[&str]| -> serde_json::Value {
        serde_json::from_str(&derive_cli(model, &[&["--format", "json"], args].concat())).unwrap()
    };
    let (default, never) = (json(&[]), json(&["--eigenvalues=never"]));
    assert!(default.get("eigenvalues_omitted").is_none());
    assert_eq!(default["eigenvalues"].as_array().unwrap().len(), 4);
    assert!(never["eigenvalues"].is_null());
    assert!(
        never["eigenvalues_omitted"]
            .as_str()
            .unwrap()
            .contains("--eigenvalues=never")
    );
    let mut rest = never.as_object().unwrap().clone();
    rest.remove("eigenvalues_omitted");
    rest.insert("eigenvalues".into(), default["eigenvalues"].clone());
    assert_eq!(&rest, default.as_object().unwrap());
    assert_eq!(json(&["--eigenvalues"]), default);

    let out = std::process::Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args([
            "derive",
            "models/quarter_car.sdm",
            "--sensitivities",
            "--eigenvalues=never",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--sensitivities"));
}

/// Just above the limit (402 states) the eigenvalues are omitted by default.
#[test]
fn just_above_the_eigenvalue_limit_they_are_omitted() {
    use model_dsl::output::EIGENVALUE_LIMIT;
    assert_eq!(EIGENVALUE_LIMIT, 400);
    let (_, doc) = json(&chain(EIGENVALUE_LIMIT / 2 + 1));
    assert_eq!(doc.eigenvalues, None);
    assert!(doc.eigenvalues_omitted.unwrap().contains("402 states"));
}
