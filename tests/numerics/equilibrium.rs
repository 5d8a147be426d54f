//! `--equilibrium`: the rest position q* against independent computations — the force
//! balance ∂V/∂q − Q = 0 at q* by central differences of the energy itself, closed forms
//! (a pendulum under a constant torque, a quartic spring under gravity) — the failures, each
//! naming its coordinate, and the CLI (JSON `operating_point`, emitted defaults, report).

use crate::support::cli::symdyn;
use std::path::Path;

use model_dsl::numeric::equilibrium::EquilibriumError;
use model_dsl::{Derivation, ParamValues, Symbol, derive_file, derive_source};

const PLANTER: &str = "models/shallot_planter.sdm";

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
    let pendulum = "model p;\nparam m = 2 [kg];\nparam l = 0.5 [m];\nparam g = 9.81 [m/s^2];\n\
                    param tau = 4 [N*m];\ncoord th [rad];\nT = 1/2*m*l^2*dot(th)^2;\n\
                    V = m*g*l*(1 - cos(th)) - tau*th;\n";
    let der = derive_source("p.sdm", pendulum).unwrap();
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
    let quartic = "model q;\nparam m = 3 [kg];\nparam g = 9.81 [m/s^2];\nparam k = 5e4 [N/m^3];\n\
                   param d = 0.02 [m];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\n\
                   V = m*g*x + 1/4*k*(x + d)^4;\n";
    let der = derive_source("q.sdm", quartic).unwrap();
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
        matches!(&e, EquilibriumError::SingularStiffness { coordinate, .. } if coordinate == "y"),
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
        matches!(&e, EquilibriumError::SingularStiffness { iteration: 0, .. }),
        "{e}"
    );
    // ∂V/∂x = m g + k (x + a)² > 0 everywhere: no rest position; Newton stalls at x = −a.
    let e = failure(
        "model n;\nparam m = 1 [kg];\nparam g = 9.81 [m/s^2];\nparam k = 100 [N/m^2];\nparam a = 1 [m];\n\
         coord x [m];\nT = 1/2*m*dot(x)^2;\nV = m*g*x + 1/3*k*(x + a)^3;\n",
    );
    match &e {
        EquilibriumError::NoEquilibrium {
            coordinate,
            residual,
            ..
        } => {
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
