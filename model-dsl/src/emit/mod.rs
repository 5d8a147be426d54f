//! Code generation: a [`Derivation`] → an allocation-free, `no_std` Rust module
//! (`proc_macro2` tokens), shared by the `symdyn-codegen` proc-macro and `symdyn emit`.
//!
//! The generated module has `Params` (one field per parameter, `Default` = the model's
//! values), name and size constants, the matrices as fixed-size arrays (`mass`, `damping`,
//! `stiffness`, `input_stiffness`, `input_damping`, `static_load`, `state_space`) and a
//! `Model` that precomputes every parameter-only quantity once, for `rhs`, `output`,
//! `accelerations` (the second-order form) and RK4 steps.
//!
//! How `rhs` exploits the structure (x = [q ; q̇ − M⁻¹E1 u], see [`crate::numeric`]):
//!
//! ```text
//! q̇  = x₂ + M⁻¹E1 u                       (the physical rates, computed once)
//! ẋ₁ = q̇
//! ẋ₂ = M⁻¹(E0 u − C q̇ − K q)               (= −M⁻¹K x₁ − M⁻¹C x₂ + M⁻¹(E0 − C M⁻¹E1) u)
//! ```
//!
//! Only structurally nonzero entries appear; within a row, entries equal up to sign are
//! grouped (`kwf/m1 * (q1 + q2)`) and the signed sums shared between rows; coefficients
//! ±1 multiply nothing; numeric coefficients stay literals; every other coefficient is a
//! field of `Model`, computed in `Model::new` with common subexpressions shared. Rows
//! where M is diagonal get M⁻¹ folded into their coefficients; the other rows are solved
//! with an LDLᵀ factorization of M, unrolled over its structural pattern and computed in
//! `Model::new`.

mod expr;

pub use expr::{float_lit, normalize_sign, signed_lit};

use crate::derivation::Derivation;
use crate::diagnostic::Error;
use crate::expr::Expr;
use crate::matrices::ExprMatrix;
use expr::ExprCx;
use proc_macro2::{Ident, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::BTreeMap;

/// The scalar type of the generated code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Scalar {
    #[default]
    F64,
    F32,
}

impl Scalar {
    pub fn parse(s: &str) -> Option<Scalar> {
        match s {
            "f64" => Some(Scalar::F64),
            "f32" => Some(Scalar::F32),
            _ => None,
        }
    }

    fn ty(self) -> TokenStream {
        match self {
            Scalar::F64 => quote!(f64),
            Scalar::F32 => quote!(f32),
        }
    }
}

/// What to generate.
#[derive(Clone, Debug)]
pub struct Options {
    pub scalar: Scalar,
    /// Module name; the model's name when `None`.
    pub module: Option<String>,
    /// Derive `serde::{Serialize, Deserialize}` for `Params` behind the `serde` feature of
    /// the crate that expands the code (`#[cfg_attr(feature = "serde", …)]`).
    pub serde: bool,
    /// Path of the runtime module that re-exports `libm`'s functions.
    pub runtime: TokenStream,
    /// A file to track with `include_str!` so that editing it rebuilds the crate.
    pub track: Option<String>,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            scalar: Scalar::F64,
            module: None,
            serde: false,
            runtime: quote!(::symdyn_codegen::rt),
            track: None,
        }
    }
}

/// Arithmetic cost of a generated function.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cost {
    pub mul: usize,
    pub add: usize,
}

/// The costs of the generated hot functions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Costs {
    pub rhs: Cost,
    pub output: Cost,
    pub accelerations: Cost,
    /// Structural nonzeros of A and B: the multiply-adds of a sparse `A x + B u`.
    pub sparse_floor: usize,
    /// `(2n)² + 2n·m`: the multiply-adds of the dense product.
    pub dense: usize,
}

/// A variable of the hot functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
enum Var {
    /// Coordinate q_i.
    Q(usize),
    /// Physical rate q̇_i.
    Qd(usize),
    /// Input u_k.
    U(usize),
    /// Input rate u̇_k.
    Ud(usize),
}

/// A signed sum of variables, first sign positive, sorted.
type Combo = Vec<(Var, bool)>;

#[derive(Clone, Debug)]
enum Scale {
    One,
    Lit(f64),
    Field(usize),
}

/// `± scale * combo`.
#[derive(Clone, Debug)]
struct Group {
    neg: bool,
    scale: Scale,
    combo: Combo,
}

struct Plan<'a> {
    der: &'a Derivation,
    n: usize,
    m: usize,
    /// Rows whose M row has off-diagonal entries: solved with LDLᵀ.
    coupled: Vec<bool>,
    /// Structural pattern of L (strictly lower), over coupled rows.
    lpat: Vec<Vec<bool>>,
    /// Coefficient fields of `Model`: expressions in the parameters.
    fields: Vec<Expr>,
    field_index: BTreeMap<Expr, usize>,
}

