//! `#[allow(unused)]` on a declaration silences that declaration's never-used warning and
//! nothing else; any other attribute, or the attribute on a statement, is an error at it.

use model_dsl::{Derivation, derive_source, derive_tokens};
use std::str::FromStr;

/// A model that uses `m`, `k`, `x`, and declares `h1`, `h2` without using them.
fn model(h1_attrs: &str, h2_attrs: &str) -> String {
    format!(
        "model spare;\nparam m = 2 [kg];\nparam k = 8 [N/m];\n{h1_attrs}param h1 = 0.9 [m];\n\
         {h2_attrs}param h2 = 0.6 [m];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2;\n"
    )
}

fn warnings(der: &Derivation) -> Vec<String> {
    der.model
        .warnings
        .iter()
        .map(|w| w.message.clone())
        .collect()
}

fn derive(source: &str) -> Derivation {
    derive_source("m.sdm", source).unwrap_or_else(|e| panic!("{e}"))
}

fn error(source: &str) -> String {
    match derive_source("m.sdm", source) {
        Ok(_) => panic!("no error for:\n{source}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_attribute_silences_exactly_the_never_used_warning_of_its_declaration() {
    let plain = derive(&model("", ""));
    assert_eq!(
        warnings(&plain),
        [
            "parameter `h1` is never used",
            "parameter `h2` is never used"
        ]
    );
    let one = derive(&model("#[allow(unused)]\n", ""));
    assert_eq!(warnings(&one), ["parameter `h2` is never used"]);
    let both = derive(&model(
        "/// CG height\n#[allow(unused)]\n",
        "#[allow(unused)] ",
    ));
    assert!(warnings(&both).is_empty(), "{:?}", warnings(&both));

    // Nothing else changes: the parameters (names, values, units, docs) and every matrix.
    let documented = derive(&model("/// CG height\n", ""));
    for (a, b) in documented.model.params.iter().zip(&both.model.params) {
        assert_eq!(
            (&a.name, a.value, &a.unit, &a.doc),
            (&b.name, b.value, &b.unit, &b.doc)
        );
    }
    assert_eq!(documented.model.params.len(), both.model.params.len());
    assert_eq!(both.model.param("h1").unwrap().doc, "CG height");
    let values = Default::default();
    let (a, b) = (
        plain.linear_system(&values).unwrap(),
        both.linear_system(&values).unwrap(),
    );
    assert_eq!((a.m, a.c, a.k), (b.m, b.c, b.k));
}

#[test]
fn every_kind_of_declaration_takes_it_and_docs_around_it_are_kept() {
    let source = "param m = 2 [kg];\ncoord x [m];\n\
                  /// before\n#[allow(unused)]\n/// after\ninput u [m];\n\
                  #[allow(unused)] force F [N];\n\
                  #[allow(unused)] table t(a) { (1), }\n\
                  #[allow(unused)] let spare = 2*m;\n\
                  #[allow(unused)] param used = 3 [N/m];\n\
                  T = 1/2*m*dot(x)^2;\nV = 1/2*used*x^2;\n";
    let der = derive(source);
    assert!(warnings(&der).is_empty(), "{:?}", warnings(&der));
    assert_eq!(der.model.inputs[0].doc, "before\nafter");
    // Without the attributes each of them warns.
    let bare = derive(&source.replace("#[allow(unused)]", ""));
    assert_eq!(
        warnings(&bare),
        [
            "input `u` is never used",
            "input `F` is never used",
            "table `t` is never used",
            "`let` binding `spare` is never used"
        ]
    );
}

#[test]
fn any_other_attribute_is_an_error_at_it() {
    let ok = model("", "");
    for attr in [
        "#[allow(unsued)]",
        "#[alow(unused)]",
        "#[allow(dead_code)]",
        "#[allow(unused, dead_code)]",
        "#[allow[unused]]",
        "#[allow]",
        "#[deny(unused)]",
    ] {
        let e = error(&ok.replace("param h2", &format!("/// doc\n{attr}\nparam h2")));
        assert!(
            e.contains("only doc comments (`///`, `//!`) are allowed here"),
            "{attr}: {e}"
        );
        assert!(e.contains("m.sdm:6:1"), "{attr}: {e}");
    }
    // At the top of the file (an inner attribute) it is not accepted either.
    let e = error(&format!("#![allow(unused)]\n{ok}"));
    assert!(
        e.contains("only doc comments") && e.contains("m.sdm:1:1"),
        "{e}"
    );
}

#[test]
fn on_a_statement_or_the_model_name_it_is_an_error_at_it() {
    let ok = model("", "");
    for (at, line) in [("T = ", 7), ("V = ", 8), ("model spare;", 1)] {
        let e = error(&ok.replacen(at, &format!("#[allow(unused)] {at}"), 1));
        assert!(
            e.contains("`#[allow(unused)]` applies to a declaration"),
            "{at}: {e}"
        );
        assert!(e.contains(&format!("m.sdm:{line}:1")), "{at}: {e}");
    }
    let e = error(&format!("{ok}#[allow(unused)]\nQ[x] += 0;\n"));
    assert!(
        e.contains("applies to a declaration") && e.contains("m.sdm:9:1"),
        "{e}"
    );
    let e = error(&format!("{ok}#[allow(unused)]\n"));
    assert!(e.contains("expected an item after the doc comment"), "{e}");
}

/// The `model!` macro's path: tokens, not text (the proc-macro hands the parser the same
/// attribute tokens).
#[test]
fn tokens_take_it_too() {
    let tokens =
        proc_macro2::TokenStream::from_str(&model("#[allow(unused)]", "#[allow(unused)]")).unwrap();
    let der = derive_tokens(tokens).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings(&der).is_empty(), "{:?}", warnings(&der));
    let tokens = proc_macro2::TokenStream::from_str(&model("#[allow(unsued)]", "")).unwrap();
    let Err(e) = derive_tokens(tokens) else {
        panic!("no error for a misspelt attribute")
    };
    assert!(e.to_string().contains("only doc comments"), "{e}");
}
