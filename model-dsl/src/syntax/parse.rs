//! Parser: `proc_macro2` tokens → [`ModelAst`]. The same parser serves the CLI (a file's
//! text, lexed by `proc_macro2`'s own lexer) and the proc-macro (compiler tokens).
//!
//! Grammar (`;` ends every item):
//!
//! ```text
//! model    := inner-doc* item*
//! item     := (outer-doc | "#[allow(unused)]")* ( "model" NAME
//!           | "param" NAME "=" expr unit?        | "coord" NAME unit?
//!           | "input" NAME unit?                  | "force" NAME unit? ("on" NAME)?
//!           | "table" NAME "(" NAME,* ")" "{" ( "(" expr,* ")" ","? | let )* "}"
//!           | let | ("T" | "V" | "D") ("=" | "+=") expr
//!           | "Q" "[" NAME "]" ("=" | "+=") expr
//!           | "operating_point" NAME ) ";"
//! let      := "let" NAME "=" expr ";"
//! unit     := "[" expr "]"
//! expr     := term (("+" | "-") term)*
//! term     := unary (("*" | "/") unary)*
//! unary    := ("-" | "+") unary | power
//! power    := atom ("^" unary)?                   (right associative)
//! atom     := NUMBER | NAME | NAME "(" expr,* ")" | "(" expr ")"
//! ```
//!
//! `#[allow(unused)]` is accepted before a declaration (`param`, `coord`, `input`,
//! `force`, `table`, `let`) only.

use super::ast::*;
use super::lex::StrippedDocs;
use crate::expr::Num;
use proc_macro2::{Delimiter, Ident, Spacing, Span, TokenStream, TokenTree};
use syn::parse::{Parse, ParseStream, Parser};
use syn::{Attribute, Expr as SynExpr, Lit, Meta, Token, bracketed, parenthesized};

/// Parses a token stream into the syntax tree.
pub(crate) fn parse_tokens(tokens: TokenStream) -> syn::Result<ModelAst> {
    Parser::parse2(ModelAst::parse, tokens)
}

/// A name (an identifier that is not a Rust keyword), as `syn`'s `Ident` parses it, with
/// its text read once.
fn parse_name(input: ParseStream) -> syn::Result<Name> {
    input.step(|cursor| {
        let Some((ident, rest)) = cursor.ident() else {
            return Err(cursor.error("expected identifier"));
        };
        let name = Name::new(&ident);
        if is_keyword(name.as_str()) {
            return Err(cursor.error(format_args!("expected identifier, found keyword `{ident}`")));
        }
        Ok((name, rest))
    })
}

/// The name at the cursor, consumed, if one is there (where `input.peek(syn::Ident)`
/// holds); otherwise nothing is consumed.
fn try_name(input: ParseStream) -> syn::Result<Option<Name>> {
    input.step(|cursor| {
        if let Some((ident, rest)) = cursor.ident() {
            let name = Name::new(&ident);
            if !is_keyword(name.as_str()) {
                return Ok((Some(name), rest));
            }
        }
        Ok((None, *cursor))
    })
}

/// The words `syn` refuses as an identifier (Rust's keywords and `_`).
fn is_keyword(s: &str) -> bool {
    matches!(
        s,
        "_" | "abstract"
            | "as"
            | "async"
            | "await"
            | "become"
            | "box"
            | "break"
            | "const"
            | "continue"
            | "crate"
            | "do"
            | "dyn"
            | "else"
            | "enum"
            | "extern"
            | "false"
            | "final"
            | "fn"
            | "for"
            | "if"
            | "impl"
            | "in"
            | "let"
            | "loop"
            | "macro"
            | "match"
            | "mod"
            | "move"
            | "mut"
            | "override"
            | "priv"
            | "pub"
            | "ref"
            | "return"
            | "Self"
            | "self"
            | "static"
            | "struct"
            | "super"
            | "trait"
            | "true"
            | "try"
            | "type"
            | "typeof"
            | "unsafe"
            | "unsized"
            | "use"
            | "virtual"
            | "where"
            | "while"
            | "yield"
    )
}