impl<'a> Plan<'a> {
    fn new(der: &'a Derivation) -> Plan<'a> {
        let n = der.model.coords.len();
        let m = der.model.inputs.len();
        let mass = &der.lin.mass;
        let mut coupled = vec![false; n];
        let mut lpat = vec![vec![false; n]; n];
        for (i, j, _) in mass.nonzeros() {
            if i != j {
                coupled[i] = true;
                coupled[j] = true;
                if i > j {
                    lpat[i][j] = true;
                } else {
                    lpat[j][i] = true;
                }
            }
        }
        // Symbolic fill-in of the elimination.
        for k in 0..n {
            for i in k + 1..n {
                for j in k + 1..i {
                    if lpat[i][k] && lpat[j][k] {
                        lpat[i][j] = true;
                    }
                }
            }
        }
        Plan {
            der,
            n,
            m,
            coupled,
            lpat,
            fields: Vec::new(),
            field_index: BTreeMap::new(),
        }
    }

    fn field(&mut self, e: Expr) -> usize {
        if let Some(&i) = self.field_index.get(&e) {
            return i;
        }
        self.fields.push(e.clone());
        self.field_index.insert(e, self.fields.len() - 1);
        self.fields.len() - 1
    }

    /// Groups the terms `coef * var` of row `i`, folding M⁻¹ for uncoupled rows.
    fn row(&mut self, i: usize, terms: Vec<(Expr, Var)>) -> Vec<Group> {
        let scale_by = if self.coupled[i] {
            None
        } else {
            Some(Expr::pow(self.der.lin.mass.get(i, i), Expr::int(-1)))
        };
        let mut keys: Vec<Expr> = Vec::new();
        let mut members: BTreeMap<Expr, Combo> = BTreeMap::new();
        for (coef, var) in terms {
            let coef = match &scale_by {
                Some(s) => Expr::mul([coef, s.clone()]),
                None => coef,
            };
            if coef.is_zero() {
                continue;
            }
            let (neg, abs) = normalize_sign(&coef);
            if !members.contains_key(&abs) {
                keys.push(abs.clone());
            }
            members.entry(abs).or_default().push((var, neg));
        }
        let mut groups = Vec::new();
        for key in keys {
            let mut combo = members.remove(&key).unwrap_or_default();
            combo.sort();
            let neg = combo[0].1;
            if neg {
                for c in &mut combo {
                    c.1 = !c.1;
                }
            }
            let scale = match key.as_num() {
                Some(x) if x.is_one() => Scale::One,
                Some(x) => Scale::Lit(x.to_f64()),
                None => Scale::Field(self.field(key.factor())),
            };
            groups.push(Group { neg, scale, combo });
        }
        groups
    }

    fn entries(
        mat: &ExprMatrix,
        i: usize,
        var: impl Fn(usize) -> Var,
        sign: bool,
    ) -> Vec<(Expr, Var)> {
        mat.nonzeros()
            .filter(|(r, _, _)| *r == i)
            .map(|(_, j, e)| (if sign { e.neg() } else { e.clone() }, var(j)))
            .collect()
    }

    /// Rows of `M w = E1 u`.
    fn w_rows(&mut self) -> Vec<Vec<Group>> {
        (0..self.n)
            .map(|i| {
                let t = Self::entries(&self.der.lin.input_damping, i, Var::U, false);
                self.row(i, t)
            })
            .collect()
    }

    /// Rows of `M q̈ = E0 u [+ E1 u̇] − C q̇ − K q`.
    fn acc_rows(&mut self, with_ud: bool) -> Vec<Vec<Group>> {
        (0..self.n)
            .map(|i| {
                let lin = &self.der.lin;
                let mut t = Self::entries(&lin.input_stiffness, i, Var::U, false);
                if with_ud {
                    t.extend(Self::entries(&lin.input_damping, i, Var::Ud, false));
                }
                t.extend(Self::entries(&lin.damping, i, Var::Qd, true));
                t.extend(Self::entries(&lin.stiffness, i, Var::Q, true));
                self.row(i, t)
            })
            .collect()
    }
}

/// Variable names of the hot functions.
fn var_ident(der: &Derivation, v: Var) -> Ident {
    let m = &der.model;
    match v {
        Var::Q(i) => format_ident!("q_{}", m.coords[i].name),
        Var::Qd(i) => format_ident!("qd_{}", m.coords[i].name),
        Var::U(k) => format_ident!("u_{}", m.inputs[k].name),
        Var::Ud(k) => format_ident!("ud_{}", m.inputs[k].name),
    }
}

/// `± tokens`, a term or a sum of terms.
struct Part {
    neg: bool,
    tokens: TokenStream,
    /// Whether `tokens` is a sum (needs parentheses as a right operand).
    composite: bool,
}

impl Part {
    fn leaf(neg: bool, tokens: TokenStream) -> Part {
        Part {
            neg,
            tokens,
            composite: false,
        }
    }

