"""mesh_io on its own, with numpy data: reading, writing, clearing, selecting."""

import bpy
import numpy as np
import pytest
from helpers import add_mesh_object, loop_points_world, positions, vertex_group_weights


@pytest.fixture
def io(installed):
    return installed.mesh_io


@pytest.fixture
def analysis(installed):
    return installed.analysis


def test_read_gives_float32_object_space_positions_and_int32_triangles(
    io, figure, figure_arrays
):
    v, q, _ = figure_arrays
    figure.matrix_world = _transform()
    arrays = io.read_mesh(figure)
    assert arrays.vertices.dtype == np.float32 and arrays.vertices.shape == v.shape
    np.testing.assert_array_equal(
        arrays.vertices, v
    )  # object space: the transform is not applied
    assert arrays.triangles.dtype == np.int32 and arrays.triangles.shape == (
        2 * len(q),
        3,
    )
    assert arrays.to_original is None and arrays.original_vertex_count == len(v)
    # Each quad's two triangles cover exactly its four corners.
    figure.data.calc_loop_triangles()
    poly = np.empty(len(figure.data.loop_triangles), dtype=np.int32)
    figure.data.loop_triangles.foreach_get("polygon_index", poly)
    for f in range(0, len(q), 97):
        corners = set(arrays.triangles[poly == f].ravel().tolist())
        assert corners == set(q[f].tolist())


def test_read_of_a_triangle_mesh_uses_the_corner_list(io, empty_file):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float32)
    t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], np.int32)
    ob = add_mesh_object("Tet", v, t)
    np.testing.assert_array_equal(io.read_triangles(ob.data), t)


def test_read_triangulates_ngons(io, empty_file):
    # A hexagonal prism: two 6-gons and six quads.
    a = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    ring = np.stack([np.cos(a), np.sin(a), np.zeros(6)], axis=1)
    v = np.concatenate([ring, ring + [0, 0, 1]])
    faces = [list(range(5, -1, -1)), list(range(6, 12))] + [
        [i, (i + 1) % 6, (i + 1) % 6 + 6, i + 6] for i in range(6)
    ]
    ob = add_mesh_object("Prism", v, faces)
    tri = io.read_triangles(ob.data)
    assert tri.shape == (2 * 4 + 6 * 2, 3)
    area = 0.5 * np.linalg.norm(
        np.cross(v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]]), axis=1
    )
    hexagon = 1.5 * np.sqrt(3)
    side = 2 * np.sin(np.pi / 6)
    assert area.sum() == pytest.approx(2 * hexagon + 6 * side, rel=1e-5)


def test_modifiers_with_the_same_topology_map_identically(io, figure):
    mod = figure.modifiers.new("Displace", "DISPLACE")
    mod.strength = 0.25
    mod.mid_level = 0.0
    arrays = io.read_mesh(figure, bpy.context.evaluated_depsgraph_get())
    assert arrays.to_original is None
    moved = np.linalg.norm(arrays.vertices - positions(figure.data), axis=1)
    assert moved.max() == pytest.approx(0.25, rel=1e-3)


def test_topology_changing_modifiers_map_to_the_nearest_evaluated_vertex(io, figure):
    mod = figure.modifiers.new("Subdivision", "SUBSURF")
    mod.levels = 1
    mod.use_limit_surface = False
    arrays = io.read_mesh(figure, bpy.context.evaluated_depsgraph_get())
    n = len(figure.data.vertices)
    assert len(arrays.vertices) > 3 * n and arrays.original_vertex_count == n
    m = arrays.to_original
    assert m.shape == (n,)
    d = ((arrays.vertices[None, :, :] - positions(figure.data)[:64, None, :]) ** 2).sum(
        2
    )
    np.testing.assert_array_equal(m[:64], d.argmin(1))


def test_point_attributes_have_name_domain_dtype_and_length(io, figure):
    me = figure.data
    n = len(me.vertices)
    values = np.linspace(0, 1, n, dtype=np.float32)
    io.write_point_attribute(me, "junctura_descriptor", values)
    io.write_point_attribute(me, "junctura_junction", np.arange(n) % 3 - 1, "INT")
    # Writing again replaces instead of making "junctura_descriptor.001".
    io.write_point_attribute(me, "junctura_descriptor", values[::-1])
    names = [a.name for a in me.attributes]
    assert names.count("junctura_descriptor") == 1 and not [
        x for x in names if ".001" in x
    ]
    a = me.attributes["junctura_descriptor"]
    assert (a.domain, a.data_type, len(a.data)) == ("POINT", "FLOAT", n)
    np.testing.assert_array_equal(
        io.read_point_attribute(me, "junctura_descriptor"), values[::-1]
    )
    b = me.attributes["junctura_junction"]
    assert (b.domain, b.data_type) == ("POINT", "INT")
    np.testing.assert_array_equal(
        io.read_point_attribute(me, "junctura_junction", "INT"), np.arange(n) % 3 - 1
    )
    with pytest.raises(ValueError, match="has 3 values but the mesh"):
        io.write_point_attribute(me, "junctura_descriptor", values[:3])


