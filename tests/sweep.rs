//! `symdyn sweep` (issue 9.6): each sample's numbers against the closed form of a
//! base-excited oscillator, and the sampling's reproducibility and distributions.

use std::path::Path;

use model_dsl::ParamValues;
use symdyn::sweep::spec::{Spec, read_spec};
use symdyn::sweep::{Plan, evaluate, run, samples};

fn oscillator() -> model_dsl::parametric::ParametricSystem {
    model_dsl::derive_file(Path::new("tests/fixtures/sweep_oscillator.sdm"))
        .unwrap()
        .parametric()
}

/// m λ² + c λ + k = 0: max Re λ = −c/2m (underdamped), f_n = √(k/m)/2π, ζ = c/(2√(km));
/// |H(jω)| = |k + jcω| / |k − mω² + jcω|, its largest value on the same log grid.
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
        let grid: Vec<f64> = (0..300)
            .map(|i| (0.1f64.ln() + (10.0f64.ln() - 0.1f64.ln()) * i as f64 / 299.0).exp())
            .collect();
        let mag = |f: f64| {
            let w = std::f64::consts::TAU * f;
            (k * k + c * c * w * w).sqrt() / ((k - m * w * w).powi(2) + c * c * w * w).sqrt()
        };
        let (fp, hp) = grid
            .iter()
            .map(|&f| (f, mag(f)))
            .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        assert!(
            (r.peaks[0].0 - fp).abs() < 1e-12 * fp,
            "{} vs {fp}",
            r.peaks[0].0
        );
        assert!((r.peaks[0].1 - hp).abs() < 1e-9 * hp);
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
    assert!(
        lines[1].starts_with("0,50,0.5,-0.12499999999999999,0.025,"),
        "{}",
        lines[1]
    );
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
