//! `operating_point zero;`: a model linearized at q = 0 on purpose says so once, with a
//! reason, and is not warned that q = 0 is not a static equilibrium; without it, a model
//! whose static load G at q = 0 is not zero and whose matrices depend on q is warned
//! (`Derivation::unbalanced_warning`), with G's entries and units.

use model_dsl::Energy;
use model_dsl::TermOf;
use model_dsl::matrices::MatrixKind;
use model_dsl::{Derivation, ParamValues, derive_source};

const CARRIER: &str = include_str!("../../../tests/fixtures/operating_point/hanging_carrier.sdm");

fn derive(source: &str) -> Derivation {
    derive_source("m.sdm", source).unwrap_or_else(|e| panic!("{e}"))
}

fn error(source: &str) -> String {
    match derive_source("m.sdm", source) {
        Ok(_) => panic!("no error for:\n{source}"),
        Err(e) => e.to_string(),
    }
}

/// The hanging carrier with `decl` put before its `T`.
fn carrier_with(decl: &str) -> String {
    CARRIER.replacen("\nT = ", &format!("\n{decl}\nT = "), 1)
}

#[test]
fn the_hanging_carrier_at_q_0_is_warned_with_its_static_load_and_units() {
    let der = derive(CARRIER);
    let u = der.unbalanced(&ParamValues::new()).expect("warned");
    // G = ∂V/∂q at q = 0: −(mc + mp)·g and −kt·th0, computed here by hand.
    let (gx, gth) = (-(2.0 + 0.5) * 9.81, -1.5 * 0.6);
    assert_eq!(u.load.len(), 2);
    assert_eq!((u.load[0].0.as_str(), u.load[0].2.as_str()), ("x", "N"));
    assert_eq!((u.load[1].0.as_str(), u.load[1].2.as_str()), ("th", "N*m"));
    assert!((u.load[0].1 - gx).abs() < 1e-12, "{:?}", u.load);
    assert!((u.load[1].1 - gth).abs() < 1e-12, "{:?}", u.load);
    assert_eq!(u.of, TermOf::Energy(Energy::Potential));
    assert_eq!(u.matrices(), "K");

    let w = der.unbalanced_warning(&ParamValues::new()).unwrap();
    let text = w.render(der.file.as_deref());
    assert!(
        text.starts_with(
            "warning: the model is linearized at q = 0, which is not a static equilibrium: \
             G[x] = -24.5250 N, G[th] = -0.9000 N*m\n"
        ),
        "{text}"
    );
    // At the first term of `V` that is not quadratic in q: −mp·g·(x + L·cos(th)).
    assert!(text.contains("--> m.sdm:37:"), "{text}");
    assert!(text.contains("^^^^"), "{text}");
    assert!(
        text.contains("this term of `V` makes K depend on the coordinates"),
        "{text}"
    );
    assert!(text.contains("`--equilibrium`"), "{text}");
    assert!(text.contains("`operating_point zero;`"), "{text}");
}

#[test]
fn parameter_values_decide_whether_g_is_zero() {
    let der = derive(CARRIER);
    // With no gravity and the torsion spring at rest at th = 0, q = 0 is an equilibrium.
    let values: ParamValues = [("g".to_string(), 0.0), ("th0".to_string(), 0.0)].into();
    assert_eq!(der.unbalanced(&values), None);
    // Gravity alone: only G[x] is not zero.
    let values: ParamValues = [("th0".to_string(), 0.0)].into();
    let u = der.unbalanced(&values).unwrap();
    assert_eq!(u.load.len(), 1);
    assert_eq!(u.load[0].0, "x");
}

