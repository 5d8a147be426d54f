//! The LaTeX output compiles as an amsmath fragment. Needs `pdflatex` (Debian's
//! texlive-latex-base, installed by `.ci/run`). Without it the test fails under CI (`CI`
//! set) and, on a developer's machine, says so and passes.

use std::process::Command;

#[test]
fn latex_fragment_compiles_with_pdflatex() {
    if Command::new("pdflatex").arg("--version").output().is_err() {
        assert!(
            std::env::var_os("CI").is_none(),
            "pdflatex not found under CI: .ci/run must install texlive-latex-base"
        );
        eprintln!(
            "pdflatex not found: LaTeX compile check skipped (apt-get install texlive-latex-base)"
        );
        return;
    }
    let dir = std::env::temp_dir().join(format!("symdyn-latex-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The planter, the quarter car, and a model at its static equilibrium with a frozen
    // coordinate (the operating point's and the reduced model's lines).
    let carrier = "tests/fixtures/operating_point/hanging_carrier.sdm";
    let cases: [(&str, &[&str]); 3] = [
        ("shallot_planter", &["models/shallot_planter.sdm"]),
        ("quarter_car", &["models/quarter_car.sdm"]),
        ("carrier", &[carrier, "--equilibrium", "--freeze", "th"]),
    ];
    for (model, args) in cases {
        let out = Command::new(env!("CARGO_BIN_EXE_symdyn"))
            .arg("derive")
            .args(args)
            .args(["--format", "latex"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        if model == "carrier" {
            let tex = String::from_utf8_lossy(&out.stdout);
            assert!(tex.contains("x^* &= "), "no operating point:\n{tex}");
            assert!(tex.contains("$t_{h}$ is frozen"), "no frozen line:\n{tex}");
        }
        std::fs::write(dir.join(format!("{model}.tex")), &out.stdout).unwrap();
        let doc = format!(
            "\\documentclass{{article}}\n\\usepackage{{amsmath}}\n\\begin{{document}}\n\\tiny\n\\input{{{model}.tex}}\n\\end{{document}}\n"
        );
        std::fs::write(dir.join("doc.tex"), doc).unwrap();
        let run = Command::new("pdflatex")
            .args(["-interaction=nonstopmode", "-halt-on-error", "doc.tex"])
            .current_dir(&dir)
            .output()
            .unwrap();
        let log = String::from_utf8_lossy(&run.stdout);
        assert!(run.status.success(), "{model}: pdflatex failed:\n{log}");
        assert!(!log.contains("\n! "), "{model}: LaTeX error:\n{log}");
        assert!(dir.join("doc.pdf").exists());
    }
}
