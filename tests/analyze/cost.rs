//! The study's cost estimate (`analysis::study::cost`) counts what the CSV files hold:
//! above 40 outputs only the selected ones (issue 11), so the default study of a
//! 1000-mass chain runs, while asking for every output of a long study is still refused at
//! the key's line; and the estimate is within 2× of the bytes a run writes.

use std::ffi::OsStr;
use std::path::Path;
use symdyn::analysis::study::{self, StudyFile, cost};

fn load(path: &Path) -> symdyn::analysis::study::system::System {
    symdyn::analysis::cli::load_model(path, None)
        .expect("chain model")
        .0
}

#[test]
fn the_default_study_of_a_1000_mass_chain_passes_and_all_outputs_do_not() {
    let dir = tempfile::tempdir().unwrap();
    let model = load(&crate::support::chain::write_chain(dir.path(), 1000));
    let file = StudyFile::default();
    let shown = cost::estimate(&file, &model, false);
    assert!(
        shown.csv_bytes() < 0.1 * cost::MAX_CSV_BYTES,
        "{}",
        shown.csv_bytes()
    );
    study::resolve(&file, None, &model).unwrap_or_else(|e| panic!("{e}"));
    // Every output (2000 of them) in the CSV files: about 3.7 GiB, refused.
    let every = cost::estimate(&file, &model, true);
    assert!(every.csv_bytes() > 3.0 * cost::MAX_CSV_BYTES);
    let err = study::resolve_outputs(&file, None, &model, true).unwrap_err();
    assert!(err.to_string().contains("GiB of CSV"), "{err}");
}

/// Runs `symdyn analyze` and returns (exit code, stderr).
fn analyze(model: &Path, study: &Path, out: &Path, extra: &[&str]) -> (i32, String) {
    let mut args: Vec<&OsStr> = vec![
        "analyze".as_ref(),
        model.as_os_str(),
        "--study".as_ref(),
        study.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "-q".as_ref(),
    ];
    args.extend(extra.iter().map(|a| OsStr::new(*a)));
    let o = crate::support::cli::symdyn(&args);
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_long_study_of_every_output_is_refused_at_its_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = crate::support::chain::write_chain(dir.path(), 100);
    // 200 s at 1 kHz: every one of the 200 outputs ≈ 2.3 GiB of CSV (refused); the
    // selection's at most 24 ≈ 0.3 GiB, and the series held, 0.9 GiB, are within the limits.
    let text = "speed = 1.0\nduration = 200\n";
    let file = study::parse_study(text).unwrap();
    let model = load(&path);
    assert!(study::resolve(&file, None, &model).is_ok());
    assert!(cost::estimate(&file, &model, true).csv_bytes() > 2.0 * cost::MAX_CSV_BYTES);
    let study = dir.path().join("long.toml");
    std::fs::write(&study, text).unwrap();
    let (code, err) = analyze(&path, &study, &dir.path().join("out"), &["--all-outputs"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("GiB of CSV") && err.contains("the limit is 1 GiB"),
        "{err}"
    );
    assert!(err.contains("long.toml:2:12\n"), "{err}");
}

/// The bytes of every `.csv` file in `dir`.
fn csv_bytes(dir: &Path) -> f64 {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .map(|p| std::fs::metadata(p).unwrap().len() as f64)
        .sum()
}

#[test]
fn the_estimate_is_within_two_times_of_the_bytes_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = crate::support::chain::write_chain(dir.path(), 30);
    let model = load(&path);
    let text = "duration = 2.0\n[free]\nduration = 1.0\n";
    let study = dir.path().join("short.toml");
    std::fs::write(&study, text).unwrap();
    let file = study::parse_study(text).unwrap();
    for (all, flags) in [(false, &[][..]), (true, &["--all-outputs"][..])] {
        let out = dir.path().join(format!("out_{all}"));
        let (code, err) = analyze(&path, &study, &out, flags);
        assert_eq!(code, 0, "{err}");
        let (written, estimated) = (
            csv_bytes(&out),
            cost::estimate(&file, &model, all).csv_bytes(),
        );
        let ratio = estimated / written;
        assert!(
            (0.5..=2.0).contains(&ratio),
            "all = {all}: {estimated} estimated, {written} written"
        );
    }
}

