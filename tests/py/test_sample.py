"""sample="auto" | "all" | "sparse": rays from a subset of the vertices on dense meshes."""

import numpy as np
import pytest

import junctura


def dense_capsule(rings=721, seg=120):
    """A thick body (unit sphere) with a thin limb (radius 0.3) up +z, as one closed solid
    of revolution: rings x seg + 2 vertices (86,522 by default)."""
    zs = np.linspace(-1.0, 3.5, rings + 2)
    body = np.sqrt(np.clip(1.0 - zs**2, 0, None))
    limb = np.where(zs < 3.2, 0.3, np.sqrt(np.clip(0.09 - (zs - 3.2) ** 2, 0, None)))
    limb = np.where(zs < -0.5, 0, limb)
    r = np.maximum(body, limb)
    z, rr = zs[1:-1], r[1:-1]
    a = np.linspace(0, 2 * np.pi, seg, endpoint=False)
    ring_v = np.stack([rr[:, None] * np.cos(a), rr[:, None] * np.sin(a), np.broadcast_to(z[:, None], (rings, seg))], -1)
    v = np.vstack([[0, 0, zs[0]], ring_v.reshape(-1, 3), [0, 0, zs[-1]]]).astype(np.float32)
    idx = 1 + np.arange(rings * seg).reshape(rings, seg)
    nxt = np.roll(idx, -1, axis=1)
    quads = np.concatenate([
        np.stack([idx[:-1], nxt[:-1], nxt[1:]], -1).reshape(-1, 3),
        np.stack([idx[:-1], nxt[1:], idx[1:]], -1).reshape(-1, 3),
    ])
    south = np.stack([np.zeros(seg, np.int64), nxt[0], idx[0]], -1)
    north = np.stack([np.full(seg, len(v) - 1), idx[-1], nxt[-1]], -1)
    return v, np.concatenate([south, quads, north]).astype(np.uint32)


@pytest.fixture(scope="module")
def runs():
    v, t = dense_capsule()
    return v, t, {s: junctura.analyze(v, t, sample=s) for s in ("auto", "all", "sparse")}


def test_bad_sample_is_a_clear_error():
    v, t = dense_capsule(rings=40, seg=12)
    for call in (junctura.analyze, junctura.shape_radius):
        with pytest.raises(junctura.JuncturaError, match="sample"):
            call(v, t, sample="some")


def test_auto_casts_from_a_subset_above_its_size(runs):
    v, _, r = runs
    n = len(v)
    assert n > 50_000
    assert r["all"].diagnostics["sampled_vertices"] == n
    assert r["all"].diagnostics["rays_cast"] == 30 * n
    cast = r["auto"].diagnostics["sampled_vertices"]
    assert 0 < cast < n // 3, cast
    assert r["auto"].diagnostics["rays_cast"] == 30 * cast
    # "auto" above the size is "sparse", bit for bit.
    assert np.array_equal(r["auto"].shape_radius, r["sparse"].shape_radius)


def test_sparse_radius_and_junctions_match_all(runs):
    v, t, r = runs
    f, g = r["all"].shape_radius, r["sparse"].shape_radius
    assert np.all(np.isfinite(g)) and np.all(g > 0)
    rel = np.abs(g - f) / f
    assert np.median(rel) < 0.01 and np.percentile(rel, 95) < 0.05, (np.median(rel), np.percentile(rel, 95))
    # The same shape radius through junctura.shape_radius.
    assert np.array_equal(junctura.shape_radius(v, t, sample="sparse"), g)
    # The limb's junction is found either way, at the same place (within a limb radius).
    ja, js = r["all"].junctions, r["sparse"].junctions
    assert len(ja) >= 1 and len(js) == len(ja)
    for j in ja:
        nearest = min(np.linalg.norm(np.subtract(j.center, k.center)) for k in js)
        assert nearest < 0.3, nearest


def test_small_mesh_casts_from_every_vertex():
    v, t = dense_capsule(rings=120, seg=40)
    a = junctura.analyze(v, t)
    assert a.diagnostics["sampled_vertices"] == len(v)
    assert np.array_equal(a.shape_radius, junctura.shape_radius(v, t, sample="all"))
