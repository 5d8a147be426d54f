//! The shallot planter union (8 coordinates, 10 inputs, 16 states) as allocation-free,
//! `no_std` Rust, generated at compile time from `models/shallot_planter.sdm` by
//! `symdyn_codegen::include_model!`. This is what firmware depends on.
//!
//! - [`shallot_planter`]: `f64` (the default),
//! - [`shallot_planter_f32`]: the same model in `f32`, for single-precision FPUs.
//!
//! ```
//! use generated::shallot_planter::{Model, Params, N_INPUTS, N_STATES};
//! let model = Model::new(&Params::default());
//! let mut x = [0.0; N_STATES];
//! let mut u = [0.0; N_INPUTS];
//! u[8] = 0.01; // 1 cm soil step under the planting head
//! for _ in 0..1000 {
//!     x = model.step_rk4(&x, &u, 1e-3);
//! }
//! let y = model.output(&x, &u);
//! assert!(y[6].abs() < 0.01); // planting head displacement zt
//! ```
#![no_std]

symdyn_codegen::include_model!("../models/shallot_planter.sdm", serde);
symdyn_codegen::include_model!(
    "../models/shallot_planter.sdm",
    scalar = f32,
    module = shallot_planter_f32
);