/// A wavelength too short to sample is reported about the wavelength, at its key.
#[test]
fn a_wavelength_too_short_is_located_at_the_wavelength() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("h.toml");
    std::fs::write(&study, "[harmonic]\nwavelength = 1e-300\n").unwrap();
    let (code, err) = analyze(
        Path::new("models/quarter_car.sdm"),
        &study,
        &dir.path().join("out"),
        &[],
    );
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains(
            "study: `harmonic.wavelength`: a wavelength of 1e-300 m is too short to sample"
        ),
        "{err}"
    );
    assert!(err.contains("h.toml:2:14\n"), "{err}");
}

/// A 5000-mass chain (10 000 states) is refused from its size before its dense matrices
/// are built: the estimate, the limit, and the model's size, in seconds.
#[test]
fn a_model_too_large_for_a_dense_analysis_is_refused_before_it_is_built() {
    let dir = tempfile::tempdir().unwrap();
    let model = crate::support::chain::write_chain(dir.path(), 5000);
    let study = dir.path().join("s.toml");
    std::fs::write(&study, "duration = 20.0\n").unwrap();
    let t0 = std::time::Instant::now();
    let (code, err) = analyze(&model, &study, &dir.path().join("out"), &[]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains(
            "the model has 10000 states (5000 coordinates): `analyze` would hold about \
             17.9 GiB of dense 10000 × 10000 matrices"
        ),
        "{err}"
    );
    assert!(err.contains("the limit is 2.0 GiB of memory"), "{err}");
    assert!(err.contains(&model.display().to_string()), "{err}");
    assert!(t0.elapsed().as_secs() < 60, "{:?}", t0.elapsed());
}

/// A study too long for a model that fits: refused at `duration` with the operations.
#[test]
fn a_study_too_long_for_the_model_is_refused_at_its_duration() {
    let dir = tempfile::tempdir().unwrap();
    let model = crate::support::chain::write_chain(dir.path(), 1000);
    let study = dir.path().join("long.toml");
    std::fs::write(&study, "speed = 1.0\nduration = 100\n").unwrap();
    let (code, err) = analyze(&model, &study, &dir.path().join("out"), &[]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("study: `duration`: `analyze` would take about"),
        "{err}"
    );
    assert!(
        err.contains("the limit is 2.0e12 operations (about a minute)"),
        "{err}"
    );
    assert!(err.contains("long.toml:2:12\n"), "{err}");
}

/// A derive JSON whose `state_space.A` has 3 rows of 4 is refused, naming the key.
#[test]
fn a_derive_json_state_space_of_the_wrong_shape_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out =
        crate::support::cli::symdyn_ok(&["derive", "models/quarter_car.sdm", "--format", "json"]);
    let mut doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (key, shape) in [("A", "3×4, expected 4×4"), ("D", "3×1, expected 4×1")] {
        let mut d = doc.clone();
        d["state_space"][key].as_array_mut().unwrap().pop();
        let path = dir.path().join(format!("bad_{key}.json"));
        std::fs::write(&path, serde_json::to_string(&d).unwrap()).unwrap();
        let study = dir.path().join("s.toml");
        std::fs::write(&study, "duration = 1.0\n").unwrap();
        let (code, err) = analyze(&path, &study, &dir.path().join("out"), &[]);
        assert_eq!(code, 1, "{err}");
        assert!(
            err.contains(&format!("bad_{key}.json: `state_space.{key}` is {shape}")),
            "{err}"
        );
    }
    // The document as written still reads.
    doc["state_space"]["B"][0][0] = serde_json::Value::from(0.0);
    let path = dir.path().join("good.json");
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    assert!(symdyn::analysis::study::system::System::from_json_file(&path).is_ok());
}
