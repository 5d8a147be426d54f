//! What the test crates share, in one place: each crate of `tests/` includes this module
//! (`#[path = "../support/mod.rs"] mod support;`), the crates of `model-dsl/tests/` the
//! model-dsl-only file they need (`chain.rs`) by its path.
//!
//! - `analyze` — hand-assembled systems (planter, quarter car) for the analysis tests;
//! - `chain` — the N-mass chain model text of the large-model tests and benches;
//! - `cli` — running the `symdyn` binary in the package root;
//! - `export` — the models, state space and CI rule of the export consumers' tests;
//! - `planter` — the planter's matrices assembled by hand from the spec;
//! - `fmpy_driver.py` — the FMPy side of `tests/exports/fmu.rs`.

#![allow(dead_code, unused_imports)]

pub mod analyze;
pub mod chain;
pub mod cli;
pub mod export;
pub mod planter;
