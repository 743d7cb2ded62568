//! RESULT.json writer: the text parses back to the same numbers.
#![no_main]

use eells_fuzz::structured::ResultSpec;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|spec: ResultSpec| {
    eells_fuzz::checks::result_json(&spec.0);
});
