"""Suzanne, the first mesh a Blender user tries: an open head (holes at the eyes) with two
loose eyes and two flat ears. Under a Subdivision Surface modifier of 0 to 3 levels (507 to
31,658 vertices, analysed with the modifier) each ear gets one junction where it meets the
head, on its own side, and the featureless rest of the head gets at most one more (the
muzzle)."""

import bpy
import numpy as np
import pytest


def junction_centres(ob):
    """The junction centres of `ob`'s last run, in object space, from its loop curves."""
    coll = bpy.data.collections[f"{ob.name} junctura"]
    loops = sorted((o for o in coll.objects if o.name.startswith(f"{ob.name}.junction_loop_")), key=lambda o: o.name)
    return np.array([list(o["junctura_center"]) for o in loops], dtype=np.float64).reshape(-1, 3)


@pytest.mark.parametrize("levels", [0, 1, 2, 3])
def test_suzanne_gets_a_junction_at_each_ear(installed, empty_file, levels):
    bpy.ops.mesh.primitive_monkey_add()
    ob = bpy.context.active_object
    if levels:
        sub = ob.modifiers.new("Subdivision", "SUBSURF")
        sub.levels = levels
    assert bpy.ops.mesh.junctura_analyze(use_modifiers=True) == {"FINISHED"}
    c = junction_centres(ob)
    assert len(c) == len(ob["junctura_run"]["junction_radius"])
    # Suzanne faces -Y; its ears reach out to |x| = 1.36 and meet the head at |x| of about 0.75.
    for side in (-1.0, 1.0):
        ear = c[(c[:, 0] * side > 0.6) & (c[:, 1] > 0.0)]
        assert len(ear) >= 1, f"{levels} levels: no junction at the ear on side {side}: {c.round(2).tolist()}"
        assert np.any(np.abs(ear[:, 0]) < 1.1), f"{levels} levels: the ear's junction is not at its base: {ear.round(2).tolist()}"
    assert len(c) <= 4, f"{levels} levels: {len(c)} junctions at {c.round(2).tolist()}"
