//! Generated code (`generated`, `symdyn_codegen::model!`) against the runtime derivation
//! of `model-dsl` (nalgebra): matrices, static load and state space to 1e-12.

use generated::shallot_planter as sp;
use model_dsl::{Derivation, ParamValues};
use nalgebra::DMatrix;

const TOL: f64 = 1e-12;

/// |a − b| ≤ 1e-12 · max(|b|, 1e-3 · max|B|) entrywise: relative, with a floor at the
/// matrix's own scale for entries that are sums with cancellation.
fn assert_close<const R: usize, const C: usize>(
    what: &str,
    got: &[[f64; C]; R],
    want: &DMatrix<f64>,
) {
    assert_close_with(what, got, want, true)
}

/// `exact_zeros`: runtime zeros must be exact zeros (true where M is diagonal; with a
/// coupled M the runtime's zeros can come from cancellation).
pub(super) fn assert_close_with<const R: usize, const C: usize>(
    what: &str,
    got: &[[f64; C]; R],
    want: &DMatrix<f64>,
    exact_zeros: bool,
) {
    assert_eq!((R, C), want.shape(), "{what}: shape");
    let scale = want.amax();
    for i in 0..R {
        for j in 0..C {
            let (a, b) = (got[i][j], want[(i, j)]);
            let tol = TOL * b.abs().max(1e-3 * scale).max(f64::MIN_POSITIVE);
            assert!(
                (a - b).abs() <= tol,
                "{what}[{i}][{j}]: generated {a:e} vs runtime {b:e} (diff {:e})",
                (a - b).abs()
            );
            if exact_zeros && b == 0.0 {
                assert_eq!(a, 0.0, "{what}[{i}][{j}]: structural zero");
            }
        }
    }
}

fn planter() -> Derivation {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    model_dsl::derive_file(std::path::Path::new(&format!(
        "{root}/models/shallot_planter.sdm"
    )))
    .expect("planter derives")
}

fn perturbed() -> (sp::Params, ParamValues) {
    let mut p = sp::Params::default();
    let mut values = ParamValues::new();
    // Every parameter moved by a different factor (1 + 0.01·(k + 1)·(−1)^k).
    for (k, name) in sp::PARAMETERS.iter().enumerate() {
        let f = 1.0 + 0.01 * (k as f64 + 1.0) * if k % 2 == 0 { 1.0 } else { -0.5 };
        let v = p.get(name).unwrap() * f;
        assert!(p.set(name, v));
        values.insert(name.to_string(), v);
    }
    (p, values)
}

