"""Everything that reads or writes Blender data, through numpy buffers.

Reading gives float32 positions and int32 loop triangles in object space (n-gons and
quads through Blender's own triangulation); writing creates the add-on's outputs,
whose names are part of its interface:

- POINT attributes `junctura_shape_radius`, `junctura_descriptor` (FLOAT) and
  `junctura_junction` (INT, the junction id per vertex, -1 outside every junction);
- the colour attribute `junctura_color` (FLOAT_COLOR, POINT), active and render colour;
- vertex groups `junctura_junction_00`, `junctura_junction_01`, ... (none for a
  junction without a vertex of weight above 0: no group is ever empty);
- one curve object per junction, `<object>.junction_loop_00`, ..., parented to the
  mesh object, in the collection `<object> junctura`;
- the custom property `junctura_run` on the mesh object (the parameters of the run and
  a per-junction summary for the panel).

Bulk data moves with `foreach_get`/`foreach_set` on the `attributes` API in the dtype
Blender stores (float32, int32); no per-vertex Python loop runs here. Writers expect
the object in OBJECT mode (the operators switch modes), since attribute data is empty
while a mesh is in edit mode.

Two Blender habits shape the code: a Python reference to an attribute goes stale as
soon as another attribute is added, so attributes are always looked up by name again;
and `attributes.new` with a taken name silently makes `name.001`, so old outputs are
removed first.
"""

import re
from dataclasses import dataclass, field

import bpy
import numpy as np

SHAPE_RADIUS = "junctura_shape_radius"
DESCRIPTOR = "junctura_descriptor"
JUNCTION = "junctura_junction"
COLOR = "junctura_color"
RUN = "junctura_run"
ATTRIBUTES = (SHAPE_RADIUS, DESCRIPTOR, JUNCTION, COLOR)

# Custom properties on each loop curve object.
PROP_JUNCTION_ID = "junctura_junction_id"
PROP_CENTER = "junctura_center"
PROP_NORMAL = "junctura_normal"
PROP_RADIUS = "junctura_radius"
PROP_VERTEX_COUNT = "junctura_vertex_count"
# On the collection: the mesh object it belongs to.
PROP_SOURCE = "junctura_object"

_GROUP_RE = re.compile(r"^junctura_junction_\d{2,}$")


def group_name(k):
    """Vertex group name of junction `k`: `junctura_junction_00`, ..."""
    return f"junctura_junction_{k:02d}"


def loop_name(object_name, k):
    """Curve object (and curve data) name of junction `k`'s handle loop."""
    return f"{object_name}.junction_loop_{k:02d}"


def collection_name(object_name):
    """Name of the collection holding an object's loop curves."""
    return f"{object_name} junctura"


# --------------------------------------------------------------------------- reading


@dataclass
class MeshArrays:
    """The geometry handed to the analysis, in object space.

    `to_original` is None when the analysed vertices are the object's own vertices;
    otherwise (a modifier changed the topology) it maps each original vertex to the
    analysed vertex whose results it takes, (N_original,) int64. `shape` says which
    shape of a mesh with shape keys was read (see `shape_state`).
    """

    vertices: np.ndarray
    triangles: np.ndarray
    original_vertex_count: int
    to_original: np.ndarray | None = None
    shape: dict = field(default_factory=lambda: {"kind": "mesh"})


def read_positions(me):
    """Vertex positions of a mesh: (N, 3) float32, object space."""
    n = len(me.vertices)
    co = np.empty(n * 3, dtype=np.float32)
    if n:
        me.attributes["position"].data.foreach_get("vector", co)
    return co.reshape(n, 3)


def read_triangles(me):
    """Triangles of a mesh, n-gons split by Blender's triangulation: (M, 3) int32."""
    loops, faces = len(me.loops), len(me.polygons)
    if faces and loops == 3 * faces:
        # All faces are triangles: the corner list is the triangle list.
        cv = np.empty(loops, dtype=np.int32)
        me.attributes[".corner_vert"].data.foreach_get("value", cv)
        return cv.reshape(faces, 3)
    me.calc_loop_triangles()
    tri = np.empty(len(me.loop_triangles) * 3, dtype=np.int32)
    me.loop_triangles.foreach_get("vertices", tri)
    return tri.reshape(-1, 3)


