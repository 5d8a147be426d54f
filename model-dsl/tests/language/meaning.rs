//! The language means one thing: table columns holding coordinates take `dot`, and
//! what a model writes twice is reported, not silently combined.

use model_dsl::derive_source;
use model_dsl::matrices::MatrixKind;

/// Every nonzero entry of every matrix, printed: two models are the same linearization
/// iff these agree.
fn entries(source: &str) -> Vec<String> {
    let der = derive_source("m.sdm", source).unwrap_or_else(|e| panic!("{e}"));
    let mut out = Vec::new();
    for kind in MatrixKind::ALL {
        for (i, j, e) in der.lin.matrix(kind).nonzeros() {
            out.push(format!("{kind:?}[{i}, {j}] = {e}"));
        }
    }
    out
}

#[test]
fn dot_of_a_table_column_holding_a_coordinate_is_its_rate() {
    let head = "param m = 1 [kg];\nparam c = 2 [N*s/m];\ncoord x [m];\ncoord y [m];\n\
                T = 1/2*m*dot(x)^2 + 1/2*m*dot(y)^2;\n";
    let table = "table t(z, k) { (x, 1), (y - x, 3) }\n";
    let with_dot = entries(&format!("{head}{table}D = sum(t, 1/2*k*c*dot(z)^2);\n"));
    let with_dt = entries(&format!("{head}{table}D = sum(t, 1/2*k*c*dt(z)^2);\n"));
    let written_out = entries(&format!(
        "{head}D = 1/2*c*dot(x)^2 + 3/2*c*(dot(y) - dot(x))^2;\n"
    ));
    assert_eq!(with_dot, with_dt);
    assert_eq!(with_dot, written_out);
    assert!(
        with_dot.iter().any(|e| e.starts_with("C[0, 1]")),
        "{with_dot:?}"
    );
}

/// Every name Rust has no identifier for, the language's own names, and raw identifiers
/// are rejected at their token in the model (or by the parser, for Rust keywords), never
/// by `emit` without a location, and never with a panic.
#[test]
fn names_the_generated_code_uses_are_rejected_at_their_token() {
    let mut names: Vec<String> = model_dsl::names::RESERVED_NAMES
        .iter()
        .map(|s| s.to_string())
        .collect();
    // Raw identifiers, and names the language keeps (`dt`, `on`).
    names.extend(["r#type", "r#p", "r#x", "dt", "on"].map(String::from));
    let mut inputs_named = 0;
    for kind in ["param NAME = 1 [kg];", "input NAME [m];"] {
        for name in &names {
            let decl = kind.replace("NAME", name);
            let source = format!(
                "param m = 1 [kg];\ncoord x [m];\n{decl}\nT = 1/2*m*dot(x)^2;\nV = {name}*x^2;\n"
            );
            let err = match derive_source("m.sdm", &source) {
                Ok(_) => panic!("`{name}` accepted in\n{source}"),
                Err(e) => e,
            };
            let d = &err.diagnostics[0];
            assert!(d.located, "{name}: {err}");
            assert_eq!(d.span.start().line, 3, "{name}: {err}");
            // "an input", not "a input".
            if kind.starts_with("input") && d.message.contains("cannot name") {
                assert!(d.message.contains("cannot name an input"), "{name}: {err}");
                inputs_named += 1;
            }
        }
    }
    assert!(inputs_named > 0);
}

/// Two names that give the same generated index constant (`coord::X`, `state::DOT_X`,
/// `input::R`) are an error at the later declaration, with a note at the earlier one;
/// a coordinate and an input may share a constant name (different modules).
#[test]
fn names_with_the_same_index_constant_are_rejected_at_the_later_one() {
    let cases = [
        ("coord x [m];\ncoord X [m];", "coord::X"),
        ("coord x [m];\ncoord dot_x [m];", "state::DOT_X"),
        ("coord dot_x [m];\ncoord x [m];", "state::DOT_X"),
        ("coord x [m];\ninput r [m];\ninput R [m];", "input::R"),
    ];
    for (decls, constant) in cases {
        let source = format!("param m = 1 [kg];\n{decls}\nT = 1/2*m*dot(x)^2;\nV = 0;\n");
        let err = match derive_source("m.sdm", &source) {
            Ok(_) => panic!("accepted:\n{source}"),
            Err(e) => e,
        };
        let d = &err.diagnostics[0];
        let last_decl = 1 + decls.lines().count();
        assert!(d.message.contains(constant), "{constant}: {err}");
        assert_eq!(d.span.start().line, last_decl, "{constant}: {err}");
    }
    let ok = "param m = 1 [kg];\nparam k = 1 [N/m];\ncoord x [m];\ninput X [m];\n\
              T = 1/2*m*dot(x)^2;\nV = 1/2*k*(x - X)^2;\n";
    if let Err(e) = derive_source("m.sdm", ok) {
        panic!("coordinate x and input X refused: {e}");
    }
}
