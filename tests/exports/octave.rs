//! `derive --format matlab` run by its real consumer: GNU Octave with the control package
//! (`octave-cli`, installed by `.ci/run`). For the quarter car and the planter, Octave's
//! `eig(sys.a)` and `bode` magnitudes at several frequencies must equal symdyn's own
//! eigenvalues and a direct solve of H(jω) = C (jωI − A)⁻¹ B + D to 1e-9 relative.
//! Without Octave the test fails under CI and is skipped (loudly) elsewhere.

use crate::support::export::{
    EQUILIBRIUM_MODELS, MODELS, assert_same_eigenvalues, consumer_missing, derive_at_equilibrium,
    equilibrium_json, frf_magnitudes, json_eigenvalues, state_space, write_export,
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

/// The script `derive --equilibrium` writes for `model`, with `name = value;` edited as a
/// user edits it, run in Octave: the eigenvalues of sys.a, eom.G and the variables
/// holding q* (`x_eq`), one `eig`, `G` or `q NAME` line each.
fn run_edited_script(
    dir: &Path,
    model: &str,
    name: &str,
    value: f64,
    held: &[String],
) -> Option<String> {
    let text = derive_at_equilibrium(dir, model, None, None, "matlab");
    let prefix = format!("{name} = ");
    let edited: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with(&prefix) {
                format!("{name} = {value:?};")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert_ne!(
        edited.join("\n") + "\n",
        text,
        "{model}: `{name} = …;` is a line of the script"
    );
    let script = dir.join(format!("{model}.m"));
    std::fs::write(&script, edited.join("\n") + "\n").unwrap();
    let prints: Vec<String> = held
        .iter()
        .map(|h| format!("printf('q {h} %.17g\\n', {h});\n"))
        .collect();
    let driver = format!(
        "source('{}');\n\
         e = eig(sys.a);\n\
         printf('eig %.17g %.17g\\n', [real(e) imag(e)]');\n\
         printf('G %.17g\\n', eom.G);\n{}",
        script.display(),
        prints.concat()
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
    let stderr = String::from_utf8_lossy(&out.stderr);
    if stderr.contains("package control is not installed") || stderr.contains("pkg: ") {
        consumer_missing("Octave's control package", stderr.trim());
        return None;
    }
    assert!(out.status.success(), "octave failed on {model}:\n{stderr}");
    Some(String::from_utf8(out.stdout).unwrap())
}

/// Issue 20, point 3: the script of a model at its static equilibrium, with a parameter
/// edited (the hanging carrier's th0 = 0.7, …), solves q* again: Octave's eigenvalues,
/// eom.G and q* equal `symdyn derive --equilibrium --params` at that value (1e-9; G is 0
/// there, not the old q*'s), and the eigenvalues differ from the old q*'s.
#[test]
fn octave_solves_the_static_equilibrium_again_for_an_edited_parameter() {
    let dir = crate::support::export::scratch("octave-equilibrium", "all");
    for (model, name, value) in EQUILIBRIUM_MODELS {
        let changed = equilibrium_json(&dir, model, None, Some((name, value)));
        let point = changed.operating_point.clone().expect("operating_point");
        let held: Vec<String> = point.keys().map(|c| format!("{c}_eq")).collect();
        let Some(out) = run_edited_script(&dir, model, name, value, &held) else {
            return;
        };
        let (mut eig, mut g) = (Vec::new(), Vec::new());
        for line in out.lines() {
            let mut words = line.split_whitespace();
            match words.next() {
                Some("eig") => {
                    let v = numbers(words);
                    eig.push(Complex::new(v[0], v[1]));
                }
                Some("G") => g.push(numbers(words)[0]),
                Some("q") => {
                    let h = words.next().unwrap().to_string();
                    let theirs = numbers(words)[0];
                    let c = h.strip_suffix("_eq").unwrap();
                    let x = point[c];
                    assert!(
                        (theirs - x).abs() <= 1e-12 * x.abs().max(1e-3),
                        "{model}: {h} = {theirs} in Octave, {x} in symdyn"
                    );
                }
                _ => {}
            }
        }
        let what = format!("{model}: {name} = {value}");
        assert_same_eigenvalues(&json_eigenvalues(&changed), &eig, 1e-9, &what);
        let base = equilibrium_json(&dir, model, None, None);
        let moved = (json_eigenvalues(&base)[0] - json_eigenvalues(&changed)[0]).norm();
        assert!(moved > 1e-6, "{what}: the old q* gives other eigenvalues");
        let zero = &changed.matrices.g.numeric;
        assert_eq!(g.len(), zero.len(), "{what}: G");
        for (theirs, ours) in g.iter().zip(zero) {
            assert!((theirs - ours).abs() <= 1e-9, "{what}: G = {g:?}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 23: the MATLAB export of a model with base motion, run in Octave, builds E2 and
/// symdyn's state space (A, B, D and D1, the feedthrough of u̇), equal to symdyn's to
/// 1e-12 of each matrix's largest entry, on the shear building and the driven pendulum.
#[test]
fn octave_runs_the_base_motion_export_and_agrees_with_symdyn() {
    let dir = crate::support::export::scratch("octave-base-motion", "all");
    for model in ["shear_relative", "pendulum_cart"] {
        let path = format!("tests/fixtures/base_motion/{model}.sdm");
        let der = model_dsl::derive_file(Path::new(&path)).unwrap();
        let script = dir.join(format!("{model}.m"));
        let text = model_dsl::output::render(&der, &ParamValues::new(), Format::Matlab).unwrap();
        std::fs::write(&script, text).unwrap();
        let driver = format!(
            "source('{}');\n\
             m = struct('A', A, 'B', B, 'D', D, 'D1', D1, 'E2', eom.E2);\n\
             for f = fieldnames(m)'\n  x = m.(f{{1}});\n\
             \x20 printf('mat %s %d %d%s\\n', f{{1}}, rows(x), columns(x), sprintf(' %.17g', x(:)));\nend\n",
            script.display()
        );
        let out = match Command::new("octave-cli")
            .args(["--no-gui", "--norc", "--quiet", "--eval", &driver])
            .output()
        {
            Ok(out) => out,
            Err(e) => return consumer_missing("octave-cli", &e.to_string()),
        };
        let stderr = String::from_utf8_lossy(&out.stderr);
        if stderr.contains("package control is not installed") {
            return consumer_missing("Octave's control package", stderr.trim());
        }
        assert!(out.status.success(), "{model}: octave failed:\n{stderr}");
        let sys = der.linear_system(&ParamValues::new()).unwrap();
        let ss = sys.state_space().unwrap();
        let ours = [
            ("A", &ss.a),
            ("B", &ss.b),
            ("D", &ss.d),
            ("D1", &ss.d1),
            ("E2", &sys.e2),
        ];
        let mut seen = 0;
        for line in String::from_utf8(out.stdout).unwrap().lines() {
            let mut words = line.split_whitespace();
            if words.next() != Some("mat") {
                continue;
            }
            let name = words.next().unwrap();
            let v = numbers(words);
            let (_, ours) = ours.iter().find(|(n, _)| *n == name).unwrap();
            assert_eq!(
                (v[0] as usize, v[1] as usize),
                ours.shape(),
                "{model}: {name}"
            );
            let scale = ours.amax().max(f64::MIN_POSITIVE);
            for (k, (t, o)) in v[2..].iter().zip(ours.iter()).enumerate() {
                assert!(
                    (t - o).abs() <= 1e-12 * scale,
                    "{model}: {name} entry {k} is {t} in Octave, {o} in symdyn"
                );
            }
            seen += 1;
        }
        assert_eq!(seen, ours.len(), "{model}: every matrix printed");
    }
}
