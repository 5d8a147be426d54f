//! `symdyn sweep --shard K/N` and `symdyn sweep merge` (issue 24, goal 5): a sweep run
//! whole and in shards, merged, gives the same files byte for byte (sweep.csv, every
//! figure, the marker with their hashes); shards of different sweeps, a shard twice, a
//! missing shard and an edited shard are refused, located, exit code 1.

use crate::support::cli::{symdyn, symdyn_ok};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const MODEL: &str = "tests/fixtures/sweep_oscillator.sdm";
const MC: &str = "tests/fixtures/sweep_oscillator.mc.toml";
const GRID: &str = "tests/fixtures/sweep_oscillator.grid.toml";

/// Every file under `dir` (relative path → bytes).
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_path_buf();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn sweep(model: &str, spec: &str, shard: Option<&str>, out: &Path) {
    let mut args: Vec<String> = ["sweep", model, "--spec", spec, "-q", "--out"]
        .map(String::from)
        .to_vec();
    args.push(out.display().to_string());
    if let Some(s) = shard {
        args.extend(["--shard".to_string(), s.to_string()]);
    }
    symdyn_ok(&args);
}

fn merge(dirs: &[&Path], out: &Path) -> std::process::Output {
    let mut args: Vec<String> = vec!["sweep".into(), "merge".into()];
    args.extend(dirs.iter().map(|d| d.display().to_string()));
    args.extend(["--out".to_string(), out.display().to_string(), "-q".into()]);
    symdyn(&args)
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Whole and in 3 shards (given out of order), Monte Carlo with failing samples, a set
/// label with a quote, a comma and a line break, FRF peaks and a pulse; and a grid in 4
/// shards (one of them of a single sample): the merge is the whole run, byte for byte.
#[test]
fn shards_merged_are_the_whole_run_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    for (spec, n) in [(MC, 3), (GRID, 4)] {
        let whole = dir.path().join("whole");
        sweep(MODEL, spec, None, &whole);
        let shards: Vec<PathBuf> = (1..=n)
            .map(|k| {
                let d = dir.path().join(format!("shard{k}"));
                sweep(MODEL, spec, Some(&format!("{k}/{n}")), &d);
                d
            })
            .collect();
        let mut order: Vec<&Path> = shards.iter().map(PathBuf::as_path).collect();
        order.reverse();
        let merged = dir.path().join("merged");
        let out = merge(&order, &merged);
        assert!(out.status.success(), "{}", stderr(&out));
        let (a, b) = (files(&whole), files(&merged));
        assert!(a.len() >= 4, "{:?}", a.keys());
        assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
        for (k, v) in &a {
            assert!(v == &b[k], "{spec}: {} differs", k.display());
        }
        // A shard's rows are the whole run's rows of its samples.
        let csv = String::from_utf8(a[Path::new("sweep.csv")].clone()).unwrap();
        let part = std::fs::read_to_string(shards[1].join("sweep.csv")).unwrap();
        let body = part.split_once('\n').unwrap().1;
        assert!(!body.is_empty() && csv.contains(body), "{part}");
        for d in shards.iter().chain([&whole, &merged]) {
            std::fs::remove_dir_all(d).unwrap();
        }
    }
}

/// The refusals: each names the shard's file and the key or line, exit code 1; a bad
/// `--shard` is a usage error (exit code 2); `--out` onto a shard is refused.
#[test]
fn merging_shards_of_different_sweeps_or_not_all_of_them_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    for k in 1..=3 {
        sweep(MODEL, MC, Some(&format!("{k}/3")), &d(&format!("s{k}")));
    }
    let (s1, s2, s3) = (d("s1"), d("s2"), d("s3"));
    let refused = |dirs: &[&Path], wants: &[&str]| {
        let out = merge(dirs, &d("merged"));
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        let e = stderr(&out);
        assert!(e.starts_with("error: "), "{e}");
        for w in wants {
            assert!(e.contains(w), "wants {w:?} in:\n{e}");
        }
        assert!(!d("merged").exists());
    };
    refused(&[&s1, &s3], &["shard 2 of 3 missing", "--shard K/3"]);
    refused(
        &[&s1, &s2, &s2, &s3],
        &["shard 2/3 is also", "s2/shard.toml:2:9", "shard = 2", "^"],
    );
    // Another spec (another seed): its hash differs, located at the key.
    let spec = d("seed.toml");
    let text = std::fs::read_to_string(MC).unwrap();
    std::fs::write(&spec, text.replace("seed = 3", "seed = 4")).unwrap();
    sweep(MODEL, spec.to_str().unwrap(), Some("2/3"), &d("other_spec"));
    refused(
        &[&s1, &d("other_spec"), &s3],
        &[
            "the spec (or its study file) differs",
            "other_spec/shard.toml:9:",
        ],
    );
    // Another model (one comment more).
    let model = d("model.sdm");
    let text = std::fs::read_to_string(MODEL).unwrap();
    std::fs::write(&model, format!("// changed\n{text}")).unwrap();
    sweep(model.to_str().unwrap(), MC, Some("3/3"), &d("other_model"));
    refused(
        &[&s1, &s2, &d("other_model")],
        &["the model file differs", "other_model/shard.toml:8:"],
    );
    // Another N.
    sweep(MODEL, MC, Some("2/4"), &d("quarter"));
    refused(
        &[&s1, &d("quarter"), &s3],
        &["the number of shards differs"],
    );
    // A whole run is not a shard.
    sweep(MODEL, MC, None, &d("whole"));
    refused(&[&d("whole")], &["not a shard of a sweep (no shard.toml)"]);
    // An edited shard: a row removed, a row's number changed, the record broken.
    let csv = s3.join("sweep.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    std::fs::write(&csv, lines[..lines.len() - 1].concat()).unwrap();
    refused(
        &[&s1, &s2, &s3],
        &["rows, but shard 3/3 has", "s3/sweep.csv:1:1"],
    );
    std::fs::write(&csv, text.replacen("\n14,", "\n41,", 1)).unwrap();
    refused(
        &[&s1, &s2, &s3],
        &["not row 14 of the sweep", "s3/sweep.csv:"],
    );
    std::fs::write(&csv, &text).unwrap();
    let record = s3.join("shard.toml");
    let good = std::fs::read_to_string(&record).unwrap();
    std::fs::write(
        &record,
        good.replace("first_sample = 13", "first_sample = 12"),
    )
    .unwrap();
    refused(
        &[&s1, &s2, &s3],
        &["are not shard 3/3 of 20 samples", "s3/shard.toml:4:"],
    );
    std::fs::write(&record, good.replace("shards = 3", "shards = \"3\"")).unwrap();
    refused(
        &[&s1, &s2, &s3],
        &["not a shard record", "s3/shard.toml:3:"],
    );
    std::fs::write(&record, &good).unwrap();
    // The restored shards merge; not onto one of them.
    let out = merge(&[&s1, &s2, &s3], &s2);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("refusing to replace an input"),
        "{}",
        stderr(&out)
    );
    assert!(merge(&[&s1, &s2, &s3], &d("merged")).status.success());
    for bad in ["0/3", "4/3", "x"] {
        let out = symdyn(&["sweep", MODEL, "--spec", MC, "--shard", bad, "--out", "x"]);
        assert_eq!(out.status.code(), Some(2), "{bad}: {}", stderr(&out));
        assert!(stderr(&out).contains("is not K/N"), "{}", stderr(&out));
    }
}
