#!/usr/bin/env python3
"""Stage timings of junctura from Python, single- and multi-threaded, against peers.

Run with the project's venv after ``make wheel`` (``make bench`` does both)::

    .venv/bin/python scripts/bench.py [--quick] [--rounds N] [--json OUT] [--no-peers]

For the teddy (PSB 161, from ``../shared/psb`` or ``$JUNCTURA_PSB``, skipped when absent)
and a generated 1M-vertex articulated shape (a body with a head and five limbs, smooth
unions, ``--quick`` skips it), it prints:

- the time of every stage of ``junctura.analyze`` (its ``diagnostics["timings"]``), the
  call's wall and CPU time, and rays per second, with ``RAYON_NUM_THREADS=1`` and ``=2``
  (each in its own subprocess, 1- and 2-thread runs interleaved round by round);
- the Python boundary: the call's wall time minus its stages, next to the ``junctura
  analyze`` CLI's own stage timings on the same mesh (``target/release/junctura``, built
  by ``cargo bench``; skipped when absent);
- peers measured in the same run, so the ratios hold whatever the machine's load:
  Embree 4 (``embreex`` from PyPI, installed on first use with ``pip install --target
  target/bench-peer/embreex``; single-threaded) casting the same number of rays of the same
  cone, and CGAL 5.5's ``sdf_values`` (when ``/usr/include/CGAL`` exists, e.g. Debian's
  ``libcgal-dev``; compiled once into ``target/bench-peer``; single-threaded; teddy only).
  A peer that cannot be installed is reported as unavailable; nothing fails.

Figures, not assertions: the issue targets are printed next to the measured values and the
script exits 0 either way. The machine's load average is printed before and after every
measurement. Results also go to ``--json`` (default ``target/bench/bench.json``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
PSB = Path(os.environ.get("JUNCTURA_PSB", ROOT.parent / "shared" / "psb"))
PEER_DIR = ROOT / "target" / "bench-peer"
EMBREEX = "embreex==4.4.0.post1"
RAY_COUNT = 30
CONE_ANGLE = 120.0
GOLDEN_ANGLE = np.pi * (3.0 - np.sqrt(5.0))
# Speed targets on the teddy with 2 threads.
TARGET_RADIUS_DESCRIPTOR = 0.25
TARGET_ANALYZE = 0.3

CGAL_SOURCE = r"""
// CGAL 5.5 sdf_values (raw, no post-processing) on an OFF mesh: prints JSON timings.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/mesh_segmentation.h>
#include <chrono>
#include <cstdlib>
#include <iostream>
typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
int main(int argc, char** argv) {
  if (argc < 2) { std::cerr << "usage: cgal_sdf MESH.off [RAYS]\n"; return 2; }
  Mesh mesh;
  if (!CGAL::IO::read_polygon_mesh(argv[1], mesh)) { std::cerr << "cannot read " << argv[1] << "\n"; return 1; }
  int rays = argc > 2 ? std::atoi(argv[2]) : 25;
  auto sdf = mesh.add_property_map<Mesh::Face_index, double>("f:sdf").first;
  auto t0 = std::chrono::steady_clock::now();
  CGAL::sdf_values(mesh, sdf, 2.0 / 3.0 * CGAL_PI, rays, false);
  auto t1 = std::chrono::steady_clock::now();
  std::cout << "{\"faces\": " << mesh.number_of_faces() << ", \"rays_per_face\": " << rays
            << ", \"seconds\": " << std::chrono::duration<double>(t1 - t0).count() << "}" << std::endl;
}
"""


# --------------------------------------------------------------------------- meshes


def articulated_mesh(n_lat: int = 708, n_lon: int = 1414) -> tuple[np.ndarray, np.ndarray]:
    """A closed star-shaped body with a head and five limbs: (V, 3) float32, (F, 3) uint32.

    A latitude-longitude sphere (poles on ±y) whose radius along every direction is a
    smooth maximum of a unit body and capped tubes from the centre (soft minimum of the
    tube's side and its end), so the limbs join the body in smooth fillets. The default
    grid has 708 x 1414 + 2 = 1,001,114 vertices and 2,002,224 faces; it is closed,
    manifold and outward.
    """
    theta = np.pi * np.arange(1, n_lat + 1) / (n_lat + 1)
    phi = 2.0 * np.pi * np.arange(n_lon) / n_lon
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    d = np.stack([st * np.cos(phi), np.broadcast_to(ct, (n_lat, n_lon)), st * np.sin(phi)], axis=-1)
    d = np.vstack([[0.0, 1.0, 0.0], d.reshape(-1, 3), [0.0, -1.0, 0.0]])
    limbs = [  # (axis, tube radius, length from the centre)
        ((0.0, 0.0, 1.0), 0.55, 1.9),
        ((0.9, -0.1, -0.3), 0.30, 2.6),
        ((-0.9, -0.1, -0.3), 0.30, 2.6),
        ((0.35, -0.35, -0.85), 0.38, 2.4),
        ((-0.35, -0.35, -0.85), 0.38, 2.4),
        ((0.0, 0.8, -0.6), 0.22, 2.3),
    ]
    sharp = 12.0
    terms = [np.ones(len(d))]
    for axis, rho, length in limbs:
        a = np.asarray(axis) / np.linalg.norm(axis)
        c = d @ a
        side = rho / np.sqrt(np.clip(1.0 - c * c, 1e-12, None))
        tip = np.where(c > 1e-6, length / np.maximum(c, 1e-6), 0.0)
        r = -np.log(np.exp(-sharp * side) + np.exp(-sharp * tip)) / sharp
        terms.append(np.where(c > 0.0, r, 0.0))
    t_all = np.stack(terms)
    top = t_all.max(0)
    radius = top + np.log(np.exp(sharp * (t_all - top)).sum(0)) / sharp
    v = (d * radius[:, None]).astype(np.float32)
    idx = 1 + np.arange(n_lat * n_lon).reshape(n_lat, n_lon)
    nxt = np.roll(idx, -1, axis=1)
    a, b, c, e = idx[:-1], nxt[:-1], idx[1:], nxt[1:]
    quads = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([b, e, c], -1).reshape(-1, 3)])
    north = np.stack([np.zeros(n_lon, np.int64), nxt[0], idx[0]], -1)
    south = np.stack([np.full(n_lon, len(d) - 1), idx[-1], nxt[-1]], -1)
    return v, np.concatenate([north, quads, south]).astype(np.uint32)


def write_off(path: Path, v: np.ndarray, t: np.ndarray) -> None:
    """Writes an OFF text file."""
    with open(path, "w") as f:
        f.write(f"OFF\n{len(v)} {len(t)} 0\n")
        np.savetxt(f, v, fmt="%.7g")
        np.savetxt(f, np.hstack([np.full((len(t), 1), 3, np.int64), t.astype(np.int64)]), fmt="%d")


def load_mesh(path: str) -> tuple[np.ndarray, np.ndarray]:
    """An .npz (v, t) or any file junctura.read_mesh reads."""
    if path.endswith(".npz"):
        z = np.load(path)
        return z["v"], z["t"]
    import junctura

    return junctura.read_mesh(path)


# --------------------------------------------------------------------------- rays (peer)


def cone_rays(v: np.ndarray, t: np.ndarray, first: int, last: int, n: int = RAY_COUNT, normals=None):
    """Origins and directions of `n` rays per vertex of [first, last): the cone of junctura's
    shape radius (full opening 120 degrees about the inward area-weighted normal, uniform in
    solid angle on a golden-angle spiral, spun per vertex), origins offset by 1e-5 of the
    bounding-box diagonal along the ray."""
    p = v[first:last].astype(np.float64)
    axis = -normals[first:last]
    s = np.where(axis[:, 2] >= 0.0, 1.0, -1.0)
    a = -1.0 / (s + axis[:, 2])
    bb = axis[:, 0] * axis[:, 1] * a
    b1 = np.stack([1.0 + s * axis[:, 0] ** 2 * a, s * bb, -s * axis[:, 0]], -1)
    b2 = np.stack([bb, s + axis[:, 1] ** 2 * a, -axis[:, 1]], -1)
    cos_h = np.cos(np.radians(CONE_ANGLE) / 2.0)
    i = np.arange(n)
    c = 1.0 - (1.0 - cos_h) * (i + 0.5) / n
    sn = np.sqrt(1.0 - c * c)
    phi0 = (np.arange(first, last) * 0.6180339887498949 % 1.0) * 2.0 * np.pi
    ph = phi0[:, None] + i[None, :] * GOLDEN_ANGLE
    d = (
        axis[:, None, :] * c[None, :, None]
        + (b1[:, None, :] * np.cos(ph)[..., None] + b2[:, None, :] * np.sin(ph)[..., None]) * sn[None, :, None]
    )
    d = d.reshape(-1, 3)
    eps = 1e-5 * float(np.linalg.norm(v.max(0) - v.min(0)))
    o = np.repeat(p, n, axis=0) + eps * d
    return o.astype(np.float32), d.astype(np.float32)


def vertex_normals(v: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Unit area-weighted vertex normals (float64)."""
    p = v.astype(np.float64)
    fn = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    n = np.zeros_like(p)
    for k in range(3):
        for j in range(3):
            n[:, j] += np.bincount(t[:, k], weights=fn[:, j], minlength=len(p))
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)


