"""The Python API of the core: dtypes, shapes, defaults, errors."""

import inspect
import threading
import time

import numpy as np
import pytest

import junctura


def icosphere(subdivisions=3, radius=1.0):
    t = (1 + 5**0.5) / 2
    v = np.array(
        [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
         [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], float)
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    verts = [p / np.linalg.norm(p) for p in v]
    for _ in range(subdivisions):
        cache, nf = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                p = verts[a] + verts[b]
                verts.append(p / np.linalg.norm(p))
                cache[key] = len(verts) - 1
            return cache[key]

        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        f = nf
    return np.array(verts) * radius, np.array(f, np.int64)


@pytest.fixture(scope="module")
def sphere():
    return icosphere(4, 2.0)


def test_shape_radius_on_a_sphere_is_three_quarters_r(sphere):
    v, t = sphere
    f = junctura.shape_radius(v.astype(np.float32), t.astype(np.uint32))
    assert f.dtype == np.float32 and f.shape == (len(v),)
    assert abs(np.median(f) - 0.75 * 2.0) < 0.02 * 1.5


@pytest.mark.parametrize("vdtype", [np.float32, np.float64])
@pytest.mark.parametrize("tdtype", [np.int8, np.uint16, np.int32, np.uint32, np.int64, np.uint64])
def test_any_float_and_integer_dtype_give_the_same_result(sphere, vdtype, tdtype):
    v, t = icosphere(1)
    ref = junctura.shape_radius(v.astype(np.float32), t.astype(np.uint32))
    got = junctura.shape_radius(v.astype(vdtype), t.astype(tdtype))
    np.testing.assert_array_equal(ref, got)


def test_non_contiguous_input_is_accepted():
    v, t = icosphere(2)
    vf = np.asfortranarray(v)
    tt = np.ascontiguousarray(t[:, ::-1])[:, ::-1]  # a strided view with the original order
    assert not tt.flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(junctura.shape_radius(v, t), junctura.shape_radius(vf, tt))


def test_a_ray_seed_casts_other_rays_for_the_same_radius(sphere):
    v, t = sphere
    base = junctura.shape_radius(v, t)
    np.testing.assert_array_equal(junctura.shape_radius(v, t, ray_seed=0), base)
    other = junctura.shape_radius(v, t, ray_seed=5)
    np.testing.assert_array_equal(junctura.shape_radius(v, t, ray_seed=5), other)
    assert np.mean(other != base) > 0.5
    assert abs(np.median(other) - np.median(base)) < 0.01 * np.median(base)
    a, b = junctura.analyze(v, t), junctura.analyze(v, t, ray_seed=5)
    np.testing.assert_array_equal(b.shape_radius, other)
    np.testing.assert_array_equal(a.shape_radius, base)


def test_descriptor_shapes_and_constant_radius():
    v, _ = icosphere(3)
    d = junctura.junction_descriptor(v, np.ones(len(v)), k_neighbors=10)
    assert d.dtype == np.float32 and d.shape == (len(v),)
    assert np.all(d == 0.0)
    # A step in f gives a positive descriptor only near the step.
    f = np.where(v[:, 2] > 0, 2.0, 1.0)
    d = junctura.junction_descriptor(v, f)
    near = np.abs(v[:, 2]) < 0.1
    assert d[near].mean() > 0.2 and d[np.abs(v[:, 2]) > 0.5].max() == 0.0


def test_defaults_match_the_documented_api():
    # Defaults are part of the interface; the bpy properties must agree.
    sig = inspect.signature(junctura.shape_radius)
    assert sig.parameters["ray_count"].default == 30
    assert sig.parameters["cone_angle"].default == 120.0
    assert sig.parameters["aggregate"].default == "median"
    assert sig.parameters["ray_seed"].default == 0
    assert all(
        sig.parameters[p].kind is inspect.Parameter.KEYWORD_ONLY
        for p in ("ray_count", "cone_angle", "aggregate", "ray_seed")
    )
    assert inspect.signature(junctura.junction_descriptor).parameters["k_neighbors"].default == 20


def test_error_is_a_value_error():
    assert issubclass(junctura.JuncturaError, ValueError)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda v, t: (np.where(np.arange(len(v))[:, None] == 5, np.nan, v), t), "vertex 5 has a non-finite coordinate"),
        (lambda v, t: (v, np.where(np.arange(len(t))[:, None] == 7, len(v), t)), "face 7 references vertex"),
        (lambda v, t: (v, np.where(np.arange(len(t))[:, None] == 2, -1, t)), "face 2 references vertex -1"),
        (lambda v, t: (v[:, :2], t), "vertices has shape (42, 2) but (N, 3) was expected"),
        (lambda v, t: (v, t[:, :2]), "triangles has shape (80, 2) but (M, 3) was expected"),
        (lambda v, t: (v, t.ravel()), "triangles has shape (240,)"),
        (lambda v, t: (np.zeros((0, 3)), np.zeros((0, 3), int)), "vertices is empty"),
        (lambda v, t: (v, np.zeros((0, 3), int)), "triangles is empty"),
        (lambda v, t: (np.zeros((3, 3)), np.array([[0, 1, 2]])), "all 1 triangles are degenerate"),
        (lambda v, t: (v, t.astype(np.float64)), "integer vertex indices"),
        (lambda v, t: (v.astype(str), t), "float32 or float64 coordinates"),
        (lambda v, t: (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([[0, 1, 2]])), "encloses no volume"),
    ],
)
def test_bad_input_raises_juncturaerror_with_a_clear_message(make, message):
    v, t = icosphere(1)
    bad_v, bad_t = make(v, t)
    with pytest.raises(junctura.JuncturaError) as e:
        junctura.shape_radius(bad_v, bad_t)
    assert message in str(e.value)


