"""Batch runs in Blender mode: a glTF (GLB) and an FBX file made by bpy are read through
Blender (imported, joined in world space, triangulated) and give the results of the same
mesh as an OFF file, with `junctura.batch(..., blender=...)` and `junctura batch
--blender`. The files are made in a process of their own (bpy 4.2's exporters can break
the test process's exit)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "target" / "release" / "junctura"

EXPORT = """
import os, sys
import bpy
import numpy as np
data = np.load(sys.argv[1])
for ob in list(bpy.data.objects):
    bpy.data.objects.remove(ob)
me = bpy.data.meshes.new("Figure")
me.from_pydata(data["v"].tolist(), [], data["t"].tolist())
me.update()
ob = bpy.data.objects.new("Figure", me)
bpy.context.scene.collection.objects.link(ob)
ob.location = (1.0, 2.0, 3.0)
ob.scale = (1.5, 1.5, 1.5)
bpy.ops.export_scene.gltf(filepath=sys.argv[2])
bpy.ops.export_scene.fbx(filepath=sys.argv[3])
sys.stdout.flush()
os._exit(0)
"""


@pytest.fixture(scope="module")
def files(tmp_path_factory, figure_arrays):
    """figure.glb, figure_fbx.fbx (the triangulated figure, moved and scaled) and
    figure_off.off (the same triangles in world space)."""
    import junctura_figure

    d = tmp_path_factory.mktemp("blender-batch")
    v, q, _ = figure_arrays
    tris = junctura_figure.triangulate(q)
    np.savez(d / "figure.npz", v=v, t=tris)
    run = subprocess.run(
        [sys.executable, "-c", EXPORT, str(d / "figure.npz"), str(d / "figure.glb"), str(d / "figure_fbx.fbx")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    world = v.astype(np.float64) * 1.5 + (1.0, 2.0, 3.0)
    lines = [f"OFF\n{len(world)} {len(tris)} 0\n"]
    lines += [f"{x!r} {y!r} {z!r}\n" for x, y, z in world.tolist()]
    lines += [f"3 {a} {b} {c}\n" for a, b, c in tris.tolist()]
    (d / "figure_off.off").write_text("".join(lines))
    return d


def junctions(result):
    r = json.loads(Path(result).read_text())
    return np.array([j["center"] for j in r["junctions"]]), r


def check_like_the_off(out):
    """The GLB's and the FBX's junctions are the OFF's. The FBX keeps the vertex order, so
    every ray is the same and so is the result; the glTF exporter splits and reorders the
    vertices (welded again before the analysis), and a vertex's rays turn with its index,
    so the GLB's centres move within the ray noise (docs/ray-seeds.md)."""
    reference, ref = junctions(out / "figure_off.junctura.json")
    assert len(reference) >= 4
    diagonal = np.linalg.norm(np.ptp(np.array(ref["skeleton"]["joints"]), axis=0))
    for name, tolerance in [("figure_fbx", 1e-4), ("figure", 0.03)]:
        centres, r = junctions(out / f"{name}.junctura.json")
        assert len(centres) == len(reference), name
        assert len(r["skeleton"]["joints"]) == len(ref["skeleton"]["joints"]), name
        # World space: the centres are where the OFF's are (the object was moved and scaled).
        gap = np.linalg.norm(centres[:, None] - reference[None], axis=2).min(axis=1)
        assert gap.max() < tolerance * diagonal, (name, gap.max(), diagonal)


def test_the_python_batch_reads_gltf_and_fbx_through_blender(core, files, tmp_path):
    inputs = [files / "figure.glb", files / "figure_fbx.fbx", files / "figure_off.off"]
    records = core.batch(inputs, tmp_path, workers=1, blender=sys.executable)
    assert [r.status for r in records] == ["done"] * 3, records
    check_like_the_off(tmp_path)


def test_without_blender_mode_a_gltf_is_a_failed_record(core, files, tmp_path):
    (record,) = core.batch([files / "figure.glb"], tmp_path, workers=1)
    assert record.status == "failed"
    assert "through Blender" in record.error


@pytest.mark.skipif(not CLI.is_file(), reason="no target/release/junctura (cargo build --release)")
def test_the_command_line_reads_a_folder_through_blender(files, tmp_path):
    run = subprocess.run(
        [str(CLI), "batch", str(files), "--out", str(tmp_path), "--blender-program", sys.executable],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    assert "3 analysed" in run.stdout, run.stdout
    check_like_the_off(tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert [Path(m["mesh"]).name for m in summary["meshes"]] == ["figure.glb", "figure_fbx.fbx", "figure_off.off"]