# --------------------------------------------------------------------------- workers


def worker_analyze(job: dict) -> dict:
    """Runs junctura.analyze `repeats` times after one warm-up call."""
    import junctura

    v, t = load_mesh(job["mesh"])
    junctura.mesh_diagnostics(v, t)  # warm-up: page the arrays in, load the module
    if job["repeats"] > 1:
        junctura.analyze(v, t)  # warm-up (skipped for single runs on large meshes)
    runs = []
    sample = job.get("sample", "auto")
    # Every other run (the first after the warm-up) has its triangles' corners rotated (the
    # same surface in other bits), so that no run finds the surface, BVH or candidate cuts
    # the call before kept: each is a whole analysis. The re-extraction after it is the
    # slider's, on what it kept.
    turned = np.ascontiguousarray(t[:, [1, 2, 0]])
    for i in range(job["repeats"]):
        tri = turned if i % 2 == 0 else t
        load = os.getloadavg()[0]
        c0, w0 = time.process_time(), time.perf_counter()
        a = junctura.analyze(v, tri, sample=sample)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        d = a.diagnostics
        # Re-extraction from the cached fields (a threshold slider in Blender).
        w0 = time.perf_counter()
        junctura.extract_junctions(v, tri, a.shape_radius, a.descriptor)
        extract = time.perf_counter() - w0
        runs.append({"wall": wall, "cpu": cpu, "load": load, "timings": dict(d["timings"]), "rays": d["rays_cast"],
                     "sampled": d["sampled_vertices"], "junctions": len(a.junctions), "extract": extract})
    w0 = time.perf_counter()
    junctura.mesh_diagnostics(v, t)
    validate = time.perf_counter() - w0
    out = {"runs": runs, "python_validate": validate, "vertices": len(v), "faces": len(t),
           "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    if job.get("radius_cpu"):
        # CPU seconds of the shape radius alone (all threads): rays per CPU-second do not
        # depend on how much of the machine other jobs take.
        c0, w0 = time.process_time(), time.perf_counter()
        junctura.shape_radius(v, t)
        out["radius_wall"], out["radius_cpu"] = time.perf_counter() - w0, time.process_time() - c0
    return out


def worker_embree(job: dict) -> dict:
    """Casts the cone rays of every vertex with Embree (embreex), in chunks; only the
    casts are timed."""
    sys.path.insert(0, job["peer_path"])
    from embreex import rtcore_scene as rtcs
    from embreex.mesh_construction import TriangleMesh

    v, t = load_mesh(job["mesh"])
    normals = vertex_normals(v, t)
    w0 = time.perf_counter()
    scene = rtcs.EmbreeScene()
    TriangleMesh(scene, v[t].astype(np.float32))
    build = time.perf_counter() - w0
    # The first cast commits the scene (builds Embree's BVH): time it apart.
    o, d = cone_rays(v, t, 0, 1, normals=normals)
    w0 = time.perf_counter()
    scene.run(o, d, output=1)
    build += time.perf_counter() - w0
    block = 65536
    cast = cpu = 0.0
    rays = hits = 0
    half = []
    for first in range(0, len(v), block):
        last = min(first + block, len(v))
        o, d = cone_rays(v, t, first, last, normals=normals)
        c0, w0 = time.process_time(), time.perf_counter()
        r = scene.run(o, d, output=1)
        cast += time.perf_counter() - w0
        cpu += time.process_time() - c0
        hit = r["primID"] >= 0
        rays += len(o)
        hits += int(hit.sum())
        if job.get("radius"):
            tf = np.where(hit, r["tfar"], np.nan).reshape(-1, RAY_COUNT)
            half.append(0.5 * np.nanmedian(tf, axis=1))
    out = {"build": build, "cast": cast, "cpu": cpu, "rays": rays, "hits": hits}
    if job.get("radius"):
        np.save(job["radius"], np.concatenate(half).astype(np.float32))
    return out


def cpu_seconds() -> tuple[float, float, float]:
    """(busy CPU seconds of the whole machine from /proc/stat, CPU seconds of this process
    and its finished children, wall clock)."""
    busy = 0.0
    try:
        with open("/proc/stat") as f:
            fields = [int(x) for x in f.readline().split()[1:]]
        idle = fields[3] + (fields[4] if len(fields) > 4 else 0)
        busy = (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError):
        pass
    me = resource.getrusage(resource.RUSAGE_SELF)
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return busy, me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime, time.perf_counter()


def others_cores(start: tuple[float, float, float]) -> float:
    """Cores used by other processes since `start` (a cpu_seconds() reading): the machine's
    busy time minus ours, over the wall time."""
    busy, mine, wall = cpu_seconds()
    return max(0.0, (busy - start[0]) - (mine - start[1])) / max(wall - start[2], 1e-9)


def run_worker(job: dict, threads: int | None = None) -> dict:
    """Runs a worker in a fresh interpreter, with RAYON_NUM_THREADS when given."""
    env = dict(os.environ)
    if threads is not None:
        env["RAYON_NUM_THREADS"] = str(threads)
    out = subprocess.run([sys.executable, __file__, "--worker", json.dumps(job)], env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"worker {job['kind']} failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------- peers and CLI


def embree_path() -> str | None:
    """The folder holding embreex, installed there on first use; None when impossible."""
    target = PEER_DIR / "embreex"
    probe = "import sys; sys.path.insert(0, sys.argv[1]); import embreex.rtcore_scene"
    if subprocess.run([sys.executable, "-c", probe, str(target)], capture_output=True).returncode == 0:
        return str(target)
    print(f"  installing {EMBREEX} into {target} (peer only, not a project dependency) ...", flush=True)
    target.mkdir(parents=True, exist_ok=True)
    pip = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target), EMBREEX]
    try:
        subprocess.run(pip, capture_output=True, timeout=600, check=True)
    except (subprocess.SubprocessError, OSError) as e:
        print(f"  embreex unavailable ({type(e).__name__}): the Embree peer is skipped")
        return None
    if subprocess.run([sys.executable, "-c", probe, str(target)], capture_output=True).returncode != 0:
        print("  embreex installed but does not import: the Embree peer is skipped")
        return None
    return str(target)


