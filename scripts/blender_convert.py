"""Convert a glTF/GLB, FBX or .blend file into one triangle mesh, a binary PLY.

Run by `junctura batch --blender` (and `junctura.batch(..., blender=...)`), which build it
in (src/blender.rs) and start it in a process of its own:

    python blender_convert.py INPUT OUTPUT.ply                  # a Python with bpy
    blender -b --factory-startup --python blender_convert.py -- INPUT OUTPUT.ply

The file is imported into an empty scene (a .blend file is opened); every visible mesh
object of the scene is evaluated (its modifiers applied), moved to world space,
triangulated and joined into one mesh. The PLY is written under a temporary name and then
renamed. On a failure it prints one line `junctura-convert: error: <reason>` and exits 1.
The process ends with os._exit, past Blender's exit handlers (some bpy versions crash in
them after an importer has run).
"""

import os
import sys
from pathlib import Path

import bpy
import numpy as np


def fail(reason):
    """Print the reason on the line the caller reads, and stop."""
    print(f"junctura-convert: error: {reason}", flush=True)
    sys.stderr.flush()
    os._exit(1)


def load(path):
    """Import `path` into an empty scene (or open it, for a .blend file)."""
    ext = path.suffix.lower()
    if ext == ".blend":
        bpy.ops.wm.open_mainfile(filepath=str(path))
        return
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    if ext in (".gltf", ".glb"):
        bpy.ops.import_scene.gltf(filepath=str(path))
    elif ext == ".fbx":
        bpy.ops.import_scene.fbx(filepath=str(path))
    else:
        fail(f"unsupported file extension {ext!r} (expected .gltf, .glb, .fbx or .blend)")


def world_triangles():
    """(vertices (n, 3) float32, triangles (m, 3) int32) of all visible mesh objects."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    vertices, triangles, count = [], [], 0
    for ob in bpy.context.scene.objects:
        if ob.type != "MESH" or not ob.visible_get():
            continue
        evaluated = ob.evaluated_get(depsgraph)
        me = evaluated.to_mesh()
        try:
            me.calc_loop_triangles()
            co = np.empty(len(me.vertices) * 3, np.float32)
            me.vertices.foreach_get("co", co)
            tri = np.empty(len(me.loop_triangles) * 3, np.int32)
            me.loop_triangles.foreach_get("vertices", tri)
            m = np.array(evaluated.matrix_world, np.float64)
        finally:
            evaluated.to_mesh_clear()
        if len(tri) == 0:
            continue
        co = co.reshape(-1, 3).astype(np.float64) @ m[:3, :3].T + m[:3, 3]
        vertices.append(co.astype(np.float32))
        triangles.append(tri.reshape(-1, 3) + count)
        count += len(co)
    if not triangles:
        fail("the file has no visible mesh object with faces")
    return np.concatenate(vertices), np.concatenate(triangles)


def write_ply(path, vertices, triangles, source):
    """A little-endian binary PLY, written beside `path` and renamed to it."""
    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"comment converted by junctura from {source.name}\n"
        f"element vertex {len(vertices)}\n"
        "property float x\nproperty float y\nproperty float z\n"
        f"element face {len(triangles)}\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    faces = np.empty(len(triangles), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    faces["n"] = 3
    faces["v"] = triangles
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(np.ascontiguousarray(vertices, "<f4").tobytes())
        f.write(faces.tobytes())
    os.replace(tmp, path)


def main():
    args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    if len(args) != 2:
        fail("usage: blender_convert.py INPUT OUTPUT.ply")
    source, target = Path(args[0]), Path(args[1])
    if not source.is_file():
        fail(f"no such file: {source}")
    try:
        load(source)
        vertices, triangles = world_triangles()
        write_ply(target, vertices, triangles, source)
    except Exception as e:  # noqa: BLE001 - every failure becomes the one line read
        fail(f"{type(e).__name__}: {e}".replace("\n", " "))
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


main()
