//! Text → tokens: `proc_macro2`'s lexer (spans carry line and column), with the errors a
//! model's author can act on.

use crate::diagnostic::{Diagnostic, Error};
use proc_macro2::{Group, Ident, TokenStream, TokenTree};
use std::str::FromStr;

/// Lexes a model's text with `proc_macro2`'s lexer (spans carry line and column), its
/// identifiers in NFC (`normalize_idents`).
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
    let tokens = TokenStream::from_str(text).map_err(|e| {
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
    })?;
    // Every identifier of a text in NFC (every ASCII text) is in NFC already: one scan of
    // the text instead of a walk over every token.
    if text.is_ascii() || unicode_normalization::is_nfc(text) {
        return Ok(tokens);
    }
    Ok(normalize_idents(tokens))
}

/// The tokens with every identifier in Unicode normalization form C
/// ([`names::normalized`](crate::names::normalized)), as rustc reads identifiers: `é` as
/// one code point and as `e` + U+0301 is one name, here as in the proc-macro (whose
/// tokens the compiler has normalized already). The tokens are returned as they are when
/// no identifier changes, which is every ASCII model; nesting is bounded before this is
/// called (by the text scan or `check_group_depth`).
pub(crate) fn normalize_idents(tokens: TokenStream) -> TokenStream {
    fn changes(tokens: &TokenStream) -> bool {
        tokens.clone().into_iter().any(|tt| match tt {
            TokenTree::Ident(id) => {
                let s = id.to_string();
                !s.is_ascii() && crate::names::normalized(&s) != s
            }
            TokenTree::Group(g) => changes(&g.stream()),
            _ => false,
        })
    }
    if !changes(&tokens) {
        return tokens;
    }
    tokens
        .into_iter()
        .map(|tt| match tt {
            TokenTree::Ident(id) => TokenTree::Ident(normalized_ident(id)),
            TokenTree::Group(g) => {
                let mut out = Group::new(g.delimiter(), normalize_idents(g.stream()));
                out.set_span(g.span());
                TokenTree::Group(out)
            }
            other => other,
        })
        .collect()
}

/// `id` in NFC, at its span. The normalized text is lexed again, never trusted to be an
/// identifier (`Ident::new` would panic): if it were not one, `id` stays as it is.
fn normalized_ident(id: Ident) -> Ident {
    let s = id.to_string();
    let n = crate::names::normalized(&s);
    if n == s {
        return id;
    }
    let mut lexed = TokenStream::from_str(&n).ok().into_iter().flatten();
    match (lexed.next(), lexed.next()) {
        (Some(TokenTree::Ident(mut new)), None) if new == n => {
            new.set_span(id.span());
            new
        }
        _ => id,
    }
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
