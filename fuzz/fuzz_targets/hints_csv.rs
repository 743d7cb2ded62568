//! Hint CSV reader (`eells colorize`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    eells_fuzz::checks::hints_csv(data);
});