fn check_planter(p: &sp::Params, values: &ParamValues) {
    let der = planter();
    let sys = der.linear_system(values).expect("numeric system");
    assert_close("M", &sp::mass(p), &sys.m);
    assert_close("C", &sp::damping(p), &sys.c);
    assert_close("K", &sp::stiffness(p), &sys.k);
    assert_close("E0", &sp::input_stiffness(p), &sys.e0);
    assert_close("E1", &sp::input_damping(p), &sys.e1);
    let g = DMatrix::from_column_slice(sp::N_COORDINATES, 1, sys.g.as_slice());
    let got: [[f64; 1]; sp::N_COORDINATES] = sp::static_load(p).map(|x| [x]);
    assert_close("G", &got, &g);

    let ss = sys.state_space().expect("state space");
    let gen_ss = sp::state_space(p);
    assert_close("A", &gen_ss.a, &ss.a);
    assert_close("B", &gen_ss.b, &ss.b);
    assert_close("C_out", &gen_ss.c, &ss.c);
    assert_close("D", &gen_ss.d, &ss.d);

    // rhs and output at a generic point equal A x + B u, C x + D u.
    let model = sp::Model::try_new(p).expect("M positive definite");
    let x: [f64; 16] = core::array::from_fn(|i| 0.01 * (i as f64 + 1.0).sin());
    let u: [f64; 10] = core::array::from_fn(|k| 0.003 * (k as f64 + 2.0).cos());
    let xv = nalgebra::DVector::from_column_slice(&x);
    let uv = nalgebra::DVector::from_column_slice(&u);
    let dx = &ss.a * &xv + &ss.b * &uv;
    let y = &ss.c * &xv + &ss.d * &uv;
    let got_dx = model.rhs(&x, &u);
    let got_y = model.output(&x, &u);
    for i in 0..16 {
        let tol = 1e-12 * dx.amax();
        assert!(
            (got_dx[i] - dx[i]).abs() <= tol,
            "rhs[{i}]: {} vs {}",
            got_dx[i],
            dx[i]
        );
        assert!((got_y[i] - y[i]).abs() <= 1e-12 * y.amax(), "output[{i}]");
    }
    // The second-order form: q̈ = M⁻¹(E0 u + E1 u̇ − C q̇ − K q).
    let (q, qd) = (&got_y[..8], &got_y[8..]);
    let ud: [f64; 10] = core::array::from_fn(|k| 0.1 * (k as f64).sin());
    let rhs_vec = &sys.e0 * &uv + &sys.e1 * nalgebra::DVector::from_column_slice(&ud)
        - &sys.c * nalgebra::DVector::from_column_slice(qd)
        - &sys.k * nalgebra::DVector::from_column_slice(q);
    let qdd = sys.m.clone().cholesky().unwrap().solve(&rhs_vec);
    let got = model.accelerations(q.try_into().unwrap(), qd.try_into().unwrap(), &u, &ud);
    for i in 0..8 {
        assert!(
            (got[i] - qdd[i]).abs() <= 1e-12 * qdd.amax(),
            "accelerations[{i}]"
        );
    }
    // state() inverts output().
    let x2 = model.state(q.try_into().unwrap(), qd.try_into().unwrap(), &u);
    for i in 0..16 {
        assert!(
            (x2[i] - x[i]).abs() <= 1e-15 + 1e-12 * x[i].abs(),
            "state[{i}]"
        );
    }
}

#[test]
fn planter_matches_runtime_at_defaults() {
    let der = planter();
    let p = sp::Params::default();
    for par in &der.model.params {
        assert_eq!(p.get(&par.name), Some(par.value), "default of {}", par.name);
    }
    check_planter(&p, &ParamValues::new());
}

#[test]
fn planter_matches_runtime_at_perturbed_parameters() {
    let (p, values) = perturbed();
    check_planter(&p, &values);
}

#[test]
fn constants_and_names() {
    assert_eq!(sp::N_COORDINATES, 8);
    assert_eq!(sp::N_INPUTS, 10);
    assert_eq!(sp::N_STATES, 16);
    assert_eq!(
        sp::COORDINATES,
        ["z1", "phi1", "theta1", "z2", "phi2", "theta2", "zt", "psi3"]
    );
    assert_eq!(sp::INPUTS[9], "q10");
    assert_eq!(sp::STATES[8], "dot(z1)");
    assert_eq!(sp::PARAMETERS.len(), 38);
    assert_eq!(sp::Params::default().m1, 1370.0);
}

#[test]
fn f32_module_agrees_with_f64() {
    use generated::shallot_planter_f32 as sp32;
    let m64 = sp::Model::new(&sp::Params::default());
    let m32 = sp32::Model::new(&sp32::Params::default());
    let x: [f64; 16] = core::array::from_fn(|i| 0.01 * (i as f64 + 1.0).sin());
    let u: [f64; 10] = core::array::from_fn(|k| 0.003 * (k as f64 + 2.0).cos());
    let d64 = m64.rhs(&x, &u);
    let d32 = m32.rhs(&x.map(|v| v as f32), &u.map(|v| v as f32));
    let scale = d64.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for i in 0..16 {
        assert!(
            (d32[i] as f64 - d64[i]).abs() <= 1e-5 * scale,
            "f32 rhs[{i}]"
        );
    }
}

#[test]
fn try_new_rejects_a_mass_that_is_not_positive_definite() {
    let p = sp::Params {
        mt: -1.0,
        ..Default::default()
    };
    let err = sp::Model::try_new(&p).unwrap_err();
    assert_eq!(err.name(), "zt");
    assert_eq!(err.coordinate, 6);
}

/// A model with a non-diagonal mass matrix (a relative coordinate couples x1 and x2),
/// stated inline and as text, so that the LDLᵀ path is checked against the runtime.
macro_rules! both {
    ($source:ident: $($t:tt)*) => {
        symdyn_codegen::model! { $($t)* }
        const $source: &str = stringify!($($t)*);
    };
}

