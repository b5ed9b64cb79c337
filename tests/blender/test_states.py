"""The operators on objects as real files hold them: linked from a library, with shape
keys, hidden or excluded, with modifiers that change the vertex count, analysed on a
worker thread and cancelled, saved and reopened in another process, and two objects
analysed one after the other.

Every test builds its meshes from numpy (the figure at a coarse spacing, about 1,000
vertices) and checks real bpy round trips; where an operator refuses, the file must be
exactly as it was.
"""

import hashlib
import json
import subprocess
import sys
import types
from pathlib import Path

import bpy
import junctura_figure
import numpy as np
import pytest
from conftest import MODULE, SITE
from helpers import (
    add_mesh_object,
    outputs_state,
    positions,
    snapshot,
    snapshot_text,
    vertex_group_weights,
)
from mathutils import Euler, Matrix, Vector

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def coarse():
    """The four-limbed figure at spacing 0.2: (vertices, quads)."""
    return junctura_figure.figure_mesh(spacing=0.2)


@pytest.fixture
def figure(empty_file, coarse):
    """The coarse figure as the active mesh object "Figure" in an empty file."""
    v, q = coarse
    return add_mesh_object("Figure", v, q)


def junction_ids(ob):
    ids = np.empty(len(ob.data.vertices), np.int32)
    ob.data.attributes["junctura_junction"].data.foreach_get("value", ids)
    return ids


def assert_consistent(installed, ob):
    """Every junction the run lists owns vertices and can be selected; its vertex group,
    when it has one, is named in the run record and holds only weights above 0; its curve
    carries its id; ids run 0, 1, ... everywhere."""
    run = ob["junctura_run"].to_dict()
    count = len(run["junction_radius"])
    ids = junction_ids(ob)
    assert set(np.unique(ids).tolist()) <= set(range(-1, count))
    sizes = [int((ids == k).sum()) for k in range(count)]
    assert sizes == list(run["junction_vertex_count"])
    assert all(n > 0 for n in sizes), sizes
    groups = list(run["junction_group"])
    assert len(groups) == count
    assert [g for g in groups if g] == sorted(
        g.name for g in ob.vertex_groups if g.name.startswith("junctura_junction_")
    )
    for k, name in enumerate(groups):
        if name:
            assert name == f"junctura_junction_{k:02d}"
            w, member = vertex_group_weights(ob, name)
            assert member.any() and (w[member] > 0).all(), name
    for c in installed.mesh_io.loop_objects(ob):
        k = c["junctura_junction_id"]
        assert 0 <= k < count and c.name == f"{ob.name}.junction_loop_{k:02d}"
        assert c["junctura_vertex_count"] == sizes[k]
    for k in range(count):
        assert bpy.ops.mesh.junctura_select_junction(index=k) == {"FINISHED"}
        bpy.ops.object.mode_set(mode="OBJECT")
        sel = np.empty(len(ob.data.vertices), bool)
        ob.data.vertices.foreach_get("select", sel)
        np.testing.assert_array_equal(sel, ids == k)


def refused(match, op=None, **kw):
    """Run `op` (Analyze by default), expect an error report matching `match` and no
    change to the file."""
    op = op or bpy.ops.mesh.junctura_analyze
    before = snapshot()
    with pytest.raises(RuntimeError, match=match):
        op(**kw)
    assert snapshot() == before


# --------------------------------------------------------------------------- linked data


def test_a_linked_object_is_refused_and_nothing_is_written(installed, figure, tmp_path):
    """An object linked from a library, and a library override whose mesh is still
    linked: every operator that writes says so and changes nothing, here or in the
    library file."""
    library = tmp_path / "library.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(library), copy=True)
    digest = hashlib.sha256(library.read_bytes()).hexdigest()
    bpy.ops.wm.read_homefile(use_empty=True)
    with bpy.data.libraries.load(str(library), link=True) as (_, linked):
        linked.objects = ["Figure"]
    (ob,) = linked.objects
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    assert ob.library is not None
    message = f'the object "Figure" is linked from the library "{library}"'
    for op in (
        bpy.ops.mesh.junctura_analyze,
        bpy.ops.mesh.junctura_extract,
        bpy.ops.mesh.junctura_clear,
        bpy.ops.mesh.junctura_select_junction,
    ):
        refused(message + ".*make it local", op)

    override = ob.override_create(remap_local_usages=True)
    bpy.context.view_layer.objects.active = override
    assert override.library is None and override.data.library is not None
    refused('the mesh "Figure" of "Figure" is linked from the library')
    refused("is linked from the library", bpy.ops.mesh.junctura_clear)
    assert hashlib.sha256(library.read_bytes()).hexdigest() == digest


