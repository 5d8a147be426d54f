//! The command line end to end, one module per command (or per concern of all commands):
//! the binary `symdyn` run on the models and fixtures, its output checked. `symdyn
//! analyze` has its own crate (`tests/analyze`), the exports run by their consumers
//! theirs (`tests/exports`).

#[path = "../support/mod.rs"]
mod support;

mod calibrate;
mod derive;
mod diff;
mod emit;
mod errors;
mod io;
mod mutation;
mod operating_point;
mod sweep;
mod sweep_shard;
