//! symdyn's model language, symbolic engine, derivation and printers.
//!
//! Data flow: text → tokens (`proc_macro2`) → AST (`syntax`) → symbolic model
//! ([`Model`], checked by `validate`) → linearized matrices (`linearize`, via `jet`)
//! → numeric matrices and state space ([`numeric`]) → printers ([`output`]).
//!
//! Architecture invariant: this crate never depends on `proc_macro`; it works on
//! `proc_macro2` tokens so that the CLI and the proc-macro share every stage.
//!
//! # Example: model text → eigenvalues → printers → emitter
//!
//! A mass `m` on a spring `k` and damper `c` to a moving base `y` (1 DOF). Its equation
//! is m x'' + c x' + k x = k y + c y', so ω = √(k/m), ζ = c / (2√(km)) and the
//! eigenvalues are λ = −ζω ± iω√(1−ζ²).
//!
//! ```
//! use model_dsl::output::{Format, render};
//! use model_dsl::numeric::{Stability, damping_ratio, natural_frequency_hz, stability};
//! use model_dsl::{ParamValues, derive_source, emit};
//!
//! let source = "
//!     model base_excited;
//!     param m = 2 [kg];
//!     param k = 800 [N/m];
//!     param c = 8 [N*s/m];
//!     coord x [m];
//!     input y [m];
//!     T = 1/2*m*dot(x)^2;
//!     V = 1/2*k*(x - y)^2;
//!     D = 1/2*c*dt(x - y)^2;
//! ";
//! let der = derive_source("base_excited.sdm", source)?;
//!
//! // Numbers: the defaults with `k` overridden, then M, C, K, E0, E1 and G.
//! let mut overrides = ParamValues::new();
//! overrides.insert("k".into(), 1800.0);
//! let sys = der.linear_system(&overrides)?;
//! assert_eq!((sys.m[(0, 0)], sys.c[(0, 0)], sys.k[(0, 0)]), (2.0, 8.0, 1800.0));
//! assert_eq!((sys.e0[(0, 0)], sys.e1[(0, 0)]), (1800.0, 8.0));
//!
//! // State space x = [q ; q̇ − M⁻¹E1 u] and its eigenvalues (+im first).
//! let ss = sys.state_space()?;
//! let eig = ss.eigenvalues()?;
//! let (m, k, c) = (2.0_f64, 1800.0_f64, 8.0_f64);
//! let omega = (k / m).sqrt();
//! let zeta = c / (2.0 * (k * m).sqrt());
//! let (re, im) = (-zeta * omega, omega * (1.0 - zeta * zeta).sqrt());
//! assert_eq!(eig.len(), 2);
//! assert!((eig[0].re - re).abs() < 1e-12 && (eig[0].im - im).abs() < 1e-12);
//! assert!((eig[1].re - re).abs() < 1e-12 && (eig[1].im + im).abs() < 1e-12);
//!
//! // Modal quantities and the stability verdict.
//! let two_pi = 2.0 * std::f64::consts::PI;
//! assert!((natural_frequency_hz(eig[0]) - omega / two_pi).abs() < 1e-12);
//! assert!((damping_ratio(eig[0]).unwrap() - zeta).abs() < 1e-12);
//! let (max_re, verdict) = stability(&eig);
//! assert!((max_re - re).abs() < 1e-12);
//! assert_eq!(verdict, Stability::AsymptoticallyStable);
//!
//! // A printer: the text report.
//! let text = render(&der, &overrides, Format::Text)?;
//! assert!(text.contains("base_excited"));
//!
//! // The emitter: the allocation-free Rust module as tokens.
//! let module = emit::emit(&der, &emit::Options::default())?;
//! let code = module.to_string();
//! assert!(!code.is_empty());
//! assert!(code.contains("pub fn rhs"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]
// A `pub` item is one the crate root reaches: the rest is `pub(crate)`, so that the `pub`
// items in the text are the crate's surface (`.ci/public-items` counts them).
#![deny(unreachable_pub)]
// Without `numeric` (the proc-macro's build) the helpers only the printers and the
// numeric layer call are unused; the default build, a superset, still reports dead code.
#![cfg_attr(not(feature = "numeric"), allow(dead_code))]

// Layers, lowest first (`.ci/layers` checks that a module imports only from its own
// layer or lower ones): base → sym → lang → linear → numeric → print / emit.
// base
mod diagnostic;
pub mod embed;
pub mod input;
pub mod names;
pub mod number_style;
// sym
mod expr;
pub(crate) mod jet;
// lang
pub(crate) mod builder;
pub mod canned;
mod model;
mod syntax;
pub(crate) mod units;
pub(crate) mod validate;
// linear
mod blame;
mod derivation;
pub(crate) mod linearize;
pub mod matrices;
pub mod reduce;
// numeric
#[cfg(feature = "numeric")]
pub mod numeric;
// print and emit
pub mod emit;
#[cfg(feature = "numeric")]
pub mod output;

// The front door and the language's types, each by one path: the crate root.
pub use derivation::{
    Derivation, OperatingPoint, derive_file, derive_source, derive_tokens, parse_expr_str,
    stage_timings,
};
pub use diagnostic::{Diagnostic, Error, SourceFile, TextPos};
pub use expr::{EvalError, Expr, Symbol};
pub use model::{Energy, InputKind, Model, ParamValues, TermOf};

#[cfg(test)]
mod tests;
