//! The generated `Params`: one field per parameter (documented with its description,
//! unit and default), `DEFAULT` with the model's values, access by name.

use super::doc::doc;
use super::expr::signed_lit;
use super::names::ParamNames;
use crate::derivation::Derivation;
use crate::diagnostic::Error;
use proc_macro2::TokenStream;
use quote::quote;

/// `Params` with its `impl`s; `serde` adds the `Serialize`/`Deserialize` derives behind
/// the expanding crate's `serde` feature.
pub(super) fn params(
    der: &Derivation,
    names: &ParamNames,
    serde: bool,
) -> Result<TokenStream, Error> {
    let mut fields = Vec::new();
    let mut defaults = Vec::new();
    for (p, (_, id)) in der.model.params.iter().zip(names.iter()) {
        if !p.value.is_finite() {
            return Err(Error::message(format!(
                "parameter `{}` has a non-finite default value",
                p.name
            )));
        }
        let d = doc(&field_doc(p));
        fields.push(quote!(#d pub #id: Scalar,));
        let v = signed_lit(p.value);
        defaults.push(quote!(#id: #v,));
    }
    let (param_names, param_ids): (Vec<&str>, Vec<_>) = names.iter().unzip();
    let serde_attr = if serde {
        quote! {
            #[cfg_attr(feature = "serde", derive(::serde::Serialize, ::serde::Deserialize))]
            #[cfg_attr(feature = "serde", serde(default))]
        }
    } else {
        quote!()
    };
    Ok(quote! {
        /// Parameters of the model; `Default` gives the model's values.
        #[derive(Clone, Copy, Debug, PartialEq)]
        #serde_attr
        pub struct Params {
            #(#fields)*
        }

        impl Params {
            /// The model's default values.
            pub const DEFAULT: Params = Params { #(#defaults)* };

            /// The value of the parameter called `name`.
            #[must_use]
            pub fn get(&self, name: &str) -> Option<Scalar> {
                match name {
                    #(#param_names => Some(self.#param_ids),)*
                    _ => None,
                }
            }

            /// Sets the parameter called `name`; `false` if there is none.
            pub fn set(&mut self, name: &str, value: Scalar) -> bool {
                match name {
                    #(#param_names => self.#param_ids = value,)*
                    _ => return false,
                }
                true
            }

            /// The values in [`PARAMETERS`] order.
            #[must_use]
            pub fn to_array(&self) -> [Scalar; N_PARAMETERS] {
                [#(self.#param_ids),*]
            }
        }

        impl Default for Params {
            fn default() -> Params {
                Params::DEFAULT
            }
        }
    })
}

/// The description (or the name), the unit and the default.
fn field_doc(p: &crate::model::Param) -> String {
    let mut text = if p.doc.is_empty() {
        p.name.clone()
    } else {
        p.doc.clone()
    };
    let unit = if p.unit.is_empty() || p.unit == "1" {
        "dimensionless".to_string()
    } else {
        format!("`{}`", p.unit)
    };
    text.push_str(&format!("\n\nUnit: {unit}. Default: `{}`.", p.value));
    text
}
