"""The Blender demo: analyse and rig a built-in humanoid, pose it, save the .blend, render it.

    python scripts/blender_demo.py [--zip dist/junctura-0.1.0-linux_x64.zip] [--out demo]

Installs the extension zip into a throw-away user folder, builds a humanoid from numpy
(a body, a head on a neck, arms bent at the elbows, legs bent at the knees; no external
files), runs `bpy.ops.mesh.junctura_analyze()` and `bpy.ops.object.junctura_build_rig()`,
poses the rig (the right arm raised, the left knee bent further), saves
`<out>/junctura_demo.blend`, renders `<out>/junctura_demo.png` (Cycles on the CPU,
Standard view transform, the posed mesh coloured by `junctura_color`, the handle loops
in green, the bones as yellow sticks) and prints both paths and a summary of the
junctions and the skeleton.
"""

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import blender_session
import junctura_figure
import numpy as np


def parse_args():
    """Command-line arguments."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--zip", type=Path, default=blender_session.default_zip())
    ap.add_argument("--out", type=Path, default=Path("demo"))
    ap.add_argument(
        "--spacing", type=float, default=0.05, help="grid step of the figure"
    )
    ap.add_argument("--samples", type=int, default=16, help="Cycles samples")
    ap.add_argument(
        "--size", type=int, default=640, help="image width and height, pixels"
    )
    return ap.parse_args()


def colour_material(bpy, name, attribute):
    """A Principled material whose base colour is a colour attribute."""
    mat = bpy.data.materials.new(name)
    nt = mat.node_tree
    bsdf = nt.nodes["Principled BSDF"]
    attr = nt.nodes.new("ShaderNodeVertexColor")
    attr.layer_name = attribute
    nt.links.new(attr.outputs["Color"], bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = 0.6
    # See-through, so that the bones inside show.
    bsdf.inputs["Alpha"].default_value = 0.55
    return mat


def flat_material(bpy, name, rgb):
    """A plain Principled material with an emission boost, so thin tubes stay visible."""
    mat = bpy.data.materials.new(name)
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Emission Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Emission Strength"].default_value = 0.6
    return mat


def stage(bpy, ob, size, samples):
    """Camera, light, world and render settings around `ob`."""
    from mathutils import Vector

    scene = bpy.context.scene
    corners = [ob.matrix_world @ Vector(c) for c in ob.bound_box]
    centre = sum(corners, Vector()) / 8
    radius = max((c - centre).length for c in corners)

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    direction = Vector((0.9, -1.25, 0.95)).normalized()
    cam.location = centre + direction * radius * 2.1
    cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
    cam.data.lens = 50
    scene.camera = cam

    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (0.7, 0.2, 0.6)
    scene.collection.objects.link(sun)

    world = bpy.data.worlds.new("World")
    scene.world = world
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (
        0.18,
        0.18,
        0.2,
        1.0,
    )
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.8

    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.render.resolution_x = size
    scene.render.resolution_y = size
    scene.view_settings.view_transform = "Standard"
    scene.render.image_settings.compression = 90


def pose(bpy, arm, fig):
    """Raise the bone nearest the right shoulder by 60 degrees (toward the mesh's up) and
    bend the one nearest the left knee by 45 more: returns the bones posed."""
    from mathutils import Matrix, Vector

    m = arm.matrix_world

    def nearest(p):
        p = Vector(p)
        return min(arm.pose.bones, key=lambda b: ((m @ b.head) - (m @ p)).length)

    def turn(pb, axis, degrees):
        # A rotation about `axis` (armature space) as the pose bone's local rotation.
        b = pb.bone.matrix_local.to_3x3()
        r = Matrix.Rotation(np.radians(degrees), 3, axis.normalized())
        pb.rotation_mode = "QUATERNION"
        pb.rotation_quaternion = (b.inverted() @ r @ b).to_quaternion()

    shoulder = nearest(fig.attachments[0])
    knee = nearest(fig.limb_bends[3])
    up = Vector((0.0, 0.0, 1.0))
    turn(shoulder, (shoulder.tail - shoulder.head).cross(up), 60.0)
    turn(knee, Vector((1.0, 0.0, 0.0)), 45.0)
    return [shoulder.name, knee.name]


def loops_follow_bones(arm, ob, loops):
    """Parent each loop curve to its junction's bone, keeping it in place at rest, so the
    posed render shows the loops on the limbs."""
    from mathutils import Matrix

    for c in loops:
        bone = arm.data.bones.get(f"junctura_joint_{c['junctura_junction_id']:02d}")
        if bone is None:
            continue
        c.parent = arm
        c.parent_type = "BONE"
        c.parent_bone = bone.name
        at_tail = Matrix.Translation((0.0, bone.length, 0.0))
        c.matrix_parent_inverse = (
            arm.matrix_world @ bone.matrix_local @ at_tail
        ).inverted() @ ob.matrix_world


def bone_sticks(bpy, arm, material):
    """A mesh of thin square pyramids, one per posed bone (armatures do not render)."""
    from mathutils import Vector

    verts, faces = [], []
    m = arm.matrix_world
    for pb in arm.pose.bones:
        head, tail = m @ pb.head, m @ pb.tail
        axis = tail - head
        length = axis.length
        if length <= 0:
            continue
        d = axis.normalized()
        u = d.orthogonal().normalized()
        w = d.cross(u)
        r = 0.08 * length
        base = head + d * (0.15 * length)
        k = len(verts)
        verts += [head, base + u * r, base + w * r, base - u * r, base - w * r, tail]
        for a in range(4):
            b = (a + 1) % 4
            faces.append((k, k + 1 + b, k + 1 + a))
            faces.append((k + 5, k + 1 + a, k + 1 + b))
    me = bpy.data.meshes.new("junctura_bone_sticks")
    me.from_pydata([tuple(Vector(p)) for p in verts], [], faces)
    me.materials.append(material)
    ob = bpy.data.objects.new("junctura_bone_sticks", me)
    ob.show_in_front = True
    bpy.context.scene.collection.objects.link(ob)
    return ob


def main():
    """Build, analyse, save, render, summarise."""
    args = parse_args()
    if args.zip is None:
        raise SystemExit("no extension zip in dist/: run `make addon` or pass --zip")
    t0 = time.perf_counter()
    bpy, _addon = blender_session.start(args.zip)
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.context.preferences.filepaths.save_version = 0  # no .blend1 backups

    fig = junctura_figure.humanoid()
    v, q = junctura_figure.figure_mesh(fig, spacing=args.spacing)
    ob = blender_session.add_mesh_object(bpy, "Figure", v, q)
    ob.rotation_euler = (0.0, 0.0, 0.35)
    for p in ob.data.polygons:
        p.use_smooth = True

    t1 = time.perf_counter()
    result = bpy.ops.mesh.junctura_analyze()
    t2 = time.perf_counter()
    if result != {"FINISHED"}:
        raise SystemExit(f"the analysis did not finish: {result}")

    bpy.context.view_layer.update()  # matrix_world after the rotation
    t5 = time.perf_counter()
    result = bpy.ops.object.junctura_build_rig()
    t6 = time.perf_counter()
    if result != {"FINISHED"}:
        raise SystemExit(f"the rig was not built: {result}")
    ob.data.materials.append(
        colour_material(bpy, "junctura_descriptor", "junctura_color")
    )
    # The loops as the rig's run wrote them (it re-extracts from the cached analysis).
    loops = sorted(
        (c for c in ob.children if "junctura_junction_id" in c),
        key=lambda c: c["junctura_junction_id"],
    )
    green = flat_material(bpy, "junctura_loop", (0.1, 0.85, 0.2))
    for c in loops:
        c.data.materials.append(green)
        c.data.bevel_depth *= 2.5
    arm = bpy.data.objects["Figure.junctura_rig"]
    loops_follow_bones(arm, ob, loops)
    posed = pose(bpy, arm, fig)
    bpy.context.view_layer.update()
    sticks = bone_sticks(bpy, arm, flat_material(bpy, "junctura_bone", (0.95, 0.8, 0.1)))
    stage(bpy, ob, args.size, args.samples)

    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    blend = out / "junctura_demo.blend"
    png = out / "junctura_demo.png"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    bpy.context.scene.render.filepath = str(png)
    t3 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    t4 = time.perf_counter()

    run = ob["junctura_run"]
    m = np.array(ob.matrix_world)
    print()
    print(f"figure: {len(v)} vertices, {len(q)} quads; {len(fig.limb_ends)} limbs")
    print(f"junctions found: {len(run['junction_radius'])} (analysis {t2 - t1:.2f} s)")
    print("  id  centre (world)               radius  vertices")
    for c in loops:
        k = c["junctura_junction_id"]
        centre = m[:3, :3] @ np.array(c["junctura_center"]) + m[:3, 3]
        print(
            f"  {k:02d}  ({centre[0]:+.3f}, {centre[1]:+.3f}, {centre[2]:+.3f})"
            f"   {c['junctura_radius']:.3f}   {c['junctura_vertex_count']}"
        )
    bones = arm.data.bones
    print(
        f"rig: {len(bones)} bones, root {next(b.name for b in bones if b.parent is None)}"
        f" ({t6 - t5:.2f} s); posed {', '.join(posed)}; {len(sticks.data.polygons)} stick faces"
    )
    print(f"saved {blend}")
    print(f"rendered {png} ({t4 - t3:.1f} s); total {t4 - t0:.1f} s")


if __name__ == "__main__":
    main()
