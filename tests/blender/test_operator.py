"""`mesh.junctura_analyze` and friends in real Blender, checked against the bundled core.

The oracle is a direct call of `junctura.analyze` on the same arrays: every value the
operator writes must be that call's output, carried to the right names, domains and
spaces.
"""

import types

import bpy
import numpy as np
import pytest
from helpers import (
    add_mesh_object,
    loop_points_world,
    point_triangle_distance,
    positions,
    snapshot,
    vertex_group_weights,
    world_triangles,
)
from mathutils import Euler, Matrix, Vector

ATTRS = {
    "junctura_shape_radius": ("POINT", "FLOAT"),
    "junctura_descriptor": ("POINT", "FLOAT"),
    "junctura_junction": ("POINT", "INT"),
    "junctura_color": ("POINT", "FLOAT_COLOR"),
}


def transform():
    return (
        Matrix.Translation(Vector((2.0, -1.0, 0.5)))
        @ Euler((0.3, 0.9, -0.6)).to_matrix().to_4x4()
        @ Matrix.Diagonal((1.3, 0.7, 1.8, 1.0))
    )


def oracle(core, installed, ob, **kw):
    io = installed.mesh_io
    v = positions(ob.data)
    t = io.read_triangles(ob.data)
    return core.analyze(v, t, **kw), v, t


def output_names(ob):
    me = ob.data
    return {
        "attributes": sorted(
            a.name for a in me.attributes if a.name.startswith("junctura")
        ),
        "groups": sorted(g.name for g in ob.vertex_groups),
        "objects": sorted(o.name for o in bpy.data.objects),
        "curves": sorted(c.name for c in bpy.data.curves),
        "collections": sorted(c.name for c in bpy.data.collections),
    }


def read_attr(me, name, dtype=np.float32, width=1):
    out = np.empty(len(me.vertices) * width, dtype=dtype)
    field = "color" if width == 4 else "value"
    me.attributes[name].data.foreach_get(field, out)
    return out.reshape(-1, width) if width > 1 else out


def test_analyze_writes_every_output_as_the_core_computes_it(installed, core, figure):
    figure.matrix_world = transform()
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    a, v, _ = oracle(core, installed, figure)
    me = figure.data
    n = len(v)
    assert len(a.junctions) >= 1

    for name, (domain, kind) in ATTRS.items():
        attr = me.attributes[name]
        assert (attr.domain, attr.data_type, len(attr.data)) == (domain, kind, n), name
    np.testing.assert_array_equal(
        read_attr(me, "junctura_shape_radius"), a.shape_radius
    )
    np.testing.assert_array_equal(read_attr(me, "junctura_descriptor"), a.descriptor)
    np.testing.assert_array_equal(
        read_attr(me, "junctura_junction", np.int32), a.junction_per_vertex
    )

    # Colour: active and render colour, the cool-warm map of the descriptor, warm at junctions.
    assert me.color_attributes.active_color_name == "junctura_color"
    assert me.color_attributes.render_color_index == me.color_attributes.find(
        "junctura_color"
    )
    rgba = read_attr(me, "junctura_color", width=4)
    expected = installed.colormap.coolwarm_linear(
        installed.colormap.normalize(a.descriptor)
    )
    np.testing.assert_allclose(rgba, expected, atol=1e-6)
    warmth = rgba[:, 0] - rgba[:, 2]
    inside = a.junction_per_vertex >= 0
    assert warmth[inside].mean() > warmth[~inside].mean()

    # One vertex group per junction with the junction's weights.
    k = len(a.junctions)
    assert sorted(g.name for g in figure.vertex_groups) == [
        f"junctura_junction_{i:02d}" for i in range(k)
    ]
    for i, j in enumerate(a.junctions):
        got, member = vertex_group_weights(figure, f"junctura_junction_{i:02d}")
        dense = np.zeros(n, np.float32)
        dense[j.vertices] = j.weights
        np.testing.assert_array_equal(member, dense > 0)
        np.testing.assert_allclose(got, dense, atol=1e-6)

    # One curve per junction: name, parent, collection, custom properties, points.
    coll = bpy.data.collections["Figure junctura"]
    tris = world_triangles(figure)
    diag = np.linalg.norm(tris.reshape(-1, 3).max(0) - tris.reshape(-1, 3).min(0))
    m = np.array(figure.matrix_world, dtype=np.float64)
    curves = sorted(
        (o for o in bpy.data.objects if o.type == "CURVE"), key=lambda o: o.name
    )
    assert [o.name for o in curves] == [
        f"Figure.junction_loop_{i:02d}" for i in range(k)
    ]
    for i, (ob, j) in enumerate(zip(curves, a.junctions, strict=True)):
        assert ob.parent == figure and list(ob.users_collection) == [coll]
        assert ob.data.bevel_depth > 0 and ob.data.splines[0].use_cyclic_u
        assert ob["junctura_junction_id"] == i
        np.testing.assert_allclose(list(ob["junctura_center"]), j.center, rtol=1e-6)
        np.testing.assert_allclose(list(ob["junctura_normal"]), j.normal, rtol=1e-6)
        assert ob["junctura_radius"] == pytest.approx(j.radius, rel=1e-6)
        world = loop_points_world(ob)
        np.testing.assert_allclose(
            world, j.loop @ m[:3, :3].T + m[:3, 3], atol=1e-5 * diag
        )
        # The loop lies on the transformed surface.
        assert point_triangle_distance(world, tris).max() < 1e-4 * diag
    run = figure["junctura_run"].to_dict()
    assert run["vertex_count"] == n and run["mapping"] == "identity"
    assert (
        run["parameters"]["ray_count"] == 30
        and run["parameters"]["use_modifiers"] is True
    )
    assert list(run["junction_radius"]) == pytest.approx(
        [j.radius for j in a.junctions]
    )


