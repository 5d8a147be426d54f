//! Parser: `proc_macro2` tokens → [`ModelAst`]. The same parser serves the CLI (a file's
//! text, lexed by `proc_macro2`'s own lexer) and the proc-macro (compiler tokens).
//!
//! Grammar (`;` ends every item):
//!
//! ```text
//! model    := inner-doc* item*
//! item     := outer-doc* ( "model" NAME
//!           | "param" NAME "=" expr unit?        | "coord" NAME unit?
//!           | "input" NAME unit?                  | "force" NAME unit? ("on" NAME)?
//!           | "table" NAME "(" NAME,* ")" "{" ( "(" expr,* ")" ","? | let )* "}"
//!           | let | ("T" | "V" | "D") ("=" | "+=") expr
//!           | "Q" "[" NAME "]" ("=" | "+=") expr ) ";"
//! let      := "let" NAME "=" expr ";"
//! unit     := "[" expr "]"
//! expr     := term (("+" | "-") term)*
//! term     := unary (("*" | "/") unary)*
//! unary    := ("-" | "+") unary | power
//! power    := atom ("^" unary)?                   (right associative)
//! atom     := NUMBER | NAME | NAME "(" expr,* ")" | "(" expr ")"
//! ```

use super::ast::*;
use crate::expr::Num;
use proc_macro2::{Delimiter, Ident, TokenStream, TokenTree};
use syn::parse::{Parse, ParseStream, Parser};
use syn::{Attribute, Expr as SynExpr, Lit, Meta, Token, bracketed, parenthesized};

/// Parses a token stream into the syntax tree.
pub fn parse_tokens(tokens: TokenStream) -> syn::Result<ModelAst> {
    Parser::parse2(ModelAst::parse, tokens)
}

