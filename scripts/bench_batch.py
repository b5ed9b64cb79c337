"""Meshes per minute of batch runs over a folder (default: the 80 PSB models).

Each run analyses, rigs and writes every mesh into a fresh output folder (results and
summary), and is timed from the call to its return:
- `junctura batch --workers 1` and `--workers 2` (the CLI: threads of one process);
- `junctura.batch(..., workers=1)` and `workers=2` (local processes, each with its share
  of the cores for the analysis; the processes' start is in the time);
- `junctura.batch(..., client=Client(LocalCluster(n_workers=2, threads_per_worker=1)))`
  with `RAYON_NUM_THREADS=1` in the workers (the cluster is started before the clock and
  warmed with one mesh, as a studio's cluster is up already; its start is printed apart).

Besides the wall time, the CPU seconds of the processes doing the work (the CLI's, the
local worker processes', the Dask workers' own): with other jobs on the machine the wall
times stretch, the CPU seconds per mesh much less.

Run from the repository root after `make wheel` and `cargo build --release`:

    .venv/bin/python scripts/bench_batch.py [--psb ../shared/psb] [--rounds 1]

(`make bench-batch`). Prints a Markdown table, the best of the rounds for each row, and the
load average before and after, since other processes on the machine slow every row.
"""

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import junctura

ROOT = Path(__file__).resolve().parent.parent
CLI = ROOT / "target" / "release" / "junctura"


def children_cpu():
    """CPU seconds (user + system) of this process's finished children."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def own_cpu():
    """CPU seconds of the calling process (run on each Dask worker)."""
    t = os.times()
    return t.user + t.system


def timed(run, client=None):
    """(wall seconds, CPU seconds) of `run()`: its child processes' CPU, or with a client
    its workers' own CPU."""
    cpu = (lambda: sum(client.run(own_cpu).values())) if client is not None else children_cpu
    c0 = cpu()
    t0 = time.perf_counter()
    run()
    return time.perf_counter() - t0, cpu() - c0


def cli(folder, out, workers):
    def run():
        subprocess.run(
            [str(CLI), "batch", str(folder), "--out", str(out), "--workers", str(workers), "--force"],
            check=True,
            capture_output=True,
        )
        return out

    return run


def local(folder, out, workers):
    return lambda: junctura.batch(folder, out, workers=workers, force=True)


def on_cluster(folder, out, client):
    return lambda: junctura.batch(folder, out, client=client, force=True)


def count_done(out):
    import json

    rows = json.loads((Path(out) / "summary.json").read_text())["meshes"]
    return sum(r["status"] == "done" for r in rows), len(rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--psb", type=Path, default=ROOT.parent / "shared" / "psb")
    parser.add_argument("--rounds", type=int, default=1)
    args = parser.parse_args()
    folder = args.psb / "off"
    if not folder.is_dir():
        sys.exit(f"bench_batch: no {folder}")
    if not CLI.is_file():
        sys.exit("bench_batch: no target/release/junctura: run cargo build --release")
    from distributed import Client, LocalCluster

    scratch = Path(tempfile.mkdtemp(prefix="junctura-bench-batch-"))
    load_before = os.getloadavg()
    t0 = time.perf_counter()
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, env={"RAYON_NUM_THREADS": "1"}
    )
    client = Client(cluster)
    start = time.perf_counter() - t0
    first = sorted(folder.glob("*.off"))[0]
    junctura.batch([first], scratch / "warm", client=client)
    rows = [
        ("`junctura batch --workers 1` (1 thread)", lambda out: cli(folder, out, 1), None),
        ("`junctura batch --workers 2` (2 threads)", lambda out: cli(folder, out, 2), None),
        ("`junctura.batch(workers=1)` (1 process, 2 threads)", lambda out: local(folder, out, 1), None),
        ("`junctura.batch(workers=2)` (2 processes, 1 thread each)", lambda out: local(folder, out, 2), None),
        ("`junctura.batch(client=...)`, LocalCluster of 2 workers", lambda out: on_cluster(folder, out, client), client),
    ]
    best = {}
    for r in range(args.rounds):
        for k, (name, make, c) in enumerate(rows):
            out = scratch / f"r{r}-{k}"
            seconds, cpu = timed(make(out), c)
            done, total = count_done(out)
            if done != total:
                sys.exit(f"bench_batch: {name}: {total - done} of {total} meshes not done")
            if name not in best or seconds < best[name][0]:
                best[name] = (seconds, cpu)
            print(f"round {r + 1}: {name}: {total} meshes in {seconds:.1f} s, {cpu:.1f} CPU s", file=sys.stderr)
            shutil.rmtree(out)
    client.close()
    cluster.close()
    load_after = os.getloadavg()
    total = len(list(folder.glob("*.off")))
    print(f"{total} meshes of {folder}, best of {args.rounds} round(s)\n")
    print("| run | wall time | meshes per minute | CPU seconds per mesh |")
    print("|---|---|---|---|")
    for name, _, _ in rows:
        seconds, cpu = best[name]
        print(f"| {name} | {seconds:.1f} s | {60 * total / seconds:.1f} | {cpu / total:.3f} |")
    print(f"\nLocalCluster start: {start:.1f} s (not in its row)")
    print(f"load average (1 min) before {load_before[0]:.2f}, after {load_after[0]:.2f}")
    shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
