//! A calibration targets file (`calibrate --targets`): read and checked as the CLI reads
//! it. Any text may be refused with a message; none may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use symdyn::calibrate::targets::read_targets;
use symdyn_fuzz::{message, scratch, text};

fuzz_target!(|data: &[u8]| {
    let Some(text) = text(data, 16 * 1024) else {
        return;
    };
    if let Err(e) = read_targets(&scratch("fuzz.targets.toml", text)) {
        message(&e);
    }
});
