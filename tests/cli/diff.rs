//! `symdyn diff`: snapshots of the planter against its two fixtures (a hitch offset, no
//! planting head), entry changes against a hand computation, MAC matching of modes whose
//! frequencies cross, `--rev` in a git repository, and the exit codes.

use std::path::Path;
use std::process::{Command, Output};

use symdyn::diff::{ModelDiff, compare};

const PLANTER: &str = "models/shallot_planter.sdm";
const HITCH: &str = "tests/fixtures/planter_hitch_offset.sdm";
const NO_HEAD: &str = "tests/fixtures/planter_without_head.sdm";

fn symdyn(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(args)
        .current_dir(dir)
        .env("GIT_CEILING_DIRECTORIES", std::env::temp_dir())
        .output()
        .unwrap()
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn diff_files(old: &str, new: &str) -> ModelDiff {
    let a = symdyn::load(&root().join(old), None).unwrap();
    let b = symdyn::load(&root().join(new), None).unwrap();
    compare(&a, old, &b, new).unwrap()
}

#[test]
fn planter_against_a_hitch_offset() {
    for (format, name) in [
        ("text", "diff_hitch_text"),
        ("markdown", "diff_hitch_markdown"),
    ] {
        let o = symdyn(&["diff", PLANTER, HITCH, "--format", format], root());
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        insta::assert_snapshot!(name, stdout(&o));
    }
}

#[test]
fn planter_against_a_copy_without_the_planting_head() {
    for (format, name) in [
        ("text", "diff_no_head_text"),
        ("markdown", "diff_no_head_markdown"),
    ] {
        let o = symdyn(&["diff", PLANTER, NO_HEAD, "--format", format], root());
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        insta::assert_snapshot!(name, stdout(&o));
    }
    let d = diff_files(PLANTER, NO_HEAD);
    let names =
        |v: &[symdyn::diff::Declaration]| v.iter().map(|d| d.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&d.coordinates.removed), ["zt"]);
    assert_eq!(names(&d.inputs.removed), ["q9"]);
    // Every entry in zt's row or column disappeared; z2's diagonal lost the link.
    for e in &d.entries {
        let in_zt = e.label.contains("zt");
        assert_eq!(e.new.is_none(), in_zt, "{}", e.label);
    }
    let k22 = d.entries.iter().find(|e| e.label == "K[z2, z2]").unwrap();
    // kcz + klink + 4 kw2 → kcz + 4 kw2 (20e3 + 15e3 + 48e3 → 68e3).
    assert_eq!(k22.old.as_ref().unwrap().value, 83e3);
    assert_eq!(k22.new.as_ref().unwrap().value, 68e3);
    // Seven modes are matched, the head's (dominant zt) vanished.
    assert_eq!(d.modes.matched.len(), 7);
    assert_eq!(d.modes.vanished.len(), 1);
    assert_eq!(d.modes.vanished[0].dominant, "zt");
    assert!(d.modes.appeared.is_empty());
}

