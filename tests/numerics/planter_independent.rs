//! The shallot planter's derived matrices against an independent hand assembly of the
//! spec (1e-9 relative, the norm for linear algebra here), against finite differences of
//! the energies, and the CLI's JSON against both.

use crate::support::planter::{assemble, rel_err, spec_params};
use model_dsl::{Expr, Symbol, derive_file};
use nalgebra::DMatrix;
use std::path::Path;

fn planter() -> model_dsl::Derivation {
    derive_file(Path::new("models/shallot_planter.sdm")).unwrap()
}

#[test]
fn defaults_are_the_spec_values() {
    let der = planter();
    let spec = spec_params();
    assert_eq!(der.model.params.len(), spec.len());
    for p in &der.model.params {
        assert_eq!(p.value, spec[p.name.as_str()], "{}", p.name);
    }
}

#[test]
fn matrices_match_the_independent_assembly() {
    let sys = planter().linear_system(&Default::default()).unwrap();
    let ind = assemble(&spec_params());
    for (name, a, b) in [
        ("M", &sys.m, &ind.m),
        ("C", &sys.c, &ind.c),
        ("K", &sys.k, &ind.k),
        ("E0", &sys.e0, &ind.e0),
        ("E1", &sys.e1, &ind.e1),
    ] {
        let e = rel_err(a, b);
        assert!(e < 1e-12, "{name}: relative error {e:e}");
    }
    let g = DMatrix::from_column_slice(8, 1, sys.g.as_slice());
    let gi = DMatrix::from_column_slice(8, 1, ind.g.as_slice());
    assert!(rel_err(&g, &gi) < 1e-12);
}

#[test]
fn perturbed_parameters_match_too() {
    let der = planter();
    let mut spec = spec_params();
    let mut overrides = model_dsl::ParamValues::new();
    for (i, (name, v)) in spec.iter_mut().enumerate() {
        *v *= 1.0 + 0.05 * ((i % 7) as f64 - 3.0) / 3.0;
        overrides.insert(name.to_string(), *v);
    }
    let sys = der.linear_system(&overrides).unwrap();
    let ind = assemble(&spec);
    assert!(rel_err(&sys.k, &ind.k) < 1e-12);
    assert!(rel_err(&sys.e0, &ind.e0) < 1e-12);
    assert!(rel_err(&sys.c, &ind.c) < 1e-12);
}

#[test]
fn state_space_and_eigenvalues_match_an_independent_construction() {
    let sys = planter().linear_system(&Default::default()).unwrap();
    let ss = sys.state_space().unwrap();
    let ind = assemble(&spec_params());
    // M is diagonal here: M⁻¹ by reciprocals, no factorization shared with the library.
    let minv = DMatrix::from_diagonal(&ind.m.diagonal().map(|x| 1.0 / x));
    let mut a = DMatrix::zeros(16, 16);
    let mut b = DMatrix::zeros(16, 10);
    for i in 0..8 {
        a[(i, 8 + i)] = 1.0;
    }
    a.view_mut((8, 0), (8, 8)).copy_from(&(-&minv * &ind.k));
    a.view_mut((8, 8), (8, 8)).copy_from(&(-&minv * &ind.c));
    let me1 = &minv * &ind.e1;
    b.view_mut((0, 0), (8, 10)).copy_from(&me1);
    b.view_mut((8, 0), (8, 10))
        .copy_from(&(&minv * (&ind.e0 - &ind.c * &me1)));
    assert!(rel_err(&ss.a, &a) < 1e-12);
    assert!(rel_err(&ss.b, &b) < 1e-12);
    assert!(rel_err(&ss.d.rows(8, 8).into_owned(), &me1) < 1e-12);
    assert_eq!(ss.c, DMatrix::identity(16, 16));
    // Spec: max Re(λ) ≈ −1.13, modes 1.1–3.5 Hz plus the planting head near 9.9 Hz.
    let eig = ss.eigenvalues().unwrap();
    let max_re = eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    assert!((max_re + 1.1303).abs() < 1e-3, "{max_re}");
    let top = eig
        .iter()
        .map(|l| l.norm() / (2.0 * std::f64::consts::PI))
        .fold(0.0, f64::max);
    assert!((top - 9.9).abs() < 0.1, "{top}");
    // Each eigenvalue satisfies det(A − λI) = 0 for the independent A: check A v = λ v.
    let ac = a.map(|x| nalgebra::Complex::new(x, 0.0));
    for l in &eig {
        let shifted = &ac - DMatrix::identity(16, 16) * *l;
        let sv = shifted.svd(false, false).singular_values;
        assert!(sv.min() < 1e-8 * sv.max(), "{l} is not an eigenvalue of A");
    }
}

