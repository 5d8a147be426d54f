//! Unit tests of items the crate keeps to itself: the symbolic engine (derivatives,
//! canonical forms, round trips, jets), the cost of nested `let`s (shared nodes visited
//! once, the jets' work counted) and the planter's hand-checked entries (compared in
//! canonical form). The tests of model-dsl's surface are in `model-dsl/tests`.

mod engine;
mod planter_entries;
#[cfg(feature = "numeric")]
mod shared_lets;