def test_a_mesh_shared_by_two_objects_is_refused(installed, figure):
    """Linked duplicates share their mesh, so their outputs could not be kept apart."""
    other = bpy.data.objects.new("Twin", figure.data)
    bpy.context.scene.collection.objects.link(other)
    shared = r'is shared by 2 objects \("Figure", "Twin"\).*single-user'
    refused(shared)
    refused(shared, bpy.ops.mesh.junctura_clear)
    bpy.data.objects.remove(other)
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}


# --------------------------------------------------------------------------- shape keys


def add_shape_keys(ob, v):
    ob.shape_key_add(name="Basis")
    fat = ob.shape_key_add(name="Fat", from_mix=False)
    fat.data.foreach_set("co", (v * 1.2).astype(np.float32).ravel())
    fat.value = 0.5
    muted = ob.shape_key_add(name="Muted", from_mix=False)
    muted.data.foreach_set("co", (v * 0.5).astype(np.float32).ravel())
    muted.value = 1.0
    muted.mute = True
    ob.shape_key_add(name="Idle", from_mix=False).value = 0.0


def test_shape_keys_the_analysed_shape_is_the_one_reported(
    installed, core, figure, coarse, capfd
):
    """With modifiers the mix of the shape keys is analysed, without them the basis,
    with Shape Key Lock the active key alone; the run record and the report say which,
    and re-extracting after a key's value changed is refused."""
    v, _ = coarse
    add_shape_keys(figure, v)
    io = installed.mesh_io
    t = io.read_triangles(figure.data)

    def analysed(expected_positions, **kw):
        assert bpy.ops.mesh.junctura_analyze(**kw) == {"FINISHED"}
        p = io.read_mesh(
            figure,
            bpy.context.evaluated_depsgraph_get()
            if kw.get("use_modifiers", True)
            else None,
        ).vertices
        if expected_positions is not None:
            np.testing.assert_allclose(p, expected_positions, atol=1e-5)
        a = core.analyze(p, t)
        radius = np.empty(len(v), np.float32)
        figure.data.attributes["junctura_shape_radius"].data.foreach_get(
            "value", radius
        )
        np.testing.assert_array_equal(radius, a.shape_radius)
        return figure["junctura_run"]["shape"].to_dict(), capfd.readouterr().out

    shape, out = analysed(v * 1.1)
    assert shape == {"kind": "mix", "basis": "Basis", "keys": {"Fat": 0.5}}
    assert 'analysed the mix of its shape keys: "Fat" at 0.50' in out
    figure.data.shape_keys.key_blocks["Fat"].value = 0.8
    refused(
        r'shape keys of "Figure" changed.*"Fat" at 0.50.*"Fat" at 0.80',
        bpy.ops.mesh.junctura_extract,
    )

    shape, out = analysed(v, use_modifiers=False)
    assert shape == {"kind": "basis", "basis": "Basis"}
    assert 'analysed its basis shape "Basis" (Use Modifiers is off' in out

    figure.show_only_shape_key = True
    figure.active_shape_key_index = 1
    shape, out = analysed(v * 1.2)
    assert shape == {"kind": "pinned", "basis": "Basis", "keys": {"Fat": 1.0}}
    assert 'analysed its shape key "Fat" alone' in out

    figure.show_only_shape_key = False
    figure.data.shape_keys.use_relative = False
    figure.data.shape_keys.eval_time = 10.0
    shape, out = analysed(None)
    assert shape == {"kind": "absolute", "basis": "Basis", "eval_time": 10.0}
    assert "analysed its absolute shape keys at evaluation time 10" in out

    figure.data.shape_keys.use_relative = True
    figure.data.shape_keys.key_blocks["Fat"].value = 0.0
    shape, out = analysed(v)
    assert shape == {"kind": "mix", "basis": "Basis", "keys": {}}
    assert "no other shape key has a value" in out
    # A mesh without shape keys says nothing about shapes.
    figure.shape_key_clear()
    shape, out = analysed(v)
    assert shape == {"kind": "mesh"} and "shape" not in out


