//! Unit tests of items the crate keeps to itself: the symbolic engine (derivatives,
//! canonical forms, round trips, jets) and the cost of nested `let`s (shared nodes visited
//! once, the jets' work counted). The tests of model-dsl's surface are in `model-dsl/tests`.

mod engine;
#[cfg(feature = "numeric")]
mod shared_lets;
