//! The model language: syntax tree and parser.

pub mod ast;
mod parse;

pub use parse::{MAX_DEPTH, check_group_depth, deep_delimiters, parse_expr, parse_tokens};
