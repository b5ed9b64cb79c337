"""`object.junctura_build_rig` in real Blender: the armature, the binding, a pose that
moves a limb rigidly and leaves the body, and `junctura_clear` removing it all."""

import bpy
import numpy as np
import pytest
from helpers import positions, snapshot, vertex_group_weights
from mathutils import Euler, Matrix, Quaternion, Vector


def transform():
    return (
        Matrix.Translation(Vector((1.5, -0.5, 0.25)))
        @ Euler((0.2, -0.4, 0.7)).to_matrix().to_4x4()
        @ Matrix.Diagonal((1.2, 1.2, 1.2, 1.0))
    )


def world(ob, co):
    m = np.array(ob.matrix_world, dtype=np.float64)
    return np.asarray(co, dtype=np.float64) @ m[:3, :3].T + m[:3, 3]


def deformed(ob):
    """The evaluated (posed) vertices of `ob` in world space."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    ob_eval = ob.evaluated_get(depsgraph)
    me = ob_eval.to_mesh()
    try:
        return world(ob, positions(me))
    finally:
        ob_eval.to_mesh_clear()


def rigid_residual(a, b):
    """Largest distance left after the best rigid motion of points `a` onto `b` (Kabsch)."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    u, _, vt = np.linalg.svd((a - ca).T @ (b - cb))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return float(np.linalg.norm((a - ca) @ r.T + cb - b, axis=1).max())


def build(figure, **kw):
    figure.matrix_world = transform()
    result = bpy.ops.object.junctura_build_rig(**kw)
    assert result == {"FINISHED"}, result
    return bpy.data.objects[f"{figure.name}.junctura_rig"]


def test_the_rig_is_built_bound_and_named_after_the_skeleton(installed, core, figure):
    arm_ob = build(figure)
    assert arm_ob.type == "ARMATURE"
    assert [c.name for c in arm_ob.users_collection] == ["Figure junctura"]
    assert np.allclose(np.array(arm_ob.matrix_world), np.array(figure.matrix_world))
    # The bones are the core's skeleton, in the mesh's object space.
    v = positions(figure.data)
    me = figure.data
    me.calc_loop_triangles()
    tri = np.empty(len(me.loop_triangles) * 3, dtype=np.int32)
    me.loop_triangles.foreach_get("vertices", tri)
    expect = core.analyze(v, tri.reshape(-1, 3))
    sk = expect.skeleton
    bones = arm_ob.data.bones
    assert sorted(b.name for b in bones) == sorted(f"junctura_{n}" for n in sk.bone_names)
    for k, name in enumerate(sk.bone_names):
        b = bones[f"junctura_{name}"]
        head, tail = sk.joints[sk.bones[k][0]], sk.joints[sk.bones[k][1]]
        assert np.allclose(b.head_local, head, atol=1e-5)
        assert np.allclose(b.tail_local, tail, atol=1e-5)
        parent = sk.bone_parents[k]
        assert (b.parent.name if b.parent else None) == (
            f"junctura_{sk.bone_names[parent]}" if parent >= 0 else None
        )
    # Bound: the modifier first, one group per deforming bone with the skin weights.
    assert figure.modifiers[0].name == "junctura_rig"
    assert figure.modifiers[0].type == "ARMATURE" and figure.modifiers[0].object == arm_ob
    for k, name in enumerate(sk.bone_names):
        w = np.where(expect.skin_bones == k, expect.skin_weights, 0.0).sum(axis=1)
        if (w > 0).any():
            got, _ = vertex_group_weights(figure, f"junctura_{name}")
            np.testing.assert_allclose(got, w, atol=1e-6)
    # At rest the bound mesh is where it was.
    np.testing.assert_allclose(deformed(figure), world(figure, v), atol=1e-5)