def read_mesh(ob, depsgraph=None):
    """Read a mesh object's geometry, with its modifiers when `depsgraph` is given.

    With a depsgraph the evaluated mesh (modifiers, shape keys) is analysed; if its
    vertex count differs from the original one, each original vertex is mapped to its
    nearest evaluated vertex (see `MeshArrays.to_original`). An object the depsgraph
    does not evaluate (disabled in viewports, or outside the view layer) is read as it
    is when it has no modifier or shape key to apply, and raises ValueError otherwise.
    """
    from .nearest import nearest_point

    me = ob.data
    original = read_positions(me)
    if depsgraph is None:
        shape = shape_state(ob, evaluated=False)
        return MeshArrays(original, read_triangles(me), len(original), shape=shape)
    ob_eval = ob.evaluated_get(depsgraph)
    if not ob_eval.is_evaluated:
        _check_nothing_to_evaluate(ob)
        shape = shape_state(ob, evaluated=False)
        return MeshArrays(original, read_triangles(me), len(original), shape=shape)
    shape = shape_state(ob, evaluated=True)
    me_eval = ob_eval.to_mesh()
    try:
        vertices = read_positions(me_eval)
        triangles = read_triangles(me_eval)
    finally:
        ob_eval.to_mesh_clear()
    if len(vertices) == len(original):
        return MeshArrays(vertices, triangles, len(original), shape=shape)
    to_original = None
    if len(vertices) and len(original):
        to_original = nearest_point(
            vertices, original, _mean_edge_length(vertices, triangles)
        )
    return MeshArrays(vertices, triangles, len(original), to_original, shape)


def _check_nothing_to_evaluate(ob):
    modifiers = [m.name for m in ob.modifiers if m.show_viewport]
    keys = ob.data.shape_keys
    if not modifiers and (keys is None or len(keys.key_blocks) < 2):
        return
    what = "modifiers" if modifiers else "shape keys"
    raise ValueError(
        f'Blender does not evaluate "{ob.name}" (it is disabled in viewports or not in '
        f"the view layer), so its {what} cannot be applied: enable it in the viewport "
        "and the view layer, or turn Use Modifiers off"
    )


def shape_state(ob, evaluated):
    """Which shape of `ob`'s mesh is read: a dict for the run record.

    `kind` is "mesh" (no shape keys), "basis" (the reference shape, shape keys not
    applied: read without modifiers), "mix" (the relative shape keys mixed by their
    values: `keys` maps each applied key to its value, empty when none has a value),
    "pinned" (the active key alone, Shape Key Lock) or "absolute" (absolute keys at
    `eval_time`). `basis` names the reference key.
    """
    key = ob.data.shape_keys
    if key is None or len(key.key_blocks) == 0:
        return {"kind": "mesh"}
    basis = key.reference_key.name
    if len(key.key_blocks) == 1:
        return {"kind": "mix", "basis": basis, "keys": {}}
    if not evaluated:
        return {"kind": "basis", "basis": basis}
    if not key.use_relative:
        return {"kind": "absolute", "basis": basis, "eval_time": float(key.eval_time)}
    active = ob.active_shape_key
    if ob.show_only_shape_key and active is not None:
        return {"kind": "pinned", "basis": basis, "keys": {active.name: 1.0}}
    keys = {
        b.name: float(b.value)
        for b in key.key_blocks
        if b.name != basis and not b.mute and b.value != 0.0
    }
    return {"kind": "mix", "basis": basis, "keys": keys}


def _mean_edge_length(vertices, triangles):
    if len(triangles) == 0:
        extent = float(np.ptp(vertices, axis=0).max()) if len(vertices) else 1.0
        return max(extent, 1e-6) / max(len(vertices), 1) ** (1 / 3)
    v = vertices.astype(np.float64)
    e = v[triangles[:, 1]] - v[triangles[:, 0]]
    length = float(np.linalg.norm(e, axis=1).mean())
    return length if length > 0 else 1e-6


