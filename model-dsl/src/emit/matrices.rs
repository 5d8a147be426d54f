//! The matrix functions of the generated module, one per row of the table of the
//! linearization's matrices ([`MATRICES`]: `mass`, `damping`, `stiffness`,
//! `input_stiffness`, `input_damping`, `input_mass` only with base motion, `static_load`): each matrix as a fixed-size array
//! at the parameters, its structural nonzeros only, common subexpressions shared. Their
//! names and the definitions in their docs come from the table, which states the formulas
//! `linearize.rs` implements.

use super::ExprCx;
use super::doc::doc;
use super::expr::float_lit;
use crate::derivation::Derivation;
use crate::expr::Expr;
use crate::matrices::{MatrixSpec, Space};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// All matrix functions, in the table's order.
pub(super) fn matrix_functions<'a>(der: &Derivation, cx: &dyn Fn() -> ExprCx<'a>) -> TokenStream {
    der.lin
        .shown()
        .map(|spec| matrix_fn(der, spec, cx()))
        .collect()
}

/// The constant naming the size of a space (`None` for a single column).
fn size(space: Space) -> Option<TokenStream> {
    match space {
        Space::Coordinates => Some(quote!(N_COORDINATES)),
        Space::Inputs => Some(quote!(N_INPUTS)),
        Space::One => None,
    }
}

/// The constant naming a space's names, for the docs.
fn names(space: Space) -> &'static str {
    match space {
        Space::Coordinates => "[`COORDINATES`]",
        Space::Inputs => "[`INPUTS`]",
        Space::One => "",
    }
}

/// `Mass matrix M = ∂²T/∂q̇∂q̇ at the operating point; rows and columns in
/// [`COORDINATES`] order (8 structural nonzeros).`
fn doc_text(spec: &MatrixSpec, nonzeros: usize) -> String {
    let note = spec.note.map(|n| format!(" ({n})")).unwrap_or_default();
    let order = if spec.is_vector() {
        format!("entries in {} order", names(spec.rows))
    } else if spec.rows == spec.cols {
        format!("rows and columns in {} order", names(spec.rows))
    } else {
        format!(
            "rows in {} order, columns in {} order",
            names(spec.rows),
            names(spec.cols)
        )
    };
    format!(
        "{} {} at the operating point{note}; {order} ({nonzeros} structural nonzeros).",
        spec.title,
        spec.definition()
    )
}

fn matrix_fn(der: &Derivation, spec: &MatrixSpec, mut cx: ExprCx) -> TokenStream {
    let entries: Vec<(usize, usize, Expr)> = der
        .lin
        .matrix(spec.kind)
        .nonzeros()
        .map(|(i, j, _)| (i, j, der.lin.matrix(spec.kind).numeric(i, j)))
        .collect();
    let exprs: Vec<Expr> = entries.iter().map(|e| e.2.clone()).collect();
    let lets = cx.share(&exprs, "t");
    let cols = size(spec.cols);
    let sets = entries.iter().map(|(i, j, e)| {
        let v = cx.tokens(e);
        let i = Literal::usize_unsuffixed(*i);
        let j = Literal::usize_unsuffixed(*j);
        match cols {
            Some(_) => quote!(out[#i][#j] = #v;),
            None => quote!(out[#i] = #v;),
        }
    });
    let zero = float_lit(0.0);
    let rows = size(spec.rows);
    let (ty, init) = match &cols {
        Some(cols) => (
            quote!([[Scalar; #cols]; #rows]),
            quote!([[#zero; #cols]; #rows]),
        ),
        None => (quote!([Scalar; #rows]), quote!([#zero; #rows])),
    };
    let mutability = if entries.is_empty() {
        quote!()
    } else {
        quote!(mut)
    };
    let name = format_ident!("{}", spec.function);
    let d = doc(&doc_text(spec, entries.len()));
    quote! {
        #d
        #[must_use]
        pub fn #name(p: &Params) -> #ty {
            #(#lets)*
            let #mutability out = #init;
            #(#sets)*
            out
        }
    }
}
