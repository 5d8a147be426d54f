//! Names in the generated code: parameter identifiers (raw for Rust keywords, an error
//! for names Rust cannot take), how expressions read a parameter (`p.kwf`), and the
//! module's name and size constants.

use crate::derivation::Derivation;
use crate::diagnostic::Error;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use std::collections::BTreeMap;

/// Names that cannot be identifiers (or that the generated code uses itself: `p`).
const RESERVED: [&str; 6] = ["self", "Self", "super", "crate", "_", "p"];

/// A field/parameter identifier (raw for keywords).
pub(super) fn name_ident(name: &str) -> Result<Ident, Error> {
    if RESERVED.contains(&name) {
        return Err(Error::message(format!(
            "the name `{name}` cannot be used in generated Rust code; rename it in the model"
        )));
    }
    Ok(syn::parse_str::<Ident>(name).unwrap_or_else(|_| Ident::new_raw(name, Span::call_site())))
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

/// `MODEL`, the sizes `N_*` and the name arrays `COORDINATES`, `INPUTS`, `STATES`,
/// `PARAMETERS`.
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rust_keywords_become_raw_identifiers_and_reserved_names_errors() {
        assert_eq!(name_ident("type").unwrap().to_string(), "r#type");
        assert_eq!(name_ident("m1").unwrap().to_string(), "m1");
        assert!(name_ident("self").is_err());
    }
}