/// The hitch moves the coupling's spring from the CGs to the hitch points: with
/// a = (1, −lh1) over (z1, phi1) and b = (1, lh2) over (z2, phi2), the spring's stiffness
/// changes from kcz·e eᵀ, e = (1, 0, −1, 0), to kcz·h hᵀ, h = (1, −lh1, −1, −lh2) over
/// (z1, phi1, z2, phi2); the damper likewise with ccz. Every changed entry of K and C is
/// that difference, and nothing else changed.
#[test]
fn the_hitch_offsets_change_exactly_the_hand_computed_entries() {
    let d = diff_files(PLANTER, HITCH);
    let (kcz, ccz, lh1, lh2) = (20e3, 1.0e3, 1.1, 0.9);
    let names = ["z1", "phi1", "z2", "phi2"];
    let e = [1.0, 0.0, -1.0, 0.0];
    let h = [1.0, -lh1, -1.0, -lh2];
    let mut expected = Vec::new();
    for (matrix, c) in [("C", ccz), ("K", kcz)] {
        for i in 0..4 {
            for j in 0..4 {
                let delta = c * (h[i] * h[j] - e[i] * e[j]);
                if delta != 0.0 {
                    expected.push((format!("{matrix}[{}, {}]", names[i], names[j]), delta));
                }
            }
        }
    }
    assert_eq!(d.entries.len(), expected.len());
    for (label, delta) in expected {
        let entry = d
            .entries
            .iter()
            .find(|e| e.label == label)
            .unwrap_or_else(|| panic!("{label}"));
        let value = |f: &Option<symdyn::diff::EntryForm>| f.as_ref().map_or(0.0, |f| f.value);
        let found = value(&entry.new) - value(&entry.old);
        assert!(
            (found - delta).abs() <= 1e-9 * delta.abs(),
            "{label}: {found} vs {delta}"
        );
    }
    let names =
        |v: &[symdyn::diff::Declaration]| v.iter().map(|d| d.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&d.parameters.added), ["lh1", "lh2"]);
    assert!(d.coordinates.is_empty() && d.inputs.is_empty() && d.values.is_empty());
    // The roll and yaw modes do not involve heave or pitch: unchanged, MAC 1.
    for dominant in ["theta1", "theta2", "psi3"] {
        let p = d
            .modes
            .matched
            .iter()
            .find(|p| p.old.dominant == dominant)
            .unwrap();
        assert!((p.mac - 1.0).abs() < 1e-9 && (p.new.freq_hz - p.old.freq_hz).abs() < 1e-9);
    }
}

/// Two uncoupled oscillators whose frequencies cross: x at 10/2π Hz and y at 20/2π Hz
/// before, x at 30/2π Hz after. Sorted by frequency the modes swap places; matched by
/// shape, x stays with x.
#[test]
fn modes_whose_frequencies_cross_stay_matched_by_shape() {
    let model = |kx: f64| {
        format!(
            "model two;\nparam m = 1 [kg];\nparam kx = {kx} [N/m];\nparam ky = 400 [N/m];\nparam c = 0.2 [N*s/m];\n\
             coord x [m];\ncoord y [m];\nT = 1/2*m*(dot(x)^2 + dot(y)^2);\nV = 1/2*kx*x^2 + 1/2*ky*y^2;\n\
             D = 1/2*c*(dot(x)^2 + dot(y)^2);\n"
        )
    };
    let a = symdyn::load::load_source("old.sdm", &model(100.0), None).unwrap();
    let b = symdyn::load::load_source("new.sdm", &model(900.0), None).unwrap();
    let d = compare(&a, "old.sdm", &b, "new.sdm").unwrap();
    assert_eq!(d.modes.matched.len(), 2);
    assert!(d.modes.vanished.is_empty() && d.modes.appeared.is_empty());
    let tau = std::f64::consts::TAU;
    for p in &d.modes.matched {
        assert_eq!(p.old.dominant, p.new.dominant);
        assert!((p.mac - 1.0).abs() < 1e-9);
        // ω_n = sqrt(k/m); the damping does not move |λ|.
        let (f_old, f_new) = match p.old.dominant.as_str() {
            "x" => (10.0 / tau, 30.0 / tau),
            _ => (20.0 / tau, 20.0 / tau),
        };
        assert!((p.old.freq_hz - f_old).abs() < 1e-9, "{p:?}");
        assert!((p.new.freq_hz - f_new).abs() < 1e-9, "{p:?}");
    }
    // The old x mode was the first (slower) one; the new x mode is the second.
    assert_eq!(d.modes.matched[0].old.dominant, "x");
    let m = symdyn::diff::render::render(&d, symdyn::diff::render::DiffFormat::Text);
    assert!(m.contains("K[x, x]"), "{m}");
}

#[test]
fn a_model_against_itself_is_equal() {
    let o = symdyn(&["diff", PLANTER, PLANTER], root());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("The derived equations are equal."), "{out}");
    assert!(out.contains("Matrix entries: 0 changed, 0 appeared, 0 disappeared"));
}

