//! Replays fuzz inputs (files written by `make fuzz`, or corpus entries): decodes each into
//! its mesh and parameters, prints them briefly, runs the pipeline harness and says how it
//! ended and how long it took.
//!
//! `cargo run --release --example fuzz_replay -- fuzz/artifacts/pipeline/crash-*`
//! (`--full` prints the whole case).

#[path = "../tests/fuzz_harness/mod.rs"]
mod fuzz_harness;

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let full = args.iter().any(|a| a == "--full");
    for path in args.iter().filter(|a| *a != "--full") {
        let data = match std::fs::read(path) {
            Ok(d) => d,
            Err(e) => {
                eprintln!("{path}: {e}");
                continue;
            }
        };
        let case = fuzz_harness::decode(&data);
        println!(
            "{path}: {} bytes -> {} vertices, {} triangles",
            data.len(),
            case.vertices.len(),
            case.triangles.len()
        );
        if full {
            println!("{case:#?}");
        } else {
            println!(
                "  {:?}\n  reextract {:?}, k {}, baselines {}",
                case.params, case.reextract, case.k_neighbors, case.baselines
            );
        }
        let t0 = Instant::now();
        let mut last = (Instant::now(), String::new());
        let mut stage = |name: &str| {
            if !last.1.is_empty() {
                println!("  {:<44} {:.3} s", last.1, last.0.elapsed().as_secs_f64());
            }
            last = (Instant::now(), name.to_owned());
        };
        let result =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| fuzz_harness::run_traced(&case, &mut stage)));
        stage("");
        println!("  {:?} in {:.3} s", result.as_ref().map_err(|_| "panic"), t0.elapsed().as_secs_f64());
    }
}