/// Rejects groups nested deeper than `MAX_DEPTH`, before syn (which recurses per group)
/// sees them, for tokens that were not lexed from text (lexed text is scanned by
/// `deep_delimiters` first). It walks (and so copies) the whole tree.
pub(crate) fn check_group_depth(tokens: &TokenStream) -> syn::Result<()> {
    let mut stack = vec![(tokens.clone().into_iter(), 0usize)];
    while let Some((mut iter, depth)) = stack.pop() {
        while let Some(tt) = iter.next() {
            if let TokenTree::Group(g) = tt {
                if depth + 1 > MAX_DEPTH {
                    return Err(syn::Error::new(
                        g.span_open(),
                        format!("expression nested too deeply (more than {MAX_DEPTH} levels)"),
                    ));
                }
                stack.push((iter, depth));
                stack.push((g.stream().into_iter(), depth + 1));
                break;
            }
        }
    }
    Ok(())
}

/// Parses text lexed by [`lex_stripped`](super::lex::lex_stripped), its doc comments'
/// texts taken from `stripped`; `None` where the text is to be lexed and parsed as
/// written (a parse error, or a stripped comment that was not read as a doc comment).
pub(crate) fn parse_stripped(tokens: TokenStream, mut stripped: StrippedDocs) -> Option<ModelAst> {
    let ast = Parser::parse2(
        |input: ParseStream| ModelAst::parse_with(input, &mut stripped),
        tokens,
    );
    ast.ok().filter(|_| stripped.all_taken())
}

impl Parse for ModelAst {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        ModelAst::parse_with(input, &mut StrippedDocs::default())
    }
}

impl ModelAst {
    /// [`Parse::parse`], with the texts of stripped doc comments taken from `stripped`.
    fn parse_with(input: ParseStream, stripped: &mut StrippedDocs) -> syn::Result<Self> {
        let mut unsafe_doc = Vec::new();
        let inner = input.call(Attribute::parse_inner)?;
        let doc = checked(docs(inner, stripped)?, &mut unsafe_doc);
        let mut name = None;
        let mut items = Vec::new();
        while !input.is_empty() {
            let (doc, allow_unused) = outer_docs(input, stripped)?;
            let doc = checked(doc, &mut unsafe_doc);
            if input.is_empty() {
                return Err(input.error("expected an item after the doc comment"));
            }
            if input.peek(Token![let]) {
                items.push(Item {
                    doc,
                    allow_unused,
                    kind: ItemKind::Let(parse_let(input)?),
                });
                continue;
            }
            let keyword = parse_name(input).map_err(|e| {
                syn::Error::new(
                    e.span(),
                    "expected an item: `param`, `coord`, `input`, `force`, `table`, `let`, `T`, `V`, `D` or `Q[…]`",
                )
            })?;
            let kind = match keyword.as_str() {
                "model" => {
                    not_a_declaration(allow_unused)?;
                    if name.is_some() {
                        return Err(syn::Error::new(keyword.span(), "duplicate `model` name"));
                    }
                    name = Some(parse_name(input)?);
                    input.parse::<Token![;]>()?;
                    continue;
                }
                "param" => {
                    let name = parse_name(input)?;
                    input.parse::<Token![=]>().map_err(|e| {
                        syn::Error::new(
                            e.span(),
                            "expected `=` and a default value: `param NAME = VALUE [UNIT];`",
                        )
                    })?;
                    let value = parse_expr(input)?;
                    ItemKind::Param {
                        name,
                        value,
                        unit: parse_unit(input)?,
                    }
                }
                "coord" => ItemKind::Coord {
                    name: parse_name(input)?,
                    unit: parse_unit(input)?,
                },
                "input" => ItemKind::Input {
                    name: parse_name(input)?,
                    unit: parse_unit(input)?,
                },
                "force" => {
                    let name = parse_name(input)?;
                    let unit = parse_unit(input)?;
                    let on = if input.peek(syn::Ident) && input.fork().parse::<Ident>()? == "on" {
                        input.parse::<Ident>()?;
                        Some(parse_name(input)?)
                    } else {
                        None
                    };
                    ItemKind::Force { name, unit, on }
                }
                "table" => parse_table(input)?,
                "T" | "V" | "D" => {
                    let which = match keyword.as_str() {
                        "T" => Energy::Kinetic,
                        "V" => Energy::Potential,
                        _ => Energy::Dissipation,
                    };
                    let accumulate = parse_assign(input)?;
                    ItemKind::Energy {
                        which,
                        keyword,
                        accumulate,
                        value: parse_expr(input)?,
                    }
                }
                "Q" => {
                    let content;
                    bracketed!(content in input);
                    let coord = parse_name(&content)?;
                    if !content.is_empty() {
                        return Err(content.error("expected one coordinate name: `Q[COORD]`"));
                    }
                    let accumulate = parse_assign(input)?;
                    ItemKind::GeneralizedForce {
                        keyword,
                        coord,
                        accumulate,
                        value: parse_expr(input)?,
                    }
                }
                "operating_point" => {
                    not_a_declaration(allow_unused)?;
                    let point = parse_name(input).map_err(|e| {
                        syn::Error::new(
                            e.span(),
                            "expected the operating point's name: `operating_point zero;`",
                        )
                    })?;
                    ItemKind::OperatingPoint { keyword, point }
                }
                other => {
                    return Err(syn::Error::new(
                        keyword.span(),
                        format!(
                            "unknown item `{other}`; expected `param`, `coord`, `input`, `force`, `table`, `let`, `T`, `V`, `D` or `Q[…]`"
                        ),
                    ));
                }
            };
            if matches!(
                kind,
                ItemKind::Energy { .. } | ItemKind::GeneralizedForce { .. }
            ) {
                not_a_declaration(allow_unused)?;
            }
            let needs_semicolon = !matches!(kind, ItemKind::Table { .. });
            if needs_semicolon {
                expect_semicolon(input)?;
            }
            items.push(Item {
                doc,
                allow_unused,
                kind,
            });
        }
        Ok(ModelAst {
            doc,
            name,
            items,
            unsafe_doc,
        })
    }
}

