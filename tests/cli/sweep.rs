//! `symdyn sweep` (issue 9.6): each sample's numbers against the closed form of a
//! base-excited oscillator, and the sampling's reproducibility and distributions.

use crate::support::cli::symdyn_ok;
use std::path::Path;

use model_dsl::ParamValues;
use symdyn::sweep::spec::{Spec, read_spec};
use symdyn::sweep::{SweepPlan as Plan, evaluate, run, samples};

fn oscillator() -> model_dsl::numeric::ParametricSystem {
    model_dsl::derive_file(Path::new("tests/fixtures/sweep_oscillator.sdm"))
        .unwrap()
        .parametric()
}

/// m λ² + c λ + k = 0: max Re λ = −c/2m (underdamped), f_n = √(k/m)/2π, ζ = c/(2√(km));
/// |H(jω)| = |k + jcω| / |k − mω² + jcω|, whose maximum is at ω/ω_n = √((√(1 + 8ζ²) − 1)
/// / (4ζ²)) (the transmissibility's peak): the sweep's peak is that maximum, not the largest
/// value on its grid (the frequency to 1e-7: the top is flat; the height to 1e-12).
#[test]
fn grid_samples_match_the_closed_form() {
    let spec = read_spec(Path::new("tests/fixtures/sweep_oscillator.grid.toml")).unwrap();
    let ps = oscillator();
    let list = samples(&spec, 0);
    assert_eq!(list.len(), 6);
    let plan = Plan::new(&spec, &ps);
    let results = run(&ps, &plan, &list, &|| {});
    let m = 2.0f64;
    for (s, r) in list.iter().zip(&results) {
        let (k, c) = (s.values["k"], s.values["c"]);
        let r = r.as_ref().unwrap();
        assert!((r.max_re + c / (2.0 * m)).abs() < 1e-12, "{s:?}");
        let fn_ = (k / m).sqrt() / std::f64::consts::TAU;
        assert!((r.f1_hz - fn_).abs() < 1e-12 * fn_);
        let zeta = c / (2.0 * (k * m).sqrt());
        assert!((r.min_zeta - zeta).abs() < 1e-12);
        let mag = |f: f64| {
            let w = std::f64::consts::TAU * f;
            (k * k + c * c * w * w).sqrt() / ((k - m * w * w).powi(2) + c * c * w * w).sqrt()
        };
        let fp = fn_ * (((1.0 + 8.0 * zeta * zeta).sqrt() - 1.0) / (4.0 * zeta * zeta)).sqrt();
        let hp = mag(fp);
        let (f, h) = r.peaks[0];
        assert!((f - fp).abs() < 1e-7 * fp, "{f} vs {fp}");
        assert!((h - hp).abs() < 1e-12 * hp, "{h} vs {hp}");
        // Between grid points: the grid's largest value is lower.
        let grid = symdyn::analysis::compute::frf::log_space(0.1, 10.0, 300);
        let on_grid = grid.iter().map(|&f| mag(f)).fold(0.0, f64::max);
        assert!(on_grid < hp * (1.0 - 1e-9), "{on_grid} vs {hp}");
    }
    // Grid order: the first parameter slowest.
    let ks: Vec<f64> = list.iter().map(|s| s.values["k"]).collect();
    assert_eq!(ks, [50.0, 50.0, 50.0, 200.0, 200.0, 200.0]);
    let cs: Vec<f64> = list.iter().map(|s| s.values["c"]).collect();
    assert_eq!(cs[..3], [0.5, 2.25, 4.0]);
}

/// Monte Carlo: the same seed gives the same samples (also in parallel); uniform and
/// log-uniform draws stay in range; the normal draws have about the stated mean and sd.
#[test]
fn monte_carlo_is_reproducible_and_follows_the_distributions() {
    let spec: Spec = toml::from_str(
        r#"
        seed = 7
        [[parameter]]
        name = "k"
        distribution = "log_uniform"
        min = 10.0
        max = 1000.0
        [[parameter]]
        name = "c"
        distribution = "normal"
        mean = 1.0
        sd = 0.1
        [[parameter]]
        name = "m"
        distribution = "uniform"
        min = 1.0
        max = 3.0
        "#,
    )
    .unwrap();
    let a = samples(&spec, 4000);
    assert_eq!(a, samples(&spec, 4000));
    assert_eq!(a[..10], samples(&spec, 10)[..]);
    let col = |n: &str| a.iter().map(|s| s.values[n]).collect::<Vec<f64>>();
    assert!(col("k").iter().all(|k| (10.0..=1000.0).contains(k)));
    assert!(col("m").iter().all(|m| (1.0..=3.0).contains(m)));
    // ln k uniform on [ln 10, ln 1000]: its mean is ln 100 (sd of the mean 0.02).
    let mean_ln_k = col("k").iter().map(|k| k.ln()).sum::<f64>() / 4000.0;
    assert!((mean_ln_k - 100f64.ln()).abs() < 0.08, "{mean_ln_k}");
    let c = col("c");
    let mean = c.iter().sum::<f64>() / 4000.0;
    let sd = (c.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 3999.0).sqrt();
    assert!(
        (mean - 1.0).abs() < 0.01 && (sd - 0.1).abs() < 0.01,
        "{mean} {sd}"
    );
    // The parallel run equals one sample evaluated alone.
    let ps = oscillator();
    let plan = Plan::new(&spec, &ps);
    let r = run(&ps, &plan, &a[..64], &|| {});
    let alone = evaluate(&ps, &plan, &ParamValues::from_iter(a[17].values.clone())).unwrap();
    assert_eq!(r[17].as_ref().unwrap(), &alone);
}

