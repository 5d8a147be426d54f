//! `symdyn analyze --out DIR` never destroys a file it did not write: it replaces only a
//! directory holding symdyn's marker (naming `analyze`) and nothing outside its manifest,
//! each file with the hash the manifest gives, refuses everything else (naming the
//! directory and a file in the way, exit 1), and an interrupted run leaves the previous
//! report intact and no temporary directory behind on the next run (`src/output_files`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const MARKER: &str = symdyn::output_files::MARKER;
const HEADER: &str = "symdyn analyze output, format 2";

/// The temporary `.sd-HASH-PID.partial` (or `.old`) of `out` for process `pid`.
fn temporary(out: &Path, pid: u32, suffix: &str) -> PathBuf {
    let prefix = symdyn::output_files::temporary_prefix(out.file_name().unwrap());
    out.with_file_name(format!("{prefix}{pid}{suffix}"))
}

fn quarter_car() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/quarter_car.sdm")
}

/// A small study, so that a debug build runs it in a moment (written once per process).
fn small_study() -> &'static Path {
    static STUDY: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    STUDY.get_or_init(|| {
        let path =
            std::env::temp_dir().join(format!("symdyn-outdir-{}.study.toml", std::process::id()));
        let text = "duration = 2.0\nsample_rate = 100.0\n[random]\ncomponents = 20\n\
                    [free]\nduration = 1.0\n[frf]\npoints = 20\n";
        std::fs::write(&path, text).unwrap();
        path
    })
}

fn analyze_command() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_symdyn"));
    cmd.args(["analyze", "--quiet", "--study"])
        .arg(small_study())
        .arg(quarter_car());
    cmd
}

fn run_in(cwd: &Path, out: &str) -> Output {
    analyze_command()
        .current_dir(cwd)
        .args(["--out", out])
        .output()
        .expect("run symdyn")
}

fn run(out: &Path) -> Output {
    run_in(Path::new("."), out.to_str().unwrap())
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts exit code 1 with an `error`-free panic-free message naming `dir` and `file`.
fn assert_refused(o: &Output, dir: &str, file: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(dir) && err.contains(file), "{err}");
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// Every file below `dir` with its content, sorted (the user's tree, to compare).
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                ));
            }
        }
    }
    out.sort();
    out
}

fn no_partials(parent: &Path) {
    let names: Vec<String> = std::fs::read_dir(parent)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with(".sd-")), "{names:?}");
}

#[test]
fn a_users_docs_folder_with_a_report_md_is_refused_and_untouched() {
    let d = tempfile::tempdir().unwrap();
    let docs = d.path().join("docs");
    write(&docs.join("report.md"), "my own report");
    write(&docs.join("thesis.tex"), "\\documentclass{article}");
    write(&docs.join("refs.bib"), "@book{x}");
    write(&docs.join("img/fig1.png"), "png");
    let before = snapshot(&docs);
    let o = run(&docs);
    assert_refused(&o, "docs", "refs.bib");
    assert!(stderr(&o).contains("no symdyn marker"), "{}", stderr(&o));
    assert_eq!(snapshot(&docs), before);
    no_partials(d.path());
}

#[test]
fn a_project_folder_named_from_inside_is_refused_and_untouched() {
    let d = tempfile::tempdir().unwrap();
    let proj = d.path().join("proj");
    std::fs::create_dir(&proj).unwrap();
    std::fs::copy(quarter_car(), proj.join("model.sdm")).unwrap();
    write(&proj.join("main.c"), "int main(void) { return 0; }");
    write(&proj.join("report.md"), "notes");
    let before = snapshot(&proj);
    for out in ["../proj", ".", "./"] {
        let o = run_in(&proj, out);
        assert_eq!(o.status.code(), Some(1), "{out}: {}", stderr(&o));
        assert!(stderr(&o).contains("refusing"), "{out}: {}", stderr(&o));
        assert_eq!(snapshot(&proj), before, "{out}");
    }
    no_partials(d.path());
}

