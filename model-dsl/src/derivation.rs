//! The pipeline's front door: source → [`Derivation`] (symbolic model and its
//! linearization), and its numeric evaluation at parameter values.

use crate::derive::{Linearization, linearize};
use crate::diagnostic::{Diagnostic, Error, SourceFile};
use crate::expr::Expr;
#[cfg(feature = "numeric")]
use crate::matrices::MatrixKind;
use crate::model::{Model, lower, lower_free};
#[cfg(feature = "numeric")]
use crate::numeric::{LinearSystem, NumericError};
use crate::syntax::{ast::ModelAst, parse_tokens};
use crate::validate::validate;
#[cfg(feature = "numeric")]
use nalgebra::DMatrix;
use proc_macro2::TokenStream;
use std::collections::BTreeMap;
use std::path::Path;
use std::str::FromStr;
use std::sync::Arc;
use syn::parse::{ParseStream, Parser};

/// Parameter values by name.
pub type ParamValues = BTreeMap<String, f64>;

/// A model and its symbolic linearization.
#[derive(Clone, Debug)]
pub struct Derivation {
    pub model: Model,
    pub lin: Linearization,
    /// The source, when derived from text: later (numeric) errors point into it.
    pub file: Option<Arc<SourceFile>>,
}

/// Lexes a model's text with `proc_macro2`'s lexer (spans carry line and column).
pub fn lex(text: &str) -> Result<TokenStream, Error> {
    TokenStream::from_str(text).map_err(|e| {
        let span = e.span();
        let at = span.start();
        let ch = text.lines().nth(at.line.wrapping_sub(1)).and_then(|l| l.chars().nth(at.column));
        let message = match ch {
            Some(c @ ('(' | '[' | '{')) => format!("this `{c}` is never closed"),
            Some(c @ (')' | ']' | '}')) => format!("unexpected closing `{c}`"),
            Some('"') => "this string literal is never closed".to_string(),
            Some(c) if !c.is_ascii() => format!(
                "unexpected character `{c}`; the model language is ASCII: write `*` for `·` and `^2` for `²`"
            ),
            _ => format!("cannot read the model: {e}"),
        };
        Error::single(Diagnostic::error(span, message))
    })
    .and_then(|tokens| {
        if crate::syntax::deep_delimiters(text) {
            crate::syntax::check_group_depth(&tokens)?;
        }
        Ok(tokens)
    })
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
pub fn parse(tokens: TokenStream) -> Result<ModelAst, Error> {
    Ok(parse_tokens(tokens)?)
}

/// Tokens → validated symbolic model → linearization.
pub fn derive_tokens(tokens: TokenStream) -> Result<Derivation, Error> {
    let ast = parse(tokens)?;
    let mut model = lower(&ast)?;
    validate(&model)?;
    model.units = Some(crate::units::check(&ast)?);
    Derivation::from_model(model)
}

/// Derives a model from its text; errors carry `path` and the text for rendering.
pub fn derive_source(path: &str, text: &str) -> Result<Derivation, Error> {
    let file = Arc::new(SourceFile {
        path: path.to_string(),
        text: text.to_string(),
    });
    let tokens = lex(text).map_err(|e| e.with_file(file.clone()))?;
    let mut der = derive_tokens(tokens).map_err(|e| e.with_file(file.clone()))?;
    der.file = Some(file);
    Ok(der)
}

/// Reads and derives a model file.
pub fn derive_file(path: &Path) -> Result<Derivation, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::message(format!("cannot read `{}`: {e}", path.display())))?;
    derive_source(&path.display().to_string(), &text)
}

/// Reads `--params FILE`: a flat TOML table or JSON object of name → number.
pub fn read_param_file(path: &Path) -> Result<ParamValues, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Error::message(format!(
            "cannot read parameter file `{}`: {e}",
            path.display()
        ))
    })?;
    parse_param_values(&text, &path.display().to_string())
}

/// Parses parameter values given as JSON (`{"m1": 1400}`) or TOML (`m1 = 1400`).
pub fn parse_param_values(text: &str, origin: &str) -> Result<ParamValues, Error> {
    let number = |k: &str, x: Option<f64>, shown: &dyn std::fmt::Display| {
        x.ok_or_else(|| {
            Error::message(format!(
                "{origin}: parameter `{k}` must be a number, found `{shown}`"
            ))
        })
    };
    let mut out = ParamValues::new();
    if text.trim_start().starts_with('{') {
        let map: BTreeMap<String, serde_json::Value> = serde_json::from_str(text)
            .map_err(|e| Error::message(format!("{origin}: invalid JSON parameter file: {e}")))?;
        for (k, v) in map {
            let x = number(&k, v.as_f64(), &v)?;
            out.insert(k, x);
        }
    } else {
        let map: BTreeMap<String, toml::Value> = toml::from_str(text)
            .map_err(|e| Error::message(format!("{origin}: invalid TOML parameter file: {e}")))?;
        for (k, v) in map {
            let x = match &v {
                toml::Value::Float(x) => Some(*x),
                toml::Value::Integer(i) => Some(*i as f64),
                _ => None,
            };
            let x = number(&k, x, &v)?;
            out.insert(k, x);
        }
    }
    Ok(out)
}