/// The CLI: sweep.csv with a header and one row per sample, the figures, bad specs refused.
#[test]
fn the_cli_writes_the_csv_and_figures() {
    let dir = std::env::temp_dir().join(format!("symdyn-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |spec: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_symdyn"))
            .args([
                "sweep",
                "tests/fixtures/sweep_oscillator.sdm",
                "--spec",
                spec,
                "--out",
            ])
            .arg(&dir)
            .arg("-q")
            .output()
            .unwrap()
    };
    let out = run("tests/fixtures/sweep_oscillator.grid.toml");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "sample,k,c,max_re,min_zeta,f1_hz,x_peak_hz,x_peak_mag,error"
    );
    assert_eq!(lines.len(), 7);
    // k = 50, c = 0.5, m = 2 (the fixture): max Re λ = −c/2m, ζ = c/(2√(km)), to round-off
    // (the last digit depends on the eigenvalue solver).
    assert!(lines[1].starts_with("0,50,0.5,"), "{}", lines[1]);
    let row: Vec<f64> = lines[1]
        .split(',')
        .skip(3)
        .take(2)
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((row[0] + 0.125).abs() < 1e-14, "{}", lines[1]);
    assert!((row[1] - 0.025).abs() < 1e-14, "{}", lines[1]);
    for f in ["max_re_histogram.png", "max_re_vs_k.png", "max_re_vs_c.png"] {
        assert!(dir.join("figures").join(f).is_file(), "{f}");
    }
    let bad = dir.with_extension("toml");
    std::fs::write(
        &bad,
        "[[parameter]]\nname = \"q\"\ndistribution = \"uniform\"\nmin = 1.0\nmax = 2.0\n",
    )
    .unwrap();
    let out = run(bad.to_str().unwrap());
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("`q` is not a parameter of the model"));
    std::fs::remove_file(&bad).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `[time_domain]`: a sample's RMS and peak in the CSV equal those `symdyn analyze