# --------------------------------------------------------------------------- visibility


def displaced(ob):
    mod = ob.modifiers.new("Displace", "DISPLACE")
    mod.strength = 0.05
    mod.mid_level = 0.0
    return mod


def test_a_hidden_object_is_analysed_with_its_modifiers(installed, core, figure):
    displaced(figure)
    figure.hide_set(True)
    assert not figure.visible_get()
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    arrays = installed.mesh_io.read_mesh(figure, bpy.context.evaluated_depsgraph_get())
    assert np.abs(arrays.vertices - positions(figure.data)).max() > 0.04
    a = core.analyze(arrays.vertices, arrays.triangles)
    np.testing.assert_array_equal(junction_ids(figure), a.junction_per_vertex)
    assert_consistent(installed, figure)


def exclude_collection(ob):
    coll = bpy.data.collections.new("Excluded")
    bpy.context.scene.collection.children.link(coll)
    bpy.context.scene.collection.objects.unlink(ob)
    coll.objects.link(ob)
    bpy.context.view_layer.layer_collection.children["Excluded"].exclude = True


@pytest.mark.parametrize("state", ["disabled_in_viewports", "excluded_collection"])
def test_an_object_blender_does_not_evaluate(installed, core, figure, state):
    """Blender evaluates no modifier of an object disabled in viewports or outside the
    view layer: with modifiers to apply that is an error (not a silent analysis of the
    cage); without, or with Use Modifiers off, the mesh is analysed as it is."""
    mod = displaced(figure)
    if state == "disabled_in_viewports":
        figure.hide_viewport = True
    else:
        exclude_collection(figure)
    a = core.analyze(
        positions(figure.data), installed.mesh_io.read_triangles(figure.data)
    )
    with bpy.context.temp_override(active_object=figure, object=figure):
        refused('Blender does not evaluate "Figure".*its modifiers cannot be applied')
        assert bpy.ops.mesh.junctura_analyze(use_modifiers=False) == {"FINISHED"}
        np.testing.assert_array_equal(junction_ids(figure), a.junction_per_vertex)
        figure.modifiers.remove(mod)
        assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
        np.testing.assert_array_equal(junction_ids(figure), a.junction_per_vertex)
        assert figure["junctura_run"]["mapping"] == "identity"
        if state == "disabled_in_viewports":
            # Edit mode is out of reach: selecting says so and selects nothing.
            refused(
                "cannot enter edit mode",
                bpy.ops.mesh.junctura_select_junction,
                index=0,
            )


# --------------------------------------------------------------------------- modifiers


def offset_figure(name, coarse, modifier):
    """The figure moved to x = 3 in its own space, with a modifier that copies it
    (Mirror across x, Array) or removes vertices (Decimate)."""
    v, q = coarse
    ob = add_mesh_object(name, v + np.array([3.0, 0.0, 0.0], np.float32), q)
    ob.matrix_world = (
        Matrix.Translation(Vector((0.5, -1.0, 0.25)))
        @ Euler((0.2, 0.0, 0.4)).to_matrix().to_4x4()
    )
    mod = ob.modifiers.new(modifier.title(), modifier)
    if modifier == "ARRAY":
        mod.count = 2
        mod.relative_offset_displace = (0.0, 1.5, 0.0)
    elif modifier == "DECIMATE":
        mod.ratio = 0.5
    elif modifier == "SUBSURF":
        mod.levels = 1
        mod.use_limit_surface = False
    return ob


