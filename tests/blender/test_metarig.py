"""`object.junctura_fit_metarig` in real Blender: Rigify's metarig moved onto the joints of
a humanoid with known joints, then Rigify's own Generate builds the control rig."""

import bpy
import junctura_figure
import numpy as np
import pytest
from helpers import add_mesh_object


@pytest.fixture(scope="module")
def humanoid_arrays():
    fig = junctura_figure.humanoid()
    v, q = junctura_figure.figure_mesh(fig, spacing=0.07)
    return v, q, fig


@pytest.fixture
def humanoid(empty_file, humanoid_arrays):
    v, q, fig = humanoid_arrays
    return add_mesh_object("Humanoid", v, q), fig


def within(p, q, limit):
    return float(np.linalg.norm(np.asarray(p) - np.asarray(q))) <= limit


def test_the_human_metarig_lands_on_the_joints_and_rigify_generates(installed, humanoid):
    ob, fig = humanoid
    v = np.array([vert.co for vert in ob.data.vertices])
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    assert bpy.ops.object.junctura_fit_metarig(kind="HUMAN") == {"FINISHED"}
    meta = bpy.data.objects["Humanoid.junctura_metarig"]
    assert [c.name for c in meta.users_collection] == ["Humanoid junctura"]
    bones = meta.data.bones
    att, bends = fig.attachments, fig.limb_bends
    # Limbs: +x arm, -x arm, +x leg, -x leg, head (Rigify's .L is +x).
    expected = {
        "upper_arm.L": att[0],
        "upper_arm.R": att[1],
        "forearm.L": bends[0],
        "forearm.R": bends[1],
        "thigh.L": att[2],
        "thigh.R": att[3],
        "shin.L": bends[2],
        "shin.R": bends[3],
        "spine.006": att[4],
    }
    far = {
        name: float(np.linalg.norm(np.array(bones[name].head_local) - p)) / diag
        for name, p in expected.items()
    }
    assert all(d <= 0.05 for d in far.values()), far
    # Rigify's own Generate builds the control rig from it, headless.
    bpy.context.view_layer.objects.active = meta
    before = {o.name for o in bpy.data.objects}
    assert bpy.ops.pose.rigify_generate() == {"FINISHED"}
    generated = [
        o for o in bpy.data.objects if o.name not in before and o.type == "ARMATURE"
    ]
    assert len(generated) == 1
    deform = generated[0].data.bones
    for name, p in expected.items():
        d = deform.get(f"DEF-{name}")
        assert d is not None, name
        assert within(d.head_local, p, 0.05 * diag), (name, tuple(d.head_local), p)
    # Clear removes the metarig (the generated rig is Rigify's, and stays).
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.mesh.junctura_clear() == {"FINISHED"}
    assert "Humanoid.junctura_metarig" not in bpy.data.objects
    assert generated[0].name in bpy.data.objects


def test_a_quadruped_metarig_puts_its_legs_on_the_four_limbs(
    installed, figure, figure_arrays
):
    # The four-limbed figure has no head: its legs are found, the head is reported.
    v, _, fig = figure_arrays
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    result = bpy.ops.object.junctura_fit_metarig(kind="QUADRUPED")
    assert result == {"FINISHED"}
    bones = bpy.data.objects["Figure.junctura_metarig"].data.bones
    legs = ["front_thigh.L", "front_thigh.R", "thigh.L", "thigh.R"]
    heads = [np.array(bones[n].head_local) for n in legs]
    nearest = [min(np.linalg.norm(fig.attachments - h, axis=1)) / diag for h in heads]
    assert max(nearest) <= 0.05, dict(zip(legs, nearest, strict=True))
    # Four different limbs.
    which = {int(np.argmin(np.linalg.norm(fig.attachments - h, axis=1))) for h in heads}
    assert len(which) == 4
