//! Input files and study values (issue 8, points 5 and 6): what is not a regular file, too
//! large or not UTF-8 is refused; parameter and study files get rustc-style messages at
//! their line and column; study values that would cost more than a laptop has are refused
//! with the limit named; exit codes 0 / 1 / 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const MODEL: &str = "model m;\nparam m = 1 [kg];\nparam k = 100 [N/m];\nparam c = 2 [N*s/m];\n\
coord x [m];\ninput u [m];\nforce f [N] on x;\n\
T = 1/2*m*dot(x)^2;\nV = 1/2*k*(x - u)^2;\nD = 1/2*c*dot(x)^2;\n";

fn dir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn write(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Runs symdyn; a run that takes more than 60 s is killed and fails the test (a FIFO
/// used to block forever).
fn symdyn(args: &[&std::ffi::OsStr]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("symdyn {args:?} did not finish in 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// stderr of a run that must fail with exit code `code`, the temporary directory as DIR.
fn fails(code: i32, args: &[&std::ffi::OsStr], dir: &Path) -> String {
    let out = symdyn(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    assert!(stderr.starts_with("error:"), "{args:?}: {stderr}");
    stderr.replace(&*dir.to_string_lossy(), "DIR")
}

fn os(s: &str) -> &std::ffi::OsStr {
    s.as_ref()
}

#[cfg(unix)]
#[test]
fn a_fifo_or_a_device_is_refused_not_read() {
    let d = dir();
    let fifo = d.path().join("model.sdm");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let err = fails(1, &[os("check"), fifo.as_os_str()], d.path());
    assert_eq!(
        err,
        "error: model file `DIR/model.sdm` is a FIFO (named pipe), not a regular file; give the path of a file\n"
    );
    let err = fails(1, &[os("check"), os("/dev/zero")], d.path());
    assert!(
        err.contains("`/dev/zero` is a device, not a regular file"),
        "{err}"
    );
    let model = write(d.path(), "ok.sdm", MODEL);
    let err = fails(
        1,
        &[
            os("check"),
            model.as_os_str(),
            os("--params"),
            os("/dev/urandom"),
        ],
        d.path(),
    );
    assert!(
        err.contains("parameter file `/dev/urandom` is a device"),
        "{err}"
    );
    let json = d.path().join("derived.json");
    assert!(
        Command::new("mkfifo")
            .arg(&json)
            .status()
            .unwrap()
            .success()
    );
    let err = fails(
        1,
        &[
            os("analyze"),
            json.as_os_str(),
            os("-q"),
            os("--out"),
            d.path().join("o").as_os_str(),
        ],
        d.path(),
    );
    assert!(
        err.contains("derive JSON file `DIR/derived.json` is a FIFO"),
        "{err}"
    );
}

#[test]
fn a_model_over_16_mib_is_refused_with_the_cap_named() {
    let d = dir();
    let mut text = MODEL.to_string();
    text.push_str(&" ".repeat(16 * 1024 * 1024));
    let p = write(d.path(), "big.sdm", text);
    let err = fails(1, &[os("check"), p.as_os_str()], d.path());
    assert_eq!(
        err,
        "error: model file `DIR/big.sdm` is larger than the limit of 16 MiB for an input file\n"
    );
}

#[test]
fn invalid_utf8_is_located() {
    let d = dir();
    let p = write(
        d.path(),
        "bad.sdm",
        b"param m = 1 [kg];\ncoord \xe9x [m];\n",
    );
    let err = fails(1, &[os("check"), p.as_os_str()], d.path());
    assert_eq!(
        err,
        "error: model file is not valid UTF-8: byte 0xe9; save the file as UTF-8\n --> DIR/bad.sdm:2:7\n  |\n2 | coord \u{fffd}x [m];\n  |       ^\n"
    );
    let model = write(d.path(), "ok.sdm", MODEL);
    let params = write(d.path(), "p.toml", b"k = 1\nm = 2 # \xff\n");
    let err = fails(
        1,
        &[
            os("check"),
            model.as_os_str(),
            os("--params"),
            params.as_os_str(),
        ],
        d.path(),
    );
    assert!(err.contains("--> DIR/p.toml:2:9\n"), "{err}");
    let study = write(d.path(), "s.toml", b"speed = 2\n\xc3");
    let err = fails(
        1,
        &[
            os("analyze"),
            model.as_os_str(),
            os("--study"),
            study.as_os_str(),
            os("--out"),
            d.path().join("o").as_os_str(),
            os("-q"),
        ],
        d.path(),
    );
    assert!(
        err.contains("study file is not valid UTF-8: byte 0xc3 at DIR/s.toml:2:1"),
        "{err}"
    );
}

/// `check MODEL --params FILE` with `FILE` holding `text`.
fn params_error(name: &str, text: &str) -> String {
    let d = dir();
    let model = write(d.path(), "m.sdm", MODEL);
    let params = write(d.path(), name, text);
    fails(
        1,
        &[
            os("check"),
            model.as_os_str(),
            os("--params"),
            params.as_os_str(),
        ],
        d.path(),
    )
}

#[test]
fn parameter_file_errors_are_rustc_style() {
    assert_eq!(
        params_error("p.toml", "k = 200\nkk = 3\n"),
        "error: unknown parameter `kk`: model `m` has no such parameter\n --> DIR/p.toml:2:1\n  |\n2 | kk = 3\n  | ^^\n  = note: expected one of: m, k, c\n"
    );
    assert_eq!(
        params_error("p.json", "{\"k\": 200,\n  \"kk\": 3}"),
        "error: unknown parameter `kk`: model `m` has no such parameter\n --> DIR/p.json:2:3\n  |\n2 |   \"kk\": 3}\n  |   ^^^^\n  = note: expected one of: m, k, c\n"
    );
    assert_eq!(
        params_error("p.toml", "k = nan\n"),
        "error: parameter `k` must be a finite number, found NaN\n --> DIR/p.toml:1:1\n  |\n1 | k = nan\n  | ^\n"
    );
    assert_eq!(
        params_error("p.json", "{\"k\": 200, \"m\" 3}"),
        "error: invalid JSON parameter file: expected `:`\n --> DIR/p.json:1:16\n  |\n1 | {\"k\": 200, \"m\" 3}\n  |                ^\n"
    );
    let toml = params_error("p.toml", "k = 1\nm = = 2\n");
    assert!(
        toml.starts_with("error: invalid TOML parameter file: ")
            && toml.contains(" --> DIR/p.toml:2:5\n"),
        "{toml}"
    );
    assert!(!toml.contains("TOML parse error"), "{toml}");
    // A file that sets nothing is the wrong file: an error, not silently no override.
    let empty = params_error("p.toml", "# nothing\n");
    assert!(
        empty.starts_with("error: the parameter file sets no parameter")
            && empty.contains("--> DIR/p.toml:"),
        "{empty}"
    );
}

/// `analyze MODEL --study FILE` with `FILE` holding `text`; the run must fail.
fn study_error(text: &str) -> String {
    let d = dir();
    let model = write(d.path(), "m.sdm", MODEL);
    let study = write(d.path(), "s.toml", text);
    fails(
        1,
        &[
            os("analyze"),
            model.as_os_str(),
            os("--study"),
            study.as_os_str(),
            os("--out"),
            d.path().join("out").as_os_str(),
            os("-q"),
        ],
        d.path(),
    )
}

#[test]
fn study_errors_are_located() {
    assert_eq!(
        study_error("speed = 1.0\nduration = -5\n"),
        "error: study: `duration` must be a positive number, got -5\n --> DIR/s.toml:2:12\n  |\n2 | duration = -5\n  |            ^^\n"
    );
    let twice = study_error(
        "[[terrain]]\ninput = \"u\"\n[[force]]\ninput = \"f\"\n[[force]]\ninput = \"f\"\n",
    );
    assert!(
        twice.starts_with(
            "error: study: input `f` is listed twice in `force.input`; an input has one role"
        ) && twice.contains("--> DIR/s.toml:6:9\n"),
        "{twice}"
    );
    let parse = study_error("speed = = 1\n");
    assert_eq!(
        parse,
        "error: invalid study file: extra `=`, expected nothing\n --> DIR/s.toml:1:9\n  |\n1 | speed = = 1\n  |         ^\n"
    );
}

#[test]
fn a_force_input_as_terrain_is_refused() {
    let err = study_error("[[terrain]]\ninput = \"f\"\n");
    assert_eq!(
        err,
        "error: study: `terrain.input` names `f`, which is a force input; list it as `[[force]]` (with an `amplitude`)\n --> DIR/s.toml:2:9\n  |\n2 | input = \"f\"\n  |         ^^^\n"
    );
}

#[test]
fn a_displacement_input_as_force_is_refused() {
    let err = study_error("[[force]]\ninput = \"u\"\namplitude = 2.0\n");
    assert_eq!(
        err,
        "error: study: `force.input` names `u`, which is a displacement input; list it as `[[terrain]]` (with a `track` and a `position`)\n --> DIR/s.toml:2:9\n  |\n2 | input = \"u\"\n  |         ^^^\n"
    );
}

#[test]
fn study_values_are_checked_against_the_runs_cost() {
    let cases = [
        (
            "speed = 1e300\n",
            "`speed`: the random profile reaches speed × random.n_max = 2.83",
            ":1:9",
        ),
        (
            "sample_rate = 1e-9\n",
            "samples; the limit is at least 10 samples per run",
            ":1:15",
        ),
        (
            "[frf]\nf_max = 1e300\n",
            "`frf.f_max`: 1e300 Hz is far above the model's natural frequencies",
            ":2:9",
        ),
        (
            // Under the old sample limit (5 000 000 per case), over the output limit.
            "duration = 4000\nsample_rate = 1000\n",
            "the limit is 1 GiB of CSV output",
            ":1:12",
        ),
    ];
    for (study, message, place) in cases {
        let err = study_error(study);
        assert!(err.contains(message), "{study}: {err}");
        assert!(
            err.contains(&format!("--> DIR/s.toml{place}\n")),
            "{study}: {err}"
        );
    }
}

#[test]
fn output_directory_errors_start_with_error() {
    let d = dir();
    let model = write(d.path(), "m.sdm", MODEL);
    let file = write(d.path(), "taken", "x");
    let err = fails(
        1,
        &[
            os("analyze"),
            model.as_os_str(),
            os("--out"),
            file.as_os_str(),
            os("-q"),
        ],
        d.path(),
    );
    assert!(
        err.starts_with("error: --out DIR/taken: exists and is not a directory"),
        "{err}"
    );
}

#[test]
fn exit_codes_are_documented_and_kept() {
    let help = symdyn(&[os("--help")]);
    assert_eq!(help.status.code(), Some(0));
    let text = String::from_utf8_lossy(&help.stdout);
    for line in [
        "Exit codes:",
        "0  success",
        "1  an error in an input",
        "2  a usage error",
        "16 MiB",
    ] {
        assert!(text.contains(line), "{line:?} in\n{text}");
    }
    let usage = symdyn(&[os("check")]);
    assert_eq!(usage.status.code(), Some(2));
    let usage = symdyn(&[os("derive"), os("m.sdm"), os("--format"), os("pdf")]);
    assert_eq!(usage.status.code(), Some(2));
    let d = dir();
    let model = write(d.path(), "m.sdm", MODEL);
    assert_eq!(
        symdyn(&[os("check"), model.as_os_str()]).status.code(),
        Some(0)
    );
}

/// A damper of 1e50 N·s/m made nalgebra's matrix exponential square ~2^64 times: `analyze`
/// hung. It finishes now, and its slow pole −k/c = −1e−48 is reported.
#[test]
fn a_huge_damper_does_not_hang_analyze() {
    let d = dir();
    let model = write(
        d.path(),
        "m.sdm",
        MODEL.replace("param c = 2 [N*s/m]", "param c = 1e50 [N*s/m]"),
    );
    let out = symdyn(&[
        os("analyze"),
        model.as_os_str(),
        os("--out"),
        d.path().join("out").as_os_str(),
        os("-q"),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let summary = std::fs::read_to_string(d.path().join("out/summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&summary).unwrap();
    let max_re = summary["max_re_eigenvalue"].as_f64().unwrap();
    assert!((max_re / -1e-48 - 1.0).abs() < 1e-9, "{max_re}");
}

/// `symdyn fmu --out` replaces only an FMU symdyn wrote: the model itself is refused
/// (even with --force), so is any other file (unless --force), a directory (`--out .`,
/// named as such, not "Device or resource busy") and a symbolic link; a link planted at
/// the old temporary name `out.fmu.partial` is neither followed nor replaced. An invalid
/// model creates no parent of --out.
#[test]
fn fmu_out_replaces_only_an_fmu_symdyn_wrote() {
    let d = dir();
    let model = write(d.path(), "m.sdm", MODEL);
    let fmu = |out: &Path, extra: &[&str]| {
        let mut args = vec![os("fmu"), model.as_os_str(), os("--out"), out.as_os_str()];
        args.extend(extra.iter().map(|s| os(s)));
        symdyn(&args)
    };
    for force in [&[][..], &["--force"]] {
        let o = fmu(&model, force);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains("is the model this command reads"), "{err}");
    }
    assert_eq!(std::fs::read_to_string(&model).unwrap(), MODEL);
    let notes = write(d.path(), "notes.txt", "mine");
    let err = fails(
        1,
        &[os("fmu"), model.as_os_str(), os("--out"), notes.as_os_str()],
        d.path(),
    );
    assert!(
        err.contains("refusing to replace this file: it is not an FMU written by symdyn"),
        "{err}"
    );
    let err = fails(
        1,
        &[os("fmu"), model.as_os_str(), os("--out"), os(".")],
        d.path(),
    );
    assert!(err.contains("--out .: is a directory"), "{err}");
    assert!(
        err.contains("give a file name (e.g. --out ./model.fmu)"),
        "{err}"
    );
    let link = d.path().join("link.fmu");
    std::os::unix::fs::symlink(&notes, &link).unwrap();
    let err = fails(
        1,
        &[os("fmu"), model.as_os_str(), os("--out"), link.as_os_str()],
        d.path(),
    );
    assert!(err.contains("is a symbolic link"), "{err}");

    let out = d.path().join("out.fmu");
    std::os::unix::fs::symlink(&notes, d.path().join("out.fmu.partial")).unwrap();
    for _ in 0..2 {
        // Written, then replaced: it is symdyn's.
        let o = fmu(&out, &[]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(&std::fs::read(&out).unwrap()[..2], b"PK");
    }
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "mine");
    let names: Vec<String> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with(".sd-")), "{names:?}");
    assert!(
        std::fs::symlink_metadata(d.path().join("out.fmu.partial"))
            .unwrap()
            .file_type()
            .is_symlink()
    );

    let bad = write(d.path(), "bad.sdm", "model m;\nV = y;\n");
    let deep = d.path().join("new/dir/m.fmu");
    fails(
        1,
        &[os("fmu"), bad.as_os_str(), os("--out"), deep.as_os_str()],
        d.path(),
    );
    assert!(!d.path().join("new").exists());
}
