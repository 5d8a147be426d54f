//! The shallot planter's generated code, formatted as `symdyn emit` prints it, pinned by
//! an insta snapshot (review the `.snap` when the emitter changes).

use crate::support::cli::symdyn_ok;

fn emitted(scalar: model_dsl::emit::Scalar) -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    let der = model_dsl::derive_file(std::path::Path::new(&format!(
        "{root}/models/shallot_planter.sdm"
    )))
    .unwrap();
    let opts = model_dsl::emit::Options {
        scalar,
        ..Default::default()
    };
    let tokens = model_dsl::emit::emit(&der, &opts).unwrap();
    prettyplease::unparse(&syn::parse2(tokens).unwrap())
}

#[test]
fn shallot_planter_generated() {
    insta::assert_snapshot!(
        "shallot_planter_generated",
        emitted(model_dsl::emit::Scalar::F64)
    );
}

#[test]
fn f32_differs_only_in_the_scalar_and_libm_names() {
    let (a, b) = (
        emitted(model_dsl::emit::Scalar::F64),
        emitted(model_dsl::emit::Scalar::F32),
    );
    let b = b
        .replace("pub type Scalar = f32;", "pub type Scalar = f64;")
        .replace("(`f32`, for single-precision FPUs)", "(`f64`)")
        .replace("rt::powf(", "rt::pow(");
    assert_eq!(a, b);
}

#[test]
fn cli_emit_prints_the_same_code() {
    let out = symdyn_ok(&["emit", "models/shallot_planter.sdm"]);
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        emitted(model_dsl::emit::Scalar::F64)
    );
}

#[test]
fn cli_emit_runtime_path_for_crates_without_the_macro() {
    let out = symdyn_ok(&[
        "emit",
        "models/shallot_planter.sdm",
        "--scalar",
        "f32",
        "--runtime",
        "::libm",
    ]);
    let code = String::from_utf8(out.stdout).unwrap();
    assert!(code.contains("::libm::powf(p.s0, p.n - 1.0)"), "{code}");
    assert!(code.contains("pub type Scalar = f32;"));
    assert!(!code.contains("symdyn_codegen"));
    // The model-independent support comes along, once, from the one template.
    assert_eq!(code.matches("mod support {").count(), 1, "{code}");
    assert!(code.contains("pub fn step_rk4<S: Real"), "{code}");
    assert!(code.contains("support::step_rk4("), "{code}");
}

#[test]
fn default_runtime_calls_the_support_in_symdyn_codegen() {
    let code = emitted(model_dsl::emit::Scalar::F64);
    assert!(!code.contains("mod support"));
    assert!(code.contains("::symdyn_codegen::rt::support::step_rk4("));
}

/// Issue 23: base motion is emitted: `output` takes the input rates `ud`, `accelerations`
/// the input accelerations `udd`, and `StateSpace` has the feedthrough `d1` of the input
/// rates; the same building in absolute coordinates (no E2) keeps the plain API. `derive`
/// shows E2 and D1.
#[test]
fn emit_generates_base_motion_with_the_input_rates() {
    let model = "tests/fixtures/base_motion/shear_relative.sdm";
    let code = String::from_utf8(symdyn_ok(&["emit", model]).stdout).unwrap();
    let squeezed = code.split_whitespace().collect::<String>();
    for needle in [
        "pubfnoutput(&self,x:&[Scalar;N_STATES],u:&[Scalar;N_INPUTS],ud:&[Scalar;N_INPUTS],)",
        "udd:&[Scalar;N_INPUTS],)->[Scalar;N_COORDINATES]",
        "pubd1:[[Scalar;N_INPUTS];N_STATES],",
        "pubfninput_mass(p:&Params)",
    ] {
        assert!(squeezed.contains(needle), "{needle}: {code}");
    }
    let plain = String::from_utf8(
        symdyn_ok(&["emit", "tests/fixtures/base_motion/shear_absolute.sdm"]).stdout,
    )
    .unwrap();
    assert!(
        !plain.contains("d1") && !plain.contains("input_mass"),
        "{plain}"
    );
    let text = String::from_utf8(symdyn_ok(&["derive", model]).stdout).unwrap();
    assert!(text.contains("Equations of motion  (M q'' + C q' + K q + G = E0 u + E1 u' + E2 u'')"));
    assert!(text.contains("E2[y1, xg] = -m1"), "{text}");
    assert!(text.contains("D1 6x1 (3 nonzero)"), "{text}");
}
