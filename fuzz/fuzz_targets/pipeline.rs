//! Model text → parse → derive → emit → every printer. Any input may be rejected with a
//! rendered error; none may panic, and emitted code must parse as Rust.
#![no_main]

use libfuzzer_sys::fuzz_target;
use model_dsl::emit::{Options, emit};
use model_dsl::output::{Format, render};
use model_dsl::{ParamValues, derive_source};

const FORMATS: [Format; 4] = [Format::Text, Format::Latex, Format::Markdown, Format::Json];

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let der = match derive_source("fuzz.sdm", text) {
        Ok(der) => der,
        Err(e) => {
            assert!(e.to_string().contains("error"), "{e}");
            return;
        }
    };
    if let Ok(tokens) = emit(&der, &Options::default()) {
        if let Err(e) = syn::parse2::<syn::File>(tokens) {
            panic!("emitted code does not parse: {e}");
        }
    }
    for format in FORMATS {
        let _ = render(&der, &ParamValues::new(), format);
    }
});
