"""Score the default row over several ray seeds: how much of each category's F1 is ray noise.

`junctura evaluate --ray-seed S` rotates every vertex's ray spiral by another hash; each
seed is an equally valid sample of the same cones. This runs the default row (junctura
method, no noise) for seeds 0..N-1 and prints, as Markdown, F1 % per category and seed, the
mean, the lowest and highest, and per seed how many categories reach the human-agreement
row (`--human`).

Usage: python scripts/ray_seeds.py [--psb ../shared/psb] [--seeds 8] [--out FILE] [--reuse]
Needs the release binary (cargo build --release); each seed's table is kept in
bench-out/eval/ray_seed_S.json, and `--reuse` reads kept tables instead of running them.
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from eval_tables import BIN, KEEP, ROOT, emit, human_table


def table(psb, seed, reuse):
    out = KEEP / f"ray_seed_{seed}.json"
    if not (reuse and out.exists()):
        KEEP.mkdir(parents=True, exist_ok=True)
        cmd = [str(BIN), "evaluate", "--psb", str(psb), "--json", str(out), "--ray-seed", str(seed)]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return json.loads(out.read_text())["categories"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--psb", default=str(ROOT.parent / "shared" / "psb"))
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--out")
    ap.add_argument("--reuse", action="store_true", help="read kept tables where they exist")
    a = ap.parse_args()
    if not (Path(a.psb) / "models.tsv").exists():
        sys.exit(f"no PSB folder at {a.psb}")
    t0 = time.time()
    human = human_table(a.psb)
    runs = []
    for seed in range(a.seeds):
        runs.append(table(a.psb, seed, a.reuse))
        print(f"seed {seed}: F1 {100 * runs[-1]['all']['f1']:.1f}% ({time.time() - t0:.0f} s)", file=sys.stderr)
    cats = [c for c in runs[0] if c != "all"]

    def f1(t, c):
        return 100 * t[c]["f1"]

    lines = [f"F1 % of the default row per ray seed; the last column counts the categories at or above "
             f"the human row ({len(cats)} categories):", "",
             "| run | " + " | ".join(cats + ["all"]) + " | at the human row |",
             "|---" * (len(cats) + 3) + "|"]
    lines.append("| humans vs each other | " + " | ".join(f"{f1(human, c):.1f}" for c in cats + ["all"]) + " | |")
    for seed, t in enumerate(runs):
        reach = sum(f1(t, c) >= f1(human, c) for c in cats)
        lines.append(f"| seed {seed} | " + " | ".join(f"{f1(t, c):.1f}" for c in cats + ["all"]) + f" | {reach} |")
    for name, fn in (("mean", lambda x: sum(x) / len(x)), ("lowest", min), ("highest", max)):
        cells = [f"{fn([f1(t, c) for t in runs]):.1f}" for c in cats + ["all"]]
        lines.append(f"| {name} | " + " | ".join(cells) + " | |")
    emit(lines, a.out)


if __name__ == "__main__":
    main()
