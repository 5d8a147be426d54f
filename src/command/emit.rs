//! `symdyn emit`: the generated `no_std` Rust module on stdout.

use clap::ValueEnum;
use std::path::Path;

use super::error::CliError;
use super::loading::{OperatingPoint, load};

#[derive(Clone, Copy, ValueEnum)]
pub enum ScalarArg {
    F64,
    F32,
}

impl From<ScalarArg> for model_dsl::emit::Scalar {
    fn from(s: ScalarArg) -> Self {
        match s {
            ScalarArg::F64 => model_dsl::emit::Scalar::F64,
            ScalarArg::F32 => model_dsl::emit::Scalar::F32,
        }
    }
}

/// Prints the module emitted for `model` (at `at`) with `scalar` and `runtime`.
pub fn run(
    model: &Path,
    scalar: ScalarArg,
    runtime: &str,
    at: &OperatingPoint,
) -> Result<(), CliError> {
    let loaded = at.apply(load(model, None)?)?;
    let runtime = syn::parse_str::<syn::Path>(runtime).map_err(|source| CliError::Runtime {
        path: runtime.to_string(),
        source,
    })?;
    let opts = model_dsl::emit::Options {
        scalar: scalar.into(),
        runtime: model_dsl::emit::Runtime::at(quote::ToTokens::to_token_stream(&runtime)),
        ..Default::default()
    };
    let tokens = model_dsl::emit::emit(&loaded.derivation, &opts)?;
    let file = syn::parse2::<syn::File>(tokens).map_err(CliError::EmittedCode)?;
    print!("{}", prettyplease::unparse(&file));
    Ok(())
}
