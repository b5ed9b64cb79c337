"""Rigify's metarig fitted to junctura's skeleton (the bpy side of `metarig_match`).

The metarig is Rigify's own basic human or basic quadruped, added with Rigify's
operators, named `<object>.junctura_metarig` (object and data), put in the collection
`<object> junctura` with the mesh object's transform, and marked with the custom
property `junctura_metarig_of`. Its bones are first scaled to the character's height
and centred on it, then the bones `metarig_match.match` places are moved onto
junctura's joints; the rest stay where Rigify put them, scaled. Rigify's
`pose.rigify_generate` then builds the control rig from it as from any metarig.
"""

import bpy
import numpy as np
from mathutils import Vector

from . import mesh_io, metarig_match, rig

KINDS = {
    "HUMAN": "armature_basic_human_metarig_add",
    "QUADRUPED": "armature_basic_quadruped_metarig_add",
}
PROP_METARIG_OF = "junctura_metarig_of"


def metarig_name(object_name):
    """Name of a mesh object's fitted metarig (object and data)."""
    return f"{object_name}.junctura_metarig"


def find_metarigs(ob):
    """The metarigs fitted to `ob`."""
    return [o for o in bpy.data.objects if o.get(PROP_METARIG_OF) == ob]


def remove_metarigs(ob):
    """Remove the metarigs fitted to `ob` (and their data if unused): the names."""
    return rig.remove_armature_objects(find_metarigs(ob))


def ensure_rigify():
    """Enable Rigify (shipped with Blender) if it is not: True when it was enabled now.
    ValueError when it cannot be."""
    import addon_utils

    loaded, enabled = addon_utils.check("rigify")
    if enabled:
        return False
    try:
        result = bpy.ops.preferences.addon_enable(module="rigify")
    except RuntimeError as e:
        raise ValueError(f"Rigify cannot be enabled: {e}") from e
    if "FINISHED" not in result:
        raise ValueError("Rigify cannot be enabled")
    return True


def fit_metarig(context, ob, rig, kind, vertices):
    """Add Rigify's `kind` metarig for `ob` (OBJECT mode) fitted to `rig` (an
    `analysis.RigOutputs`); `vertices` are the mesh's (N, 3) object-space positions.
    Returns (metarig object, bones placed, chains not found)."""
    if kind not in KINDS:
        raise ValueError(f"unknown metarig kind {kind!r}: HUMAN or QUADRUPED")
    torso = metarig_match.torso_part(rig.parents, rig.part_of_joint, rig.root_part)
    centre = rig.part_centres[torso] if torso < len(rig.part_centres) else None
    targets, missing = metarig_match.match(
        kind, rig.joints, rig.parents, rig.part_of_joint, rig.root_part, centre, rig.names
    )
    ensure_rigify()
    remove_metarigs(ob)
    layer = context.view_layer
    previous = layer.objects.active
    before = set(bpy.data.objects)
    getattr(bpy.ops.object, KINDS[kind])()
    added = [o for o in bpy.data.objects if o not in before and o.type == "ARMATURE"]
    if not added:
        raise ValueError(f"Rigify added no {kind.lower()} metarig")
    meta = added[0]
    name = metarig_name(ob.name)
    meta.name = name
    meta.data.name = name
    meta[PROP_METARIG_OF] = ob
    coll = mesh_io.loop_collection(ob)
    for c in list(meta.users_collection):
        c.objects.unlink(meta)
    coll.objects.link(meta)
    meta.matrix_world = ob.matrix_world.copy()
    layer.objects.active = meta
    placed = []
    try:
        bpy.ops.object.mode_set(mode="EDIT")
        ebs = meta.data.edit_bones
        pts = np.array([[*eb.head, *eb.tail] for eb in ebs], dtype=np.float64).reshape(-1, 3)
        v = np.asarray(vertices, dtype=np.float64)
        lo, hi = v.min(axis=0), v.max(axis=0)
        mlo, mhi = pts.min(axis=0), pts.max(axis=0)
        s = (hi[2] - lo[2]) / max(mhi[2] - mlo[2], 1e-9)
        c_meta = np.array([(mlo[0] + mhi[0]) / 2, (mlo[1] + mhi[1]) / 2, mlo[2]])
        c_char = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])
        for eb in ebs:
            eb.head = Vector(c_char + s * (np.array(eb.head) - c_meta))
            eb.tail = Vector(c_char + s * (np.array(eb.tail) - c_meta))
        # Bones that start where their parent ends keep doing so (Rigify connects such
        # chains): an unplaced one moves with its placed parent, its own children with it.
        starts_at_parent = {
            eb.name: eb.parent is not None
            and (eb.head - eb.parent.tail).length <= 1e-6 * max(s, 1e-9)
            for eb in ebs
        }
        # Parents first, so a connected child's head and its parent's tail agree.
        order = sorted(ebs, key=lambda eb: len(eb.parent_recursive))
        moved = {}
        origin = {eb.name: eb.head.copy() for eb in ebs}
        for eb in order:
            target = targets.get(eb.name)
            head = tail = None
            if target is not None:
                head, tail = (Vector(np.asarray(p, dtype=np.float64)) for p in target)
                if (tail - head).length <= 1e-9:
                    head = tail = None
            if head is not None:
                eb.head, eb.tail = head, tail
                placed.append(eb.name)
                moved[eb.name] = True
            elif eb.parent is not None and moved.get(eb.parent.name):
                # At its parent's new tail, or where its parent's head went.
                offset = (
                    eb.parent.tail - eb.head
                    if starts_at_parent[eb.name]
                    else eb.parent.head - origin[eb.parent.name]
                )
                eb.head, eb.tail = eb.head + offset, eb.tail + offset
                moved[eb.name] = True
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")
        layer.objects.active = previous
    return meta, placed, missing