#[test]
fn a_previous_report_is_replaced_but_not_once_a_user_file_is_added() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("report");
    assert!(run(&out).status.success());
    let marker = std::fs::read_to_string(out.join(MARKER)).unwrap();
    assert!(marker.starts_with(&format!("{HEADER}\n")), "{marker}");
    assert!(
        marker.lines().any(|l| l.ends_with("  report.md")),
        "{marker}"
    );
    assert!(marker.lines().any(|l| l == "figures/"), "{marker}");
    assert!(
        marker.lines().any(|l| l.ends_with("  figures/frf.png")),
        "{marker}"
    );

    // Our own report (even with a file removed) is replaced.
    std::fs::remove_file(out.join("frf.csv")).unwrap();
    let o = run(&out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("frf.csv").is_file());

    // A file the user added makes it theirs.
    write(&out.join("NOTES.txt"), "my notes");
    let before = snapshot(&out);
    assert_refused(&run(&out), "report", "NOTES.txt");
    assert_eq!(snapshot(&out), before);

    // So does one in a subdirectory, or a link.
    std::fs::remove_file(out.join("NOTES.txt")).unwrap();
    write(&out.join("figures/mine.png"), "x");
    assert_refused(&run(&out), "report", "mine.png");
    std::fs::remove_file(out.join("figures/mine.png")).unwrap();
    std::os::unix::fs::symlink("/etc", out.join("figures/etc")).unwrap();
    assert_refused(&run(&out), "report", "etc");
    assert!(Path::new("/etc/hostname").exists() || Path::new("/etc").is_dir());
    no_partials(d.path());
}

#[test]
fn a_forged_marker_does_not_cover_unlisted_files() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("report");
    write(&out.join(MARKER), &format!("{HEADER}\nreport.md\n"));
    write(&out.join("report.md"), "x");
    write(&out.join("thesis.tex"), "keep");
    assert_refused(&run(&out), "report", "thesis.tex");
    assert_eq!(
        std::fs::read_to_string(out.join("thesis.tex")).unwrap(),
        "keep"
    );
}

#[test]
fn a_regular_file_or_a_symlink_as_out_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("a_file");
    write(&file, "data");
    let o = run(&file);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not a directory"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "data");

    let real = d.path().join("real");
    assert!(run(&real).status.success());
    let before = snapshot(&real);
    let link = d.path().join("link");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let o = run(&link);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("symbolic link"), "{}", stderr(&o));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(snapshot(&real), before);
    no_partials(d.path());
}

/// Makes `dir` unwritable even for root (`chattr +i`), or with permissions otherwise.
struct ReadOnly<'a>(&'a Path);

fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .unwrap()
        .lines()
        .any(|l| l.starts_with("Uid:") && l.split_whitespace().nth(1) == Some("0"))
}

impl<'a> ReadOnly<'a> {
    fn new(dir: &'a Path) -> Self {
        if is_root() {
            let ok = Command::new("chattr").arg("+i").arg(dir).status();
            assert!(
                ok.is_ok_and(|s| s.success()),
                "chattr +i {} failed",
                dir.display()
            );
        } else {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o555)).unwrap();
        }
        ReadOnly(dir)
    }
}

impl Drop for ReadOnly<'_> {
    fn drop(&mut self) {
        if is_root() {
            let _ = Command::new("chattr").arg("-i").arg(self.0).status();
        } else {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(self.0, std::fs::Permissions::from_mode(0o755));
        }
    }
}

#[test]
fn a_read_only_parent_gives_a_located_error_and_keeps_the_report() {
    let d = tempfile::tempdir().unwrap();
    let parent = d.path().join("ro");
    let out = parent.join("report");
    assert!(run(&out).status.success());
    let before = snapshot(&out);
    let o = {
        let _guard = ReadOnly::new(&parent);
        run(&out)
    };
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot") && err.contains("ro"), "{err}");
    assert_eq!(snapshot(&out), before);
    no_partials(&parent);
}

#[test]
fn leftovers_of_an_interrupted_run_are_cleaned_and_a_swapped_report_restored() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("report");
    assert!(run(&out).status.success());
    let before = snapshot(&out);

    // A run killed while writing: its temporary directory holds the marker only.
    let dead = temporary(&out, 4000000000, ".partial");
    write(&dead.join(MARKER), &format!("{HEADER}\n"));
    write(&dead.join("report.md"), "half");
    // Runs killed before their marker was in place: an empty directory, and one holding
    // only the marker being written.
    let unstarted = temporary(&out, 4000000002, ".partial");
    std::fs::create_dir(&unstarted).unwrap();
    let half_marker = temporary(&out, 4000000003, ".partial");
    write(&half_marker.join(".symdyn-output.new"), "symdyn ana");
    // Something that merely looks like one is not ours: left alone.
    let foreign = temporary(&out, 4000000001, ".partial");
    write(&foreign.join("mine.txt"), "keep");
    assert!(run(&out).status.success());
    assert!(!dead.exists() && !unstarted.exists() && !half_marker.exists());
    assert_eq!(
        std::fs::read_to_string(foreign.join("mine.txt")).unwrap(),
        "keep"
    );
    std::fs::remove_dir_all(&foreign).unwrap();
    no_partials(d.path());

    // A run killed between the two renames of the swap: the previous report is in `.old`
    // and `out` is missing; the next run puts it back before deciding anything.
    let old = temporary(&out, 4000000000, ".old");
    std::fs::rename(&out, &old).unwrap();
    write(&out.with_file_name("unrelated.txt"), "x");
    let o = run(&out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!old.exists());
    assert_eq!(snapshot(&out).len(), before.len());
    no_partials(d.path());
}

