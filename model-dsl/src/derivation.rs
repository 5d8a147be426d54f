//! The pipeline's front door: source → [`Derivation`] (symbolic model and its
//! linearization) and where it is linearized ([`OperatingPoint`]); its numeric
//! evaluation lives in [`crate::numeric::parametric`] (feature `numeric`).

use crate::diagnostic::{Error, SourceFile};
use crate::expr::Expr;
use crate::linearize::{Linearization, linearize};
use crate::model::{Model, ParamValues, lower, lower_free};
use crate::syntax::{ast::ModelAst, lex, parse_tokens};
use crate::validate::validate;
use proc_macro2::TokenStream;
use std::path::Path;
use std::sync::Arc;
use syn::parse::{ParseStream, Parser};

/// A model and its symbolic linearization.
#[derive(Clone, Debug)]
pub struct Derivation {
    /// The checked symbolic model.
    pub model: Model,
    /// Its symbolic linearization (M, C, K, E0, E1, G).
    pub lin: Linearization,
    /// The source, when derived from text: later (numeric) errors point into it.
    pub file: Option<Arc<SourceFile>>,
    /// Where it is linearized, when not at q = 0: the static equilibrium
    /// (`crate::numeric::equilibrium`, feature `numeric`).
    pub operating_point: Option<OperatingPoint>,
    /// The coordinates `--freeze` held at the operating point (`crate::reduce`), in the
    /// order given; empty for the whole model.
    pub frozen: Vec<String>,
}

/// The rest position found.
#[derive(Clone, Debug, PartialEq)]
pub struct OperatingPoint {
    /// Each coordinate's name and its value q_i* (in its unit), in model order.
    pub coordinates: Vec<(String, f64)>,
    /// The parameter holding each q_i* in the shifted derivation (`zt_eq`), in model order.
    pub parameters: Vec<String>,
    /// Newton steps taken.
    pub iterations: usize,
    /// ‖G(q*)‖∞ at the end, and ‖G(0)‖∞.
    pub residual: (f64, f64),
    /// G of the whole model (before any `--freeze`) at the shifted point, symbolic in the
    /// model's parameters and [`parameters`](Self::parameters) (q*): what re-solves q* when
    /// a parameter changes (G(q*) = 0). The derivation's own G is exactly 0.
    pub static_load: crate::matrices::ExprMatrix,
    /// K of the whole model at the shifted point, ∂G/∂q*: Newton's Jacobian.
    pub stiffness: crate::matrices::ExprMatrix,
}

/// Parses one expression with free symbols, e.g. `"2*l1*(kwf - kwr)"`.
pub fn parse_expr_str(text: &str) -> Result<Expr, Error> {
    let tokens = lex(text)?;
    let ast = Parser::parse2(
        |input: ParseStream| {
            let e = crate::syntax::parse_expr(input)?;
            if !input.is_empty() {
                return Err(input.error("expected an operator or the end of the expression"));
            }
            Ok(e)
        },
        tokens,
    )?;
    lower_free(&ast).map_err(Error::single)
}

/// Parses tokens into the syntax tree.
pub(crate) fn parse(tokens: TokenStream) -> Result<ModelAst, Error> {
    Ok(parse_tokens(tokens)?)
}

/// Tokens → validated symbolic model → linearization. The tokens' nesting is checked
/// first (syn builds its token buffer recursively, one stack frame per group): tokens from
/// the `model!` macro were never scanned as text by `lex`. Identifiers are read in NFC,
/// as `lex` reads them.
pub fn derive_tokens(tokens: TokenStream) -> Result<Derivation, Error> {
    crate::syntax::check_group_depth(&tokens)?;
    derive_lexed(crate::syntax::normalize_idents(tokens))
}

/// [`derive_tokens`] for tokens that [`lex`] made, whose nesting its scan has bounded.
fn derive_lexed(tokens: TokenStream) -> Result<Derivation, Error> {
    derive_ast(&parse(tokens)?)
}

