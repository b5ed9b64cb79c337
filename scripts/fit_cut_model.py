"""Fit the junctura method's cut classifier and write it as Rust (`make fit-cuts`).

Input: the JSON lines of `examples/cut_candidates.rs` (every candidate cut of every PSB model,
its features, and per human segmentation the distance to the closest cut in cut radii).
Label of a candidate: the fraction q of the model's segmentations with a cut within one cut
radius (the protocol's admissibility) of its planar section (the dump's default, the labels
the compiled classifier was fitted on, from an earlier candidate set: docs/quality-log.md,
v3.13; a dump made with `--output-loops` labels the
loop `analyze` outputs instead, the measure for the approximate F1 of a selection).
Model: gradient-boosted regression trees on q (one model for every category), fitted on
every candidate but the necks along the principal axes (scored, not fitted on) and the
skeleton steps, which the method scores by a rule (the dump's
`step_score`; `STEP_SCORE` in `src/junction/improved.rs`). Printed: an approximate F1 per category (distinct cuts matched,
no one-to-one conflicts) for the fitted model, and leave-one-category-out, where each
category is scored by a model fitted on the seven others, the check that the classifier
does not learn categories. Output: `src/junction/cut_model.rs`, and with `--json` the same
trees as JSON (`{"base", "nodes": [[feature, threshold, left, right, value], ...], "roots"}`),
which `junctura evaluate --cut-model` reads in place of the compiled classifier.

    python scripts/fit_cut_model.py candidates.jsonl --out src/junction/cut_model.rs [--json model.json]
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
from sklearn.ensemble import GradientBoostingRegressor

CATEGORIES = ["Human", "Ant", "Octopus", "Teddy", "Hand", "Armadillo", "Vase", "Fourleg"]
TREES = dict(n_estimators=100, max_depth=3, learning_rate=0.05, subsample=0.8, min_samples_leaf=20, random_state=0)


def load(path: Path) -> list[dict]:
    models = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    for m in models:
        for c in m["cands"]:
            c["q"] = float(np.mean([d <= 1.0 for d in c["dr"]])) if c["dr"] else 0.0
            c["center"] = np.asarray(c["center"])
            if "axis" in c:
                c["axis"] = np.asarray(c["axis"])
    return models


def beside(m: dict, c: dict, k: dict) -> bool:
    """`Kept::beside`: `c` cuts another limb beside kept `k` (axes apart, neither on the
    other's cut-off side, at least the smaller radius apart). False for dumps without axes."""
    if "axis" not in c or "beside_axes" not in m:
        return False
    d = c["center"] - k["center"]
    return bool(
        abs(np.dot(c["axis"], k["axis"])) < m["beside_axes"]
        and np.dot(d, k["axis"]) <= 0.0
        and np.dot(d, c["axis"]) >= 0.0
        and np.linalg.norm(d) >= min(c["r"], k["r"])
    )


def select(m: dict, scores: np.ndarray) -> list[int]:
    """The method's selection (threshold, duplicate radius and cuts side by side as the dump
    recorded them; a flat cut's reach, a limb's end cut again (`Kept::stub_of`: the dump has
    no protrusions) and the parts' filters are left out)."""
    kept: list[int] = []
    for i in np.argsort(-scores, kind="stable"):
        if scores[i] < m["threshold"]:
            break
        c = m["cands"][i]
        if any(
            np.linalg.norm(c["center"] - k["center"]) < m["duplicate"] * max(c["r"], k["r"]) and not beside(m, c, k)
            for k in (m["cands"][j] for j in kept)
        ):
            continue
        kept.append(int(i))
    return kept


def method_score(m: dict, c: dict, score) -> float:
    """A candidate's score as `cut_score` gives it on a clean mesh: the classifier's, joint
    bends (`is_joint_bend`) at least `JOINT_BEND_SCORE`, steps `STEP_SCORE`."""
    if c["kind"] == "Step":
        return m["step_score"]
    return max(score(c), m["joint_bend_score"]) if c["joint_bend"] else score(c)


def approx_f1(models: list[dict], score, rules: bool = True) -> dict[str, float]:
    """F1 per category of the selection by `score` (with the method's rules, or `score` alone)."""
    acc: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0, 0.0])
    for m in models:
        s = np.array([method_score(m, c, score) if rules else score(c) for c in m["cands"]])
        chosen = [m["cands"][i] for i in select(m, s)] if len(s) else []
        matched = [len({c["best"][k] for c in chosen if c["dr"][k] <= 1.0}) for k in range(len(m["cuts"]))]
        a = acc[m["cat"]]
        a[0] += float(np.mean(matched)) if matched else 0.0
        a[1] += float(np.mean(m["cuts"])) if m["cuts"] else 0.0
        a[2] += len(chosen)
    out = {}
    total = [0.0, 0.0, 0.0]
    for cat, a in acc.items():
        out[cat] = f1(*a)
        total = [t + x for t, x in zip(total, a)]
    out["all"] = f1(*total)
    return out


def f1(matched: float, cuts: float, loops: float) -> float:
    r = matched / cuts if cuts else 0.0
    p = matched / loops if loops else 0.0
    return 2 * r * p / (r + p) if r + p else 0.0


def fitted(m: dict) -> list[dict]:
    """The candidates the classifier is fitted on: all but the rule-scored steps and the
    necks along the pieces' principal axes (`AxisNeck`, scored as necks, not fitted on:
    docs/quality-log.md, v3.13)."""
    return [c for c in m["cands"] if c["kind"] not in ("Step", "AxisNeck")]


