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
            let t = body.sum(plan, None, row);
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
    let adjacent = adjacent_in_rhs(plan);
    let mut i = 0;
    while i < rows.len() {
        if paired(plan, i) {
            let rates = [
                (Some(Var::V(i)), &rows[i][..]),
                (Some(Var::V(i + 1)), &rows[i + 1][..]),
            ];
            let [ta, tb] = body.sum_pair(plan, rates, &adjacent);
            let (qa, qb) = (Var::Qd(i).ident(plan.der), Var::Qd(i + 1).ident(plan.der));
            body.stmts.push(quote!(let #qa = #ta; let #qb = #tb;));
            i += 2;
            continue;
        }
        let t = if plan.coupled[i] {
            let (v, w) = (body.read(Var::V(i)), format_ident!("w_{i}"));
            body.cost.add += 1;
            quote!(#v + #w)
        } else {
            body.sum(plan, Some(Var::V(i)), &rows[i])
        };
        let qd = Var::Qd(i).ident(plan.der);
        body.stmts.push(quote!(let #qd = #t;));
        i += 1;
    }
}

/// Whether rows i and i + 1 (i even) are computed as a pair: both uncoupled (a coupled
/// row waits for the LDLᵀ solve).
fn paired(plan: &Plan, i: usize) -> bool {
    i.is_multiple_of(2) && i + 1 < plan.n && !plan.coupled[i] && !plan.coupled[i + 1]
}

/// Adjacency of `rhs`'s variables (w stored right after v): x = [q ; x₂] and u are
/// arrays, and the rates of a pair of rows are computed as one vector.
fn adjacent_in_rhs(plan: &Plan) -> impl Fn(Var, Var) -> bool + use<> {
    let n = plan.n;
    let pairs: Vec<bool> = (0..n).map(|i| paired(plan, i)).collect();
    move |v, w| match (v, w) {
        (Var::Q(i), Var::Q(j)) | (Var::V(i), Var::V(j)) | (Var::U(i), Var::U(j)) => j == i + 1,
        (Var::Q(i), Var::V(0)) => i + 1 == n,
        (Var::Qd(i), Var::Qd(j)) => j == i + 1 && pairs[i],
        _ => false,
    }
}

/// The accelerations stage: binds `a_*` for every coordinate; in pairs of uncoupled rows
/// for `rhs` (`with_ud` false), row by row for `accelerations`, which reads the slots
/// `rhs` laid out (its rows have the E1 u̇ terms too, so pairs of their own would add
/// slots).
fn stage_accelerations(plan: &mut Plan, body: &mut Body, with_ud: bool) {
    let rows = plan.acc_rows(with_ud);
    let adjacent = adjacent_in_rhs(plan);
    let mut i = 0;
    while i < rows.len() {
        if !with_ud && paired(plan, i) {
            let acc = [(None, &rows[i][..]), (None, &rows[i + 1][..])];
            let [ta, tb] = body.sum_pair(plan, acc, &adjacent);
            let (aa, ab) = (acc_ident(plan, i), acc_ident(plan, i + 1));
            body.stmts.push(quote!(let #aa = #ta; let #ab = #tb;));
            i += 2;
            continue;
        }
        let t = body.sum(plan, None, &rows[i]);
        let name = if plan.coupled[i] {
            format_ident!("r_{i}")
        } else {
            acc_ident(plan, i)
        };
        body.stmts.push(quote!(let #name = #t;));
        i += 1;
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
