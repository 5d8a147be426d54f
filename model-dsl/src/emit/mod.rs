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
//! With base motion (E2 ≠ 0) the state is x = [q − P u ; q̇ − P u̇ − F u] instead, and
//! `output` takes the input rates, `accelerations` the input accelerations
//! (`base_motion`); other models' code does not change.
//!
//! Only structurally nonzero entries appear; within a row, entries equal up to sign are
//! grouped (`kwf/m1 * (q1 + q2)`) and the signed sums shared between rows; coefficients
//! ±1 multiply nothing; numeric coefficients stay literals; every other coefficient is a
//! field of `Model`, computed in `Model::new` with common subexpressions shared. Rows
//! where M is diagonal get M⁻¹ folded into their coefficients; the other rows are solved
//! with an LDLᵀ factorization of M, unrolled over its structural pattern and computed in
//! `Model::new`.
//!
//! One job per module: `plan` (coupled rows, grouped terms, coefficient fields), `body`
//! (the statements of one hot function, operations counted and variables recorded while
//! they are written), `hot` (`rhs`, `output`, `accelerations`), `cost` (the cost model),
//! `coefficients` (`Model`'s fields and `Model::new`), `matrices` (the matrix functions),
//! `equilibrium` (the whole model's G and K at q*, for the FMU's Newton; not in the module),
//! `base_motion` (the hot functions and state-space items of a model with E2 ≠ 0),
//! `params` (`Params`), `names` (identifiers and constants), `shell` (the module and
//! `Model`'s API), `expr` (expressions → Rust), and `support.rs`: the model-independent
//! code (RK4, state packing, probing), written once (see [`Runtime`]).

mod base_motion;
mod body;
mod coefficients;
mod cost;
mod doc;
mod equilibrium;
mod expr;
mod hot;
mod matrices;
mod names;
mod params;
mod plan;
mod shell;
mod size;
// The generated code's support: its items are `pub` there, compiled here for its tests.
#[cfg(test)]
#[allow(unreachable_pub)]
mod support;
#[cfg(test)]
mod support_tests;

use cost::Costs;
#[cfg(test)]
use cost::costs;
pub use equilibrium::equilibrium_items;

use crate::derivation::Derivation;
use crate::diagnostic::Error;
use expr::ExprCx;
use proc_macro2::{Delimiter, TokenStream, TokenTree};
use quote::quote;
use std::str::FromStr;

/// The scalar type of the generated code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Scalar {
    /// `f64`
    #[default]
    F64,
    /// `f32`, for single-precision FPUs
    F32,
}

impl FromStr for Scalar {
    type Err = Error;

    /// `f64` or `f32`.
    fn from_str(s: &str) -> Result<Scalar, Error> {
        match s {
            "f64" => Ok(Scalar::F64),
            "f32" => Ok(Scalar::F32),
            _ => Err(Error::message(format!(
                "expected `f64` or `f32`, found `{s}`"
            ))),
        }
    }
}

/// Where the generated code finds `libm`'s functions (`pow`, `sqrt`, `sin`, …) and the
/// model-independent support (RK4, state packing, probing; [`support_items`]).
#[derive(Clone, Debug, Default)]
pub enum Runtime {
    /// `::symdyn_codegen::rt`: both, written once in `symdyn-codegen` (the default, and
    /// what the proc-macro uses).
    #[default]
    Codegen,
    /// A module with `libm`'s functions only (e.g. `::libm`), for a crate that does not
    /// depend on `symdyn-codegen`: the support is emitted into the generated module, once,
    /// as `mod support`.
    Libm(TokenStream),
}

impl Runtime {
    /// The runtime at `path`: [`Runtime::Codegen`] for `::symdyn_codegen::rt` (with or
    /// without the leading `::`), else [`Runtime::Libm`].
    pub fn at(path: TokenStream) -> Runtime {
        let text = path.to_string().replace(' ', "");
        if text.trim_start_matches("::") == "symdyn_codegen::rt" {
            Runtime::Codegen
        } else {
            Runtime::Libm(path)
        }
    }

