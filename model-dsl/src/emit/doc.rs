//! Doc comments of the generated code. Their text comes from the model, so it goes
//! through [`crate::embed`]: no line break or control reaches a `///` line.

use proc_macro2::TokenStream;
use quote::quote;

/// Doc attributes for `text`, long lines wrapped at 92 columns.
pub(super) fn doc(text: &str) -> TokenStream {
    let mut wrapped: Vec<String> = Vec::new();
    for line in crate::embed::lines(text) {
        let mut cur = String::new();
        for word in line.split(' ') {
            if !cur.is_empty() && cur.chars().count() + 1 + word.chars().count() > 92 {
                wrapped.push(std::mem::take(&mut cur));
            }
            if !cur.is_empty() {
                cur.push(' ');
            }
            cur.push_str(word);
        }
        wrapped.push(cur);
    }
    let lines = wrapped.iter().map(|l| {
        let l = if l.is_empty() {
            String::new()
        } else {
            format!(" {l}")
        };
        quote!(#[doc = #l])
    });
    quote!(#(#lines)*)
}