# --------------------------------------------------------------------------- finding


@dataclass
class Outputs:
    """The add-on's outputs on one object, by name."""

    attributes: list
    vertex_groups: list
    loop_objects: list
    collections: list
    has_run: bool

    def is_empty(self):
        """True when the object carries nothing the add-on wrote."""
        return not (
            self.attributes
            or self.vertex_groups
            or self.loop_objects
            or self.collections
            or self.has_run
        )


def find_outputs(ob):
    """List what the add-on wrote on `ob` (names only; nothing is changed)."""
    me = ob.data
    attributes = [name for name in ATTRIBUTES if me.attributes.get(name) is not None]
    groups = [g.name for g in ob.vertex_groups if _GROUP_RE.match(g.name)]
    loops = [c.name for c in ob.children if PROP_JUNCTION_ID in c]
    colls = [c.name for c in bpy.data.collections if c.get(PROP_SOURCE) == ob]
    return Outputs(attributes, groups, loops, colls, RUN in ob)


def loop_objects(ob):
    """The loop curve objects of `ob`, ordered by junction id."""
    found = [c for c in ob.children if PROP_JUNCTION_ID in c]
    return sorted(found, key=lambda c: int(c[PROP_JUNCTION_ID]))


# --------------------------------------------------------------------------- writing


def remove_attribute(me, name):
    """Remove a mesh attribute if it exists (colour attributes included)."""
    a = me.attributes.get(name)
    if a is not None:
        me.attributes.remove(a)


def write_point_attribute(me, name, values, kind="FLOAT"):
    """Replace a POINT attribute with `values` (N,): kind FLOAT (float32) or INT (int32)."""
    field, dtype = {"FLOAT": ("value", np.float32), "INT": ("value", np.int32)}[kind]
    data = np.ascontiguousarray(values, dtype=dtype).ravel()
    _check_length(me, name, len(data))
    remove_attribute(me, name)
    me.attributes.new(name, kind, "POINT")
    me.attributes[name].data.foreach_set(field, data)


def write_color_attribute(me, name, rgba):
    """Replace a FLOAT_COLOR POINT attribute with linear RGBA (N, 4) and make it the
    active and the render colour, so Viewport Shading > Attribute shows it."""
    data = np.ascontiguousarray(rgba, dtype=np.float32).reshape(-1, 4)
    _check_length(me, name, len(data))
    remove_attribute(me, name)
    me.color_attributes.new(name, "FLOAT_COLOR", "POINT")
    me.attributes[name].data.foreach_set("color", data.ravel())
    me.color_attributes.active_color_name = name
    me.color_attributes.render_color_index = me.color_attributes.find(name)


def _check_length(me, name, n):
    if n != len(me.vertices):
        count = len(me.vertices)
        raise ValueError(
            f"{name} has {n} value{'s' if n != 1 else ''} but the mesh {me.name!r} has "
            f"{count} {'vertex' if count == 1 else 'vertices'}"
        )


def write_vertex_groups(ob, weights_per_group):
    """Replace the `junctura_junction_NN` vertex groups with dense weights.

    `weights_per_group` holds one (N,) float array per junction; vertices with weight
    0 are not added, and a junction with no weight above 0 gets no group (an empty
    group would select nothing). Weights are written exactly (float32) through a
    temporary FLOAT POINT attribute converted by `geometry.attribute_convert(mode='VERTEX_GROUP')`:
    about 24 ms per group on 100k vertices, where one `VertexGroup.add` call per vertex
    costs 390 ms for 8 groups. If that operator cannot run, weights are quantised to
    1/1024 (any weight above 0 to at least 1/1024) and added with one `VertexGroup.add`
    call per distinct level. The user's active vertex group is kept. Returns one name
    per junction: its group's, or "" for none.
    """
    me = ob.data
    active = ob.vertex_groups.active.name if ob.vertex_groups.active else None
    remove_vertex_groups(ob)
    names = []
    for k, w in enumerate(weights_per_group):
        name = group_name(k)
        w = np.ascontiguousarray(w, dtype=np.float32).ravel()
        _check_length(me, name, len(w))
        if not (w > 0).any():
            names.append("")
            continue
        if not _vertex_group_by_attribute(ob, name, w):
            _vertex_group_quantised(ob, name, w)
        names.append(name)
    if active is not None and active in ob.vertex_groups:
        ob.vertex_groups.active_index = ob.vertex_groups[active].index
    return names


