"""Timing of the Blender side on a ~100k-vertex mesh: read, analyse, write (printed only).

    python scripts/bench_blender.py [--zip dist/junctura-0.1.0-linux_x64.zip] [--spacing 0.02]
    python scripts/bench_blender.py --articulated 708 1414   # the 1,001,114-vertex shape

Builds the four-limbed figure from numpy (about 98k vertices at the default spacing), or
with `--articulated N_LAT N_LON` the articulated shape of `scripts/bench.py` (triangles),
installs the extension into a throw-away user folder, then times
- the operator as a user runs it (`bpy.ops.mesh.junctura_analyze()`): its first run, then
  the best of `--repeat` more on the same mesh (the surface and its BVH kept);
- the live re-extraction behind the threshold slider (`bpy.ops.mesh.junctura_extract` at
  thresholds 0.6 and 0.5 in turn, so every call extracts anew; best of `--repeat`), on the
  surface the analysis left kept;
- its parts: reading the mesh (`mesh_io.read_mesh`, with and without the modifier
  path), the analysis (`junctura.analyze`), and each write (attributes, colour,
  vertex groups, loop curves, with mode switching and the run record in the total);
and prints the share of the operator's time spent in bpy I/O (the target is under 15%).
"""

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import blender_session
import junctura_figure


def best(fn, repeat):
    """Best wall time of `repeat` calls of fn, and its last result."""
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main():
    """Run the benchmark and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--zip", type=Path, default=blender_session.default_zip())
    ap.add_argument("--spacing", type=float, default=0.02)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--articulated", type=int, nargs=2, metavar=("N_LAT", "N_LON"),
                    help="time bench.py's articulated shape instead of the figure")
    args = ap.parse_args()
    if args.zip is None:
        raise SystemExit("no extension zip in dist/: run `make addon` or pass --zip")

    t = time.perf_counter()
    if args.articulated:
        import bench

        v, q = bench.articulated_mesh(*args.articulated)
    else:
        v, q = junctura_figure.figure_mesh(
            junctura_figure.four_limbed(), spacing=args.spacing
        )
    build = time.perf_counter() - t
    bpy, addon = blender_session.start(args.zip)
    io, analysis, ops = addon.mesh_io, addon.analysis, addon.operators
    bpy.ops.wm.read_homefile(use_empty=True)
    ob = blender_session.add_mesh_object(bpy, "Figure", v, q)
    ctx = bpy.context
    params = dict(analysis.DEFAULTS, use_modifiers=True)

    t = time.perf_counter()
    bpy.ops.mesh.junctura_analyze()
    op_first = time.perf_counter() - t
    # Again on the same mesh: the surface (prepared mesh, proxy, BVH) is kept.
    op_time, _ = best(lambda: bpy.ops.mesh.junctura_analyze(), args.repeat)
    thresholds = iter([0.6, 0.5] * args.repeat)
    extract_time, _ = best(
        lambda: bpy.ops.mesh.junctura_extract(threshold_quantile=next(thresholds)),
        args.repeat,
    )
    read_t, arrays = best(
        lambda: io.read_mesh(ob, ctx.evaluated_depsgraph_get()), args.repeat
    )
    read_plain, _ = best(lambda: io.read_mesh(ob), args.repeat)
    analyse_t, outputs = best(lambda: analysis.run_analysis(arrays, params), 1)

    me = ob.data
    colors = addon.colormap.coolwarm_linear(
        addon.colormap.normalize(outputs.descriptor)
    )
    parts = {
        "attributes (3 POINT)": lambda: (
            io.write_point_attribute(me, io.SHAPE_RADIUS, outputs.shape_radius),
            io.write_point_attribute(me, io.DESCRIPTOR, outputs.descriptor),
            io.write_point_attribute(
                me, io.JUNCTION, outputs.junction_per_vertex, "INT"
            ),
        ),
        "colour map + attribute": lambda: io.write_color_attribute(
            me,
            io.COLOR,
            addon.colormap.coolwarm_linear(
                addon.colormap.normalize(outputs.descriptor)
            ),
        ),
        "colour attribute only": lambda: io.write_color_attribute(me, io.COLOR, colors),
        f"vertex groups ({len(outputs.weights)})": lambda: io.write_vertex_groups(
            ob, outputs.weights
        ),
        f"loop curves ({len(outputs.loops)})": lambda: io.write_loops(
            ob, outputs.loops, 0.01
        ),
    }
    part_times = {name: best(fn, args.repeat)[0] for name, fn in parts.items()}
    write_t, _ = best(
        lambda: ops.write_outputs(ctx, ob, arrays, outputs, params), args.repeat
    )

    io_t = read_t + write_t
    print()
    print(
        f"mesh: {len(v)} vertices, {len(q)} faces ({len(arrays.triangles)} triangles); "
        f"built from numpy in {build:.1f} s; {len(outputs.loops)} junctions"
    )
    print(f"{'step':34s} {'ms':>9s}")
    print(f"{'read (evaluated, use_modifiers)':34s} {1000 * read_t:9.1f}")
    print(f"{'read (original data)':34s} {1000 * read_plain:9.1f}")
    print(f"{'analysis (junctura.analyze)':34s} {1000 * analyse_t:9.1f}")
    for name, dt in part_times.items():
        print(f"{'write: ' + name:34s} {1000 * dt:9.1f}")
    print(f"{'write: all (operators.write_outputs)':34s} {1000 * write_t:9.1f}")
    print(f"{'operator, first run':34s} {1000 * op_first:9.1f}")
    print(f"{'operator again (surface kept)':34s} {1000 * op_time:9.1f}")
    print(f"{'re-extract (junctura_extract)':34s} {1000 * extract_time:9.1f}")
    print(
        f"bpy I/O share: {100 * io_t / (io_t + analyse_t):.1f}% of read + analyse + write "
        f"({1000 * io_t:.1f} ms of {1000 * (io_t + analyse_t):.1f} ms); target < 15%"
    )


if __name__ == "__main__":
    main()
