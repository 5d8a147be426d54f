//! Names (issue 19, point 4): read in NFC as Rust reads identifiers, refused when two are
//! one under NFKC (as Python reads them), at the second with the first's place; a refused
//! declaration is one error, not one more at each use; the names the generated code used
//! to keep for itself (`p`) and the keywords of later editions (`gen`) are model names.

use model_dsl::derive_source;

const HEAD: &str = "model m;\nparam m = 1 [kg];\ncoord x [m];\n";
const TAIL: &str = "T = 1/2*m*dot(x)^2;\n";

/// The error of `decls` (after `HEAD`, so at line 4 on) used by `body`, rendered.
fn refused(decls: &str, body: &str) -> (model_dsl::Error, String) {
    let source = format!("{HEAD}{decls}{TAIL}{body}");
    match derive_source("m.sdm", &source) {
        Ok(_) => panic!("accepted:\n{source}"),
        Err(e) => {
            let rendered = e.to_string();
            (e, rendered)
        }
    }
}

#[test]
fn one_name_in_two_normalization_forms_is_a_duplicate() {
    // `é` as one code point, then as `e` + U+0301: one name in NFC.
    let (err, rendered) = refused(
        "param \u{e9} = 1 [N/m];\nparam e\u{301} = 4 [N/m];\n",
        "V = 1/2*\u{e9}*x^2;\n",
    );
    assert_eq!(err.diagnostics.len(), 1, "{rendered}");
    assert!(rendered.contains("duplicate name `\u{e9}`"), "{rendered}");
    assert!(rendered.contains("--> m.sdm:5:7"), "{rendered}");
    assert!(rendered.contains("5 | param e\u{301} = 4"), "{rendered}");
    assert!(rendered.contains("(at m.sdm:4:7)"), "{rendered}");
}

#[test]
fn a_decomposed_name_is_its_composed_form_everywhere() {
    // Declared composed, used decomposed: the same parameter, named in NFC.
    let source = format!("{HEAD}param \u{e9} = 4 [N/m];\n{TAIL}V = 1/2*e\u{301}*x^2;\n");
    let der = derive_source("m.sdm", &source).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(der.model.params[1].name, "\u{e9}");
    let decomposed = format!("{HEAD}param e\u{301} = 4 [N/m];\n{TAIL}V = 1/2*\u{e9}*x^2;\n");
    let der = derive_source("m.sdm", &decomposed).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(der.model.params[1].name, "\u{e9}", "kept in NFC");
}

#[test]
fn names_equal_under_nfkc_are_refused_at_the_second() {
    for (first, second) in [("fi", "\u{fb01}"), ("\u{fb01}", "fi"), ("k1", "\u{ff4b}1")] {
        let (err, rendered) = refused(
            &format!("param {first} = 1 [N/m];\ncoord {second} [m];\n"),
            &format!("V = 1/2*{first}*x^2 + {first}*{second}^2;\n"),
        );
        assert_eq!(err.diagnostics.len(), 1, "{rendered}");
        let d = &err.diagnostics[0];
        assert!(
            d.message
                .contains("one name under Unicode compatibility normalization (NFKC)"),
            "{rendered}"
        );
        assert!(
            d.message.contains(&format!("`{second}` and `{first}`")),
            "{rendered}"
        );
        assert!(rendered.contains("--> m.sdm:5:7"), "{rendered}");
        assert!(
            rendered.contains(&format!(
                "= note: `{first}` is declared here (at m.sdm:4:7)"
            )),
            "{rendered}"
        );
        assert!(
            rendered.contains(&format!("5 | coord {second} [m];")),
            "{rendered}"
        );
        assert!(
            rendered.lines().any(|l| l.starts_with("  |       ^")),
            "{rendered}"
        );
    }
}

#[test]
fn every_kind_of_declared_name_is_compared_under_nfkc() {
    let decls = [
        "input \u{fb01} [m];\n",
        "force \u{fb01} [N];\n",
        "coord \u{fb01} [m];\n",
        "let \u{fb01} = 2*fi;\n",
        "table \u{fb01}(a) { (1) }\n",
    ];
    for decl in decls {
        let (err, rendered) = refused(&format!("param fi = 1 [N/m];\n{decl}"), "V = 1/2*fi*x^2;\n");
        assert!(
            err.diagnostics
                .iter()
                .any(|d| d.message.contains("(NFKC)") && d.span.start().line == 5),
            "{decl}: {rendered}"
        );
    }
    // Columns of one table, and a column named like a model name.
    let (_, rendered) = refused(
        "param k = 1 [N/m];\ntable t(fi, \u{fb01}) { (1, 2) }\n",
        "V = sum(t, 1/2*k*fi*\u{fb01}*x^2);\n",
    );
    assert!(
        rendered.contains("columns `\u{fb01}` and `fi` of table `t`"),
        "{rendered}"
    );
    let (_, rendered) = refused(
        "param fi = 1 [N/m];\ntable t(\u{fb01}) { (1) }\n",
        "V = sum(t, 1/2*fi*\u{fb01}*x^2);\n",
    );
    assert!(
        rendered.contains("column `\u{fb01}` has the name of a parameter (`fi`, under NFKC)"),
        "{rendered}"
    );
}

/// A refused declaration is reported once, at its token: its uses resolve to it.
#[test]
fn a_refused_declaration_does_not_cascade_into_its_uses() {
    let cases = [
        // Reserved by the language.
        (
            "param dt = 1 [N/m];\n",
            "V = 1/2*dt*x^2 + dt*x^2 + dt*x^2;\n",
        ),
        ("let on = 2*m;\n", "V = 1/2*on*x^2 + on*x^2;\n"),
        // Reserved: no identifier in Rust.
        ("param r#k = 1 [N/m];\n", "V = 1/2*r#k*x^2 + r#k*x^2;\n"),
        // One name with an earlier one under NFKC.
        (
            "param fi = 1 [N/m];\nparam \u{fb01} = 2 [N/m];\n",
            "V = 1/2*\u{fb01}*x^2 + fi*\u{fb01}*x^2;\n",
        ),
        // A coordinate refused, then used as one (`dot`, `Q[…]`).
        (
            "coord ddot [m];\n",
            "V = 1/2*m*ddot^2;\nD = 1/2*m*dot(ddot)^2;\n",
        ),
    ];
    for (decls, body) in cases {
        let (err, rendered) = refused(decls, body);
        assert_eq!(err.diagnostics.len(), 1, "{decls}{body}\n{rendered}");
        assert!(!rendered.contains("unknown"), "{rendered}");
    }
}

/// `p`, which the generated code's functions once took as a parameter, and `gen`, a
/// keyword of edition 2024, name parameters; `gen` names the model too.
#[test]
fn names_the_generated_code_once_kept_are_model_names() {
    let source = "model gen;\nparam p = 2 [kg];\nparam gen = 8 [N/m];\nparam \u{e9} = 1 [N*s/m];\n\
                  coord x [m];\nT = 1/2*p*dot(x)^2;\nV = 1/2*gen*x^2;\nD = 1/2*\u{e9}*dot(x)^2;\n";
    let der = derive_source("m.sdm", source).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = der.model.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["p", "gen", "\u{e9}"]);
    assert_eq!(der.model.name, "gen");
}

#[test]
fn a_model_name_rust_cannot_take_is_refused_at_its_token() {
    let source = "model r#m;\nparam m = 1 [kg];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\n";
    let err = derive_source("m.sdm", source).unwrap_err();
    let rendered = err.to_string();
    assert!(
        rendered.contains("raw identifier") && rendered.contains("m.sdm:1:7"),
        "{rendered}"
    );
}
