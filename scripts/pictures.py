"""Pictures of the evaluation: one image per PSB model, and a contact sheet.

    python scripts/pictures.py [--psb ../shared/psb] [--out bench-out/pictures]
        [--categories Teddy Human] [--models 161 1 281] [--method junctura|paper]
        [--loops-json FILE] [--size 400] [--sheet FILE [--sheet-md FILE] [--sheet-only]]

For each selected model it reads `off/N.off` (`junctura.read_mesh`), runs
`junctura.analyze` (or takes the loops of a `junctura evaluate --loops-json` file),
and renders, with Blender headless (bpy, Workbench, about a second a model), two
views side by side in `<out>/N_<Category>.png`, from fixed directions relative to the
mesh's bounding box (along its shortest axis, tilted; then from the opposite side),
the longest axis up (PSB models are not consistently oriented):
- the mesh coloured by the descriptor with Moreland's cool-warm map (warm = high;
  `addon/colormap.py`, between the 1% and 99% quantiles),
- our handle loops as thick green tubes,
- the human cuts of one segmentation (`seg/N/N_k.seg` with the lowest k: mesh edges
  whose two faces carry different labels) as thin black tubes,
- a caption: model id, category, and the model's score by the project's own scorer
  (`target/release/junctura score` on a one-model loops file: cuts and matched are
  means over all the model's human segmentations, EVALUATION.md).
It also writes `<out>/loops.json` (every loop drawn), `<out>/pictures.json` (one record
per model: scores and image) and prints the scorer's category table for the run.

`--sheet FILE` composes the `--best` best and `--worst` worst models by F1 (one per
category while that is possible) into one PNG grid of `--tile`-pixel-high tiles;
`--sheet-md FILE` writes a markdown list of them. With `--sheet-only` nothing is
rendered: the sheet is made from an earlier run's `<out>/pictures.json`.
"""

import argparse
import importlib.util
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))

import blender_demo  # noqa: E402  (stage(): camera, light, world around the mesh)
import blender_session  # noqa: E402  (add_mesh_object(): a mesh object from numpy)