both! { COUPLED_SOURCE:
    model coupled;
    param m1 = 2.0 [kg];
    param m2 = 0.5 [kg];
    param m3 = 1.5 [kg];
    param k1 = 400 [N/m];
    param k2 = 150 [N/m];
    param k3 = 90 [N/m];
    param c1 = 3 [N*s/m];
    param c2 = 0.7 [N*s/m];
    param c3 = 1.1 [N*s/m];
    coord x1 [m];
    coord x2 [m];
    coord x3 [m];
    input y [m];
    force f [N] on x2;
    T = 1/2*m1*dot(x1)^2 + 1/2*m2*(dot(x1) + dot(x2))^2 + 1/2*m3*(dot(x1) + dot(x2) + dot(x3))^2;
    V = 1/2*k1*(x1 - y)^2 + 1/2*k2*x2^2 + 1/2*k3*x3^2;
    D = 1/2*c1*(dot(x1) - dot(y))^2 + 1/2*c2*dot(x2)^2 + 1/2*c3*dot(x3)^2;
}

#[test]
fn coupled_mass_matches_runtime() {
    let der = model_dsl::derive_source("coupled", COUPLED_SOURCE).expect("derives");
    assert!(
        der.lin.mass.nonzeros().any(|(i, j, _)| i != j),
        "M is not diagonal"
    );
    for overrides in [
        ParamValues::new(),
        ParamValues::from([("m2".to_string(), 0.8), ("k3".to_string(), 70.0)]),
    ] {
        let mut p = coupled::Params::default();
        for (k, v) in &overrides {
            assert!(p.set(k, *v));
        }
        let sys = der.linear_system(&overrides).unwrap();
        assert_close("M", &coupled::mass(&p), &sys.m);
        let ss = sys.state_space().unwrap();
        let g = coupled::state_space(&p);
        assert_close_with("A", &g.a, &ss.a, false);
        assert_close_with("B", &g.b, &ss.b, false);
        assert_close_with("D", &g.d, &ss.d, false);
        let model = coupled::Model::try_new(&p).unwrap();
        let x = [0.01, -0.02, 0.03, 0.1, 0.2, -0.3];
        let u = [0.005, 2.0];
        let dx = model.rhs(&x, &u);
        let want = &ss.a * nalgebra::DVector::from_column_slice(&x)
            + &ss.b * nalgebra::DVector::from_column_slice(&u);
        for i in 0..6 {
            assert!(
                (dx[i] - want[i]).abs() <= 1e-12 * want.amax(),
                "coupled rhs[{i}]"
            );
        }
    }
}

/// No inputs, a nonlinear potential, `sqrt` of a parameter, f32, options.
mod pendulum {
    symdyn_codegen::model! {
        #[symdyn(scalar = f32, module = pendulum32)]
        model pendulum;
        param m = 0.3 [kg];
        param len = 0.8 [m];
        param g = 9.81 [m/s^2];
        param cd = 0.02 [N*m*s/rad];
        /// Makes the `sqrt(len)` term an energy (units are checked).
        param lu = 1 [m^(1/2)];
        coord th [rad];
        T = 1/2*m*len^2*dot(th)^2;
        V = m*g*len*(1 - cos(th)) + 1/2*m*g*lu*sqrt(len)*th^2;
        D = 1/2*cd*dot(th)^2;
    }

    #[test]
    fn pendulum_without_inputs() {
        use pendulum32::*;
        assert_eq!(N_INPUTS, 0);
        let p = Params::default();
        assert_eq!(p.cd, 0.02);
        let k = stiffness(&p)[0][0];
        let want = 0.3 * 9.81 * 0.8 + 0.3 * 9.81 * 0.8f32.sqrt();
        assert!((k - want).abs() <= 1e-5 * want, "{k} vs {want}");
        let model = Model::try_new(&p).unwrap();
        let dx = model.rhs(&[0.1, 0.0], &[]);
        assert!((dx[1] + k / (0.3 * 0.64) * 0.1).abs() < 1e-4);
    }
}

