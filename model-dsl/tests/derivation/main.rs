//! The derivation's numbers (model-dsl alone): eigenvalues (faer against nalgebra), the
//! planter's hand-checked entries, the sparse state space against the dense one, and the
//! printers' stability verdict.

#[path = "../../../tests/support/chain.rs"]
mod chain;

mod base_motion;
mod eigen;
mod modal;
mod sparse;
