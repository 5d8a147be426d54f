//! `derive --format matlab` run by its real consumer: GNU Octave with the control package
//! (`octave-cli`, installed by `.ci/run`). For the quarter car and the planter, Octave's
//! `eig(sys.a)` and `bode` magnitudes at several frequencies must equal symdyn's own
//! eigenvalues and a direct solve of H(jω) = C (jωI − A)⁻¹ B + D to 1e-9 relative.
//! Without Octave the test fails under CI and is skipped (loudly) elsewhere.

use crate::support::export::{
    MODELS, assert_same_eigenvalues, consumer_missing, frf_magnitudes, state_space, write_export,
};
use model_dsl::ParamValues;
use model_dsl::output::Format;
use nalgebra::Complex;
use std::path::Path;
use std::process::Command;

/// Frequencies of the bode check, rad/s: below, among and above the modes.
const FREQUENCIES: [f64; 5] = [0.5, 3.0, 12.0, 60.0, 300.0];

/// Runs the script, then prints `eig re im` per eigenvalue and `bode i j |H|…` per channel.
fn run_octave(script: &Path) -> Option<String> {
    let w: Vec<String> = FREQUENCIES.iter().map(|w| format!("{w:?}")).collect();
    let driver = format!(
        "source('{}');\n\
         e = eig(sys.a);\n\
         printf('eig %.17g %.17g\\n', [real(e) imag(e)]');\n\
         w = [{}];\n\
         for i = 1:size(sys.c, 1)\n  for j = 1:size(sys.b, 2)\n\
         \x20   mag = bode(sys(i, j), w);\n\
         \x20   printf('bode %d %d%s\\n', i, j, sprintf(' %.17g', mag(:)));\n  end\nend\n",
        script.display(),
        w.join(" ")
    );
    let out = match Command::new("octave-cli")
        .args(["--no-gui", "--norc", "--quiet", "--eval", &driver])
        .output()
    {
        Ok(out) => out,
        Err(e) => {
            consumer_missing("octave-cli", &e.to_string());
            return None;
        }
    };
    let stdout = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if stderr.contains("package control is not installed") || stderr.contains("pkg: ") {
        consumer_missing("Octave's control package", stderr.trim());
        return None;
    }
    assert!(
        out.status.success(),
        "octave failed on {}:\n{stderr}",
        script.display()
    );
    Some(stdout)
}

fn numbers(words: std::str::SplitWhitespace) -> Vec<f64> {
    words.map(|x| x.parse().unwrap()).collect()
}

#[test]
fn octave_runs_the_matlab_export_and_agrees_with_symdyn() {
    let dir = std::env::temp_dir().join(format!("symdyn-octave-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for model in MODELS {
        let script = write_export(&dir, model, Format::Matlab, "m");
        let Some(out) = run_octave(&script) else {
            return;
        };
        let ss = state_space(model, &ParamValues::new());
        let (mut eig, mut channels) = (Vec::new(), 0);
        for line in out.lines() {
            let mut words = line.split_whitespace();
            match words.next() {
                Some("eig") => {
                    let v = numbers(words);
                    eig.push(Complex::new(v[0], v[1]));
                }
                Some("bode") => {
                    let v = numbers(words);
                    let (i, j) = (v[0] as usize - 1, v[1] as usize - 1);
                    for (k, w) in FREQUENCIES.iter().enumerate() {
                        let ours = frf_magnitudes(&ss, *w);
                        // Relative per entry; an entry below 1e-3 of the frequency's
                        // largest is compared relative to that floor (exact zeros).
                        let floor = 1e-3 * ours.max();
                        let (theirs, ours) = (v[2 + k], ours[(i, j)]);
                        assert!(
                            (theirs - ours).abs() <= 1e-9 * ours.max(floor),
                            "{model}: |H[{}, {}](j{w})| is {theirs} in Octave, {ours} in symdyn",
                            ss.states[i],
                            ss.inputs[j]
                        );
                    }
                    channels += 1;
                }
                _ => {}
            }
        }
        let ours = ss.eigenvalues().unwrap();
        assert_same_eigenvalues(&ours, &eig, 1e-9, model);
        assert_eq!(
            channels,
            ss.states.len() * ss.inputs.len(),
            "{model}: bode channels"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
