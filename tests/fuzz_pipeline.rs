//! A short run of the pipeline fuzz harness (`tests/fuzz_harness`) on seeded random bytes,
//! so that `cargo test` exercises every stage on arbitrary buffers and parameters.
//!
//! `make fuzz` runs the same harness under libFuzzer for a fixed time. This test runs
//! `FUZZ_CASES` cases (default 1000) from `FUZZ_SEED` (default 0); a case that panics, gives
//! a wrong output or takes more than `CASE_SECONDS` fails the test, printing its seed and
//! bytes (save them to a file and `cargo fuzz run pipeline FILE` to replay).

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "test code: a panic is a failure")]

mod fuzz_harness;

use fuzz_harness::{Outcome, decode, run};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

/// One case must stay well under this (most take milliseconds; the slowest two of the
/// 1,000, seeds 441 and 647, take 5-6 s on 2 cores, not yet profiled): a guard against
/// hangs, not a speed target.
const CASE_SECONDS: f64 = 10.0;

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// splitmix64.
fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn case_bytes(seed: u64) -> Vec<u8> {
    let mut s = seed;
    let len = (next(&mut s) % 512) as usize;
    (0..len).map(|_| next(&mut s) as u8).collect()
}

#[test]
fn arbitrary_buffers_and_parameters_never_crash_the_pipeline() {
    let cases = env_u64("FUZZ_CASES", 1000);
    let seed0 = env_u64("FUZZ_SEED", 0);
    // Silence the default hook: a panicking case is reported below, with its bytes.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let (mut rejected, mut failed, mut analysed, mut junctions) = (0, 0, 0, 0);
    let mut slowest = (Duration::ZERO, 0);
    let mut failures = Vec::new();
    let start = Instant::now();
    for c in 0..cases {
        let seed = seed0.wrapping_mul(1_000_003).wrapping_add(c);
        let bytes = case_bytes(seed);
        let t0 = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| run(&decode(&bytes))));
        let took = t0.elapsed();
        if took > slowest.0 {
            slowest = (took, seed);
        }
        let problem = match result {
            Ok(Ok(o)) => {
                match o {
                    Outcome::MeshRejected => rejected += 1,
                    Outcome::AnalysisFailed => failed += 1,
                    Outcome::Analysed(j) => {
                        analysed += 1;
                        junctions += j;
                    }
                }
                (took.as_secs_f64() > CASE_SECONDS).then(|| format!("took {took:?}"))
            }
            Ok(Err(e)) => Some(format!("wrong output: {e}")),
            Err(p) => Some(format!(
                "panic: {}",
                p.downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default()
            )),
        };
        if let Some(p) = problem {
            failures.push(format!("seed {seed}: {p}\n  bytes {bytes:?}"));
        }
    }
    std::panic::set_hook(hook);
    println!(
        "{cases} cases in {:.1} s: {rejected} meshes rejected, {failed} analyses failed, {analysed} analysed ({junctions} junctions); slowest {:?} (seed {})",
        start.elapsed().as_secs_f64(),
        slowest.0,
        slowest.1
    );
    assert!(failures.is_empty(), "{} of {cases} cases failed:\n{}", failures.len(), failures.join("\n"));
    // The harness reaches the end of the pipeline, not only the validation.
    assert!(cases < 100 || analysed * 10 >= cases, "only {analysed} of {cases} cases were analysed");
}
