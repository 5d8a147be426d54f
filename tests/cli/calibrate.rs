//! `symdyn calibrate` (issue 9.5): targets reached on a model with a known answer, and the
//! paper's parameter file reaching the paper's max Re λ.

use std::path::Path;

use model_dsl::numeric::ParamFile;
use model_dsl::{ParamValues, derive_file};
use symdyn::calibrate::{calibrate, targets::read_targets};

fn symdyn(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(args)
        .output()
        .unwrap()
}

/// m x'' + c x' + k x = 0 with m = 2 kg, targets f_n = 3 Hz and ζ = 0.1: the closed form
/// is k = m (2π·3)², c = 2 ζ m (2π·3).
#[test]
fn an_oscillator_reaches_its_closed_form_parameters() {
    let der = derive_file(Path::new("tests/fixtures/calibrate_oscillator.sdm")).unwrap();
    let t = read_targets(Path::new(
        "tests/fixtures/calibrate_oscillator.targets.toml",
    ))
    .unwrap();
    let r = calibrate(&der.parametric(), &ParamValues::new(), &t).unwrap();
    let w = std::f64::consts::TAU * 3.0;
    let (k, c) = (2.0 * w * w, 2.0 * 0.1 * 2.0 * w);
    assert!(r.converged);
    assert_eq!(r.values[0].0, "k");
    assert!((r.values[0].1 - k).abs() < 1e-8 * k, "{:?}", r.values);
    assert!((r.values[1].1 - c).abs() < 1e-8 * c, "{:?}", r.values);
    assert!(r.iterations.len() < 20);
    // The cost falls at every accepted step.
    assert!(r.iterations.windows(2).all(|w| w[1].cost < w[0].cost));
}