def cgal_binary() -> Path | None:
    """The CGAL sdf_values program, compiled once; None without CGAL headers or a compiler."""
    exe = PEER_DIR / "cgal_sdf"
    src = PEER_DIR / "cgal_sdf.cpp"
    if exe.exists() and src.exists() and src.read_text() == CGAL_SOURCE:
        return exe
    if not Path("/usr/include/CGAL/mesh_segmentation.h").exists() or shutil.which("g++") is None:
        print("  CGAL peer unavailable (no /usr/include/CGAL or g++; Debian: apt-get install libcgal-dev)")
        return None
    PEER_DIR.mkdir(parents=True, exist_ok=True)
    src.write_text(CGAL_SOURCE)
    print("  compiling the CGAL sdf_values peer (about a minute, once) ...", flush=True)
    cmd = ["g++", "-O3", "-DNDEBUG", "-std=c++17", str(src), "-o", str(exe), "-lgmp", "-lmpfr"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"  CGAL peer did not compile: {r.stderr.strip().splitlines()[-1:]}")
        return None
    return exe


def run_cgal(exe: Path, off: Path) -> dict:
    """CGAL's raw sdf_values with its defaults (120 degree cone, 25 rays per face)."""
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([str(exe), str(off)], capture_output=True, text=True, check=True)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = json.loads(out.stdout.strip().splitlines()[-1])
    r["process_cpu"] = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    return r


