//! Base motion (issue 23): a kinetic energy that holds an input's rate gives E2,
//! `M q̈ + C q̇ + K q + G = E0 u + E1 u̇ + E2 ü`, and a state space without input
//! derivatives. Checked against two independent references:
//!
//! - a three-storey shear building in floor displacements relative to the ground
//!   (E2 = −M·1) against the same building in absolute coordinates (no E2): x = y + xg,
//!   so H_rel(jω) = H_abs(jω) − 1 for every floor, and the rates H_rel − jω, to 1e-9;
//! - a cart with a pendulum on a horizontally driven base against SymPy's full
//!   Euler–Lagrange derivation (`tools/base_motion_references.py` prints the numbers
//!   below): every matrix and the frequency response.
//!
//! Both responses come from the state space x = [q − P u ; q̇ − P u̇ − F u]:
//! y = C (jωI − A)⁻¹ B + D + jω D1 (D1 the feedthrough of u̇).

use model_dsl::matrices::MatrixKind;
use model_dsl::numeric::StateSpace;
use model_dsl::output::{DeriveJson, Format, render};
use model_dsl::{Derivation, ParamValues, derive_file, derive_source};
use nalgebra::{Complex, DMatrix};
use std::path::Path;

fn fixture(name: &str) -> Derivation {
    derive_file(Path::new(&format!(
        "{}/../tests/fixtures/base_motion/{name}.sdm",
        env!("CARGO_MANIFEST_DIR")
    )))
    .unwrap()
}

fn state_space(der: &Derivation) -> StateSpace {
    der.linear_system(&ParamValues::new())
        .unwrap()
        .state_space()
        .unwrap()
}

/// y(jω) per unit input: C (jωI − A)⁻¹ B + D + jω D1 (2n × m).
fn frf(ss: &StateSpace, w: f64) -> DMatrix<Complex<f64>> {
    let c = |a: &DMatrix<f64>| a.map(|x| Complex::new(x, 0.0));
    let s = Complex::new(0.0, w);
    let n = ss.a.nrows();
    let z = DMatrix::<Complex<f64>>::identity(n, n) * s - c(&ss.a);
    let x = z.lu().solve(&c(&ss.b)).expect("jω is no eigenvalue");
    c(&ss.c) * x + c(&ss.d) + c(&ss.d1) * s
}

fn close(a: Complex<f64>, b: Complex<f64>, tol: f64) -> bool {
    (a - b).norm() <= tol * b.norm().max(1.0)
}

#[test]
fn shear_building_relative_is_absolute_minus_one() {
    let (rel, abs) = (fixture("shear_relative"), fixture("shear_absolute"));
    // E2 = −M·1, exactly the floors' masses; the absolute model has none.
    let e2 = rel.lin.matrix(MatrixKind::E2);
    let masses = ["m1", "m2", "m3"];
    for (i, m) in masses.iter().enumerate() {
        assert_eq!(e2.get(i, 0).to_string(), format!("-{m}"));
    }
    assert_eq!(abs.lin.matrix(MatrixKind::E2).nnz(), 0);
    let (ss_rel, ss_abs) = (state_space(&rel), state_space(&abs));
    assert!(ss_abs.d1.iter().all(|x| *x == 0.0));
    assert!(ss_rel.d1.iter().any(|x| *x != 0.0));
    // Below, between and above the three modes (17.9, 45.1 and 64.3 rad/s).
    for w in [0.3, 5.0, 27.6, 50.0, 74.0, 110.0, 400.0, 3000.0] {
        let (h_rel, h_abs) = (frf(&ss_rel, w), frf(&ss_abs, w));
        for i in 0..3 {
            // Floor displacement: y = x − xg.
            let want = h_abs[(i, 0)] - Complex::new(1.0, 0.0);
            assert!(
                close(h_rel[(i, 0)], want, 1e-9),
                "floor {i} at ω = {w}: {} against {want}",
                h_rel[(i, 0)]
            );
            // Floor rate: ẏ = ẋ − ẋg, which needs D1 (u̇'s feedthrough).
            let want = h_abs[(3 + i, 0)] - Complex::new(0.0, w);
            assert!(
                close(h_rel[(3 + i, 0)], want, 1e-9),
                "rate of floor {i} at ω = {w}: {} against {want}",
                h_rel[(3 + i, 0)]
            );
        }
    }
}

/// `tools/base_motion_references.py`: the matrices of pendulum_cart.sdm, row-major.
const PENDULUM_MATRICES: [(&str, &[f64]); 7] = [
    (
        "M",
        &[3.7, 0.29590240454692435, 0.29590240454692435, 0.16175],
    ),
    ("C", &[6.0, 0.0, 0.0, 0.3]),
    ("K", &[800.0, 0.0, 0.0, 42.902802588605326]),
    ("E0", &[0.0, 0.0]),
    ("E1", &[0.0, 0.0]),
    ("E2", &[-3.7, -0.29590240454692435]),
    ("G", &[0.0, 1.0596056597084629]),
];

/// `tools/base_motion_references.py`: (ω, Re H_x, Im H_x, Re H_th, Im H_th) from ub.
const PENDULUM_FRF: [[f64; 5]; 4] = [
    [
        1.0,
        0.004648810395857186,
        -3.5046313288124755e-05,
        0.0069549826874740275,
        -4.90597439140675e-05,
    ],
    [
        7.0,
        0.3041779129901007,
        -0.02161607649337315,
        0.5381497178025404,
        -0.041270790478421006,
    ],
    [
        15.0,
        -1.872311631816678,
        -0.9049493944870762,
        -10.366847925475646,
        -2.089235270447466,
    ],
    [
        40.0,
        -1.1905495386142286,
        -0.0726305222552244,
        0.4077462705602387,
        0.18193579909232044,
    ],
];

