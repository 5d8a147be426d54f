//! Base motion (issue 23, E2 ≠ 0): the proc-macro accepts the fixtures, and the generated
//! code agrees with model-dsl's state space x = [q − P u ; q̇ − P u̇ − F u] to 1e-12:
//! A, B, C, D and the feedthrough D1 of the input rates (probed from `rhs` and `output`,
//! which takes u̇), `rhs` and `output` at a generic point, `accelerations` (which takes ü),
//! `state` inverting `output`, and the matrix `input_mass` = E2.

use super::matrices::assert_close_with;
use model_dsl::{Derivation, ParamValues};
use nalgebra::DVector;

symdyn_codegen::include_model!("../tests/fixtures/base_motion/shear_relative.sdm");
symdyn_codegen::include_model!("../tests/fixtures/base_motion/pendulum_cart.sdm");
symdyn_codegen::include_model!("../tests/fixtures/base_motion/shear_absolute.sdm");

/// A coupled M (x2 rides on x1), E0 and E1 (a spring and a damper to the point y, absolute)
/// besides E2 (both masses ride on the base ub): every term of P and F = M⁻¹(E1 − C P).
macro_rules! both {
    ($source:ident: $($t:tt)*) => {
        symdyn_codegen::model! { $($t)* }
        const $source: &str = stringify!($($t)*);
    };
}

both! { SWAY_SOURCE:
    model sway;
    param m1 = 2.0 [kg];
    param m2 = 0.7 [kg];
    param k1 = 300 [N/m];
    param k2 = 120 [N/m];
    param k3 = 40 [N/m];
    param c1 = 2.5 [N*s/m];
    param c2 = 0.4 [N*s/m];
    param c3 = 1.3 [N*s/m];
    coord x1 [m];
    coord x2 [m];
    input ub [m];
    input y [m];
    T = 1/2*m1*(dot(ub) + dot(x1))^2 + 1/2*m2*(dot(ub) + dot(x1) + dot(x2))^2;
    V = 1/2*k1*x1^2 + 1/2*k2*x2^2 + 1/2*k3*(x1 + ub - y)^2;
    D = 1/2*c1*dot(x1)^2 + 1/2*c2*dot(x2)^2 + 1/2*c3*(dot(x1) + dot(ub) - dot(y))^2;
}

fn fixture(name: &str) -> Derivation {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    model_dsl::derive_file(std::path::Path::new(&format!(
        "{root}/tests/fixtures/base_motion/{name}.sdm"
    )))
    .expect("fixture derives")
}

fn close(what: &str, got: &[f64], want: &DVector<f64>) {
    let scale = want.amax().max(1e-300);
    for (i, (a, b)) in got.iter().zip(want.iter()).enumerate() {
        assert!(
            (a - b).abs() <= 1e-12 * scale,
            "{what}[{i}]: generated {a:e} vs runtime {b:e}"
        );
    }
}