def cli_binary() -> Path | None:
    """target/release/junctura (cargo bench builds it); None when absent."""
    exe = ROOT / "target" / "release" / "junctura"
    return exe if exe.exists() else None


def run_cli(exe: Path, mesh: Path, threads: int, out_dir: Path) -> dict:
    """`junctura analyze MESH --json OUT`: its own stage timings (read, validate, bvh,
    shape radius, descriptor, junctions)."""
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    out = out_dir / f"cli_{threads}.json"
    w0 = time.perf_counter()
    subprocess.run([str(exe), "analyze", str(mesh), "--json", str(out)], env=env, capture_output=True, check=True)
    wall = time.perf_counter() - w0
    s = json.loads(out.read_text())["summary"]
    out.unlink()
    return {"wall": wall, "seconds": s["seconds"], "rays": s["rays"]}


# --------------------------------------------------------------------------- report


# Timings of work done during another stage (on the other threads), inside its wall time.
OVERLAPPED = ("neighbour_graph", "proxy")


def fmt_s(x: float) -> str:
    return f"{x:7.3f}"


def median_run(runs: list[dict]) -> dict:
    """The run of median wall time, with per-stage medians and the best wall time."""
    walls = sorted(r["wall"] for r in runs)
    stages = runs[0]["timings"].keys()
    return {
        "wall": statistics.median(walls),
        "wall_best": walls[0],
        "cpu": statistics.median(r["cpu"] for r in runs),
        "timings": {k: statistics.median(r["timings"][k] for r in runs) for k in stages},
        "timings_best": {k: min(r["timings"][k] for r in runs) for k in stages},
        "rays": runs[0]["rays"],
        "sampled": runs[0].get("sampled", 0),
        "extract": statistics.median(r["extract"] for r in runs),
        "junctions": runs[0]["junctions"],
        "load": statistics.mean(r["load"] for r in runs),
        "n": len(runs),
    }


