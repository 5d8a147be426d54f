//! `symdyn derive`: the linearized equations in one of the printers' formats.

use clap::{CommandFactory, ValueEnum};
use model_dsl::output::{Eigenvalues, Format, RenderOptions, render_with};
use std::path::Path;

use super::error::CliError;
use super::loading::{OperatingPoint, load};

#[derive(Clone, Copy, ValueEnum)]
pub enum FormatArg {
    Text,
    Latex,
    Markdown,
    Json,
    /// A MATLAB / GNU Octave script (`.m`).
    Matlab,
    /// A Python module (NumPy; python-control if installed).
    Python,
    /// The review page: one self-contained HTML file (MathML, inline SVG) with every
    /// entry's unit and the model lines it comes from.
    Html,
}

/// `derive --eigenvalues[=WHEN]`, as `--color[=WHEN]` of other tools: one option that
/// forces either way.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EigenvaluesArg {
    /// Up to 400 states (always with `--sensitivities`).
    Auto,
    /// At any size.
    Always,
    /// Never (not with `--sensitivities`, which needs them).
    Never,
}

/// The options of `symdyn derive` (the fields of `Command::Derive`).
pub struct DeriveOptions<'a> {
    pub model: &'a Path,
    pub format: FormatArg,
    pub params: Option<&'a Path>,
    pub at: &'a OperatingPoint,
    pub sensitivities: bool,
    pub eigenvalues: EigenvaluesArg,
}

/// Prints the derivation on stdout.
pub fn run(o: DeriveOptions) -> Result<(), CliError> {
    if o.sensitivities && o.eigenvalues == EigenvaluesArg::Never {
        crate::Cli::command()
            .error(
                clap::error::ErrorKind::ArgumentConflict,
                "`--sensitivities` needs the eigenvalues: it cannot be used with `--eigenvalues=never`",
            )
            .exit();
    }
    let progress = symdyn::progress::Transient::new("derive: parse and derive", false);
    let loaded = o.at.apply(load(o.model, o.params)?)?;
    progress.stage("derive: numbers and output");
    let format = match o.format {
        FormatArg::Text => Format::Text,
        FormatArg::Latex => Format::Latex,
        FormatArg::Markdown => Format::Markdown,
        FormatArg::Json => Format::Json,
        FormatArg::Matlab => Format::Matlab,
        FormatArg::Python => Format::Python,
        FormatArg::Html => Format::Html,
    };
    let eigenvalues = match o.eigenvalues {
        EigenvaluesArg::Auto => Eigenvalues::Auto,
        EigenvaluesArg::Always => Eigenvalues::Always,
        EigenvaluesArg::Never => Eigenvalues::Never,
    };
    let options = RenderOptions {
        sensitivities: o.sensitivities,
        eigenvalues,
    };
    let out = render_with(&loaded.derivation, &loaded.values, format, options)?;
    drop(progress);
    print!("{out}");
    Ok(())
}
