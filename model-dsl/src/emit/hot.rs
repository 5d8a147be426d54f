//! The bodies of the hot functions, from the [plan](super::plan):
//!
//! ```text
//! output:         q̇ = x₂ + M⁻¹E1 u                     (the rates stage)
//! rhs:            q̇ as above, then q̈ = M⁻¹(E0 u − C q̇ − K q)   (the accelerations stage)
//! accelerations:  q̈ = M⁻¹(E0 u + E1 u̇ − C q̇ − K q)
//! ```

use super::body::{Body, Cost};
use super::plan::{Plan, Var};
use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

/// A hot function's body and what it costs.
pub(super) struct HotFn {
    pub body: TokenStream,
    pub cost: Cost,
}

/// The three hot functions. Emitting them fills the plan's coefficient fields.
pub(super) struct Hot {
    pub rhs: HotFn,
    pub output: HotFn,
    pub accelerations: HotFn,
}

impl Hot {
    pub(super) fn new(plan: &mut Plan) -> Hot {
        Hot {
            rhs: rhs(plan),
            output: output(plan),
            accelerations: accelerations(plan),
        }
    }
}

fn acc_ident(plan: &Plan, i: usize) -> Ident {
    format_ident!("a_{}", plan.der.model.coords[i].name)
}

/// The rates stage (q̇ = x₂ + M⁻¹E1 u): binds `qd_*` for every coordinate.
fn stage_rates(plan: &mut Plan, body: &mut Body) {
    let rows = plan.w_rows();
    for (i, row) in rows.iter().enumerate() {
        if plan.coupled[i] {
            let t = body.sum(None, row);
            let e = format_ident!("e_{i}");
            body.stmts.push(quote!(let #e = #t;));
        }
    }
    if plan.coupled.iter().any(|c| *c) {
        body.solve(
            plan,
            |i| format_ident!("e_{i}"),
            |i| format_ident!("w_{i}"),
            "w",
        );
    }
    for (i, row) in rows.iter().enumerate() {
        let t = if plan.coupled[i] {
            let (v, w) = (body.read(Var::V(i)), format_ident!("w_{i}"));
            body.cost.add += 1;
            quote!(#v + #w)
        } else {
            body.sum(Some(Var::V(i)), row)
        };
        let qd = Var::Qd(i).ident(plan.der);
        body.stmts.push(quote!(let #qd = #t;));
    }
}

/// The accelerations stage: binds `a_*` for every coordinate.
fn stage_accelerations(plan: &mut Plan, body: &mut Body, with_ud: bool) {
    let rows = plan.acc_rows(with_ud);
    for (i, row) in rows.iter().enumerate() {
        let t = body.sum(None, row);
        let name = if plan.coupled[i] {
            format_ident!("r_{i}")
        } else {
            acc_ident(plan, i)
        };
        body.stmts.push(quote!(let #name = #t;));
    }
    if plan.coupled.iter().any(|c| *c) {
        body.solve(
            plan,
            |i| format_ident!("r_{i}"),
            |i| acc_ident(plan, i),
            "a",
        );
    }
}

/// The state's variables: `[q ; x₂]`.
fn state_vars(n: usize) -> impl Iterator<Item = Var> {
    (0..n).map(Var::Q).chain((0..n).map(Var::V))
}

fn rhs(plan: &mut Plan) -> HotFn {
    let mut body = Body::new(plan.der);
    stage_rates(plan, &mut body);
    stage_accelerations(plan, &mut body, false);
    let (n, m) = (plan.n, plan.m);
    let qd: Vec<Ident> = (0..n).map(|i| Var::Qd(i).ident(plan.der)).collect();
    let a: Vec<Ident> = (0..n).map(|i| acc_ident(plan, i)).collect();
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
    let mut body = Body::new(plan.der);
    stage_rates(plan, &mut body);
    let (n, m) = (plan.n, plan.m);
    let q: Vec<Ident> = (0..n).map(|i| body.read(Var::Q(i))).collect();
    let qd: Vec<Ident> = (0..n).map(|i| Var::Qd(i).ident(plan.der)).collect();
    let px = body.destructure(state_vars(n), format_ident!("x"));
    let pu = body.destructure((0..m).map(Var::U), format_ident!("u"));
    let stmts = &body.stmts;
    HotFn {
        body: quote! {
            #px
            #pu
            #(#stmts)*
            [#(#q,)* #(#qd),*]
        },
        cost: body.cost,
    }
}

fn accelerations(plan: &mut Plan) -> HotFn {
    let mut body = Body::new(plan.der);
    stage_accelerations(plan, &mut body, true);
    let (n, m) = (plan.n, plan.m);
    let a: Vec<Ident> = (0..n).map(|i| acc_ident(plan, i)).collect();
    let lets = [
        body.destructure((0..n).map(Var::Q), format_ident!("q")),
        body.destructure((0..n).map(Var::Qd), format_ident!("qd")),
        body.destructure((0..m).map(Var::U), format_ident!("u")),
        body.destructure((0..m).map(Var::Ud), format_ident!("ud")),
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
