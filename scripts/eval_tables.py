"""Run `junctura evaluate` for every row of the evaluation tables (docs/evaluation.md, docs/quality-log.md) and print them
as Markdown (F1 % per category, then matching rate and precision overall).

Usage: python scripts/eval_tables.py [--psb ../shared/psb] [--out docs/evaluation.md] [--only TEXT] [--reuse]
Needs the release binary (cargo build --release); the cross-validated row is that of the last
`make cross-validate` (target/cv/cv.json), when there is one. Rows run one after the other and each
row's table is kept in bench-out/eval/; `--only paper` runs just the rows whose flags
contain "paper", `--reuse` takes the kept table of the other rows instead of running them.
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / "target" / "release" / "junctura"

ROWS = [
    ("junctura (default)", ["--method", "junctura"]),
    ("junctura, noise 1%", ["--method", "junctura", "--noise", "0.01"]),
    ("junctura, noise 5%", ["--method", "junctura", "--noise", "0.05"]),
    ("junctura, noise 10%", ["--method", "junctura", "--noise", "0.10"]),
    ("junctura, noise 1%, not smoothed", ["--method", "junctura", "--noise", "0.01", "--no-denoise"]),
    ("junctura, noise 5%, not smoothed", ["--method", "junctura", "--noise", "0.05", "--no-denoise"]),
    ("paper method (literal)", ["--method", "paper"]),
    ("paper method, noise 5%", ["--method", "paper", "--noise", "0.05"]),
    ("shape radius alone (junctura extraction)", ["--method", "junctura", "--descriptor", "shape_radius"]),
    ("mean curvature, abs H (junctura extraction)", ["--method", "junctura", "--descriptor", "mean_curvature"]),
    ("mesh saliency (junctura extraction)", ["--method", "junctura", "--descriptor", "saliency"]),
    ("random control (junctura extraction)", ["--method", "junctura", "--descriptor", "random"]),
    ("shape radius alone (paper extraction)", ["--method", "paper", "--descriptor", "shape_radius"]),
    ("mean curvature, abs H (paper extraction)", ["--method", "paper", "--descriptor", "mean_curvature"]),
    ("mesh saliency (paper extraction)", ["--method", "paper", "--descriptor", "saliency"]),
    ("random control (paper extraction)", ["--method", "paper", "--descriptor", "random"]),
]


KEEP = ROOT / "bench-out" / "eval"


def kept(args):
    return KEEP / ("_".join(a.strip("-").replace(".", "p") for a in args) + ".json")


def run(psb, args):
    KEEP.mkdir(parents=True, exist_ok=True)
    out = kept(args)
    cmd = [str(BIN), "evaluate", "--psb", str(psb), "--json", str(out), *args]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return json.loads(out.read_text())["categories"]


def human_table(psb):
    out = subprocess.run([str(BIN), "evaluate", "--psb", str(psb), "--human", "--descriptor", "random",
                          "--ray-count", "1"], check=True, capture_output=True, text=True).stdout
    rows = {}
    part = out.split("human agreement:")[1]
    for line in part.strip().splitlines()[1:]:
        cells = line.split()
        rows[cells[0]] = {"f1": float(cells[7]) / 100, "rate": float(cells[5]) / 100,
                          "precision": float(cells[6]) / 100}
    return rows


def emit(lines, out):
    """Prints the Markdown lines and writes them to `out` when given."""
    text = "\n".join(lines) + "\n"
    print(text)
    if out:
        Path(out).write_text(text)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--psb", default=str(ROOT.parent / "shared" / "psb"))
    ap.add_argument("--out")
    ap.add_argument("--only", help="run only the rows whose flags contain this text")
    ap.add_argument("--reuse", action="store_true", help="take kept tables for the rows not run")
    a = ap.parse_args()
    if not (Path(a.psb) / "models.tsv").exists():
        sys.exit(f"no PSB folder at {a.psb}")
    t0 = time.time()
    tables = [("humans vs each other (`--human`)", human_table(a.psb))]
    for name, args in ROWS:
        if a.only and a.only not in " ".join(args):
            if not (a.reuse and kept(args).exists()):
                continue
            tables.append((name, json.loads(kept(args).read_text())["categories"]))
            continue
        tables.append((name, run(a.psb, args)))
        print(f"{name}: F1 {100 * tables[-1][1]['all']['f1']:.1f}% ({time.time() - t0:.0f} s)", file=sys.stderr)
    cv = ROOT / "target" / "cv"
    if (cv / "cv.json").exists():
        # The cross-validated row of `make cross-validate`, beside the in-sample one.
        how = json.loads((cv / "cv.loops.json").read_text())["params"].get("cut_model", "cross-validated")
        tables.insert(2, (f"junctura, {how} (`make cross-validate`)", json.loads((cv / "cv.json").read_text())["categories"]))
    cats = [c for c in tables[1][1] if c != "all"] + ["all"]
    lines = ["F1 % per category (matching rate and precision overall in the last two columns):", "",
             "| run | " + " | ".join(cats) + " | rate | precision |",
             "|---" * (len(cats) + 3) + "|"]
    for name, t in tables:
        cells = [f"{100 * t[c]['f1']:.1f}" if c in t else "" for c in cats]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {100 * t['all']['rate']:.1f} | {100 * t['all']['precision']:.1f} |")
    secs = [t["all"].get("seconds") for _, t in tables[1:]]
    lines += ["", f"Seconds per model (analyze, 2 threads), default row: {secs[0]:.3f}."]
    emit(lines, a.out)


if __name__ == "__main__":
    main()