def test_color_attribute_is_linear_float_and_the_active_and_render_colour(io, figure):
    me = figure.data
    me.color_attributes.new("user_paint", "BYTE_COLOR", "CORNER")
    n = len(me.vertices)
    rgba = np.random.default_rng(0).random((n, 4)).astype(np.float32)
    io.write_color_attribute(me, "junctura_color", rgba)
    c = me.color_attributes["junctura_color"]
    assert (c.domain, c.data_type) == ("POINT", "FLOAT_COLOR")
    assert me.color_attributes.active_color_name == "junctura_color"
    assert me.color_attributes.render_color_index == me.color_attributes.find(
        "junctura_color"
    )
    got = np.empty(n * 4, np.float32)
    c.data.foreach_get("color", got)
    np.testing.assert_array_equal(got.reshape(n, 4), rgba)
    assert "user_paint" in me.color_attributes


def test_vertex_groups_keep_exact_weights_and_leave_other_groups(io, figure):
    n = len(figure.data.vertices)
    user = figure.vertex_groups.new(name="user_group")
    user.add([0, 1, 2], 0.5, "REPLACE")
    figure.vertex_groups.active_index = user.index
    rng = np.random.default_rng(1)
    dense = []
    for _ in range(3):
        w = np.zeros(n, np.float32)
        idx = rng.choice(n, 200, replace=False)
        w[idx] = rng.random(200).astype(np.float32) + 1e-3
        dense.append(w)
    io.write_vertex_groups(figure, dense)
    io.write_vertex_groups(figure, dense)  # a second write replaces
    assert [g.name for g in figure.vertex_groups] == [
        "user_group",
        "junctura_junction_00",
        "junctura_junction_01",
        "junctura_junction_02",
    ]
    assert figure.vertex_groups.active.name == "user_group"
    for k, w in enumerate(dense):
        got, member = vertex_group_weights(figure, f"junctura_junction_{k:02d}")
        np.testing.assert_array_equal(member, w > 0)
        np.testing.assert_allclose(got, w, atol=1e-6)
    # The temporary attributes used for the conversion are gone.
    assert not [
        a.name
        for a in figure.data.attributes
        if a.name.startswith("junctura_junction_")
    ]


def test_vertex_groups_quantised_fallback(io, figure):
    n = len(figure.data.vertices)
    w = np.zeros(n, np.float32)
    w[:500] = np.linspace(0.01, 1.0, 500)
    io._vertex_group_quantised(figure, "junctura_junction_00", w)
    got, member = vertex_group_weights(figure, "junctura_junction_00")
    np.testing.assert_array_equal(member, w > 0)
    assert np.abs(got - w).max() <= 0.5 / 1024 + 1e-7


def test_a_junction_without_weights_above_0_gets_no_vertex_group(io, figure):
    n = len(figure.data.vertices)
    w = np.zeros(n, np.float32)
    w[:10] = 0.5
    names = io.write_vertex_groups(figure, [w, np.zeros(n, np.float32), w])
    assert names == ["junctura_junction_00", "", "junctura_junction_02"]
    assert [g.name for g in figure.vertex_groups] == [
        "junctura_junction_00",
        "junctura_junction_02",
    ]
    # The quantised fallback keeps a weight too small for its 1/1024 steps.
    tiny = np.zeros(n, np.float32)
    tiny[3] = 1e-5
    io._vertex_group_quantised(figure, "junctura_junction_05", tiny)
    got, member = vertex_group_weights(figure, "junctura_junction_05")
    assert member.sum() == 1 and member[3] and got[3] == pytest.approx(1 / 1024)