    /// The path of the module with `libm`'s functions.
    fn libm(&self) -> TokenStream {
        match self {
            Runtime::Codegen => quote!(::symdyn_codegen::rt),
            Runtime::Libm(path) => path.clone(),
        }
    }

    /// The path of the support, as the generated module's items refer to it.
    fn support(&self) -> TokenStream {
        match self {
            Runtime::Codegen => quote!(::symdyn_codegen::rt::support),
            Runtime::Libm(_) => quote!(support),
        }
    }

    /// `mod support { … }` when the support is emitted into the module.
    fn inline_support(&self) -> TokenStream {
        match self {
            Runtime::Codegen => quote!(),
            Runtime::Libm(_) => {
                let items = support_items();
                quote! {
                    /// Model-independent support (RK4, state packing, probing), from
                    /// symdyn's one template.
                    mod support {
                        #items
                    }
                }
            }
        }
    }
}

/// The items of the model-independent support (`emit/support.rs`), as tokens: what
/// `symdyn_codegen::rt::support` expands and what [`Runtime::Libm`] puts into a module.
pub fn support_items() -> TokenStream {
    const SOURCE: &str = include_str!("support.rs");
    match TokenStream::from_str(SOURCE) {
        Ok(tokens) => without_inner_attributes(tokens),
        Err(e) => {
            // Only reachable if support.rs stops lexing, which its own build excludes.
            let msg = format!("symdyn: the support module does not lex: {e}");
            quote!(compile_error!(#msg);)
        }
    }
}

/// The tokens after the leading inner attributes (`#![…]`; a `//!` comment lexes as
/// `#![doc = …]`): a file's items, which fit into any module, also one a macro expands.
/// Lexing and dropping them, instead of parsing the file as items, keeps syn's `full`
/// feature out of the proc-macro's build.
fn without_inner_attributes(tokens: TokenStream) -> TokenStream {
    let tokens: Vec<TokenTree> = tokens.into_iter().collect();
    let mut start = 0;
    while let [
        TokenTree::Punct(hash),
        TokenTree::Punct(bang),
        TokenTree::Group(g),
        ..,
    ] = &tokens[start..]
        && hash.as_char() == '#'
        && bang.as_char() == '!'
        && g.delimiter() == Delimiter::Bracket
    {
        start += 3;
    }
    tokens[start..].iter().cloned().collect()
}

/// What to generate.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// The scalar type.
    pub scalar: Scalar,
    /// Module name; the model's name when `None`.
    pub module: Option<String>,
    /// Derive `serde::{Serialize, Deserialize}` for `Params` behind the `serde` feature of
    /// the crate that expands the code (`#[cfg_attr(feature = "serde", …)]`).
    pub serde: bool,
    /// Where `libm`'s functions and the support come from.
    pub runtime: Runtime,
    /// A file to track with `include_str!` so that editing it rebuilds the crate.
    pub track: Option<String>,
}

/// The generated module for a derived model.
pub fn emit(der: &Derivation, opts: &Options) -> Result<TokenStream, Error> {
    size::check(der)?;
    let names = names::ParamNames::new(der)?;
    let params = params::params(der, &names, opts.serde)?;
    let libm = opts.runtime.libm();
    let read = |name: &str| names.read(name);
    let cx = || ExprCx::new(opts.scalar, &libm, &read);
    // The hot functions first: they decide the coefficient fields of `Model`.
    let mut plan = plan::Plan::new(der);
    let hot = if der.lin.base_motion() {
        base_motion::hot(&mut plan)
    } else {
        hot::Hot::new(&mut plan)
    };
    let pieces = shell::Pieces {
        module: names::name_ident(opts.module.as_deref().unwrap_or(&der.model.name))?,
        constants: names::constants(der),
        params,
        matrices: matrices::matrix_functions(der, &cx),
        costs: Costs::of(der, &hot),
        hot,
        coefficients: coefficients::Coefficients::new(&plan, cx()),
        try_new: coefficients::try_new_body(&plan, &opts.runtime.support()),
    };
    Ok(shell::module(der, opts, pieces))
}

#[cfg(test)]
mod tests {
    use super::*;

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
        // group —, 3k/m·x1, c/m·qd_x1 (3); a_x2: k/m·(x1 − x2) (1). The rows are computed
        // in pairs: x2's w and two terms of a_x2 are padding.
        assert_eq!(c.rhs.mul - c.rhs.pad, 1 + 3 + 1, "{c:?}");
        assert_eq!(c.rhs.pad, 1 + 2, "{c:?}");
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
        assert!(c.rhs.mul - c.rhs.pad <= 60, "{c:?}");
        assert_eq!(c.rhs.pad, 5, "{c:?}");
        assert!(c.rhs.mul + c.rhs.add < 2 * c.sparse_floor, "{c:?}");
    }

    /// Base motion: the sparse floor counts B of the shifted inputs (E1 − C P, E0 − K P):
    /// for the relative shear building M⁻¹K and M⁻¹C have 7 nonzeros each, and B's two
    /// columns of 3 (E0 = E1 = 0, but P = M⁻¹E2 reaches every floor); the generated
    /// `output` takes `ud`.
    #[test]
    fn base_motion_counts_the_shifted_inputs_and_takes_the_rates() {
        let root = env!("CARGO_MANIFEST_DIR");
        let path = format!("{root}/../tests/fixtures/base_motion/shear_relative.sdm");
        let der = crate::derive_file(std::path::Path::new(&path)).unwrap();
        assert_eq!(costs(&der).sparse_floor, 7 + 7 + 3 + 3);
        let out = emit(&der, &Options::default()).unwrap().to_string();
        assert!(out.contains("ud : & [Scalar ; N_INPUTS]"), "{out}");
        assert!(out.contains("let q_y1 = xq_y1 + p_y1 ;"), "{out}");
    }

    /// The two rows of a pair are the same operations, in the same order, on the adjacent
    /// slots `c{2j}` and `c{2j+1}` (the variables aside): what lets the compiler compute
    /// them as one two-lane vector. Checked on every pair of `rhs` of the planter.
    #[test]
    fn the_rows_of_a_pair_are_the_same_operations_on_adjacent_slots() {
        let root = env!("CARGO_MANIFEST_DIR");
        let der = crate::derive_file(std::path::Path::new(&format!(
            "{root}/../models/shallot_planter.sdm"
        )))
        .unwrap();
        let out = emit(&der, &Options::default()).unwrap().to_string();
        let rhs = &out[out.find("fn rhs").unwrap()..out.find("fn output").unwrap()];
        // `self . c13` → slot pair 6 and lane 1; any other identifier → `v`.
        let shape = |stmt: &str| -> (String, Vec<usize>) {
            let (mut text, mut lanes) = (String::new(), Vec::new());
            for tok in stmt.split_whitespace().skip(2) {
                let t = match tok.strip_prefix('c').and_then(|k| k.parse::<usize>().ok()) {
                    Some(k) => {
                        lanes.push(k % 2);
                        format!("c{}", k / 2)
                    }
                    None if tok.starts_with(|c: char| c.is_alphabetic()) && tok != "self" => {
                        "v".to_owned()
                    }
                    None => tok.to_owned(),
                };
                text.push_str(&t);
                text.push(' ');
            }
            (text, lanes)
        };
        let stmts: Vec<&str> = rhs.split(';').map(str::trim).collect();
        let mut pairs = 0;
        for name in ["qd", "a"] {
            for (a, b) in [
                ("z1", "phi1"),
                ("theta1", "z2"),
                ("phi2", "theta2"),
                ("zt", "psi3"),
            ] {
                let find = |c: &str| {
                    let head = format!("let {name}_{c} =");
                    stmts
                        .iter()
                        .find(|s| s.starts_with(&head))
                        .copied()
                        .unwrap()
                };
                let ((sa, la), (sb, lb)) = (shape(find(a)), shape(find(b)));
                assert_eq!(sa, sb, "{}\n{}", find(a), find(b));
                assert!(la.iter().all(|&l| l == 0) && lb.iter().all(|&l| l == 1));
                assert!(!sa.contains(" - "), "signs are folded into the slots: {sa}");
                pairs += 1;
            }
        }
        assert_eq!(pairs, 8);
        assert!(out.contains("repr (C , align (16))"), "{out}");
    }

    #[test]
    fn support_items_are_the_items_of_the_parsed_file() {
        let file = syn::parse_file(include_str!("support.rs")).unwrap();
        assert!(!file.attrs.is_empty(), "support.rs has inner docs to drop");
        let items = &file.items;
        // Equal up to the spacing of punctuation (`|&d|`: lexed joint, printed alone).
        let squeeze = |t: TokenStream| t.to_string().replace(' ', "");
        assert_eq!(squeeze(support_items()), squeeze(quote!(#(#items)*)));
        assert!(squeeze(support_items()).starts_with("usecore::ops::"));
    }

    #[test]
    fn matrix_functions_and_their_docs_come_from_the_table() {
        let der = crate::derive_source("pair", OSCILLATORS).unwrap();
        let file: syn::File = syn::parse2(emit(&der, &Options::default()).unwrap()).unwrap();
        let syn::Item::Mod(module) = &file.items[0] else {
            panic!("one module")
        };
        let items = &module.content.as_ref().unwrap().1;
        for spec in der.lin.shown() {
            let f = items
                .iter()
                .find_map(|item| match item {
                    syn::Item::Fn(f) if f.sig.ident == spec.function => Some(f),
                    _ => None,
                })
                .unwrap_or_else(|| panic!("no function `{}`", spec.function));
            let docs: String = f
                .attrs
                .iter()
                .filter_map(|a| match &a.meta {
                    syn::Meta::NameValue(nv) => match &nv.value {
                        syn::Expr::Lit(syn::ExprLit {
                            lit: syn::Lit::Str(s),
                            ..
                        }) => Some(s.value()),
                        _ => None,
                    },
                    _ => None,
                })
                .collect::<Vec<_>>()
                .join("");
            assert!(
                docs.contains(&spec.definition()),
                "`{}` docs {docs:?} lack {}",
                spec.function,
                spec.definition()
            );
        }
    }

    /// A model of 120 000 parameters would generate about 34 MiB of code: refused before
    /// anything is generated, at the parameter past which the parameters alone exceed the
    /// limit, with the estimate and the limit.
    #[test]
    fn a_module_over_the_size_limit_is_refused_with_the_estimate() {
        let mut text = String::from("model big;\ncoord x [m];\nparam m = 1 [kg];\n");
        text.push_str("param k = 1 [N/m];\nT = 1/2*m*dot(x)^2;\nV = 1/2*k*x^2;\n");
        for i in 0..120_000 {
            text.push_str(&format!("param p{i} = 1;\n"));
        }
        let der = crate::derive_source("big.sdm", &text).unwrap();
        assert!(size::estimate(&der) > size::LIMIT);
        let e = emit(&der, &Options::default()).unwrap_err().to_string();
        assert!(
            e.contains("the generated module would be about 34 MiB, more than the limit of 32 MiB"),
            "{e}"
        );
        let line = 5 + (size::LIMIT / 300) as usize; // p0 on line 7 is parameter 2
        assert!(e.contains(&format!("big.sdm:{line}:7")), "{e}");
        assert!(e.contains("parameters: 120002"), "{e}");
    }
}
