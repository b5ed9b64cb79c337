#!/usr/bin/env python3
"""The shape radius from a subset of the vertices against every vertex's own rays.

Run with the project's venv after ``make wheel`` (``make evaluate-sample`` does both)::

    .venv/bin/python scripts/sample_error.py [--psb DIR] [--models ID ...] [--quick] [--json OUT]

For every PSB model (``../shared/psb`` or ``$JUNCTURA_PSB``), the PSB teddy (161) subdivided
to about 880k vertices and the generated 1M-vertex articulated shape of ``bench.py``
(``--quick`` skips the two large meshes), ``junctura.analyze`` runs with
``sample="all"`` and ``sample="sparse"``; it prints the relative error of the subset's
shape radius against the full one per vertex (median, 95th and 99th percentiles), the share
of vertices that cast rays, and the shape-radius stage's time of both. Then it runs
``junctura evaluate --sample all`` and ``--sample sparse`` on the PSB folder and prints
both F1 rows (the subset forced on every PSB model, which ``"auto"`` would not do: none
has more than 50,000 vertices). Figures, not assertions: the script exits 0 either way.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

import junctura

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
from bench import articulated_mesh  # noqa: E402

PSB = Path(os.environ.get("JUNCTURA_PSB", ROOT.parent / "shared" / "psb"))
BIN = ROOT / "target" / "release" / "junctura"
TARGET_MEDIAN, TARGET_P95 = 1.0, 5.0


def subdivide(v: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every face split into four at its edges' midpoints (shared midpoints)."""
    e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    uniq, inv = np.unique(e, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    mid = len(v) + inv.reshape(3, -1).T  # (F, 3): midpoints of edges 01, 12, 20
    v2 = np.vstack([v, 0.5 * (v[uniq[:, 0]] + v[uniq[:, 1]])]).astype(np.float32)
    a, b, c = t[:, 0], t[:, 1], t[:, 2]
    ab, bc, ca = mid[:, 0], mid[:, 1], mid[:, 2]
    t2 = np.concatenate([np.stack(x, -1) for x in ([a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca])])
    return v2, t2.astype(np.uint32)


def compare(name: str, v: np.ndarray, t: np.ndarray) -> dict:
    full = junctura.analyze(v, t, sample="all")
    sparse = junctura.analyze(v, t, sample="sparse")
    f, g = np.asarray(full.shape_radius), np.asarray(sparse.shape_radius)
    rel = 100.0 * np.abs(g - f) / np.maximum(f, 1e-30)
    d_full, d_sparse = full.diagnostics, sparse.diagnostics
    return {
        "mesh": name,
        "vertices": len(v),
        "median": float(np.median(rel)),
        "p95": float(np.percentile(rel, 95)),
        "p99": float(np.percentile(rel, 99)),
        "cast": d_sparse["sampled_vertices"] / len(v),
        "seconds_all": d_full["timings"]["shape_radius"],
        "seconds_sparse": d_sparse["timings"]["shape_radius"],
        "junctions_all": len(full.junctions),
        "junctions_sparse": len(sparse.junctions),
    }


def psb_models(only: list[str] | None) -> list[tuple[str, str, Path]]:
    rows = []
    for line in (PSB / "models.tsv").read_text().splitlines()[1:]:
        cols = line.split("\t")
        if len(cols) >= 2 and (not only or cols[0] in only):
            rows.append((cols[0], cols[1], PSB / "off" / f"{cols[0]}.off"))
    return rows


def line(r: dict) -> str:
    return (
        f"| {r['mesh']} | {r['vertices']:,} | {100 * r['cast']:.1f} | {r['median']:.2f} | {r['p95']:.2f} | "
        f"{r['p99']:.1f} | {r['seconds_all']:.2f} / {r['seconds_sparse']:.2f} | "
        f"{r['junctions_all']} / {r['junctions_sparse']} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--psb", type=Path, default=None, help="the PSB folder (default ../shared/psb or $JUNCTURA_PSB)")
    ap.add_argument("--models", nargs="*", help="PSB model ids (default: all)")
    ap.add_argument("--quick", action="store_true", help="skip the subdivided teddy and the 1M shape")
    ap.add_argument("--no-table", action="store_true", help="skip the two PSB evaluations")
    ap.add_argument("--json", type=Path, default=ROOT / "target" / "bench" / "sample_error.json")
    args = ap.parse_args()
    global PSB
    PSB = args.psb or PSB
    results: dict = {"psb": [], "large": []}
    header = (
        "| mesh | vertices | cast % | median error % | p95 % | p99 % | shape radius s, all / sparse | "
        "junctions, all / sparse |\n|---|---|---|---|---|---|---|---|"
    )
    if (PSB / "models.tsv").is_file():
        by_cat: dict[str, list[np.ndarray]] = {}
        rels = []
        for mid, cat, path in psb_models(args.models):
            v, t = junctura.read_mesh(path)
            r = compare(mid, v, t)
            r["category"] = cat
            results["psb"].append(r)
            by_cat.setdefault(cat, []).append(r)
            rels.append(r)
            print(f"{cat} {line(r)}", flush=True)
        print("\nPer category (medians over the models of the per-model figures):\n")
        print("| category | models | cast % | median error % | p95 % |\n|---|---|---|---|---|")
        for cat, rs in sorted(by_cat.items()) + [("all", rels)]:
            print(
                f"| {cat} | {len(rs)} | {100 * np.median([r['cast'] for r in rs]):.1f} | "
                f"{np.median([r['median'] for r in rs]):.2f} | {np.median([r['p95'] for r in rs]):.2f} |"
            )
    else:
        print(f"no PSB folder at {PSB}: the PSB models are skipped")
    if not args.quick:
        print(f"\n{header}")
        big = []
        if (PSB / "off" / "161.off").is_file():
            v, t = junctura.read_mesh(PSB / "off" / "161.off")
            for _ in range(3):
                v, t = subdivide(v, t)
            big.append(("teddy 161 subdivided 3 times", v, t))
        big.append(("articulated shape", *articulated_mesh()))
        for name, v, t in big:
            r = compare(name, v, t)
            results["large"].append(r)
            print(line(r), flush=True)
    print(f"\ntargets: median error <= {TARGET_MEDIAN} %, 95th percentile <= {TARGET_P95} %")
    if not args.no_table and (PSB / "models.tsv").is_file() and BIN.is_file():
        for sample in ("all", "sparse"):
            print(f"\njunctura evaluate --sample {sample}:")
            out = subprocess.run(
                [str(BIN), "evaluate", "--psb", str(PSB), "--sample", sample],
                capture_output=True,
                text=True,
                check=False,
            )
            print(out.stdout.strip() or out.stderr.strip())
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
