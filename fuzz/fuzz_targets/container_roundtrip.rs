//! `.eells` container: encode → decode of arbitrary content is the identity.
#![no_main]

use eells_fuzz::structured::ContainerSpec;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|spec: ContainerSpec| {
    eells_fuzz::checks::container_consistent(&spec.0);
});