#[test]
fn pendulum_on_a_driven_base_matches_sympy() {
    let der = fixture("pendulum_cart");
    let sys = der.linear_system(&ParamValues::new()).unwrap();
    for (symbol, want) in PENDULUM_MATRICES {
        let kind = MatrixKind::ALL
            .into_iter()
            .find(|k| k.spec().symbol == symbol)
            .unwrap();
        let got = sys.matrix(kind);
        let got: Vec<f64> = (0..got.nrows())
            .flat_map(|i| (0..got.ncols()).map(move |j| (i, j)))
            .map(|(i, j)| got[(i, j)])
            .collect();
        assert_eq!(got.len(), want.len(), "{symbol}");
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g - w).abs() <= 1e-9 * w.abs().max(1.0),
                "{symbol}: {got:?} against {want:?}"
            );
        }
    }
    let ss = state_space(&der);
    for [w, hx_re, hx_im, hth_re, hth_im] in PENDULUM_FRF {
        let h = frf(&ss, w);
        for (i, want) in [Complex::new(hx_re, hx_im), Complex::new(hth_re, hth_im)]
            .into_iter()
            .enumerate()
        {
            assert!(
                close(h[(i, 0)], want, 1e-9),
                "output {i} at ω = {w}: {} against {want}",
                h[(i, 0)]
            );
        }
    }
}

/// The E2 entry of the pendulum keeps its factor of the coordinates at the operating
/// point: `-l*mp*cos(th0)`, symbolic like every entry.
#[test]
fn e2_is_symbolic() {
    let der = fixture("pendulum_cart");
    let e2 = der.lin.matrix(MatrixKind::E2);
    assert_eq!(e2.get(0, 0).to_string(), "-mc - mp");
    assert_eq!(e2.get(1, 0).to_string(), "-l*mp*cos(th0)");
}

/// With base motion the JSON has `E2` and `D1`, and reads back to the same E2; without
/// it neither key is written (the snapshots pin those bytes).
#[test]
fn json_has_e2_and_d1_only_with_base_motion() {
    let der = fixture("shear_relative");
    let json = render(&der, &ParamValues::new(), Format::Json).unwrap();
    assert!(json.contains("\"E2\"") && json.contains("\"D1\""));
    let doc: DeriveJson = serde_json::from_str(&json).unwrap();
    let sys = doc.linear_system().unwrap();
    assert_eq!(sys.e2[(2, 0)], -1.5e5);
    let abs = fixture("shear_absolute");
    let json = render(&abs, &ParamValues::new(), Format::Json).unwrap();
    assert!(!json.contains("\"E2\"") && !json.contains("\"D1\""));
    for format in [
        Format::Text,
        Format::Markdown,
        Format::Latex,
        Format::Matlab,
        Format::Python,
    ] {
        let with = render(&der, &ParamValues::new(), format).unwrap();
        let without = render(&abs, &ParamValues::new(), format).unwrap();
        assert!(with.contains("E2") || with.contains("E_2"), "{format:?}");
        assert!(
            !without.contains("E2") && !without.contains("E_2"),
            "{format:?}"
        );
    }
}

/// T must be a quadratic form in the rates q̇ and u̇ together.
#[test]
fn a_kinetic_energy_not_quadratic_in_the_input_rate_is_refused() {
    let text = "coord x [m]; input u [m]; param m = 1 [kg];
        T = 1/2*m*dot(x)^2 + m*dot(u)^2*dot(x);";
    let e = derive_source("t.sdm", text).unwrap_err().to_string();
    assert!(
        e.contains("the kinetic energy `T` must be a quadratic form in the rates"),
        "{e}"
    );
}

/// `--sensitivities` and the analysis's FRF sensitivities with base motion: ∂B, ∂D and
/// ∂D1 (through P = M⁻¹E2) equal central finite differences of the state space, for every
/// parameter of the pendulum (l enters M, K, G and E2), to 1e-6.
#[test]
fn state_space_derivatives_hold_e2() {
    use model_dsl::numeric::state_space_derivative;
    let der = fixture("pendulum_cart");
    let ps = der.parametric();
    assert!(ps.sensitivities(&ParamValues::new()).is_ok());
    let values = ps.param_values(&ParamValues::new()).unwrap();
    let labels = |k: MatrixKind, i: usize, j: usize| format!("{k:?}[{i}, {j}]");
    let derivatives = ps
        .parameter_derivatives()
        .evaluate_all(&values, &labels)
        .unwrap();
    let sys = der.linear_system(&ParamValues::new()).unwrap();
    for d in &derivatives {
        let ds = state_space_derivative(&sys, d).unwrap();
        let p = values[&d.parameter];
        let h = 1e-6 * p.abs().max(1e-3);
        let at = |x: f64| {
            let over = ParamValues::from([(d.parameter.clone(), x)]);
            der.linear_system(&over).unwrap().state_space().unwrap()
        };
        let (plus, minus) = (at(p + h), at(p - h));
        for (name, exact, fd) in [
            ("B", &ds.b, (&plus.b - &minus.b) / (2.0 * h)),
            ("D", &ds.d, (&plus.d - &minus.d) / (2.0 * h)),
            ("D1", &ds.d1, (&plus.d1 - &minus.d1) / (2.0 * h)),
        ] {
            let err = (exact - &fd).amax();
            assert!(
                err <= 1e-6 * fd.amax().max(1.0),
                "∂{name}/∂{}: {exact} against {fd}",
                d.parameter
            );
        }
    }
}
