"""The bpy properties carry the Python API's names and defaults, and every enum value
is one the core accepts."""

import inspect
import re

import bpy
import numpy as np
import pytest
from conftest import ROOT

API = (
    "ray_count",
    "cone_angle",
    "aggregate",
    "k_neighbors",
    "threshold_quantile",
    "junction_count",
    "descriptor",
    "method",
    "denoise",
)


def api_defaults(fn):
    return {
        name: p.default
        for name, p in inspect.signature(fn).parameters.items()
        if p.kind is inspect.Parameter.KEYWORD_ONLY
    }


def as_api(name, value):
    return None if name == "junction_count" and value == 0 else value


def test_defaults_equal_the_core_defaults(installed, core):
    analyze = api_defaults(core.analyze)
    for name in API:
        assert as_api(name, installed.analysis.DEFAULTS[name]) == analyze[name], name
    extract = api_defaults(core.extract_junctions)
    for name in ("threshold_quantile", "junction_count", "method", "denoise"):
        assert as_api(name, installed.analysis.DEFAULTS[name]) == extract[name], name


@pytest.mark.parametrize("source", ["operator", "scene"])
def test_bpy_properties_have_the_api_names_and_defaults(
    installed, core, empty_file, source
):
    if source == "operator":
        props = bpy.ops.mesh.junctura_analyze.get_rna_type().properties
    else:
        props = bpy.context.scene.junctura.bl_rna.properties
    analyze = api_defaults(core.analyze)
    for name in API:
        assert name in props, name
        assert as_api(name, props[name].default) == analyze[name], name
    assert props["use_modifiers"].default is True
    extract = bpy.ops.mesh.junctura_extract.get_rna_type().properties
    for name in ("threshold_quantile", "junction_count", "method"):
        assert as_api(name, extract[name].default) == analyze[name]


def test_every_enum_value_is_accepted_by_the_core(installed, core, figure_arrays):
    v, q, _ = figure_arrays
    import junctura_figure

    t = junctura_figure.triangulate(q)
    props = bpy.ops.mesh.junctura_analyze.get_rna_type().properties
    for name in ("aggregate", "descriptor", "method"):
        ids = [item.identifier for item in props[name].enum_items]
        assert props[name].default in ids
        for value in ids:
            a = core.analyze(v, t, **{name: value})
            assert (
                a.descriptor.shape == (len(v),) and np.isfinite(a.descriptor).all()
            ), (name, value)


def test_enum_values_match_the_type_stub_where_it_lists_them(installed):
    stub = ROOT / "python" / "junctura" / "_native.pyi"
    if not stub.is_file():
        pytest.skip("no python/junctura/_native.pyi in this checkout")
    text = stub.read_text()
    props = bpy.ops.mesh.junctura_analyze.get_rna_type().properties
    for name in ("aggregate", "descriptor", "method"):
        found = re.findall(rf"\b{name}: Literal\[([^\]]*)\]", text)
        ids = {item.identifier for item in props[name].enum_items}
        for literal in found:
            assert set(re.findall(r'"([^"]+)"', literal)) == ids, name
