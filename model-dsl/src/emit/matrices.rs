//! The matrix functions of the generated module (`mass`, `damping`, `stiffness`,
//! `input_stiffness`, `input_damping`, `static_load`): each matrix of the linearization
//! as a fixed-size array at the parameters, its structural nonzeros only, common
//! subexpressions shared.

use super::ExprCx;
use super::doc::doc;
use super::expr::float_lit;
use crate::derivation::Derivation;
use crate::derive::SymMatrix;
use crate::expr::Expr;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// The space of a matrix's columns.
#[derive(Clone, Copy)]
enum Cols {
    Coordinates,
    Inputs,
}

/// One generated matrix function: its name, its doc's title and the matrix.
struct MatrixFn<'a> {
    name: &'static str,
    title: &'static str,
    cols: Cols,
    matrix: &'a SymMatrix,
}

/// All matrix functions.
pub(super) fn matrix_functions<'a>(der: &Derivation, cx: &dyn Fn() -> ExprCx<'a>) -> TokenStream {
    let lin = &der.lin;
    let fns = [
        MatrixFn {
            name: "mass",
            title: "Mass matrix M = ∂²T/∂q̇∂q̇",
            cols: Cols::Coordinates,
            matrix: &lin.mass,
        },
        MatrixFn {
            name: "damping",
            title: "Damping matrix C = ∂²D/∂q̇∂q̇",
            cols: Cols::Coordinates,
            matrix: &lin.damping,
        },
        MatrixFn {
            name: "stiffness",
            title: "Stiffness matrix K = ∂²V/∂q∂q",
            cols: Cols::Coordinates,
            matrix: &lin.stiffness,
        },
        MatrixFn {
            name: "input_stiffness",
            title: "Input stiffness E0 = −∂²V/∂q∂u + ∂Q/∂u, columns in [`INPUTS`] order",
            cols: Cols::Inputs,
            matrix: &lin.input_stiffness,
        },
        MatrixFn {
            name: "input_damping",
            title: "Input damping E1 = −∂²D/∂q̇∂u̇ (multiplies u̇), columns in [`INPUTS`] order",
            cols: Cols::Inputs,
            matrix: &lin.input_damping,
        },
    ];
    let mut out: TokenStream = fns.iter().map(|f| matrix_fn(f, cx())).collect();
    out.extend(static_load_fn(&lin.static_load, cx()));
    out
}

fn matrix_fn(f: &MatrixFn, mut cx: ExprCx) -> TokenStream {
    let entries: Vec<(usize, usize, Expr)> = f
        .matrix
        .nonzeros()
        .map(|(i, j, e)| (i, j, e.factor()))
        .collect();
    let exprs: Vec<Expr> = entries.iter().map(|e| e.2.clone()).collect();
    let lets = cx.share(&exprs, "t");
    let sets = entries.iter().map(|(i, j, e)| {
        let v = cx.tokens(e);
        let (i, j) = (Literal::usize_unsuffixed(*i), Literal::usize_unsuffixed(*j));
        quote!(out[#i][#j] = #v;)
    });
    let name = format_ident!("{}", f.name);
    let d = doc(&format!(
        "{}, rows in [`COORDINATES`] order ({} structural nonzeros).",
        f.title,
        entries.len()
    ));
    let cols = match f.cols {
        Cols::Coordinates => quote!(N_COORDINATES),
        Cols::Inputs => quote!(N_INPUTS),
    };
    let zero = float_lit(0.0);
    let mutability = if entries.is_empty() {
        quote!()
    } else {
        quote!(mut)
    };
    quote! {
        #d
        #[must_use]
        pub fn #name(p: &Params) -> [[Scalar; #cols]; N_COORDINATES] {
            #(#lets)*
            let #mutability out = [[#zero; #cols]; N_COORDINATES];
            #(#sets)*
            out
        }
    }
}

fn static_load_fn(load: &[Expr], mut cx: ExprCx) -> TokenStream {
    let entries: Vec<(usize, Expr)> = load
        .iter()
        .enumerate()
        .filter(|(_, e)| !e.is_zero())
        .map(|(i, e)| (i, e.factor()))
        .collect();
    let exprs: Vec<Expr> = entries.iter().map(|e| e.1.clone()).collect();
    let lets = cx.share(&exprs, "t");
    let sets = entries.iter().map(|(i, e)| {
        let v = cx.tokens(e);
        let i = Literal::usize_unsuffixed(*i);
        quote!(out[#i] = #v;)
    });
    let zero = float_lit(0.0);
    let mutability = if entries.is_empty() {
        quote!()
    } else {
        quote!(mut)
    };
    quote! {
        /// Static generalized load G = ∂V/∂q at the operating point (gravity, preloads;
        /// not part of K), in [`COORDINATES`] order.
        #[must_use]
        pub fn static_load(p: &Params) -> [Scalar; N_COORDINATES] {
            #(#lets)*
            let #mutability out = [#zero; N_COORDINATES];
            #(#sets)*
            out
        }
    }
}
