//! The proc-macros of `symdyn-codegen`: parse the input, call `model_dsl::emit`, turn
//! errors into `compile_error!`. Use them through `symdyn-codegen`.

use model_dsl::emit::{Options, Scalar, emit};
use proc_macro::TokenStream;
use proc_macro2::{Span, TokenStream as TokenStream2, TokenTree};
use std::path::{Path, PathBuf};
use syn::parse::{Parse, ParseStream};
use syn::{Ident, LitStr, Token};

/// `key = value` options shared by both macros.
#[derive(Default)]
struct Opts {
    scalar: Option<Scalar>,
    module: Option<String>,
    serde: bool,
}

impl Opts {
    fn parse_one(&mut self, input: ParseStream) -> syn::Result<()> {
        let key: Ident = input.parse()?;
        match key.to_string().as_str() {
            "scalar" => {
                input.parse::<Token![=]>()?;
                let ty: Ident = input.parse()?;
                self.scalar = Some(
                    ty.to_string()
                        .parse::<Scalar>()
                        .map_err(|_| syn::Error::new(ty.span(), "expected `f64` or `f32`"))?,
                );
            }
            "module" => {
                input.parse::<Token![=]>()?;
                let name: Ident = input.parse()?;
                self.module = Some(name.to_string());
            }
            "serde" => self.serde = true,
            _ => {
                return Err(syn::Error::new(
                    key.span(),
                    "unknown option; expected `scalar = f64|f32`, `module = name` or `serde`",
                ));
            }
        }
        Ok(())
    }

    fn options(&self, track: Option<String>) -> Options {
        Options {
            scalar: self.scalar.unwrap_or_default(),
            module: self.module.clone(),
            serde: self.serde,
            track,
            ..Options::default()
        }
    }
}

struct IncludeArgs {
    path: LitStr,
    opts: Opts,
}

impl Parse for IncludeArgs {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let path: LitStr = input.parse()?;
        let mut opts = Opts::default();
        while !input.is_empty() {
            input.parse::<Token![,]>()?;
            if input.is_empty() {
                break;
            }
            opts.parse_one(input)?;
        }
        Ok(IncludeArgs { path, opts })
    }
}

/// Finds `rel` relative to the crate: under `CARGO_MANIFEST_DIR`, else under the
/// directories above the invoking source file (for crates built out of tree, e.g. by
/// trybuild).
fn resolve(rel: &str) -> Option<PathBuf> {
    let rel = Path::new(rel);
    if rel.is_absolute() {
        return rel.exists().then(|| rel.to_path_buf());
    }
    if let Some(dir) = std::env::var_os("CARGO_MANIFEST_DIR") {
        let p = Path::new(&dir).join(rel);
        if p.exists() {
            return Some(p);
        }
    }
    let file = proc_macro::Span::call_site().local_file()?;
    let mut dir = file.parent();
    while let Some(d) = dir {
        let p = d.join(rel);
        if p.exists() {
            return Some(p);
        }
        dir = d.parent();
    }
    None
}

fn error_at(span: Span, message: &str) -> TokenStream {
    syn::Error::new(span, message).to_compile_error().into()
}

/// Strips the `error: ` that rustc adds again.
fn rendered(e: &model_dsl::Error) -> String {
    let s = e.to_string();
    s.strip_prefix("error: ")
        .unwrap_or(&s)
        .trim_end()
        .to_string()
}

/// `include_model!("path/relative/to/crate.sdm" [, scalar = f32] [, module = name] [, serde])`
#[proc_macro]
pub fn include_model(input: TokenStream) -> TokenStream {
    let args = match syn::parse::<IncludeArgs>(input) {
        Ok(a) => a,
        Err(e) => return e.to_compile_error().into(),
    };
    let rel = args.path.value();
    let span = args.path.span();
    let Some(path) = resolve(&rel) else {
        return error_at(
            span,
            &format!(
                "cannot find the model file `{rel}` (paths are relative to the crate's Cargo.toml)"
            ),
        );
    };
    // The CLI's reader: a regular file of at most 16 MiB, so a FIFO or `/dev/zero` named
    // here cannot hang or exhaust the compiler.
    let text = match model_dsl::input::read_text(&path, "model file") {
        Ok(t) => t,
        Err(mut e) => {
            // A bad byte is shown at its line in the path as written, like other errors.
            if let model_dsl::input::ReadError::NotUtf8 { path, .. } = &mut e {
                *path = PathBuf::from(&rel);
            }
            return error_at(span, &rendered(&model_dsl::Error::from(e)));
        }
    };
    // The fallback lexer gives spans with line/column in the file. Errors are rendered
    // while it is forced; the emitter runs after `unforce` and uses only names and
    // numbers of the derivation (its tokens get call-site spans).
    proc_macro2::fallback::force();
    let derived = model_dsl::derive_source(&rel, &text).map_err(|e| rendered(&e));
    proc_macro2::fallback::unforce();
    let der = match derived {
        Ok(d) => d,
        Err(msg) => return error_at(span, &msg),
    };
    let abs = std::fs::canonicalize(&path).unwrap_or(path);
    let opts = args.opts.options(Some(abs.display().to_string()));
    match emit(&der, &opts) {
        Ok(t) => t.into(),
        Err(e) => error_at(span, &rendered(&e)),
    }
}

/// `model! { [#[symdyn(scalar = f32, module = name, serde)]] …model language… }`
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    let input: TokenStream2 = input.into();
    let (opts, body) = match split_options(input) {
        Ok(x) => x,
        Err(e) => return e.to_compile_error().into(),
    };
    let der = match model_dsl::derive_tokens(body) {
        Ok(d) => d,
        Err(e) => return e.to_syn_error().to_compile_error().into(),
    };
    match emit(&der, &opts.options(None)) {
        Ok(t) => t.into(),
        Err(e) => e.to_syn_error().to_compile_error().into(),
    }
}

/// The model-independent support of generated code (RK4, state packing, probing), for
/// `symdyn_codegen::rt::support`: written once in `model_dsl::emit`, expanded here once.
#[doc(hidden)]
#[proc_macro]
pub fn support(_input: TokenStream) -> TokenStream {
    model_dsl::emit::support_items().into()
}

/// Peels a leading `#[symdyn(…)]` off the model tokens.
fn split_options(input: TokenStream2) -> syn::Result<(Opts, TokenStream2)> {
    let tokens: Vec<TokenTree> = input.into_iter().collect();
    let mut opts = Opts::default();
    if let (Some(TokenTree::Punct(p)), Some(TokenTree::Group(g))) = (tokens.first(), tokens.get(1))
        && p.as_char() == '#'
        && g.delimiter() == proc_macro2::Delimiter::Bracket
    {
        let inner: Vec<TokenTree> = g.stream().into_iter().collect();
        if let (Some(TokenTree::Ident(id)), Some(TokenTree::Group(args))) =
            (inner.first(), inner.get(1))
            && id == "symdyn"
        {
            let parser = |input: ParseStream| -> syn::Result<()> {
                while !input.is_empty() {
                    opts.parse_one(input)?;
                    if input.is_empty() {
                        break;
                    }
                    input.parse::<Token![,]>()?;
                }
                Ok(())
            };
            syn::parse::Parser::parse2(parser, args.stream())?;
            return Ok((opts, tokens[2..].iter().cloned().collect()));
        }
    }
    Ok((opts, tokens.into_iter().collect()))
}
