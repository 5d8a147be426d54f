//! symdyn's model language, symbolic engine, derivation and printers.
//!
//! Data flow: text → tokens (`proc_macro2`) → AST (`syntax`) → symbolic model (`model`)
//! → linearized matrices (`derive`) → numeric matrices and state space (`numeric`)
//! → printers (`output`).

pub mod expr;
pub mod numeric;

pub use expr::{Expr, Func, Num, Symbol};
pub use numeric::{LinearSystem, NumericError, StateSpace};
