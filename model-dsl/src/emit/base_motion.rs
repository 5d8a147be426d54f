//! The hot functions and the state-space items of a model with base motion (E2 ≠ 0, the
//! kinetic energy holds an input's rate). The state is x = [q − P u ; q̇ − P u̇ − F u]
//! with P = M⁻¹E2, F = M⁻¹(E1 − C P) ([`crate::numeric`]); with p = P u, w = F u:
//!
//! ```text
//! M p = E2 u,   M w = E1 u − C p                 (solved as the plan solves M w = E1 u)
//! q = x₁ + p,   v = x₂ + w                       (v = q̇ − P u̇)
//! rhs:     ẋ₁ = v,   M ẋ₂ = E0 u − C v − K q     (no u̇, no ü)
//! output:  y = [q ; v + P u̇]                     (M (P u̇) = E2 u̇: the D₁ u̇ feedthrough)
//! accelerations:  q̈ = M⁻¹(E0 u + E1 u̇ + E2 ü − C q̇ − K q)
//! ```
//!
//! Check: M ẋ₂ = M q̈ − E2 ü − (E1 − C P) u̇ = E0 u − C (q̇ − P u̇) − K q. Hence `output`
//! takes the input rates `ud` and `accelerations` the input accelerations `udd`, for these
//! models only; a model without base motion never reaches this module, so its code is
//! as before token for token.

use super::body::Body;
use super::hot::{Hot, HotFn};
use super::plan::{Group, Plan, Term, Var};
use crate::Derivation;
use crate::matrices::MatrixKind::{self, C, E0, E1, E2, K};
use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

/// The three hot functions of a base-motion model.
pub(super) fn hot(plan: &mut Plan) -> Hot {
    Hot {
        rhs: rhs(plan),
        output: output(plan),
        accelerations: accelerations(plan),
    }
}

/// A matrix of a right-hand side, the variable its columns multiply, and whether negated.
type Part = (MatrixKind, fn(usize) -> Var, bool);

/// The terms of row `i` of several matrices, each `(matrix, variable, negated)`.
fn terms(plan: &Plan, i: usize, parts: &[Part]) -> Vec<Term> {
    let mut t = Vec::new();
    for &(kind, var, neg) in parts {
        t.extend(Plan::entries(plan.der.lin.matrix(kind), i, var, neg));
    }
    t
}

/// The grouped rows of `M out = Σ ± matrix · variable`.
fn rows(plan: &mut Plan, parts: &[Part]) -> Vec<Vec<Group>> {
    (0..plan.n)
        .map(|i| {
            let t = terms(plan, i, parts);
            plan.row(i, t)
        })
        .collect()
}

