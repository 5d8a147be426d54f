//! `--equilibrium`: the rest position q* against independent computations — the force
//! balance ∂V/∂q − Q = 0 at q* by central differences of the energy itself, closed forms
//! (a pendulum under a constant torque, a quartic spring under gravity) — the failures, each
//! naming its coordinate, and the CLI (JSON `operating_point`, emitted defaults, report).

use crate::support::cli::symdyn;
use std::path::Path;

use model_dsl::numeric::{EquilibriumError, NewtonError};
use model_dsl::{Derivation, ParamValues, Symbol, derive_file, derive_source};

const PLANTER: &str = "models/shallot_planter.sdm";
const CARRIER: &str = "tests/fixtures/operating_point/hanging_carrier.sdm";

/// A pendulum under a constant torque.
const PENDULUM: &str = "model p;\nparam m = 2 [kg];\nparam l = 0.5 [m];\nparam g = 9.81 [m/s^2];\n\
                        param tau = 4 [N*m];\ncoord th [rad];\nT = 1/2*m*l^2*dot(th)^2;\n\
                        V = m*g*l*(1 - cos(th)) - tau*th;\n";
/// A preloaded quartic spring under gravity.
const QUARTIC: &str = "model q;\nparam m = 3 [kg];\nparam g = 9.81 [m/s^2];\nparam k = 5e4 [N/m^3];\n\
                       param d = 0.02 [m];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\n\
                       V = m*g*x + 1/4*k*(x + d)^4;\n";

/// q* of every model here that has one, to 30 digits: `python3 tools/equilibrium_references.py`
/// (mpmath's Newton at 40 digits on SymPy's exact gradient of the model's V).
const REFERENCES: &[(&str, &[&str])] = &[
    // hardening_spring: x
    ("hardening_spring", &["1.98528492193639834009549741953e-2"]),
    // hanging_carrier: x, th
    (
        "hanging_carrier",
        &[
            "3.66658993140036020530253416563e-2",
            "3.05213047850067787789172036148e-1",
        ],
    ),
    // half_car: z, th, zf, zr
    (
        "half_car",
        &[
            "-2.35422698412698412698412698413e-1",
            "-1.43665788579164712430136690069e-2",
            "-3.4662e-2",
            "-2.70164285714285714285714285714e-2",
        ],
    ),
    // pendulum: th
    ("pendulum", &["4.19985481941582781123507233943e-1"]),
    // quartic: x
    ("quartic", &["-1.03805673237428956312250617078e-1"]),
    // planter: z1, phi1, theta1, z2, phi2, theta2, zt, psi3
    (
        "planter",
        &[
            "-8.87059539766583414134870056802e-2",
            "-1.94322141069093110398139460354e-2",
            "0.0",
            "-5.72395358152865304388767670863e-2",
            "-9.02983926900990289954179648485e-3",
            "0.0",
            "1.08291737909589867895312296958e-2",
            "0.0",
        ],
    ),
];

/// Issue 20, point 4: Newton iterates to the rounding floor, q* within 1e-14 of the
/// 30-digit root (relative; a coordinate whose root is 0 within 1e-14 of the largest |q*|).
#[test]
fn equilibria_reach_the_30_digit_roots() {
    let model = |name: &str| match name {
        "pendulum" => derive_source("p.sdm", PENDULUM).unwrap(),
        "quartic" => derive_source("q.sdm", QUARTIC).unwrap(),
        "planter" => derive_file(Path::new(PLANTER)).unwrap(),
        other => {
            derive_file(&Path::new("tests/fixtures/operating_point").join(format!("{other}.sdm")))
                .unwrap()
        }
    };
    for (name, digits) in REFERENCES {
        let (_, point) = model(name).at_equilibrium(&ParamValues::new()).unwrap();
        let reference: Vec<f64> = digits.iter().map(|d| d.parse().unwrap()).collect();
        let largest = reference.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for ((c, x), r) in point.coordinates.iter().zip(&reference) {
            let scale = if *r == 0.0 { largest } else { r.abs() };
            assert!(
                (x - r).abs() <= 1e-14 * scale,
                "{name}: {c}* = {x:e} against {r:e}: {:.2e} relative ({} steps)",
                (x - r).abs() / scale,
                point.iterations
            );
        }
    }
}

