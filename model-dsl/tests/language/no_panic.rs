//! User input never panics: token soup and mutated copies of a real model go through the
//! whole pipeline (lex, parse, lower, validate, linearize, numeric evaluation, printing)
//! and come back as `Ok` or a rendered error.

use model_dsl::output::{Format, render};
use model_dsl::{ParamValues, derive_source};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

const QUARTER_CAR: &str = include_str!("../../../models/quarter_car.sdm");

fn run(text: &str) {
    match derive_source("fuzz.sdm", text) {
        Ok(d) => {
            let _ = render(&d, &ParamValues::new(), Format::Text);
        }
        Err(e) => {
            let shown = e.to_string();
            assert!(shown.contains("error"), "{shown}");
        }
    }
}

const PIECES: &[&str] = &[
    "param ",
    "coord ",
    "input ",
    "force ",
    "table ",
    "let ",
    "T",
    "V",
    "D",
    "Q[x]",
    " = ",
    " += ",
    ";",
    "\n",
    "x",
    "y",
    "m",
    "k",
    "dot(x)",
    "dt(x)",
    "sum(t, x)",
    "sqrt(",
    "sin(",
    "ln(",
    "pow(",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    "+",
    "-",
    "*",
    "/",
    "^",
    "0",
    "1",
    "2.5",
    "1e308",
    "1e-320",
    " on ",
    "[kg]",
    "///doc\n",
    "//!",
    "#",
    "\"s\"",
    "²",
    "·",
    "t(a, b) { (1, 2) }",
];

proptest! {
    // A fixed seed keeps CI reproducible; change it locally to explore further.
    #![proptest_config(ProptestConfig { cases: 1500, rng_seed: RngSeed::Fixed(8608), ..ProptestConfig::default() })]

    #[test]
    fn token_soup_never_panics(parts in prop::collection::vec(prop::sample::select(PIECES), 0..40)) {
        run(&parts.concat());
    }

    #[test]
    fn mutated_model_never_panics(cut in 0..QUARTER_CAR.len(), len in 0..40usize, insert in prop::sample::select(PIECES)) {
        let mut text = QUARTER_CAR.to_string();
        let start = (0..=cut).rev().find(|i| text.is_char_boundary(*i)).unwrap_or(0);
        let end = (start + len).min(text.len());
        let end = (end..=text.len()).find(|i| text.is_char_boundary(*i)).unwrap_or(text.len());
        text.replace_range(start..end, insert);
        run(&text);
    }
}

/// Tokens that never were text (the `model!` macro's) nested far deeper than the parser
/// allows: an error at the first group too deep, not a stack overflow in syn's buffer.
#[test]
fn deeply_nested_tokens_are_an_error() {
    use proc_macro2::{Delimiter, Group, TokenStream, TokenTree};
    use std::str::FromStr;
    let mut nested = TokenStream::from_str("x").unwrap();
    for _ in 0..200_000 {
        nested = TokenTree::Group(Group::new(Delimiter::Parenthesis, nested)).into();
    }
    let mut tokens = TokenStream::from_str(
        "param m = 1 [kg]; param k = 1 [N/m]; coord x [m]; T = 1/2*m*dot(x)^2; V = 1/2*k*",
    )
    .unwrap();
    tokens.extend(nested);
    tokens.extend(TokenStream::from_str("^2;").unwrap());
    let e = model_dsl::derive_tokens(tokens).unwrap_err().to_string();
    assert!(
        e.contains("nested too deeply (more than 128 levels)"),
        "{e}"
    );
}
