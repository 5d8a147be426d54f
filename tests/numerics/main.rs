//! Library-level numeric checks that need the symdyn crate: the derivation against an
//! independent hand assembly, `--equilibrium` and `--freeze` against independent
//! computations, eigenvalue sensitivities against finite differences, the analysis's
//! fast paths (Hessenberg FRF, modal simulation, eigenvector paths) against the dense
//! ones, and large (sparse) models against dense computations. The checks that need
//! model-dsl only are in `model-dsl/tests/derivation`.

#[path = "../support/mod.rs"]
mod support;

mod classical;
mod equilibrium;
mod freeze;
mod frf;
mod large_models;
mod modal;
mod planter_independent;
mod sensitivities;
mod sim;
