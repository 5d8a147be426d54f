//! symdyn: the CLI's library — model loading and the analysis of linearized models.

pub mod analysis;
