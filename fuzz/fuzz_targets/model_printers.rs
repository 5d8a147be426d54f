//! Model text → parse → derive → every printer (text, LaTeX, Markdown, JSON, MATLAB,
//! Python), the emitted Rust and modelDescription.xml, each read as its consumer reads
//! it ([`symdyn_fuzz::printers`]). Any text may be refused with a located error; none may
//! panic, and no model text may become code in an output.
#![no_main]

use libfuzzer_sys::fuzz_target;
use symdyn_fuzz::text;

fuzz_target!(|data: &[u8]| {
    let Some(text) = text(data, 8 * 1024) else {
        return;
    };
    match model_dsl::derive_source("fuzz.sdm", text) {
        Ok(der) => symdyn_fuzz::printers::check(&der),
        Err(e) => {
            let m = e.to_string();
            assert!(m.contains("error"), "{m}");
        }
    }
});