def _load_colormap():
    """The add-on's `colormap.py` (numpy only), imported by path."""
    spec = importlib.util.spec_from_file_location(
        "junctura_colormap", ROOT / "addon" / "colormap.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


colormap = _load_colormap()

LOOP_RGB = (0.05, 0.85, 0.15)
CUT_RGB = (0.0, 0.0, 0.0)
# Tube radii as fractions of the bounding-box diagonal.
LOOP_RADIUS = 0.0045
CUT_RADIUS = 0.0018
BACKGROUND = (0.32, 0.32, 0.34)


def parse_args():
    """Command-line arguments."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--psb",
        type=Path,
        default=ROOT.parent / "shared" / "psb",
        help="PSB folder: models.tsv, off/, seg/ (default ../shared/psb)",
    )
    ap.add_argument(
        "--out",
        type=Path,
        default=ROOT / "bench-out" / "pictures",
        help="where the images go (default bench-out/pictures)",
    )
    ap.add_argument("--categories", nargs="+", default=[], help="e.g. Teddy Human")
    ap.add_argument("--models", nargs="+", type=int, default=[], help="e.g. 161 1")
    ap.add_argument(
        "--method",
        choices=["junctura", "paper"],
        help="analyze's method (default: the loops file's, else junctura)",
    )
    ap.add_argument(
        "--loops-json",
        type=Path,
        help="draw the loops of this file (junctura evaluate --loops-json) instead of analysing",
    )
    ap.add_argument("--size", type=int, default=400, help="pixels per view (square)")
    ap.add_argument(
        "--junctura-bin",
        type=Path,
        default=ROOT / "target" / "release" / "junctura",
        help="the CLI whose `score` gives the numbers",
    )
    ap.add_argument("--sheet", type=Path, help="write a contact sheet PNG here")
    ap.add_argument("--sheet-md", type=Path, help="write the sheet's markdown list here")
    ap.add_argument(
        "--sheet-only",
        action="store_true",
        help="only make the sheet, from <out>/pictures.json",
    )
    ap.add_argument("--best", type=int, default=3, help="best models on the sheet")
    ap.add_argument("--worst", type=int, default=3, help="worst models on the sheet")
    ap.add_argument("--tile", type=int, default=240, help="sheet tile height, pixels")
    return ap.parse_args()


# ---------------------------------------------------------------- data (no bpy)


def read_models(psb):
    """(id, category) of every model in `models.tsv`, in file order."""
    rows = []
    for line in (psb / "models.tsv").read_text().splitlines()[1:]:
        parts = line.split()
        if len(parts) >= 2:
            rows.append((int(parts[0]), parts[1]))
    return rows


def select_models(models, categories, ids):
    """The models of `categories` (all when empty), or exactly `ids` (in that order)."""
    known = dict(models)
    if ids:
        missing = [i for i in ids if i not in known]
        if missing:
            raise SystemExit(f"models not in models.tsv: {missing}")
        return [(i, known[i]) for i in ids]
    cats = {c.lower() for c in categories}
    unknown = cats - {c.lower() for _, c in models}
    if unknown:
        raise SystemExit(f"unknown categories: {sorted(unknown)}")
    return [(i, c) for i, c in models if not cats or c.lower() in cats]


def first_segmentation(psb, model_id):
    """Path of the model's human segmentation with the lowest k (`seg/N/N_k.seg`)."""
    found = sorted(
        (psb / "seg" / str(model_id)).glob(f"{model_id}_*.seg"),
        key=lambda p: int(p.stem.rsplit("_", 1)[1]),
    )
    if not found:
        raise SystemExit(f"no segmentation for model {model_id} in {psb / 'seg'}")
    return found[0]


def cut_edges(triangles, labels):
    """(E, 2) mesh edges whose two faces carry different labels (manifold pairs only)."""
    t = np.asarray(triangles, dtype=np.int64)
    if len(labels) != len(t):
        raise SystemExit(f"{len(labels)} labels for {len(t)} faces")
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    face = np.tile(np.arange(len(t)), 3)
    e.sort(axis=1)
    key = e[:, 0] * (t.max() + 1) + e[:, 1]
    order = np.argsort(key, kind="stable")
    key, e, face = key[order], e[order], face[order]
    pair = np.flatnonzero(key[1:] == key[:-1])
    differ = labels[face[pair]] != labels[face[pair + 1]]
    return e[pair[differ]]


def chain_edges(edges):
    """Join edges into polylines: a list of (vertex ids, closed) at branch and end points."""
    nbr = {}
    for a, b in edges.tolist():
        nbr.setdefault(a, []).append(b)
        nbr.setdefault(b, []).append(a)
    used = set()
    chains = []

    def walk(start, nxt):
        path = [start]
        prev, cur = start, nxt
        used.add((min(prev, cur), max(prev, cur)))
        while True:
            path.append(cur)
            if len(nbr[cur]) != 2 or cur == start:
                break
            step = nbr[cur][0] if nbr[cur][1] == prev else nbr[cur][1]
            if (min(cur, step), max(cur, step)) in used:
                break
            used.add((min(cur, step), max(cur, step)))
            prev, cur = cur, step
        closed = path[0] == path[-1]
        return (path[:-1] if closed else path), closed

    # Open chains start at branch and end points; what is left are cycles.
    for v in [v for v, n in nbr.items() if len(n) != 2] + list(nbr):
        for w in nbr[v]:
            if (min(v, w), max(v, w)) not in used:
                chains.append(walk(v, w))
    return chains


def score_model(cli, psb, model_id, category, loops):
    """The project's score of one model's loops: {cuts, loops, matched, recall, precision, f1}."""
    payload = {
        "method": "pictures",
        "params": {},
        "models": {str(model_id): {"loops": loops, "seconds": 0.0}},
    }
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(payload, f)
        path = Path(f.name)
    try:
        text = run_cli(cli, ["score", str(path), "--psb", str(psb)])
    finally:
        path.unlink()
    for line in text.splitlines():
        parts = line.split()
        if parts and parts[0] == category:
            cuts, n, matched, rate, prec, f1 = map(float, parts[2:8])
            return {
                "cuts": cuts,
                "loops": n,
                "matched": matched,
                "recall": rate / 100,
                "precision": prec / 100,
                "f1": f1 / 100,
            }
    raise SystemExit(f"no {category} row in the scorer's output:\n{text}")


def run_cli(cli, args):
    """Run the junctura CLI, returning stdout; exit with its stderr when it fails."""
    done = subprocess.run([str(cli), *args], capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{cli} {' '.join(args)} failed:\n{done.stderr.strip()}")
    return done.stdout


def caption(rec):
    """One line: id, category, the score."""
    return (
        f"{rec['id']} {rec['category']}   matched {rec['matched']:.1f} / cuts "
        f"{rec['cuts']:.1f}   loops {rec['loops']:.0f}   F1 {100 * rec['f1']:.0f}%"
    )


# ---------------------------------------------------------------- drawing (bpy)


def add_tubes(bpy, parent, name, polylines, radius, rgb):
    """One curve object of POLY splines (bevelled to tubes), parented to `parent`.

    `polylines` holds ((K, 3) points in the parent's local coordinates, closed) pairs.
    """
    cu = bpy.data.curves.new(name, "CURVE")
    cu.dimensions = "3D"
    cu.bevel_depth = radius
    cu.bevel_resolution = 2
    for points, closed in polylines:
        if len(points) < 2:
            continue
        sp = cu.splines.new("POLY")
        sp.points.add(len(points) - 1)
        co4 = np.ones((len(points), 4), np.float32)
        co4[:, :3] = points
        sp.points.foreach_set("co", co4.ravel())
        sp.use_cyclic_u = closed
    mat = bpy.data.materials.new(name)
    mat.diffuse_color = (*rgb, 1.0)
    cu.materials.append(mat)
    ob = bpy.data.objects.new(name, cu)
    bpy.context.scene.collection.objects.link(ob)
    ob.parent = parent
    return ob


def workbench(bpy, size):
    """Workbench, colour from the active colour attribute, Standard view, a caption stamp."""
    scene = bpy.context.scene
    scene.render.engine = "BLENDER_WORKBENCH"
    shading = scene.display.shading
    shading.light = "STUDIO"
    shading.color_type = "VERTEX"
    shading.show_specular_highlight = False
    scene.display.render_aa = "FXAA"  # 8 samples cost 1-2 s a render on llvmpipe
    scene.world.color = BACKGROUND
    scene.view_settings.view_transform = "Standard"
    scene.render.resolution_x = size
    scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.compression = 15  # blender_demo's 90 costs seconds here
    r = scene.render
    for name in dir(r):
        if name.startswith("use_stamp_"):
            setattr(r, name, False)
    r.use_stamp = True
    r.use_stamp_note = True
    r.stamp_font_size = max(10, size // 28)
    r.stamp_foreground = (1.0, 1.0, 1.0, 1.0)
    r.stamp_background = (0.0, 0.0, 0.0, 0.55)


def load_pixels(bpy, path):
    """(H, W, 4) float32 pixels of an image file, top row first."""
    im = bpy.data.images.load(str(path))
    w, h = im.size
    px = np.empty(w * h * 4, np.float32)
    im.pixels.foreach_get(px)
    bpy.data.images.remove(im)
    return px.reshape(h, w, 4)[::-1]


def save_pixels(bpy, pixels, path, levels=256):
    """Write (H, W, 4) float pixels, top row first, as an 8-bit RGB PNG.

    `levels` below 256 rounds every channel to that many steps first, which makes the
    PNG compress much better (64 levels: about half the size, no visible banding).
    """
    h, w = pixels.shape[:2]
    if levels < 256:
        pixels = np.round(np.asarray(pixels) * (levels - 1)) / (levels - 1)
    im = bpy.data.images.new("junctura_out", w, h, alpha=False)
    im.pixels.foreach_set(np.ascontiguousarray(pixels[::-1], np.float32).ravel())
    im.filepath_raw = str(path)
    im.file_format = "PNG"
    im.save()
    bpy.data.images.remove(im)


def view_frame(v):
    """The fixed view of a mesh from its bounding box: (forward, right, up, longest axis).

    The camera looks along the box's shortest axis (the largest silhouette; limbs mostly
    lie across it), tilted towards the middle and the longest axis so that loops around
    limbs in the image plane show as ellipses, not edge-on; the longest axis is up.
    """
    order = np.argsort(v.max(axis=0) - v.min(axis=0))  # shortest, middle, longest
    axes = np.eye(3)[order]
    n, m, u = axes[0], axes[1], axes[2]
    back = n + 0.5 * m + 0.35 * u  # from the centre towards the camera
    back /= np.linalg.norm(back)
    right = np.cross(u, back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    return -back, right, up, u


def render_model(bpy, rec, v, t, colors, loops, cuts, png, size):
    """Render the front and back views of one model side by side into `png`.

    One render of two copies: the mesh (with its tubes) and a linked copy turned 180
    degrees about its longest box axis, beside it; an orthographic camera frames both.
    """
    from mathutils import Matrix

    bpy.ops.wm.read_homefile(use_empty=True)
    ob = blender_session.add_mesh_object(bpy, f"PSB_{rec['id']}", v, t)
    me = ob.data
    me.shade_smooth()
    me.color_attributes.new("descriptor", "FLOAT_COLOR", "POINT")
    me.color_attributes["descriptor"].data.foreach_set("color", colors.ravel())
    me.color_attributes.active_color_name = "descriptor"

    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    tubes = [
        add_tubes(bpy, ob, "human_cuts", cuts, CUT_RADIUS * diag, CUT_RGB),
        add_tubes(bpy, ob, "loops", loops, LOOP_RADIUS * diag, LOOP_RGB),
    ]
    scene = bpy.context.scene
    copy = bpy.data.objects.new(ob.name + "_back", me)
    scene.collection.objects.link(copy)
    for tube in tubes:
        twin = bpy.data.objects.new(tube.name + "_back", tube.data)
        scene.collection.objects.link(twin)
        twin.parent = copy

    forward, right, up, axis = view_frame(v)
    centre = 0.5 * (v.max(axis=0) + v.min(axis=0))
    turn = 2.0 * np.outer(axis, axis) - np.eye(3)  # 180 degrees about `axis`
    turned = (v - centre) @ turn.T + centre
    pad = 0.04 * diag

    def extent(points):
        x, y = points @ right, points @ up
        return x.min(), x.max(), y.min(), y.max()

    x0, x1, y0, y1 = extent(v)
    u0, u1, w0, w1 = extent(turned)
    shift = (x1 + pad - u0) * right  # the copy's left edge just right of the original
    placed = np.eye(4)
    placed[:3, :3] = turn
    placed[:3, 3] = centre - turn @ centre + shift
    copy.matrix_world = Matrix(placed.tolist())

    blender_demo.stage(bpy, ob, size, 1)  # camera, sun, world; re-aimed below
    workbench(bpy, size)
    scene.render.resolution_x = 2 * size
    lo_x, hi_x = x0, u1 + (x1 + pad - u0)
    lo_y, hi_y = min(y0, w0), max(y1, w1)
    mid = centre + (0.5 * (lo_x + hi_x) - centre @ right) * right
    cam = scene.camera
    cam.data.type = "ORTHO"
    # A margin all round, and a band on top for the caption.
    scale = 1.1 * max(hi_x - lo_x, 2.0 * 1.08 * (hi_y - lo_y)) + pad
    cam.data.ortho_scale = scale
    mid += (0.5 * (lo_y + hi_y) - centre @ up + 0.02 * scale) * up
    cam.data.clip_start = 0.01 * diag
    cam.data.clip_end = 10.0 * diag
    frame = np.eye(4)
    frame[:3, 0], frame[:3, 1], frame[:3, 2] = right, up, -forward
    frame[:3, 3] = mid - 3.0 * diag * forward
    cam.matrix_world = Matrix(frame.tolist())

    scene.render.stamp_note_text = caption(rec)
    scene.render.filepath = str(png)
    bpy.ops.render.render(write_still=True)


# ---------------------------------------------------------------- contact sheet


def resize(pixels, height):
    """Area-average (or linearly stretch) an (H, W, C) image to `height` rows."""
    h, w = pixels.shape[:2]
    width = max(1, round(w * height / h))

    def weights(n_in, n_out):
        # Row i of the matrix averages the input span [i, i+1) * n_in / n_out.
        edges = np.linspace(0.0, n_in, n_out + 1)
        m = np.zeros((n_out, n_in))
        for i in range(n_out):
            lo, hi = edges[i], edges[i + 1]
            j = np.arange(int(np.floor(lo)), min(n_in, int(np.ceil(hi))))
            m[i, j] = np.minimum(hi, j + 1) - np.maximum(lo, j)
        return m / m.sum(axis=1, keepdims=True)

    ry, rx = weights(h, height), weights(w, width)
    rows = np.tensordot(ry, pixels, axes=(1, 0))  # (height, w, C)
    return np.tensordot(rows, rx, axes=(1, 1)).transpose(0, 2, 1).astype(np.float32)


def choose_sheet(records, best, worst):
    """The `best` highest and `worst` lowest F1 records, one per category while possible."""

    def pick(ordered, n, taken):
        chosen, cats = [], set()
        for rec in ordered:  # first pass: distinct categories
            if len(chosen) < n and rec["category"] not in cats and rec["id"] not in taken:
                chosen.append(rec)
                cats.add(rec["category"])
        for rec in ordered:  # then fill up
            if len(chosen) < n and rec not in chosen and rec["id"] not in taken:
                chosen.append(rec)
        return chosen

    ordered = sorted(records, key=lambda r: (-r["f1"], r["id"]))
    top = pick(ordered, best, set())
    low = pick(ordered[::-1], worst, {r["id"] for r in top})
    return top, low


def make_sheet(bpy, out_dir, records, args):
    """Write the contact sheet (and its markdown list) of the best and worst models."""
    top, low = choose_sheet(records, args.best, args.worst)
    chosen = top + low
    if not chosen:
        raise SystemExit("no models to put on the sheet")
    tiles = [resize(load_pixels(bpy, out_dir / r["image"]), args.tile) for r in chosen]
    cols = 2 if len(tiles) > 3 else 1
    rows = -(-len(tiles) // cols)
    pad = 4
    tw = max(t.shape[1] for t in tiles)
    sheet = np.full(
        (rows * (args.tile + pad) + pad, cols * (tw + pad) + pad, 4), 1.0, np.float32
    )
    # Column-major: the best down the left column, the worst down the right.
    for k, tile in enumerate(tiles):
        c, r = divmod(k, rows)
        y, x = pad + r * (args.tile + pad), pad + c * (tw + pad)
        sheet[y : y + tile.shape[0], x : x + tile.shape[1]] = tile
    args.sheet.parent.mkdir(parents=True, exist_ok=True)
    save_pixels(bpy, sheet, args.sheet, levels=64)
    print(f"wrote {args.sheet} ({len(chosen)} models)")
    if args.sheet_md:
        write_sheet_md(args.sheet_md, args.sheet, top, low, records)
        print(f"wrote {args.sheet_md}")


def write_sheet_md(path, sheet, top, low, records):
    """A short markdown page: the sheet, which models, their scores, the command."""
    method = records[0].get("method", "junctura") if records else "junctura"

    def rows(recs):
        return [
            f"| {r['id']} | {r['category']} | {r['cuts']:.1f} | {r['loops']:.0f} | "
            f"{r['matched']:.1f} | {100 * r['f1']:.0f} |"
            for r in recs
        ]

    try:
        rel = sheet.resolve().relative_to(path.resolve().parent)
    except ValueError:
        rel = sheet
    head = "| model | category | cuts | loops | matched | F1 % |\n|---|---|---|---|---|---|"
    text = "\n".join(
        [
            "# Pictures",
            "",
            f"![contact sheet]({rel})",
            "",
            f"Left column: the {len(top)} best models by F1 (method `{method}`, one per",
            f"category); right column: the {len(low)} worst, out of {len(records)} models.",
            "Each tile shows the front and the back of a model: the descriptor in Moreland's",
            "cool-warm map (warm = high), our handle loops as thick green tubes, and the cuts of",
            "one human segmentation (the first, `seg/N/N_0.seg`) as thin black tubes.",
            "Cuts, matched and F1 are the project scorer's (`junctura score`; EVALUATION.md):",
            "cuts and matched are means over all of a model's human segmentations, not only",
            "the one drawn.",
            "",
            "Best:",
            "",
            head,
            *rows(top),
            "",
            "Worst:",
            "",
            head,
            *rows(low),
            "",
            "Made with `make pictures pictures-sheet` (images of every model in",
            "`bench-out/pictures/`, then this sheet); `scripts/pictures.py --help` lists the options.",
            "",
        ]
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


# ---------------------------------------------------------------- main


def load_loops_file(path):
    """(method, params, {id: {"loops": [...], "seconds": s}}) of a loops.json."""
    try:
        data = json.loads(path.read_text())
        loops = {
            int(k): {"loops": m["loops"], "seconds": float(m.get("seconds", 0.0))}
            for k, m in data["models"].items()
        }
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise SystemExit(f"cannot read loops file {path}: {e}")
    return data.get("method", ""), data.get("params", {}), loops


def analyze_options(method, params):
    """Keyword arguments of junctura.analyze from a loops file's params."""
    kw = {"method": method}
    for key in ("ray_count", "cone_angle", "aggregate", "k_neighbors", "threshold_quantile", "ray_seed"):
        if key in params:
            kw[key] = params[key]
    if params.get("descriptor"):
        kw["descriptor"] = params["descriptor"]
    return kw


def main():
    """Analyse (or read loops), score, render every model; then the sheet."""
    args = parse_args()
    psb = args.psb.resolve()
    if not (psb / "models.tsv").is_file():
        raise SystemExit(
            f"no PSB folder at {psb} (models.tsv, off/, seg/): pass --psb DIR"
        )
    out_dir = args.out.resolve()
    index = out_dir / "pictures.json"
    if args.sheet_only:
        if args.sheet is None:
            raise SystemExit("--sheet-only needs --sheet FILE")
        if not index.is_file():
            raise SystemExit(f"no {index}: run without --sheet-only first")
        import bpy

        make_sheet(bpy, out_dir, json.loads(index.read_text())["models"], args)
        return
    if not args.junctura_bin.is_file():
        raise SystemExit(
            f"no junctura CLI at {args.junctura_bin}: run `cargo build --release`"
        )

    file_loops, params = None, {}
    method = args.method or "junctura"
    label = method  # whose loops are drawn
    if args.loops_json:
        file_method, params, file_loops = load_loops_file(args.loops_json)
        if args.method is None and file_method in ("junctura", "paper"):
            method = file_method
        label = file_method or args.loops_json.name
    chosen = select_models(read_models(psb), args.categories, args.models)
    if file_loops is not None:
        missing = [i for i, _ in chosen if i not in file_loops]
        if args.models and missing:
            raise SystemExit(f"models not in {args.loops_json}: {missing}")
        chosen = [(i, c) for i, c in chosen if i in file_loops]
    if not chosen:
        raise SystemExit("no models selected")

    import bpy  # after the argument checks: it takes a second
    import junctura

    out_dir.mkdir(parents=True, exist_ok=True)
    records, all_loops = [], {}
    t_start = time.perf_counter()
    for n, (model_id, category) in enumerate(chosen, 1):
        t0 = time.perf_counter()
        v, t = junctura.read_mesh(psb / "off" / f"{model_id}.off")
        result = junctura.analyze(v, t, **analyze_options(method, params))
        t1 = time.perf_counter()
        if file_loops is not None:
            all_loops[str(model_id)] = file_loops[model_id]
        else:
            loops = [j.loop.tolist() for j in result.junctions]
            all_loops[str(model_id)] = {"loops": loops, "seconds": t1 - t0}
        loops = all_loops[str(model_id)]["loops"]
        rec = {"id": model_id, "category": category, "method": label}
        rec.update(score_model(args.junctura_bin, psb, model_id, category, loops))

        seg = first_segmentation(psb, model_id)
        labels = np.loadtxt(seg, dtype=np.int64, ndmin=1)
        cuts = [(v[ids], closed) for ids, closed in chain_edges(cut_edges(t, labels))]
        colors = colormap.coolwarm_linear(colormap.normalize(result.descriptor))
        polylines = [(np.asarray(p, np.float32), True) for p in loops]
        rec["segmentation"] = seg.name
        rec["image"] = f"{model_id}_{category}.png"
        render_model(bpy, rec, v, t, colors, polylines, cuts, out_dir / rec["image"], args.size)
        records.append(rec)
        print(
            f"[{n}/{len(chosen)}] {caption(rec)}   ({t1 - t0:.1f} s analysis, "
            f"{time.perf_counter() - t1:.1f} s drawing)",
            flush=True,
        )

    loops_path = out_dir / "loops.json"
    run = {"method": label, "params": params, "models": all_loops}
    loops_path.write_text(json.dumps(run))
    index.write_text(json.dumps({"psb": str(psb), "models": records}, indent=1))
    print(run_cli(args.junctura_bin, ["score", str(loops_path), "--psb", str(psb)]), end="")
    print(f"wrote {len(records)} images to {out_dir} in {time.perf_counter() - t_start:.0f} s")
    if args.sheet:
        make_sheet(bpy, out_dir, records, args)


if __name__ == "__main__":
    main()