def test_a_second_run_replaces_the_outputs(installed, figure):
    figure.vertex_groups.new(name="user_group")
    bpy.ops.mesh.junctura_analyze()
    first = output_names(figure)
    values = read_attr(figure.data, "junctura_descriptor").copy()
    bpy.ops.mesh.junctura_analyze()
    assert output_names(figure) == first
    assert not [n for names in first.values() for n in names if ".0" in n]
    np.testing.assert_array_equal(read_attr(figure.data, "junctura_descriptor"), values)
    assert "user_group" in figure.vertex_groups


def test_clear_removes_exactly_what_analyze_wrote(installed, figure):
    figure.vertex_groups.new(name="user_group")
    figure.data.attributes.new("user_attr", "FLOAT", "POINT")
    figure["user_prop"] = 3
    other = add_mesh_object("Other", np.eye(3), np.array([[0, 1, 2]]), active=False)
    other.parent = figure
    bpy.context.view_layer.objects.active = figure
    before = snapshot()
    bpy.ops.mesh.junctura_analyze()
    assert snapshot() != before
    assert bpy.ops.mesh.junctura_clear() == {"FINISHED"}
    after = snapshot()
    assert after == before


@pytest.mark.parametrize("mode", ["EDIT", "SCULPT", "WEIGHT_PAINT"])
def test_runs_from_other_modes_and_returns_to_them(installed, core, figure, mode):
    bpy.ops.object.mode_set(mode=mode)
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    assert figure.mode == mode
    bpy.ops.object.mode_set(mode="OBJECT")
    a, _, _ = oracle(core, installed, figure)
    np.testing.assert_array_equal(
        read_attr(figure.data, "junctura_descriptor"), a.descriptor
    )
    bpy.ops.object.mode_set(mode=mode)
    assert bpy.ops.mesh.junctura_clear() == {"FINISHED"}
    assert figure.mode == mode
    bpy.ops.object.mode_set(mode="OBJECT")
    assert "junctura_descriptor" not in figure.data.attributes


@pytest.fixture
def coarse_subdivided(empty_file):
    import junctura_figure

    v, q = junctura_figure.figure_mesh(spacing=0.2)
    ob = add_mesh_object("Coarse", v, q)
    ob.matrix_world = transform()
    mod = ob.modifiers.new("Subdivision", "SUBSURF")
    mod.levels = 1
    mod.use_limit_surface = False
    return ob


