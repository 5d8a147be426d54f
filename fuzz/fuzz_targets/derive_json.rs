//! A derive JSON (`analyze model.derive.json`): read and checked as the CLI loads it.
//! Any text may be refused with a message; none may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use symdyn::analysis::study::system::System;
use symdyn_fuzz::{message, scratch, text};

fuzz_target!(|data: &[u8]| {
    let Some(text) = text(data, 64 * 1024) else {
        return;
    };
    if let Err(e) = System::from_json_file(&scratch("fuzz.derive.json", text)) {
        message(&e);
    }
});
