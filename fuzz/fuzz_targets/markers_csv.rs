//! Marker CSV reader (`eells map-surface --markers`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    eells_fuzz::checks::markers_csv(data);
});