def write_weights_group(ob, name, w):
    """Replace the vertex group `name` of `ob` with the dense weights `w` ((N,) float;
    vertices with weight 0 are not added), as `write_vertex_groups` writes them."""
    w = np.ascontiguousarray(w, dtype=np.float32).ravel()
    _check_length(ob.data, name, len(w))
    if name in ob.vertex_groups:
        ob.vertex_groups.remove(ob.vertex_groups[name])
    if not _vertex_group_by_attribute(ob, name, w):
        _vertex_group_quantised(ob, name, w)


def _vertex_group_by_attribute(ob, name, w):
    me = ob.data
    remove_attribute(me, name)
    previous_active = me.attributes.active.name if me.attributes.active else None
    me.attributes.new(name, "FLOAT", "POINT")
    me.attributes[name].data.foreach_set("value", w)
    me.attributes.active = me.attributes[name]
    try:
        with bpy.context.temp_override(object=ob, active_object=ob):
            result = bpy.ops.geometry.attribute_convert(mode="VERTEX_GROUP")
    except RuntimeError:
        result = {"CANCELLED"}
    leftover = me.attributes.get(name)
    if leftover is not None:
        me.attributes.remove(leftover)
    if previous_active is not None and me.attributes.get(previous_active) is not None:
        me.attributes.active = me.attributes[previous_active]
    ok = "FINISHED" in result and name in ob.vertex_groups
    if not ok and name in ob.vertex_groups:
        ob.vertex_groups.remove(ob.vertex_groups[name])
    return ok


def _vertex_group_quantised(ob, name, w):
    vg = ob.vertex_groups.new(name=name)
    levels = np.round(np.clip(w, 0.0, 1.0) * 1024).astype(np.int64)
    levels[(w > 0) & (levels == 0)] = 1
    members = np.flatnonzero(levels > 0)
    order = np.argsort(levels[members], kind="stable")
    members = members[order]
    split = np.flatnonzero(np.diff(levels[members])) + 1
    for chunk in np.split(members, split):
        if len(chunk):
            vg.add(chunk.tolist(), float(levels[chunk[0]]) / 1024, "REPLACE")


def remove_vertex_groups(ob):
    """Remove the `junctura_junction_NN` vertex groups (others are kept)."""
    for name in [g.name for g in ob.vertex_groups if _GROUP_RE.match(g.name)]:
        ob.vertex_groups.remove(ob.vertex_groups[name])


def loop_collection(ob):
    """The object's loop collection, created (inside the object's first collection)
    or renamed to `<object> junctura` as needed."""
    for coll in bpy.data.collections:
        if coll.get(PROP_SOURCE) == ob:
            if coll.name != collection_name(ob.name):
                coll.name = collection_name(ob.name)
            return coll
    coll = bpy.data.collections.new(collection_name(ob.name))
    coll[PROP_SOURCE] = ob
    parent = (
        ob.users_collection[0] if ob.users_collection else bpy.context.scene.collection
    )
    parent.children.link(coll)
    return coll


