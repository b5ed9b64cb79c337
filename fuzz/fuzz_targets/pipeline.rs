//! libFuzzer target: arbitrary bytes decoded into a mesh and parameters, run through
//! `TriMesh::new` and the whole pipeline (`tests/fuzz_harness`). A panic, or an output with
//! a NaN, an infinity or an index out of range, is a crash.

#![no_main]

#[path = "../../tests/fuzz_harness/mod.rs"]
mod fuzz_harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fuzz_harness::run_bytes(data);
});
