//! symdyn's model language, symbolic engine, derivation and printers.
//!
//! Data flow: text → tokens (`proc_macro2`) → AST (`syntax`) → symbolic model (`model`)
//! → linearized matrices (`derive`) → numeric matrices and state space (`numeric`)
//! → printers (`output`).

pub mod numeric;

pub use numeric::{LinearSystem, NumericError, StateSpace};