    /// `a ± b` with the signs folded: `a − b`, `b − a`, or `−(a + b)`.
    fn join(a: Part, b: Part) -> Part {
        let (first, second, neg, minus) = match (a.neg, b.neg) {
            (false, false) => (a, b, false, false),
            (false, true) => (a, b, false, true),
            (true, false) => (b, a, false, true),
            (true, true) => (a, b, true, false),
        };
        let (x, y) = (first.tokens, second.tokens);
        let y = if second.composite { quote!((#y)) } else { y };
        let tokens = if minus {
            quote!(#x - #y)
        } else {
            quote!(#x + #y)
        };
        Part {
            neg,
            tokens,
            composite: true,
        }
    }

    /// A balanced sum (depth ⌈log₂ n⌉ instead of n − 1: the additions of a row do not
    /// wait for one another).
    fn tree(mut parts: Vec<Part>) -> Option<Part> {
        if parts.is_empty() {
            return None;
        }
        while parts.len() > 1 {
            let mut next = Vec::with_capacity(parts.len().div_ceil(2));
            let mut it = parts.into_iter();
            while let Some(a) = it.next() {
                match it.next() {
                    Some(b) => next.push(Part::join(a, b)),
                    None => next.push(a),
                }
            }
            parts = next;
        }
        parts.pop()
    }
}

/// Emits the statements of one hot function, counting operations.
struct Body<'a> {
    der: &'a Derivation,
    stmts: Vec<TokenStream>,
    sums: BTreeMap<Combo, Ident>,
    cost: Cost,
}

impl<'a> Body<'a> {
    fn new(der: &'a Derivation) -> Body<'a> {
        Body {
            der,
            stmts: Vec::new(),
            sums: BTreeMap::new(),
            cost: Cost::default(),
        }
    }

    /// The tokens of a combo (first sign positive), binding sums of several variables
    /// first. A sum of more than two is split in halves, each a combo of its own, so that
    /// `u5 + u6 + u7 + u8` and `u5 + u6 − u7 − u8` share `u5 + u6` and `u7 + u8`.
    fn combo(&mut self, c: &[(Var, bool)]) -> TokenStream {
        if c.len() == 1 {
            let v = var_ident(self.der, c[0].0);
            return quote!(#v);
        }
        if let Some(s) = self.sums.get(c) {
            return quote!(#s);
        }
        let mid = c.len() / 2;
        let left = self.combo(&c[..mid]);
        let mut right: Combo = c[mid..].to_vec();
        let minus = right[0].1;
        if minus {
            for r in &mut right {
                r.1 = !r.1;
            }
        }
        let right = self.combo(&right);
        let t = if minus {
            quote!(#left - #right)
        } else {
            quote!(#left + #right)
        };
        self.cost.add += 1;
        let name = format_ident!("s{}", self.sums.len());
        self.stmts.push(quote!(let #name = #t;));
        self.sums.insert(c.to_vec(), name.clone());
        quote!(#name)
    }

    /// `Σ ± scale * combo`, with `base` (a variable) added first when given.
    fn sum(&mut self, base: Option<TokenStream>, groups: &[Group]) -> TokenStream {
        // Terms that wait for the rates q̇ (computed in the same function) are summed
        // apart and added last, so that the rest overlaps with computing q̇.
        let mut early: Vec<Part> = Vec::new();
        let mut late: Vec<Part> = Vec::new();
        if let Some(b) = base {
            early.push(Part::leaf(false, b));
        }
        for g in groups {
            let c = self.combo(&g.combo);
            let prod = match g.scale {
                Scale::One => c,
                Scale::Lit(x) => {
                    self.cost.mul += 1;
                    let l = float_lit(x);
                    quote!(#l * #c)
                }
                Scale::Field(f) => {
                    self.cost.mul += 1;
                    let f = format_ident!("c{f}");
                    quote!(self.#f * #c)
                }
            };
            let part = Part::leaf(g.neg, prod);
            if g.combo.iter().any(|(v, _)| matches!(v, Var::Qd(_))) {
                late.push(part);
            } else {
                early.push(part);
            }
        }
        let n_parts = early.len() + late.len();
        if n_parts == 0 {
            return float_lit(0.0);
        }
        self.cost.add += n_parts - 1;
        let sum = match (Part::tree(early), Part::tree(late)) {
            (Some(a), Some(b)) => Part::join(a, b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => unreachable!(),
        };
        if sum.neg {
            let t = sum.tokens;
            if sum.composite {
                quote!(-(#t))
            } else {
                quote!(-#t)
            }
        } else {
            sum.tokens
        }
    }

    /// Solves `M out = rhs` for the coupled rows with the unrolled LDLᵀ factors;
    /// `input(i)` names the right-hand side of row i, results are bound to `out(i)`.
    fn solve(
        &mut self,
        plan: &Plan,
        input: impl Fn(usize) -> Ident,
        out: impl Fn(usize) -> Ident,
        prefix: &str,
    ) {
        let idx: Vec<usize> = (0..plan.n).filter(|&i| plan.coupled[i]).collect();
        let y = |i: usize| format_ident!("{prefix}y_{i}");
        for &i in &idx {
            let r = input(i);
            let mut t = quote!(#r);
            for &k in idx.iter().filter(|&&k| k < i && plan.lpat[i][k]) {
                let (l, yk) = (format_ident!("l_{i}_{k}"), y(k));
                t.extend(quote!(- self.#l * #yk));
                self.cost.mul += 1;
                self.cost.add += 1;
            }
            let yi = y(i);
            self.stmts.push(quote!(let #yi = #t;));
        }
        for &i in idx.iter().rev() {
            let (yi, d) = (y(i), format_ident!("dinv_{i}"));
            let mut t = quote!(#yi * self.#d);
            self.cost.mul += 1;
            for &k in idx.iter().filter(|&&k| k > i && plan.lpat[k][i]) {
                let (l, xk) = (format_ident!("l_{k}_{i}"), out(k));
                t.extend(quote!(- self.#l * #xk));
                self.cost.mul += 1;
                self.cost.add += 1;
            }
            let xi = out(i);
            self.stmts.push(quote!(let #xi = #t;));
        }
    }
}

/// The costs of the hot functions of a model (also written into their doc comments).
pub fn costs(der: &Derivation) -> Costs {
    let mut plan = Plan::new(der);
    let (_, rhs) = emit_rhs(&mut plan);
    let (_, output) = emit_output(&mut plan);
    let (_, acc) = emit_accelerations(&mut plan);
    let (n, m) = (plan.n, plan.m);
    Costs {
        rhs,
        output,
        accelerations: acc,
        sparse_floor: sparse_floor(der),
        dense: 4 * n * n + 2 * n * m,
    }
}

/// Structural nonzeros of A and B, less A's identity block: the multiply-adds of a
/// sparse A·x + B·u. From the symbolic sparsity alone (no numbers), so that the macro and
/// `symdyn emit` print the same count: M⁻¹ is full within each connected block of M,
/// A = [0 I; −M⁻¹K −M⁻¹C], B = [M⁻¹E1; M⁻¹(E0 − C M⁻¹E1)].
fn sparse_floor(der: &Derivation) -> usize {
    let l = &der.lin;
    let (n, m) = (l.mass.rows, l.input_stiffness.cols);
    let pattern = |mat: &ExprMatrix| {
        let mut p = vec![vec![false; mat.cols]; mat.rows];
        for (i, j, _) in mat.nonzeros() {
            p[i][j] = true;
        }
        p
    };
    let product = |a: &[Vec<bool>], b: &[Vec<bool>], cols: usize| -> Vec<Vec<bool>> {
        a.iter()
            .map(|row| {
                (0..cols)
                    .map(|j| row.iter().enumerate().any(|(k, &x)| x && b[k][j]))
                    .collect()
            })
            .collect()
    };
    // Connected blocks of M: M⁻¹ is (structurally) full within each.
    let mut block: Vec<usize> = (0..n).collect();
    let find = |block: &mut Vec<usize>, mut i: usize| {
        while block[i] != i {
            i = block[i];
        }
        i
    };
    for (i, j, _) in l.mass.nonzeros() {
        let (a, b) = (find(&mut block, i), find(&mut block, j));
        block[a] = b;
    }
    let roots: Vec<usize> = (0..n).map(|i| find(&mut block, i)).collect();
    let minv: Vec<Vec<bool>> = (0..n)
        .map(|i| (0..n).map(|j| roots[i] == roots[j]).collect())
        .collect();
    let count = |p: &[Vec<bool>]| p.iter().flatten().filter(|x| **x).count();
    let minv_k = product(&minv, &pattern(&l.stiffness), n);
    let minv_c = product(&minv, &pattern(&l.damping), n);
    let minv_e1 = product(&minv, &pattern(&l.input_damping), m);
    let c_minv_e1 = product(&pattern(&l.damping), &minv_e1, m);
    let e0 = pattern(&l.input_stiffness);
    let lower: Vec<Vec<bool>> = e0
        .iter()
        .zip(&c_minv_e1)
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| *x || *y).collect())
        .collect();
    count(&minv_k) + count(&minv_c) + count(&minv_e1) + count(&product(&minv, &lower, m))
}

/// The w stage (q̇ = x₂ + M⁻¹E1 u): binds `qd_*` for every coordinate.
fn stage_rates(plan: &mut Plan, body: &mut Body) {
    let rows = plan.w_rows();
    let der = plan.der;
    let n = plan.n;
    for (i, row) in rows.iter().enumerate().take(n) {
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
        let v = format_ident!("v_{}", der.model.coords[i].name);
        let qd = var_ident(der, Var::Qd(i));
        let t = if plan.coupled[i] {
            let w = format_ident!("w_{i}");
            body.cost.add += 1;
            quote!(#v + #w)
        } else {
            body.sum(Some(quote!(#v)), row)
        };
        body.stmts.push(quote!(let #qd = #t;));
    }
}

/// The acceleration stage: binds `a_*` for every coordinate.
fn stage_accelerations(plan: &mut Plan, body: &mut Body, with_ud: bool) {
    let rows = plan.acc_rows(with_ud);
    let der = plan.der;
    for (i, row) in rows.iter().enumerate() {
        let t = body.sum(None, row);
        let name = if plan.coupled[i] {
            format_ident!("r_{i}")
        } else {
            format_ident!("a_{}", der.model.coords[i].name)
        };
        body.stmts.push(quote!(let #name = #t;));
    }
    if plan.coupled.iter().any(|c| *c) {
        body.solve(
            plan,
            |i| format_ident!("r_{i}"),
            |i| format_ident!("a_{}", der.model.coords[i].name),
            "a",
        );
    }
}

/// Destructuring pattern for an array of variables, `_` for the unused ones.
fn pattern(body: &[TokenStream], names: &[Ident]) -> TokenStream {
    let text: String = body
        .iter()
        .map(|t| t.to_string())
        .collect::<Vec<_>>()
        .join(" ");
    let used: std::collections::BTreeSet<String> = text
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .map(str::to_string)
        .collect();
    let items = names.iter().map(|n| {
        if used.contains(&n.to_string()) {
            quote!(#n)
        } else {
            quote!(_)
        }
    });
    quote!([#(#items),*])
}

fn emit_rhs(plan: &mut Plan) -> (TokenStream, Cost) {
    let der = plan.der;
    let mut body = Body::new(der);
    stage_rates(plan, &mut body);
    stage_accelerations(plan, &mut body, false);
    let n = plan.n;
    let qd: Vec<Ident> = (0..n).map(|i| var_ident(der, Var::Qd(i))).collect();
    let a: Vec<Ident> = (0..n)
        .map(|i| format_ident!("a_{}", der.model.coords[i].name))
        .collect();
    let mut xs: Vec<Ident> = (0..n).map(|i| var_ident(der, Var::Q(i))).collect();
    xs.extend((0..n).map(|i| format_ident!("v_{}", der.model.coords[i].name)));
    let us: Vec<Ident> = (0..plan.m).map(|k| var_ident(der, Var::U(k))).collect();
    let stmts = &body.stmts;
    let px = pattern(stmts, &xs);
    let pu = pattern(stmts, &us);
    let toks = quote! {
        let #px = *x;
        let #pu = *u;
        #(#stmts)*
        [#(#qd,)* #(#a),*]
    };
    (toks, body.cost)
}

fn emit_output(plan: &mut Plan) -> (TokenStream, Cost) {
    let der = plan.der;
    let mut body = Body::new(der);
    stage_rates(plan, &mut body);
    let n = plan.n;
    let q: Vec<Ident> = (0..n).map(|i| var_ident(der, Var::Q(i))).collect();
    let qd: Vec<Ident> = (0..n).map(|i| var_ident(der, Var::Qd(i))).collect();
    let mut xs = q.clone();
    xs.extend((0..n).map(|i| format_ident!("v_{}", der.model.coords[i].name)));
    let us: Vec<Ident> = (0..plan.m).map(|k| var_ident(der, Var::U(k))).collect();
    let stmts = &body.stmts;
    let mut all = stmts.clone();
    all.push(quote!(#(#q)*));
    let px = pattern(&all, &xs);
    let pu = pattern(stmts, &us);
    let toks = quote! {
        let #px = *x;
        let #pu = *u;
        #(#stmts)*
        [#(#q,)* #(#qd),*]
    };
    (toks, body.cost)
}

fn emit_accelerations(plan: &mut Plan) -> (TokenStream, Cost) {
    let der = plan.der;
    let mut body = Body::new(der);
    stage_accelerations(plan, &mut body, true);
    let n = plan.n;
    let a: Vec<Ident> = (0..n)
        .map(|i| format_ident!("a_{}", der.model.coords[i].name))
        .collect();
    let q: Vec<Ident> = (0..n).map(|i| var_ident(der, Var::Q(i))).collect();
    let qd: Vec<Ident> = (0..n).map(|i| var_ident(der, Var::Qd(i))).collect();
    let us: Vec<Ident> = (0..plan.m).map(|k| var_ident(der, Var::U(k))).collect();
    let uds: Vec<Ident> = (0..plan.m).map(|k| var_ident(der, Var::Ud(k))).collect();
    let stmts = &body.stmts;
    let (pq, pqd, pu, pud) = (
        pattern(stmts, &q),
        pattern(stmts, &qd),
        pattern(stmts, &us),
        pattern(stmts, &uds),
    );
    let toks = quote! {
        let #pq = *q;
        let #pqd = *qd;
        let #pu = *u;
        let #pud = *ud;
        #(#stmts)*
        [#(#a),*]
    };
    (toks, body.cost)
}

/// Doc attributes for `text`, long lines wrapped at 92 columns.
fn doc(text: &str) -> TokenStream {
    let mut wrapped: Vec<String> = Vec::new();
    for line in text.lines() {
        let mut cur = String::new();
        for word in line.split(' ') {
            if !cur.is_empty() && cur.chars().count() + 1 + word.chars().count() > 92 {
                wrapped.push(std::mem::take(&mut cur));
            }
            if !cur.is_empty() {
                cur.push(' ');
            }
            cur.push_str(word);
        }
        wrapped.push(cur);
    }
    let lines = wrapped.iter().map(|l| {
        let l = if l.is_empty() {
            String::new()
        } else {
            format!(" {l}")
        };
        quote!(#[doc = #l])
    });
    quote!(#(#lines)*)
}

const RESERVED: [&str; 6] = ["self", "Self", "super", "crate", "_", "p"];

/// A field/parameter identifier (raw for keywords).
fn name_ident(name: &str) -> Result<Ident, Error> {
    if RESERVED.contains(&name) {
        return Err(Error::message(format!(
            "the name `{name}` cannot be used in generated Rust code; rename it in the model"
        )));
    }
    Ok(syn::parse_str::<Ident>(name).unwrap_or_else(|_| Ident::new_raw(name, Span::call_site())))
}

/// The generated module for a derived model.
pub fn emit(der: &Derivation, opts: &Options) -> Result<TokenStream, Error> {
    let model = &der.model;
    let lin = &der.lin;
    let (n, m) = (model.coords.len(), model.inputs.len());
    let ns = 2 * n;
    let ty = opts.scalar.ty();
    let rt = &opts.runtime;
    let module = format_ident!("{}", opts.module.as_deref().unwrap_or(&model.name));

    // ---- Params -------------------------------------------------------------------
    let mut fields = Vec::new();
    let mut defaults = Vec::new();
    let mut param_idents = BTreeMap::new();
    for p in &model.params {
        let id = name_ident(&p.name)?;
        if !p.value.is_finite() {
            return Err(Error::message(format!(
                "parameter `{}` has a non-finite default value",
                p.name
            )));
        }
        let mut text = if p.doc.is_empty() {
            p.name.clone()
        } else {
            p.doc.clone()
        };
        text.push_str("\n\n");
        let unit = if p.unit.is_empty() || p.unit == "1" {
            "dimensionless".to_string()
        } else {
            format!("`{}`", p.unit)
        };
        text.push_str(&format!("Unit: {unit}. Default: `{}`.", p.value));
        let d = doc(&text);
        fields.push(quote!(#d pub #id: Scalar,));
        let v = signed_lit(p.value);
        defaults.push(quote!(#id: #v,));
        param_idents.insert(p.name.clone(), id);
    }
    let param_of = |name: &str| -> TokenStream {
        match param_idents.get(name) {
            Some(id) => quote!(p.#id),
            None => {
                let msg = format!("symdyn: `{name}` is not a parameter");
                quote!(compile_error!(#msg))
            }
        }
    };
    let serde_attr = if opts.serde {
        quote! {
            #[cfg_attr(feature = "serde", derive(::serde::Serialize, ::serde::Deserialize))]
            #[cfg_attr(feature = "serde", serde(default))]
        }
    } else {
        quote!()
    };

    // ---- Names --------------------------------------------------------------------
    let coord_names: Vec<&str> = model.coords.iter().map(|c| c.name.as_str()).collect();
    let input_names: Vec<&str> = model.inputs.iter().map(|c| c.name.as_str()).collect();
    let mut state_names: Vec<String> = coord_names.iter().map(|s| s.to_string()).collect();
    state_names.extend(coord_names.iter().map(|s| format!("dot({s})")));
    let param_names: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
    let n_params = param_names.len();
    let param_ids: Vec<&Ident> = model
        .params
        .iter()
        .map(|p| &param_idents[&p.name])
        .collect();

    // ---- Matrix functions -----------------------------------------------------------
    let matrix_fn = |name: &str, title: &str, mat: &ExprMatrix, cols: TokenStream| {
        let entries: Vec<(usize, usize, Expr)> =
            mat.nonzeros().map(|(i, j, e)| (i, j, e.factor())).collect();
        let mut cx = ExprCx {
            scalar: opts.scalar,
            runtime: rt,
            param: &param_of,
            temps: BTreeMap::new(),
        };
        let exprs: Vec<Expr> = entries.iter().map(|e| e.2.clone()).collect();
        let lets = cx.share(&exprs, "t");
        let sets = entries.iter().map(|(i, j, e)| {
            let v = cx.tokens(e);
            let (i, j) = (
                proc_macro2::Literal::usize_unsuffixed(*i),
                proc_macro2::Literal::usize_unsuffixed(*j),
            );
            quote!(out[#i][#j] = #v;)
        });
        let fname = format_ident!("{name}");
        let d = doc(&format!(
            "{title}, rows in [`COORDINATES`] order ({} structural nonzeros).",
            entries.len()
        ));
        let zero = float_lit(0.0);
        let mutability = if entries.is_empty() {
            quote!()
        } else {
            quote!(mut)
        };
        quote! {
            #d
            #[must_use]
            pub fn #fname(p: &Params) -> [[Scalar; #cols]; N_COORDINATES] {
                #(#lets)*
                let #mutability out = [[#zero; #cols]; N_COORDINATES];
                #(#sets)*
                out
            }
        }
    };
    let coords_ty = quote!(N_COORDINATES);
    let inputs_ty = quote!(N_INPUTS);
    let mass_fn = matrix_fn(
        "mass",
        "Mass matrix M = ∂²T/∂q̇∂q̇",
        &lin.mass,
        coords_ty.clone(),
    );
    let damping_fn = matrix_fn(
        "damping",
        "Damping matrix C = ∂²D/∂q̇∂q̇",
        &lin.damping,
        coords_ty.clone(),
    );
    let stiffness_fn = matrix_fn(
        "stiffness",
        "Stiffness matrix K = ∂²V/∂q∂q",
        &lin.stiffness,
        coords_ty.clone(),
    );
    let e0_fn = matrix_fn(
        "input_stiffness",
        "Input stiffness E0 = −∂²V/∂q∂u + ∂Q/∂u, columns in [`INPUTS`] order",
        &lin.input_stiffness,
        inputs_ty.clone(),
    );
    let e1_fn = matrix_fn(
        "input_damping",
        "Input damping E1 = −∂²D/∂q̇∂u̇ (multiplies u̇), columns in [`INPUTS`] order",
        &lin.input_damping,
        inputs_ty.clone(),
    );
    let static_fn = {
        let entries: Vec<(usize, Expr)> = lin
            .static_load
            .nonzeros()
            .map(|(i, _, e)| (i, e.factor()))
            .collect();
        let mut cx = ExprCx {
            scalar: opts.scalar,
            runtime: rt,
            param: &param_of,
            temps: BTreeMap::new(),
        };
        let exprs: Vec<Expr> = entries.iter().map(|e| e.1.clone()).collect();
        let lets = cx.share(&exprs, "t");
        let sets = entries.iter().map(|(i, e)| {
            let v = cx.tokens(e);
            let i = proc_macro2::Literal::usize_unsuffixed(*i);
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
    };

    // ---- Model: hot functions first (they decide the coefficient fields) -----------
    let mut plan = Plan::new(der);
    let (rhs_body, rhs_cost) = emit_rhs(&mut plan);
    let (out_body, out_cost) = emit_output(&mut plan);
    let (acc_body, acc_cost) = emit_accelerations(&mut plan);
    let floor = sparse_floor(der);
    let dense = 4 * n * n + 2 * n * m;

    // Model::new: coefficients and the LDLᵀ factors of the coupled rows.
    let mut cx = ExprCx {
        scalar: opts.scalar,
        runtime: rt,
        param: &param_of,
        temps: BTreeMap::new(),
    };
    let coupled: Vec<usize> = (0..n).filter(|&i| plan.coupled[i]).collect();
    let mut mass_entries: Vec<Expr> = Vec::new();
    for &i in &coupled {
        for &j in &coupled {
            if j <= i {
                mass_entries.push(lin.mass.get(i, j).factor());
            }
        }
    }
    let mut all: Vec<Expr> = plan.fields.clone();
    all.extend(mass_entries.iter().cloned());
    let lets = cx.share(&all, "t");
    let mut new_stmts: Vec<TokenStream> = Vec::new();
    let mut struct_fields: Vec<TokenStream> = Vec::new();
    let mut init_fields: Vec<Ident> = Vec::new();
    for (k, e) in plan.fields.iter().enumerate() {
        let name = format_ident!("c{k}");
        let v = cx.tokens(e);
        new_stmts.push(quote!(let #name = #v;));
        let d = doc(&format!("`{e}`"));
        struct_fields.push(quote!(#d #name: Scalar,));
        init_fields.push(name);
    }
    let one = float_lit(1.0);
    for &j in &coupled {
        // d_j = m_jj − Σ_k l_jk² d_k
        let mjj = cx.tokens(&lin.mass.get(j, j).factor());
        let mut t = quote!(#mjj);
        for &k in coupled.iter().filter(|&&k| k < j && plan.lpat[j][k]) {
            let (l, d) = (format_ident!("l_{j}_{k}"), format_ident!("d_{k}"));
            t.extend(quote!(- #l * #l * #d));
        }
        let (d, dinv) = (format_ident!("d_{j}"), format_ident!("dinv_{j}"));
        new_stmts.push(quote!(let #d = #t; let #dinv = #one / #d;));
        struct_fields.push(quote!(#dinv: Scalar,));
        init_fields.push(dinv.clone());
        for &i in coupled.iter().filter(|&&i| i > j && plan.lpat[i][j]) {
            let mij = lin.mass.get(i, j).factor();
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
            new_stmts.push(quote!(let #l = (#t) * #dinv;));
            struct_fields.push(quote!(#l: Scalar,));
            init_fields.push(l);
        }
    }
    // try_new's checks: the diagonal of uncoupled rows, the pivots of coupled rows.
    let checks: Vec<TokenStream> = (0..n)
        .map(|i| {
            let il = proc_macro2::Literal::usize_unsuffixed(i);
            let v = if plan.coupled[i] {
                let d = format_ident!("dinv_{i}");
                quote!(model.#d)
            } else {
                quote!(mass[#il][#il])
            };
            let zero = float_lit(0.0);
            quote! {
                if !(#v > #zero && #v < Scalar::INFINITY) {
                    return Err(MassNotPositiveDefinite { coordinate: #il });
                }
            }
        })
        .collect();

    let mass_binding = if plan.coupled.iter().all(|c| *c) {
        quote!()
    } else {
        quote!(let mass = mass(p);)
    };
    let probe_inputs = if m == 0 {
        quote!()
    } else {
        let (zero, one) = (float_lit(0.0), float_lit(1.0));
        quote! {
            let zx = [#zero; N_STATES];
            let mut e = [#zero; N_INPUTS];
            for k in 0..N_INPUTS {
                e[k] = #one;
                let col = self.rhs(&zx, &e);
                let out = self.output(&zx, &e);
                e[k] = #zero;
                for i in 0..N_STATES {
                    ss.b[i][k] = col[i];
                    ss.d[i][k] = out[i];
                }
            }
        }
    };
    let mut model_doc_text = model.doc.join("\n");
    if !model.warnings.is_empty() {
        // A proc-macro cannot emit warnings on stable: they go into the docs.
        model_doc_text.push_str("\n\nWarnings about the model:\n");
        for w in &model.warnings {
            model_doc_text.push_str(&format!("\n- {}", w.message));
        }
    }
    let model_doc = doc(&model_doc_text);
    let track = match &opts.track {
        Some(path) => quote! {
            // Rebuild when the model file changes.
            const _: &str = include_str!(#path);
        },
        None => quote!(),
    };
    let nf_lit = proc_macro2::Literal::usize_unsuffixed(plan.fields.len());
    let rhs_doc = doc(&format!(
        "ẋ = A x + B u, exploiting the structure: {} multiplications and {} additions \
         (a sparse A·x + B·u takes {floor} multiply-adds, the dense product {dense}).",
        rhs_cost.mul, rhs_cost.add
    ));
    let out_doc = doc(&format!(
        "y = C x + D u = [q ; q̇] ({} multiplications, {} additions).",
        out_cost.mul, out_cost.add
    ));
    let acc_doc = doc(&format!(
        "The second-order form q̈ = M⁻¹(E0 u + E1 u̇ − C q̇ − K q), for callers who know u̇ \
         ({} multiplications, {} additions).",
        acc_cost.mul, acc_cost.add
    ));
    let half = float_lit(0.5);
    let two = float_lit(2.0);
    let sixth = float_lit(1.0 / 6.0);
    let zero = float_lit(0.0);
    let scalar_doc = match opts.scalar {
        Scalar::F64 => " The scalar type of this module (`f64`).",
        Scalar::F32 => " The scalar type of this module (`f32`, for single-precision FPUs).",
    };
    let model_name = model.name.as_str();
    let usize_lit = |k: usize| proc_macro2::Literal::usize_unsuffixed(k);
    let (n_lit, m_lit, ns_lit, np_lit) = (
        usize_lit(n),
        usize_lit(m),
        usize_lit(ns),
        usize_lit(n_params),
    );

    let tokens = quote! {
        #model_doc
        ///
        /// Generated by symdyn: allocation-free, `no_std`, no panics.
        #[allow(
            non_snake_case,
            clippy::excessive_precision,
            clippy::unreadable_literal,
        )]
        pub mod #module {
            #track

            #[doc = #scalar_doc]
            pub type Scalar = #ty;

            /// Name of the model.
            pub const MODEL: &str = #model_name;
            /// Number of generalized coordinates q.
            pub const N_COORDINATES: usize = #n_lit;
            /// Number of inputs u.
            pub const N_INPUTS: usize = #m_lit;
            /// Number of states x (and outputs y): 2 × [`N_COORDINATES`].
            pub const N_STATES: usize = #ns_lit;
            /// Number of parameters.
            pub const N_PARAMETERS: usize = #np_lit;
            /// Names of the coordinates, in order.
            pub const COORDINATES: [&str; N_COORDINATES] = [#(#coord_names),*];
            /// Names of the inputs, in order.
            pub const INPUTS: [&str; N_INPUTS] = [#(#input_names),*];
            /// Names of the outputs y = [q ; q̇] (and of the states' physical meaning).
            pub const STATES: [&str; N_STATES] = [#(#state_names),*];
            /// Names of the parameters, in the order of [`Params`]' fields.
            pub const PARAMETERS: [&str; N_PARAMETERS] = [#(#param_names),*];

            /// Parameters of the model; `Default` gives the model's values.
            #[derive(Clone, Copy, Debug, PartialEq)]
            #serde_attr
            pub struct Params {
                #(#fields)*
            }

            impl Params {
                /// The model's default values.
                pub const DEFAULT: Params = Params { #(#defaults)* };

                /// The value of the parameter called `name`.
                #[must_use]
                pub fn get(&self, name: &str) -> Option<Scalar> {
                    match name {
                        #(#param_names => Some(self.#param_ids),)*
                        _ => None,
                    }
                }

                /// Sets the parameter called `name`; `false` if there is none.
                pub fn set(&mut self, name: &str, value: Scalar) -> bool {
                    match name {
                        #(#param_names => self.#param_ids = value,)*
                        _ => return false,
                    }
                    true
                }

                /// The values in [`PARAMETERS`] order.
                #[must_use]
                pub fn to_array(&self) -> [Scalar; N_PARAMETERS] {
                    [#(self.#param_ids),*]
                }
            }

            impl Default for Params {
                fn default() -> Params {
                    Params::DEFAULT
                }
            }

            #mass_fn
            #damping_fn
            #stiffness_fn
            #e0_fn
            #e1_fn
            #static_fn

            /// State space ẋ = A x + B u, y = C x + D u with x = [q ; q̇ − M⁻¹E1 u].
            #[derive(Clone, Copy, Debug, PartialEq)]
            pub struct StateSpace {
                pub a: [[Scalar; N_STATES]; N_STATES],
                pub b: [[Scalar; N_INPUTS]; N_STATES],
                pub c: [[Scalar; N_STATES]; N_STATES],
                pub d: [[Scalar; N_INPUTS]; N_STATES],
            }

            /// The state-space matrices at `p` (see [`Model::state_space`]).
            #[must_use]
            pub fn state_space(p: &Params) -> StateSpace {
                Model::new(p).state_space()
            }

            /// M is not positive definite at the parameters: the row of `coordinate` fails.
            #[derive(Clone, Copy, Debug, PartialEq, Eq)]
            pub struct MassNotPositiveDefinite {
                /// Index into [`COORDINATES`].
                pub coordinate: usize,
            }

            impl MassNotPositiveDefinite {
                /// Name of the coordinate whose row fails.
                pub fn name(&self) -> &'static str {
                    match COORDINATES.get(self.coordinate) {
                        Some(n) => n,
                        None => "",
                    }
                }
            }

            impl ::core::fmt::Display for MassNotPositiveDefinite {
                fn fmt(&self, f: &mut ::core::fmt::Formatter<'_>) -> ::core::fmt::Result {
                    write!(f, "the mass matrix is not positive definite: the row of coordinate `{}` fails", self.name())
                }
            }

            /// The linear model at fixed parameters: every quantity that depends on the
            /// parameters only is computed once, in [`Model::new`].
            #[derive(Clone, Copy, Debug, PartialEq)]
            pub struct Model {
                params: Params,
                #(#struct_fields)*
            }

            impl Model {
                /// Number of precomputed coefficients.
                pub const N_COEFFICIENTS: usize = #nf_lit;

                /// Precomputes the coefficients at `p`. Does not check M: at parameters where
                /// M is not positive definite the results are not finite (no panic); use
                /// [`Model::try_new`] to check.
                #[must_use]
                pub fn new(p: &Params) -> Model {
                    #(#lets)*
                    #(#new_stmts)*
                    Model { params: *p, #(#init_fields),* }
                }

                /// [`Model::new`], checking that M is positive definite.
                pub fn try_new(p: &Params) -> Result<Model, MassNotPositiveDefinite> {
                    let model = Model::new(p);
                    #mass_binding
                    #(#checks)*
                    Ok(model)
                }

                /// The parameters this model was built with.
                pub fn params(&self) -> &Params {
                    &self.params
                }

                #rhs_doc
                #[inline]
                #[must_use]
                pub fn rhs(&self, x: &[Scalar; N_STATES], u: &[Scalar; N_INPUTS]) -> [Scalar; N_STATES] {
                    #rhs_body
                }

                #out_doc
                #[inline]
                #[must_use]
                pub fn output(&self, x: &[Scalar; N_STATES], u: &[Scalar; N_INPUTS]) -> [Scalar; N_STATES] {
                    #out_body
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
                ) -> [Scalar; N_COORDINATES] {
                    #acc_body
                }

                /// The state x = [q ; q̇ − M⁻¹E1 u] for physical q, q̇ at input u (the inverse
                /// of [`Model::output`]).
                #[must_use]
                pub fn state(&self, q: &[Scalar; N_COORDINATES], qd: &[Scalar; N_COORDINATES], u: &[Scalar; N_INPUTS]) -> [Scalar; N_STATES] {
                    // With x₂ = 0, output gives [q ; q̇] = [0 ; M⁻¹E1 u].
                    let mut x = self.output(&[#zero; N_STATES], u);
                    for (xi, qi) in x.iter_mut().zip(q.iter()) {
                        *xi = *qi;
                    }
                    for (xi, qdi) in x.iter_mut().skip(N_COORDINATES).zip(qd.iter()) {
                        *xi = *qdi - *xi;
                    }
                    x
                }

                /// One classical RK4 step of length `dt` with the input held constant over
                /// the step (zero-order hold, as a fixed-step control loop samples it).
                #[inline]
                #[must_use]
                pub fn step_rk4(&self, x: &[Scalar; N_STATES], u: &[Scalar; N_INPUTS], dt: Scalar) -> [Scalar; N_STATES] {
                    self.step_rk4_varying(x, u, u, u, dt)
                }

                /// One classical RK4 step of length `dt` with the input taken at the stage
                /// times: `u0` at t, `u_half` at t + dt/2, `u1` at t + dt (fourth order for
                /// a smooth input).
                #[must_use]
                pub fn step_rk4_varying(
                    &self,
                    x: &[Scalar; N_STATES],
                    u0: &[Scalar; N_INPUTS],
                    u_half: &[Scalar; N_INPUTS],
                    u1: &[Scalar; N_INPUTS],
                    dt: Scalar,
                ) -> [Scalar; N_STATES] {
                    let h = #half * dt;
                    let k1 = self.rhs(x, u0);
                    let k2 = self.rhs(&axpy(x, h, &k1), u_half);
                    let k3 = self.rhs(&axpy(x, h, &k2), u_half);
                    let k4 = self.rhs(&axpy(x, dt, &k3), u1);
                    let w = dt * #sixth;
                    let mut out = *x;
                    for (((o, a), b), (c, d)) in out.iter_mut().zip(k1.iter()).zip(k2.iter()).zip(k3.iter().zip(k4.iter())) {
                        *o += w * (*a + #two * (*b + *c) + *d);
                    }
                    out
                }

                /// A, B, C, D at this model's parameters (A and B by probing [`Model::rhs`]
                /// with unit vectors; exact for this linear map up to rounding).
                #[must_use]
                pub fn state_space(&self) -> StateSpace {
                    let mut ss = StateSpace {
                        a: [[#zero; N_STATES]; N_STATES],
                        b: [[#zero; N_INPUTS]; N_STATES],
                        c: [[#zero; N_STATES]; N_STATES],
                        d: [[#zero; N_INPUTS]; N_STATES],
                    };
                    let zu = [#zero; N_INPUTS];
                    let mut e = [#zero; N_STATES];
                    for j in 0..N_STATES {
                        e[j] = #one;
                        let col = self.rhs(&e, &zu);
                        let out = self.output(&e, &zu);
                        e[j] = #zero;
                        for i in 0..N_STATES {
                            ss.a[i][j] = col[i];
                            ss.c[i][j] = out[i];
                        }
                    }
                    #probe_inputs
                    ss
                }
            }

            #[inline]
            fn axpy(x: &[Scalar; N_STATES], h: Scalar, k: &[Scalar; N_STATES]) -> [Scalar; N_STATES] {
                let mut out = *x;
                for (o, ki) in out.iter_mut().zip(k.iter()) {
                    *o += h * *ki;
                }
                out
            }
        }
    };
    Ok(tokens)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Expr, Func};

    fn tokens(e: &Expr, scalar: Scalar) -> String {
        let rt = quote!(rt);
        let param = |name: &str| {
            let id = format_ident!("{name}");
            quote!(p.#id)
        };
        let cx = ExprCx {
            scalar,
            runtime: &rt,
            param: &param,
            temps: BTreeMap::new(),
        };
        cx.tokens(e).to_string()
    }

    #[test]
    fn integer_powers_are_multiplications_and_rationals_literals() {
        let x = Expr::var("x");
        assert_eq!(tokens(&x.powi(2), Scalar::F64), "p . x * p . x");
        assert_eq!(tokens(&x.powi(-1), Scalar::F64), "1.0 / p . x");
        let half_x = Expr::mul([Expr::rational(1, 2), x.clone()]);
        assert_eq!(tokens(&half_x, Scalar::F64), "0.5 * p . x");
        let third = Expr::mul([Expr::rational(1, 3), x.clone()]);
        assert_eq!(tokens(&third, Scalar::F64), "0.3333333333333333 * p . x");
        // x^9 by squaring: b1, b2, b4, b8 and one product.
        let t = tokens(&x.powi(9), Scalar::F64);
        assert!(t.contains("let b8 = b4 * b4"), "{t}");
        assert!(!t.contains("powi"), "{t}");
    }

    #[test]
    fn other_powers_and_functions_call_libm_for_the_scalar() {
        let (s, n) = (Expr::var("s0"), Expr::var("n"));
        let e = Expr::pow(s.clone(), Expr::add([n.clone(), Expr::int(-1)]));
        assert_eq!(tokens(&e, Scalar::F64), "rt :: pow (p . s0 , p . n - 1.0)");
        assert_eq!(tokens(&e, Scalar::F32), "rt :: powf (p . s0 , p . n - 1.0)");
        assert_eq!(tokens(&s.sqrt(), Scalar::F64), "rt :: sqrt (p . s0)");
        let ln = Expr::func(Func::Ln, s.clone());
        assert_eq!(tokens(&ln, Scalar::F32), "rt :: logf (p . s0)");
    }

    #[test]
    fn differences_and_negations() {
        let (a, b) = (Expr::var("a"), Expr::var("b"));
        assert_eq!(tokens(&a.sub(&b), Scalar::F64), "p . a - p . b");
        assert_eq!(tokens(&a.neg(), Scalar::F64), "- p . a");
        let e = Expr::mul([a.clone(), Expr::add([a.clone(), b.clone()])]);
        assert_eq!(tokens(&e, Scalar::F64), "p . a * (p . a + p . b)");
    }

    #[test]
    fn common_subexpressions_are_bound_once() {
        let (a, b, c) = (Expr::var("a"), Expr::var("b"), Expr::var("c"));
        let inv_a = Expr::pow(a.clone(), Expr::int(-1));
        let e1 = Expr::mul([b.clone(), inv_a.clone()]);
        let e2 = Expr::mul([c.clone(), inv_a.clone()]);
        let rt = quote!(rt);
        let param = |name: &str| {
            let id = format_ident!("{name}");
            quote!(p.#id)
        };
        let mut cx = ExprCx {
            scalar: Scalar::F64,
            runtime: &rt,
            param: &param,
            temps: BTreeMap::new(),
        };
        let lets = cx.share(&[e1.clone(), e2.clone()], "t");
        assert_eq!(lets.len(), 1);
        assert_eq!(lets[0].to_string(), "let t0 = 1.0 / p . a ;");
        assert_eq!(cx.tokens(&e1).to_string(), "t0 * p . b");
    }

    const OSCILLATORS: &str = "
        model pair;
        param m = 2 [kg];
        param k = 8 [N/m];
        param c = 0.5 [N*s/m];
        coord x1 [m];
        coord x2 [m];
        input y1 [m];
        input y2 [m];
        T = 1/2*m*dot(x1)^2 + 1/2*m*dot(x2)^2;
        V = 1/2*k*(x1 - y1)^2 + 1/2*k*(x1 - y2)^2 + 1/2*k*(x2 - x1)^2;
        D = 1/2*c*(dot(x1) - dot(y1))^2;
    ";

    #[test]
    fn rows_group_equal_coefficients_and_share_sums() {
        let der = crate::derive_source("pair", OSCILLATORS).unwrap();
        let out = emit(&der, &Options::default()).unwrap().to_string();
        // E0[x1, y1] = E0[x1, y2] = k: one multiplication by k/m of (y1 + y2).
        assert!(out.contains("let s0 = u_y1 + u_y2 ;"), "{out}");
        let c = costs(&der);
        // w: c/m·y1 (1); a_x1: k/m·(x2 + y1 + y2) — equal coefficients of K and E0 in one
        // group —, 3k/m·x1, c/m·qd_x1 (3); a_x2: k/m·(x1 − x2) (1).
        assert_eq!(c.rhs.mul, 1 + 3 + 1, "{c:?}");
        assert!(out.contains("u_y1 + u_y2"), "{out}");
        assert_eq!(c.dense, 4 * 4 + 2 * 2 * 2);
    }

    #[test]
    fn the_planter_beats_the_sparse_floor() {
        let root = env!("CARGO_MANIFEST_DIR");
        let der = crate::derive_file(std::path::Path::new(&format!(
            "{root}/../models/shallot_planter.sdm"
        )))
        .unwrap();
        let c = costs(&der);
        assert_eq!(c.sparse_floor, 116);
        assert_eq!(c.dense, 416);
        assert!(c.rhs.mul <= 60, "{c:?}");
        assert!(c.rhs.mul + c.rhs.add < 2 * c.sparse_floor, "{c:?}");
    }

    #[test]
    fn rust_keywords_become_raw_identifiers_and_reserved_names_errors() {
        assert_eq!(name_ident("type").unwrap().to_string(), "r#type");
        assert_eq!(name_ident("m1").unwrap().to_string(), "m1");
        assert!(name_ident("self").is_err());
    }
}
