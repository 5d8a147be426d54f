//! The static equilibrium's items for code that solves q* again when a parameter changes
//! (the FMU's shim): the whole model's static load G and stiffness K = ∂G/∂q* at the
//! shifted point, before any `--freeze`
//! ([`OperatingPoint`](crate::derivation::OperatingPoint)), as functions of the
//! generated `Params`, whose fields `<coordinate>_eq` hold q*. The module that `emit`
//! prints does not carry them: its `_eq` fields are the q* found at the values it was
//! generated at, and stay so when another field changes.

use super::doc::doc;
use super::expr::float_lit;
use super::names::ParamNames;
use super::{ExprCx, Options};
use crate::derivation::Derivation;
use crate::diagnostic::Error;
use crate::matrices::ExprMatrix;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// Items for a module beside the generated one (`use super::model::{Params, Scalar}`
/// before them): `N`, `COORDINATES` (the whole model's), `PARAMETERS` (the `Params`
/// fields holding q*, by name), `static_load(p)` and `stiffness(p)`. Without an
/// operating point, `N` is 0 and the functions return empty arrays.
pub fn equilibrium_items(der: &Derivation, opts: &Options) -> Result<TokenStream, Error> {
    let names = ParamNames::new(der)?;
    let libm = opts.runtime.libm();
    let read = |name: &str| names.read(name);
    let cx = || ExprCx::new(opts.scalar, &libm, &read);
    let (coordinates, parameters, load, stiffness) = match &der.operating_point {
        Some(p) => (
            p.coordinates.iter().map(|c| c.0.as_str()).collect(),
            p.parameters.iter().map(String::as_str).collect(),
            function(&p.static_load, true, cx()),
            function(&p.stiffness, false, cx()),
        ),
        None => {
            let empty = ExprMatrix::zeros(0, 0);
            (
                Vec::new(),
                Vec::new(),
                function(&empty, true, cx()),
                function(&empty, false, cx()),
            )
        }
    };
    let n = Literal::usize_unsuffixed(coordinates.len());
    let load_doc = doc(
        "The whole model's static load G (`∂V/∂q − Q` at q = q*, inputs at zero) at the \
         parameters `p`, whose fields named in [`PARAMETERS`] hold q*: zero at the static \
         equilibrium.",
    );
    let stiffness_doc =
        doc("The whole model's stiffness K = ∂G/∂q* at the parameters `p` (Newton's Jacobian).");
    Ok(quote! {
        /// Coordinates of the whole model (before any `--freeze`).
        pub const N: usize = #n;
        /// The whole model's coordinates, in model order.
        pub const COORDINATES: [&str; N] = [#(#coordinates),*];
        /// The parameter holding each coordinate's q*, in the same order.
        pub const PARAMETERS: [&str; N] = [#(#parameters),*];
        #load_doc
        #[must_use]
        pub fn static_load(p: &Params) -> [Scalar; N] {
            #load
        }
        #stiffness_doc
        #[must_use]
        pub fn stiffness(p: &Params) -> [[Scalar; N]; N] {
            #stiffness
        }
    })
}

/// The body of a function returning `mat` (a vector if `vector`), common subexpressions
/// shared.
fn function(mat: &ExprMatrix, vector: bool, mut cx: ExprCx) -> TokenStream {
    let entries: Vec<(usize, usize, crate::expr::Expr)> = mat
        .nonzeros()
        .map(|(i, j, _)| (i, j, mat.numeric(i, j)))
        .collect();
    let exprs: Vec<_> = entries.iter().map(|e| e.2.clone()).collect();
    let lets = cx.share(&exprs, "t");
    let sets = entries.iter().map(|(i, j, e)| {
        let v = cx.tokens(e);
        let i = Literal::usize_unsuffixed(*i);
        let j = Literal::usize_unsuffixed(*j);
        if vector {
            quote!(out[#i] = #v;)
        } else {
            quote!(out[#i][#j] = #v;)
        }
    });
    let zero = float_lit(0.0);
    let init = if vector {
        quote!([#zero; N])
    } else {
        quote!([[#zero; N]; N])
    };
    let mutability = if entries.is_empty() {
        quote!()
    } else {
        quote!(mut)
    };
    let unused = if entries.is_empty() {
        quote!(let _ = p;)
    } else {
        quote!()
    };
    quote! {
        #unused
        #(#lets)*
        let #mutability out = #init;
        #(#sets)*
        out
    }
}
