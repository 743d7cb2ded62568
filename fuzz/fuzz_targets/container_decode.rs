//! `.eells` container decoder (`eells decompress`), raw and with fixed-up checksums.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    eells_fuzz::checks::container_decode(data);
});
