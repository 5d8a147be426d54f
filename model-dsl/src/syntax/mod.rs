//! The model language: syntax tree and parser.

pub mod ast;
mod parse;

pub use parse::{parse_expr, parse_tokens};
