//! Above 200 states the eigenvalues of A come from faer (issue 11); nalgebra's Schur, used
//! before, is the independent reference: on the planter, the quarter car and chains of 10
//! and 50 masses both give the same spectrum to 1e-10 relative, matched as sets, and faer's
//! eigenvectors satisfy A v = λ v.

use model_dsl::numeric::StateSpace;
use model_dsl::numeric::sort_eigenvalues;
use model_dsl::{Derivation, ParamValues, canned, derive_file};
use nalgebra::{Complex, DMatrix};
use std::path::Path;

fn state_space(der: &Derivation) -> StateSpace {
    der.linear_system(&ParamValues::new())
        .unwrap()
        .state_space()
        .unwrap()
}

fn models() -> Vec<(String, StateSpace)> {
    let mut out: Vec<(String, StateSpace)> = ["shallot_planter", "quarter_car"]
        .iter()
        .map(|name| {
            let der = derive_file(Path::new(&format!(
                "{}/../models/{name}.sdm",
                env!("CARGO_MANIFEST_DIR")
            )))
            .unwrap();
            (name.to_string(), state_space(&der))
        })
        .collect();
    for n in [10, 50] {
        let der = Derivation::from_model(canned::mass_spring_damper(n)).unwrap();
        out.push((format!("chain {n}"), state_space(&der)));
    }
    out
}

fn nalgebra_eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let schur = nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 1000 * a.nrows())
        .expect("nalgebra's Schur converges");
    let mut eig: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    sort_eigenvalues(&mut eig);
    eig
}

#[test]
fn faer_eigenvalues_equal_nalgebra_schur_as_sets() {
    for (name, ss) in models() {
        // faer's values (`eigenvalues()` itself uses nalgebra up to 200 states).
        let ours = ss.eigen_decomposition().unwrap().values;
        let reference = nalgebra_eigenvalues(&ss.a);
        // `eigenvalues()` balances A and refines each eigenvalue (issue 20): the same
        // spectrum to 1e-10, more accurate than the plain Schur form's
        // (tests/numerics/modal.rs measures both against 30 digits).
        for (l, r) in ss.eigenvalues().unwrap().iter().zip(&reference) {
            assert!(
                (l - r).norm() <= 1e-10 * r.norm().max(1.0),
                "{name}: {l} vs {r}"
            );
        }
        assert_eq!(ours.len(), reference.len(), "{name}");
        // Matched as sets: every reference eigenvalue takes the nearest unused one.
        let mut used = vec![false; ours.len()];
        for r in &reference {
            let (k, d) = ours
                .iter()
                .enumerate()
                .filter(|(k, _)| !used[*k])
                .map(|(k, l)| (k, (l - r).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            used[k] = true;
            assert!(d <= 1e-10 * r.norm().max(1.0), "{name}: {r} vs {}", ours[k]);
        }
        // And in the same sorted order.
        for (x, y) in ours.iter().zip(&reference) {
            assert!(
                (x - y).norm() <= 1e-10 * y.norm().max(1.0),
                "{name}: {x} vs {y}"
            );
        }
    }
}

#[test]
fn faer_eigenvectors_are_right_eigenvectors() {
    for (name, ss) in models() {
        let e = ss.eigen_decomposition().unwrap();
        let a = ss.a.map(|x| Complex::new(x, 0.0));
        let scale = ss.a.norm();
        for (k, &l) in e.values.iter().enumerate() {
            let v = e.vectors.column(k);
            let residual = (&a * v - v * l).norm();
            assert!(residual <= 1e-10 * scale, "{name} mode {k}: {residual}");
            assert!((v.norm() - 1.0).abs() < 1e-12, "{name} mode {k}");
        }
    }
}
