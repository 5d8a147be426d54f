//! Names (issue 19, point 4) through every command and into every consumer.
//! `tests/fixtures/hostile_names.sdm` names its model and a parameter `gen` (a keyword of
//! Rust 2024), a parameter `p` (the generated functions' own parameter), parameters `é`
//! and `λ`, a coordinate `φ` and one of 300 characters. `check`, `derive` (every format),
//! `emit`, `fmu` (rustc, edition 2024, on the generated Rust), `analyze` and `sweep`
//! succeed; Python imports the module and Octave runs the script, and both compute
//! symdyn's A (1e-12 relative); every file a command names after the model is a short
//! ASCII name.

use crate::support::cli::symdyn_ok;
use crate::support::export::consumer_missing;
use model_dsl::output::Format;
use model_dsl::{ParamValues, derive_file};
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

const MODEL: &str = "tests/fixtures/hostile_names.sdm";

fn scratch(name: &str) -> PathBuf {
    crate::support::export::scratch("names", name)
}

fn export(format: Format) -> String {
    crate::support::export::render_model(MODEL, format)
}

/// symdyn's A, row-major.
fn symdyn_a() -> Vec<Vec<f64>> {
    let der = derive_file(Path::new(MODEL)).unwrap();
    let ss = der
        .linear_system(&ParamValues::new())
        .unwrap()
        .state_space()
        .unwrap();
    (0..ss.a.nrows())
        .map(|i| (0..ss.a.ncols()).map(|j| ss.a[(i, j)]).collect())
        .collect()
}

fn assert_same_a(what: &str, got: &[Vec<f64>]) {
    let want = symdyn_a();
    let scale = want.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    assert_eq!(got.len(), want.len(), "{what}: {got:?}");
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        for (j, (g, w)) in g.iter().zip(w).enumerate() {
            assert!(
                (g - w).abs() <= 1e-12 * scale,
                "{what}: A[{i}, {j}] = {g}, symdyn {w}"
            );
        }
    }
}

/// Every file under `dir`, as paths relative to it.
fn files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let path = e.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                out.push(
                    path.strip_prefix(dir)
                        .unwrap()
                        .to_string_lossy()
                        .into_owned(),
                );
            }
        }
    }
    out.sort();
    out
}

fn assert_short_ascii_names(dir: &Path) -> Vec<String> {
    let names = files(dir);
    for n in &names {
        let file = n.rsplit('/').next().unwrap();
        assert!(file.is_ascii() && file.len() <= 120, "{file}");
    }
    names
}

#[test]
fn check_derive_and_emit_accept_every_name() {
    symdyn_ok(&["check", MODEL]);
    for format in ["text", "markdown", "latex", "json", "matlab", "python"] {
        symdyn_ok(&["derive", MODEL, "--format", format]);
    }
    let out = symdyn_ok(&["emit", MODEL]);
    let rust = String::from_utf8_lossy(&out.stdout);
    for item in [
        "pub mod r#gen {",
        "pub r#gen: Scalar,",
        "pub p: Scalar,",
        "pub é: Scalar,",
    ] {
        assert!(rust.contains(item), "{item} not in\n{rust}");
    }
}