@pytest.mark.parametrize(
    "kwargs, name",
    [({"ray_count": 0}, "ray_count"), ({"ray_count": -3}, "ray_count"), ({"cone_angle": 0.0}, "cone_angle"),
     ({"cone_angle": 200.0}, "cone_angle"), ({"aggregate": "mode"}, "aggregate"), ({"ray_seed": -1}, "ray_seed"),
     ({"ray_seed": 2**32}, "ray_seed")],
)
def test_bad_parameters_name_the_parameter(kwargs, name):
    v, t = icosphere(1)
    with pytest.raises(junctura.JuncturaError, match=f"^{name} = "):
        junctura.shape_radius(v, t, **kwargs)


def test_descriptor_errors():
    v, _ = icosphere(1)
    with pytest.raises(junctura.JuncturaError, match=r"shape_radius has shape \(41,\) but \(42,\)"):
        junctura.junction_descriptor(v, np.ones(41))
    with pytest.raises(junctura.JuncturaError, match="k_neighbors = 0"):
        junctura.junction_descriptor(v, np.ones(42), k_neighbors=0)
    with pytest.raises(junctura.JuncturaError, match="finite"):
        junctura.junction_descriptor(v, np.full(42, np.inf))


def test_read_mesh_round_trip(tmp_path):
    v, t = icosphere(1)
    p = tmp_path / "s.off"
    p.write_text("OFF\n%d %d 0\n" % (len(v), len(t)) + "".join("%r %r %r\n" % tuple(map(float, np.float32(x))) for x in v)
                 + "".join("3 %d %d %d\n" % tuple(f) for f in t))
    rv, rt = junctura.read_mesh(p)
    assert rv.dtype == np.float32 and rt.dtype == np.uint32 and rv.shape == (42, 3) and rt.shape == (80, 3)
    np.testing.assert_array_equal(rv, v.astype(np.float32))
    np.testing.assert_array_equal(rt, t)
    with pytest.raises(junctura.JuncturaError, match="cannot read"):
        junctura.read_mesh(tmp_path / "missing.off")


def test_diagnostics_report_flipped_and_open_meshes():
    v, t = icosphere(2)
    d = junctura.mesh_diagnostics(v, t[:, ::-1])
    assert d["flipped_components"] == 1 and d["boundary_edges"] == 0 and d["components"] == 1
    d = junctura.mesh_diagnostics(v, t[1:])
    assert d["boundary_edges"] == 3
    # The shape radius of the inside-out sphere equals the outward one.
    np.testing.assert_allclose(junctura.shape_radius(v, t[:, ::-1]), junctura.shape_radius(v, t), rtol=1e-5)


def test_gil_is_released_during_the_computation():
    v, t = icosphere(5)
    ticks = 0
    done = threading.Event()

    def tick():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0.001)

    th = threading.Thread(target=tick)
    th.start()
    t0 = time.perf_counter()
    junctura.shape_radius(v, t, ray_count=60)
    elapsed = time.perf_counter() - t0
    done.set()
    th.join()
    # With the GIL held the ticker could not run at all during the call.
    assert ticks > 0.2 * elapsed / 0.001 * 0.1, (ticks, elapsed)
