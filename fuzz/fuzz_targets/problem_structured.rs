//! Structure-aware problem files: mostly valid JSON from `arbitrary`, parsed and, when
//! small, fitted with a few Newton iterations.
#![no_main]

use eells_fuzz::structured::ProblemSpec;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|spec: ProblemSpec| {
    let text = serde_json::to_vec(&spec.to_json()).expect("serialises");
    eells_fuzz::checks::problem_json(&text, true);
});
