//! Hand-checked entries of the shallot planter's derivation, by their printed form.

use crate::{Derivation, derive_file, derive_source, parse_expr_str};
use std::path::Path;

fn planter() -> Derivation {
    derive_file(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/shallot_planter.sdm"
    )))
    .unwrap()
}

fn coord(d: &Derivation, name: &str) -> usize {
    d.model.coords.iter().position(|c| c.name == name).unwrap()
}

fn input(d: &Derivation, name: &str) -> usize {
    d.model.inputs.iter().position(|c| c.name == name).unwrap()
}

/// Whether the entry pattern and values are symmetric.
fn is_symmetric(m: &crate::matrices::ExprMatrix) -> bool {
    m.nonzeros().all(|(i, j, e)| m.get(j, i) == *e)
}

/// The entry equals `expected` (parsed), and prints as `expected` when given exactly.
fn check(entry: &crate::Expr, expected: &str) {
    assert_eq!(
        *entry,
        parse_expr_str(expected).unwrap().expand(),
        "{entry} vs {expected}"
    );
}

#[test]
fn stiffness_entries() {
    let d = planter();
    let k = |a, b| d.lin.stiffness.get(coord(&d, a), coord(&d, b));
    check(&k("z1", "z1"), "2*kwf + 2*kwr + kcz");
    check(&k("z1", "phi1"), "2*l1*(kwf - kwr)");
    assert_eq!(k("z1", "phi1").factor().to_string(), "2*l1*(kwf - kwr)");
    check(&k("phi1", "phi1"), "kcp + 2*l1^2*(kwf + kwr)");
    check(&k("theta1", "theta1"), "kcr + w1^2*(kwf + kwr)/2");
    check(&k("z2", "z2"), "kcz + klink + 4*kw2");
    check(&k("psi3", "psi3"), "kcy");
    assert!(k("z1", "theta1").is_zero());
    // The Bekker term, by differentiation, not a number.
    check(&k("zt", "zt"), "klink + n*A*(kc/b + kphi)*s0^(n-1)");
    assert_eq!(
        k("zt", "zt").factor().to_string(),
        "klink + A*n*s0^(n - 1)*(kphi + kc/b)"
    );
    assert!(is_symmetric(&d.lin.stiffness));
}

#[test]
fn input_and_static_entries() {
    let d = planter();
    let e0 = |a, b| d.lin.input_stiffness.get(coord(&d, a), input(&d, b));
    let e1 = |a, b| d.lin.input_damping.get(coord(&d, a), input(&d, b));
    check(&e1("zt", "q9"), "csoil");
    check(&e0("psi3", "q10"), "1");
    check(&e0("z1", "q1"), "kwf");
    check(&e0("phi1", "q3"), "-kwr*l1");
    check(&e0("theta1", "q2"), "-kwf*w1/2");
    check(&e0("zt", "q9"), "n*A*(kc/b + kphi)*s0^(n-1)");
    check(&e1("theta2", "q8"), "-cw2*w2/2");
    assert!(e0("psi3", "q1").is_zero());
    check(&d.lin.static_load.get(coord(&d, "z1"), 0), "g*m1");
    check(
        &d.lin.static_load.get(coord(&d, "zt"), 0),
        "g*mt - A*(kc/b + kphi)*s0^n",
    );
    assert!(d.lin.static_load.get(coord(&d, "psi3"), 0).is_zero());
}

#[test]
fn mass_and_damping_entries() {
    let d = planter();
    let c = |a, b| d.lin.damping.get(coord(&d, a), coord(&d, b));
    check(&d.lin.mass.get(coord(&d, "zt"), coord(&d, "zt")), "mt");
    assert_eq!(d.lin.mass.nnz(), 8);
    check(&c("zt", "zt"), "clink + csoil");
    check(&c("z1", "phi1"), "2*l1*(cwf - cwr)");
    check(&c("z2", "zt"), "-clink");
    assert!(is_symmetric(&d.lin.damping));
}

/// `h1` and `h2` (the centres of gravity's heights) are parameters the energies do not
/// use: `#[allow(unused)]` keeps them without a warning; without it each is a warning,
/// not an error.
#[test]
fn unused_parameters_are_allowed_and_otherwise_warnings_not_errors() {
    let d = planter();
    assert!(d.model.warnings.is_empty());
    assert_eq!(d.model.param("h1").unwrap().value, 0.9);
    assert_eq!(d.model.param("h2").unwrap().value, 0.6);
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/shallot_planter.sdm"
    ))
    .unwrap();
    let bare = derive_source("m.sdm", &text.replace("#[allow(unused)] ", "")).unwrap();
    let warnings: Vec<&str> = bare
        .model
        .warnings
        .iter()
        .map(|w| w.message.as_str())
        .collect();
    assert_eq!(
        warnings,
        [
            "parameter `h1` is never used",
            "parameter `h2` is never used"
        ]
    );
}
