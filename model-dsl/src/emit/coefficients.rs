//! The precomputed part of the generated `Model`: the coefficient slots `c{k}` the hot
//! functions multiply by (the plan's fields, signed and laid out in pairs:
//! [`Slot`]), and the LDLᵀ factors of the coupled rows of M,
//!
//! ```text
//! d_j  = m_jj − Σ_{k<j} l_jk² d_k
//! l_ij = (m_ij − Σ_{k<j} l_ik l_jk d_k) / d_j      (i > j, over L's structural pattern)
//! ```
//!
//! stored as `dinv_j = 1/d_j` and `l_i_j`, all computed once in `Model::new` with common
//! subexpressions shared; and the pivots `try_new` checks (M positive definite iff every
//! pivot is in (0, ∞)).

use super::ExprCx;
use super::doc::doc;
use super::expr::{float_lit, signed_lit};
use super::plan::{Plan, Slot};
use crate::expr::Expr;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// The fields of `Model` and the body of `Model::new`.
pub(super) struct Coefficients {
    /// Field declarations (with docs).
    pub fields: Vec<TokenStream>,
    /// Statements of `Model::new` that bind every field.
    pub stmts: Vec<TokenStream>,
    /// The fields' initializers, to build the struct (`c0: f3`, `dinv_1`).
    pub inits: Vec<TokenStream>,
    /// How many fields are coefficient slots `c{k}` (the rest are LDLᵀ factors).
    pub n_coefficients: usize,
    /// Whether any field reads a parameter (else `Model::new` ignores its argument).
    pub reads_params: bool,
}

impl Coefficients {
    pub(super) fn new(plan: &Plan, mut cx: ExprCx) -> Coefficients {
        let mass = &plan.der.lin.mass;
        let coupled = plan.coupled_rows();
        let mut shared: Vec<Expr> = plan.fields.iter().map(|f| f.value.clone()).collect();
        for &i in &coupled {
            for &j in coupled.iter().filter(|&&j| j <= i) {
                shared.push(mass.numeric(i, j));
            }
        }
        let mut reads_params = false;
        for e in &shared {
            e.for_each_symbol(&mut |_| reads_params = true);
        }
        let mut out = Coefficients {
            stmts: cx.share(&shared, "t"),
            fields: Vec::new(),
            inits: Vec::new(),
            n_coefficients: plan.slots.len(),
            reads_params,
        };
        for (k, field) in plan.fields.iter().enumerate() {
            let name = format_ident!("f{k}");
            let v = cx.tokens(&field.value);
            out.stmts.push(quote!(let #name = #v;));
        }
        for (k, slot) in plan.slots.iter().enumerate() {
            let name = format_ident!("c{k}");
            let (shown, v) = match *slot {
                Slot::Zero => (
                    "`0`: pads the shorter row of a pair".to_owned(),
                    float_lit(0.0),
                ),
                Slot::Lit(bits) => {
                    let x = f64::from_bits(bits);
                    (format!("`{x:?}`"), signed_lit(x))
                }
                Slot::Field { field, neg } => {
                    let f = format_ident!("f{field}");
                    let shown = &plan.fields[field].shown;
                    if neg {
                        (format!("`-({shown})`"), quote!(-#f))
                    } else {
                        (format!("`{shown}`"), quote!(#f))
                    }
                }
            };
            let d = doc(&shown);
            out.fields.push(quote!(#d #name: Scalar,));
            out.inits.push(quote!(#name: #v));
        }
        for &j in &coupled {
            out.ldl_column(plan, &cx, j);
        }
        out
    }

    /// `d_j` (stored as `dinv_j`) and the column `l_i_j` of L.
    fn ldl_column(&mut self, plan: &Plan, cx: &ExprCx, j: usize) {
        let mass = &plan.der.lin.mass;
        let coupled = plan.coupled_rows();
        let mjj = cx.tokens(&mass.numeric(j, j));
        let mut t = quote!(#mjj);
        for &k in coupled.iter().filter(|&&k| k < j && plan.lpat[j][k]) {
            let (l, d) = (format_ident!("l_{j}_{k}"), format_ident!("d_{k}"));
            t.extend(quote!(- #l * #l * #d));
        }
        let (d, dinv) = (format_ident!("d_{j}"), format_ident!("dinv_{j}"));
        let one = float_lit(1.0);
        self.stmts.push(quote!(let #d = #t; let #dinv = #one / #d;));
        self.fields.push(quote!(#dinv: Scalar,));
        self.inits.push(quote!(#dinv));
        for &i in coupled.iter().filter(|&&i| i > j && plan.lpat[i][j]) {
            let mij = mass.numeric(i, j);
            let mut t = if mij.is_zero() {
                float_lit(0.0)
            } else {
                cx.tokens(&mij)
            };
            for &k in coupled
                .iter()
                .filter(|&&k| k < j && plan.lpat[i][k] && plan.lpat[j][k])
            {
                let (lik, ljk, dk) = (
                    format_ident!("l_{i}_{k}"),
                    format_ident!("l_{j}_{k}"),
                    format_ident!("d_{k}"),
                );
                t.extend(quote!(- #lik * #ljk * #dk));
            }
            let l = format_ident!("l_{i}_{j}");
            self.stmts.push(quote!(let #l = (#t) * #dinv;));
            self.fields.push(quote!(#l: Scalar,));
            self.inits.push(quote!(#l));
        }
    }
}

/// The body of `try_new`: M is positive definite iff every pivot is in (0, ∞): the
/// diagonal entry for an uncoupled row, `1/d_i` of the factorization for a coupled one.
pub(super) fn try_new_body(plan: &Plan, support: &TokenStream) -> TokenStream {
    let pivots = (0..plan.n).map(|i| {
        if plan.coupled[i] {
            let d = format_ident!("dinv_{i}");
            quote!(model.#d)
        } else {
            let il = Literal::usize_unsuffixed(i);
            quote!(mass[#il][#il])
        }
    });
    let mass = if plan.coupled.iter().all(|c| *c) {
        quote!()
    } else {
        quote!(let mass = mass(p);)
    };
    quote! {
        let model = Model::new(p);
        #mass
        let pivots: [Scalar; N_COORDINATES] = [#(#pivots),*];
        match #support::first_bad_pivot(&pivots) {
            Some(coordinate) => Err(MassNotPositiveDefinite { coordinate }),
            None => Ok(model),
        }
    }
}