/// The syntax tree of a model's text: lexed with its line doc comments stripped and
/// parsed ([`lex_stripped`](crate::syntax::lex_stripped)), or, where that does not
/// give it, lexed and parsed as written (which gives every error).
fn parse_text(text: &str) -> Result<ModelAst, Error> {
    if let Some((tokens, stripped)) = crate::syntax::lex_stripped(text)
        && let Some(ast) = crate::syntax::parse_stripped(tokens, stripped)
    {
        return Ok(ast);
    }
    parse(lex(text)?)
}

/// Syntax tree → validated symbolic model → linearization.
fn derive_ast(ast: &ModelAst) -> Result<Derivation, Error> {
    let mut model = lower(ast)?;
    validate(&model)?;
    model.units = Some(crate::units::check(ast)?);
    Derivation::from_model(model)
}

/// Derives a model from its text; errors carry `path` and the text for rendering.
pub fn derive_source(path: &str, text: &str) -> Result<Derivation, Error> {
    let file = Arc::new(SourceFile::new(path, text));
    let ast = parse_text(text).map_err(|e| e.with_file(file.clone()))?;
    let mut der = derive_ast(&ast).map_err(|e| e.with_file(file.clone()))?;
    der.file = Some(file);
    Ok(der)
}

/// Reads and derives a model file.
pub fn derive_file(path: &Path) -> Result<Derivation, Error> {
    let text = crate::input::read_text(path, "model file").map_err(Error::from)?;
    derive_source(&path.display().to_string(), &text)
}

/// Mean seconds per stage of deriving `text`, over `runs` runs: lex, parse, lower, validate,
/// linearize, factor (every entry's factored form), units. A diagnostic for
/// BENCHMARKS.md's stage table (`examples/stage_timings.rs`), not a benchmark: `Instant`
/// around each stage.
pub fn stage_timings(text: &str, runs: usize) -> Result<Vec<(&'static str, f64)>, Error> {
    use std::time::Instant;
    let mut t = [0f64; 7];
    let runs = runs.max(1);
    for _ in 0..runs {
        let s = Instant::now();
        let tokens = lex(text)?;
        t[0] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        let ast = parse_tokens(tokens)?;
        t[1] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        let model = lower(&ast)?;
        t[2] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        validate(&model)?;
        t[3] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        let lin = linearize(&model).map_err(|e| too_large(&model, e))?;
        t[4] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        for kind in crate::matrices::MatrixKind::ALL {
            for (_, _, e) in lin.matrix(kind).nonzeros() {
                std::hint::black_box(e.factor());
            }
        }
        t[5] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        std::hint::black_box(crate::units::check(&ast)?);
        t[6] += s.elapsed().as_secs_f64();
    }
    let names = [
        "lex",
        "parse",
        "lower",
        "validate",
        "linearize",
        "factor",
        "units",
    ];
    Ok(names.into_iter().zip(t.map(|x| x / runs as f64)).collect())
}

/// The error of an entry too large to expand, located at the terms that make it where
/// blame finds them.
fn too_large(model: &Model, e: crate::linearize::EntryTooLarge) -> Error {
    match crate::blame::too_large_entry(model, e) {
        Some(d) => Error::single(d),
        None => Error::message(format!(
            "{:?} entry ({}, {}) is too large to expand (more than {} terms)",
            e.kind, e.row, e.col, e.limit
        )),
    }
}

impl Derivation {
    /// Validates and linearizes a model built by `lower` or by the crate's model builder
    /// (the [`canned`](crate::canned) models).
    pub fn from_model(model: Model) -> Result<Derivation, Error> {
        validate(&model)?;
        let lin = linearize(&model).map_err(|e| too_large(&model, e))?;
        Ok(Derivation {
            model,
            lin,
            file: None,
            operating_point: None,
            frozen: Vec::new(),
        })
    }

