//! Keyframe CSV readers (`eells rotations`, `eells sphere-curve`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    eells_fuzz::checks::keys_csv(data);
});
