//! End-to-end tests of `symdyn analyze`: the binary runs on the shallot planter and on a
//! quarter car into temporary directories, and the files' contents are checked against
//! independent computations (hand-assembled matrices, closed forms, `symdyn derive`).

use std::path::{Path, PathBuf};

use crate::support::analyze::*;
use nalgebra::{Complex, DVector};
use serde_json::Value;
use symdyn::analysis::{compute::frf, study::system::System};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn analyze(args: &[&str]) -> (bool, String) {
    let mut a = vec!["analyze", "--quiet"];
    a.extend_from_slice(args);
    let (ok, _, err) = symdyn(&a);
    assert!(!err.contains("panicked"), "{err}");
    (ok, err)
}

#[test]
fn shallot_planter_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let model = root().join("models/shallot_planter.sdm");
    let (ok, err) = analyze(&[model.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    // No temporary directories are left beside the report.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n != "report")
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    let summary = read_json(&out.join("summary.json"));
    let sys = planter_system(&PLANTER);
    let ss = sys.state_space().unwrap();
    let states = ss.states.clone();

    // Eigenvalues equal those of the independently assembled state space …
    let eig = ss.eigenvalues().unwrap();
    let got = summary["eigenvalues"].as_array().unwrap();
    assert_eq!(got.len(), 16);
    for (g, l) in got.iter().zip(&eig) {
        let (re, im) = (g["re"].as_f64().unwrap(), g["im"].as_f64().unwrap());
        assert!((re - l.re).abs() < 1e-9 * l.norm(), "{re} vs {}", l.re);
        assert!((im - l.im).abs() < 1e-9 * l.norm(), "{im} vs {}", l.im);
        let f = g["freq_hz"].as_f64().unwrap();
        assert!((f - l.norm() / (2.0 * std::f64::consts::PI)).abs() < 1e-9);
        let z = g["damping_ratio"].as_f64().unwrap();
        assert!((z + l.re / l.norm()).abs() < 1e-9);
    }
    // … and those of `symdyn derive --format json`.
    let (ok, derived, err) = symdyn(&["derive", model.to_str().unwrap(), "--format", "json"]);
    assert!(ok, "{err}");
    let derived: Value = serde_json::from_str(&derived).unwrap();
    let deig = derived["eigenvalues"].as_array().unwrap();
    assert_eq!(deig.len(), got.len());
    for (g, d) in got.iter().zip(deig) {
        for key in ["re", "im"] {
            let (a, b) = (g[key].as_f64().unwrap(), d[key].as_f64().unwrap());
            assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "{key}: {a} vs {b}");
        }
    }
    let max_re = summary["max_re_eigenvalue"].as_f64().unwrap();
    assert!((max_re - eig.iter().map(|l| l.re).fold(f64::MIN, f64::max)).abs() < 1e-12);
    assert!(
        (max_re + 1.13).abs() < 0.01,
        "spec: max Re ≈ −1.13, got {max_re}"
    );

    // eigenvalues.csv holds the same numbers.
    let ecsv = Csv::read(&out.join("eigenvalues.csv"));
    assert_eq!(ecsv.rows.len(), 16);
    for (r, l) in ecsv.col("re").iter().zip(&eig) {
        assert!((r - l.re).abs() < 1e-9 * l.norm());
    }

    // frf.csv: header freq_hz + states, ≥ 200 log-spaced points on [0.1, 20] Hz, and each
    // magnitude equals |C (jωI − A)⁻¹ B w + D w| with w = heave (q1..q4) from the
    // hand-assembled model.
    let fcsv = Csv::read(&out.join("frf.csv"));
    assert_eq!(fcsv.header[0], "freq_hz");
    assert_eq!(&fcsv.header[1..], &states[..]);
    let freqs = fcsv.col("freq_hz");
    assert!(freqs.len() >= 200);
    assert!((freqs[0] - 0.1).abs() < 1e-12 && (freqs[freqs.len() - 1] - 20.0).abs() < 1e-9);
    let ratios: Vec<f64> = freqs.windows(2).map(|w| w[1] / w[0]).collect();
    assert!(ratios.iter().all(|r| (r - ratios[0]).abs() < 1e-9));
    let mut w = DVector::zeros(10);
    for i in 0..4 {
        w[i] = 1.0;
    }
    for &row in &[0usize, 57, 199, freqs.len() - 1] {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * freqs[row]);
        let h = frf::transfer(&ss, s).unwrap() * w.map(|x| Complex::new(x, 0.0));
        for (j, name) in states.iter().enumerate() {
            let got = fcsv.rows[row][j + 1];
            assert!(
                (got - h[j].norm()).abs() <= 1e-9 * (1.0 + h[j].norm()),
                "{name} at {} Hz",
                freqs[row]
            );
        }
    }
    // frf_peak_hz refines the argmax of each column; ψ3 and the rolls do not respond to heave.
    for name in &states {
        let col = fcsv.col(name);
        let (imax, vmax) = col
            .iter()
            .enumerate()
            .fold((0, f64::MIN), |a, (i, &v)| if v > a.1 { (i, v) } else { a });
        let pk = &summary["frf_peak_hz"][name];
        if [
            "psi3",
            "theta1",
            "theta2",
            "dot(psi3)",
            "dot(theta1)",
            "dot(theta2)",
        ]
        .contains(&name.as_str())
        {
            assert!(pk.is_null(), "{name}: {pk}");
            assert!(vmax < 1e-9);
        } else {
            // Refined between the grid neighbours of the grid's argmax.
            let f = pk.as_f64().unwrap();
            assert!(
                imax > 0 && imax + 1 < freqs.len(),
                "{name}: peak at the grid's end"
            );
            assert!(
                freqs[imax - 1] < f && f < freqs[imax + 1],
                "{name}: {f} vs grid {}",
                freqs[imax]
            );
        }
    }
    let fz1 = summary["frf_peak_hz"]["z1"].as_f64().unwrap();
    assert!((0.5..=2.0).contains(&fz1), "{fz1}");

    // Time series: time, the inputs, the 16 outputs, then input rates; 20 s at 1 kHz.
    let mut rms_from_csv = std::collections::BTreeMap::new();
    for case in ["harmonic", "random", "pulse"] {
        let ts = Csv::read(&out.join(format!("timeseries_{case}.csv")));
        assert_eq!(ts.header[0], "time_s");
        assert_eq!(&ts.header[1..11], &ss.inputs[..]);
        assert_eq!(&ts.header[11..27], &states[..]);
        assert_eq!(ts.rows.len(), 20_001);
        let t = ts.col("time_s");
        assert!((t[20_000] - 20.0).abs() < 1e-9 && (t[1] - 1e-3).abs() < 1e-15);
        // The rear wheels meet the terrain 2·l1/v after the front ones (v = 1 m/s in the
        // study), the left and right tracks differ, and q10 is driven.
        let lag = (2.0 * PLANTER.l1 / 1.0 * 1000.0_f64).round() as usize;
        let (q1, q2, q3, q4) = (ts.col("q1"), ts.col("q2"), ts.col("q3"), ts.col("q4"));
        for k in 0..t.len() {
            let f1 = if k >= lag { q1[k - lag] } else { 0.0 };
            let f2 = if k >= lag { q2[k - lag] } else { 0.0 };
            assert!(
                (q3[k] - f1).abs() < 1e-15 && (q4[k] - f2).abs() < 1e-15,
                "{case} k={k}"
            );
        }
        assert!(ts.col("q10").iter().any(|v| v.abs() > 1.0));
        if case != "pulse" {
            assert!(q1.iter().zip(&q2).any(|(a, b)| (a - b).abs() > 1e-4));
        }
        // The velocities in y are the derivatives of the displacements (y = C x + D u
        // includes M⁻¹E1 u): compare with central differences away from input kinks.
        let (z1, dz1) = (ts.col("z1"), ts.col("dot(z1)"));
        let scale = dz1.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let mut worst: f64 = 0.0;
        for k in 1..t.len() - 1 {
            worst = worst.max(((z1[k + 1] - z1[k - 1]) / 2e-3 - dz1[k]).abs());
        }
        assert!(worst < 2e-3 * scale, "{case}: {worst} vs {scale}");
        // RMS and peak recomputed from the CSV match rms_peak.csv and summary.json.
        for name in &states {
            let y = ts.col(name);
            let rms = (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt();
            let peak = y.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let srms = summary["rms"][case][name].as_f64().unwrap();
            let speak = summary["peak"][case][name].as_f64().unwrap();
            assert!(
                rel(rms, srms, 1e-300) < 1e-9 || (rms < 1e-300 && srms < 1e-300),
                "{case} {name}"
            );
            assert!(
                (peak - speak).abs() <= 1e-12 * speak.max(1e-300),
                "{case} {name}"
            );
            rms_from_csv.insert((case, name.clone()), rms);
        }
    }
    let rp = Csv::read(&out.join("rms_peak.csv"));
    assert_eq!(rp.header, ["case", "output", "rms", "peak", "crest_factor"]);
    assert_eq!(rp.rows.len(), 48);

    // Free responses: bounded by the perturbation and decayed after 10 s.
    for c in ["z1", "phi1", "z2", "zt"] {
        let fr = Csv::read(&out.join(format!("free_{c}.csv")));
        let y = fr.col(c);
        assert!((y[0] - 1e-4).abs() < 1e-18);
        let tail = y[y.len() - 1000..]
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(tail < 1e-8, "{c}: {tail}");
    }

    // Claims: present with verdicts; stability holds, the paper's number does not.
    let claims = summary["claims"].as_array().unwrap();
    let get = |id: &str| {
        claims
            .iter()
            .find(|c| c["id"] == id)
            .unwrap_or_else(|| panic!("{id}"))
    };
    assert_eq!(get("stable")["holds"], Value::Bool(true));
    assert_eq!(get("max_re_value")["holds"], Value::Bool(false));
    assert!(
        get("max_re_value")["evidence"]
            .as_str()
            .unwrap()
            .contains("does not publish")
    );
    assert_eq!(get("body_resonance_band")["holds"], Value::Bool(true));
    for c in claims {
        assert!(c["holds"].is_boolean(), "{c}");
        assert!(!c["evidence"].as_str().unwrap().is_empty());
    }

    // The report embeds every figure, and every figure is a real image of its stated size.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for section in [
        "## 1. Stability",
        "## 2. Free response",
        "## 3. Terrain",
        "## 4. Time",
        "## 5. RMS",
        "## 6. Frequency",
        "## 7. The paper",
        "## 8. Run time",
    ] {
        assert!(md.contains(section), "{section}");
    }
    for stem in symdyn::analysis::report::figures::FIGURES
        .iter()
        .map(|f| f.stem)
    {
        let rel_png = format!("figures/{stem}.png");
        assert!(md.contains(&format!("]({rel_png})")), "{stem} not embedded");
        let (w, h) = png_size(&out.join(&rel_png));
        assert!(w >= 800 && h >= 600, "{stem}: {w}×{h}");
        let svg = std::fs::read_to_string(out.join(format!("figures/{stem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("</svg>"));
        assert!(svg.contains("<text"), "{stem}.svg has no text");
    }
    assert!(md.contains("max Re(λ) = -1.13"));
    assert!(md.contains("does not hold"));
}

fn quarter_car_json(dir: &Path) -> PathBuf {
    let p = dir.join("quarter_car.json");
    std::fs::write(&p, derive_json(&quarter_car(), quarter_car_declarations())).unwrap();
    p
}

#[test]
fn harmonic_steady_state_amplitude_is_frf_times_amplitude() {
    // Quarter car, road sine of amplitude A = 0.01 m, wavelength 2 m at 1 m/s: f = 0.5 Hz.
    // After 40 s the transient has decayed by e^(−σ·30) < 1e-30 (slowest σ ≈ 2.4 1/s), so the
    // last 10 s (5 whole periods) are steady state. Least-squares projection on sin and cos
    // over whole periods gives the amplitude without sampling error; the only error left is
    // the linear interpolation of the input between samples, relative (ωh)²/12 ≈ 1e-6, hence
    // the 1e-5 tolerance.
    // The model is models/quarter_car.sdm (tyre damping 50 N·s/m, so u̇ enters B and D);
    // the reference FRF comes from the hand-assembled matrices.
    let dir = tempfile::tempdir().unwrap();
    let model = root().join("models/quarter_car.sdm");
    let study = dir.path().join("qc.study.toml");
    std::fs::write(
        &study,
        "speed = 1.0\nduration = 40.0\n[harmonic]\nwavelength = 2.0\namplitude = 0.01\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let (ok, err) = analyze(&[
        model.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--study",
        study.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let ts = Csv::read(&out.join("timeseries_harmonic.csv"));
    let t = ts.col("time_s");
    let n = t.len();
    let window = 10_000; // 10 s = 5 periods at 0.5 Hz
    let w = 2.0 * std::f64::consts::PI * 0.5;
    let sys = quarter_car_with_tyre_damping(50.0);
    let ss = sys.state_space().unwrap();
    assert!(ss.d[(3, 0)] > 0.0, "the rate feed-through is exercised");
    let h = frf::transfer(&ss, Complex::new(0.0, w)).unwrap();
    // The input itself is the pure sine: its RMS over whole periods is A/√2.
    let zr = ts.col("zr");
    let rms_in = (zr[n - window..].iter().map(|v| v * v).sum::<f64>() / window as f64).sqrt();
    assert!(rel(rms_in, 0.01 / 2f64.sqrt(), 0.0) < 1e-9, "{rms_in}");
    for (j, name) in ss.states.iter().enumerate() {
        let y = ts.col(name);
        let (mut a, mut b) = (0.0, 0.0);
        for k in n - window..n {
            a += y[k] * (w * t[k]).sin();
            b += y[k] * (w * t[k]).cos();
        }
        let amp = 2.0 / window as f64 * (a * a + b * b).sqrt();
        let expect = h[(j, 0)].norm() * 0.01;
        assert!(rel(amp, expect, 0.0) < 1e-5, "{name}: {amp} vs {expect}");
        // And the output's RMS over those periods is amplitude/√2.
        let rms = (y[n - window..].iter().map(|v| v * v).sum::<f64>() / window as f64).sqrt();
        assert!(
            rel(rms, expect / 2f64.sqrt(), 0.0) < 1e-5,
            "{name}: rms {rms}"
        );
    }
    // The suspended mass's resonance lies near sqrt(ks/ms)/2π ≈ 1.3 Hz.
    let summary = read_json(&out.join("summary.json"));
    let f = summary["frf_peak_hz"]["zs"].as_f64().unwrap();
    assert!((1.0..1.6).contains(&f), "{f}");
}

#[test]
fn any_model_runs_with_defaults_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let model = quarter_car_json(dir.path());
    let out = dir.path().join("out");
    let (ok, err) = analyze(&[model.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    let summary = read_json(&out.join("summary.json"));
    assert!(summary["study"]["source"].is_null());
    let notes: Vec<&str> = summary["study"]["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("no `[[terrain]]`") && n.contains("zr"))
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("defaults derived from the model"));
    // Claims come from the study file: without one there are none, and no claims section.
    assert_eq!(summary["claims"], Value::Array(Vec::new()));
    assert!(!md.contains("claims against our numbers"));
    // Sections are numbered without a gap: Run time follows the frequency response.
    assert!(md.contains("## 6. Frequency response") && md.contains("## 7. Run time"));
    // Two coordinates → four outputs in every CSV; pulse peak of zs recomputed.
    let ts = Csv::read(&out.join("timeseries_pulse.csv"));
    assert_eq!(
        ts.header,
        ["time_s", "zr", "zs", "zu", "dot(zs)", "dot(zu)", "dot(zr)"]
    );
    let zr = ts.col("zr");
    assert!(
        (zr.iter().fold(0.0f64, |a, v| a.max(*v)) - 0.05).abs() < 1e-6,
        "pulse height"
    );
    // The free response perturbs both coordinates (the first min(4, n)).
    assert!(out.join("free_zs.csv").is_file() && out.join("free_zu.csv").is_file());
    let fr = Csv::read(&out.join("free_zu.csv"));
    assert!((fr.col("zu")[0] - 1e-4).abs() < 1e-18);
    // A second run replaces the report in place and reproduces the random case exactly
    // (same seed).
    let before = std::fs::read(out.join("timeseries_random.csv")).unwrap();
    let (ok, err) = analyze(&[model.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    let max_re = read_json(&out.join("summary.json"))["max_re_eigenvalue"].as_f64();
    assert!(max_re.unwrap() < 0.0);
    assert_eq!(
        before,
        std::fs::read(out.join("timeseries_random.csv")).unwrap()
    );
    // Another seed gives another profile.
    let study = dir.path().join("seed.study.toml");
    std::fs::write(&study, "[random]\nseed = 7\n").unwrap();
    let out2 = dir.path().join("out2");
    let (ok, err) = analyze(&[
        model.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
        "--study",
        study.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert_ne!(
        before,
        std::fs::read(out2.join("timeseries_random.csv")).unwrap()
    );
}

#[test]
fn bad_inputs_fail_cleanly_without_leaving_a_report() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let model = quarter_car_json(d);
    let m = model.to_str().unwrap();
    let out = d.join("out");
    let o = out.to_str().unwrap();

    let (ok, err) = analyze(&[d.join("missing.sdm").to_str().unwrap(), "--out", o]);
    assert!(!ok && err.contains("does not exist"), "{err}");

    let broken = d.join("broken.sdm");
    std::fs::write(
        &broken,
        "model broken {\n  coordinate x [m];\n  T = 1/2 * m * dot(x)^2\n",
    )
    .unwrap();
    let (ok, err) = analyze(&[broken.to_str().unwrap(), "--out", o]);
    assert!(!ok && err.contains("broken.sdm"), "{err}");

    let bad_json = d.join("bad.json");
    std::fs::write(&bad_json, "{\"coordinates\": [\"x\"]").unwrap();
    let (ok, err) = analyze(&[bad_json.to_str().unwrap(), "--out", o]);
    assert!(!ok && err.contains("JSON"), "{err}");

    let study = d.join("bad.study.toml");
    std::fs::write(&study, "speed = 1.0\n[pulse]\nheigth = 0.1\n").unwrap();
    let (ok, err) = analyze(&[m, "--out", o, "--study", study.to_str().unwrap()]);
    assert!(
        !ok && err.contains("heigth") && err.contains("bad.study.toml"),
        "{err}"
    );

    let study2 = d.join("bad2.study.toml");
    std::fs::write(&study2, "[[terrain]]\ninput = \"q1\"\n").unwrap();
    let (ok, err) = analyze(&[m, "--out", o, "--study", study2.to_str().unwrap()]);
    assert!(!ok && err.contains("`q1`") && err.contains("zr"), "{err}");

    let file = d.join("a_file");
    std::fs::write(&file, "x").unwrap();
    let (ok, err) = analyze(&[m, "--out", file.to_str().unwrap()]);
    assert!(!ok && err.contains("not a directory"), "{err}");

    let user_dir = d.join("precious");
    std::fs::create_dir(&user_dir).unwrap();
    std::fs::write(user_dir.join("thesis.tex"), "keep me").unwrap();
    let (ok, err) = analyze(&[m, "--out", user_dir.to_str().unwrap()]);
    assert!(!ok && err.contains("refusing"), "{err}");
    assert_eq!(
        std::fs::read_to_string(user_dir.join("thesis.tex")).unwrap(),
        "keep me"
    );

    let (ok, err) = analyze(&[m, "--out", o, "--params", study.to_str().unwrap()]);
    assert!(!ok && err.contains("--params"), "{err}");

    // Nothing was written: no report, no temporary directories.
    assert!(!out.exists());
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");
}

#[test]
fn params_file_changes_the_analysis() {
    // Doubling the tractor's front wheel stiffness through --params moves the eigenvalues
    // exactly as in the hand-assembled model with the same change.
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("stiff.toml");
    std::fs::write(&params, "kwf = 60e3\n").unwrap();
    let out = dir.path().join("out");
    let model = root().join("models/shallot_planter.sdm");
    let (ok, err) = analyze(&[
        model.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--params",
        params.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let summary = read_json(&out.join("summary.json"));
    let mut p = PLANTER;
    p.kwf = 60e3;
    let ss = System::from_linear_system(planter_system(&p), &planter_declarations())
        .unwrap()
        .ss;
    for (g, l) in summary["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .zip(ss.eigenvalues().unwrap())
    {
        assert!((g["re"].as_f64().unwrap() - l.re).abs() < 1e-9 * l.norm());
        assert!((g["im"].as_f64().unwrap() - l.im).abs() < 1e-9 * l.norm());
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("kwf = 60000"), "the report names the override");
}

#[test]
fn progress_and_timings_per_stage_on_stderr_and_in_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let model = quarter_car_json(dir.path());
    let out = dir.path().join("out");
    let (ok, _, err) = symdyn(&[
        "analyze",
        model.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let summary = read_json(&out.join("summary.json"));
    let timings = summary["timings_ms"].as_array().unwrap();
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for stage in [
        "load model",
        "modal analysis",
        "discretization (expm)",
        "free response",
        "excitation profiles",
        "simulation (3 cases)",
        "frequency response",
        "figures + CSV (2 threads)",
    ] {
        let line = err
            .lines()
            .find(|l| l.trim_start().starts_with(stage))
            .unwrap_or_else(|| panic!("no progress line for {stage}: {err}"));
        assert!(line.trim_end().ends_with("ms"), "{line}");
        let t = timings.iter().find(|t| t["stage"] == stage).unwrap();
        assert!(t["ms"].as_f64().unwrap() >= 0.0);
        assert!(
            md.contains(&format!("| {stage} |")),
            "{stage} missing in report"
        );
    }
    assert!(err.contains("wrote") && err.contains("report.md"));
    // A study without claims: the last line says nothing about claims ("0 of 0 hold").
    let last = err.lines().last().unwrap();
    assert!(
        last.starts_with("wrote ") && last.ends_with(" 1/s"),
        "{last}"
    );
}