#[test]
fn a_model_whose_matrices_do_not_depend_on_q_is_not_warned() {
    // A linear spring under gravity: q* ≠ 0, but M, C, K are the same there.
    let linear = "model hang;\nparam m = 2 [kg];\nparam k = 800 [N/m];\nparam g = 9.81 [m/s^2];\n\
                  coord x [m];\nT = 1/2*m*dot(x)^2;\nV = -m*g*x + 1/2*k*x^2;\n";
    assert_eq!(derive(linear).unbalanced(&ParamValues::new()), None);
    // The same with a cubic term: warned, at the term `1/4*k3*x^4`.
    let cubic = linear
        .replace("1/2*k*x^2;", "1/2*k*x^2 + 1/4*k3*x^4;")
        .replace("coord x", "param k3 = 1e6 [N/m^3];\ncoord x");
    let der = derive(&cubic);
    let w = der.unbalanced_warning(&ParamValues::new()).unwrap();
    let text = w.render(der.file.as_deref());
    assert!(text.contains("--> m.sdm:8:26\n"), "{text}");
    assert!(text.contains("^^^^^^^^^^\n"), "{text}");
    // M depending on q is as good a reason (T holds a coordinate), and so is a force not
    // affine in q.
    let mass = "model hang;\nparam m = 2;\nparam k = 800;\nparam g = 9.81;\ncoord x;\n\
                T = 1/2*m*(1 + x^2)*dot(x)^2;\nV = -m*g*x + 1/2*k*x^2;\n";
    let u = derive(mass).unbalanced(&ParamValues::new()).unwrap();
    assert_eq!((u.matrices(), u.statement.as_str()), ("M", "T"));
    let force = cubic.replace(
        "V = -m*g*x + 1/2*k*x^2 + 1/4*k3*x^4;",
        "V = 1/2*k*x^2;\nQ[x] = m*g - k3*x^3;",
    );
    let u = derive(&force).unbalanced(&ParamValues::new()).unwrap();
    assert_eq!((u.matrices(), u.statement.as_str()), ("K, C or E0", "Q[x]"));
    // A force affine in q is not: K = k + c, constant.
    let affine = force.replace("k3*x^3", "k*x");
    assert_eq!(derive(&affine).unbalanced(&ParamValues::new()), None);
}

#[test]
fn the_declaration_silences_the_warning_and_keeps_its_reason() {
    let der = derive(&carrier_with(
        "/// Deviations from the unloaded position, on purpose.\noperating_point zero;",
    ));
    assert_eq!(der.unbalanced(&ParamValues::new()), None);
    let stated = der.model.operating_point.as_ref().unwrap();
    assert_eq!(
        stated.reason,
        "Deviations from the unloaded position, on purpose."
    );
    // Nothing else changes: the same matrices as without it.
    let plain = derive(CARRIER);
    for kind in MatrixKind::ALL {
        assert_eq!(der.lin.matrix(kind), plain.lin.matrix(kind), "{kind:?}");
    }
    // The static equilibrium is still there to be asked for.
    let (at, _) = der.at_equilibrium(&ParamValues::new()).unwrap();
    assert_eq!(at.unbalanced(&ParamValues::new()), None);
}

#[test]
fn the_planter_states_its_operating_point_and_is_not_warned() {
    let planter = include_str!("../../../models/shallot_planter.sdm");
    let der = derive(planter);
    assert!(der.model.operating_point.is_some());
    assert_eq!(der.unbalanced(&ParamValues::new()), None);
    // Without the declaration it would be warned, for G[zt] = g·mt − A·s0ⁿ·(kφ + kc/b).
    let start = planter.find("/// The paper's perturbation form").unwrap();
    let end = planter.find("operating_point zero;").unwrap() + "operating_point zero;".len();
    let bare = format!("{}{}", &planter[..start], &planter[end..]);
    let u = derive(&bare).unbalanced(&ParamValues::new()).unwrap();
    let (g, mt, a, s0, n, kphi, kc, b) = (9.81, 13.4, 0.012, 0.03, 0.7, 1262.53e3, 16.03e3, 0.06);
    let gzt: f64 = g * mt - a * f64::powf(s0, n) * (kphi + kc / b);
    assert!((gzt + 1445.0).abs() < 1.0, "{gzt}");
    let zt = u.load.iter().find(|(c, _, _)| c == "zt").unwrap();
    assert!(
        (zt.1 - gzt).abs() < 1e-9 * gzt.abs(),
        "{:?} against {gzt}",
        u.load
    );
    assert_eq!(zt.2, "N");
}

#[test]
fn a_wrong_declaration_is_an_error_at_its_token() {
    let e = error(&carrier_with("/// why\noperating_point rest;"));
    assert!(e.contains("error: unknown operating point `rest`"), "{e}");
    assert!(e.contains("--> m.sdm:37:17"), "{e}");
    let e = error(&carrier_with("operating_point zero;"));
    assert!(
        e.contains("error: say why q = 0 is the operating point"),
        "{e}"
    );
    assert!(e.contains("--> m.sdm:36:1"), "{e}");
    let e = error(&carrier_with(
        "/// why\noperating_point zero;\n/// again\noperating_point zero;",
    ));
    assert!(
        e.contains("error: the operating point is stated twice"),
        "{e}"
    );
    assert!(e.contains("--> m.sdm:39:1"), "{e}");
    assert!(e.contains("first stated here (at m.sdm:37:1)"), "{e}");
    let e = error(&carrier_with(
        "/// why\n#[allow(unused)]\noperating_point zero;",
    ));
    assert!(
        e.contains("`#[allow(unused)]` applies to a declaration"),
        "{e}"
    );
    let e = error(&carrier_with("/// why\noperating_point;"));
    assert!(e.contains("expected the operating point's name"), "{e}");
}