def test_posing_a_limb_moves_it_rigidly_and_leaves_the_body(installed, core, figure):
    arm_ob = build(figure)
    v = positions(figure.data)
    rest = world(figure, v)
    diag = float(np.linalg.norm(rest.max(axis=0) - rest.min(axis=0)))
    groups = {g.name: vertex_group_weights(figure, g.name)[0] for g in figure.vertex_groups}
    bands = [w for name, w in groups.items() if name.startswith("junctura_junction_")]
    in_band = np.any([w > 0 for w in bands], axis=0)
    # The torso (the root, and its spine where limbs leave it at several levels) and the
    # limbs hanging from it.
    torso = {b.name for b in arm_ob.data.bones if b.name == "junctura_root" or b.name.startswith("junctura_spine_")}
    limb_bones = [b for b in arm_ob.data.bones if b.name not in torso and b.parent is not None and b.parent.name in torso]
    assert len(limb_bones) >= 4, [b.name for b in arm_ob.data.bones]
    body = (sum(groups.get(n, 0.0) for n in torso) > 1.0 - 1e-6) & ~in_band
    assert body.sum() > 100
    for bone in limb_bones:
        subtree = {bone.name} | {c.name for c in bone.children_recursive}
        moving = sum(groups.get(n, 0.0) for n in subtree)
        limb = (moving > 1.0 - 1e-6) & ~in_band
        pb = arm_ob.pose.bones[bone.name]
        pb.rotation_mode = "QUATERNION"
        pb.rotation_quaternion = Quaternion(Vector((1.0, 0.0, 0.0)), np.radians(45.0))
        posed = deformed(figure)
        pb.rotation_quaternion = Quaternion()
        moved = np.linalg.norm(posed - rest, axis=1)
        assert moved[limb].max() > 0.05 * diag, bone.name
        assert rigid_residual(rest[limb], posed[limb]) < 1e-4 * diag, bone.name
        assert moved[body].max() < 1e-4 * diag, bone.name
        assert moved[in_band].max() <= moved[limb].max() + 1e-4 * diag


def test_clear_removes_the_rig_and_a_bad_root_changes_nothing(installed, figure):
    figure.matrix_world = transform()
    before = snapshot()
    with pytest.raises(RuntimeError, match="root_part = 40 is invalid"):
        bpy.ops.object.junctura_build_rig(root_part=40)
    assert snapshot() == before
    build(figure)
    assert bpy.ops.mesh.junctura_clear() == {"FINISHED"}
    assert snapshot() == before
    assert not [a for a in bpy.data.armatures if a.name.startswith("Figure.junctura_rig")]


def test_another_root_and_an_unbound_rig(installed, figure):
    arm_ob = build(figure, root_part=1, bind=False)
    root = next(b for b in arm_ob.data.bones if b.parent is None)
    assert root.name == "junctura_root"
    assert not [m for m in figure.modifiers if m.type == "ARMATURE"]
    assert not [g for g in figure.vertex_groups if g.name.startswith("junctura_root")]
    # Built again, the previous rig is replaced, not duplicated.
    build(figure)
    assert len([o for o in bpy.data.objects if o.type == "ARMATURE"]) == 1
    assert len([m for m in figure.modifiers if m.type == "ARMATURE"]) == 1


def test_the_bound_mesh_round_trips_through_gltf(installed, figure, tmp_path):
    if bpy.app.version < (4, 5):
        # Seen on a fresh checkout: the glTF exporter of bpy 4.2.23 crashed the process
        # (SIGSEGV in gather_tree.construct) after the other Blender tests had run.
        pytest.skip("bpy 4.2's glTF exporter can crash the test process")
    arm_ob = build(figure)
    bones = sorted(b.name for b in arm_ob.data.bones)
    v = world(figure, positions(figure.data))
    weights = {g.name: vertex_group_weights(figure, g.name)[0] for g in figure.vertex_groups}
    bone_groups = [n for n in weights if n in bones]
    for ob in bpy.context.view_layer.objects:
        ob.select_set(ob in (figure, arm_ob))
    path = tmp_path / "figure.glb"
    result = bpy.ops.export_scene.gltf(
        filepath=str(path), export_format="GLB", use_selection=True, export_skins=True
    )
    assert result == {"FINISHED"}
    bpy.ops.wm.read_homefile(use_empty=True)
    assert bpy.ops.import_scene.gltf(filepath=str(path)) == {"FINISHED"}
    (arm2,) = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    # (The importer adds an Icosphere as the bones' display shape.)
    (mesh2,) = [o for o in bpy.data.objects if o.type == "MESH" and o.name == "Figure"]
    # Blender 4.2's glTF add-on adds a "neutral_bone" of its own.
    assert sorted(b.name for b in arm2.data.bones if b.name != "neutral_bone") == bones
    # glTF splits vertices along its own seams: match them by position.
    v2 = world(mesh2, positions(mesh2.data))
    nearest = np.array([np.argmin(((v - p) ** 2).sum(axis=1)) for p in v2])
    assert np.abs(v[nearest] - v2).max() < 1e-4
    for name in bone_groups:
        got, _ = vertex_group_weights(mesh2, name)
        np.testing.assert_allclose(got, weights[name][nearest], atol=2e-3, err_msg=name)
