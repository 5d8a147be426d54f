//! The model language: syntax tree and parser.
//!
//! [`parse_tokens`] turns `proc_macro2` tokens (a file's text lexed by [`lex`](crate::lex),
//! or the compiler's tokens in the proc-macro) into an [`ast::ModelAst`]; the grammar is in
//! the docs of `parse.rs`. Invariants the later stages rely on:
//!
//! - every node keeps the spans of its tokens, so an error anywhere later points at them;
//! - sums and products of one precedence level stay flat ([`ast::ExprAst::Chain`]), so a
//!   long sum is neither a deep tree nor canonicalized once per operator;
//! - nesting is bounded by [`MAX_DEPTH`]: text is scanned by `deep_delimiters` before it
//!   is lexed, tokens that come from elsewhere (the `model!` macro) are walked by
//!   `check_group_depth` before syn sees them, and the parser counts its own recursion,
//!   so deep input is an error and never a stack overflow.

pub(crate) mod ast;
mod lex;
mod parse;

pub(crate) use lex::lex;
pub(crate) use lex::{lex_stripped, normalize_idents};
pub(crate) use parse::MAX_DEPTH;
pub(crate) use parse::{check_group_depth, deep_delimiters, parse_expr};
pub(crate) use parse::{parse_stripped, parse_tokens};