def test_mirror_junctions_only_on_the_mirrored_half_are_left_out(
    installed, core, empty_file, coarse, capfd
):
    """A junction on the Mirror modifier's half owns none of the object's vertices: it is
    left out (not listed with 0 vertices and an empty group), the others are numbered
    0, 1, ... in the core's order, each one can be selected, and the report says how
    many were left out."""
    ob = offset_figure("Half", coarse, "MIRROR")
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    arrays = installed.mesh_io.read_mesh(ob, bpy.context.evaluated_depsgraph_get())
    assert len(arrays.vertices) == 2 * len(ob.data.vertices)
    a = core.analyze(arrays.vertices, arrays.triangles)
    mapped = a.junction_per_vertex[arrays.to_original]
    kept = [j for j in a.junctions if (mapped == j.index).any()]
    left_out = len(a.junctions) - len(kept)
    assert kept and left_out > 0
    # The left-out loops are the ones on the other half (x < 0 in object space).
    assert all(j.loop[:, 0].mean() > 0 for j in kept)
    assert all(
        j.loop[:, 0].mean() < 0
        for j in a.junctions
        if j.index not in {k.index for k in kept}
    )
    run = ob["junctura_run"].to_dict()
    assert run["junctions_left_out"] == left_out
    assert run["junction_radius"] == pytest.approx([j.radius for j in kept])
    renumber = {j.index: k for k, j in enumerate(kept)}
    expected = np.array([renumber.get(int(i), -1) for i in mapped], np.int32)
    np.testing.assert_array_equal(junction_ids(ob), expected)
    for c in installed.mesh_io.loop_objects(ob):
        j = kept[c["junctura_junction_id"]]
        assert c["junctura_radius"] == pytest.approx(j.radius)
    out = capfd.readouterr().out
    assert f"found {len(kept)} junction" in out
    assert f"left out {left_out} junction{'s' if left_out > 1 else ''} with none" in out
    assert_consistent(installed, ob)


@pytest.mark.parametrize("modifier", ["ARRAY", "DECIMATE", "SUBSURF"])
def test_modifiers_that_change_the_vertex_count_give_consistent_outputs(
    installed, empty_file, coarse, modifier
):
    ob = offset_figure("Modified", coarse, modifier)
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    run = ob["junctura_run"].to_dict()
    assert run["mapping"] == "nearest_vertex"
    assert run["analysed_vertex_count"] != len(ob.data.vertices)
    assert run["junction_radius"], "no junction found"
    assert_consistent(installed, ob)


# --------------------------------------------------------------------------- weights


def test_a_junction_without_weighted_vertices_gets_no_vertex_group(
    installed, core, empty_file, capfd
):
    """The core can return a junction whose weights are all 0 (its region one ring of
    vertices wide, every vertex on its border: the paper's method on the five-limbed
    figure at spacing 0.2, threshold 0.9). Such a junction keeps its vertices and its
    loop, gets no vertex group, and the report says so."""
    fig = junctura_figure.four_limbed(head=True)
    v, q = junctura_figure.figure_mesh(fig, spacing=0.2)
    ob = add_mesh_object("Head", v, q)
    kw = {"method": "paper", "threshold_quantile": 0.9}
    assert bpy.ops.mesh.junctura_analyze(**kw) == {"FINISHED"}
    a = core.analyze(
        positions(ob.data), installed.mesh_io.read_triangles(ob.data), **kw
    )
    listed = [j for j in a.junctions if (a.junction_per_vertex == j.index).any()]
    unweighted = [k for k, j in enumerate(listed) if not (j.weights > 0).any()]
    groups = list(ob["junctura_run"]["junction_group"])
    assert [k for k, g in enumerate(groups) if not g] == unweighted
    out = capfd.readouterr().out
    if unweighted:  # so the core gave one here when this test was written
        assert "no vertex group (no vertex with a weight above 0)" in out
        assert f"{unweighted[0]:02d}" in out
    assert_consistent(installed, ob)


# --------------------------------------------------------------------------- cancelling


class _Stub:
    """Records calls: `event_timer_remove(timer)`, `status_text_set(text)`."""

    def __init__(self):
        self.calls = []

    def __getattr__(self, name):
        return lambda *args: self.calls.append((name, *args))