/// `#[allow(unused)]` before an item that declares nothing is an error at the attribute.
fn not_a_declaration(allow_unused: Option<Span>) -> syn::Result<()> {
    match allow_unused {
        Some(span) => Err(syn::Error::new(
            span,
            "`#[allow(unused)]` applies to a declaration: `param`, `coord`, `input`, `force`, `table` or `let`",
        )),
        None => Ok(()),
    }
}

fn expect_semicolon(input: ParseStream) -> syn::Result<()> {
    if input.peek(Token![;]) {
        input.parse::<Token![;]>()?;
        Ok(())
    } else if input.is_empty() {
        Err(input.error("expected `;` at the end of the item"))
    } else {
        Err(input.error("expected `;` or an operator"))
    }
}

fn parse_assign(input: ParseStream) -> syn::Result<bool> {
    if input.peek(Token![+=]) {
        input.parse::<Token![+=]>()?;
        Ok(true)
    } else if input.peek(Token![=]) {
        input.parse::<Token![=]>()?;
        Ok(false)
    } else {
        Err(input.error("expected `=` or `+=`"))
    }
}

fn parse_let(input: ParseStream) -> syn::Result<Let> {
    input.parse::<Token![let]>()?;
    let name = parse_name(input)?;
    input.parse::<Token![=]>()?;
    let value = parse_expr(input)?;
    expect_semicolon(input)?;
    Ok(Let { name, value })
}

fn parse_unit(input: ParseStream) -> syn::Result<Option<Unit>> {
    if !input.peek(syn::token::Bracket) {
        return Ok(None);
    }
    let content;
    bracketed!(content in input);
    if content.is_empty() {
        return Err(content.error("expected a unit, e.g. `[kg*m^2]`, or `[1]` for none"));
    }
    let expr = parse_expr(&content)?;
    if !content.is_empty() {
        return Err(content.error("unexpected token in unit"));
    }
    let mut text = String::new();
    unit_text(&expr, &mut text);
    Ok(Some(Unit { text, expr }))
}

fn parse_table(input: ParseStream) -> syn::Result<ItemKind> {
    let name = parse_name(input)?;
    let cols;
    parenthesized!(cols in input);
    let columns: Vec<Name> = cols
        .parse_terminated(parse_name, Token![,])?
        .into_iter()
        .collect();
    if columns.is_empty() {
        return Err(syn::Error::new(
            name.span(),
            "a table needs at least one column",
        ));
    }
    let body;
    syn::braced!(body in input);
    let mut rows = Vec::new();
    let mut lets = Vec::new();
    while !body.is_empty() {
        if body.peek(Token![let]) {
            lets.push(parse_let(&body)?);
            continue;
        }
        if !body.peek(syn::token::Paren) {
            return Err(body.error("expected a row `(cell, …)` or `let NAME = EXPR;`"));
        }
        let span = body.span();
        let row;
        parenthesized!(row in body);
        let mut cells = Vec::new();
        while !row.is_empty() {
            cells.push(parse_expr(&row)?);
            if row.is_empty() {
                break;
            }
            row.parse::<Token![,]>()?;
        }
        rows.push(Row { span, cells });
        if body.peek(Token![,]) {
            body.parse::<Token![,]>()?;
        }
    }
    Ok(ItemKind::Table {
        name,
        columns,
        rows,
        lets,
    })
}