def bench_mesh(name: str, mesh_file: Path, off_file: Path | None, rounds: int, repeats: int, peers: bool,
               cgal: bool, tmp: Path) -> dict:
    """Every measurement of one mesh. Each round runs junctura with 1 and 2 threads, the
    CLI and the peers one after the other, so that the ratios of a round share its load."""
    print(f"\n== {name} ({mesh_file.name}), load average {os.getloadavg()[0]:.2f}", flush=True)
    runs: dict[int, list[dict]] = {1: [], 2: []}
    radius_cpu: dict[int, list[float]] = {1: [], 2: []}
    validate, per_round = [], []
    peak: dict[int, list[float]] = {1: [], 2: []}
    cli: dict[int, list[dict]] = {1: [], 2: []}
    embree, cgal_runs = [], []
    exe = cli_binary() if off_file is not None else None
    epath = embree_path() if peers else None
    cexe = cgal_binary() if peers and cgal and off_file is not None else None
    info = {}
    for r in range(rounds):
        this: dict = {}
        start = cpu_seconds()
        for threads in (1, 2):
            job = {"kind": "analyze", "mesh": str(mesh_file), "repeats": repeats, "radius_cpu": repeats > 1}
            res = run_worker(job, threads)
            runs[threads] += res["runs"]
            if "radius_cpu" in res:
                radius_cpu[threads].append(res["radius_cpu"])
            validate.append(res["python_validate"])
            peak[threads].append(res["peak_mb"])
            info = {"vertices": res["vertices"], "faces": res["faces"]}
            this[threads] = statistics.median(x["timings"]["shape_radius"] for x in res["runs"])
            this[f"bvh{threads}"] = statistics.median(x["timings"]["bvh"] for x in res["runs"])
            this[f"wall{threads}"] = statistics.median(x["wall"] for x in res["runs"])
            this["rays"] = res["runs"][0]["rays"]
        small = info["vertices"] < 200_000
        if exe is not None:
            for threads in (1, 2) if small else (2,):
                cli[threads].append(run_cli(exe, off_file, threads, tmp))
        if epath is not None:
            e = run_worker({"kind": "embree", "mesh": str(mesh_file), "peer_path": epath}, 1)
            embree.append(e)
            this["embree"] = e["cast"] / e["rays"]
        if cexe is not None and r < 2:
            c = run_cgal(cexe, off_file)
            cgal_runs.append(c)
            this["cgal"] = c["seconds"] / (c["faces"] * c["rays_per_face"])
        this["others"] = others_cores(start)
        per_round.append(this)
        line = f"  round {r + 1}/{rounds}: shape radius 1 thread {this[1]:.3f} s, 2 threads {this[2]:.3f} s"
        if "embree" in this:
            line += f", Embree {embree[-1]['cast']:.3f} s"
        if "cgal" in this:
            line += f", CGAL {cgal_runs[-1]['seconds']:.3f} s"
        print(f"{line}; other processes used {this['others']:.2f} cores", flush=True)
    result: dict = {"name": name, **info, "analyze": {t: median_run(runs[t]) for t in (1, 2)},
                    "python_validate": statistics.median(validate), "rounds": per_round,
                    "peak_mb": {t: max(peak[t]) for t in (1, 2)}}
    if radius_cpu[1] and radius_cpu[2]:
        result["radius_cpu"] = {t: min(radius_cpu[t]) for t in (1, 2)}
    if exe is None:
        print("  CLI comparison skipped (no target/release/junctura; `cargo bench --bench stages` builds it)")
    else:
        result["cli"] = {t: min(c, key=lambda x: x["wall"]) for t, c in cli.items() if c}
    if embree:
        result["embree"] = min(embree, key=lambda x: x["cast"])
    if cgal_runs:
        result["cgal"] = min(cgal_runs, key=lambda x: x["seconds"])
    result["load_after"] = os.getloadavg()[0]
    return result


