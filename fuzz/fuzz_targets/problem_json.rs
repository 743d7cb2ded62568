//! Problem JSON parser (`eells fit`) on arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    eells_fuzz::checks::problem_json(data, false);
});
