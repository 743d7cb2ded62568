//! Every input the fuzzers found (`fuzz/regressions/TARGET/NAME`, named after the bug), replayed
//! through the same invariant checks as the fuzz targets (`fuzz/src/checks.rs`, included here
//! by path so that stable `cargo test` runs them without cargo-fuzz). See docs/reliability.md.

#[allow(dead_code)]
#[path = "../../../../fuzz/src/checks.rs"]
mod checks;

use std::path::{Path, PathBuf};

fn regressions() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions")
}

/// The check of each target. Structure-aware targets store what their generator produced
/// (problem_structured: the JSON text; container_roundtrip: the encoded container).
fn check(target: &str, data: &[u8]) {
    match target {
        "problem_json" => checks::problem_json(data, false),
        "problem_structured" => checks::problem_json(data, true),
        "keys_csv" => checks::keys_csv(data),
        "ik_csv" => checks::ik_csv(data),
        "hints_csv" => checks::hints_csv(data),
        "hint_png" => checks::hint_png(data),
        "container_decode" => checks::container_decode(data),
        "mesh_obj" => checks::mesh_obj(data),
        "mesh_ply" => checks::mesh_ply(data),
        "markers_csv" => checks::markers_csv(data),
        "container_roundtrip" => {
            let c = eells_cli::container::Compressed::decode(data)
                .unwrap_or_else(|e| panic!("stored container does not decode: {e}"));
            checks::container_consistent(&c);
        }
        other => panic!("fuzz/regressions/{other}: no such fuzz target"),
    }
}

#[test]
fn every_found_input_passes_its_check() {
    let mut cases = Vec::new();
    for dir in std::fs::read_dir(regressions()).expect("fuzz/regressions exists") {
        let dir = dir.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        let target = dir.file_name().unwrap().to_string_lossy().into_owned();
        for file in std::fs::read_dir(&dir).unwrap() {
            cases.push((target.clone(), file.unwrap().path()));
        }
    }
    cases.sort();
    assert!(!cases.is_empty(), "no regression inputs found");
    let mut failed = Vec::new();
    for (target, path) in &cases {
        let data = std::fs::read(path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let outcome = std::panic::catch_unwind(|| check(target, &data));
        match outcome {
            Ok(()) => eprintln!("ok   {target}/{name}"),
            Err(_) => failed.push(format!("{target}/{name}")),
        }
    }
    assert!(failed.is_empty(), "failing regression inputs: {failed:?}");
}

/// The bitwise CRC-32 of the checks (used to fix up fuzzed headers) is the container's.
#[test]
fn independent_crc32_matches_the_standard_check_value() {
    // The CRC-32/IEEE check value of "123456789" is 0xCBF43926.
    assert_eq!(checks::crc32(b"123456789"), 0xCBF4_3926);
}
