//! Names in the generated code: parameter identifiers (raw for the Rust keywords of
//! every edition, an error for names Rust cannot take), how expressions read a parameter (`p.kwf`), and the
//! module's name and size constants.

use crate::derivation::Derivation;
use crate::diagnostic::Error;
use crate::names::{Indexed, RESERVED_NAMES, index_constants, is_rust_keyword};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::BTreeMap;

/// A model name as a Rust identifier: raw (`r#gen`) where it is a keyword of any
/// edition ([`is_rust_keyword`]), so that the module compiles in each; an error for a name
/// Rust has no identifier for (lowering refuses those at their token first).
pub(super) fn name_ident(name: &str) -> Result<Ident, Error> {
    let refused = || {
        Error::message(format!(
            "the name `{name}` cannot be used in generated Rust code; rename it in the model"
        ))
    };
    if RESERVED_NAMES.contains(&name) {
        return Err(refused());
    }
    if is_rust_keyword(name) {
        return Ok(Ident::new_raw(name, Span::call_site()));
    }
    // A name from the builder API is not checked by the lexer: refuse, never panic.
    syn::parse_str::<Ident>(name).map_err(|_| refused())
}

/// The parameters' identifiers, in the model's order.
pub(super) struct ParamNames {
    ordered: Vec<(String, Ident)>,
    by_name: BTreeMap<String, Ident>,
}

impl ParamNames {
    pub(super) fn new(der: &Derivation) -> Result<ParamNames, Error> {
        let mut ordered = Vec::new();
        for p in &der.model.params {
            ordered.push((p.name.clone(), name_ident(&p.name)?));
        }
        let by_name = ordered.iter().cloned().collect();
        Ok(ParamNames { ordered, by_name })
    }

    /// `(name, identifier)` in the model's order.
    pub(super) fn iter(&self) -> impl Iterator<Item = (&str, &Ident)> {
        self.ordered.iter().map(|(n, id)| (n.as_str(), id))
    }

