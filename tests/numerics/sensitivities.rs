//! Eigenvalue sensitivities (issue 9, point 4) against central finite differences of the
//! eigenvalues, on the shallot planter: the symbolic dλ/dp = wᴴ (∂A/∂p) v / (wᴴ v) and
//! (λ(p + h) − λ(p − h)) / 2h agree to 1e-6 relative.

use crate::support::cli::symdyn;
use model_dsl::numeric::sensitivity::state_space_derivative;
use model_dsl::{ParamValues, derive_file};
use nalgebra::Complex;
use std::path::Path;

fn planter() -> model_dsl::numeric::parametric::ParametricSystem {
    derive_file(Path::new("models/shallot_planter.sdm"))
        .unwrap()
        .parametric()
}

fn eigenvalues(
    ps: &model_dsl::numeric::parametric::ParametricSystem,
    v: &ParamValues,
) -> Vec<Complex<f64>> {
    let sys = ps.linear_system(v).unwrap();
    sys.state_space().unwrap().eigenvalues().unwrap()
}

fn nearest(list: &[Complex<f64>], l: Complex<f64>) -> Complex<f64> {
    *list
        .iter()
        .min_by(|a, b| (*a - l).norm().total_cmp(&(*b - l).norm()))
        .unwrap()
}

/// Relative 1e-6 against the central difference (h = 1e-4·p, truncation ≈ 1e-9
/// relative) for every sensitivity whose normalized size (p/|λ|)·|dλ/dp| is at least 1e-3
/// (212 of the 608 here); the others (parameters that barely move a mode, down to exact
/// zeros) are compared in normalized size to 1e-8, where the difference quotient's
/// rounding, about ε‖A‖/h, dominates.
#[test]
fn planter_sensitivities_match_central_differences() {
    let ps = planter();
    let s = ps.sensitivities(&ParamValues::new()).unwrap();
    assert_eq!(s.eigenvalues.len(), 16);
    assert!(
        s.repeated.iter().all(|r| !r),
        "the planter has simple eigenvalues"
    );
    let mut relative = 0;
    for p in &s.parameters {
        let p0 = ps.defaults[p];
        let h = 1e-4 * p0.abs();
        let at = |x: f64| eigenvalues(&ps, &ParamValues::from([(p.clone(), x)]));
        let (plus, minus) = (at(p0 + h), at(p0 - h));
        for (i, &l) in s.eigenvalues.iter().enumerate() {
            let e = s
                .of_eigenvalue(i)
                .iter()
                .find(|e| &e.parameter == p)
                .unwrap();
            let d = e.derivative.unwrap();
            let fd = (nearest(&plus, l) - nearest(&minus, l)) / (2.0 * h);
            let normalized = p0.abs() / l.norm();
            let ok = if fd.norm() * normalized >= 1e-3 {
                relative += 1;
                (d - fd).norm() <= 1e-6 * fd.norm()
            } else {
                (d - fd).norm() * normalized <= 1e-8
            };
            assert!(
                ok,
                "dλ{i}/d{p}: symbolic {d}, central difference {fd} (λ = {l})"
            );
        }
    }
    assert!(relative >= 200, "{relative}");
}

/// ∂B/∂p and ∂D/∂p (used for the FRF's sensitivity) against central differences of B, D.
#[test]
fn input_matrix_derivatives_match_central_differences() {
    let ps = planter();
    let derivs = ps.parameter_derivatives();
    let values = ps.param_values(&ParamValues::new()).unwrap();
    let sys = ps.linear_system(&ParamValues::new()).unwrap();
    let labels = |k, i, j| ps.entry_label(k, i, j);
    for (index, p) in derivs.parameters.iter().enumerate() {
        let d = derivs.evaluate(index, &values, &labels).unwrap();
        let dss = state_space_derivative(&sys, &d).unwrap();
        let p0 = values[p];
        let h = 1e-6 * p0.abs();
        let ss = |x: f64| {
            let sys = ps
                .linear_system(&ParamValues::from([(p.clone(), x)]))
                .unwrap();
            sys.state_space().unwrap()
        };
        let (plus, minus) = (ss(p0 + h), ss(p0 - h));
        for (sym, fd) in [
            (&dss.a, (&plus.a - &minus.a) / (2.0 * h)),
            (&dss.b, (&plus.b - &minus.b) / (2.0 * h)),
            (&dss.d, (&plus.d - &minus.d) / (2.0 * h)),
        ] {
            let err = (sym - &fd).norm();
            assert!(
                err <= 1e-6 * fd.norm().max(1e-9 * plus.a.norm() / p0.abs()),
                "{p}: {err} of {}",
                fd.norm()
            );
        }
    }
}

