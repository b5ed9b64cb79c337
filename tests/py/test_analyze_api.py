"""junctura.analyze / extract_junctions: types, names, defaults, progress, cancel."""

import inspect
import threading

import numpy as np
import pytest

import junctura
from test_core_api import icosphere




def capsule_figure():
    """A solid of revolution with a thick body and a thin limb (closed, outward)."""
    zs = np.linspace(-1.0, 3.5, 181)
    body = np.sqrt(np.clip(1.0 - zs**2, 0, None))
    limb = np.where(zs < 3.2, 0.3, np.sqrt(np.clip(0.09 - (zs - 3.2) ** 2, 0, None)))
    limb = np.where(zs < -0.5, 0, limb)
    r = np.maximum(body, limb)
    r[0] = r[-1] = 0.0
    seg = 40
    a = np.linspace(0, 2 * np.pi, seg, endpoint=False)
    inner = [(z, rr) for z, rr in zip(zs[1:-1], r[1:-1])]
    v = [[0, 0, zs[0]]] + [[rr * np.cos(t), rr * np.sin(t), z] for z, rr in inner for t in a] + [[0, 0, zs[-1]]]
    n_r = len(inner)
    idx = lambda ring, s: 1 + ring * seg + s % seg  # noqa: E731
    f = []
    north = len(v) - 1
    for s in range(seg):
        f.append([0, idx(0, s + 1), idx(0, s)])
        f.append([north, idx(n_r - 1, s), idx(n_r - 1, s + 1)])
    for ring in range(n_r - 1):
        for s in range(seg):
            f.append([idx(ring, s), idx(ring, s + 1), idx(ring + 1, s + 1)])
            f.append([idx(ring, s), idx(ring + 1, s + 1), idx(ring + 1, s)])
    return np.array(v, np.float64), np.array(f, np.int64)


@pytest.fixture(scope="module")
def limb():
    return capsule_figure()


@pytest.fixture(scope="module")
def result(limb):
    v, t = limb
    return junctura.analyze(v, t)


def test_analysis_attributes_have_the_documented_types(limb, result):
    v, _ = limb
    a = result
    n = len(v)
    assert a.shape_radius.dtype == np.float32 and a.shape_radius.shape == (n,)
    assert a.descriptor.dtype == np.float32 and a.descriptor.shape == (n,)
    assert a.junction_per_vertex.dtype == np.int32 and a.junction_per_vertex.shape == (n,)
    assert isinstance(a.junctions, list) and len(a.junctions) >= 1
    for i, j in enumerate(a.junctions):
        assert j.index == i
        assert j.center.dtype == np.float32 and j.center.shape == (3,)
        assert j.normal.dtype == np.float32 and j.normal.shape == (3,)
        assert isinstance(j.radius, float) and j.radius > 0
        assert j.loop.dtype == np.float32 and j.loop.ndim == 2 and j.loop.shape[1] == 3 and len(j.loop) >= 3
        assert not np.array_equal(j.loop[0], j.loop[-1])  # first point not repeated
        assert j.vertices.dtype == np.uint32 and j.weights.dtype == np.float32
        assert j.vertices.shape == j.weights.shape
        assert np.all(np.diff(j.vertices.astype(np.int64)) > 0)
        assert np.all((j.weights >= 0) & (j.weights <= 1))
    labels = set(np.unique(a.junction_per_vertex)) - {-1}
    assert labels <= set(range(len(a.junctions)))
    d = a.diagnostics
    assert d["vertex_count"] == n and d["filled_vertices"] == 0 and d["flipped_components"] == 0
    t = d["timings"]
    assert set(t) >= {"bvh", "neighbour_graph", "shape_radius", "descriptor", "junctions"}
    # The neighbour graph is built during the BVH build, inside that stage's wall time.
    assert 0 < t["neighbour_graph"] <= t["bvh"]


def test_the_limb_junction_is_at_the_joint(result):
    # The limb (radius 0.3) leaves the unit sphere at z = sqrt(1 - 0.09) = 0.954.
    j = min(result.junctions, key=lambda j: abs(j.center[2] - 0.954))
    assert abs(j.center[2] - 0.954) < 0.3, j.center
    assert np.hypot(j.center[0], j.center[1]) < 0.05
    assert abs(abs(j.normal[2]) - 1) < 0.05, j.normal
    assert j.normal[2] > 0  # from the body toward the limb
    assert 0.2 < j.radius < 0.45


