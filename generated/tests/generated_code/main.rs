//! The generated code (`generated`, `symdyn_codegen::model!`): no allocation, the
//! matrices and state space against model-dsl's runtime derivation, RK4, serde of
//! `Params`, the names Rust reads specially (`gen`, `p`, NFC), and the firmware on an
//! emulated Cortex-M4F against the host.

mod alloc;
mod base_motion;
mod firmware;
mod matrices;
mod names;
mod no_cancellation;
mod params_serde;
mod rk4;
