//! A sweep spec (`sweep --spec`): read as the CLI reads it, then checked against the
//! shallot planter's names. Any text may be refused with a message; none may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use symdyn::sweep::spec::read_spec;
use symdyn_fuzz::{message, planter, scratch, text};

fuzz_target!(|data: &[u8]| {
    let Some(text) = text(data, 16 * 1024) else {
        return;
    };
    let path = scratch("fuzz.sweep.toml", text);
    match read_spec(&path) {
        Ok(spec) => {
            let p = planter();
            match spec.check(&p.params, &p.coordinates, &p.inputs) {
                Ok(()) => {
                    // The sample count the CLI bounds next (a grid's product of levels).
                    let _ = symdyn::sweep::grid_size(&spec);
                }
                Err(e) => {
                    message(&e);
                }
            }
        }
        Err(e) => {
            message(&e);
        }
    }
});