/// The byte offset of the first `(`, `[` or `{` that nests deeper than `MAX_DEPTH`,
/// skipping comments and string literals. It runs on the text before lexing, so that
/// deeply nested input is refused in one pass over its bytes, before proc-macro2 builds
/// a token tree (which costs over a hundred bytes of memory per byte of such input).
pub(crate) fn deep_delimiters(text: &str) -> Option<usize> {
    // Bytes, not characters: every byte this looks for is ASCII, and no byte of a
    // multi-byte character is.
    let b = text.as_bytes();
    let (mut depth, mut i) = (0usize, 0usize);
    while i < b.len() {
        match b[i] {
            b'(' | b'[' | b'{' => {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Some(i);
                }
            }
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            b'"' => {
                i += 1;
                while i < b.len() {
                    match b[i] {
                        b'\\' => i += 1,
                        b'"' => break,
                        _ => {}
                    }
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                i = text[i..].find('\n').map_or(b.len(), |n| i + n);
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                // Block comments nest, as the lexer reads them.
                i += 2;
                let mut open = 1usize;
                while open > 0 && i < b.len() {
                    match (b[i], b.get(i + 1)) {
                        (b'*', Some(b'/')) => {
                            open -= 1;
                            i += 2;
                        }
                        (b'/', Some(b'*')) => {
                            open += 1;
                            i += 2;
                        }
                        _ => i += 1,
                    }
                }
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    None
}

/// How deeply expressions may nest (parentheses, unary minus, powers, calls): deeper
/// input gets an error instead of exhausting the stack.
pub(crate) const MAX_DEPTH: usize = 128;

thread_local! {
    static DEPTH: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Counts one level of nesting while alive.
struct DepthGuard;

impl DepthGuard {
    fn enter(input: ParseStream) -> syn::Result<DepthGuard> {
        let depth = DEPTH.with(|d| {
            d.set(d.get() + 1);
            d.get()
        });
        let guard = DepthGuard;
        if depth > MAX_DEPTH {
            return Err(input.error(format!(
                "expression nested too deeply (more than {MAX_DEPTH} levels)"
            )));
        }
        Ok(guard)
    }
}

impl Drop for DepthGuard {
    fn drop(&mut self) {
        DEPTH.with(|d| d.set(d.get() - 1));
    }
}

/// Parses one expression with mathematical precedence.
pub(crate) fn parse_expr(input: ParseStream) -> syn::Result<ExprAst> {
    let _depth = DepthGuard::enter(input)?;
    let first = parse_term(input)?;
    let mut rest = Operands::new();
    loop {
        let op = match punct_at(input) {
            Some(('+', next)) if next != Some('=') => BinOp::Add,
            Some(('-', next)) if next != Some('=') => BinOp::Sub,
            _ => break,
        };
        let op_span = input.parse::<TokenTree>()?.span();
        rest.push((op, op_span, parse_term(input)?));
    }
    Ok(chain(first, rest))
}

/// The punctuation at the cursor and, if it is joined to the next one (`+=`), that one's
/// character: `Some(('+', None))` where `input.peek(Token![+]) && !input.peek(Token![+=])`
/// holds, in one look at the tokens instead of one per operator tried.
fn punct_at(input: ParseStream) -> Option<(char, Option<char>)> {
    let (p, rest) = input.cursor().punct()?;
    let joined = (p.spacing() == Spacing::Joint)
        .then(|| rest.punct().map(|(q, _)| q.as_char()))
        .flatten();
    Some((p.as_char(), joined))
}

/// The operators and operands after a chain's first operand, while it is parsed: most
/// chains have one or two (`k*x^2`), held inline.
type Operands = smallvec::SmallVec<[(BinOp, Span, ExprAst); 2]>;

fn chain(first: ExprAst, rest: Operands) -> ExprAst {
    if rest.is_empty() {
        first
    } else {
        // A Vec of exactly its length: a grown Vec of a product `k*x^2` holds four, and
        // the spare capacity was a quarter of a long model's memory.
        let mut rest = rest.into_vec();
        rest.shrink_to_fit();
        ExprAst::Chain {
            first: Box::new(first),
            rest,
        }
    }
}

fn parse_term(input: ParseStream) -> syn::Result<ExprAst> {
    let first = parse_unary(input)?;
    let mut rest = Operands::new();
    loop {
        let op = match punct_at(input) {
            Some(('*', _)) if input.peek2(Token![*]) => {
                return Err(input.error("`**` is not an operator here; write powers as `a^b`"));
            }
            Some(('*', next)) if next != Some('=') => BinOp::Mul,
            Some(('/', next)) if next != Some('=') => BinOp::Div,
            _ => break,
        };
        let op_span = input.parse::<TokenTree>()?.span();
        rest.push((op, op_span, parse_unary(input)?));
    }
    Ok(chain(first, rest))
}

fn parse_unary(input: ParseStream) -> syn::Result<ExprAst> {
    let _depth = DepthGuard::enter(input)?;
    let op = punct_at(input).map(|(c, _)| c);
    if op == Some('-') {
        let op = input.parse::<Token![-]>()?.span;
        let operand = parse_unary(input)?;
        return Ok(ExprAst::Neg {
            op,
            operand: Box::new(operand),
        });
    }
    if op == Some('+') {
        input.parse::<Token![+]>()?;
        return parse_unary(input);
    }
    parse_power(input)
}

fn parse_power(input: ParseStream) -> syn::Result<ExprAst> {
    let base = parse_atom(input)?;
    if matches!(punct_at(input), Some(('^', next)) if next != Some('=')) {
        let op_span = input.parse::<Token![^]>()?.span;
        let exp = parse_unary(input)?;
        return Ok(ExprAst::Binary {
            op: BinOp::Pow,
            op_span,
            lhs: Box::new(base),
            rhs: Box::new(exp),
        });
    }
    Ok(base)
}

fn parse_atom(input: ParseStream) -> syn::Result<ExprAst> {
    if input.peek(syn::token::Paren) {
        let content;
        parenthesized!(content in input);
        if content.is_empty() {
            return Err(content.error("expected an expression inside the parentheses"));
        }
        let e = parse_expr(&content)?;
        if !content.is_empty() {
            return Err(content.error("expected an operator or `)`"));
        }
        return Ok(e);
    }
    if let Some(name) = try_name(input)? {
        if input.peek(syn::token::Paren) {
            let content;
            let paren = parenthesized!(content in input);
            let mut args = Vec::new();
            while !content.is_empty() {
                args.push(parse_expr(&content)?);
                if content.is_empty() {
                    break;
                }
                if !content.peek(Token![,]) {
                    return Err(content.error("expected `,`, an operator or `)`"));
                }
                content.parse::<Token![,]>()?;
            }
            return Ok(ExprAst::Call {
                func: name,
                args,
                close: paren.span.close(),
            });
        }
        return Ok(ExprAst::Name(name));
    }
    let lit = input.step(|cursor| {
        Ok(match cursor.literal() {
            Some((lit, rest)) => (Some(lit), rest),
            None => (None, *cursor),
        })
    })?;
    if let Some(lit) = lit {
        let span = lit.span();
        let repr = lit.to_string();
        return Ok(ExprAst::Num {
            value: number(&repr, span)?,
            span,
        });
    }
    if input.is_empty() {
        return Err(input.error("expected an expression"));
    }
    let tt: TokenTree = input.fork().parse()?;
    let hint = match &tt {
        TokenTree::Group(g) if g.delimiter() == Delimiter::Bracket => ": use `(…)` for grouping",
        TokenTree::Group(g) if g.delimiter() == Delimiter::Brace => ": use `(…)` for grouping",
        _ => "",
    };
    Err(syn::Error::new(
        tt.span(),
        format!("expected a number, a name or `(`{hint}"),
    ))
}

/// The value of a number literal (`1370`, `0.7`, `16.03e3`, `1_000`).
fn number(repr: &str, span: proc_macro2::Span) -> syn::Result<Num> {
    let digits: std::borrow::Cow<str> = if repr.contains('_') {
        repr.replace('_', "").into()
    } else {
        repr.into()
    };
    if digits.starts_with(['"', '\'', 'b', 'c', 'r']) {
        return Err(syn::Error::new(span, "expected a number, a name or `(`"));
    }
    if let Ok(n) = digits.parse::<i64>() {
        return Ok(Num::int(n));
    }
    match digits.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(Num::float(x)),
        Ok(_) => Err(syn::Error::new(span, "number out of range")),
        Err(_) if digits.chars().all(|c| c.is_ascii_digit()) => {
            Err(syn::Error::new(span, "number out of range"))
        }
        Err(_) => Err(syn::Error::new(span, "numbers take no type suffix here")),
    }
}

/// Doc comment lines with the span of each (for `check`'s located warnings).
/// Doc comment lines with the span of each, for `check`'s located warnings; `None` for a
/// stripped comment's line, whose text `strip_line_docs` found safe.
type DocLines = Vec<(String, Option<Span>)>;

/// Outer doc comments, read straight off the tokens (`#[doc = "…"]`); anything else that
/// starts with `#` goes to the general attribute path (`#[allow(unused)]`, whose span is
/// returned, or the error).
fn outer_docs(
    input: ParseStream,
    stripped: &mut StrippedDocs,
) -> syn::Result<(DocLines, Option<Span>)> {
    let mut lines = Vec::new();
    loop {
        let fast = input.step(|cursor| {
            let Some((p, rest)) = cursor.punct() else {
                return Err(cursor.error(""));
            };
            if p.as_char() != '#' {
                return Err(cursor.error(""));
            }
            let Some((inner, _, after)) = rest.group(Delimiter::Bracket) else {
                return Err(cursor.error(""));
            };
            let Some((id, inner)) = inner.ident() else {
                return Err(cursor.error(""));
            };
            let Some((eq, inner)) = inner.punct() else {
                return Err(cursor.error(""));
            };
            let Some((lit, end)) = inner.literal() else {
                return Err(cursor.error(""));
            };
            if id != "doc" || eq.as_char() != '=' || !end.eof() {
                return Err(cursor.error(""));
            }
            Ok((lit, after))
        });
        match fast {
            Ok(lit) => {
                if let Some(text) = stripped.take(&lit) {
                    lines.push((doc_line(&text), None));
                    continue;
                }
                let Some(text) = unescape_string(&lit.to_string()) else {
                    return Err(syn::Error::new(lit.span(), "expected a doc comment"));
                };
                lines.push((doc_line(&text), Some(lit.span())));
            }
            Err(_) if input.peek(Token![#]) => {
                let mut allow_unused = None;
                let mut rest = Vec::new();
                for attr in input.call(Attribute::parse_outer)? {
                    if is_allow_unused(&attr) {
                        let (open, close) = (attr.pound_token.span, attr.bracket_token.span);
                        allow_unused = Some(open.join(close.close()).unwrap_or(open));
                    } else {
                        rest.push(attr);
                    }
                }
                lines.extend(docs(rest, stripped)?);
                return Ok((lines, allow_unused));
            }
            Err(_) => return Ok((lines, None)),
        }
    }
}

/// The value of a string literal's source (`"a\"b"`, `r"…"`, `r#"…"#`); `None` if it is
/// not a plain string literal.
fn unescape_string(repr: &str) -> Option<String> {
    if let Some(raw) = repr.strip_prefix('r') {
        let hashes = raw.len() - raw.trim_start_matches('#').len();
        let body = raw.get(hashes..raw.len().checked_sub(hashes)?)?;
        return Some(body.strip_prefix('"')?.strip_suffix('"')?.to_string());
    }
    let body = repr.strip_prefix('"')?.strip_suffix('"')?;
    let mut out = String::with_capacity(body.len());
    let mut chars = body.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match chars.next()? {
            'n' => out.push('\n'),
            't' => out.push('\t'),
            'r' => out.push('\r'),
            '0' => out.push('\0'),
            '\\' => out.push('\\'),
            '"' => out.push('"'),
            '\'' => out.push('\''),
            'x' => {
                let hex: String = chars.by_ref().take(2).collect();
                out.push(char::from(u8::from_str_radix(&hex, 16).ok()?));
            }
            'u' => {
                let rest: String = chars.by_ref().take_while(|c| *c != '}').collect();
                let code = u32::from_str_radix(rest.trim_start_matches('{'), 16).ok()?;
                out.push(char::from_u32(code)?);
            }
            '\n' => {
                // Line continuation: skip the newline and leading white space.
                let rest: String = chars.collect();
                out.push_str(&unescape_string(&format!("\"{}\"", rest.trim_start()))?);
                return Some(out);
            }
            _ => return None,
        }
    }
    Some(out)
}

/// A unit's text as written, without spaces (`N*m/rad`, `N/m^(n+1)`).
fn unit_text(e: &ExprAst, out: &mut String) {
    fn prec(e: &ExprAst) -> u8 {
        match e {
            ExprAst::Chain { rest, .. } if matches!(rest[0].0, BinOp::Add | BinOp::Sub) => 1,
            ExprAst::Chain { .. } | ExprAst::Neg { .. } => 2,
            ExprAst::Binary { op: BinOp::Pow, .. } => 3,
            _ => 4,
        }
    }
    let wrapped = |e: &ExprAst, min: u8, out: &mut String| {
        if prec(e) < min {
            out.push('(');
            unit_text(e, out);
            out.push(')');
        } else {
            unit_text(e, out);
        }
    };
    match e {
        ExprAst::Num { value, .. } => out.push_str(&value.to_string()),
        ExprAst::Name(id) => out.push_str(id.as_str()),
        ExprAst::Neg { operand, .. } => {
            out.push('-');
            wrapped(operand, 3, out);
        }
        ExprAst::Chain { first, rest } => {
            let min = if matches!(rest[0].0, BinOp::Add | BinOp::Sub) {
                2
            } else {
                3
            };
            wrapped(first, min - 1, out);
            for (op, _, e) in rest {
                out.push(match op {
                    BinOp::Add => '+',
                    BinOp::Sub => '-',
                    BinOp::Mul => '*',
                    BinOp::Div => '/',
                    BinOp::Pow => '^',
                });
                wrapped(e, min, out);
            }
        }
        ExprAst::Binary { op, lhs, rhs, .. } => {
            let (sym, l, r) = match op {
                BinOp::Add => ('+', 1, 2),
                BinOp::Sub => ('-', 1, 2),
                BinOp::Mul => ('*', 2, 3),
                BinOp::Div => ('/', 2, 3),
                BinOp::Pow => ('^', 4, 3),
            };
            wrapped(lhs, l, out);
            out.push(sym);
            wrapped(rhs, r, out);
        }
        ExprAst::Call { func, args, .. } => {
            out.push_str(func.as_str());
            out.push('(');
            for (i, a) in args.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                unit_text(a, out);
            }
            out.push(')');
        }
    }
}

/// A doc comment's text without the one space after `///` and the trailing blanks.
fn doc_line(text: &str) -> String {
    text.strip_prefix(' ')
        .unwrap_or(text)
        .trim_end()
        .to_string()
}

/// The text of doc lines; each line holding a character that symdyn's outputs drop
/// ([`crate::embed::is_unsafe`]) is noted in `unsafe_doc` with its span, for `check`'s
/// warning.
fn checked(lines: DocLines, unsafe_doc: &mut Vec<(Span, char)>) -> Vec<String> {
    lines
        .into_iter()
        .map(|(text, span)| {
            if let Some(span) = span
                && let Some((_, c)) = crate::embed::first_unsafe(&text)
            {
                unsafe_doc.push((span, c));
            }
            text
        })
        .collect()
}

/// Whether an attribute is exactly `#[allow(unused)]`.
fn is_allow_unused(attr: &Attribute) -> bool {
    let Meta::List(list) = &attr.meta else {
        return false;
    };
    let args: Vec<TokenTree> = list.tokens.clone().into_iter().collect();
    list.path.is_ident("allow")
        && matches!(list.delimiter, syn::MacroDelimiter::Paren(_))
        && matches!(args.as_slice(), [TokenTree::Ident(id)] if id == "unused")
}

/// Doc comment lines from `#[doc = "…"]` attributes; any other attribute is an error.
fn docs(attrs: Vec<Attribute>, stripped: &mut StrippedDocs) -> syn::Result<DocLines> {
    let mut lines = Vec::new();
    for attr in attrs {
        if let Meta::NameValue(nv) = &attr.meta
            && nv.path.is_ident("doc")
            && let SynExpr::Lit(syn::ExprLit {
                lit: Lit::Str(s), ..
            }) = &nv.value
        {
            lines.push(match stripped.take(&s.token()) {
                Some(text) => (doc_line(&text), None),
                None => (doc_line(&s.value()), Some(s.span())),
            });
            continue;
        }
        return Err(syn::Error::new_spanned(
            &attr,
            "only doc comments (`///`, `//!`) are allowed here",
        ));
    }
    Ok(lines)
}