class _Context:
    """bpy.context with a recording window manager and workspace (no event loop here)."""

    def __init__(self):
        self.window_manager = _Stub()
        self.workspace = _Stub()

    def __getattr__(self, name):
        return getattr(bpy.context, name)


def modal_run(installed, ob, cancel, **params):
    """Drive the interface path of Analyze by hand: the worker thread `invoke` starts,
    then `modal` with Esc (if `cancel`) and a timer event once the worker is done.
    Returns (result, reports, context)."""
    analysis, operators = installed.analysis, installed.operators
    cls = operators.MESH_OT_junctura_analyze
    p = dict(analysis.DEFAULTS, use_modifiers=True, **params)
    job = analysis.AnalysisJob(operators.read_for(bpy.context, ob, True), p)
    reports = []
    op = types.SimpleNamespace(
        _job=job,
        _timer="timer",
        _object_name=ob.name,
        _params=p,
        report=lambda kind, text: reports.append((kind, text)),
    )
    op._finish = types.MethodType(cls._finish, op)
    context = _Context()
    operators._RUNNING.add(ob.name)
    job.start()
    try:
        refused("already running")
        if cancel:
            press = types.SimpleNamespace(type="ESC", value="PRESS")
            assert cls.modal(op, context, press) == {"RUNNING_MODAL"}
        job.join(60)
        tick = types.SimpleNamespace(type="TIMER", value="NOTHING")
        result = cls.modal(op, context, tick)
    finally:
        job.join(60)
    return result, reports, context


def test_a_cancelled_run_leaves_the_file_as_it_was(installed, core, figure):
    """Esc during an interactive run: nothing is written (the previous run's outputs
    stay as they were), the error says the run was cancelled, the timer and status
    text are removed and the object can be analysed again."""
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    before, state = snapshot(), outputs_state(figure)
    result, reports, context = modal_run(installed, figure, cancel=True, ray_count=12)
    assert result == {"CANCELLED"}
    assert reports == [({"ERROR"}, "the analysis was cancelled")]
    assert snapshot() == before and outputs_state(figure) == state
    assert ("event_timer_remove", "timer") in context.window_manager.calls
    assert ("status_text_set", None) in context.workspace.calls
    assert not installed.operators._RUNNING

    # Not cancelled, the same path writes what the synchronous run writes.
    result, reports, _ = modal_run(installed, figure, cancel=False, ray_count=12)
    assert result == {"FINISHED"} and reports[0][0] == {"INFO"}
    a = core.analyze(
        positions(figure.data),
        installed.mesh_io.read_triangles(figure.data),
        ray_count=12,
    )
    np.testing.assert_array_equal(junction_ids(figure), a.junction_per_vertex)
    assert figure["junctura_run"]["parameters"]["ray_count"] == 12


# --------------------------------------------------------------------------- files


REOPEN = r"""
import json, sys
sys.path[:0] = [{site!r}, {here!r}]
import bpy, addon_utils
from helpers import outputs_state, snapshot_text
assert addon_utils.enable({module!r}, default_set=True) is not None
bpy.ops.wm.open_mainfile(filepath={blend!r})
ob = bpy.data.objects["Figure"]
state = outputs_state(ob)
bpy.context.view_layer.objects.active = ob
assert bpy.ops.mesh.junctura_clear() == {{"FINISHED"}}
left = sorted(
    [a.name for m in bpy.data.meshes for a in m.attributes if "junctura" in a.name]
    + [g.name for o in bpy.data.objects for g in getattr(o, "vertex_groups", []) if "junctura" in g.name]
    + [k for o in bpy.data.objects for k in o.keys() if "junctura" in k]
    + [d.name for d in list(bpy.data.objects) + list(bpy.data.curves) + list(bpy.data.collections)
       if "junctura" in d.name or "junction_loop" in d.name]
)
print("RESULT " + json.dumps({{"state": repr(state), "left": left, "snapshot": snapshot_text()}}))
"""


