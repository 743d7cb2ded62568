//! Trajectory and posture CSV readers (`eells ik`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    eells_fuzz::checks::ik_csv(data);
});
