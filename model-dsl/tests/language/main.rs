//! The model language: what a model means (`meaning`), its units, parameter files, the
//! cost of nested `let`s, no panic on any input, and the README's model.

mod meaning;
mod no_panic;
mod params;
mod readme;
mod shared_lets;
mod units;
