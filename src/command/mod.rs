//! The commands the binary runs itself, one module each (`analyze`, `diff`, `calibrate`
//! and `sweep` are the library's `symdyn::*::cli`), with the binary's error type, its
//! help texts and the loading every command shares. Commands never import each other.

pub mod check;
pub mod derive;
pub mod emit;
pub mod error;
pub mod fmu;
pub mod help;
pub mod loading;