/// --params` reports (rms_peak.csv) at the same parameter values, to 1e-9 relative. The
/// planter, two Monte Carlo samples, the random case of its study file (found beside the
/// model, as analyze finds it).
#[test]
fn time_domain_metrics_equal_analyze_at_the_sample() {
    let dir = tempfile::tempdir().unwrap();
    let spec_path = dir.path().join("td.sweep.toml");
    std::fs::write(
        &spec_path,
        "samples = 2\nseed = 7\n\
         [[parameter]]\nname = \"kw2\"\ndistribution = \"uniform\"\nmin = 9600.0\nmax = 14400.0\n\
         [[parameter]]\nname = \"klink\"\ndistribution = \"normal\"\nmean = 15000.0\nsd = 1500.0\n\
         [time_domain]\ncase = \"random\"\noutputs = [\"zt\", \"dot(z2)\"]\n",
    )
    .unwrap();
    let model = "models/shallot_planter.sdm";
    let sweep_dir = dir.path().join("sweep");
    symdyn_ok(&[
        "sweep".as_ref(),
        model.as_ref(),
        "--spec".as_ref(),
        spec_path.as_os_str(),
        "--out".as_ref(),
        sweep_dir.as_os_str(),
        "-q".as_ref(),
    ]);
    let csv = std::fs::read_to_string(sweep_dir.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "sample,kw2,klink,max_re,min_zeta,f1_hz,random_zt_rms,random_zt_peak,\
         random_dot(z2)_rms,random_dot(z2)_peak,error"
    );
    for f in [
        "random_zt_rms_histogram.png",
        "random_zt_peak_histogram.png",
        "random_dot(z2)_rms_vs_klink.png",
    ] {
        assert!(sweep_dir.join("figures").join(f).is_file(), "{f}");
    }
    // The sample's values as the CLI drew them (the same function, the same seed).
    let spec = read_spec(&spec_path).unwrap();
    let sample = &samples(&spec, 2)[1];
    let row: Vec<f64> = lines[2]
        .split(',')
        .skip(1)
        .take(9)
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(row[0], sample.values["kw2"]);
    assert_eq!(row[1], sample.values["klink"]);
    let params = dir.path().join("sample1.toml");
    let text: String = sample
        .values
        .iter()
        .map(|(k, v)| format!("{k} = {v:?}\n"))
        .collect();
    std::fs::write(&params, text).unwrap();
    let report = dir.path().join("report");
    symdyn_ok(&[
        "analyze".as_ref(),
        model.as_ref(),
        "--params".as_ref(),
        params.as_os_str(),
        "--out".as_ref(),
        report.as_os_str(),
    ]);
    let rms_peak = std::fs::read_to_string(report.join("rms_peak.csv")).unwrap();
    let analyze = |output: &str| -> (f64, f64) {
        let line = rms_peak
            .lines()
            .find(|l| l.starts_with(&format!("random,{output},")))
            .unwrap();
        let f: Vec<f64> = line
            .split(',')
            .skip(2)
            .map(|x| x.parse().unwrap())
            .collect();
        (f[0], f[1])
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    for (k, output) in ["zt", "dot(z2)"].iter().enumerate() {
        let (rms, peak) = analyze(output);
        assert!(rms > 0.0 && peak > rms, "{output}: {rms} {peak}");
        assert!(
            close(row[5 + 2 * k], rms),
            "{output} RMS {} vs {rms}",
            row[5 + 2 * k]
        );
        assert!(
            close(row[6 + 2 * k], peak),
            "{output} peak {} vs {peak}",
            row[6 + 2 * k]
        );
    }
    // Sample 0 differs (another klink): the columns are per sample, not one constant.
    let row0: Vec<f64> = lines[1]
        .split(',')
        .skip(1)
        .take(9)
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(!close(row0[5], row[5]));
}

/// A `[time_domain]` naming no case or no state of the model is refused before any work.
#[test]
fn time_domain_spec_errors_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    for (table, message) in [
        (
            "case = \"step\"\noutputs = [\"x\"]",
            "time_domain: case `step` is not harmonic, random or pulse",
        ),
        (
            "case = \"pulse\"\noutputs = [\"dot(y)\"]",
            "time_domain: `dot(y)` is not a coordinate of the model or its rate",
        ),
    ] {
        let spec = dir.path().join("bad.toml");
        std::fs::write(&spec, format!("samples = 2\n[time_domain]\n{table}\n")).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_symdyn"))
            .args(["sweep", "tests/fixtures/sweep_oscillator.sdm", "--spec"])
            .arg(&spec)
            .arg("--out")
            .arg(dir.path().join("out"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(message), "{stderr}");
    }
}

/// 10⁶ samples × 10⁵ FRF points is estimated before any sample is drawn or the output
/// directory made, and refused at `frf.points` with the estimate and the limit.
#[test]
fn a_sweep_too_costly_is_refused_at_the_key_that_sets_it() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("big.toml");
    std::fs::write(
        &spec,
        "design = \"monte_carlo\"\nsamples = 1000000\n[[parameter]]\nname = \"k\"\n\
         distribution = \"uniform\"\nmin = 40.0\nmax = 60.0\n[frf]\ninputs = [\"u\"]\n\
         outputs = [\"x\"]\nf_min = 0.1\nf_max = 10.0\npoints = 100000\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = crate::support::cli::symdyn(&[
        "sweep".as_ref(),
        "tests/fixtures/sweep_oscillator.sdm".as_ref(),
        "--spec".as_ref(),
        spec.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "-q".as_ref(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the sweep would take about 5.1e13 operations: 1000000 samples × "),
        "{err}"
    );
    assert!(err.contains("the limit is 2.0e12 operations"), "{err}");
    assert!(err.contains("big.toml:13:10\n"), "{err}");
    assert!(!out.exists());
}

/// `sweep --out` and `analyze --out` each replace only their own output (the marker names
/// the command): a sweep refuses an analyze report and analyze a sweep directory, each
/// untouched; `--force` replaces symdyn's output of the other command.
#[test]
fn sweep_and_analyze_refuse_each_others_output() {
    let d = tempfile::tempdir().unwrap();
    let (sweep, report) = (d.path().join("sweep"), d.path().join("report"));
    let model = "tests/fixtures/sweep_oscillator.sdm";
    let spec = "tests/fixtures/sweep_oscillator.grid.toml";
    let run_sweep = |out: &Path, extra: &[&str]| {
        crate::support::cli::symdyn(
            &[
                &["sweep", model, "--spec", spec, "-q", "--out"],
                &[out.to_str().unwrap()][..],
                extra,
            ]
            .concat(),
        )
    };
    let run_analyze = |out: &Path| {
        crate::support::cli::symdyn(&[
            "analyze",
            model,
            "--no-study",
            "-q",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    assert!(run_sweep(&sweep, &[]).status.success());
    let o = run_analyze(&report);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read(sweep.join("sweep.csv")).unwrap();
    let md = std::fs::read(report.join("report.md")).unwrap();

    let o = run_sweep(&report, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("it holds a report of symdyn analyze, not the output of symdyn sweep"),
        "{err}"
    );
    assert_eq!(std::fs::read(report.join("report.md")).unwrap(), md);
    assert!(!report.join("sweep.csv").exists());

    let o = run_analyze(&sweep);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("it holds the output of symdyn sweep, not a report of symdyn analyze"),
        "{err}"
    );
    assert_eq!(std::fs::read(sweep.join("sweep.csv")).unwrap(), csv);
    assert!(!sweep.join("report.md").exists());

    let o = run_sweep(&report, &["--force"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(report.join("sweep.csv").is_file() && !report.join("report.md").exists());
}

/// The eigenvalues `derive --equilibrium --params` prints for `params` (TOML text), from a
/// fresh start at q = 0.
fn derived_at_equilibrium(dir: &Path, model: &str, params: &str) -> Vec<(f64, f64)> {
    let file = dir.join("params.toml");
    std::fs::write(&file, params).unwrap();
    let o = crate::support::cli::symdyn(&[
        "derive",
        model,
        "--equilibrium",
        "--params",
        file.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: model_dsl::output::DeriveJson = serde_json::from_slice(&o.stdout).unwrap();
    doc.eigenvalues
        .unwrap()
        .iter()
        .map(|l| (l.re, l.im))
        .collect()
}

/// `sweep --equilibrium` (issue 20): each sample is linearized at q* re-solved for its
/// values; a sample's max Re λ and lowest natural frequency equal those of a fresh `derive
/// --equilibrium --params` at the same values (to 1e-12 relative; the defaults' q*, th0 =
/// 0.6 and k3 = 2e5, would not do), and differ from those of plain `sweep` (at q = 0).
#[test]
fn sweep_at_the_equilibrium_re_solves_each_sample() {
    let model = "tests/fixtures/operating_point/hanging_carrier.sdm";
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.toml");
    std::fs::write(
        &spec,
        "design = \"grid\"\n[[parameter]]\nname = \"th0\"\ndistribution = \"list\"\nvalues = [0.2, 1.1]\n\
         [[parameter]]\nname = \"k3\"\ndistribution = \"list\"\nvalues = [5e4]\n",
    )
    .unwrap();
    let run = |extra: &[&str], out: &str| {
        let out = dir.path().join(out);
        let mut args = vec![
            "sweep",
            model,
            "--spec",
            spec.to_str().unwrap(),
            "-q",
            "--out",
        ];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        let o = crate::support::cli::symdyn(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        assert_eq!(
            csv.lines().next(),
            Some("sample,th0,k3,max_re,min_zeta,f1_hz,error")
        );
        csv.lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .skip(3)
                    .take(3)
                    .map(|x| x.parse().unwrap())
                    .collect()
            })
            .collect::<Vec<Vec<f64>>>()
    };
    let rows = run(&["--equilibrium"], "eq");
    let plain = run(&[], "plain");
    for (row, th0) in rows.iter().zip(["0.2", "1.1"]) {
        let eig = derived_at_equilibrium(dir.path(), model, &format!("th0 = {th0}\nk3 = 5e4\n"));
        let max_re = eig.iter().map(|l| l.0).fold(f64::NEG_INFINITY, f64::max);
        let f1 = eig
            .iter()
            .map(|l| l.0.hypot(l.1) / std::f64::consts::TAU)
            .fold(f64::INFINITY, f64::min);
        assert!(
            (row[0] - max_re).abs() <= 1e-12 * max_re.abs(),
            "{row:?} vs {max_re}"
        );
        assert!((row[2] - f1).abs() <= 1e-12 * f1, "{row:?} vs {f1}");
    }
    assert!(
        rows.iter()
            .zip(&plain)
            .all(|(a, b)| (a[2] - b[2]).abs() > 1e-3 * b[2])
    );
}