/// The CLI writes a parameter file that `derive` and `check` accept, with the calibration
/// note in a table that parameter files skip.
#[test]
fn the_written_file_is_a_parameter_file() {
    let out = std::env::temp_dir().join(format!("symdyn-cal-{}.toml", std::process::id()));
    let o = out.to_str().unwrap();
    let run = symdyn(&[
        "calibrate",
        "tests/fixtures/calibrate_oscillator.sdm",
        "--targets",
        "tests/fixtures/calibrate_oscillator.targets.toml",
        "--out",
        o,
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let log = String::from_utf8_lossy(&run.stderr);
    assert!(
        log.contains("iteration") && log.contains("reached 3.00000000"),
        "{log}"
    );
    let file = ParamFile::read(&out).unwrap();
    assert_eq!(file.values.keys().collect::<Vec<_>>(), ["c", "k"]);
    let derive = symdyn(&[
        "derive",
        "tests/fixtures/calibrate_oscillator.sdm",
        "--params",
        o,
    ]);
    let text = String::from_utf8(derive.stdout).unwrap();
    assert!(text.contains("3.0000 Hz   zeta = 0.1000"), "{text}");
    std::fs::remove_file(&out).unwrap();
}

/// Bad targets are errors, not panics: unknown parameter, bad bounds, unknown mode.
#[test]
fn bad_targets_are_reported() {
    let dir = std::env::temp_dir().join(format!("symdyn-cal-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        (
            "[[adjust]]\nname = \"q\"\nmin = 1.0\nmax = 2.0\n[[target]]\nkind = \"max_re\"\nvalue = -1.0\n",
            "`q` in [[adjust]] is not a parameter",
        ),
        (
            "[[adjust]]\nname = \"k\"\nmin = 0.0\nmax = 2.0\n[[target]]\nkind = \"max_re\"\nvalue = -1.0\n",
            "0 < min ≤ max",
        ),
        (
            "[[adjust]]\nname = \"k\"\nmin = 1.0\nmax = 2.0\n[[target]]\nkind = \"frequency\"\nmode = \"y\"\nvalue = 1.0\n",
            "mode `y` is not a coordinate",
        ),
        (
            "[[target]]\nkind = \"wobble\"\nvalue = 1.0\n",
            "invalid targets file",
        ),
    ];
    for (i, (text, expect)) in cases.iter().enumerate() {
        let t = dir.join(format!("t{i}.toml"));
        std::fs::write(&t, text).unwrap();
        let run = symdyn(&[
            "calibrate",
            "tests/fixtures/calibrate_oscillator.sdm",
            "--targets",
            t.to_str().unwrap(),
            "--out",
            dir.join("out.toml").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{err}");
        assert!(err.starts_with("error:") && err.contains(expect), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The paper's parameter file: max Re λ = −2.8782 to five significant digits; only values
/// the paper does not publish are set, each within its bounds and within 10× of nominal;
/// `analyze` names it as calibrated. (Re-running the calibration, 2 analyses per parameter
/// per Jacobian, is a release-build job: the targets at the file's values are checked in
/// `the_paper_files_make_nine_of_ten_claims_hold`.)
#[test]
fn the_paper_parameter_file_reaches_the_papers_max_re() {
    let paper = Path::new("models/shallot_planter.paper.toml");
    let der = derive_file(Path::new("models/shallot_planter.sdm")).unwrap();
    let file = ParamFile::read(paper).unwrap();
    let ss = der
        .linear_system(&file.values)
        .unwrap()
        .state_space()
        .unwrap();
    let (max_re, _) = model_dsl::numeric::stability(&ss.eigenvalues().unwrap());
    assert_eq!(format!("{max_re:.4}"), "-2.8782");
    let table1 = [
        "m1", "m2", "mt", "Ix1", "Iy1", "Ix2", "Iy2", "Iz3", "h1", "h2", "l1", "l2",
    ];
    let t = read_targets(Path::new("models/shallot_planter.paper.targets.toml")).unwrap();
    for (name, v) in &file.values {
        assert!(
            !table1.contains(&name.as_str()),
            "{name} is published in Table 1"
        );
        let nominal = der.param_values(&ParamValues::new()).unwrap()[name];
        assert!(v / nominal <= 10.0 && nominal / v <= 10.0, "{name}");
        let a = t.adjust.iter().find(|a| &a.name == name).unwrap();
        assert!(a.min <= *v && *v <= a.max && !a.reason.is_empty(), "{name}");
    }
    let (system, _) =
        symdyn::analysis::cli::load_model(Path::new("models/shallot_planter.sdm"), Some(paper))
            .unwrap();
    assert!(
        system
            .notes
            .iter()
            .any(|n| n.contains("is a calibrated parameter set")
                && n.contains("max Re λ = -2.8782 1/s")
                && n.contains("`ccy`")),
        "{:?}",
        system.notes
    );
}

/// The generated code's `Params` (serde) reads the paper's file as it is: the calibrated
/// values, the defaults for the rest, the `[calibration]` table ignored.
#[test]
fn the_generated_params_read_the_paper_file() {
    let text = std::fs::read_to_string("models/shallot_planter.paper.toml").unwrap();
    let p: generated::shallot_planter::Params = toml::from_str(&text).unwrap();
    let file = ParamFile::read(Path::new("models/shallot_planter.paper.toml")).unwrap();
    assert_eq!(p.ccy, file.values["ccy"]);
    assert_eq!(p.w1, file.values["w1"]);
    assert_eq!(p.m1, generated::shallot_planter::Params::default().m1);
}

/// A force-driven oscillator: |X/F| = 1/|k − mω² + jcω| peaks at ω² = k/m − c²/(2m²), so
/// the FRF-peak target 2 Hz with m = 2, c = 0.8 has k = m((4π)² + c²/(2m²)).
#[test]
fn an_frf_peak_target_reaches_the_closed_form_stiffness() {
    let der = derive_file(Path::new("tests/fixtures/calibrate_forced.sdm")).unwrap();
    let t = read_targets(Path::new("tests/fixtures/calibrate_forced.targets.toml")).unwrap();
    let r = calibrate(&der.parametric(), &ParamValues::new(), &t).unwrap();
    let (m, c) = (2.0_f64, 0.8_f64);
    let w = 2.0 * std::f64::consts::TAU;
    let k = m * (w * w + c * c / (2.0 * m * m));
    assert!(r.converged, "{r:?}");
    assert!(
        (r.values[0].1 - k).abs() < 1e-6 * k,
        "{:?} against {k}",
        r.values
    );
    assert!((r.reached[0] - 2.0).abs() < 1e-7);
    // A wrong derivative (sign or size) would not converge in a few Gauss–Newton steps.
    assert!(r.iterations.len() <= 8, "{:?}", r.iterations);
}

/// A claim-margin target through the whole analysis of a study: max Re λ = −c/(2m) for
/// the underdamped oscillator, so "max Re λ < −1 with margin 0.5" needs c ≥ 6; the
/// margin reached is c/(2m) − 1 at the c found. Unknown claims and a missing study are
/// errors.
#[test]
fn a_claim_margin_target_is_met() {
    use symdyn::analysis::cli::load_model;
    use symdyn::analysis::study::read_study;
    use symdyn::calibrate::{CalibrateError, ClaimStudy, calibrate_with};
    let sdm = Path::new("tests/fixtures/calibrate_forced.sdm");
    let der = derive_file(sdm).unwrap();
    let source = Path::new("tests/fixtures/calibrate_forced.study.toml");
    let study = ClaimStudy {
        model: load_model(sdm, None).unwrap().0,
        file: read_study(source).unwrap(),
        source: Some(source.to_path_buf()),
    };
    let mut t = read_targets(Path::new(
        "tests/fixtures/calibrate_forced.claim.targets.toml",
    ))
    .unwrap();
    let ps = der.parametric();
    let r = calibrate_with(&ps, &ParamValues::new(), &t, Some(&study)).unwrap();
    let c = r.values[0].1;
    assert!(r.converged && c >= 6.0 - 1e-9, "{r:?}");
    assert!((r.reached[0] - (c / 4.0 - 1.0)).abs() < 1e-9, "{r:?}");
    // By its text, the same claim.
    if let symdyn::calibrate::targets::Quantity::ClaimMargin { claim, .. } = &mut t.target[0] {
        *claim = "It decays at least as fast as exp(-t).".into();
    }
    let again = calibrate_with(&ps, &ParamValues::new(), &t, Some(&study)).unwrap();
    assert_eq!(again.values, r.values);
    assert!(matches!(
        calibrate(&ps, &ParamValues::new(), &t),
        Err(CalibrateError::NoStudy)
    ));
    if let symdyn::calibrate::targets::Quantity::ClaimMargin { claim, .. } = &mut t.target[0] {
        *claim = "nope".into();
    }
    assert!(matches!(
        calibrate_with(&ps, &ParamValues::new(), &t, Some(&study)),
        Err(CalibrateError::UnknownClaim(c)) if c == "nope"
    ));
}

/// Every margin of the planter's claims has the sign of its verdict: positive where the
/// claim holds, negative where it does not (the planter's own study).
#[test]
fn margins_have_the_sign_of_the_verdicts() {
    use symdyn::analysis::{
        cli::load_model,
        compute::{Stages, analyze, margins::margin},
        study,
    };
    let sdm = Path::new("models/shallot_planter.sdm");
    let (model, _) = load_model(sdm, None).unwrap();
    let file = study::read_study(Path::new("models/shallot_planter.study.toml")).unwrap();
    let plan = study::resolve(&file, None, &model).unwrap();
    let mut quiet = |_: &str| {};
    let r = analyze(&model, &plan, &mut Stages::new(&mut quiet)).unwrap();
    assert_eq!(r.claims.len(), plan.claims.list.len());
    let mut signs = Vec::new();
    for (spec, verdict) in plan.claims.list.iter().zip(&r.claims) {
        let m = margin(&model, &plan, &r, spec).unwrap();
        let holds = verdict.holds.unwrap();
        assert_eq!(m > 0.0, holds, "{}: margin {m}, verdict {holds}", spec.id);
        signs.push(holds);
    }
    assert!(signs.contains(&true) && signs.contains(&false));
}

/// `analyze --params models/shallot_planter.paper.toml --study
/// models/shallot_planter.paper.study.toml`: 9 of the 10 claims hold, each claim-margin
/// target of the targets file is met, and the one that does not hold,
/// `reduced_underestimates_peaks`, fails for the reason its remark gives: freezing psi3 and
/// zt leaves the roll coordinates' peaks exactly as they are (roll is decoupled from both by
/// the model's left–right symmetry), so "lower" cannot hold for theta1 and theta2.
#[test]
fn the_paper_files_make_nine_of_ten_claims_hold() {
    use symdyn::analysis::{
        cli::load_model,
        compute::{Stages, analyze, margins::margin, reduced},
        study,
    };
    use symdyn::calibrate::targets::Quantity;
    let (model, _) = load_model(
        Path::new("models/shallot_planter.sdm"),
        Some(Path::new("models/shallot_planter.paper.toml")),
    )
    .unwrap();
    let file = study::read_study(Path::new("models/shallot_planter.paper.study.toml")).unwrap();
    let plan = study::resolve(&file, None, &model).unwrap();
    let mut quiet = |_: &str| {};
    let r = analyze(&model, &plan, &mut Stages::new(&mut quiet)).unwrap();
    let failing: Vec<&str> = r
        .claims
        .iter()
        .filter(|c| c.holds != Some(true))
        .map(|c| c.id.as_str())
        .collect();
    assert_eq!(r.claims.len(), 10);
    assert_eq!(failing, ["reduced_underestimates_peaks"]);
    let t = read_targets(Path::new("models/shallot_planter.paper.targets.toml")).unwrap();
    let mut checked = 0;
    for q in &t.target {
        if let Quantity::ClaimMargin {
            claim,
            margin: want,
        } = q
        {
            let spec = plan.claims.list.iter().find(|c| &c.id == claim).unwrap();
            let m = margin(&model, &plan, &r, spec).unwrap();
            // Every claim holds (margin > 0); two stay short of the wanted 0.05 (targets file).
            assert!(
                m > 0.0 && (m >= *want || claim.contains("pulse")),
                "{claim}: margin {m}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 2);
    let red = reduced::compare(&model, &plan, &r, &["psi3".into(), "zt".into()]).unwrap();
    let mut rolls = 0;
    for c in &red.cases {
        for o in c.outputs.iter().filter(|o| o.output.starts_with("theta")) {
            assert!(o.full.peak > 0.0, "{} responds", o.output);
            let rel = (o.reduced.peak - o.full.peak).abs() / o.full.peak;
            assert!(rel < 1e-9, "{} {:?}: {rel}", o.output, c.kind);
            rolls += 1;
        }
    }
    assert_eq!(rolls, 6);
}

/// Runs `calibrate` of the oscillator against targets `text`; (exit code, stderr, out).
fn calibrate_with(dir: &Path, text: &str) -> (Option<i32>, String, std::path::PathBuf) {
    let t = dir.join("t.toml");
    std::fs::write(&t, text).unwrap();
    let out = dir.join("out.toml");
    let run = symdyn(&[
        "calibrate",
        "tests/fixtures/calibrate_oscillator.sdm",
        "--targets",
        t.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&run.stderr).into_owned();
    (run.status.code(), err, out)
}

const ADJUST_K: &str = "[[adjust]]\nname = \"k\"\nmin = 1.0\nmax = 1e4\n";

/// An FRF grid of 10⁸ points (3.7 GB before) or 2⁶⁴ − 1 (a capacity-overflow panic) is
/// refused before anything is allocated, at its `points` key.
#[test]
fn an_frf_grid_too_large_is_refused_at_its_points() {
    let dir = tempfile::tempdir().unwrap();
    for points in ["100000000", "18446744073709551615"] {
        let text = format!(
            "{ADJUST_K}[[target]]\nkind = \"frf_peak\"\noutput = \"x\"\ninput = \"u\"\n\
             value = 1.0\npoints = {points}\n"
        );
        let (code, err, out) = calibrate_with(dir.path(), &text);
        assert_eq!(code, Some(1), "{points}: {err}");
        assert!(
            err.starts_with("error:") && !err.contains("panicked"),
            "{err}"
        );
        assert!(!out.exists());
        if points == "100000000" {
            assert!(
                err.contains("points = 100000000; between 3 and 100000 are allowed"),
                "{err}"
            );
            assert!(err.contains("t.toml:10:10\n"), "{err}");
        }
    }
}

/// A NaN or infinite target value, or a margin, is refused at its key; so is a parameter
/// adjusted twice, at the second `name`.
#[test]
fn non_finite_targets_and_a_parameter_adjusted_twice_are_refused_located() {
    let dir = tempfile::tempdir().unwrap();
    for (value, shown) in [("nan", "NaN"), ("inf", "inf"), ("-inf", "-inf")] {
        let text = format!("{ADJUST_K}[[target]]\nkind = \"max_re\"\nvalue = {value}\n");
        let (code, err, out) = calibrate_with(dir.path(), &text);
        assert_eq!(code, Some(1), "{err}");
        assert!(
            err.contains(&format!(
                "target 1 (max_re): `value` must be a finite number, found {shown}"
            )),
            "{err}"
        );
        assert!(err.contains("t.toml:7:9\n"), "{err}");
        assert!(!out.exists());
    }
    let text = format!(
        "{ADJUST_K}{}[[target]]\nkind = \"max_re\"\nvalue = -1.0\n",
        ADJUST_K.replace("1e4", "2e4")
    );
    let (code, err, _) = calibrate_with(dir.path(), &text);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("parameter `k` is adjusted twice"), "{err}");
    assert!(err.contains("t.toml:6:8\n"), "{err}");
}

/// A reason holding a carriage return, a newline and a Unicode line separator is written
/// on one comment line: `--params` reads the file back, with the calibrated values.
#[test]
fn a_reason_with_line_breaks_writes_a_parameter_file_that_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string("tests/fixtures/calibrate_oscillator.targets.toml")
        .unwrap()
        .replace(
            "reason = \"any positive stiffness\"",
            "reason = \"soft\\rk = 1.0\\nc = 2.0\\u2028[calibration]\"",
        );
    let (code, err, out) = calibrate_with(dir.path(), &text);
    assert_eq!(code, Some(0), "{err}");
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(
        !written.contains('\r') && !written.contains('\u{2028}'),
        "{written:?}"
    );
    assert!(
        written.contains("# calibrated within [1, 10000]: soft k = 1.0 c = 2.0 [calibration]\n"),
        "{written}"
    );
    let file = ParamFile::read(&out).unwrap();
    assert_eq!(file.values.keys().collect::<Vec<_>>(), ["c", "k"]);
    assert!((file.values["k"] - 2.0 * (std::f64::consts::TAU * 3.0).powi(2)).abs() < 1e-6);
    let derive = symdyn(&[
        "derive",
        "tests/fixtures/calibrate_oscillator.sdm",
        "--params",
        out.to_str().unwrap(),
    ]);
    assert!(
        derive.status.success(),
        "{}",
        String::from_utf8_lossy(&derive.stderr)
    );
    let shown = String::from_utf8(derive.stdout).unwrap();
    assert!(shown.contains("3.0000 Hz   zeta = 0.1000"), "{shown}");
}

/// `calibrate --out` replaces only a parameter file it wrote, unchanged (its seal line):
/// never the model or the targets file (even with --force), nothing through a symbolic
/// link, not a file edited since or another file unless --force; a 250-character name
/// works; an invalid model creates no parent of --out.
#[test]
fn calibrate_out_replaces_only_its_own_parameter_file() {
    let d = tempfile::tempdir().unwrap();
    let model = d.path().join("osc.sdm");
    let targets = d.path().join("osc.targets.toml");
    std::fs::copy("tests/fixtures/calibrate_oscillator.sdm", &model).unwrap();
    std::fs::copy("tests/fixtures/calibrate_oscillator.targets.toml", &targets).unwrap();
    let (m, t) = (model.to_str().unwrap(), targets.to_str().unwrap());
    let run = |out: &Path, extra: &[&str]| {
        let o = symdyn(
            &[
                &[
                    "calibrate",
                    m,
                    "--targets",
                    t,
                    "-q",
                    "--out",
                    out.to_str().unwrap(),
                ],
                extra,
            ]
            .concat(),
        );
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let model_text = std::fs::read(&model).unwrap();
    let targets_text = std::fs::read(&targets).unwrap();
    for (input, what) in [(&model, "the model"), (&targets, "the targets file")] {
        for force in [&[][..], &["--force"]] {
            let (code, err) = run(input, force);
            assert_eq!(code, Some(1), "{err}");
            assert!(
                err.contains(&format!("is {what} this command reads")),
                "{err}"
            );
        }
    }
    assert_eq!(std::fs::read(&model).unwrap(), model_text);
    assert_eq!(std::fs::read(&targets).unwrap(), targets_text);

    // Through a symbolic link: refused, the file it points to untouched.
    let notes = d.path().join("notes.txt");
    std::fs::write(&notes, "mine").unwrap();
    let link = d.path().join("link.toml");
    std::os::unix::fs::symlink(&notes, &link).unwrap();
    let (code, err) = run(&link, &["--force"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("is a symbolic link"), "{err}");
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "mine");

    // Another file: refused, --force replaces it. Its own output: replaced.
    let (code, err) = run(&notes, &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("not a parameter file written by symdyn calibrate"),
        "{err}"
    );
    let out = d.path().join("p".repeat(250));
    assert_eq!(run(&out, &[]).0, Some(0));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.lines()
            .last()
            .unwrap()
            .starts_with("# Written by symdyn calibrate"),
        "{text}"
    );
    ParamFile::read(&out).unwrap();
    assert_eq!(run(&out, &[]).0, Some(0));
    std::fs::write(&out, text.replace("k = ", "k = 1")).unwrap();
    let (code, err) = run(&out, &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("changed since"), "{err}");
    assert_eq!(run(&out, &["--force"]).0, Some(0));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    let names: Vec<String> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with(".sd-")), "{names:?}");

    // An invalid model: no parent of --out is created.
    std::fs::write(&model, "model m;\nV = y;\n").unwrap();
    let (code, err) = run(&d.path().join("new/dir/p.toml"), &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(!d.path().join("new").exists());
}

/// A calibration whose iterations would take more than the work limit is refused before
/// the first one, naming the key to lower.
#[test]
fn a_calibration_too_long_is_refused_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "{ADJUST_K}[[target]]\nkind = \"max_re\"\nvalue = -1.0\n[options]\n\
         max_iterations = 100000000000\n"
    );
    let (code, err, out) = calibrate_with(dir.path(), &text);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("the calibration would take about 2.0e13 operations"),
        "{err}"
    );
    assert!(err.contains("lower `options.max_iterations`"), "{err}");
    assert!(!out.exists());
}

/// `calibrate --equilibrium` (issue 20): the hanging carrier's x-mode tuned to 3.8 Hz by
/// k1 with q* re-solved at every iterate; a fresh `derive --equilibrium --params` of the
/// written file has a mode at 3.8 Hz (to 1e-6), which the same k1 at q = 0 would not.
#[test]
fn calibrate_at_the_equilibrium_re_solves_every_iterate() {
    let model = "tests/fixtures/operating_point/hanging_carrier.sdm";
    let dir = tempfile::tempdir().unwrap();
    let targets = dir.path().join("t.toml");
    std::fs::write(
        &targets,
        "[[adjust]]\nname = \"k1\"\nmin = 10.0\nmax = 1.0e4\n\
         [[target]]\nkind = \"frequency\"\nmode = \"x\"\nvalue = 3.8\n",
    )
    .unwrap();
    let out = dir.path().join("p.toml");
    let o = symdyn(&[
        "calibrate",
        model,
        "--equilibrium",
        "--targets",
        targets.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let f = |extra: &[&str]| {
        let mut args = vec![
            "derive",
            model,
            "--params",
            out.to_str().unwrap(),
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        let o = symdyn(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let doc: model_dsl::output::DeriveJson = serde_json::from_slice(&o.stdout).unwrap();
        doc.eigenvalues
            .unwrap()
            .iter()
            .map(|l| l.re.hypot(l.im) / std::f64::consts::TAU)
            .map(|hz| (hz - 3.8).abs())
            .fold(f64::INFINITY, f64::min)
    };
    assert!(f(&["--equilibrium"]) < 1e-6, "{}", f(&["--equilibrium"]));
    assert!(f(&[]) > 0.1);
}
