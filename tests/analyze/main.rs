//! `symdyn analyze` and the analysis library (`symdyn::analysis`): the binary end to end
//! on the planter and a quarter car, the library's stages against independent
//! computations, the claims, the study's cost and tracks, the report's sections, the
//! output directory and the streamed outputs.

#[path = "../support/mod.rs"]
mod support;

mod claims;
mod cost;
mod dump;
mod end_to_end;
mod force_excitation;
mod library;
mod outdir;
mod sections;
mod streamed;
mod tracks;
