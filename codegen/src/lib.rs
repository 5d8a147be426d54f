//! Code generation from symdyn models at compile time.
//!
//! ```ignore
//! symdyn_codegen::include_model!("models/shallot_planter.sdm");          // f64
//! symdyn_codegen::include_model!("models/shallot_planter.sdm", scalar = f32, module = planter_f32);
//! symdyn_codegen::model! {
//!     #[symdyn(scalar = f64)]   // optional
//!     model oscillator;
//!     param m = 1 [kg];
//!     param k = 4 [N/m];
//!     coord x [m];
//!     T = 1/2*m*dot(x)^2;
//!     V = 1/2*k*x^2;
//! }
//! ```
//!
//! Each expands to a module named after the model (or `module = name`) with `Params`,
//! name and size constants, the matrices as fixed-size arrays and a `Model` with `rhs`,
//! `output`, `accelerations` and RK4 steps — no heap, no panics, no `std`. Options:
//! `scalar = f64 | f32`, `module = name`, `serde` (derive `Serialize`/`Deserialize` for
//! `Params` behind the expanding crate's `serde` feature).
//!
//! Errors in the model become `compile_error!` at the offending token: in the macro
//! input for `model!`, and rendered with the file's line and column (at the path
//! literal) for `include_model!`. The file is tracked, so editing it rebuilds the crate.
//!
//! This crate is a thin facade: the macros live in `symdyn-codegen-macros`, the emitter in
//! `model_dsl::emit`, and [`rt`] is the runtime of generated code: `libm` re-exported so
//! that generated code can call `pow`, `sqrt`, `sin`, … in `no_std` without the user
//! depending on `libm`, and `rt::support`, the model-independent part of every generated
//! module (RK4 steps, state packing, the state space by probing, the pivot check),
//! generic over the scalar and the sizes, written once in `model-dsl/src/emit/support.rs`
//! and expanded here once.
#![no_std]

pub use symdyn_codegen_macros::{include_model, model};

/// Runtime of generated code: the `libm` functions (`pow`, `powf`, `sqrt`, …) and the
/// model-independent `support`.
#[doc(hidden)]
pub mod rt {
    pub use libm::*;

    /// The model-independent part of generated modules, generic over the scalar
    /// (`Real`: `f64`, `f32`) and the sizes.
    pub mod support {
        symdyn_codegen_macros::support!();
    }
}
