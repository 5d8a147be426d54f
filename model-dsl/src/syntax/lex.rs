//! Text → tokens: `proc_macro2`'s lexer (spans carry line and column), with the errors a
//! model's author can act on.

use crate::diagnostic::{Diagnostic, Error};
use proc_macro2::{Group, Ident, TokenStream, TokenTree};
use std::str::FromStr;

/// Lexes a model's text with `proc_macro2`'s lexer (spans carry line and column), its
/// identifiers in NFC (`normalize_idents`).
pub(crate) fn lex(text: &str) -> Result<TokenStream, Error> {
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

/// Line doc comments (`/// …`, `//! …`) taken out of a model's text before lexing, so
/// that the lexer does not escape their text into a string literal and the parser does
/// not unescape it again (half the lexer's work on a documented model): each stays as an
/// empty `///` or `//!`, and the parser takes its text from here by the comment's line
/// and column ([`StrippedDocs::take`]). Only comments that start a line are taken, whose
/// text holds no carriage return and no character `check` warns about (those keep their
/// token, whose span the warning points at).
///
/// A `///` that starts a line inside a block comment or a string is no doc comment: its
/// entry is never taken, and the caller then lexes and parses the text as written
/// ([`StrippedDocs::all_taken`]). When every entry is taken, each was lexed as a doc
/// comment at its place, so the tokens are the text's own but for those comments' texts.
#[derive(Default)]
pub(crate) struct StrippedDocs {
    /// `(line, column, text)` in text order; a taken text is `None`.
    entries: Vec<(usize, usize, Option<String>)>,
    taken: usize,
}

impl StrippedDocs {
    /// The text of the doc comment lexed as `lit`, if it is one of the stripped ones.
    pub(crate) fn take(&mut self, lit: &proc_macro2::Literal) -> Option<String> {
        if self.entries.is_empty() {
            return None;
        }
        let at = lit.span().start();
        let i = self
            .entries
            .binary_search_by(|(line, column, _)| (*line, *column).cmp(&(at.line, at.column)))
            .ok()?;
        let text = self.entries[i].2.take()?;
        self.taken += 1;
        Some(text)
    }

    /// Whether every stripped comment was read as a doc comment.
    pub(crate) fn all_taken(&self) -> bool {
        self.taken == self.entries.len()
    }
}

/// `text` with the line doc comments [`StrippedDocs`] describes emptied, and those
/// comments; `None` if there is none.
pub(crate) fn strip_line_docs(text: &str) -> Option<(String, StrippedDocs)> {
    let mut out = String::with_capacity(text.len());
    let mut docs = StrippedDocs::default();
    for (i, line) in text.split('\n').enumerate() {
        if i > 0 {
            out.push('\n');
        }
        let body = line.trim_start_matches([' ', '\t']);
        let column = line.len() - body.len();
        let (line_text, cr) = match line.strip_suffix('\r') {
            Some(l) => (l, "\r"),
            None => (line, ""),
        };
        let is_doc =
            body.starts_with("//!") || (body.starts_with("///") && !body.starts_with("////"));
        let content = line_text.get(column + 3..).unwrap_or("");
        if !is_doc
            || content.is_empty()
            || content.contains('\r')
            || crate::embed::first_unsafe(content).is_some()
        {
            out.push_str(line);
            continue;
        }
        out.push_str(&line[..column + 3]);
        out.push_str(cr);
        docs.entries
            .push((i + 1, column, Some(content.to_string())));
    }
    (!docs.entries.is_empty()).then_some((out, docs))
}

/// [`lex`] of `text` with its line doc comments stripped ([`strip_line_docs`]); `None`
/// where [`lex`] of the text as written is to be used (nothing to strip, or an error,
/// which that gives as it is).
pub(crate) fn lex_stripped(text: &str) -> Option<(TokenStream, StrippedDocs)> {
    if super::deep_delimiters(text).is_some() {
        return None;
    }
    let (stripped, docs) = strip_line_docs(text)?;
    let tokens = TokenStream::from_str(&stripped).ok()?;
    // The identifiers are those of the stripped text, which is ASCII when only doc
    // comments held other characters.
    if stripped.is_ascii() || unicode_normalization::is_nfc(&stripped) {
        return Some((tokens, docs));
    }
    Some((normalize_idents(tokens), docs))
}
