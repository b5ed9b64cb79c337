#!/usr/bin/env bash
# make fuzz: the pipeline fuzz target (fuzz/fuzz_targets/pipeline.rs) under libFuzzer for
# FUZZ_SECONDS (default 600) in FUZZ_JOBS processes (default 2, one per core), on the stable
# toolchain: no sanitizer (`-s none`), coverage-guided, with junctura's debug assertions and
# overflow checks on (fuzz/Cargo.toml). Crashes and hangs (over 10 s) do not stop the run;
# each is saved under fuzz/artifacts/pipeline/ (replay one with
# `cargo run --release --example fuzz_replay -- FILE`). Prints the executions and the
# crashes, and exits 1 when the run found any.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-600}
jobs=${FUZZ_JOBS:-2}
corpus=fuzz/corpus/pipeline
artifacts=fuzz/artifacts/pipeline
log=fuzz/fuzz.log
command -v cargo-fuzz >/dev/null || cargo install --locked cargo-fuzz
mkdir -p "$corpus" "$artifacts"
count() { find "$artifacts" -name "$1-*" | wc -l; }
before=$(($(count crash) + $(count timeout) + $(count oom)))
echo "fuzzing the pipeline for ${seconds} s on ${jobs} processes (log: $log)"
# One rayon thread per process: the processes already fill the cores.
RAYON_NUM_THREADS=1 cargo fuzz run -O -s none pipeline "$corpus" -- \
    -fork="$jobs" -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -max_len=1024 -len_control=0 \
    >"$log" 2>&1 || true
last=$(grep -a -E '^#[0-9]+: cov' "$log" | tail -1 || true)
if [ -z "$last" ]; then
    tail -20 "$log"
    echo "the fuzzer did not run"
    exit 2
fi
executions=${last%%:*}
executions=${executions#\#}
echo "$last"
found=$(($(count crash) + $(count timeout) + $(count oom) - before))
echo "executions: $executions in ${seconds} s; crashes, hangs and ooms found: $found (corpus: $(find "$corpus" -type f | wc -l) inputs)"
if [ "$found" -gt 0 ]; then
    ls -t "$artifacts" | head -"$found" | sed "s|^|  $artifacts/|"
    exit 1
fi