/// Central second differences of an energy at the operating point, by evaluating the
/// symbolic energy numerically (no jets, no symbolic differentiation).
fn fd_hessian(e: &Expr, vars: &[Symbol], values: &model_dsl::ParamValues, h: f64) -> DMatrix<f64> {
    let f = |dx: &[f64]| {
        e.eval(&|s| match vars.iter().position(|v| v == s) {
            Some(i) => Some(dx[i]),
            None if s.order == 0 => values.get(&*s.name).copied().or(Some(0.0)),
            None => Some(0.0),
        })
        .unwrap()
    };
    let n = vars.len();
    let mut hm = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            let mut x = vec![0.0; n];
            let mut at = |si: f64, sj: f64| {
                x.iter_mut().for_each(|v| *v = 0.0);
                x[i] += si * h;
                x[j] += sj * h;
                f(&x)
            };
            hm[(i, j)] =
                (at(1.0, 1.0) - at(1.0, -1.0) - at(-1.0, 1.0) + at(-1.0, -1.0)) / (4.0 * h * h);
        }
    }
    hm
}

#[test]
fn stiffness_and_damping_match_finite_differences_of_the_energies() {
    let der = planter();
    let values = der.param_values(&Default::default()).unwrap();
    let sys = der.linear_system(&Default::default()).unwrap();
    let q: Vec<Symbol> = der
        .model
        .coords
        .iter()
        .map(|c| Symbol::new(&c.name))
        .collect();
    let qd: Vec<Symbol> = q.iter().map(Symbol::dot).collect();
    let k = fd_hessian(&der.model.potential, &q, &values, 1e-4);
    assert!(
        rel_err(&k, &sys.k) < 1e-6,
        "K vs finite differences: {:e}",
        rel_err(&k, &sys.k)
    );
    let c = fd_hessian(&der.model.dissipation, &qd, &values, 1e-3);
    assert!(
        rel_err(&c, &sys.c) < 1e-8,
        "C vs finite differences: {:e}",
        rel_err(&c, &sys.c)
    );
    let m = fd_hessian(&der.model.kinetic, &qd, &values, 1e-3);
    assert!(rel_err(&m, &sys.m) < 1e-8);
}

fn json_matrix(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

#[test]
fn cli_json_agrees_with_the_independent_derivation() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(["derive", "models/shallot_planter.sdm", "--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(
        keys,
        [
            "coordinates",
            "eigenvalues",
            "inputs",
            "matrices",
            "model",
            "parameters",
            "state_space",
            "states"
        ]
    );
    let mk: Vec<&String> = v["matrices"].as_object().unwrap().keys().collect();
    assert_eq!(mk, ["C", "E0", "E1", "G", "K", "M"]);
    let sk: Vec<&String> = v["state_space"].as_object().unwrap().keys().collect();
    assert_eq!(sk, ["A", "B", "C", "D"]);
    assert_eq!(v["states"].as_array().unwrap().len(), 16);
    assert_eq!(v["states"][8], "dot(z1)");
    let ind = assemble(&spec_params());
    for (name, b) in [
        ("M", &ind.m),
        ("C", &ind.c),
        ("K", &ind.k),
        ("E0", &ind.e0),
        ("E1", &ind.e1),
    ] {
        let a = json_matrix(&v["matrices"][name]["numeric"]);
        assert!(rel_err(&a, b) < 1e-9, "{name}");
        let sym = &v["matrices"][name]["symbolic"];
        assert_eq!(sym.as_array().unwrap().len(), 8);
    }
    assert_eq!(v["matrices"]["K"]["symbolic"][0][1], "2*l1*(kwf - kwr)");
    assert_eq!(json_matrix(&v["state_space"]["A"]).shape(), (16, 16));
    assert_eq!(json_matrix(&v["state_space"]["D"]).shape(), (16, 10));
    assert_eq!(v["eigenvalues"].as_array().unwrap().len(), 16);
    assert_eq!(v["parameters"]["kphi"], 1262530.0);
    // The declarations (added in issue 7): the one force input and the units.
    assert_eq!(v["model"]["inputs"][9]["kind"], "force");
    assert_eq!(v["model"]["inputs"][0]["kind"], "displacement");
    assert_eq!(v["model"]["coordinates"][1]["unit"], "rad");
}