def test_loops_are_parented_closed_polylines_that_follow_the_transform(
    io, analysis, figure
):
    figure.matrix_world = _transform()
    pts = np.array([[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], np.float32)
    loops = [
        analysis.Loop(
            k,
            pts * (k + 1),
            np.array([0, 0, k], np.float32),
            np.array([0, 0, 1], np.float32),
            1.0 + k,
            10 * k,
        )
        for k in range(2)
    ]
    loops.append(
        analysis.Loop(
            2, pts[:2], np.zeros(3, np.float32), np.array([0, 0, 1], np.float32), 0.0, 0
        )
    )
    names = io.write_loops(figure, loops, 0.01)
    assert names == [
        "Figure.junction_loop_00",
        "Figure.junction_loop_01",
    ]  # fewer than 3 points: none
    coll = bpy.data.collections["Figure junctura"]
    assert coll.name in bpy.context.scene.collection.children
    m = np.array(figure.matrix_world)
    for k, name in enumerate(names):
        ob = bpy.data.objects[name]
        assert (
            ob.type == "CURVE"
            and ob.parent == figure
            and list(ob.users_collection) == [coll]
        )
        assert np.allclose(np.array(ob.matrix_parent_inverse), np.eye(4))
        (spline,) = ob.data.splines
        assert spline.type == "POLY" and spline.use_cyclic_u and len(spline.points) == 4
        assert ob.data.bevel_depth == pytest.approx(0.01)
        world = loop_points_world(ob)
        expected = (pts * (k + 1)) @ m[:3, :3].T + m[:3, 3]
        np.testing.assert_allclose(world, expected, atol=1e-5)
        assert ob["junctura_junction_id"] == k
        assert list(ob["junctura_center"]) == [0, 0, k]
        assert list(ob["junctura_normal"]) == [0, 0, 1]
        assert ob["junctura_radius"] == pytest.approx(1.0 + k)
        assert ob["junctura_vertex_count"] == 10 * k
    # A second write replaces (no ".001"), a rename of the object renames the collection.
    figure.name = "Renamed"
    names = io.write_loops(figure, loops[:1], 0.01)
    assert names == ["Renamed.junction_loop_00"]
    assert [c.name for c in bpy.data.collections] == ["Renamed junctura"]
    assert sorted(c.name for c in bpy.data.curves) == ["Renamed.junction_loop_00"]


def test_clear_removes_exactly_the_outputs(io, analysis, figure):
    me = figure.data
    n = len(me.vertices)
    figure.vertex_groups.new(name="user_group")
    figure.vertex_groups.new(name="junctura_junction_notours")
    me.attributes.new("junctura_other", "FLOAT", "POINT")
    figure["user_prop"] = 1
    other = bpy.data.objects.new("Other", bpy.data.curves.new("Other", "CURVE"))
    bpy.context.scene.collection.objects.link(other)
    other.parent = figure
    for name in ("junctura_shape_radius", "junctura_descriptor"):
        io.write_point_attribute(me, name, np.zeros(n))
    io.write_point_attribute(me, "junctura_junction", np.zeros(n), "INT")
    io.write_color_attribute(me, "junctura_color", np.ones((n, 4)))
    io.write_vertex_groups(figure, [np.ones(n)])
    pts = np.eye(3, dtype=np.float32)
    io.write_loops(figure, [analysis.Loop(0, pts, pts[0], pts[1], 1.0, 3)], 0.01)
    figure["junctura_run"] = {"vertex_count": n}

    found = io.clear(figure)
    assert sorted(found.attributes) == sorted(
        [
            "junctura_shape_radius",
            "junctura_descriptor",
            "junctura_junction",
            "junctura_color",
        ]
    )
    assert found.vertex_groups == ["junctura_junction_00"]
    assert found.loop_objects == ["Figure.junction_loop_00"] and found.has_run
    assert io.find_outputs(figure).is_empty()
    assert [g.name for g in figure.vertex_groups] == [
        "user_group",
        "junctura_junction_notours",
    ]
    assert "junctura_other" in me.attributes and "user_prop" in figure
    assert [o.name for o in bpy.data.objects] == ["Figure", "Other"]
    assert [c.name for c in bpy.data.curves] == ["Other"]
    assert len(bpy.data.collections) == 0
    assert io.clear(figure).is_empty()  # clearing twice is harmless


def test_select_vertices_selects_the_faces_between_them(io, figure):
    me = figure.data
    # Blender 5.0.1 builds this selection layer with the wrong type; it gets repaired.
    assert me.attributes[".select_edge"].data_type in {"INT32_2D", "BOOLEAN"}
    z = positions(me)[:, 2]
    mask = z > 0.5
    io.select_vertices(me, mask)
    sel = np.empty(len(me.vertices), bool)
    me.vertices.foreach_get("select", sel)
    np.testing.assert_array_equal(sel, mask)
    fsel = np.empty(len(me.polygons), bool)
    me.polygons.foreach_get("select", fsel)
    expected = np.array([all(mask[list(p.vertices)]) for p in me.polygons])
    np.testing.assert_array_equal(fsel, expected)
    assert 0 < fsel.sum() < len(fsel)
    a = me.attributes[".select_edge"]
    assert (a.data_type, a.domain) == ("BOOLEAN", "EDGE")
    esel = np.empty(len(me.edges), bool)
    a.data.foreach_get("value", esel)
    ev = np.empty(len(me.edges) * 2, np.int32)
    me.attributes[".edge_verts"].data.foreach_get("value", ev)
    np.testing.assert_array_equal(esel, mask[ev.reshape(-1, 2)].all(1))


def _transform():
    from mathutils import Euler, Matrix, Vector

    return (
        Matrix.Translation(Vector((3.0, -2.0, 1.5)))
        @ Euler((0.4, -0.7, 1.1)).to_matrix().to_4x4()
        @ Matrix.Diagonal((1.5, 0.8, 2.0, 1.0))
    )