def round_ratio(res: dict, mine, peer: str) -> float:
    """Median over rounds of (junctura seconds per ray) / (peer seconds per ray)."""
    return statistics.median(mine(r) / r["rays"] / r[peer] for r in res["rounds"] if peer in r)


def report(res: dict) -> list[str]:
    """The table of one mesh."""
    lines = [f"\n{res['name']}: {res['vertices']:,} vertices, {res['faces']:,} faces, {RAY_COUNT} rays per vertex"]
    lines.append("  threads   bvh    (knn)   shape_r  descr   juncts  analyze(best)  cpu/wall  Mrays/s  load")
    a = res["analyze"]
    for t in (1, 2):
        m = a[t]
        tm = m["timings"]
        mrays = m["rays"] / tm["shape_radius"] / 1e6
        lines.append(
            f"  {t:>7} {fmt_s(tm['bvh'])} {fmt_s(tm.get('neighbour_graph', 0.0))} {fmt_s(tm['shape_radius'])} {fmt_s(tm['descriptor'])} {fmt_s(tm['junctions'])}"
            f" {fmt_s(m['wall'])} ({m['wall_best']:.3f}) {m['cpu'] / m['wall']:6.2f} {mrays:8.2f}  {m['load']:.1f}"
        )
    t1, t2 = a[1], a[2]
    lines.append(f"  vertices that cast rays: {t2['sampled']:,} ({100 * t2['sampled'] / res['vertices']:.1f} %); "
                 f"re-extraction from the cached fields (extract_junctions): {t1['extract']:.3f} s on 1 thread, "
                 f"{t2['extract']:.3f} s on 2; peak resident memory {res['peak_mb'][1]:.0f} MB / {res['peak_mb'][2]:.0f} MB")
    lines.append(f"  2 threads vs 1: analyze x{t1['wall'] / t2['wall']:.2f}, shape radius "
                 f"x{t1['timings']['shape_radius'] / t2['timings']['shape_radius']:.2f} (medians of {t1['n']} runs each)")
    if "radius_cpu" in res:
        rc = res["radius_cpu"]
        lines.append(f"  shape radius per CPU-second (all threads' CPU time, best run): 1 thread "
                     f"{t1['rays'] / rc[1] / 1e6:.2f} Mrays/s, 2 threads {t2['rays'] / rc[2] / 1e6:.2f} Mrays/s "
                     "(equal values: the 2nd thread costs no extra work per ray)")
    over = t2["wall"] - sum(v for k, v in t2["timings"].items() if k not in OVERLAPPED)
    lines.append(f"  Python boundary (2 threads): analyze wall - its stages = {over:.3f} s, of which validation "
                 f"(mesh_diagnostics from Python: numpy -> TriMesh::new) {res['python_validate']:.3f} s")
    if "cli" in res:
        for t, c in res["cli"].items():
            s = c["seconds"]
            lines.append(f"  CLI `junctura analyze`, {t} thread(s): read {s['read']:.3f}, validate {s['validate']:.3f}, "
                         f"BVH {s['bvh']:.3f}, shape radius {s['shape_radius']:.3f}, descriptor {s['descriptor']:.3f}, "
                         f"junctions {s['junctions']:.3f} s"
                         f" (Python shape radius / CLI = {a[t]['timings']['shape_radius'] / s['shape_radius']:.2f})")
    if "embree" in res:
        e = res["embree"]
        r1 = round_ratio(res, lambda r: r[1], "embree")
        r2 = round_ratio(res, lambda r: r[2], "embree")
        lines.append(f"  peer Embree 4 (embreex, 1 thread, same cone, {e['rays']:,} rays): best cast {e['cast']:.3f} s = "
                     f"{e['rays'] / e['cast'] / 1e6:.2f} Mrays/s; {e['hits'] / e['rays']:.4f} of the rays hit")
        lines.append(f"    junctura shape radius / Embree cast, per ray, median of rounds: 1 thread {r1:.2f}, 2 threads {r2:.2f}"
                     " (< 1: junctura faster; junctura's time includes the outlier rule and the median)")
        rounds = [r for r in res["rounds"] if "embree" in r and "wall2" in r]
        if rounds:
            ratio = statistics.median(r["wall2"] / (r["embree"] * r["rays"]) for r in rounds)
            lines.append(f"    whole `analyze` on 2 threads / Embree's 1-thread cast of the same rays, median of rounds: "
                         f"{ratio:.2f} (it moves far less with the host's speed than the seconds do)")
    else:
        lines.append("  no Embree peer (unavailable or --no-peers)")
    if "cgal" in res:
        c = res["cgal"]
        rays = c["faces"] * c["rays_per_face"]
        r1 = round_ratio(res, lambda r: r[1] + r["bvh1"], "cgal")
        r2 = round_ratio(res, lambda r: r[2] + r["bvh2"], "cgal")
        lines.append(f"  peer CGAL 5.5 sdf_values (raw, 1 thread, {c['rays_per_face']} rays x {c['faces']:,} faces = "
                     f"{rays:,} rays): best {c['seconds']:.3f} s = {rays / c['seconds'] / 1e6:.2f} Mrays/s")
        lines.append(f"    CGAL / junctura (bvh + shape radius), per ray, median of rounds: 1 thread x{1 / r1:.1f}, "
                     f"2 threads x{1 / r2:.1f}")
    if res["name"].startswith("teddy"):
        # The descriptor's neighbour graph is built during the BVH build: counted in full.
        rd = sum(t2["timings"].get(k, 0.0) for k in ("shape_radius", "descriptor", *OVERLAPPED))
        lines.append(f"  targets (2 threads): shape radius + descriptor (its neighbour graph included) {rd:.3f} s (target < {TARGET_RADIUS_DESCRIPTOR}): "
                     f"{'met' if rd < TARGET_RADIUS_DESCRIPTOR else 'NOT met'}; analyze {t2['wall']:.3f} s "
                     f"(target < {TARGET_ANALYZE}): {'met' if t2['wall'] < TARGET_ANALYZE else 'NOT met'}")
    others = [r["others"] for r in res["rounds"]]
    lines.append(f"  other processes used {min(others):.2f}-{max(others):.2f} cores during the rounds (2 cores in all;"
                 f" load average {res['load_after']:.2f} at the end)")
    return lines