def test_subdivision_with_use_modifiers_analyses_the_evaluated_mesh(
    installed, core, coarse_subdivided
):
    ob = coarse_subdivided
    n = len(ob.data.vertices)
    assert bpy.ops.mesh.junctura_analyze(use_modifiers=True) == {"FINISHED"}
    arrays = installed.mesh_io.read_mesh(ob, bpy.context.evaluated_depsgraph_get())
    a = core.analyze(arrays.vertices, arrays.triangles)
    assert len(arrays.vertices) > n
    for name in ATTRS:
        assert len(ob.data.attributes[name].data) == n
    np.testing.assert_array_equal(
        read_attr(ob.data, "junctura_shape_radius"), a.shape_radius[arrays.to_original]
    )
    assert ob["junctura_run"]["mapping"] == "nearest_vertex"
    curves = installed.mesh_io.loop_objects(ob)
    assert len(curves) == len([j for j in a.junctions if len(j.loop) >= 3]) >= 1
    evaluated = world_triangles(ob, bpy.context.evaluated_depsgraph_get())
    diag = np.linalg.norm(np.ptp(evaluated.reshape(-1, 3), axis=0))
    for c, j in zip(curves, a.junctions, strict=False):
        world = loop_points_world(c)
        assert point_triangle_distance(world, evaluated).max() < 1e-4 * diag
    # Re-extraction needs the analysed topology, which the cache does not have.
    with pytest.raises(RuntimeError, match="change its topology"):
        bpy.ops.mesh.junctura_extract(threshold_quantile=0.7)


def test_subdivision_without_use_modifiers_analyses_the_cage(
    installed, core, coarse_subdivided
):
    ob = coarse_subdivided
    assert bpy.ops.mesh.junctura_analyze(use_modifiers=False) == {"FINISHED"}
    a, _, _ = oracle(core, installed, ob)
    np.testing.assert_array_equal(
        read_attr(ob.data, "junctura_shape_radius"), a.shape_radius
    )
    assert ob["junctura_run"]["mapping"] == "identity"
    cage = world_triangles(ob)
    diag = np.linalg.norm(np.ptp(cage.reshape(-1, 3), axis=0))
    for c in installed.mesh_io.loop_objects(ob):
        assert point_triangle_distance(loop_points_world(c), cage).max() < 1e-4 * diag


def ngon_tube(sides=24, rings=16, length=4.0, radius=0.5):
    """A closed tube: `rings` rings of quads, capped by two `sides`-gons; the radius
    narrows in the middle like a waist."""
    a = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    z = np.linspace(0, length, rings)
    r = radius * (1 - 0.5 * np.exp(-(((z - length / 2) / 0.4) ** 2)))
    v = np.concatenate(
        [
            np.stack([ri * np.cos(a), ri * np.sin(a), np.full(sides, zi)], 1)
            for ri, zi in zip(r, z, strict=True)
        ]
    )
    faces = [
        list(range(sides - 1, -1, -1)),
        list(range((rings - 1) * sides, rings * sides)),
    ]
    for i in range(rings - 1):
        for s in range(sides):
            b, c = i * sides, (i + 1) * sides
            faces.append([b + s, b + (s + 1) % sides, c + (s + 1) % sides, c + s])
    return v, faces


def test_ngon_mesh_is_analysed_through_loop_triangles(installed, core, empty_file):
    v, faces = ngon_tube()
    ob = add_mesh_object("Tube", v, faces)
    assert max(len(p.vertices) for p in ob.data.polygons) == 24
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    t = installed.mesh_io.read_triangles(ob.data)
    assert len(t) == sum(len(p.vertices) - 2 for p in ob.data.polygons)
    a = core.analyze(positions(ob.data), t)
    np.testing.assert_array_equal(
        read_attr(ob.data, "junctura_descriptor"), a.descriptor
    )


def _expect_error_and_no_change(match, **kw):
    before = snapshot()
    with pytest.raises(RuntimeError, match=match):
        bpy.ops.mesh.junctura_analyze(**kw)
    assert snapshot() == before


def test_no_active_object_is_an_error(installed, figure):
    bpy.context.view_layer.objects.active = None
    _expect_error_and_no_change("there is no active object")


def test_a_curve_object_is_an_error(installed, figure):
    cu = bpy.data.curves.new("Curve", "CURVE")
    ob = bpy.data.objects.new("Curve", cu)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    _expect_error_and_no_change('"Curve" is a curve, not a mesh')