#[test]
fn a_killed_run_leaves_the_previous_report_whole() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("report");
    assert!(run(&out).status.success());
    let before = snapshot(&out);
    // Kill runs at increasing delays: whenever the kill lands, `out` is the previous
    // report or a complete new one, never missing or mixed.
    for delay_ms in [5, 20, 60, 150] {
        let mut child = analyze_command().arg("--out").arg(&out).spawn().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
        let now = snapshot(&out);
        let names = |s: &[(PathBuf, Vec<u8>)]| s.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>();
        assert_eq!(names(&now), names(&before), "after a kill at {delay_ms} ms");
    }
    assert!(run(&out).status.success());
    no_partials(d.path());
}

/// The issue's example: a report.md edited after symdyn wrote it is named and refused (the
/// manifest holds content hashes, not only names); `--force` replaces it.
#[test]
fn an_edited_report_md_is_refused_and_force_replaces_it() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("report");
    assert!(run(&out).status.success());
    let report = out.join("report.md");
    let mut text = std::fs::read_to_string(&report).unwrap();
    text.push_str("\nMy conclusions, written by hand.\n");
    std::fs::write(&report, &text).unwrap();
    let before = snapshot(&out);
    let o = run(&out);
    assert_refused(&o, "report", "report.md");
    assert!(
        stderr(&o).contains("changed since symdyn wrote it"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before);
    no_partials(d.path());

    let o = analyze_command()
        .args(["--force", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        !std::fs::read_to_string(&report)
            .unwrap()
            .contains("by hand")
    );
    no_partials(d.path());
    // --force never covers a file symdyn did not write.
    write(&out.join("thesis.tex"), "keep");
    let o = analyze_command()
        .args(["--force", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_refused(&o, "report", "thesis.tex");
    assert_eq!(
        std::fs::read_to_string(out.join("thesis.tex")).unwrap(),
        "keep"
    );
}

/// A read-only `figures/` in the previous report. Without root, the run makes its own
/// directory writable and replaces the report; as root (where permissions do not stop
/// it), an immutable `figures/` (chattr +i) cannot be removed by anyone, so the run
/// refuses before writing, naming it. Either way, no temporary directory is left.
#[test]
fn a_read_only_figures_folder_is_replaced_or_refused_without_an_orphan() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("rep");
    assert!(run(&out).status.success());
    let before = snapshot(&out);
    let figures = out.join("figures");
    let o = {
        let _guard = ReadOnly::new(&figures);
        run(&out)
    };
    let err = stderr(&o);
    if is_root() {
        assert_refused(&o, "rep", "figures");
        assert!(err.contains("cannot be removed"), "{err}");
        assert_eq!(snapshot(&out), before);
    } else {
        assert!(o.status.success(), "{err}");
    }
    no_partials(d.path());
}

/// An invalid model fails before anything is created: not the missing parents of `--out`.
#[test]
fn an_invalid_model_creates_no_parent_of_out() {
    let d = tempfile::tempdir().unwrap();
    let model = d.path().join("bad.sdm");
    write(
        &model,
        "model m;\nparam m = 1 [kg];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\nV = y;\n",
    );
    let out = d.path().join("a/b/report");
    let o = Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(["analyze", "--quiet"])
        .arg(&model)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("bad.sdm"), "{}", stderr(&o));
    assert!(!d.path().join("a").exists());
}

/// A 250-character `--out` (the file system takes 255): the temporary's name is bounded,
/// not the name with a suffix.
#[test]
fn a_250_character_out_name_works() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("r".repeat(250));
    let o = run(&out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("report.md").is_file());
    assert!(run(&out).status.success());
    no_partials(d.path());
}

/// `--out` on a mount point named what is wrong, not "Device or resource busy".
#[test]
fn a_mount_point_as_out_is_named() {
    let o = run(Path::new("/proc"));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("--out /proc: is a mount point"), "{err}");
    assert!(err.contains("/proc/report"), "{err}");
}