def test_extract_junctions_reproduces_analyze(limb, result):
    v, t = limb
    b = junctura.extract_junctions(v, t, result.shape_radius, result.descriptor)
    assert len(b.junctions) == len(result.junctions)
    for x, y in zip(result.junctions, b.junctions):
        np.testing.assert_array_equal(x.loop, y.loop)
        np.testing.assert_array_equal(x.vertices, y.vertices)
        np.testing.assert_array_equal(x.weights, y.weights)
    np.testing.assert_array_equal(b.junction_per_vertex, result.junction_per_vertex)


def test_defaults_and_names():
    sig = inspect.signature(junctura.analyze)
    expected = {
        "ray_count": 30, "cone_angle": 120.0, "aggregate": "median", "k_neighbors": 20,
        "threshold_quantile": 0.5, "junction_count": None, "descriptor": "junction",
        "method": "junctura", "ray_seed": 0, "progress": None, "cancel": None,
    }
    for name, value in expected.items():
        assert sig.parameters[name].default == value, name
        assert sig.parameters[name].kind is inspect.Parameter.KEYWORD_ONLY
    sig = inspect.signature(junctura.extract_junctions)
    assert list(sig.parameters)[:4] == ["vertices", "triangles", "shape_radius", "descriptor"]
    assert sig.parameters["threshold_quantile"].default == 0.5
    assert sig.parameters["junction_count"].default is None


@pytest.mark.parametrize("descriptor", ["junction", "shape_radius", "mean_curvature", "saliency", "random"])
@pytest.mark.parametrize("method", ["junctura", "paper"])
def test_every_descriptor_and_method_runs(limb, descriptor, method):
    v, t = limb
    a = junctura.analyze(v, t, descriptor=descriptor, method=method, ray_count=8)
    assert a.descriptor.shape == (len(v),)
    if descriptor == "random":
        assert 0 <= a.descriptor.min() and a.descriptor.max() < 1
        again = junctura.analyze(v, t, descriptor=descriptor, method=method, ray_count=8)
        np.testing.assert_array_equal(a.descriptor, again.descriptor)  # seeded


def test_junction_count_gives_exactly_k(limb):
    v, t = limb
    for k in (1, 2):
        assert len(junctura.analyze(v, t, junction_count=k).junctions) == k


@pytest.mark.parametrize(
    "kwargs, name",
    [({"threshold_quantile": 1.0}, "threshold_quantile"), ({"threshold_quantile": -0.1}, "threshold_quantile"),
     ({"junction_count": 0}, "junction_count"), ({"descriptor": "curvy"}, "descriptor"), ({"method": "magic"}, "method"),
     ({"k_neighbors": 0}, "k_neighbors"), ({"progress": 3}, "progress")],
)
def test_bad_parameters(kwargs, name):
    v, t = icosphere(1)
    with pytest.raises(junctura.JuncturaError, match=f"^{name} = "):
        junctura.analyze(v, t, **kwargs)


def test_progress_is_reported_in_order(limb):
    v, t = limb
    seen = []
    junctura.analyze(v, t, progress=lambda f, stage: seen.append((f, stage)))
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[0] == 0.0 and fractions[-1] == 1.0
    assert {"shape_radius", "descriptor", "junctions"} <= {s for _, s in seen}


def test_cancel_from_another_thread_stops_the_run():
    v, t = icosphere(6)  # 40k vertices, many progress blocks
    token = junctura.CancelToken()
    calls = []

    def progress(f, stage):
        calls.append(f)
        if len(calls) == 2:
            threading.Thread(target=token.cancel).start()

    with pytest.raises(junctura.JuncturaError, match="cancelled"):
        junctura.analyze(v, t, progress=progress, cancel=token)
    assert token.cancelled


def test_an_exception_in_progress_is_reraised(limb):
    v, t = limb

    class Boom(Exception):
        pass

    def progress(f, stage):
        raise Boom("stop")

    with pytest.raises(Boom):
        junctura.analyze(v, t, progress=progress)


def test_extract_errors(limb, result):
    v, t = limb
    with pytest.raises(junctura.JuncturaError, match="descriptor has shape"):
        junctura.extract_junctions(v, t, result.shape_radius, result.descriptor[:-1])
    with pytest.raises(junctura.JuncturaError, match="shape_radius"):
        junctura.extract_junctions(v, t, np.zeros(len(v)), result.descriptor)


