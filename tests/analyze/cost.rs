//! The study's cost estimate (`analysis::study::cost`) counts what the CSV files hold:
//! above 40 outputs only the selected ones (issue 11), so the default study of a
//! 1000-mass chain runs, while asking for every output of a long study is still refused at
//! the key's line; and the estimate is within 2× of the bytes a run writes.

use std::ffi::OsStr;
use std::path::Path;
use symdyn::analysis::study::{self, StudyFile, cost};

fn load(path: &Path) -> symdyn::analysis::System {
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
