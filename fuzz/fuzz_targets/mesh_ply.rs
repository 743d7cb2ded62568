//! Mesh reader `eells::mesh::TriangleMesh::parse_ply`: typed errors, never panics;
//! what it accepts is clean, stays the same when cleaned again and survives an OBJ round trip.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    eells_fuzz::checks::mesh_ply(data);
});
