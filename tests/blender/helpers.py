"""Helpers for the Blender tests: meshes from numpy, geometry checks, file snapshots."""

import hashlib

import bpy
import numpy as np


def add_mesh_object(name, vertices, faces, active=True):
    """Link a new mesh object built from numpy (faces: (F, k) array or list of lists)."""
    me = bpy.data.meshes.new(name)
    v = np.asarray(vertices, dtype=np.float32).reshape(-1, 3)
    polys = [list(f) for f in faces] if not isinstance(faces, np.ndarray) else None
    sizes = np.array([len(p) for p in polys]) if polys is not None else None
    if polys is None:
        f = np.asarray(faces, dtype=np.int32)
        sizes = np.full(len(f), f.shape[1] if f.ndim == 2 else 0)
        corners = f.ravel()
    else:
        corners = np.array([i for p in polys for i in p], dtype=np.int32)
    me.vertices.add(len(v))
    me.vertices.foreach_set("co", v.ravel())
    me.loops.add(len(corners))
    me.loops.foreach_set("vertex_index", corners.astype(np.int32))
    me.polygons.add(len(sizes))
    starts = (
        np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int32)
        if len(sizes)
        else []
    )
    me.polygons.foreach_set("loop_start", starts)
    me.update(calc_edges=True)
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    if active:
        for other in bpy.context.view_layer.objects:
            other.select_set(False)
        bpy.context.view_layer.objects.active = ob
        ob.select_set(True)
    return ob


def positions(me):
    """(N, 3) float32 positions."""
    co = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def world_triangles(ob, depsgraph=None):
    """The object's (evaluated if depsgraph) triangles in world space: (M, 3, 3) float64."""
    if depsgraph is not None:
        ob_eval = ob.evaluated_get(depsgraph)
        me = ob_eval.to_mesh()
    else:
        me = ob.data
    try:
        v = positions(me).astype(np.float64)
        me.calc_loop_triangles()
        tri = np.empty(len(me.loop_triangles) * 3, dtype=np.int32)
        me.loop_triangles.foreach_get("vertices", tri)
    finally:
        if depsgraph is not None:
            ob_eval.to_mesh_clear()
    m = np.array(ob.matrix_world, dtype=np.float64)
    vw = v @ m[:3, :3].T + m[:3, 3]
    return vw[tri.reshape(-1, 3)]


def point_triangle_distance(points, tris):
    """Distance from each point (P, 3) to the nearest triangle of tris (M, 3, 3): (P,)."""
    out = np.empty(len(points))
    for i, p in enumerate(np.asarray(points, dtype=np.float64)):
        out[i] = np.sqrt(_sq_dist_to_triangles(p, tris).min())
    return out


def _sq_dist_to_triangles(p, t):
    # Ericson, Real-Time Collision Detection, 5.1.5 (closest point on a triangle), vectorised.
    a, b, c = t[:, 0], t[:, 1], t[:, 2]
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = (ab * ap).sum(1), (ac * ap).sum(1)
    bp = p - b
    d3, d4 = (ab * bp).sum(1), (ac * bp).sum(1)
    cp = p - c
    d5, d6 = (ab * cp).sum(1), (ac * cp).sum(1)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    denom = va + vb + vc
    with np.errstate(divide="ignore", invalid="ignore"):
        v = vb / denom
        w = vc / denom
    q = a + v[:, None] * ab + w[:, None] * ac  # interior
    # Regions, checked from the most specific; later assignments win.
    with np.errstate(divide="ignore", invalid="ignore"):
        edge_bc = ((d4 - d3) >= 0) & ((d5 - d6) >= 0) & (va <= 0)
        wbc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        q = np.where(edge_bc[:, None], b + wbc[:, None] * (c - b), q)
        edge_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
        wac = d2 / (d2 - d6)
        q = np.where(edge_ac[:, None], a + wac[:, None] * ac, q)
        edge_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
        vab = d1 / (d1 - d3)
        q = np.where(edge_ab[:, None], a + vab[:, None] * ab, q)
    q = np.where(((d6 >= 0) & (d5 <= d6))[:, None], c, q)
    q = np.where(((d3 >= 0) & (d4 <= d3))[:, None], b, q)
    q = np.where(((d1 <= 0) & (d2 <= 0))[:, None], a, q)
    return ((q - p) ** 2).sum(1)


def vertex_group_weights(ob, name):
    """Dense (N,) float32 weights of a vertex group (0 for non-members), and the member mask."""
    vg = ob.vertex_groups[name]
    n = len(ob.data.vertices)
    w = np.zeros(n, dtype=np.float32)
    member = np.zeros(n, dtype=bool)
    gi = vg.index
    for v in ob.data.vertices:
        for g in v.groups:
            if g.group == gi:
                w[v.index] = g.weight
                member[v.index] = True
    return w, member


