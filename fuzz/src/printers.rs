//! A derived model through every printer, each output read as its consumer reads it
//! ([`crate::consumers`]). A printer may refuse a model (a numeric error at its values);
//! what it writes must hold no unsafe character, and model text in it must stay data.

use crate::consumers::{assert_safe, assert_well_formed_xml, matlab_code, python_code};
use model_dsl::emit::{Options, emit};
use model_dsl::output::{Format, render};
use model_dsl::{Derivation, ParamValues};

const FORMATS: [(Format, &str); 6] = [
    (Format::Text, "text"),
    (Format::Latex, "latex"),
    (Format::Markdown, "markdown"),
    (Format::Json, "json"),
    (Format::Matlab, "matlab"),
    (Format::Python, "python"),
];

/// Every printer, the emitted Rust and modelDescription.xml of `der`.
pub fn check(der: &Derivation) {
    let blank = without_docs(der);
    for (format, what) in FORMATS {
        let Ok(out) = render(der, &ParamValues::new(), format) else {
            continue;
        };
        assert_safe(what, &out);
        let code = |der: &Derivation| render(der, &ParamValues::new(), format).ok();
        match format {
            Format::Json => {
                if let Err(e) = serde_json::from_str::<serde_json::Value>(&out) {
                    panic!("the derive JSON does not parse: {e}: {out}");
                }
            }
            Format::Python => same_code(
                what,
                python_code(&out),
                code(&blank).map(|b| python_code(&b)),
            ),
            Format::Matlab => same_code(
                what,
                matlab_code(&out),
                code(&blank).map(|b| matlab_code(&b)),
            ),
            _ => {}
        }
    }
    rust(der);
    xml(der);
}

/// The model with every doc text emptied: its code must be the same.
fn without_docs(der: &Derivation) -> Derivation {
    let mut blank = der.clone();
    let m = &mut blank.model;
    m.doc.clear();
    m.params.iter_mut().for_each(|p| p.doc.clear());
    m.coords.iter_mut().for_each(|c| c.doc.clear());
    m.inputs.iter_mut().for_each(|u| u.doc.clear());
    blank
}

/// Model text may change the comments and strings of a script, never its code.
fn same_code(what: &str, code: Vec<String>, without_docs: Option<Vec<String>>) {
    let Some(expected) = without_docs else {
        panic!("{what}: the model without its docs does not print");
    };
    if let Some((got, want)) = code.iter().zip(&expected).find(|(a, b)| a != b) {
        panic!("{what}: the docs change the code: `{got}` where `{want}`");
    }
    assert_eq!(
        code.len(),
        expected.len(),
        "{what}: the docs add or remove code lines"
    );
}

/// The emitted module as `symdyn emit` writes it (pretty-printed), read back as rustc
/// lexes it: no unsafe character, and it parses as a Rust file.
fn rust(der: &Derivation) {
    let Ok(tokens) = emit(der, &Options::default()) else {
        return;
    };
    let file = syn::parse2::<syn::File>(tokens)
        .unwrap_or_else(|e| panic!("the emitted tokens do not parse as a file: {e}"));
    let text = prettyplease::unparse(&file);
    assert_safe("emitted Rust", &text);
    if let Err(e) = syn::parse_file(&text) {
        panic!("the emitted Rust does not parse: {e}: {text}");
    }
}

/// modelDescription.xml of both FMI versions at the defaults, read by an XML parser.
fn xml(der: &Derivation) {
    use symdyn::fmu::{FmiVersion, structure::Sparsity, xml};
    let Ok(values) = der.param_values(&ParamValues::new()) else {
        return;
    };
    let sparsity = Sparsity::of(der);
    // The nominals are numbers the description prints, not model text.
    let nominals = vec![1.0; 2 * der.model.coords.len()];
    for version in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
        let xml = xml::model_description(&xml::Description {
            derivation: der,
            values: &values,
            guid: "{00000000-0000-0000-0000-000000000000}",
            version,
            sparsity: &sparsity,
            nominals: &nominals,
        });
        assert_well_formed_xml(&xml);
    }
}