/// Issue 20, point 6: G at q* is exactly 0 in `derive --equilibrium`, frozen or not (the
/// reduced model keeps the point and its G = 0, not Newton's residual).
#[test]
fn g_is_zero_at_the_equilibrium_frozen_or_not() {
    for extra in [&[][..], &["--freeze", "th"][..]] {
        let mut args = vec!["derive", CARRIER, "--equilibrium", "--format", "json"];
        args.extend_from_slice(extra);
        let o = symdyn(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let json: model_dsl::output::DeriveJson = serde_json::from_slice(&o.stdout).unwrap();
        assert!(json.operating_point.is_some(), "{extra:?}");
        assert!(!json.matrices.g.numeric.is_empty());
        assert!(
            json.matrices.g.numeric.iter().all(|g| *g == 0.0),
            "{extra:?}: {:?}",
            json.matrices.g.numeric
        );
        args.truncate(3);
        args.extend_from_slice(extra);
        let text = String::from_utf8(symdyn(&args).stdout).unwrap();
        let g = text
            .lines()
            .filter(|l| l.trim_start().starts_with("G["))
            .collect::<Vec<_>>();
        assert!(
            g.iter().all(|l| !l.contains('e')),
            "{extra:?}: {g:?}\n{text}"
        );
    }
    // The library's: the frozen derivation keeps the point, G = 0.
    let der = derive_file(Path::new(CARRIER)).unwrap();
    let (eq, point) = der.at_equilibrium(&ParamValues::new()).unwrap();
    let frozen = eq.frozen(&["th".to_string()]).unwrap();
    assert_eq!(frozen.operating_point.as_ref(), Some(&point));
    assert!(frozen.lin.static_load.nonzeros().next().is_none());
}

/// An expression of the model at q (coordinates), inputs and rates at zero, parameters at
/// their defaults.
fn at(der: &Derivation, e: &model_dsl::Expr, q: &[f64]) -> f64 {
    let m = &der.model;
    e.eval(&|s: &Symbol| {
        if s.order > 0 {
            return Some(0.0);
        }
        if let Some(i) = m.coords.iter().position(|c| *c.name == *s.name) {
            return Some(q[i]);
        }
        if m.inputs.iter().any(|u| *u.name == *s.name) {
            return Some(0.0);
        }
        m.param(&s.name).map(|p| p.value)
    })
    .unwrap()
}

#[test]
fn the_planter_rests_where_the_energy_is_stationary() {
    let der = derive_file(Path::new(PLANTER)).unwrap();
    let (eq, point) = der.at_equilibrium(&ParamValues::new()).unwrap();
    let q: Vec<f64> = point.coordinates.iter().map(|c| c.1).collect();
    let n = q.len();
    // ∂V/∂q_i − Q_i at q* by central differences of V (the model's own energy, not the
    // derivation): zero to the differences' accuracy, against loads of ‖G(0)‖∞ = m1·g.
    let h = 1e-6;
    let g0 = 1370.0 * 9.81;
    let mut kfd = vec![vec![0.0; n]; n];
    for i in 0..n {
        let shifted = |d: f64| {
            let mut x = q.clone();
            x[i] += d;
            x
        };
        let dv = (at(&der, &der.model.potential, &shifted(h))
            - at(&der, &der.model.potential, &shifted(-h)))
            / (2.0 * h);
        let force = at(&der, &der.model.forces[i], &q);
        assert!(
            (dv - force).abs() < 1e-8 * g0,
            "{}: ∂V/∂q − Q = {}",
            der.model.coords[i].name,
            dv - force
        );
        // The stiffness at q*: differences of the energy's gradient.
        for j in 0..n {
            let grad = |x: &[f64]| {
                let mut a = x.to_vec();
                let mut b = x.to_vec();
                a[j] += h;
                b[j] -= h;
                (at(&der, &der.model.potential, &a) - at(&der, &der.model.potential, &b))
                    / (2.0 * h)
            };
            kfd[i][j] = (grad(&shifted(1e-4)) - grad(&shifted(-1e-4))) / 2e-4;
        }
    }
    let sys = eq.linear_system(&ParamValues::new()).unwrap();
    for (i, row) in kfd.iter().enumerate() {
        for (j, &b) in row.iter().enumerate() {
            let a = sys.k[(i, j)];
            assert!(
                (a - b).abs() <= 1e-5 * (1.0 + a.abs().max(1e3)),
                "K[{i},{j}] {a} vs {b}"
            );
        }
    }
    assert_eq!(sys.g.amax(), 0.0);
    // The head floats up out of its assumed sinkage s0 = 0.03 m: the Bekker force at
    // s* = s0 − zt* balances its weight and the link, and its stiffness n·A·(kc/b + kphi)·s*^(n−1)
    // is K[zt, zt] − klink.
    let zt = q[6];
    let s = 0.03 - zt;
    let ksoil = 0.7 * 0.012 * (16.03e3 / 0.06 + 1262.53e3) * s.powf(-0.3);
    assert!((sys.k[(6, 6)] - 15e3 - ksoil).abs() < 1e-9 * ksoil);
    assert!(s > 0.0 && s < 0.03, "{s}");
}

#[test]
fn closed_forms_of_a_pendulum_and_a_quartic_spring() {
    // sin θ* = τ / (m g l), K* = m g l cos θ*, M = m l² unchanged.
    let der = derive_source("p.sdm", PENDULUM).unwrap();
    let (eq, point) = der.at_equilibrium(&ParamValues::new()).unwrap();
    let (mgl, tau): (f64, f64) = (2.0 * 9.81 * 0.5, 4.0);
    let th = (tau / mgl).asin();
    assert!((point.coordinates[0].1 - th).abs() < 1e-12, "{point:?}");
    let sys = eq.linear_system(&ParamValues::new()).unwrap();
    assert!((sys.k[(0, 0)] - mgl * th.cos()).abs() < 1e-9);
    assert_eq!(sys.m[(0, 0)], 0.5);
    // A parameter file moves the equilibrium: τ = 8 N·m.
    let (_, point) = der
        .at_equilibrium(&ParamValues::from([("tau".to_string(), 8.0)]))
        .unwrap();
    assert!((point.coordinates[0].1 - (8.0 / mgl).asin()).abs() < 1e-12);

    // A preloaded quartic spring, G = m g + k (x + d)³: x* = −d − (m g / k)^(1/3),
    // K* = 3 k (x* + d)².
    let der = derive_source("q.sdm", QUARTIC).unwrap();
    let (eq, point) = der.at_equilibrium(&ParamValues::new()).unwrap();
    let c = (3.0f64 * 9.81 / 5e4).cbrt();
    let x = -0.02 - c;
    // The residual ≤ 1e-10·‖G(0)‖∞ ≈ 3e-9 N over K* ≈ 1e3 N/m: x* to ~3e-12 m.
    assert!((point.coordinates[0].1 - x).abs() < 1e-11, "{point:?}");
    let k = eq.linear_system(&ParamValues::new()).unwrap().k[(0, 0)];
    assert!((k - 3.0 * 5e4 * c * c).abs() < 1e-6 * k);
    assert_eq!(
        eq.model.param("x_eq").unwrap().value,
        point.coordinates[0].1
    );
}

fn failure(text: &str) -> EquilibriumError {
    derive_source("f.sdm", text)
        .unwrap()
        .at_equilibrium(&ParamValues::new())
        .unwrap_err()
}

#[test]
fn failures_are_clear_and_name_the_coordinate() {
    // y has gravity and no spring: K is singular, and y is what has no restoring force.
    let e = failure(
        "model s;\nparam m = 1 [kg];\nparam g = 9.81 [m/s^2];\nparam k = 100 [N/m];\n\
         coord x [m];\ncoord y [m];\nT = 1/2*m*(dot(x)^2 + dot(y)^2);\nV = 1/2*k*x^2 + m*g*(x + y);\n",
    );
    assert!(
        matches!(&e, EquilibriumError::Newton(NewtonError::SingularStiffness { coordinate, .. }) if coordinate == "y"),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("coordinate `y` has no restoring force"),
        "{e}"
    );
    // A quartic spring at its rest length has no stiffness at q = 0, where Newton starts.
    let e = failure(
        "model q;\nparam m = 3 [kg];\nparam g = 9.81 [m/s^2];\nparam k = 5e4 [N/m^3];\n\
         coord x [m];\nT = 1/2*m*dot(x)^2;\nV = m*g*x + 1/4*k*x^4;\n",
    );
    assert!(
        matches!(
            &e,
            EquilibriumError::Newton(NewtonError::SingularStiffness { iteration: 0, .. })
        ),
        "{e}"
    );
    // ∂V/∂x = m g + k (x + a)² > 0 everywhere: no rest position; Newton stalls at x = −a.
    let e = failure(
        "model n;\nparam m = 1 [kg];\nparam g = 9.81 [m/s^2];\nparam k = 100 [N/m^2];\nparam a = 1 [m];\n\
         coord x [m];\nT = 1/2*m*dot(x)^2;\nV = m*g*x + 1/3*k*(x + a)^3;\n",
    );
    match &e {
        EquilibriumError::Newton(NewtonError::NoEquilibrium {
            coordinate,
            residual,
            ..
        }) => {
            assert_eq!(coordinate, "x");
            assert!(*residual >= 9.81 - 1e-9, "{e}");
        }
        other => panic!("{other}"),
    }
    assert!(
        e.to_string()
            .starts_with("no static equilibrium found: G cannot be lowered below 9.81"),
        "{e}"
    );
}

#[test]
fn every_output_gives_the_operating_point() {
    let der = derive_file(Path::new(PLANTER)).unwrap();
    let (_, point) = der.at_equilibrium(&ParamValues::new()).unwrap();
    let o = symdyn(&["derive", PLANTER, "--equilibrium", "--format", "json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: model_dsl::output::DeriveJson = serde_json::from_slice(&o.stdout).unwrap();
    let op = json.operating_point.expect("operating_point");
    for (name, x) in &point.coordinates {
        assert_eq!(op[name], *x, "{name}");
    }
    assert!(json.matrices.g.numeric.iter().all(|g| *g == 0.0));
    // Without --equilibrium the key is absent (the JSON is as before).
    let o = symdyn(&["derive", PLANTER, "--format", "json"]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("operating_point"));

    let o = symdyn(&["derive", PLANTER, "--equilibrium"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("Linearized at the static equilibrium q*"),
        "{text}"
    );
    let zt = point.coordinates[6].1;
    assert!(text.contains(&format!("zt* = {zt} [m]")), "{text}");

    let o = symdyn(&["emit", PLANTER, "--equilibrium"]);
    let code = String::from_utf8(o.stdout).unwrap();
    assert!(
        code.contains(&format!("zt_eq: {zt},")),
        "generated Params default"
    );

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = symdyn(&[
        "analyze",
        PLANTER,
        "--equilibrium",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let s = 0.03 - zt;
    let row = format!(
        "| planting head sinkage | `s0 + q9 - zt` | {s:.4} | m | 0.0300 (`s0`) | {:.4} |",
        s / 0.03
    );
    assert!(md.contains("## 1. Static equilibrium"), "{md}");
    assert!(md.contains(&row), "{row}\n{md}");
}