/// Binds `bind(i) = base(i) + (M⁻¹ rhs)_i` for the rows in `keep`: coupled rows through
/// the LDLᵀ solve (right-hand sides `{tag}e_{i}`), uncoupled ones with M⁻¹ folded into
/// their coefficients. A coupled row not kept is solved all the same (the others need
/// it) and its value dropped (`let _ = …;`, no warning).
fn solved(
    plan: &mut Plan,
    body: &mut Body,
    rows: &[Vec<Group>],
    keep: &[bool],
    base: impl Fn(usize) -> Option<Var>,
    bind: impl Fn(usize) -> Ident,
    tag: &str,
) {
    let e = |i: usize| format_ident!("{tag}e_{i}");
    let m = |i: usize| match base(i) {
        Some(_) => format_ident!("{tag}m_{i}"),
        None => bind(i),
    };
    for (i, row) in rows.iter().enumerate() {
        if plan.coupled[i] {
            let t = body.sum(plan, None, row);
            let name = e(i);
            body.stmts.push(quote!(let #name = #t;));
        }
    }
    if plan.coupled.iter().any(|c| *c) {
        body.solve(plan, e, m, tag);
    }
    for (i, row) in rows.iter().enumerate() {
        let name = bind(i);
        if !keep[i] {
            if plan.coupled[i] {
                let mi = m(i);
                body.stmts.push(quote!(let _ = #mi;));
            }
            continue;
        }
        let t = match (plan.coupled[i], base(i)) {
            (true, None) => continue,
            (true, Some(b)) => {
                let (b, mi) = (body.read(b), m(i));
                body.cost.add += 1;
                quote!(#b + #mi)
            }
            (false, b) => body.sum(plan, b, row),
        };
        body.stmts.push(quote!(let #name = #t;));
    }
}

/// p = P u (for q and for C p), q = x₁ + p for the coordinates in `need_q`, and
/// v = x₂ + w (bound as `qd_*`).
fn stage_shift(plan: &mut Plan, body: &mut Body, need_q: &[bool]) {
    let mut need_p = need_q.to_vec();
    for (_, j, _) in plan.der.lin.damping.nonzeros() {
        need_p[j] = true;
    }
    let p_rows = rows(plan, &[(E2, Var::U, false)]);
    let p = |i: usize| Var::P(i).ident(plan.der);
    solved(plan, body, &p_rows, &need_p, |_| None, p, "p");
    for (i, _) in need_q.iter().enumerate().filter(|(_, need)| **need) {
        let (x1, p) = (body.read(Var::X1(i)), body.read(Var::P(i)));
        body.cost.add += 1;
        let q = Var::Q(i).ident(plan.der);
        body.stmts.push(quote!(let #q = #x1 + #p;));
    }
    let w_rows = rows(plan, &[(E1, Var::U, false), (C, Var::P, true)]);
    let all = vec![true; plan.n];
    let der = plan.der;
    solved(
        plan,
        body,
        &w_rows,
        &all,
        |i| Some(Var::V(i)),
        |i| Var::Qd(i).ident(der),
        "w",
    );
}

fn acc_ident(der: &Derivation, i: usize) -> Ident {
    format_ident!("a_{}", der.model.coords[i].name)
}

/// The state's variables: `[x₁ ; x₂]`.
fn state_vars(n: usize) -> impl Iterator<Item = Var> {
    (0..n).map(Var::X1).chain((0..n).map(Var::V))
}

fn rhs(plan: &mut Plan) -> HotFn {
    let (n, m, der) = (plan.n, plan.m, plan.der);
    // q is read by K q only: bound where K has a column.
    let mut need_q = vec![false; n];
    for (_, j, _) in plan.der.lin.stiffness.nonzeros() {
        need_q[j] = true;
    }
    let mut body = Body::new(plan.der);
    stage_shift(plan, &mut body, &need_q);
    let acc = rows(
        plan,
        &[(E0, Var::U, false), (C, Var::Qd, true), (K, Var::Q, true)],
    );
    let all = vec![true; n];
    solved(
        plan,
        &mut body,
        &acc,
        &all,
        |_| None,
        |i| acc_ident(der, i),
        "a",
    );
    let qd: Vec<Ident> = (0..n).map(|i| body.read(Var::Qd(i))).collect();
    let a: Vec<Ident> = (0..n).map(|i| acc_ident(der, i)).collect();
    let px = body.destructure(state_vars(n), format_ident!("x"));
    let pu = body.destructure((0..m).map(Var::U), format_ident!("u"));
    let stmts = &body.stmts;
    HotFn {
        body: quote! {
            #px
            #pu
            #(#stmts)*
            [#(#qd,)* #(#a),*]
        },
        cost: body.cost,
    }
}

fn output(plan: &mut Plan) -> HotFn {
    let (n, m) = (plan.n, plan.m);
    let mut body = Body::new(plan.der);
    stage_shift(plan, &mut body, &vec![true; n]);
    let pd_rows = rows(plan, &[(E2, Var::Ud, false)]);
    let der = plan.der;
    let rate = |i: usize| format_ident!("y_{}", der.model.coords[i].name);
    let all = vec![true; n];
    solved(
        plan,
        &mut body,
        &pd_rows,
        &all,
        |i| Some(Var::Qd(i)),
        rate,
        "pd",
    );
    let q: Vec<Ident> = (0..n).map(|i| body.read(Var::Q(i))).collect();
    let qd: Vec<Ident> = (0..n).map(rate).collect();
    let px = body.destructure(state_vars(n), format_ident!("x"));
    let pu = body.destructure((0..m).map(Var::U), format_ident!("u"));
    let pud = body.destructure((0..m).map(Var::Ud), format_ident!("ud"));
    let stmts = &body.stmts;
    HotFn {
        body: quote! {
            #px
            #pu
            #pud
            #(#stmts)*
            [#(#q,)* #(#qd),*]
        },
        cost: body.cost,
    }
}

fn accelerations(plan: &mut Plan) -> HotFn {
    let (n, m, der) = (plan.n, plan.m, plan.der);
    let mut body = Body::new(plan.der);
    let acc = rows(
        plan,
        &[
            (E0, Var::U, false),
            (E1, Var::Ud, false),
            (E2, Var::Udd, false),
            (C, Var::Qd, true),
            (K, Var::Q, true),
        ],
    );
    let all = vec![true; n];
    solved(
        plan,
        &mut body,
        &acc,
        &all,
        |_| None,
        |i| acc_ident(der, i),
        "a",
    );
    let a: Vec<Ident> = (0..n).map(|i| acc_ident(der, i)).collect();
    let lets = [
        body.destructure((0..n).map(Var::Q), format_ident!("q")),
        body.destructure((0..n).map(Var::Qd), format_ident!("qd")),
        body.destructure((0..m).map(Var::U), format_ident!("u")),
        body.destructure((0..m).map(Var::Ud), format_ident!("ud")),
        body.destructure((0..m).map(Var::Udd), format_ident!("udd")),
    ];
    let stmts = &body.stmts;
    HotFn {
        body: quote! {
            #(#lets)*
            #(#stmts)*
            [#(#a),*]
        },
        cost: body.cost,
    }
}

/// The module's `StateSpace` (with the feedthrough D₁ of the input rates) and
/// `state_space(p)`, for a base-motion model.
pub(super) fn state_space_items() -> TokenStream {
    quote! {
        /// State space ẋ = A x + B u, y = C x + D u + D1 u̇ with x = [q − P u ; q̇ − P u̇ − F u],
        /// P = M⁻¹E2, F = M⁻¹(E1 − C P) (base motion: the physical rates need the input
        /// rates u̇, through D1 = [0 ; P]).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct StateSpace {
            /// A (states × states)
            pub a: [[Scalar; N_STATES]; N_STATES],
            /// B (states × inputs)
            pub b: [[Scalar; N_INPUTS]; N_STATES],
            /// C (outputs × states)
            pub c: [[Scalar; N_STATES]; N_STATES],
            /// D (outputs × inputs)
            pub d: [[Scalar; N_INPUTS]; N_STATES],
            /// D1 (outputs × input rates)
            pub d1: [[Scalar; N_INPUTS]; N_STATES],
        }

        /// The state-space matrices at `p` (see [`Model::state_space`]).
        #[must_use]
        pub fn state_space(p: &Params) -> StateSpace {
            Model::new(p).state_space()
        }
    }
}

/// `Model`'s methods `output`, `accelerations`, `state` and `state_space` of a base-motion
/// model: `output` and `state` take the input rates `ud`, `accelerations` also the input
/// accelerations `udd`.
pub(super) fn methods(
    support: &TokenStream,
    output: &TokenStream,
    acc: &TokenStream,
    docs: &[TokenStream; 3],
) -> TokenStream {
    let [_, out_doc, acc_doc] = docs;
    let zero = super::expr::float_lit(0.0);
    quote! {
        #out_doc
        #[inline]
        #[must_use]
        pub fn output(
            &self,
            x: &[Scalar; N_STATES],
            u: &[Scalar; N_INPUTS],
            ud: &[Scalar; N_INPUTS],
        ) -> [Scalar; N_STATES] {
            #output
        }

        #acc_doc
        #[inline]
        #[must_use]
        pub fn accelerations(
            &self,
            q: &[Scalar; N_COORDINATES],
            qd: &[Scalar; N_COORDINATES],
            u: &[Scalar; N_INPUTS],
            ud: &[Scalar; N_INPUTS],
            udd: &[Scalar; N_INPUTS],
        ) -> [Scalar; N_COORDINATES] {
            #acc
        }

        /// The state x = [q − P u ; q̇ − P u̇ − F u] for physical q, q̇ at input u and
        /// input rate u̇ (the inverse of [`Model::output`]).
        #[must_use]
        pub fn state(
            &self,
            q: &[Scalar; N_COORDINATES],
            qd: &[Scalar; N_COORDINATES],
            u: &[Scalar; N_INPUTS],
            ud: &[Scalar; N_INPUTS],
        ) -> [Scalar; N_STATES] {
            let mut x = self.output(&[#zero; N_STATES], u, ud);
            for (xi, qi) in x.iter_mut().zip(q.iter()) {
                *xi = *qi - *xi;
            }
            for (xi, qdi) in x.iter_mut().skip(N_COORDINATES).zip(qd.iter()) {
                *xi = *qdi - *xi;
            }
            x
        }

        /// A, B, C, D, D1 at this model's parameters (by probing [`Model::rhs`] and
        /// [`Model::output`] with unit vectors; exact for these linear maps up to
        /// rounding).
        #[must_use]
        pub fn state_space(&self) -> StateSpace {
            let zero = [#zero; N_INPUTS];
            let (a, b) = #support::linear_map(|x, u| self.rhs(x, u));
            let (c, d) = #support::linear_map(|x, u| self.output(x, u, &zero));
            let (_, d1) = #support::linear_map(|x, ud| self.output(x, &zero, ud));
            StateSpace { a, b, c, d, d1 }
        }
    }
}