def test_a_noisy_mesh_is_smoothed_first_unless_asked_not_to():
    v, t = capsule_figure()
    clean = junctura.analyze(v, t)
    assert clean.diagnostics["denoise_passes"] == 0
    assert clean.diagnostics["roughness"] < 0.03
    rng = np.random.default_rng(5)
    # Noise of about one edge (the capsule's rings are 0.025 apart), in every direction.
    noisy = v + rng.normal(0.0, 0.025, v.shape)
    a = junctura.analyze(noisy, t)
    assert a.diagnostics["denoise_passes"] > 0 and a.diagnostics["roughness"] > 0.03
    assert a.diagnostics["concave_share"] > 0.4  # bumps fold both ways: noise
    # The smoothing moved the vertices by about the noise (sigma 0.025 in each of 3 axes).
    assert 0.3 < a.diagnostics["noise_removed"] * np.ptp(v, axis=0).dot(np.ptp(v, axis=0)) ** 0.5 / (0.025 * 3**0.5) < 1.5
    assert clean.diagnostics["noise_removed"] == 0.0
    assert "denoise" in a.diagnostics["timings"]
    # The limb's junction is still found where it meets the body.
    assert any(abs(j.center[2] - 0.954) < 0.3 and np.hypot(j.center[0], j.center[1]) < 0.1 for j in a.junctions)
    # Re-extraction from analyze's fields smooths the same way and gives the same loops.
    b = junctura.extract_junctions(noisy, t, a.shape_radius, a.descriptor)
    assert b.diagnostics["denoise_passes"] == a.diagnostics["denoise_passes"]
    assert b.diagnostics["noise_removed"] == a.diagnostics["noise_removed"]
    assert {"denoise", "junctions"} <= set(b.diagnostics["timings"])
    assert len(b.junctions) == len(a.junctions)
    for x, y in zip(a.junctions, b.junctions):
        np.testing.assert_array_equal(x.loop, y.loop)
    off = junctura.analyze(noisy, t, denoise=False)
    assert off.diagnostics["denoise_passes"] == 0
    paper = junctura.analyze(noisy, t, method="paper")
    assert paper.diagnostics["denoise_passes"] == 0  # the paper's method is kept as written


def test_arrays_changed_in_place_are_a_new_mesh():
    """The surface kept between calls (for the threshold slider) is only reused for the same
    vertices and triangles: arrays mirrored in place after `analyze` give the mirrored
    junction, and the same arrays again give the same loops."""
    v, t = capsule_figure()
    a = junctura.analyze(v, t)
    again = junctura.extract_junctions(v, t, a.shape_radius, a.descriptor)
    assert [j.loop.tolist() for j in again.junctions] == [j.loop.tolist() for j in a.junctions]
    limb = [j for j in a.junctions if abs(j.center[2] - 0.954) < 0.3]
    assert limb, [j.center for j in a.junctions]
    v[:, 2] *= -1.0
    t[:, [1, 2]] = t[:, [2, 1]].copy()
    b = junctura.extract_junctions(v, t, a.shape_radius, a.descriptor)
    assert b.junctions and all(j.center[2] < 0 for j in b.junctions if abs(j.center[2]) > 0.5)
    assert any(abs(j.center[2] + 0.954) < 0.3 for j in b.junctions), [j.center for j in b.junctions]
    # Every loop lies on the mirrored surface: below the body's middle where the limb is.
    assert all(j.loop[:, 2].max() < 0 for j in b.junctions if j.center[2] < -0.5)


def test_a_kept_surface_gives_what_a_new_one_gives():
    """analyze on a kept surface (its prepared mesh and BVH made by an earlier call) gives
    the bits a newly made one gives."""
    v, t = capsule_figure()
    other_v, other_t = icosphere(2)
    junctura.analyze(other_v, other_t)  # keeps another mesh: the next call makes its own
    fresh = junctura.analyze(v, t, ray_seed=1, ray_count=24)
    junctura.analyze(v, t)  # the same arrays: kept, BVH included
    kept = junctura.analyze(v, t, ray_seed=1, ray_count=24)
    np.testing.assert_array_equal(kept.shape_radius, fresh.shape_radius)
    np.testing.assert_array_equal(kept.descriptor, fresh.descriptor)
    assert [j.loop.tolist() for j in kept.junctions] == [j.loop.tolist() for j in fresh.junctions]