    /// The model's defaults with `overrides` applied; unknown names are an error.
    pub fn param_values(&self, overrides: &ParamValues) -> Result<ParamValues, Error> {
        let mut values = self.defaults();
        for (k, v) in overrides {
            match values.get_mut(k) {
                Some(slot) => {
                    if !v.is_finite() {
                        return Err(Error::message(format!(
                            "parameter `{k}` must be finite, found {v}"
                        )));
                    }
                    *slot = *v
                }
                None => {
                    let mut names: Vec<&str> = values.keys().map(String::as_str).collect();
                    names.truncate(40);
                    return Err(Error::message(format!(
                        "unknown parameter `{k}` in the parameter values; the model has: {}",
                        names.join(", ")
                    )));
                }
            }
        }
        Ok(values)
    }

    pub(crate) fn defaults(&self) -> ParamValues {
        self.model
            .params
            .iter()
            .map(|p| (p.name.clone(), p.value))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`derive_source`] with the text lexed and parsed as written (no doc comment
    /// stripped), for comparison.
    fn derive_as_written(text: &str) -> Result<Derivation, Error> {
        let file = Arc::new(SourceFile::new("m.sdm", text));
        let with_file = |e: Error| e.with_file(file.clone());
        let ast = parse(lex(text).map_err(with_file)?).map_err(with_file)?;
        let mut der = derive_ast(&ast).map_err(with_file)?;
        der.file = Some(file);
        Ok(der)
    }

    /// Everything a derivation says that a doc comment can change, spans rendered.
    fn outcome(result: Result<Derivation, Error>) -> String {
        let der = match result {
            Ok(der) => der,
            Err(e) => return format!("error: {e}"),
        };
        let file = der.file.as_deref();
        let warnings: Vec<String> = der.model.warnings.iter().map(|w| w.render(file)).collect();
        let params: Vec<_> = der.model.params.iter().map(|p| (&p.name, &p.doc)).collect();
        let point = der.model.operating_point.as_ref().map(|p| &p.reason);
        format!(
            "{:?}\n{params:?}\n{:?}\n{point:?}\n{}",
            der.model.doc,
            der.model.kinetic,
            warnings.join("\n")
        )
    }

    const BODY: &str = "param m = 2 [kg];\nparam k = 8 [N/m];\ncoord x [m];\nT = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2;\n";

    #[test]
    fn stripped_doc_comments_read_as_written() {
        let cases = [
            // Read through the stripped path.
            format!("//! A model.\n//!\n//! Its second paragraph.\n\n/// the mass\n{BODY}"),
            format!(
                "/// the mass, CR LF\r\n  \t/// indented, with a `tab`\t and \"quotes\" \\n\r\n{BODY}"
            ),
            // Kept as written: a line break character, a bidi control, a trailing doc.
            format!("/// a \u{2028} line separator\n/// a \u{202E} bidi control\n{BODY}"),
            format!("param c = 1 [N/m]; /// trailing\n/// c's doc\n{BODY}"),
            // Not doc comments: inside a block comment, after `////`.
            format!("/* a block\n/// not a doc */\n//// not one either\n{BODY}"),
            format!("/* unclosed\n/// doc */ */\n{BODY}"),
            // Errors at and after doc comments.
            "/// a doc\n/// before nothing".to_string(),
            format!("/// a doc\n#[inline]\n{BODY}"),
            format!("{BODY}/// doc\nparam = 3;\n"),
            format!("//! inner\n{BODY}//! inner again\n"),
            format!("/// doc \r with a bare CR\n{BODY}"),
        ];
        for text in &cases {
            assert_eq!(
                outcome(derive_source("m.sdm", text)),
                outcome(derive_as_written(text)),
                "{text:?}"
            );
        }
        // The first cases take the stripped path; a `///` in a block comment does not.
        let taken = |text: &str| {
            crate::syntax::lex_stripped(text)
                .and_then(|(tokens, docs)| crate::syntax::parse_stripped(tokens, docs))
                .is_some()
        };
        assert!(taken(&cases[0]) && taken(&cases[1]));
        assert!(!taken(&cases[4]));
    }
}
