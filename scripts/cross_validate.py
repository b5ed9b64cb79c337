"""Cross-validated PSB evaluation of the junctura method's cut classifier (`make cross-validate`).

The models of the PSB folder are split into K folds by model, stratified by category (each
category's models shuffled with a fixed seed and dealt to the folds in turn). For each fold
the trees are fitted as `scripts/fit_cut_model.py` fits them (same hyper-parameters, same
labels) on the candidates of the other folds' models only, written as JSON, and the fold's
held-out models are run by the real evaluator with them:
`junctura evaluate --models <fold> --cut-model <fold>.json --loops-json ...`. The folds'
loops are merged into one loops.json and scored with `junctura score`, which gives the
cross-validated category table; it is printed beside the in-sample row (`junctura evaluate`,
the compiled classifier) and the human row.

Also printed, to see what does not carry over: per category the approximate F1 of
`fit_cut_model.py` in sample and cross-validated, the classifier's squared error on the
labels per candidate kind in sample and held out, and the feature importances of the full
fit and the spread over the folds.

    python scripts/cross_validate.py target/cut_candidates.jsonl --psb ../shared/psb [--folds 5] [--seed 0]

Needs the release binary (cargo build --release) and scikit-learn (.venv-fit). Files go to
target/cv/ (one model, loops file and log per fold, the merged loops and the tables).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fit_cut_model as fcm  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / "target" / "release" / "junctura"
# The column order of docs/evaluation.md.
COLUMNS = ["Ant", "Armadillo", "Fourleg", "Hand", "Human", "Octopus", "Teddy", "Vase"]
# The inputs of `cut_features` (src/junction/improved.rs), in order.
FEATURE_NAMES = [
    "constant", "is neck", "is bend", "is branch", "ln radius / median radius", "ln radius / diagonal",
    "section -2r", "section -r", "section +r", "section +2r", "body section", "limb section",
    "inner sections", "curvature", "ln descriptor", "peak strength", "bend strength", "neck strength",
    "ln part area", "separates", "ln² part area", "bend wide angle",
]


def folds_by_model(models: list[dict], k: int, seed: int) -> list[list[dict]]:
    """K folds of whole models, stratified by category: each category's models (by id) shuffled
    with `seed` and dealt in turn, continuing where the previous category stopped so that the
    folds' sizes differ by at most one."""
    rng = np.random.default_rng(seed)
    by_cat: dict[str, list[dict]] = defaultdict(list)
    for m in models:
        by_cat[m["cat"]].append(m)
    folds: list[list[dict]] = [[] for _ in range(k)]
    turn = 0
    for cat in sorted(by_cat):
        ms = sorted(by_cat[cat], key=lambda m: m["id"])
        for i in rng.permutation(len(ms)):
            folds[turn % k].append(ms[i])
            turn += 1
    return folds


def run(cmd: list[str], log: Path) -> None:
    with log.open("w") as f:
        subprocess.run(cmd, check=True, stdout=f, stderr=subprocess.STDOUT)


def categories(table_json: Path) -> dict[str, dict]:
    return json.loads(table_json.read_text())["categories"]


def md_row(name: str, cats: dict[str, dict]) -> str:
    cells = [f"{100 * cats[c]['f1']:.1f}" if c in cats else "-" for c in COLUMNS + ["all"]]
    a = cats["all"]
    cells += [f"{100 * a['rate']:.1f}", f"{100 * a['precision']:.1f}"]
    return f"| {name} | " + " | ".join(cells) + " |"


