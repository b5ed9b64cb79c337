"""Score the Rigify metarig fit on artist-rigged characters: where the deform bones that
Rigify generates from `object.junctura_fit_metarig(kind='HUMAN')` start, against the
artist's joints.

    python scripts/rigify_fit_eval.py --rigs ../shared/rigged [--zip dist/junctura-0.1.0-linux_x64.zip]

Each `<id>_ori.obj` (with `<id>_ori_rig.txt`) is read with `junctura.read_mesh`, turned
from its Y-up frame to Blender's Z-up one (x, y, z) -> (x, -z, y) with the artist's joints
alike, fitted, and generated with `pose.rigify_generate`. For the deform bones of the
shoulders, elbows, wrists, hips, knees, ankles and neck, prints the distance from each
bone's head to the nearest artist joint over the bounding-box diagonal, and how many are
within 5 %.
"""

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import blender_session
import numpy as np

KEY_BONES = [
    "DEF-upper_arm.L",
    "DEF-upper_arm.R",
    "DEF-forearm.L",
    "DEF-forearm.R",
    "DEF-hand.L",
    "DEF-hand.R",
    "DEF-thigh.L",
    "DEF-thigh.R",
    "DEF-shin.L",
    "DEF-shin.R",
    "DEF-foot.L",
    "DEF-foot.R",
    "DEF-spine.004",
]
Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def artist_joints(path):
    out = []
    for line in Path(path).read_text().splitlines():
        p = line.split()
        if p and p[0] == "joints":
            out.append([float(x) for x in p[2:5]])
    return np.array(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rigs", type=Path, default=Path("../shared/rigged"))
    ap.add_argument("--zip", type=Path, default=blender_session.default_zip())
    args = ap.parse_args()
    if not args.rigs.is_dir():
        raise SystemExit(f"no folder {args.rigs}")
    bpy, _ = blender_session.start(args.zip)
    import junctura

    bpy.ops.preferences.addon_enable(module="rigify")
    total, near = 0, 0
    print(f"{'id':<8} {'fit':<10} {'within 5 %':>10}  distances (% of the diagonal)")
    for obj in sorted(args.rigs.glob("*_ori.obj")):
        rid = obj.name.removesuffix("_ori.obj")
        rig = obj.with_name(f"{rid}_ori_rig.txt")
        if not rig.is_file():
            continue
        bpy.ops.wm.read_homefile(use_empty=True)
        v, t = junctura.read_mesh(obj)
        v = v.astype(np.float64) @ Z_UP.T
        joints = artist_joints(rig) @ Z_UP.T
        diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
        ob = blender_session.add_mesh_object(bpy, rid, v, t)
        t0 = time.perf_counter()
        try:
            bpy.ops.object.junctura_fit_metarig(kind="HUMAN")
            meta = bpy.data.objects[f"{rid}.junctura_metarig"]
            bpy.context.view_layer.objects.active = meta
            before = {o.name for o in bpy.data.objects}
            bpy.ops.pose.rigify_generate()
        except (RuntimeError, KeyError) as e:
            print(f"{rid:<8} failed: {str(e).splitlines()[0]}")
            total += len(KEY_BONES)
            continue
        seconds = time.perf_counter() - t0
        (generated,) = [o for o in bpy.data.objects if o.name not in before and o.type == "ARMATURE"]
        m = np.array(generated.matrix_world)
        d = []
        for name in KEY_BONES:
            b = generated.data.bones.get(name)
            if b is None:
                d.append(np.inf)
                continue
            head = m[:3, :3] @ np.array(b.head_local) + m[:3, 3]
            d.append(float(np.linalg.norm(joints - head, axis=1).min()) / diag)
        d = np.array(d)
        ok = int((d <= 0.05).sum())
        total += len(KEY_BONES)
        near += ok
        print(
            f"{rid:<8} {seconds:>6.1f} s  {ok:>4}/{len(KEY_BONES)}    "
            + " ".join(f"{100 * x:.1f}" for x in d)
        )
        del ob
    print(f"all: {near}/{total} deform bones within 5 % of an artist joint ({100 * near / max(total, 1):.1f} %)")
    print("bones: " + " ".join(KEY_BONES))


if __name__ == "__main__":
    main()
