//! A study file (`analyze --study`): read and located as the CLI reads it, then resolved
//! against the shallot planter. Any text may be refused with a message; none may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use symdyn::analysis::study::{read_study, resolve};
use symdyn_fuzz::{message, planter, scratch, text};

fuzz_target!(|data: &[u8]| {
    let Some(text) = text(data, 16 * 1024) else {
        return;
    };
    let path = scratch("fuzz.study.toml", text);
    match read_study(&path) {
        Ok(file) => {
            if let Err(e) = resolve(&file, Some(path), &planter().system) {
                message(&e);
            }
        }
        Err(e) => {
            message(&e);
        }
    }
});
