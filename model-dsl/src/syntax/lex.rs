//! Text → tokens: `proc_macro2`'s lexer (spans carry line and column), with the errors a
//! model's author can act on.

use crate::diagnostic::{Diagnostic, Error};
use proc_macro2::TokenStream;
use std::str::FromStr;

/// Lexes a model's text with `proc_macro2`'s lexer (spans carry line and column).
pub fn lex(text: &str) -> Result<TokenStream, Error> {
    // Too deep nesting is refused before lexing: memory stays proportional to the text.
    if let Some(at) = super::deep_delimiters(text) {
        return Err(Error::single(Diagnostic::error(
            span_at(text, at),
            format!(
                "expression nested too deeply (more than {} levels)",
                super::MAX_DEPTH
            ),
        )));
    }
    TokenStream::from_str(text).map_err(|e| {
        let span = e.span();
        let at = span.start();
        let line = text.lines().nth(at.line.wrapping_sub(1));
        let ch = line.and_then(|l| l.chars().nth(at.column));
        let bare_cr = line.is_some_and(|l| l.contains('\r'));
        let message = match ch {
            _ if bare_cr => "this line holds a carriage return (U+000D) that ends no line, \
                which Rust's lexer refuses in a doc comment: end lines with LF or CR LF"
                .to_string(),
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
}

/// A span at byte offset `at` of `text`, for an error found before lexing: the lexer's
/// spans carry line and column, so lex a placeholder token at the same line and column.
fn span_at(text: &str, at: usize) -> proc_macro2::Span {
    let before = &text[..at];
    let line = before.matches('\n').count();
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count());
    let placeholder = format!("{}{}x", "\n".repeat(line), " ".repeat(column));
    TokenStream::from_str(&placeholder)
        .ok()
        .and_then(|t| t.into_iter().next())
        .map_or_else(proc_macro2::Span::call_site, |t| t.span())
}