def loop_points_world(curve_ob):
    """Points of a curve object's single spline in world space: (K, 3) float64."""
    bpy.context.view_layer.update()  # matrix_world of children is computed lazily
    (spline,) = curve_ob.data.splines
    co = np.empty(len(spline.points) * 4, dtype=np.float32)
    spline.points.foreach_get("co", co)
    local = co.reshape(-1, 4)[:, :3].astype(np.float64)
    m = np.array(curve_ob.matrix_world, dtype=np.float64)
    return local @ m[:3, :3].T + m[:3, 3]


def snapshot():
    """Everything a failed operator must leave unchanged, as comparable plain data."""
    objects = {}
    for ob in bpy.data.objects:
        objects[ob.name] = {
            "type": ob.type,
            "parent": ob.parent.name if ob.parent else None,
            "matrix": np.array(ob.matrix_world).round(6).tolist(),
            "props": sorted(ob.keys()),
            "groups": [g.name for g in ob.vertex_groups] if ob.type == "MESH" else [],
            "collections": sorted(c.name for c in ob.users_collection),
            "mode": ob.mode,
        }
    meshes = {}
    for me in bpy.data.meshes:
        meshes[me.name] = {
            "positions": positions(me).tobytes(),
            "polygons": len(me.polygons),
            "attributes": sorted(
                (a.name, a.domain, a.data_type) for a in me.attributes
            ),
            "active_color": me.color_attributes.active_color_name,
        }
    return {
        "objects": objects,
        "meshes": meshes,
        "curves": sorted(c.name for c in bpy.data.curves),
        "collections": sorted(
            (c.name, tuple(sorted(o.name for o in c.objects)))
            for c in bpy.data.collections
        ),
    }


def _digest(data):
    return hashlib.sha256(np.ascontiguousarray(data).tobytes()).hexdigest()[:16]


def snapshot_text():
    """`snapshot()` as text (positions hashed), to compare across processes."""
    snap = snapshot()
    for mesh in snap["meshes"].values():
        mesh["positions"] = _digest(np.frombuffer(mesh["positions"], np.uint8))
    return repr(snap)


def outputs_state(ob):
    """What the add-on wrote on `ob`, as comparable plain data: every `junctura_*`
    attribute's values, every `junctura_junction_NN` group's weights, every loop curve
    (parent, collection, custom properties, points) and the run record."""
    me = ob.data
    attributes = {}
    for a in me.attributes:
        if a.name.startswith("junctura_"):
            width = 4 if a.data_type == "FLOAT_COLOR" else 1
            dtype = np.int32 if a.data_type == "INT" else np.float32
            out = np.empty(len(a.data) * width, dtype)
            me.attributes[a.name].data.foreach_get(
                "color" if width == 4 else "value", out
            )
            attributes[a.name] = (a.domain, a.data_type, _digest(out))
    groups = {}
    for g in ob.vertex_groups:
        if g.name.startswith("junctura_"):
            w, member = vertex_group_weights(ob, g.name)
            groups[g.name] = (_digest(member), _digest(w))
    curves = {}
    for c in bpy.data.objects:
        if "junctura_junction_id" in c:
            (spline,) = c.data.splines
            co = np.empty(len(spline.points) * 4, np.float32)
            spline.points.foreach_get("co", co)
            props = c.keys()
            curves[c.name] = (
                c.parent.name if c.parent else None,
                sorted(x.name for x in c.users_collection),
                {
                    k: c[k] if isinstance(c[k], int | float) else list(c[k])
                    for k in props
                },
                _digest(co),
            )
    run = ob.get("junctura_run")
    return {
        "attributes": attributes,
        "groups": groups,
        "curves": {k: v for k, v in curves.items() if v[0] == ob.name},
        "run": run.to_dict() if run is not None else None,
    }


class Recorder:
    """A stand-in for `UILayout` that records every call made on it (and its children)."""

    def __init__(self, log=None, path="layout"):
        object.__setattr__(self, "log", [] if log is None else log)
        object.__setattr__(self, "path", path)

    def __setattr__(self, name, value):
        self.log.append((self.path, "set", name, value))

    def __getattr__(self, method):
        def call(*args, **kwargs):
            self.log.append((self.path, method, args, kwargs))
            if method in {"row", "column", "box", "split", "grid_flow", "column_flow"}:
                return Recorder(self.log, f"{self.path}.{method}")
            if method == "operator":
                props = OperatorProps(args[0] if args else kwargs.get("operator"))
                self.log.append((self.path, "operator_props", props))
                return props
            return None

        return call

    def calls(self, method):
        """All recorded (args, kwargs) of one method, in order."""
        return [(e[2], e[3]) for e in self.log if e[1] == method]

    def operators(self):
        """All operator property stand-ins, in order of creation."""
        return [e[2] for e in self.log if e[1] == "operator_props"]


class OperatorProps:
    """Records what the panel sets on an operator button's properties."""

    def __init__(self, idname):
        object.__setattr__(self, "idname", idname)
        object.__setattr__(self, "values", {})

    def __setattr__(self, name, value):
        self.values[name] = value