impl Parse for ModelAst {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let doc = docs(input.call(Attribute::parse_inner)?)?;
        let mut name = None;
        let mut items = Vec::new();
        while !input.is_empty() {
            let doc = docs(input.call(Attribute::parse_outer)?)?;
            if input.is_empty() {
                return Err(input.error("expected an item after the doc comment"));
            }
            if input.peek(Token![let]) {
                items.push(Item {
                    doc,
                    kind: ItemKind::Let(parse_let(input)?),
                });
                continue;
            }
            let keyword: Ident = input.parse().map_err(|e| {
                syn::Error::new(
                    e.span(),
                    "expected an item: `param`, `coord`, `input`, `force`, `table`, `let`, `T`, `V`, `D` or `Q[…]`",
                )
            })?;
            let kind = match keyword.to_string().as_str() {
                "model" => {
                    if name.is_some() {
                        return Err(syn::Error::new(keyword.span(), "duplicate `model` name"));
                    }
                    name = Some(input.parse()?);
                    input.parse::<Token![;]>()?;
                    continue;
                }
                "param" => {
                    let name = input.parse()?;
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
                    name: input.parse()?,
                    unit: parse_unit(input)?,
                },
                "input" => ItemKind::Input {
                    name: input.parse()?,
                    unit: parse_unit(input)?,
                },
                "force" => {
                    let name = input.parse()?;
                    let unit = parse_unit(input)?;
                    let on = if input.peek(syn::Ident) && input.fork().parse::<Ident>()? == "on" {
                        input.parse::<Ident>()?;
                        Some(input.parse()?)
                    } else {
                        None
                    };
                    ItemKind::Force { name, unit, on }
                }
                "table" => parse_table(input)?,
                "T" | "V" | "D" => {
                    let which = match keyword.to_string().as_str() {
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
                    let coord = content.parse()?;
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
                other => {
                    return Err(syn::Error::new(
                        keyword.span(),
                        format!(
                            "unknown item `{other}`; expected `param`, `coord`, `input`, `force`, `table`, `let`, `T`, `V`, `D` or `Q[…]`"
                        ),
                    ));
                }
            };
            let needs_semicolon = !matches!(kind, ItemKind::Table { .. });
            if needs_semicolon {
                expect_semicolon(input)?;
            }
            items.push(Item { doc, kind });
        }
        Ok(ModelAst { doc, name, items })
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
    let name = input.parse()?;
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
    let tokens: TokenStream = content.fork().parse()?;
    let text: String = tokens
        .to_string()
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    if content.is_empty() {
        return Err(content.error("expected a unit, e.g. `[kg*m^2]`, or `[1]` for none"));
    }
    let expr = parse_expr(&content)?;
    if !content.is_empty() {
        return Err(content.error("unexpected token in unit"));
    }
    Ok(Some(Unit { text, expr }))
}

fn parse_table(input: ParseStream) -> syn::Result<ItemKind> {
    let name: Ident = input.parse()?;
    let cols;
    parenthesized!(cols in input);
    let columns: Vec<Ident> = cols
        .parse_terminated(Ident::parse, Token![,])?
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

/// Parses one expression with mathematical precedence.
pub fn parse_expr(input: ParseStream) -> syn::Result<ExprAst> {
    let mut lhs = parse_term(input)?;
    loop {
        let op = if input.peek(Token![+]) && !input.peek(Token![+=]) {
            BinOp::Add
        } else if input.peek(Token![-]) && !input.peek(Token![-=]) {
            BinOp::Sub
        } else {
            return Ok(lhs);
        };
        let op_span = input.parse::<TokenTree>()?.span();
        let rhs = parse_term(input)?;
        lhs = ExprAst::Binary {
            op,
            op_span,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
        };
    }
}

fn parse_term(input: ParseStream) -> syn::Result<ExprAst> {
    let mut lhs = parse_unary(input)?;
    loop {
        if input.peek(Token![*]) && input.peek2(Token![*]) {
            return Err(input.error("`**` is not an operator here; write powers as `a^b`"));
        }
        let op = if input.peek(Token![*]) && !input.peek(Token![*=]) {
            BinOp::Mul
        } else if input.peek(Token![/]) && !input.peek(Token![/=]) {
            BinOp::Div
        } else {
            return Ok(lhs);
        };
        let op_span = input.parse::<TokenTree>()?.span();
        let rhs = parse_unary(input)?;
        lhs = ExprAst::Binary {
            op,
            op_span,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
        };
    }
}

fn parse_unary(input: ParseStream) -> syn::Result<ExprAst> {
    if input.peek(Token![-]) {
        let op = input.parse::<Token![-]>()?.span;
        let operand = parse_unary(input)?;
        return Ok(ExprAst::Neg {
            op,
            operand: Box::new(operand),
        });
    }
    if input.peek(Token![+]) {
        input.parse::<Token![+]>()?;
        return parse_unary(input);
    }
    parse_power(input)
}

fn parse_power(input: ParseStream) -> syn::Result<ExprAst> {
    let base = parse_atom(input)?;
    if input.peek(Token![^]) && !input.peek(Token![^=]) {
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
    if input.peek(syn::Ident) {
        let name: Ident = input.parse()?;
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
    if input.peek(syn::Lit) {
        let lit: Lit = input.parse()?;
        let span = lit.span();
        let value = match &lit {
            Lit::Int(i) if i.suffix().is_empty() => match i.base10_digits().parse::<i64>() {
                Ok(n) => Num::int(n),
                Err(_) => Num::Float(i.base10_digits().parse::<f64>().unwrap_or(f64::INFINITY)),
            },
            Lit::Float(f) if f.suffix().is_empty() => match f.base10_digits().parse::<f64>() {
                Ok(x) if x.is_finite() => Num::Float(x),
                _ => return Err(syn::Error::new(span, "number out of range")),
            },
            Lit::Int(_) | Lit::Float(_) => {
                return Err(syn::Error::new(span, "numbers take no type suffix here"));
            }
            _ => return Err(syn::Error::new(span, "expected a number, a name or `(`")),
        };
        return Ok(ExprAst::Num { value, span });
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

/// Doc comment lines from `#[doc = "…"]` attributes; any other attribute is an error.
fn docs(attrs: Vec<Attribute>) -> syn::Result<Vec<String>> {
    let mut lines = Vec::new();
    for attr in attrs {
        if let Meta::NameValue(nv) = &attr.meta {
            if nv.path.is_ident("doc") {
                if let SynExpr::Lit(syn::ExprLit {
                    lit: Lit::Str(s), ..
                }) = &nv.value
                {
                    let text = s.value();
                    lines.push(
                        text.strip_prefix(' ')
                            .unwrap_or(&text)
                            .trim_end()
                            .to_string(),
                    );
                    continue;
                }
            }
        }
        return Err(syn::Error::new_spanned(
            &attr,
            "only doc comments (`///`, `//!`) are allowed here",
        ));
    }
    Ok(lines)
}