/// The FRF peak of zt (tractor heave input q1..q4): the peak height's and the peak
/// frequency's derivatives against central differences of the peak found independently
/// (golden-section search to 1e-13 in frequency) at p ± h.
#[test]
fn frf_peak_derivatives_match_central_differences_of_the_peak() {
    // The dense solve: its round-off is smooth in the parameters, which the central
    // differences of a flat maximum need (the Hessenberg reduction's is not, to ~1e-8).
    use symdyn::analysis::frf::dense_response as response;
    use symdyn::analysis::sensitivity::{peak_derivatives, state_space_derivatives};
    let ps = planter();
    let derivs = ps.parameter_derivatives();
    let none = ParamValues::new();
    let sys = ps.linear_system(&none).unwrap();
    let ss = sys.state_space().unwrap();
    let dss = state_space_derivatives(&ps, &derivs, &sys, &none).unwrap();
    let j = ps.coordinates.iter().position(|c| c == "zt").unwrap();
    let mut w = nalgebra::DVector::zeros(ss.b.ncols());
    for i in 0..4 {
        w[i] = 1.0;
    }
    let peak = |ss: &model_dsl::StateSpace| {
        let mag = |f: f64| response(ss, &w, &[f]).unwrap()[(0, j)].norm();
        let (mut a, mut b) = (1.0, 2.5);
        let r = (5f64.sqrt() - 1.0) / 2.0;
        while b - a > 1e-13 {
            let (x1, x2) = (b - r * (b - a), a + r * (b - a));
            if mag(x1) < mag(x2) { a = x1 } else { b = x2 }
        }
        let f = (a + b) / 2.0;
        (f, mag(f))
    };
    let (f0, m0) = peak(&ss);
    let omega = std::f64::consts::TAU * f0;
    let (dh, dw) = peak_derivatives(&ss, &dss, &w, j, omega).unwrap();
    let values = ps.param_values(&none).unwrap();
    let mut compared = 0;
    for (k, p) in derivs.parameters.iter().enumerate() {
        let p0 = values[p];
        let h = 1e-4 * p0.abs();
        let at = |x: f64| {
            let v = ParamValues::from([(p.clone(), x)]);
            peak(&ps.linear_system(&v).unwrap().state_space().unwrap())
        };
        let ((fp, mp), (fm, mm)) = (at(p0 + h), at(p0 - h));
        let (fd_h, fd_w) = (
            (mp - mm) / (2.0 * h),
            std::f64::consts::TAU * (fp - fm) / (2.0 * h),
        );
        // Normalized: (p/|H|)·d|H|/dp and (p/ω)·dω/dp.
        let (nh, nw) = (p0 / m0, p0 / omega);
        if (fd_h * nh).abs() > 1e-3 {
            compared += 1;
            assert!(
                (dh[k] - fd_h).abs() <= 1e-6 * fd_h.abs(),
                "{p}: d|H|/dp {} vs {fd_h}",
                dh[k]
            );
        } else {
            assert!(
                ((dh[k] - fd_h) * nh).abs() <= 1e-8,
                "{p}: d|H|/dp {} vs {fd_h}",
                dh[k]
            );
        }
        // The frequency's ω-derivatives are differences in ω (step 1e-3 ω): 1e-4 of the
        // largest normalized frequency effect.
        assert!(
            ((dw[k] - fd_w) * nw).abs() <= 1e-4,
            "{p}: dω/dp {} vs {fd_w}",
            dw[k]
        );
    }
    assert!(compared >= 10, "{compared}");
}

/// `derive --sensitivities`: the JSON key holds every eigenvalue × parameter with the
/// library's numbers; text lists each mode once; without the flag the key is absent.
#[test]
fn derive_prints_the_sensitivities() {
    let out = symdyn(&[
        "derive",
        "models/shallot_planter.sdm",
        "--sensitivities",
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let doc: model_dsl::output::DeriveJson = serde_json::from_slice(&out.stdout).unwrap();
    let list = doc.sensitivities.unwrap();
    let s = planter().sensitivities(&ParamValues::new()).unwrap();
    assert_eq!(list.len(), 16 * s.parameters.len());
    for (j, e) in list.iter().zip(&s.entries) {
        assert_eq!(j.parameter, e.parameter);
        assert_eq!(j.eigenvalue.re, e.eigenvalue.re);
        assert_eq!(j.d_re, e.derivative.map(|d| d.re));
        assert_eq!(j.d_im, e.derivative.map(|d| d.im));
    }
    let plain = symdyn(&["derive", "models/shallot_planter.sdm", "--format", "json"]);
    let doc: model_dsl::output::DeriveJson = serde_json::from_slice(&plain.stdout).unwrap();
    assert!(doc.sensitivities.is_none());
    assert!(!String::from_utf8_lossy(&plain.stdout).contains("sensitivities"));
    for format in ["text", "markdown"] {
        let out = symdyn(&[
            "derive",
            "models/shallot_planter.sdm",
            "--sensitivities",
            "--format",
            format,
        ]);
        let text = String::from_utf8(out.stdout).unwrap();
        let section = &text[text.find("ensitivities").unwrap()..];
        // 8 modes, all pairs: one line each; the tractor roll mode is moved most by w1.
        assert_eq!(section.matches("j, ").count() / 2, 8, "{section}");
        assert!(
            section.contains("-1.1303") && section.contains("w1"),
            "{section}"
        );
    }
}

/// `analyze --sensitivities` writes section 8 (before Run time) with the slowest mode, the head's mode and
/// zt's FRF peak; a derive JSON model is refused (it has no symbolic entries).
#[test]
fn analyze_reports_the_sensitivities() {
    let dir = std::env::temp_dir().join(format!("symdyn-sens-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let out = symdyn(&[
        "analyze",
        "models/shallot_planter.sdm",
        "--out",
        d,
        "-q",
        "--sensitivities",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let section = &report[report.find("## 8. Sensitivities").unwrap()..];
    assert!(section.contains("| slowest mode (max Re λ) | -1.1303"));
    assert!(section.contains("| mode dominated by `zt` | -26.3220"));
    assert!(section.contains("| `zt` | 1.6589 |"));
    std::fs::remove_dir_all(&dir).unwrap();
    let json = dir.with_extension("json");
    let derive = symdyn(&["derive", "models/shallot_planter.sdm", "--format", "json"]);
    std::fs::write(&json, derive.stdout).unwrap();
    let out = symdyn(&[
        "analyze",
        json.to_str().unwrap(),
        "--out",
        d,
        "-q",
        "--sensitivities",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--sensitivities needs a `.sdm` model"));
    std::fs::remove_file(&json).unwrap();
}
