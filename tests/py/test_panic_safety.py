"""No Rust panic crosses into Python as pyo3's PanicException (a BaseException, which an
add-on's ``except Exception`` misses): every binding runs under a guard that raises
``junctura.JuncturaError("internal error: ... (please report it)")`` instead. The test hook
``junctura._force_panic(site)`` panics on the calling thread, inside ``py.detach`` and in a
rayon worker thread. Inputs the pipeline fuzzer found are checked through the binding too."""

import numpy as np
import pytest

import junctura
from test_core_api import icosphere

SITES = ["main", "detach", "rayon"]


@pytest.mark.parametrize("site", SITES)
def test_a_panic_raises_junctura_error_with_its_message(site):
    with pytest.raises(junctura.JuncturaError, match=r"^internal error: forced panic .+ \(please report it\)$"):
        junctura._force_panic(site)


@pytest.mark.parametrize("site", SITES)
def test_except_exception_catches_a_panic(site):
    caught = None
    try:
        junctura._force_panic(site)
    except Exception as e:  # what an operator's execute() does
        caught = e
    assert isinstance(caught, junctura.JuncturaError)
    assert isinstance(caught, ValueError)
    assert type(caught).__name__ != "PanicException"


def test_the_module_works_after_panics():
    for site in SITES * 3:
        with pytest.raises(junctura.JuncturaError):
            junctura._force_panic(site)
    v, t = icosphere(2)
    a = junctura.analyze(v, t)
    assert np.isfinite(a.shape_radius).all()
    token = junctura.CancelToken()
    assert not token.cancelled
    token.cancel()
    assert token.cancelled


def test_an_unknown_site_is_a_parameter_error():
    with pytest.raises(junctura.JuncturaError, match=r"^site = \"nowhere\" is invalid"):
        junctura._force_panic("nowhere")


def test_the_hook_is_private():
    assert "_force_panic" not in {n for n in dir(junctura) if not n.startswith("_")}


def test_a_vertex_near_float32_max_is_refused():
    # obvhs's BVH build panicked on it (found by the fuzzer).
    v, t = icosphere(1)
    v = v.astype(np.float32)
    v[0, 0] = np.finfo(np.float32).max
    with pytest.raises(junctura.JuncturaError, match=r"^vertex 0 has a coordinate beyond ±1e15"):
        junctura.analyze(v, t)


def test_a_huge_junction_count_and_tiny_given_radii_are_answered():
    # A junction_count of 2**62 allocated a cluster per requested junction; a given radius
    # of 1e-6 on a unit mesh asked the skeleton for millions of levels (found by the fuzzer).
    v, t = icosphere(2)
    a = junctura.analyze(v, t)
    b = junctura.extract_junctions(v, t, a.shape_radius, a.descriptor, junction_count=2**62, method="paper")
    assert len(b.junctions) <= len(v)
    tiny = np.full(len(v), 1e-6, np.float32)
    c = junctura.extract_junctions(v, t, tiny, a.descriptor, junction_count=1)
    assert (c.junction_per_vertex < max(len(c.junctions), 1)).all()
