//! The model in README.md is a real model: it derives, and its matrices are right.

use model_dsl::derive_source;

#[test]
fn readme_model_derives() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md")).unwrap();
    let start = readme
        .find("```text\n//! A half car")
        .expect("the README's model")
        + "```text\n".len();
    let end = start + readme[start..].find("```").unwrap();
    let der = derive_source("README.md", &readme[start..end]).unwrap_or_else(|e| panic!("{e}"));
    let k = der.linear_system(&Default::default()).unwrap();
    // K[z, phi] = a*kf - b*kr, E0[phi, Mp] = 1, E0[z, F] = 1, C[z, z] = cf + cr.
    assert_eq!(k.k[(0, 1)], 1.2 * 25e3 - 1.4 * 28e3);
    assert_eq!(k.e0[(1, 3)], 1.0);
    assert_eq!(k.e0[(0, 2)], 1.0);
    assert_eq!(k.c[(0, 0)], 1.8e3 + 2.0e3);
    assert_eq!(
        der.lin.stiffness.get(0, 1).factor().to_string(),
        "a*kf - b*kr"
    );
}