/// `#[allow(unused)]` reaches the parser through the proc-macro's tokens as well: the
/// model compiles (any other attribute would be a `compile_error!`), and the unused
/// parameter stays a documented field of `Params`.
mod allow_unused {
    symdyn_codegen::model! {
        model spare;
        param m = 2 [kg];
        param k = 8 [N/m];
        /// kept for the record, used by no energy
        #[allow(unused)]
        param h = 0.9 [m];
        coord x [m];
        T = 1/2*m*dot(x)^2;
        V = 1/2*k*x^2;
    }

    #[test]
    fn an_allowed_unused_parameter_is_still_a_parameter() {
        let p = spare::Params::default();
        assert_eq!(p.h, 0.9);
        assert_eq!(spare::stiffness(&p)[0][0], 8.0);
        assert_eq!(spare::mass(&p)[0][0], 2.0);
    }
}

// Numeric coefficients: M = 1 and K = 1 (no multiplication), E0 = 2 and C = 3/10
// (literals), alongside a parameter.
both! { NUMERIC_SOURCE:
    model numeric;
    param k = 4 [N/m];
    // No units on the coordinates: the numeric coefficients are dimensionless by design,
    // so the unit check leaves these terms unchecked.
    coord x;
    coord z;
    force f [N] on x;
    input y [m];
    T = 1/2*dot(x)^2 + 1/2*dot(z)^2;
    V = 1/2*x^2 + 1/2*k*(z - y)^2 + (x - y)^2 - 1/2*x^2*2;
    D = 3/20*dot(x)^2;
}

#[test]
fn numeric_coefficients_match_runtime() {
    let der = model_dsl::derive_source("numeric", NUMERIC_SOURCE).expect("derives");
    let sys = der.linear_system(&ParamValues::new()).unwrap();
    let ss = sys.state_space().unwrap();
    let p = numeric::Params::default();
    assert_close("K", &numeric::stiffness(&p), &sys.k);
    let g = numeric::state_space(&p);
    assert_close("A", &g.a, &ss.a);
    assert_close("B", &g.b, &ss.b);
    let model = numeric::Model::new(&p);
    let dx = model.rhs(&[0.1, -0.2, 0.3, 0.4], &[1.5, 0.01]);
    let want = &ss.a * nalgebra::DVector::from_column_slice(&[0.1, -0.2, 0.3, 0.4])
        + &ss.b * nalgebra::DVector::from_column_slice(&[1.5, 0.01]);
    for i in 0..4 {
        assert!(
            (dx[i] - want[i]).abs() <= 1e-12 * want.amax(),
            "numeric rhs[{i}]"
        );
    }
}

/// The generated index constants point at their names in the name arrays: every
/// coordinate (in `coord` and `state`, position and rate) and every input.
#[test]
fn index_constants_match_the_name_arrays() {
    use generated::shallot_planter::{COORDINATES, INPUTS, STATES, coord, input, state};
    let coords = [
        (coord::Z1, state::Z1, state::DOT_Z1, "z1"),
        (coord::PHI1, state::PHI1, state::DOT_PHI1, "phi1"),
        (coord::THETA1, state::THETA1, state::DOT_THETA1, "theta1"),
        (coord::Z2, state::Z2, state::DOT_Z2, "z2"),
        (coord::PHI2, state::PHI2, state::DOT_PHI2, "phi2"),
        (coord::THETA2, state::THETA2, state::DOT_THETA2, "theta2"),
        (coord::ZT, state::ZT, state::DOT_ZT, "zt"),
        (coord::PSI3, state::PSI3, state::DOT_PSI3, "psi3"),
    ];
    assert_eq!(coords.len(), COORDINATES.len());
    for (q, x, xd, name) in coords {
        assert_eq!((COORDINATES[q], STATES[x]), (name, name));
        assert_eq!(STATES[xd], format!("dot({name})"));
    }
    let inputs = [
        input::Q1,
        input::Q2,
        input::Q3,
        input::Q4,
        input::Q5,
        input::Q6,
        input::Q7,
        input::Q8,
        input::Q9,
        input::Q10,
    ];
    assert_eq!(inputs.len(), INPUTS.len());
    for (k, i) in inputs.into_iter().enumerate() {
        assert_eq!(INPUTS[i], format!("q{}", k + 1));
    }
}