/// Everything the module docs list, for module `$m` of derivation `$der` at `$values`.
macro_rules! check {
    ($m:ident, $der:expr, $values:expr) => {{
        let der: &Derivation = $der;
        let values: &ParamValues = $values;
        let mut p = $m::Params::default();
        for (k, v) in values {
            assert!(p.set(k, *v), "{k}");
        }
        let sys = der.linear_system(values).expect("numeric system");
        let ss = sys.state_space().expect("state space");
        assert!(sys.e2.iter().any(|x| *x != 0.0), "E2 ≠ 0");
        assert_close_with("E2", &$m::input_mass(&p), &sys.e2, false);
        let g = $m::state_space(&p);
        assert_close_with("A", &g.a, &ss.a, false);
        assert_close_with("B", &g.b, &ss.b, false);
        assert_close_with("C", &g.c, &ss.c, false);
        assert_close_with("D", &g.d, &ss.d, false);
        assert_close_with("D1", &g.d1, &ss.d1, false);
        const NS: usize = $m::N_STATES;
        const NU: usize = $m::N_INPUTS;
        const N: usize = $m::N_COORDINATES;
        let model = $m::Model::try_new(&p).expect("M positive definite");
        let x: [f64; NS] = core::array::from_fn(|i| 0.01 * (i as f64 + 1.0).sin());
        let u: [f64; NU] = core::array::from_fn(|k| 0.003 * (k as f64 + 2.0).cos());
        let ud: [f64; NU] = core::array::from_fn(|k| 0.1 * (k as f64 + 0.5).sin());
        let udd: [f64; NU] = core::array::from_fn(|k| 0.7 * (k as f64 + 1.5).cos());
        let (xv, uv, udv) = (
            DVector::from_column_slice(&x),
            DVector::from_column_slice(&u),
            DVector::from_column_slice(&ud),
        );
        close("rhs", &model.rhs(&x, &u), &(&ss.a * &xv + &ss.b * &uv));
        let y = model.output(&x, &u, &ud);
        close("output", &y, &(&ss.c * &xv + &ss.d * &uv + &ss.d1 * &udv));
        // q̈ = M⁻¹(E0 u + E1 u̇ + E2 ü − C q̇ − K q) at the physical q, q̇ of y.
        let (q, qd) = (&y[..N], &y[N..]);
        let rhs_vec = &sys.e0 * &uv + &sys.e1 * &udv + &sys.e2 * DVector::from_column_slice(&udd)
            - &sys.c * DVector::from_column_slice(qd)
            - &sys.k * DVector::from_column_slice(q);
        let qdd = sys.m.clone().cholesky().unwrap().solve(&rhs_vec);
        let got = model.accelerations(q.try_into().unwrap(), qd.try_into().unwrap(), &u, &ud, &udd);
        close("accelerations", &got, &qdd);
        // state() inverts output().
        let back = model.state(q.try_into().unwrap(), qd.try_into().unwrap(), &u, &ud);
        close("state", &back, &xv);
        // One RK4 step needs u only (the state's equation has no u̇).
        let stepped = model.step_rk4(&x, &u, 1e-3);
        assert!(stepped.iter().all(|v| v.is_finite()));
    }};
}

fn overrides(pairs: &[(&str, f64)]) -> ParamValues {
    pairs.iter().map(|(k, v)| (k.to_string(), *v)).collect()
}

#[test]
fn shear_relative_matches_the_runtime_state_space() {
    let der = fixture("shear_relative");
    check!(shear_relative, &der, &ParamValues::new());
    check!(
        shear_relative,
        &der,
        &overrides(&[("m2", 1.6e5), ("c3", 0.9e6)])
    );
}

#[test]
fn pendulum_cart_matches_the_runtime_state_space() {
    let der = fixture("pendulum_cart");
    assert!(der.lin.mass.nonzeros().any(|(i, j, _)| i != j), "M coupled");
    check!(pendulum_cart, &der, &ParamValues::new());
    check!(
        pendulum_cart,
        &der,
        &overrides(&[("th0", 0.6), ("mp", 0.9)])
    );
}

#[test]
fn coupled_mass_with_e1_and_e2_matches_the_runtime_state_space() {
    let der = model_dsl::derive_source("sway", SWAY_SOURCE).expect("derives");
    assert!(der.lin.mass.nonzeros().any(|(i, j, _)| i != j), "M coupled");
    assert!(der.lin.input_damping.nnz() > 0, "E1 ≠ 0");
    check!(sway, &der, &ParamValues::new());
    check!(sway, &der, &overrides(&[("m2", 1.1), ("c3", 2.0)]));
}

/// The same building in absolute coordinates has no base motion: its module keeps the
/// plain API (`output(x, u)`, no `d1`).
#[test]
fn a_model_without_base_motion_keeps_the_plain_api() {
    let p = shear_absolute::Params::default();
    let model = shear_absolute::Model::new(&p);
    let y = model.output(&[0.0; 6], &[1.0]);
    let ss: shear_absolute::StateSpace = shear_absolute::state_space(&p);
    assert_eq!(ss.d[0][0], y[0]);
    let der = fixture("shear_absolute");
    assert_eq!(der.lin.input_mass.nnz(), 0);
}
