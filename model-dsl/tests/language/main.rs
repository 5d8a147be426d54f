//! The model language: what a model means (`meaning`), its units, no panic on any input,
//! the README's model, `#[allow(unused)]` (`allow_unused`), names under Unicode
//! normalization (`names`), the stated operating point and the warning at a point that is
//! not an equilibrium (`operating_point`).

mod allow_unused;
mod meaning;
mod names;
mod no_panic;
mod operating_point;
mod readme;
mod units;