def test_a_saved_file_reopened_in_another_process_keeps_every_output(
    installed, figure, tmp_path
):
    """Save after a run; a new Blender process (the same throw-away user folder, the
    extension enabled) finds every output as written, and Clear there removes all of
    them: the file is then the one before the run."""
    figure.vertex_groups.new(name="user_group")
    figure.data.attributes.new("user_attr", "FLOAT", "POINT")
    figure["user_prop"] = 1
    figure.matrix_world = Matrix.Translation(Vector((1.0, 2.0, 3.0)))
    before = snapshot_text()
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    state = outputs_state(figure)
    assert state["groups"] and state["curves"] and len(state["attributes"]) == 4
    blend = tmp_path / "analysed.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    script = REOPEN.format(
        site=str(SITE), here=str(HERE), module=MODULE, blend=str(blend)
    )
    done = subprocess.run(
        [sys.executable, "-c", script],
        check=False,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    (line,) = [s for s in done.stdout.splitlines() if s.startswith("RESULT ")]
    found = json.loads(line.removeprefix("RESULT "))
    assert found["state"] == repr(state)
    assert found["left"] == []
    assert found["snapshot"] == before


def test_two_objects_in_a_row_keep_their_outputs_apart(installed, empty_file, coarse):
    """Analysing a second object changes nothing of the first's; clearing one leaves
    the other's outputs as they were."""
    v, q = coarse
    a = add_mesh_object("Alpha", v, q)
    b_fig = junctura_figure.four_limbed(head=True)
    bv, bq = junctura_figure.figure_mesh(b_fig, spacing=0.2)
    b = add_mesh_object("Beta", bv, bq, active=False)
    b.matrix_world = Matrix.Translation(Vector((4.0, 0.0, 0.0)))
    empty = snapshot()
    bpy.context.view_layer.objects.active = a
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    alpha = outputs_state(a)
    bpy.context.view_layer.objects.active = b
    assert bpy.ops.mesh.junctura_analyze() == {"FINISHED"}
    beta = outputs_state(b)
    assert outputs_state(a) == alpha
    assert all(c.startswith("Beta.") for c in beta["curves"])
    assert {v[1][0] for v in beta["curves"].values()} == {"Beta junctura"}
    assert {v[1][0] for v in alpha["curves"].values()} == {"Alpha junctura"}
    assert bpy.ops.mesh.junctura_clear() == {"FINISHED"}
    assert outputs_state(a) == alpha
    assert installed.mesh_io.find_outputs(b).is_empty()
    bpy.context.view_layer.objects.active = a
    assert bpy.ops.mesh.junctura_clear() == {"FINISHED"}
    assert snapshot() == empty


# --------------------------------------------------------------------------- messages


def test_object_types_are_named_with_their_article(installed):
    noun = installed.operators.type_noun
    for item in bpy.types.Object.bl_rna.properties["type"].enum_items:
        if item.identifier == "MESH":
            continue
        article, word = noun(item.identifier).split()[:2]
        assert article == ("an" if word[0].lower() in "aeiou" else "a"), item.identifier
    assert noun("EMPTY") == "an empty" and noun("ARMATURE") == "an armature"


@pytest.mark.parametrize(
    "kind, text",
    [("EMPTY", "an empty"), ("ARMATURE", "an armature"), ("LIGHT", "a light")],
)
def test_a_non_mesh_object_is_refused_in_words(installed, empty_file, kind, text):
    data = {
        "EMPTY": None,
        "ARMATURE": lambda: bpy.data.armatures.new("Data"),
        "LIGHT": lambda: bpy.data.lights.new("Data", "POINT"),
    }[kind]
    ob = bpy.data.objects.new("Thing", data() if data else None)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    refused(f'the active object "Thing" is {text}, not a mesh')


def test_clear_counts_its_outputs_in_words(installed, figure, capfd):
    assert bpy.ops.mesh.junctura_clear() == {"FINISHED"}
    assert '"Figure" has no Junctura outputs to remove' in capfd.readouterr().out
    bpy.ops.mesh.junctura_analyze()
    found = installed.mesh_io.find_outputs(figure)
    n = len(found.attributes) + len(found.vertex_groups) + len(found.loop_objects) + 1
    capfd.readouterr()
    assert bpy.ops.mesh.junctura_clear() == {"FINISHED"}
    assert f'removed {n} Junctura outputs from "Figure"' in capfd.readouterr().out