fn git(dir: &Path, args: &[&str]) {
    let o = Command::new("git")
        .args([
            "-c",
            "user.name=t",
            "-c",
            "user.email=t@t",
            "-c",
            "commit.gpgsign=false",
        ])
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "git {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_revision_of_the_same_file_is_read_from_git() {
    let repo = tempfile::tempdir().unwrap();
    let models = repo.path().join("models");
    std::fs::create_dir(&models).unwrap();
    let file = models.join("planter.sdm");
    std::fs::copy(root().join(PLANTER), &file).unwrap();
    git(repo.path(), &["init", "-q"]);
    git(repo.path(), &["add", "."]);
    git(repo.path(), &["commit", "-q", "-m", "planter"]);
    std::fs::copy(root().join(HITCH), &file).unwrap();

    // From the repository's root and from inside `models/`: the same revision's file.
    for (dir, path) in [
        (repo.path(), "models/planter.sdm"),
        (models.as_path(), "planter.sdm"),
    ] {
        let o = symdyn(&["diff", "--rev", "HEAD", path], dir);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let out = stdout(&o);
        assert!(out.contains("old: HEAD:models/planter.sdm"), "{out}");
        assert!(out.contains("+ lh1 = 1.1 [m]"), "{out}");
    }
    // The review page of the same change, with the same exit code.
    let o = symdyn(
        &[
            "diff",
            "--rev",
            "HEAD",
            "models/planter.sdm",
            "--format",
            "html",
        ],
        repo.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let page = stdout(&o);
    assert!(
        page.contains("<code>HEAD:models/planter.sdm</code>"),
        "{page}"
    );
    assert!(
        page.contains("<tr class=\"appeared\"><td>added</td><td><code>lh1</code>"),
        "{page}"
    );
    // Committed, the file equals its revision.
    git(repo.path(), &["commit", "-q", "-am", "hitch"]);
    let o = symdyn(
        &["diff", "--rev", "HEAD", "models/planter.sdm"],
        repo.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = symdyn(
        &["diff", "--rev", "HEAD~1", "models/planter.sdm"],
        repo.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));

    // A revision that does not exist, and one that would be an option of git.
    for (rev, expect) in [
        (
            "--rev=nosuchrev",
            "error: cannot read `nosuchrev:models/planter.sdm` from git: no such commit",
        ),
        (
            "--rev=--output=x",
            "error: `--rev \"--output=x\"` is not a revision: a revision cannot start with `-`",
        ),
    ] {
        let o = symdyn(&["diff", rev, "models/planter.sdm"], repo.path());
        assert_eq!(o.status.code(), Some(2), "{rev}: {}", stdout(&o));
        let err = stderr(&o);
        assert!(err.starts_with(expect), "{err}");
    }
    assert!(!repo.path().join("x").exists());
}

#[test]
fn errors_exit_with_2() {
    let outside = tempfile::tempdir().unwrap();
    std::fs::copy(root().join(PLANTER), outside.path().join("p.sdm")).unwrap();
    let o = symdyn(&["diff", "--rev", "HEAD", "p.sdm"], outside.path());
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("`p.sdm` is not in a git repository"), "{err}");

    std::fs::write(
        outside.path().join("bad.sdm"),
        "model bad;\ncoord x [m];\nT = 1/2*m*dot(x)^2;\n",
    )
    .unwrap();
    let o = symdyn(&["diff", "p.sdm", "bad.sdm"], outside.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.sdm:3:"), "{}", stderr(&o));

    // Usage errors: clap's, and the file count.
    for args in [
        &["diff", "p.sdm"][..],
        &["diff", "--rev", "HEAD", "p.sdm", "p.sdm"],
        &["diff", "p.sdm", "p.sdm", "--format", "latex"],
    ] {
        let o = symdyn(args, outside.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
}

/// A change below the display form's 4 digits is still shown: exactly.
#[test]
fn a_small_change_of_a_value_is_shown_exactly() {
    let text = std::fs::read_to_string(root().join(PLANTER)).unwrap();
    let a = symdyn::load::load_source("old.sdm", &text, None).unwrap();
    let changed = text.replace("param kw2 = 12e3 [N/m];", "param kw2 = 12.0001e3 [N/m];");
    let b = symdyn::load::load_source("new.sdm", &changed, None).unwrap();
    let d = compare(&a, "old.sdm", &b, "new.sdm").unwrap();
    let out = symdyn::diff::render::render(&d, symdyn::diff::render::DiffFormat::Text);
    // K[z2, z2] = kcz + klink + 4 kw2: 83000 → 83000.4.
    assert!(
        out.contains("= 83000 N/m") && out.contains("= 83000.4 N/m"),
        "{out}"
    );
    assert!(out.contains("kw2: 12000 -> 12000.1 [N/m]"), "{out}");
}

/// A repository whose `core.fsmonitor` (and pager, and hooks) would run a script: no form
/// of `--rev` runs it, the empty revision (which names the index) and an index stage are
/// refused, and a blob over 16 MiB is refused by its size before it is read.
#[test]
fn a_revision_runs_nothing_the_repository_configures() {
    let repo = tempfile::tempdir().unwrap();
    let file = repo.path().join("planter.sdm");
    std::fs::copy(root().join(PLANTER), &file).unwrap();
    git(repo.path(), &["init", "-q"]);
    git(repo.path(), &["add", "."]);
    git(repo.path(), &["commit", "-q", "-m", "planter"]);
    let ran = repo.path().join("ran");
    let script = repo.path().join("hook.sh");
    std::fs::write(
        &script,
        format!("#!/bin/sh\ntouch '{}'\ncat\n", ran.display()),
    )
    .unwrap();
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let s = script.display().to_string();
    for (key, value) in [
        ("core.fsmonitor", s.as_str()),
        ("core.pager", s.as_str()),
        ("pager.show", s.as_str()),
        ("pager.cat-file", s.as_str()),
    ] {
        git(repo.path(), &["config", key, value]);
    }
    // The script itself runs when git reads the index with the fsmonitor set.
    git(repo.path(), &["status", "--short"]);
    assert!(
        ran.exists(),
        "the fsmonitor script does not run: the test proves nothing"
    );
    std::fs::remove_file(&ran).unwrap();

    for rev in ["HEAD", "HEAD~0", "nosuchrev", "HEAD:planter.sdm", "@{0}"] {
        let o = symdyn(&["diff", "--rev", rev, "planter.sdm"], repo.path());
        assert!(!ran.exists(), "`--rev {rev}` ran the repository's script");
        assert!(
            matches!(o.status.code(), Some(0 | 2)),
            "{rev}: {}",
            stderr(&o)
        );
    }
    for (rev, why) in [
        ("", "an empty revision would read the index"),
        ("  ", "an empty revision would read the index"),
        (":0", "a revision cannot start with `:`"),
    ] {
        let o = symdyn(&["diff", "--rev", rev, "planter.sdm"], repo.path());
        assert_eq!(o.status.code(), Some(2), "{rev:?}: {}", stdout(&o));
        let err = stderr(&o);
        assert!(
            err.starts_with(&format!("error: `--rev {rev:?}` is not a revision: {why}")),
            "{err}"
        );
        assert!(!ran.exists(), "`--rev {rev:?}` ran the repository's script");
    }

    // 17 MiB of text at HEAD: refused by the size git reports, before reading it.
    std::fs::write(&file, " ".repeat(17 << 20)).unwrap();
    git(repo.path(), &["commit", "-q", "-am", "large"]);
    std::fs::copy(root().join(PLANTER), &file).unwrap();
    let _ = std::fs::remove_file(&ran);
    let o = symdyn(&["diff", "--rev", "HEAD", "planter.sdm"], repo.path());
    assert_eq!(o.status.code(), Some(2), "{}", stdout(&o));
    let err = stderr(&o);
    assert!(
        err.contains(
            "`HEAD:planter.sdm` is 17825792 bytes, larger than the limit of 16 MiB \
             (refused before reading it)"
        ),
        "{err}"
    );
    assert!(!ran.exists());
}

/// `tidy -errors -q` on `html`: its report, empty when clean; `None` without tidy outside
/// CI (under CI a missing tidy fails: `.ci/run` installs it).
fn tidy_errors(html: &str) -> Option<String> {
    if Command::new("tidy").arg("-v").output().is_err() {
        assert!(
            std::env::var_os("CI").is_none(),
            "tidy not found under CI: .ci/run must install it"
        );
        eprintln!("tidy not found: check skipped (apt-get install tidy)");
        return None;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("diff.html");
    std::fs::write(&path, html).unwrap();
    let o = Command::new("tidy")
        .args(["-errors", "-q"])
        .arg(&path)
        .output()
        .unwrap();
    let report = stderr(&o);
    Some(if o.status.code() == Some(2) || report.contains("Error") {
        report
    } else {
        String::new()
    })
}

/// `diff --format html`: every changed entry's row marked with its status (class and
/// word), old and new forms in MathML, the modes table; exit codes as for text.
#[test]
fn the_review_page_of_a_change_marks_every_entry() {
    for (new, name) in [(HITCH, "hitch"), (NO_HEAD, "no head")] {
        let o = symdyn(&["diff", PLANTER, new, "--format", "html"], root());
        assert_eq!(o.status.code(), Some(1), "{name}: {}", stderr(&o));
        let page = stdout(&o);
        assert!(page.starts_with("<!DOCTYPE html>"), "{name}");
        for bad in ["http://", "https://", "src=", "<script"] {
            assert!(!page.contains(bad), "{name}: {bad}");
        }
        let d = diff_files(PLANTER, new);
        for e in &d.entries {
            let status = match (&e.old, &e.new) {
                (None, _) => "appeared",
                (_, None) => "disappeared",
                _ => "changed",
            };
            let id = e
                .label
                .trim_end_matches(']')
                .replace(", ", "-")
                .replace('[', "-");
            let start = page
                .find(&format!("<tr id=\"{id}\" class=\"{status}\">"))
                .unwrap_or_else(|| panic!("{name}: no {status} row {id}"));
            let tr = &page[start..start + page[start..].find("</tr>").unwrap()];
            assert!(tr.contains(&format!("<td>{status}</td>")), "{name}: {tr}");
            assert_eq!(
                tr.matches("<math>").count(),
                2,
                "{name}: old and new forms: {tr}"
            );
        }
        assert!(page.contains("<section id=\"modes\">"), "{name}");
        assert!(page.contains(&format!(
            "MAC ≥ {}",
            symdyn::analysis::compute::mode_match::MAC_MATCH
        )));
        if let Some(errors) = tidy_errors(&page) {
            assert_eq!(errors, "", "{name}: tidy");
        }
    }
    let hitch = stdout(&symdyn(
        &["diff", PLANTER, HITCH, "--format", "html"],
        root(),
    ));
    assert!(
        hitch.contains("<p>12 changed, 12 appeared, 0 disappeared.</p>"),
        "{hitch}"
    );
    assert!(
        hitch.contains("<tr id=\"C-z1-phi2\" class=\"appeared\">"),
        "{hitch}"
    );
    let no_head = stdout(&symdyn(
        &["diff", PLANTER, NO_HEAD, "--format", "html"],
        root(),
    ));
    assert!(no_head.contains("class=\"disappeared\"><td>removed</td><td><code>zt</code>"));
    assert!(no_head.contains("<code>zt</code> (vanished)"), "{no_head}");
    // Equal models: exit 0, and the page says so.
    let o = symdyn(&["diff", PLANTER, PLANTER, "--format", "html"], root());
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("The derived equations are equal."));
}
