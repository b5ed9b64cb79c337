"""The rig in Blender: an Armature object built from junctura's skeleton, and its binding.

Names (part of the interface):

- the Armature object and its data `<object>.junctura_rig`, in the collection
  `<object> junctura`, with the mesh object's transform, so the skeleton (in the mesh's
  object space) lines up with it; the custom property `junctura_rig_of` points at the mesh;
- one bone per skeleton bone, named `junctura_` + the skeleton's name
  (`junctura_root`, `junctura_joint_03`, `junctura_joint_03_bend1`, ...), parented as in
  the skeleton, connected where a bone starts at its parent's tail, rolled so that its
  Z axis is as close to the world's up as the bone allows (the world's -Y for a vertical
  bone);
- with binding: an ARMATURE modifier `junctura_rig` first in the mesh's stack, and one
  vertex group per deforming bone, named after it (Blender's convention for armature
  deform), with the skin weights.

The prefix keeps every name apart from the user's own bones and groups, and
`remove_rig` removes exactly these.
"""

import re

import bpy
import numpy as np
from mathutils import Vector

from . import mesh_io

MODIFIER = "junctura_rig"
BONE_PREFIX = "junctura_"
PROP_RIG_OF = "junctura_rig_of"

_BONE_RE = re.compile(
    r"^junctura_(root|root_tip|(joint|contact)_\d{2,}(_bend\d+|_tip)?)$"
)


def rig_name(object_name):
    """Name of the Armature object (and data) of a mesh object."""
    return f"{object_name}.junctura_rig"


def bone_name(name):
    """Blender name of a skeleton bone."""
    return BONE_PREFIX + name


def is_bone_group(name):
    """Whether a vertex group name is one of a junctura rig's bones."""
    return bool(_BONE_RE.match(name))


def find_rigs(ob):
    """The Armature objects built for `ob`."""
    return [o for o in bpy.data.objects if o.get(PROP_RIG_OF) == ob]


def rig_problem(context, ob):
    """Why a rig cannot be built for `ob` in this view layer, or None."""
    coll = next(
        (c for c in bpy.data.collections if c.get(mesh_io.PROP_SOURCE) == ob), None
    )
    parent = ob.users_collection[0] if ob.users_collection else None
    if parent is not None and not _in_view_layer(context.view_layer, parent):
        return (
            f'the collection "{parent.name}" of "{ob.name}" is excluded from the view '
            "layer, so no armature can be edited in it: include it first"
        )
    if coll is not None and not _in_view_layer(context.view_layer, coll):
        return (
            f'the collection "{coll.name}" is excluded from the view layer, so no '
            "armature can be edited in it: include it first"
        )
    return None


def _in_view_layer(layer, coll):
    def walk(lc):
        if lc.collection == coll:
            return not lc.exclude
        for child in lc.children:
            found = walk(child)
            if found is not None:
                return found and not lc.exclude
        return None

    found = walk(layer.layer_collection)
    return bool(found)


def remove_rig(ob):
    """Remove the rig built for `ob`: its Armature modifier, Armature objects and data
    (if unused), and the bone vertex groups. Returns the names removed."""
    removed = []
    for mod in [m for m in ob.modifiers if m.name == MODIFIER and m.type == "ARMATURE"]:
        removed.append(mod.name)
        ob.modifiers.remove(mod)
    for name in [g.name for g in ob.vertex_groups if is_bone_group(g.name)]:
        ob.vertex_groups.remove(ob.vertex_groups[name])
        removed.append(name)
    return removed + remove_armature_objects(find_rigs(ob))


def remove_armature_objects(objects):
    """Remove Armature objects and their data when nothing else uses it: the names."""
    removed = []
    for arm_ob in objects:
        data = arm_ob.data
        removed.append(arm_ob.name)
        bpy.data.objects.remove(arm_ob)
        if data is not None and data.users == 0:
            bpy.data.armatures.remove(data)
    return removed


def _up_in(ob):
    """The world's up (+Z) and -Y in `ob`'s object space (unit vectors)."""
    inv = ob.matrix_world.inverted_safe().to_3x3()
    up = (inv @ Vector((0.0, 0.0, 1.0))).normalized()
    back = (inv @ Vector((0.0, -1.0, 0.0))).normalized()
    return up, back


def write_rig(context, ob, rig, bind=True):
    """Build the Armature for `ob` (OBJECT mode) from `rig` (an `analysis.RigOutputs`),
    replacing a previous one; with `bind`, the modifier and the bone vertex groups.
    Returns the Armature object."""
    remove_rig(ob)
    coll = mesh_io.loop_collection(ob)
    name = rig_name(ob.name)
    arm = bpy.data.armatures.new(name)
    arm_ob = bpy.data.objects.new(name, arm)
    arm_ob[PROP_RIG_OF] = ob
    coll.objects.link(arm_ob)
    arm_ob.matrix_world = ob.matrix_world.copy()
    arm_ob.show_in_front = True
    layer = context.view_layer
    previous = layer.objects.active
    layer.objects.active = arm_ob
    joints = np.asarray(rig.joints, dtype=np.float64).reshape(-1, 3)
    bones = np.asarray(rig.bones, dtype=np.int64).reshape(-1, 2)
    up, back = _up_in(ob)
    try:
        bpy.ops.object.mode_set(mode="EDIT")
        edit = []
        for k, bname in enumerate(rig.bone_names):
            eb = arm.edit_bones.new(bone_name(bname))
            eb.head = Vector(joints[bones[k, 0]])
            eb.tail = Vector(joints[bones[k, 1]])
            axis = (eb.tail - eb.head).normalized()
            eb.align_roll(up if abs(axis.dot(up)) < 0.99 else back)
            eb.use_deform = True
            edit.append(eb)
        for k, parent in enumerate(rig.bone_parents):
            if parent >= 0:
                edit[k].parent = edit[int(parent)]
                edit[k].use_connect = bool(bones[int(parent), 1] == bones[k, 0])
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")
        layer.objects.active = previous
    if bind:
        _bind(ob, arm_ob, rig)
    return arm_ob


def _bind(ob, arm_ob, rig):
    """The bone vertex groups and the ARMATURE modifier, first in the stack."""
    me = ob.data
    skin_bones = np.asarray(rig.skin_bones, dtype=np.int64)
    skin_weights = np.asarray(rig.skin_weights, dtype=np.float32)
    n = len(me.vertices)
    if skin_bones.shape != (n, 4):
        raise ValueError(
            f"the rig has skin weights for {len(skin_bones)} vertices, the mesh has {n}"
        )
    for k, bname in enumerate(rig.bone_names):
        w = np.where(skin_bones == k, skin_weights, 0.0).sum(axis=1).astype(np.float32)
        if (w > 0).any():
            mesh_io.write_weights_group(ob, bone_name(bname), w)
    mod = ob.modifiers.new(MODIFIER, "ARMATURE")
    mod.object = arm_ob
    mod.use_vertex_groups = True
    mod.use_bone_envelopes = False
    index = list(ob.modifiers).index(mod)
    if index > 0:
        ob.modifiers.move(index, 0)