#[test]
fn python_imports_the_module_and_computes_symdyns_a() {
    let dir = scratch("python");
    let module = export(Format::Python);
    // The variables are ASCII, and a comment says which parameter each stands for.
    assert!(
        module.contains("    e = p[\"é\"]  # parameter é\n"),
        "{module}"
    );
    assert!(
        module.contains("    u3bb = p[\"λ\"]  # parameter λ\n"),
        "{module}"
    );
    assert!(
        module.contains("    p_ = p[\"p\"]  # parameter p\n"),
        "{module}"
    );
    std::fs::write(dir.join("names.py"), &module).unwrap();
    let python = crate::support::export::python_interpreter();
    let out = Command::new(&python)
        .current_dir(&dir)
        .args(["-c", "import json, names; print(json.dumps({'A': names.A.tolist(), 'P': sorted(names.PARAMETERS), 'B': names.build(**{'λ': 500.0, 'é': 3.0}).A.tolist()}))"])
        .output();
    let out = match out {
        Ok(o) if o.status.success() => o,
        Ok(o) if String::from_utf8_lossy(&o.stderr).contains("No module named 'numpy'") => {
            return consumer_missing("NumPy", "import numpy failed");
        }
        Ok(o) => panic!("import failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => return consumer_missing(&python, &e.to_string()),
    };
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let a: Vec<Vec<f64>> = serde_json::from_value(v["A"].clone()).unwrap();
    assert_same_a("Python", &a);
    let b: Vec<Vec<f64>> = serde_json::from_value(v["B"].clone()).unwrap();
    assert_same_a("Python build(λ=…, é=…)", &b);
    assert_eq!(v["P"], serde_json::json!(["gen", "p", "é", "λ"]));
}

#[test]
fn octave_runs_the_script_and_computes_symdyns_a() {
    let dir = scratch("octave");
    let script = export(Format::Matlab);
    assert!(
        script.contains("\ne = 3.0;  % parameter é: [N*s/m]\n"),
        "{script}"
    );
    assert!(
        script.contains("\nu3bb = 500.0;  % parameter λ: [N/m]\n"),
        "{script}"
    );
    std::fs::write(dir.join("names.m"), &script).unwrap();
    let out = Command::new("octave-cli")
        .current_dir(&dir)
        .args(["--no-gui", "--norc", "--quiet", "--eval"])
        .arg("names; printf('%d\\n', rows(A)); printf('%.17g\\n', A')")
        .output();
    let out = match out {
        Ok(o) => o,
        Err(e) => return consumer_missing("octave-cli", &e.to_string()),
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut numbers = stdout.lines().map(|l| l.trim().parse::<f64>().unwrap());
    let n = numbers.next().unwrap() as usize;
    let flat: Vec<f64> = numbers.collect();
    let a: Vec<Vec<f64>> = flat.chunks(n).map(<[f64]>::to_vec).collect();
    assert_same_a("Octave", &a);
}

/// `symdyn fmu` compiles the generated Rust with rustc in edition 2024, where `gen` is a
/// keyword: the module and the field are `r#gen`.
#[test]
fn the_fmu_compiles_in_edition_2024() {
    let dir = scratch("fmu");
    let fmu = dir.join("names.fmu");
    symdyn_ok(&[
        OsStr::new("fmu"),
        OsStr::new(MODEL),
        OsStr::new("--out"),
        fmu.as_os_str(),
    ]);
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    assert!(zip.by_name("modelDescription.xml").is_ok());
}

/// `analyze` writes a free-response file per coordinate: the 300-character one and `φ`
/// get short ASCII names, distinct from each other and from `free_x.csv`.
#[test]
fn analyze_names_its_files_in_short_ascii() {
    let dir = scratch("analyze");
    let out = dir.join("report");
    symdyn_ok(&[
        OsStr::new("analyze"),
        OsStr::new("--quiet"),
        OsStr::new(MODEL),
        OsStr::new("--out"),
        out.as_os_str(),
    ]);
    let names = assert_short_ascii_names(&out);
    let free: Vec<&String> = names.iter().filter(|n| n.starts_with("free_")).collect();
    assert_eq!(free.len(), 3, "{names:?}");
    assert!(free.iter().any(|n| *n == "free_x.csv"), "{names:?}");
}

/// `sweep` names a figure after each swept parameter and each output: `_vs_λ` and the
/// long coordinate's metrics get short ASCII names.
#[test]
fn sweep_names_its_figures_in_short_ascii() {
    let dir = scratch("sweep");
    let long = format!("long_{}", "x".repeat(295));
    let spec = format!(
        "design = \"grid\"\n[[parameter]]\nname = \"λ\"\ndistribution = \"list\"\nvalues = [400.0, 600.0]\n\
         [[parameter]]\nname = \"gen\"\ndistribution = \"list\"\nvalues = [700.0, 900.0]\n\
         [time_domain]\ncase = \"pulse\"\noutputs = [\"{long}\", \"φ\"]\n"
    );
    let spec_path = dir.join("names.sweep.toml");
    std::fs::write(&spec_path, spec).unwrap();
    let out = dir.join("sweep");
    symdyn_ok(&[
        OsStr::new("sweep"),
        OsStr::new("--quiet"),
        OsStr::new(MODEL),
        OsStr::new("--spec"),
        spec_path.as_os_str(),
        OsStr::new("--out"),
        out.as_os_str(),
    ]);
    let names = assert_short_ascii_names(&out);
    assert!(
        names.iter().any(|n| n == "figures/max_re_vs_gen.png"),
        "{names:?}"
    );
    let pngs = names.iter().filter(|n| n.ends_with(".png")).count();
    // max_re and the RMS and peak of 2 outputs: 5 histograms; max_re and 2 RMS against 2
    // parameters: 6 scatter plots.
    assert_eq!(pngs, 11, "{names:?}");
}