    /// Tokens that read parameter `name` from `p: &Params` (a `compile_error!` for a
    /// symbol that is not a parameter, which validation already excludes).
    pub(super) fn read(&self, name: &str) -> TokenStream {
        match self.by_name.get(name) {
            Some(id) => quote!(p.#id),
            None => {
                let msg = format!("symdyn: `{name}` is not a parameter");
                quote!(compile_error!(#msg))
            }
        }
    }
}

/// `pub const NAME: usize = i;` for each `(constant, index, what it indexes)`.
fn index_items(items: Vec<(String, usize, String)>) -> TokenStream {
    let items = items.into_iter().map(|(c, i, what)| {
        let id = format_ident!("{c}");
        let doc = format!(" {what} (index {i}).");
        let i = Literal::usize_unsuffixed(i);
        quote!(#[doc = #doc] pub const #id: usize = #i;)
    });
    quote!(#(#items)*)
}

/// The modules `coord`, `input` and `state` of index constants, so firmware never looks
/// a name up at run time (`x[state::DOT_ZT]`, `u[input::Q9]`).
fn index_modules(coords: &[&str], inputs: &[&str]) -> TokenStream {
    let n = coords.len();
    let (mut coord, mut state, mut input) = (Vec::new(), Vec::new(), Vec::new());
    for (i, name) in coords.iter().enumerate() {
        // In the order `index_constants` states: q, then x's position, then its rate.
        for (k, (module, c)) in index_constants(name, Indexed::Coordinate)
            .into_iter()
            .enumerate()
        {
            match (module, k) {
                ("coord", _) => coord.push((c, i, format!("`{name}`"))),
                (_, 1) => state.push((c, i, format!("`{name}`"))),
                _ => state.push((c, n + i, format!("`dot({name})`"))),
            }
        }
    }
    for (i, name) in inputs.iter().enumerate() {
        let constants = index_constants(name, Indexed::Input).into_iter();
        input.extend(constants.map(|(_, c)| (c, i, format!("`{name}`"))));
    }
    state.sort_by_key(|(_, i, _)| *i);
    let [coord, input, state] = [coord, input, state].map(index_items);
    quote! {
        /// Indices into q (and into the rows of M, C, K): `q[coord::Z1]`.
        pub mod coord { #coord }
        /// Indices into u: `u[input::Q1]`.
        pub mod input { #input }
        /// Indices into the state x and the output y = [q ; q̇]: `y[state::DOT_Z1]` is
        /// the rate of `z1`.
        pub mod state { #state }
    }
}

/// `MODEL`, the sizes `N_*`, the name arrays `COORDINATES`, `INPUTS`, `STATES`,
/// `PARAMETERS`, and the index modules `coord`, `input`, `state`.
pub(super) fn constants(der: &Derivation) -> TokenStream {
    let model = &der.model;
    let coords: Vec<&str> = model.coords.iter().map(|c| c.name.as_str()).collect();
    let inputs: Vec<&str> = model.inputs.iter().map(|c| c.name.as_str()).collect();
    let states: Vec<String> = coords
        .iter()
        .map(|s| s.to_string())
        .chain(coords.iter().map(|s| format!("dot({s})")))
        .collect();
    let params: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
    let name = model.name.as_str();
    let index_modules = index_modules(&coords, &inputs);
    let [n, m, ns, np] =
        [coords.len(), inputs.len(), states.len(), params.len()].map(Literal::usize_unsuffixed);
    quote! {
        /// Name of the model.
        pub const MODEL: &str = #name;
        /// Number of generalized coordinates q.
        pub const N_COORDINATES: usize = #n;
        /// Number of inputs u.
        pub const N_INPUTS: usize = #m;
        /// Number of states x (and outputs y): 2 × [`N_COORDINATES`].
        pub const N_STATES: usize = #ns;
        /// Number of parameters.
        pub const N_PARAMETERS: usize = #np;
        /// Names of the coordinates, in order.
        pub const COORDINATES: [&str; N_COORDINATES] = [#(#coords),*];
        /// Names of the inputs, in order.
        pub const INPUTS: [&str; N_INPUTS] = [#(#inputs),*];
        /// Names of the outputs y = [q ; q̇] (and of the states' physical meaning).
        pub const STATES: [&str; N_STATES] = [#(#states),*];
        /// Names of the parameters, in the order of [`Params`]' fields.
        pub const PARAMETERS: [&str; N_PARAMETERS] = [#(#params),*];
        #index_modules
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rust_keywords_become_raw_identifiers_and_reserved_names_errors() {
        assert_eq!(name_ident("type").unwrap().to_string(), "r#type");
        // Keywords of editions syn's parser does not know (2024's `gen`) are raw too.
        for keyword in ["gen", "try", "async", "dyn", "abstract", "become", "yield"] {
            assert_eq!(
                name_ident(keyword).unwrap().to_string(),
                format!("r#{keyword}")
            );
        }
        assert_eq!(name_ident("union").unwrap().to_string(), "union");
        assert_eq!(name_ident("é").unwrap().to_string(), "é");
        assert!(name_ident("1x").is_err());
        assert_eq!(name_ident("m1").unwrap().to_string(), "m1");
        assert!(name_ident("self").is_err());
    }

    #[test]
    fn index_modules_number_positions_then_rates() {
        let text = index_modules(&["x", "phi"], &["u"]).to_string();
        for item in [
            "pub mod coord { # [doc = \" `x` (index 0).\"] pub const X : usize = 0 ;",
            "pub const PHI : usize = 1 ; } # [doc = r\" Indices into u",
            "pub const U : usize = 0 ;",
            "pub const DOT_X : usize = 2 ;",
            "pub const DOT_PHI : usize = 3 ; }",
        ] {
            assert!(text.contains(item), "{item} not in {text}");
        }
    }
}
