"""The operator on real models from the Princeton Segmentation Benchmark, when
`../shared/psb` exists beside the project (it is never copied into it)."""

import bpy
import numpy as np
import pytest
from conftest import ROOT
from helpers import (
    add_mesh_object,
    loop_points_world,
    point_triangle_distance,
    world_triangles,
)

PSB = ROOT.parent / "shared" / "psb"
# An octopus (1.3k vertices) and a hand (2.5k): small, with clear limbs.
MODELS = ["125", "185"]


def read_off(path):
    words = path.read_text().split()
    assert words[0] == "OFF"
    nv, nf = int(words[1]), int(words[2])
    v = np.array(words[4 : 4 + 3 * nv], dtype=np.float32).reshape(nv, 3)
    f = np.array(words[4 + 3 * nv : 4 + 3 * nv + 4 * nf], dtype=np.int64).reshape(nf, 4)
    assert (f[:, 0] == 3).all()
    return v, f[:, 1:].astype(np.int32)


@pytest.mark.skipif(not PSB.is_dir(), reason="no ../shared/psb beside the project")
@pytest.mark.parametrize("model", MODELS)
def test_psb_model(installed, core, empty_file, model):
    v, t = read_off(PSB / "off" / f"{model}.off")
    ob = add_mesh_object(f"psb_{model}", v, t)
    ob.rotation_euler = (1.2, 0.0, 0.4)
    ob.location = (1.0, 2.0, -3.0)
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    a = core.analyze(v, t)
    me = ob.data
    for name in (
        "junctura_shape_radius",
        "junctura_descriptor",
        "junctura_junction",
        "junctura_color",
    ):
        assert (
            len(me.attributes[name].data) == len(v)
            and me.attributes[name].domain == "POINT"
        )
    k = len(a.junctions)
    assert k >= 1
    assert sorted(g.name for g in ob.vertex_groups) == [
        f"junctura_junction_{i:02d}" for i in range(k)
    ]
    loops = [c for c in ob.children if "junctura_junction_id" in c]
    assert len(loops) == len([j for j in a.junctions if len(j.loop) >= 3])
    assert all(c.name.startswith(f"psb_{model}.junction_loop_") for c in loops)
    tris = world_triangles(ob)
    diag = np.linalg.norm(np.ptp(tris.reshape(-1, 3), axis=0))
    for c in loops:
        assert point_triangle_distance(loop_points_world(c), tris).max() < 1e-4 * diag


@pytest.mark.skipif(not PSB.is_dir(), reason="no ../shared/psb beside the project")
def test_a_low_poly_model_is_not_taken_for_noise(installed, core, empty_file):
    """A Human (PSB 1) decimated to a tenth by Blender's Decimate modifier is rough, like a
    noisy scan, but bends outward: analysed as it is, with its limbs."""
    v, t = read_off(PSB / "off" / "1.off")
    ob = add_mesh_object("human_low", v, t)
    ob.modifiers.new("decimate", "DECIMATE").ratio = 0.1
    low = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    low.calc_loop_triangles()
    lv = np.array([p.co[:] for p in low.vertices], np.float32)
    lt = np.array([tri.vertices[:] for tri in low.loop_triangles], np.int64)
    assert len(lv) < 0.15 * len(v)
    a = core.analyze(lv, lt)
    d = a.diagnostics
    assert d["roughness"] > 0.03 and d["concave_share"] < 0.4, d
    assert d["denoise_passes"] == 0
    assert len(a.junctions) >= 5  # arms, legs, head