def test_an_empty_mesh_is_an_error(installed, empty_file):
    add_mesh_object("Empty", np.zeros((0, 3)), np.zeros((0, 3), np.int32))
    _expect_error_and_no_change("no vertices")


def test_a_mesh_without_faces_is_an_error(installed, empty_file):
    add_mesh_object("Points", np.eye(3), np.zeros((0, 3), np.int32))
    _expect_error_and_no_change("no faces")


def test_non_finite_coordinates_fail_and_keep_the_previous_results(installed, figure):
    bpy.ops.mesh.junctura_analyze()
    figure.data.vertices[5].co = (float("nan"), 0.0, 0.0)
    _expect_error_and_no_change("vertex 5")


def test_a_failed_analysis_reports_the_core_error(installed, figure):
    _expect_error_and_no_change("ray_count", ray_count=100000)


def test_threshold_change_re_extracts_from_the_cached_descriptor(
    installed, core, figure
):
    settings = bpy.context.scene.junctura
    bpy.ops.mesh.junctura_analyze()
    me = figure.data
    radius = read_attr(me, "junctura_shape_radius").copy()
    descriptor = read_attr(me, "junctura_descriptor").copy()
    color = read_attr(me, "junctura_color", width=4).copy()
    t = installed.mesh_io.read_triangles(me)
    for q in (0.8, 0.3):
        settings.threshold_quantile = q  # the live update re-extracts
        b = core.extract_junctions(
            positions(me), t, radius, descriptor, threshold_quantile=q
        )
        np.testing.assert_array_equal(
            read_attr(me, "junctura_junction", np.int32), b.junction_per_vertex
        )
        assert len(figure.vertex_groups) == len(b.junctions)
        assert len(installed.mesh_io.loop_objects(figure)) == len(
            [j for j in b.junctions if len(j.loop) >= 3]
        )
        assert figure["junctura_run"]["parameters"][
            "threshold_quantile"
        ] == pytest.approx(q)
    # The cached fields are untouched.
    np.testing.assert_array_equal(read_attr(me, "junctura_shape_radius"), radius)
    np.testing.assert_array_equal(read_attr(me, "junctura_descriptor"), descriptor)
    np.testing.assert_array_equal(read_attr(me, "junctura_color", width=4), color)


def test_extract_operator_works_from_edit_mode(installed, core, figure):
    bpy.ops.mesh.junctura_analyze()
    bpy.ops.object.mode_set(mode="EDIT")
    assert bpy.ops.mesh.junctura_extract(threshold_quantile=0.7) == {"FINISHED"}
    assert figure.mode == "EDIT"
    bpy.ops.object.mode_set(mode="OBJECT")
    me = figure.data
    b = core.extract_junctions(
        positions(me),
        installed.mesh_io.read_triangles(me),
        read_attr(me, "junctura_shape_radius"),
        read_attr(me, "junctura_descriptor"),
        threshold_quantile=0.7,
    )
    np.testing.assert_array_equal(
        read_attr(me, "junctura_junction", np.int32), b.junction_per_vertex
    )


def test_extract_without_analysis_is_an_error(installed, figure):
    before = snapshot()
    with pytest.raises(RuntimeError, match="no cached analysis"):
        bpy.ops.mesh.junctura_extract()
    assert snapshot() == before


def test_select_junction_selects_its_vertices_in_edit_mode(installed, figure):
    bpy.ops.mesh.junctura_analyze()
    ids = read_attr(figure.data, "junctura_junction", np.int32)
    assert bpy.ops.mesh.junctura_select_junction(index=0) == {"FINISHED"}
    assert figure.mode == "EDIT"
    assert figure.vertex_groups.active.name == "junctura_junction_00"
    bpy.ops.object.mode_set(mode="OBJECT")
    sel = np.empty(len(figure.data.vertices), bool)
    figure.data.vertices.foreach_get("select", sel)
    np.testing.assert_array_equal(sel, ids == 0)
    with pytest.raises(RuntimeError, match="no junction 99"):
        bpy.ops.mesh.junctura_select_junction(index=99)


