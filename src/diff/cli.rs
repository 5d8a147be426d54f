//! The `diff` subcommand: `symdyn diff OLD NEW` or `symdyn diff --rev REV FILE`.

use std::path::PathBuf;

use super::render::{DiffFormat, render};
use super::revision::read_at_revision;
use super::{DiffError, compare};
use crate::Loaded;

/// Output formats of `symdyn diff`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum DiffFormatArg {
    /// Terminal text.
    Text,
    /// Markdown, e.g. for a pull-request comment.
    Markdown,
    /// The review page: one self-contained HTML file, entries marked appeared,
    /// disappeared or changed.
    Html,
}

/// The exit codes of `symdyn diff`, shown by its `--help`.
pub const DIFF_EXIT_CODES: &str = "\
Exit codes (as the `diff` tool's):
  0  the derived equations are equal (same declarations, parameter values and entries)
  1  they differ
  2  an error: in a model, its parameters or its numbers, in git, or in the usage

Examples:
  symdyn diff models/shallot_planter.sdm tests/fixtures/planter_hitch_offset.sdm
  symdyn diff --rev HEAD~1 models/shallot_planter.sdm --format markdown
  symdyn diff --rev origin/main models/shallot_planter.sdm --format html > review.html";

#[derive(clap::Args, Debug, Clone)]
/// The arguments of `symdyn diff`.
pub struct DiffArgs {
    /// OLD NEW: two model files; with `--rev`, the one FILE compared with itself at REV.
    #[arg(required = true, num_args = 1..=2, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Compare FILE as it is with FILE at this git revision (`git show REV:path`, the path
    /// relative to the repository's root).
    #[arg(long, value_name = "REV")]
    pub rev: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: DiffFormatArg,
    /// Parameter values for both models (TOML or JSON, name → number).
    #[arg(long)]
    pub params: Option<PathBuf>,
}

/// What a `symdyn diff` run found (for the exit code).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The derived equations are equal.
    Equal,
    /// They differ.
    Differ,
}

/// Runs `symdyn diff`: prints the diff on stdout and the models' warnings on stderr.
pub fn run(args: &DiffArgs) -> Result<Outcome, DiffError> {
    let params = args.params.as_deref();
    let ((old, old_label), (new, new_label)): ((Loaded, String), (Loaded, String)) =
        match (&args.rev, args.files.as_slice()) {
            (Some(rev), [file]) => {
                let (spec, text) = read_at_revision(rev, file)?;
                let old = crate::load::load_source(&spec, &text, params)?;
                let new = crate::load(file, params)?;
                ((old, spec), (new, file.display().to_string()))
            }
            (None, [old, new]) => (
                (crate::load(old, params)?, old.display().to_string()),
                (crate::load(new, params)?, new.display().to_string()),
            ),
            (Some(_), _) => {
                return Err(DiffError::Usage(
                    "with `--rev REV`, give one FILE: `symdyn diff --rev REV FILE`".into(),
                ));
            }
            (None, _) => {
                return Err(DiffError::Usage(
                    "give two model files, `symdyn diff OLD NEW`, or one with `--rev REV`".into(),
                ));
            }
        };
    for loaded in [&old, &new] {
        for w in loaded.rendered_warnings() {
            eprintln!("{w}");
        }
    }
    let diff = compare(&old, &old_label, &new, &new_label)?;
    let page = match args.format {
        DiffFormatArg::Text => render(&diff, DiffFormat::Text),
        DiffFormatArg::Markdown => render(&diff, DiffFormat::Markdown),
        DiffFormatArg::Html => super::html::render(&diff),
    };
    print!("{page}");
    Ok(if diff.is_equal() {
        Outcome::Equal
    } else {
        Outcome::Differ
    })
}