def scored(m: dict) -> list[dict]:
    """The candidates the classifier scores (all but the rule-scored steps)."""
    return [c for c in m["cands"] if c["kind"] != "Step"]


def fit(models: list[dict]) -> GradientBoostingRegressor:
    x = np.array([c["x"] for m in models for c in fitted(m)], dtype=np.float32)
    y = np.array([c["q"] for m in models for c in fitted(m)])
    return GradientBoostingRegressor(**TREES).fit(x, y)


def scorer(model: GradientBoostingRegressor, models: list[dict]):
    cache = {}
    for m in models:
        cands = scored(m)
        if cands:
            pred = model.predict(np.array([c["x"] for c in cands], dtype=np.float32))
            for c, p in zip(cands, pred):
                cache[id(c)] = float(p)
    return lambda c: cache[id(c)]


def row(name: str, scores: dict[str, float]) -> str:
    cells = " | ".join(f"{100 * scores.get(c, 0.0):.1f}" for c in CATEGORIES + ["all"])
    return f"| {name} | {cells} |"


def trees(model: GradientBoostingRegressor) -> tuple[float, list[tuple], list[int]]:
    """The fitted trees in the layout of `cut_model.rs`: the base, the nodes (feature, threshold,
    left, right, leaf value with the learning rate; a feature of -1 marks a leaf) and the
    tree roots. Numbers are the decimal text the Rust file gets."""
    nodes: list[tuple] = []
    roots: list[int] = []
    lr = model.learning_rate
    for est in model.estimators_[:, 0]:
        t = est.tree_
        base = len(nodes)
        roots.append(base)
        for i in range(t.node_count):
            if t.children_left[i] < 0:
                nodes.append((-1, "0.0", 0, 0, f"{lr * t.value[i][0][0]:.7e}"))
            else:
                nodes.append(
                    (int(t.feature[i]), f"{np.float32(t.threshold[i])}", base + int(t.children_left[i]),
                     base + int(t.children_right[i]), "0.0")
                )
    return float(model.init_.constant_[0][0]), nodes, roots


def as_json(model: GradientBoostingRegressor) -> str:
    """The trees as the JSON `junctura evaluate --cut-model` reads: the numbers are those of the
    Rust file, each rounded to f32 as the Rust compiler rounds them."""
    init, nodes, roots = trees(model)
    f32 = lambda text: float(np.float32(float(text)))  # noqa: E731
    base = f32(f"{init:.7e}")
    return json.dumps(
        {"base": base, "nodes": [[f, f32(t), l, r, f32(v)] for f, t, l, r, v in nodes], "roots": roots}
    )


def rust(model: GradientBoostingRegressor, source: Path) -> str:
    init, nodes, roots = trees(model)
    return "\n".join(
        [
            "//! The cut classifier of the junctura method: gradient-boosted regression trees over",
            "//! [`super::improved::cut_features`], predicting the fraction of people who cut there.",
            f"//! Generated by `scripts/fit_cut_model.py` from `{source.name}` (`make fit-cuts`): do not edit.",
            '#![allow(clippy::excessive_precision, reason = "generated: the thresholds exactly as fitted")]',
            "",
            "/// The prediction before the first tree (the mean label).",
            f"pub(super) const BASE: f32 = {init:.7e};",
            "",
            "/// Nodes of every tree: (feature, threshold, left, right, leaf value). A feature of −1 marks a",
            "/// leaf; elsewhere a sample goes left when its feature is at most the threshold. Leaf values",
            "/// include the learning rate.",
            "#[rustfmt::skip]",
            "pub(super) const NODES: &[(i8, f32, u16, u16, f32)] = &[",
            *[f"    ({f}, {t}, {l}, {r}, {v})," for f, t, l, r, v in nodes],
            "];",
            "",
            "/// The root of each tree in [`NODES`].",
            "#[rustfmt::skip]",
            f"pub(super) const ROOTS: &[u16] = &[{', '.join(map(str, roots))}];",
            "",
        ]
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("candidates", type=Path)
    ap.add_argument("--out", type=Path, help="write the Rust model here")
    ap.add_argument("--json", type=Path, help="write the model as JSON here (for junctura evaluate --cut-model)")
    args = ap.parse_args()
    models = load(args.candidates)
    n = sum(len(m["cands"]) for m in models)
    print(f"{len(models)} models, {n} candidates")
    print("| run | " + " | ".join(CATEGORIES) + " | all |")
    print("|---|" + "---|" * (len(CATEGORIES) + 1))
    oracle = approx_f1(models, lambda c: 1.0 if c["q"] >= 0.5 else 0.0, rules=False)
    print(row("oracle (keep q >= 0.5)", oracle))
    model = fit(models)
    print(row("fitted on all", approx_f1(models, scorer(model, models))))
    # Each category scored by a model fitted on the others.
    held: dict[int, float] = {}
    for cat in CATEGORIES:
        train = [m for m in models if m["cat"] != cat]
        test = [m for m in models if m["cat"] == cat]
        if train and test:
            s = scorer(fit(train), test)
            held.update({id(c): s(c) for m in test for c in scored(m)})
    print(row("each category held out", approx_f1(models, lambda c: held[id(c)])))
    if args.out:
        args.out.write_text(rust(model, args.candidates))
        print(f"wrote {args.out} ({len(model.estimators_)} trees)")
    if args.json:
        args.json.write_text(as_json(model))
        print(f"wrote {args.json} ({len(model.estimators_)} trees)")


if __name__ == "__main__":
    main()