def test_worker_job_reports_progress_and_can_be_cancelled(installed, figure):
    io, analysis = installed.mesh_io, installed.analysis
    arrays = io.read_mesh(figure)
    params = dict(analysis.DEFAULTS, use_modifiers=False)
    job = analysis.AnalysisJob(arrays, params)
    job.start()
    job.join(60)
    assert job.error is None and job.outputs is not None
    assert job.fraction > 0 and job.stage != "starting"
    cancelled = analysis.AnalysisJob(arrays, params)
    cancelled.cancel()
    cancelled.start()
    cancelled.join(60)
    assert isinstance(cancelled.error, ValueError)
    assert "cancelled" in str(cancelled.error)


def test_the_figure_gets_one_junction_per_limb_where_it_meets_the_body(
    installed, figure, figure_arrays
):
    _, _, fig = figure_arrays
    figure.matrix_world = transform()
    bpy.ops.mesh.junctura_analyze()
    curves = installed.mesh_io.loop_objects(figure)
    assert len(curves) == len(fig.limb_ends) == 4
    # The custom properties are in the mesh's object space, like the figure's own data.
    centres = np.array([c["junctura_center"] for c in curves])
    d = np.linalg.norm(fig.attachments[:, None] - centres[None], axis=2)
    assert sorted(d.argmin(axis=1).tolist()) == [0, 1, 2, 3]  # one junction per limb
    assert (
        d.min(axis=1).max() < fig.limb_radius
    )  # within one limb radius of the attachment


def test_invoke_runs_synchronously_when_headless(installed, core, figure):
    # In the background there is no event loop for a modal timer: invoke falls back
    # to execute() and the results are there when the call returns.
    assert bpy.app.background
    assert bpy.ops.mesh.junctura_analyze("INVOKE_DEFAULT") == {"FINISHED"}
    a, _, _ = oracle(core, installed, figure)
    np.testing.assert_array_equal(
        read_attr(figure.data, "junctura_descriptor"), a.descriptor
    )
    assert not installed.operators._RUNNING


def test_a_noisy_mesh_is_smoothed_and_reextracted_the_same_way(
    installed, core, empty_file, figure_arrays
):
    """Normal noise of 1 % of the diagonal: the operator analyses a smoothed copy (the
    object's vertices stay as they were), says so, and re-extraction from the cached
    fields smooths the same way, so it reproduces the core's junctions."""
    v, q, _ = figure_arrays
    rng = np.random.default_rng(4)
    diag = float(np.linalg.norm(np.ptp(v, axis=0)))
    noisy = (v + rng.normal(0.0, 0.01 * diag, v.shape)).astype(np.float32)
    ob = add_mesh_object("Noisy", noisy, q)
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    np.testing.assert_array_equal(positions(ob.data), noisy)
    assert ob["junctura_run"]["parameters"]["denoise"] is True
    me = ob.data
    t = installed.mesh_io.read_triangles(me)
    a = core.analyze(noisy, t)
    assert a.diagnostics["denoise_passes"] > 0
    # The smoothing moved the vertices by about the noise (1 % of the diagonal per axis).
    assert 0.005 < a.diagnostics["noise_removed"] < 0.03
    report = installed.operators._summary(
        ob, types.SimpleNamespace(loops=a.junctions, diagnostics=a.diagnostics)
    )
    assert f"{a.diagnostics['denoise_passes']} smoothing passes" in report
    assert f"{100 * a.diagnostics['noise_removed']:.1f}% of its size" in report
    np.testing.assert_array_equal(read_attr(me, "junctura_shape_radius"), a.shape_radius)
    assert bpy.ops.mesh.junctura_extract(threshold_quantile=0.7) == {"FINISHED"}
    b = core.extract_junctions(
        noisy, t, a.shape_radius, a.descriptor, threshold_quantile=0.7
    )
    assert b.diagnostics["denoise_passes"] == a.diagnostics["denoise_passes"]
    assert b.diagnostics["noise_removed"] == a.diagnostics["noise_removed"]
    np.testing.assert_array_equal(
        read_attr(me, "junctura_junction", np.int32), b.junction_per_vertex
    )
    # Off: the same mesh analysed as it is.
    assert bpy.ops.mesh.junctura_analyze(denoise=False) == {"FINISHED"}
    off = core.analyze(noisy, t, denoise=False)
    np.testing.assert_array_equal(read_attr(me, "junctura_shape_radius"), off.shape_radius)