# The generated articulated shapes: (label, (latitude rings, longitude segments)).
LARGE = [("1m", (708, 1414)), ("4m", (1416, 2828))]
SCALING = [("10k", (70, 141)), ("100k", (224, 447))]


def scaling_rows(tmp: Path, results: list[dict]) -> list[dict]:
    """One 2-thread `analyze` of the articulated shape at 10k and 100k vertices, next to
    the 1M and 4M runs of `results`: stage seconds and peak memory."""
    rows = []
    for label, grid in SCALING:
        v, t = articulated_mesh(*grid)
        npz = tmp / f"articulated_{label}.npz"
        np.savez(npz, v=v, t=t)
        res = run_worker({"kind": "analyze", "mesh": str(npz), "repeats": 1}, 2)
        run = res["runs"][0]
        rows.append({"vertices": res["vertices"], "timings": run["timings"], "wall": run["wall"],
                     "extract": run["extract"], "sampled": run["sampled"], "peak_mb": res["peak_mb"]})
    for r in results:
        if r["name"].startswith("articulated_"):
            a = r["analyze"][2]
            rows.append({"vertices": r["vertices"], "timings": a["timings"], "wall": a["wall"], "extract": a["extract"],
                         "sampled": a["sampled"], "peak_mb": r["peak_mb"][2]})
    return sorted(rows, key=lambda x: x["vertices"])