def write_loops(ob, loops, bevel_depth):
    """Replace the object's loop curves with one closed POLY spline object per loop.

    `loops` are `analysis.Loop` records (points in the mesh's object space).
    Each curve object is parented to `ob` with an identity parent inverse, so points in
    the mesh's object space line up with it under any object transform. Loops with
    fewer than 3 points get no curve. Returns the names of the created objects.
    """
    remove_loops(ob)
    coll = loop_collection(ob)
    names = []
    for loop in loops:
        pts = np.asarray(loop.points, dtype=np.float32).reshape(-1, 3)
        if len(pts) < 3:
            continue
        name = loop_name(ob.name, loop.junction_id)
        cu = bpy.data.curves.new(name, "CURVE")
        cu.dimensions = "3D"
        cu.bevel_depth = bevel_depth
        cu.bevel_resolution = 2
        cu.use_fill_caps = True
        spline = cu.splines.new("POLY")
        spline.points.add(len(pts) - 1)
        co4 = np.ones((len(pts), 4), dtype=np.float32)
        co4[:, :3] = pts
        spline.points.foreach_set("co", co4.ravel())
        spline.use_cyclic_u = True
        obj = bpy.data.objects.new(name, cu)
        obj[PROP_JUNCTION_ID] = int(loop.junction_id)
        obj[PROP_CENTER] = [float(x) for x in loop.center]
        obj[PROP_NORMAL] = [float(x) for x in loop.normal]
        obj[PROP_RADIUS] = float(loop.radius)
        obj[PROP_VERTEX_COUNT] = int(loop.vertex_count)
        obj.show_in_front = True
        coll.objects.link(obj)
        obj.parent = ob
        names.append(obj.name)
    return names


def remove_loops(ob):
    """Remove the object's loop curve objects (and their curve data if unused)."""
    for obj in [c for c in ob.children if PROP_JUNCTION_ID in c]:
        data = obj.data
        bpy.data.objects.remove(obj)
        if data is not None and data.users == 0:
            bpy.data.curves.remove(data)


def remove_collections(ob):
    """Remove the object's loop collections if they hold nothing else."""
    for coll in [c for c in bpy.data.collections if c.get(PROP_SOURCE) == ob]:
        if len(coll.objects) == 0 and len(coll.children) == 0:
            bpy.data.collections.remove(coll)


def clear(ob):
    """Remove everything the add-on wrote on `ob`, and nothing else. Returns the
    `Outputs` that were there."""
    found = find_outputs(ob)
    me = ob.data
    for name in found.attributes:
        remove_attribute(me, name)
    remove_vertex_groups(ob)
    remove_loops(ob)
    remove_collections(ob)
    if RUN in ob:
        del ob[RUN]
    return found


def select_vertices(me, mask):
    """Select exactly the vertices in `mask` (N,) bool, with the edges and faces
    between them, and deselect the rest (OBJECT mode data)."""
    mask = np.ascontiguousarray(mask, dtype=bool).ravel()
    _check_length(me, "the selection", len(mask))
    ev = np.empty(len(me.edges) * 2, dtype=np.int32)
    me.attributes[".edge_verts"].data.foreach_get("value", ev)
    cv = np.empty(len(me.loops), dtype=np.int32)
    me.attributes[".corner_vert"].data.foreach_get("value", cv)
    starts = np.empty(len(me.polygons), dtype=np.int32)
    me.polygons.foreach_get("loop_start", starts)
    faces = np.zeros(len(starts), dtype=bool)
    if len(starts):
        faces = np.add.reduceat((~mask[cv]).astype(np.int32), starts) == 0
    _write_selection(me, ".select_vert", "POINT", mask)
    _write_selection(me, ".select_edge", "EDGE", mask[ev.reshape(-1, 2)].all(axis=1))
    _write_selection(me, ".select_poly", "FACE", faces)
    me.update()


def _write_selection(me, name, domain, values):
    # Meshes made with `update(calc_edges=True)` or `from_pydata` in Blender 5.0.1 carry
    # a `.select_edge` of type INT32_2D, and `edges.foreach_set("select", ...)` then
    # crashes Blender. A selection layer of the wrong type is rebuilt as BOOLEAN.
    a = me.attributes.get(name)
    if a is not None and (a.data_type != "BOOLEAN" or a.domain != domain):
        me.attributes.remove(a)
        a = None
    if a is None:
        me.attributes.new(name, "BOOLEAN", domain)
    me.attributes[name].data.foreach_set("value", values)


def read_point_attribute(me, name, kind="FLOAT"):
    """A POINT attribute as (N,) float32 or int32, or None if absent or not POINT."""
    a = me.attributes.get(name)
    if a is None or a.domain != "POINT" or a.data_type != kind:
        return None
    out = np.empty(len(me.vertices), dtype=np.float32 if kind == "FLOAT" else np.int32)
    me.attributes[name].data.foreach_get("value", out)
    return out
