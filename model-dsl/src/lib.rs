//! symdyn's model language, symbolic engine, derivation and printers.
//!
//! Data flow: text → tokens (`proc_macro2`) → AST ([`syntax`]) → symbolic model
//! ([`model`], checked by [`validate`]) → linearized matrices ([`derive`](mod@derive), via [`jet`])
//! → numeric matrices and state space ([`numeric`]) → printers ([`output`]).
//!
//! Architecture invariant: this crate never depends on `proc_macro`; it works on
//! `proc_macro2` tokens so that the CLI and the proc-macro share every stage.

pub mod builder;
pub mod canned;
pub mod derivation;
pub mod derive;
pub mod diagnostic;
pub mod emit;
pub mod expr;
pub mod jet;
pub mod matrices;
pub mod model;
#[cfg(feature = "numeric")]
pub mod numeric;
#[cfg(feature = "numeric")]
pub mod output;
pub mod syntax;
pub mod units;
pub mod validate;

pub use derivation::{
    Derivation, ParamValues, derive_file, derive_source, derive_tokens, lex, parse_expr_str,
    parse_param_values, read_param_file,
};
pub use diagnostic::{Diagnostic, Error, Severity, SourceFile};
pub use expr::{Expr, Func, Num, Symbol};
#[cfg(feature = "numeric")]
pub use numeric::{LinearSystem, NumericError, StateSpace};