impl Derivation {
    /// Validates and linearizes a model built by [`lower`] or [`crate::builder::ModelBuilder`].
    pub fn from_model(model: Model) -> Result<Derivation, Error> {
        validate(&model)?;
        let lin = linearize(&model);
        Ok(Derivation {
            model,
            lin,
            file: None,
        })
    }

    /// The model's defaults with `overrides` applied; unknown names are an error.
    pub fn param_values(&self, overrides: &ParamValues) -> Result<ParamValues, Error> {
        let mut values: ParamValues = self
            .model
            .params
            .iter()
            .map(|p| (p.name.clone(), p.value))
            .collect();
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
}

/// Numeric evaluation (feature `numeric`, on by default; the proc-macro builds without
/// it, which keeps nalgebra out of its dependencies).
#[cfg(feature = "numeric")]
impl Derivation {
    fn located(&self, e: Error) -> Error {
        match &self.file {
            Some(f) => e.with_file(f.clone()),
            None => e,
        }
    }

    /// The matrix of `kind` at `values`; a failing entry is named by its label in the
    /// table (`K[z1, phi1] = …`).
    fn numeric_matrix(
        &self,
        kind: MatrixKind,
        values: &ParamValues,
    ) -> Result<DMatrix<f64>, Error> {
        let mat = self.lin.matrix(kind);
        let mut out = DMatrix::zeros(mat.rows, mat.cols);
        for (i, j, e) in mat.nonzeros() {
            out[(i, j)] = self.eval(e, values).map_err(|msg| {
                let label = kind.spec().model_entry_label(&self.model, i, j);
                Error::message(format!("{label} = {e}: {msg}"))
            })?;
        }
        Ok(out)
    }

    fn eval(&self, e: &Expr, values: &ParamValues) -> Result<f64, String> {
        e.eval(&|s| {
            if s.order == 0 {
                values.get(&*s.name).copied()
            } else {
                None
            }
        })
        .map_err(|err| format!("{err} at these parameter values"))
    }

    /// The numeric matrices at the defaults with `overrides` applied; checks that M is
    /// symmetric positive definite and names the coordinate whose row fails.
    pub fn linear_system(&self, overrides: &ParamValues) -> Result<LinearSystem, Error> {
        self.linear_system_at(overrides)
            .map_err(|e| self.located(e))
    }

    fn linear_system_at(&self, overrides: &ParamValues) -> Result<LinearSystem, Error> {
        let values = self.param_values(overrides)?;
        let num = |kind| self.numeric_matrix(kind, &values);
        // G first: the order in which the CLI has always reported a failing entry.
        let g = num(MatrixKind::G)?.column(0).into_owned();
        let sys = LinearSystem {
            coordinates: self.model.coords.iter().map(|c| c.name.clone()).collect(),
            inputs: self.model.inputs.iter().map(|c| c.name.clone()).collect(),
            m: num(MatrixKind::M)?,
            c: num(MatrixKind::C)?,
            k: num(MatrixKind::K)?,
            e0: num(MatrixKind::E0)?,
            e1: num(MatrixKind::E1)?,
            g,
        };
        sys.check_mass().map_err(|e| self.mass_error(e))?;
        Ok(sys)
    }

    fn mass_error(&self, e: NumericError) -> Error {
        let coords = &self.model.coords;
        match e {
            NumericError::MassNotPositiveDefinite { coordinate } => {
                let c = &coords[coordinate];
                let diag = self.lin.mass.get(coordinate, coordinate);
                Error::single(
                    Diagnostic::error(
                        c.span,
                        format!(
                            "the mass matrix is not positive definite at these parameter values: the row of coordinate `{}` fails",
                            c.name
                        ),
                    )
                    .note(format!("M[{0}, {0}] = {diag}", c.name), None)
                    .note("every coordinate needs inertia in `T`, independent of the others", None),
                )
            }
            NumericError::MassNotSymmetric { row, col } => Error::message(format!(
                "the mass matrix is not symmetric: M[{0}, {1}] ≠ M[{1}, {0}]",
                coords[row].name, coords[col].name
            )),
            other => Error::message(other.to_string()),
        }
    }
}