def kind_errors(models: list[dict], pred: dict[int, float]) -> dict[str, float]:
    """Mean squared error of the predictions against the labels q, per candidate kind."""
    err: dict[str, list[float]] = defaultdict(list)
    for m in models:
        for c in fcm.scored(m):
            err[c["kind"]].append((pred[id(c)] - c["q"]) ** 2)
    return {k: float(np.mean(v)) for k, v in sorted(err.items())}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("candidates", type=Path)
    ap.add_argument("--psb", type=Path, default=ROOT.parent / "shared" / "psb")
    ap.add_argument("--folds", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out-dir", type=Path, default=ROOT / "target" / "cv")
    ap.add_argument("--reuse-in-sample", action="store_true",
                    help="take in_sample.json and human.json of --out-dir from an earlier run")
    args = ap.parse_args()
    out = args.out_dir
    out.mkdir(parents=True, exist_ok=True)
    models = fcm.load(args.candidates)
    folds = folds_by_model(models, args.folds, args.seed)
    print(f"{len(models)} models, {args.folds} folds by model (seed {args.seed}): "
          + ", ".join(str(len(f)) for f in folds))

    held: dict[int, float] = {}
    importances = []
    loops_files = []
    for k, test in enumerate(folds):
        ids = {m["id"] for m in test}
        train = [m for m in models if m["id"] not in ids]
        model = fcm.fit(train)
        importances.append(model.feature_importances_)
        held.update(dict(zip(*scored(model, test))))
        (out / f"fold{k}.json").write_text(fcm.as_json(model))
        loops = out / f"fold{k}.loops.json"
        fold_ids = [str(i) for i in sorted(ids)]
        print(f"fold {k}: {len(test)} models held out ({', '.join(fold_ids)}), fitted on {len(train)}")
        run([str(BIN), "evaluate", "--psb", str(args.psb), "--models", *fold_ids,
             "--cut-model", str(out / f"fold{k}.json"), "--loops-json", str(loops),
             "--json", str(out / f"fold{k}.table.json")], out / f"fold{k}.log")
        loops_files.append(loops)

    merged = {"method": None, "params": None, "models": {}}
    for path in loops_files:
        f = json.loads(path.read_text())
        merged["method"] = f["method"]
        merged["params"] = {**f["params"], "cut_model": f"{args.folds}-fold cross-validation by model, seed {args.seed}"}
        merged["models"].update(f["models"])
    (out / "cv.loops.json").write_text(json.dumps(merged))
    run([str(BIN), "score", str(out / "cv.loops.json"), "--psb", str(args.psb), "--json", str(out / "cv.json")],
        out / "cv.log")

    if not args.reuse_in_sample:
        run([str(BIN), "evaluate", "--psb", str(args.psb), "--json", str(out / "in_sample.json")],
            out / "in_sample.log")
        human = human_rows(args.psb)
        (out / "human.json").write_text(json.dumps({"categories": human}))
    human = categories(out / "human.json")
    cv, ins = categories(out / "cv.json"), categories(out / "in_sample.json")

    print()
    print("F1 % per category (matching rate and precision overall in the last two columns):")
    print()
    print("| run | " + " | ".join(COLUMNS) + " | all | rate | precision |")
    print("|---|" + "---|" * (len(COLUMNS) + 3))
    print(md_row("humans vs each other (`--human`)", human))
    print(md_row("junctura, in sample (compiled classifier)", ins))
    print(md_row(f"junctura, {args.folds}-fold cross-validated by model", cv))
    print()
    print("| category | in-sample rate | CV rate | in-sample precision | CV precision | F1 lost |")
    print("|---|---|---|---|---|---|")
    for c in sorted(COLUMNS + ["all"], key=lambda c: cv[c]["f1"] - ins[c]["f1"]):
        print(f"| {c} | {100 * ins[c]['rate']:.1f} | {100 * cv[c]['rate']:.1f} | {100 * ins[c]['precision']:.1f} | "
              f"{100 * cv[c]['precision']:.1f} | {100 * (ins[c]['f1'] - cv[c]['f1']):.1f} |")

    full = fcm.fit(models)
    ins_pred = dict(zip(*scored(full, models)))
    print()
    print("Approximate F1 of fit_cut_model.py (candidate labels, no loops):")
    print("| run | " + " | ".join(fcm.CATEGORIES) + " | all |")
    print("|---|" + "---|" * (len(fcm.CATEGORIES) + 1))
    print(fcm.row("fitted on all", fcm.approx_f1(models, lambda c: ins_pred[id(c)])))
    print(fcm.row(f"{args.folds}-fold by model", fcm.approx_f1(models, lambda c: held[id(c)])))
    print()
    print("Squared error of the classifier on the labels, per candidate kind:")
    e_in, e_cv = kind_errors(models, ins_pred), kind_errors(models, held)
    n_kind = defaultdict(int)
    for m in models:
        for c in fcm.scored(m):
            n_kind[c["kind"]] += 1
    print("| kind | candidates | in sample | held out | ratio |")
    print("|---|---|---|---|---|")
    for kind in e_in:
        print(f"| {kind} | {n_kind[kind]} | {e_in[kind]:.4f} | {e_cv[kind]:.4f} | {e_cv[kind] / e_in[kind]:.2f} |")
    print()
    print("Feature importances (impurity), full fit and min-max over the folds:")
    imp = np.array(importances)
    print("| feature | full fit | folds |")
    print("|---|---|---|")
    for i in np.argsort(-full.feature_importances_):
        if full.feature_importances_[i] > 0.005:
            print(f"| {FEATURE_NAMES[i]} | {full.feature_importances_[i]:.3f} | {imp[:, i].min():.3f}-{imp[:, i].max():.3f} |")


def scored(model, test: list[dict]) -> tuple[list[dict], list[float]]:
    """The candidates of `test` the classifier scores, and its predictions for them."""
    cands = [c for m in test for c in fcm.scored(m)]
    if not cands:
        return [], []
    x = np.array([c["x"] for c in cands], dtype=np.float32)
    return [id(c) for c in cands], [float(p) for p in model.predict(x)]


def human_rows(psb: Path) -> dict[str, dict]:
    """The human-agreement table of `junctura evaluate --human` (no analysis needed: random
    descriptor, one ray)."""
    text = subprocess.run([str(BIN), "evaluate", "--psb", str(psb), "--human", "--descriptor", "random",
                           "--ray-count", "1"], check=True, capture_output=True,
                          text=True).stdout
    rows = {}
    for line in text.split("human agreement:")[1].strip().splitlines()[1:]:
        cells = line.split()
        rows[cells[0]] = {"f1": float(cells[7]) / 100, "rate": float(cells[5]) / 100,
                          "precision": float(cells[6]) / 100}
    return rows


if __name__ == "__main__":
    main()
