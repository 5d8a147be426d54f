//! Eigenvalue sensitivities (issue 9, point 4) against central finite differences of the
//! eigenvalues, on the shallot planter: the symbolic dλ/dp = wᴴ (∂A/∂p) v / (wᴴ v) and
//! (λ(p + h) − λ(p − h)) / 2h agree to 1e-6 relative.

use crate::support::cli::symdyn;
use model_dsl::numeric::state_space_derivative;
use model_dsl::{Derivation, ParamValues, derive_file};
use nalgebra::Complex;
use std::path::Path;

fn planter() -> model_dsl::numeric::ParametricSystem {
    derive_file(Path::new("models/shallot_planter.sdm"))
        .unwrap()
        .parametric()
}

fn eigenvalues(ps: &model_dsl::numeric::ParametricSystem, v: &ParamValues) -> Vec<Complex<f64>> {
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
    use symdyn::analysis::compute::frf::dense_response as response;
    use symdyn::analysis::compute::sensitivity::{peak_derivatives, state_space_derivatives};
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
    let peak = |ss: &model_dsl::numeric::StateSpace| {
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

const CARRIER: &str = "tests/fixtures/operating_point/hanging_carrier.sdm";
const HALF_CAR: &str = "tests/fixtures/operating_point/half_car.sdm";
/// The issue's hardening spring with a force input (its FRF has a peak).
const SPRING: &str = "tests/fixtures/operating_point/hardening_spring_forced.sdm";

/// The eigenvalues of `der` linearized at its equilibrium re-solved with `p = x`, with
/// `freeze` frozen there: what a user gets from `derive --equilibrium --params` after
/// changing one value.
fn re_solved(der: &Derivation, freeze: &[String], p: &str, x: f64) -> Vec<Complex<f64>> {
    let values = ParamValues::from([(p.to_string(), x)]);
    let (eq, _) = der.at_equilibrium(&values).unwrap();
    let eq = eq.frozen(freeze).unwrap();
    eigenvalues(&eq.parametric(), &values)
}

/// dλ/dp at q* against central differences of re-solved equilibria, Richardson-extrapolated
/// (h = 1e-3·p and h/2: truncation O(h⁴) ≈ 1e-12 relative), to 1e-7 of
/// max(|dλ/dp|, |λ|/p) (the scale on which a parameter moves λ). Returns the symbolic ones.
fn check_total(path: &str, freeze: &[&str]) -> model_dsl::numeric::Sensitivities {
    let der = derive_file(Path::new(path)).unwrap();
    let freeze: Vec<String> = freeze.iter().map(|s| s.to_string()).collect();
    let (eq, point) = der.at_equilibrium(&ParamValues::new()).unwrap();
    let eq = eq.frozen(&freeze).unwrap();
    let s = eq.parametric().sensitivities(&ParamValues::new()).unwrap();
    // q* is not a parameter of the user's: it follows the others.
    let user: Vec<String> = der.model.params.iter().map(|p| p.name.clone()).collect();
    let mut sorted = user.clone();
    sorted.sort();
    assert_eq!(s.parameters, sorted);
    assert!(point.parameters.iter().all(|q| !s.parameters.contains(q)));
    for p in &s.parameters {
        let p0 = der.model.param(p).unwrap().value;
        let quotient = |h: f64| {
            let (plus, minus) = (
                re_solved(&der, &freeze, p, p0 + h),
                re_solved(&der, &freeze, p, p0 - h),
            );
            move |l: Complex<f64>| (nearest(&plus, l) - nearest(&minus, l)) / (2.0 * h)
        };
        let h = 1e-3 * p0.abs();
        let (d1, d2) = (quotient(h), quotient(h / 2.0));
        for (i, &l) in s.eigenvalues.iter().enumerate() {
            let e = s
                .of_eigenvalue(i)
                .iter()
                .find(|e| &e.parameter == p)
                .unwrap();
            let d = e.derivative.unwrap();
            let fd = (d2(l) * 4.0 - d1(l)) / 3.0;
            let scale = fd.norm().max(l.norm() / p0.abs());
            assert!(
                (d - fd).norm() <= 1e-7 * scale,
                "{path} {freeze:?}: dλ{i}/d{p}: total {d}, re-solved differences {fd} (λ = {l})"
            );
        }
    }
    s
}

/// The derivative of the mode nearest `hz` (Im λ > 0) with respect to `p`.
fn of_mode(s: &model_dsl::numeric::Sensitivities, hz: f64, p: &str) -> Complex<f64> {
    let i = (0..s.eigenvalues.len())
        .filter(|&i| s.eigenvalues[i].im > 0.0)
        .min_by(|&a, &b| {
            let f = |i: usize| (s.eigenvalues[i].im / std::f64::consts::TAU - hz).abs();
            f(a).total_cmp(&f(b))
        })
        .unwrap();
    let e = s
        .of_eigenvalue(i)
        .iter()
        .find(|e| e.parameter == p)
        .unwrap();
    e.derivative.unwrap()
}

/// Issue 20, point 2: every derivative at q* is the total one; the hanging carrier's
/// 3.53 Hz mode against 30-digit references (`python3 tools/sensitivity_references.py`:
/// SymPy's Lagrangian, q* re-solved by mpmath, central differences): dλ/dg =
/// 0.0021515199 + 0.81493972j (not 8.9e-4j with q* held; the issue's 0.817j was rounded
/// from elsewhere), dλ/dth0 = −0.068489509 + 0.76408893j (not 0; the issue's 0.54j does not
/// hold), dλ/dk1 = −1.0101786e-6 − 0.0030910948j.
#[test]
fn total_derivatives_at_the_equilibrium_follow_the_re_solved_equilibrium() {
    let s = check_total(CARRIER, &[]);
    for (p, want) in [
        ("g", Complex::new(0.0021515199, 0.81493972)),
        ("th0", Complex::new(-0.068489509, 0.76408893)),
        ("k1", Complex::new(-1.0101786e-6, -0.0030910948)),
    ] {
        let d = of_mode(&s, 3.53, p);
        assert!(
            (d - want).norm() < 1e-8 * want.norm().max(0.1),
            "dλ/d{p} = {d}, reference {want}"
        );
    }
    check_total(HALF_CAR, &[]);
    // Frozen coordinates keep their q*, which moves with the parameters (the whole
    // model's G and K): the reduced models' derivatives are total too.
    check_total(CARRIER, &["th"]);
    check_total(HALF_CAR, &["zf", "zr"]);
}

/// `derive --equilibrium --sensitivities`: no `<coordinate>_eq` among the parameters, in
/// the JSON and in the text's top three.
#[test]
fn derive_lists_no_equilibrium_shift_as_a_parameter() {
    let o = symdyn(&[
        "derive",
        CARRIER,
        "--equilibrium",
        "--sensitivities",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: model_dsl::output::DeriveJson = serde_json::from_slice(&o.stdout).unwrap();
    let list = doc.sensitivities.unwrap();
    assert!(list.iter().all(|e| !e.parameter.ends_with("_eq")));
    assert!(
        list.iter()
            .any(|e| e.parameter == "th0" && e.d_im.unwrap().abs() > 0.1)
    );
    let o = symdyn(&["derive", CARRIER, "--equilibrium", "--sensitivities"]);
    let text = String::from_utf8(o.stdout).unwrap();
    let section = &text[text.find("ensitivities").unwrap()..];
    assert!(
        !section.contains("x_eq") && !section.contains("th_eq"),
        "{section}"
    );
}

/// Issue 20, point 1: `analyze --equilibrium --sensitivities` differentiates the system it
/// analysed: the hardening spring's mode at x* (λ ≈ −0.25 + 35.81j, not 9.9969j at x = 0),
/// and k3 (12× k1's stiffness there) moves its FRF peak.
#[test]
fn analyze_differentiates_at_the_equilibrium() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = symdyn(&[
        "analyze",
        SPRING,
        "--equilibrium",
        "--sensitivities",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let section = &report[report.find(". Sensitivities").unwrap()..];
    assert!(
        section.contains("| slowest mode (max Re λ) | -0.2500 +35.8098j |"),
        "{section}"
    );
    assert!(!section.contains("9.9969"), "{section}");
    // The peak at 35.81/2π Hz, moved by k3 (at x = 0 it would be 1.59 Hz, without k3).
    let peaks = &section[section.find("| output |").unwrap()..];
    assert!(peaks.contains("| `x` | 5.6992 |"), "{peaks}");
    assert!(
        peaks.contains("`k3` height -0.178, frequency +0.175"),
        "{peaks}"
    );
    assert!(!section.contains("x_eq"), "{section}");
}
