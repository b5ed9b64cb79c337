"""The sidebar panel: poll, and draw() against a recording stand-in layout."""

from types import SimpleNamespace

import bpy
import numpy as np
from helpers import Recorder, add_mesh_object


def draw(installed):
    rec = Recorder()
    panel = installed.panel.VIEW3D_PT_junctura
    panel.draw(
        SimpleNamespace(
            layout=rec, draw_junctions=panel.draw_junctions, draw_rig=panel.draw_rig
        ),
        bpy.context,
    )
    return rec


def labels(rec):
    return [
        kw.get("text", args[0] if args else None) for args, kw in rec.calls("label")
    ]


def test_poll_wants_a_mesh_object(installed, figure):
    panel = installed.panel.VIEW3D_PT_junctura
    assert panel.poll(bpy.context)
    cu = bpy.data.objects.new("Curve", bpy.data.curves.new("Curve", "CURVE"))
    bpy.context.scene.collection.objects.link(cu)
    bpy.context.view_layer.objects.active = cu
    assert not panel.poll(bpy.context)
    bpy.context.view_layer.objects.active = None
    assert not panel.poll(bpy.context)


def test_draw_before_a_run_shows_parameters_and_buttons(installed, figure):
    settings = bpy.context.scene.junctura
    settings.ray_count = 44
    settings.descriptor = "saliency"
    rec = draw(installed)
    drawn = [args[1] for args, _ in rec.calls("prop")]
    for name in (
        "ray_count",
        "cone_angle",
        "aggregate",
        "k_neighbors",
        "descriptor",
        "threshold_quantile",
        "junction_count",
        "method",
        "use_modifiers",
        "denoise",
        "live_update",
        "root_part",
        "bind",
    ):
        assert name in drawn, name
    assert all(args[0] == settings for args, _ in rec.calls("prop"))
    ops = {p.idname: p for p in rec.operators()}
    assert set(ops) == {
        "mesh.junctura_analyze",
        "mesh.junctura_clear",
        "object.junctura_build_rig",
        "object.junctura_fit_metarig",
    }
    kinds = [p.values["kind"] for p in rec.operators() if p.idname == "object.junctura_fit_metarig"]
    assert kinds == ["HUMAN", "QUADRUPED"]
    settings.root_part = 2
    rig = [p for p in draw(installed).operators() if p.idname == "object.junctura_build_rig"]
    assert rig[0].values == {"root_part": 2, "bind": True}
    analyze = ops["mesh.junctura_analyze"].values
    assert analyze["ray_count"] == 44 and analyze["descriptor"] == "saliency"
    assert analyze == installed.properties.parameters(settings)
    assert "Not analysed yet" in labels(rec)


def test_draw_after_a_run_lists_the_junctions(installed, figure):
    bpy.ops.mesh.junctura_analyze()
    run = figure["junctura_run"]
    radius, counts = list(run["junction_radius"]), list(run["junction_vertex_count"])
    assert len(radius) >= 1
    ids = np.empty(len(figure.data.vertices), np.int32)
    figure.data.attributes["junctura_junction"].data.foreach_get("value", ids)
    assert counts == [int((ids == k).sum()) for k in range(len(radius))]
    rec = draw(installed)
    select = [p for p in rec.operators() if p.idname == "mesh.junctura_select_junction"]
    assert [p.values["index"] for p in select] == list(range(len(radius)))
    texts = labels(rec)
    for r, n in zip(radius, counts, strict=True):
        assert f"{r:.4g}" in texts and str(n) in texts
    assert "Not analysed yet" not in texts
    # With live update off, a Re-extract button carries the panel's threshold.
    bpy.context.scene.junctura.live_update = False
    bpy.context.scene.junctura.threshold_quantile = 0.65
    extract = [
        p for p in draw(installed).operators() if p.idname == "mesh.junctura_extract"
    ]
    assert (
        len(extract) == 1 and abs(extract[0].values["threshold_quantile"] - 0.65) < 1e-6
    )


def test_draw_when_no_junction_was_found(installed, empty_file):
    ob = add_mesh_object("Plain", np.eye(3), np.array([[0, 1, 2]]))
    ob["junctura_run"] = {"junction_radius": [], "junction_vertex_count": []}
    assert "No junction found" in labels(draw(installed))
