//! Dimensional analysis (issue 8.3): a wrong model per check kind, located at its term;
//! symbolic exponents (Bekker) compared exactly; unit brackets hold only units (8.2).

use model_dsl::derive_source;

/// The rendered error of a model that must fail.
fn error(text: &str) -> String {
    match derive_source("w.sdm", text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const HEAD: &str =
    "param m = 2 [kg];\nparam k = 3 [N/m];\nparam c = 1 [N*s/m];\nparam F = 1 [N];\ncoord x [m];\n";

fn model(body: &str) -> String {
    format!("{HEAD}{body}")
}

#[test]
fn a_potential_term_that_is_not_an_energy() {
    let e = error(&model("T = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2 + m*x;\n"));
    assert!(
        e.contains("error: this term of V is in kg*m, expected N*m (an energy)"),
        "{e}"
    );
    assert!(e.contains("--> w.sdm:7:17"), "{e}");
    assert!(
        e.contains("7 | V = 1/2*k*x^2 + m*x;\n  |                 ^^^"),
        "{e}"
    );
    assert!(e.contains("`m` is in kg, `x` is in m"), "{e}");
}

#[test]
fn a_kinetic_term_that_is_not_an_energy() {
    let e = error(&model("T = 1/2*m*dot(x)^2 + k*dot(x)^2;\nV = 1/2*k*x^2;\n"));
    assert!(
        e.contains("this term of T is in N*m/s^2, expected N*m (an energy)"),
        "{e}"
    );
    assert!(e.contains("--> w.sdm:6:22"), "{e}");
}

#[test]
fn a_dissipation_term_that_is_not_a_power() {
    let e = error(&model(
        "T = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2;\nD = 1/2*c*dot(x)^2 + m*dot(x)^2;\n",
    ));
    assert!(
        e.contains("this term of D is in N*m, expected N*m/s (a power)"),
        "{e}"
    );
    assert!(e.contains("--> w.sdm:8:22"), "{e}");
}

#[test]
fn a_generalized_force_that_does_not_do_work_in_energy() {
    let e = error(&model("T = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2;\nQ[x] = F*x;\n"));
    assert!(e.contains("this term of Q[x] is in N*m, expected N"), "{e}");
    assert!(e.contains("--> w.sdm:8:8"), "{e}");
    let e = error(&model(
        "force u [N*m] on x;\nT = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2;\n",
    ));
    assert!(e.contains("this term of Q[x] is in N*m, expected N"), "{e}");
    assert!(e.contains("--> w.sdm:6:7"), "{e}");
}

/// Of two terms of a sum that differ in unit, the one blamed is the one that differs
/// from what the statement and the rest of the term need, first or second.
#[test]
fn the_odd_term_of_a_sum_is_blamed() {
    let e = error(&model("T = 1/2*m*dot(x)^2;\nV = 1/2*(m + k)*x^2;\n"));
    assert!(
        e.contains("this one is in kg, where the rest of the term needs N/m"),
        "{e}"
    );
    assert!(e.contains("--> w.sdm:7:10\n"), "{e}");
    let e = error(&model("T = 1/2*m*dot(x)^2;\nV = 1/2*(k + m)*x^2;\n"));
    assert!(e.contains("this one is in kg, the first in N/m"), "{e}");
    assert!(e.contains("--> w.sdm:7:14\n"), "{e}");
    // Divided by the sum: its unit is the rest over the statement's.
    let e = error(&model("T = 1/2*m*dot(x)^2;\nV = 1/2*k^2*x^2/(m + k);\n"));
    assert!(
        e.contains("this one is in kg, where the rest of the term needs N/m"),
        "{e}"
    );
}

#[test]
fn sums_functions_and_exponents_need_consistent_units() {
    let e = error(&model("T = 1/2*m*dot(x)^2;\nV = 1/2*k*(x^2 + x);\n"));
    assert!(
        e.contains("the terms of this sum differ in unit: this one is in m, the first in m^2"),
        "{e}"
    );
    let e = error(&model("T = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2*exp(x);\n"));
    assert!(
        e.contains("the argument of `exp` must be dimensionless, found m"),
        "{e}"
    );
    let e = error(&model("T = 1/2*m*dot(x)^2;\nV = 1/2*k*x^x;\n"));
    assert!(
        e.contains("an exponent must be dimensionless, found m"),
        "{e}"
    );
}

#[test]
fn sqrt_halves_exponents_and_radians_are_dimensionless() {
    let ok = model(
        "param A = 4 [m^2];\nparam kt = 5 [N*m/rad];\ncoord phi [rad];\n\
         T = 1/2*m*dot(x)^2 + 1/2*m*A*dot(phi)^2;\nV = 1/2*k*(sqrt(A)*phi)^2 + 1/2*kt*phi^2 + 1/2*k*x^2;\n",
    );
    let der = derive_source("ok.sdm", &ok).unwrap();
    let u = der.model.units.as_ref().unwrap();
    assert_eq!((u.checked, u.total), (5, 5));
}

/// The planter's Bekker term: `kc [N/m^(n+1)]` and `kphi [N/m^(n+2)]` with `s^(n+1)`
/// make an energy only with the exponents compared as expressions in `n`.
const PLANTER: &str = include_str!("../../../models/shallot_planter.sdm");

#[test]
fn bekker_moduli_are_checked_exactly() {
    let der = derive_source("p.sdm", PLANTER).unwrap();
    let u = der.model.units.as_ref().unwrap();
    assert_eq!((u.checked, u.total), (31, 31));
    // A wrong `kc`: the caret is under `kc/b`, the term whose unit differs from what the
    // rest of the term (A, s^(n+1), an energy) needs, not under the right `kphi`.
    let wrong = PLANTER.replace("[N/m^(n+1)]", "[N/m^n]");
    let e = error(&wrong);
    assert!(
        e.contains(
            "the terms of this sum differ in unit: this one is in N/m^(n+1), where the rest of the term needs N/m^(n+2)"
        ),
        "{e}"
    );
    assert!(
        e.contains("167 | V += A*(kc/b + kphi)*s^(n + 1)/(n + 1);\n    |         ^^^^\n"),
        "{e}"
    );
    assert!(
        e.contains("= note: the other term, in N/m^(n+2) (at w.sdm:167:16)"),
        "{e}"
    );
    // A wrong `kphi`: the caret is under it, the second term.
    let wrong = PLANTER.replace("[N/m^(n+2)]", "[N/m^n]");
    let e = error(&wrong);
    assert!(
        e.contains("this one is in N/m^n, the first in N/m^(n+2)"),
        "{e}"
    );
    assert!(e.contains("w.sdm:167:16\n"), "{e}");
    let wrong = PLANTER.replace("s^(n + 1)/(n + 1)", "s^(n + 2)/(n + 1)");
    let e = error(&wrong);
    assert!(
        e.contains("this term of V is in N*m^2, expected N*m (an energy)"),
        "{e}"
    );
}

#[test]
fn a_symbol_without_a_unit_leaves_its_terms_unchecked() {
    let der = derive_source(
        "u.sdm",
        "param m = 2;\nparam k = 3 [N/m];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2;\n",
    )
    .unwrap();
    let u = der.model.units.as_ref().unwrap();
    assert_eq!((u.checked, u.total), (1, 2));
}

#[test]
fn unit_brackets_hold_only_units() {
    let body = "coord x [m];\nT = 1/2*m*dot(x)^2;\nV = 1/2*m*x^2;\n";
    for (unit, message, col) in [
        ("nan", "unknown unit `nan`", 14),
        ("0/0", "not a unit", 14),
        ("q", "`q` is a parameter, not a unit", 14),
        ("kg^x", "`x` is not a parameter", 17),
    ] {
        let text = format!("param m = 1 [{unit}];\nparam q = 1 [1];\n{body}");
        let e = error(&text);
        assert!(e.contains(message), "{unit}: {e}");
        assert!(e.contains(&format!("--> w.sdm:1:{col}")), "{unit}: {e}");
        assert!(
            e.contains("a unit is a product of unit names") || unit == "kg^x",
            "{unit}: {e}"
        );
    }
}

#[test]
fn planter_entries_have_units() {
    use model_dsl::matrices::MatrixKind;
    let der = derive_source("p.sdm", PLANTER).unwrap();
    let (m, u) = (&der.model, der.model.units.as_ref().unwrap());
    let coord = |n: &str| m.coords.iter().position(|c| c.name == n).unwrap();
    let input = |n: &str| m.inputs.iter().position(|c| c.name == n).unwrap();
    let unit = |k: MatrixKind, i: usize, j: usize| u.entry(k.spec(), i, j).unwrap().to_string();
    let (z1, phi1, zt, psi3) = (coord("z1"), coord("phi1"), coord("zt"), coord("psi3"));
    assert_eq!(unit(MatrixKind::K, z1, phi1), "N/rad");
    assert_eq!(unit(MatrixKind::K, phi1, z1), "N");
    assert_eq!(unit(MatrixKind::K, phi1, phi1), "N*m/rad");
    assert_eq!(unit(MatrixKind::K, zt, zt), "N/m");
    assert_eq!(unit(MatrixKind::C, z1, z1), "N*s/m");
    assert_eq!(unit(MatrixKind::C, psi3, psi3), "N*m*s/rad");
    assert_eq!(unit(MatrixKind::M, z1, z1), "kg");
    assert_eq!(unit(MatrixKind::M, phi1, phi1), "kg*m^2");
    assert_eq!(unit(MatrixKind::E0, z1, input("q1")), "N/m");
    assert_eq!(unit(MatrixKind::E0, psi3, input("q10")), "1");
    assert_eq!(unit(MatrixKind::E1, phi1, input("q1")), "N*s");
    assert_eq!(unit(MatrixKind::G, zt, 0), "N");
}