def scaling_report(rows: list[dict]) -> list[str]:
    stages = ["prepare", "bvh", "proxy", "shape_radius", "descriptor", "junctions", "rig"]
    lines = ["\nscaling, the articulated shape, 2 threads (seconds; peak resident memory of the process):",
             "| vertices | cast from | " + " | ".join(stages) + " | analyze | re-extract | peak MB |",
             "|---" * (len(stages) + 5) + "|"]
    for r in rows:
        tm = r["timings"]
        lines.append(f"| {r['vertices']:,} | {100 * r['sampled'] / r['vertices']:.1f} % | "
                     + " | ".join(f"{tm.get(k, 0.0):.3f}" for k in stages)
                     + f" | {r['wall']:.3f} | {r['extract']:.3f} | {r['peak_mb']:.0f} |")
    return lines


def machine() -> dict:
    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import junctura

    return {"cpus": os.cpu_count(), "cpu": model, "python": platform.python_version(), "numpy": np.__version__,
            "junctura": getattr(junctura, "__version__", "?"), "load": os.getloadavg()}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="skip the 1M-vertex mesh")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved 1/2-thread rounds on the teddy (default 3)")
    ap.add_argument("--no-peers", action="store_true", help="skip Embree and CGAL")
    ap.add_argument("--no-4m", action="store_true", help="skip the 4M-vertex mesh")
    ap.add_argument("--only", nargs="*", help="run only these: teddy161 armadillo281 articulated_1m articulated_4m "
                    "scaling")
    ap.add_argument("--json", type=Path, default=ROOT / "target" / "bench" / "bench.json")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        job = json.loads(args.worker)
        print(json.dumps({"analyze": worker_analyze, "embree": worker_embree}[job["kind"]](job)))
        return 0
    m = machine()
    print(f"junctura {m['junctura']} on {m['cpus']} CPUs ({m['cpu']}), Python {m['python']}, numpy {m['numpy']}; "
          f"load average {m['load'][0]:.2f} {m['load'][1]:.2f} {m['load'][2]:.2f}")
    results = []
    tmp = Path(tempfile.mkdtemp(prefix="junctura-bench-"))
    try:
        want = (lambda name: not args.only or name in args.only)
        teddy = PSB / "off" / "161.off"
        if not want("teddy161"):
            pass
        elif teddy.exists():
            results.append(bench_mesh("teddy161", teddy, teddy, args.rounds, 3, not args.no_peers, True, tmp))
        else:
            print(f"\nno PSB folder at {PSB} (or $JUNCTURA_PSB): the teddy (PSB 161) is skipped")
        armadillo = PSB / "off" / "281.off"
        if armadillo.exists() and want("armadillo281"):
            results.append(bench_mesh("armadillo281", armadillo, armadillo, args.rounds, 3, not args.no_peers, False, tmp))
        if not args.quick:
            for label, grid in LARGE:
                if (label == "4m" and args.no_4m) or not want(f"articulated_{label}"):
                    continue
                v, t = articulated_mesh(*grid)
                npz, off = tmp / f"articulated_{label}.npz", tmp / f"articulated_{label}.off"
                np.savez(npz, v=v, t=t)
                if cli_binary() is not None and label == "1m":
                    write_off(off, v, t)
                results.append(bench_mesh(f"articulated_{label}", npz, off if off.exists() else None, 1, 1,
                                          not args.no_peers, False, tmp))
            scaling = scaling_rows(tmp, results) if want("scaling") else []
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("\n" + "=" * 100)
    print(f"junctura {m['junctura']}, {m['cpus']} CPUs ({m['cpu']}); stage seconds are medians; "
          "Mrays/s = rays / shape radius seconds")
    for r in results:
        print("\n".join(report(r)))
    if not args.quick and scaling:
        print("\n".join(scaling_report(scaling)))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"machine": m, "results": results,
                                     "scaling": scaling if not args.quick else []}, indent=1))
    print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
