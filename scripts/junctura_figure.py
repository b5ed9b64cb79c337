"""A synthetic articulated figure built from numpy: a body with limbs, one closed mesh.

The solid is the smooth union of a body sphere and capsule limbs, given as a signed
distance function. `figure_mesh` samples it on a regular grid and meshes the zero
level set with surface nets (one vertex per grid cell the surface crosses, one quad
per grid edge it crosses), then moves each vertex onto the surface with a few Newton
steps. The result is a closed, consistently outward-oriented quad mesh with known
junctions: each limb meets the body at `Figure.attachments[k]`.

Used by the Blender tests (`tests/blender/`), the demo (`scripts/blender_demo.py`) and
the benchmark (`scripts/bench_blender.py`). No bpy here.
"""

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Figure:
    """The figure's solids and its known junctions (object space, Blender units)."""

    body_radius: float = 1.0
    limb_radius: float = 0.36
    # Limb axes: start inside the body, end at the limb's tip centre.
    limb_starts: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    limb_ends: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    blend: float = 0.12
    # Optional middle joint of each limb (an elbow, a knee): the limb is two capsules,
    # start to bend to end. NaN rows (or None) for straight limbs.
    limb_bends: np.ndarray | None = None

    def _segments(self):
        """Every limb's capsule axes: a list of (start, end) per limb."""
        out = []
        for k, (a, b) in enumerate(zip(self.limb_starts, self.limb_ends, strict=True)):
            m = None if self.limb_bends is None else self.limb_bends[k]
            if m is None or np.isnan(m).any():
                out.append([(a, b)])
            else:
                out.append([(a, m), (m, b)])
        return out

    @property
    def axes(self):
        """Unit direction of each limb's axis where it leaves the body: (L, 3)."""
        d = np.array([segs[0][1] - segs[0][0] for segs in self._segments()]).reshape(-1, 3)
        return d / np.linalg.norm(d, axis=1, keepdims=True)

    @property
    def attachments(self):
        """Where each limb's axis leaves the body sphere (centred at the origin): (L, 3)."""
        a, d = self.limb_starts, self.axes
        ad = (a * d).sum(axis=1)
        t = -ad + np.sqrt(ad**2 - (a * a).sum(axis=1) + self.body_radius**2)
        return a + t[:, None] * d

    def distance_to_axis(self, p):
        """Distance of points (N, 3) to each limb's axis segment: (N, L)."""
        out = []
        for segs in self._segments():
            q = np.asarray(p, dtype=np.float64)
            out.append(np.min([_capsule(q, a, b, 0.0) for a, b in segs], axis=0))
        return np.stack(out, axis=1)

    def sdf(self, p):
        """Signed distance (approximate near the blends) at points (N, 3): (N,)."""
        d = np.linalg.norm(p, axis=1) - self.body_radius
        for segs in self._segments():
            limb = np.min([_capsule(p, a, b, self.limb_radius) for a, b in segs], axis=0)
            d = _smooth_min(d, limb, self.blend)
        return d


def four_limbed(tilt=0.35, head=False):
    """A body with four limbs pointing outwards along +-x and +-y, tilted down by `tilt`;
    with `head`, a fifth, shorter limb points up (a neck with a round end)."""
    dirs = np.array(
        [[1, 0, -tilt], [-1, 0, -tilt], [0, 1, -tilt], [0, -1, -tilt]], float
    )
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    starts, ends = 0.5 * dirs, 2.3 * dirs
    if head:
        starts = np.vstack([starts, [0.0, 0.0, 0.5]])
        ends = np.vstack([ends, [0.0, 0.0, 1.9]])
    return Figure(limb_starts=starts, limb_ends=ends)


def humanoid(elbow=0.6, knee=0.5):
    """A body with a head on a neck, two arms bent at the elbow by `elbow` radians
    (forearms forward) and two legs bent at the knee by `knee` (shins back)."""
    ce, se, ck, sk = np.cos(elbow), np.sin(elbow), np.cos(knee), np.sin(knee)
    starts = np.array(
        [[0.5, 0, 0.3], [-0.5, 0, 0.3], [0.455, 0, -0.5], [-0.455, 0, -0.5], [0, 0, 0.5]]
    )
    bends = np.array(
        [[1.75, 0, 0.2], [-1.75, 0, 0.2], [0.615, 0, -1.75], [-0.615, 0, -1.75], [np.nan] * 3]
    )
    ends = np.array(
        [
            bends[0] + 1.15 * np.array([ce, -se, 0.0]),
            bends[1] + 1.15 * np.array([-ce, -se, 0.0]),
            bends[2] + 1.2 * np.array([0.0, sk, -ck]),
            bends[3] + 1.2 * np.array([0.0, sk, -ck]),
            [0.0, 0.0, 1.85],
        ]
    )
    return Figure(
        limb_radius=0.3,
        limb_starts=starts,
        limb_ends=ends,
        limb_bends=bends,
        blend=0.1,
    )


def _capsule(p, a, b, r):
    ab = b - a
    t = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1) - r


def _smooth_min(a, b, k):
    # Polynomial smooth minimum (a C1 blend of width k between two solids).
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b + (a - b) * h - k * h * (1.0 - h)


def figure_mesh(figure=None, spacing=0.08):
    """Mesh a figure's surface: returns (vertices (N, 3) float32, quads (F, 4) int32).

    `spacing` is the grid step in Blender units; the vertex count grows as 1 / spacing^2
    (about 5k vertices at 0.08 and 100k at 0.018 for `four_limbed()`).
    """
    fig = figure if figure is not None else four_limbed()
    pts = fig.limb_ends
    if fig.limb_bends is not None:
        pts = np.vstack([pts, fig.limb_bends[~np.isnan(fig.limb_bends).any(axis=1)]])
    lo = (
        np.minimum(pts.min(axis=0), -fig.body_radius)
        - fig.limb_radius
        - 2 * spacing
    )
    hi = (
        np.maximum(pts.max(axis=0), fig.body_radius)
        + fig.limb_radius
        + 2 * spacing
    )
    n = np.ceil((hi - lo) / spacing).astype(int) + 1
    axes = [lo[i] + spacing * np.arange(n[i]) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    # Shift off exact zeros so every crossing is strictly between two samples.
    f = fig.sdf(grid).reshape(n) + 1e-7
    vertices, quads = surface_nets(f, lo, spacing)
    for _ in range(4):
        vertices = _newton_step(fig.sdf, vertices, 1e-4 * spacing)
    return vertices.astype(np.float32), quads


def surface_nets(f, origin, spacing):
    """Quad mesh of the level set f = 0 of samples f (nx, ny, nz), outward = increasing f."""
    inside = f < 0
    nx, ny, nz = f.shape
    # Cell (i, j, k) spans grid points (i..i+1, j..j+1, k..k+1).
    corners = [(dx, dy, dz) for dx in (0, 1) for dy in (0, 1) for dz in (0, 1)]
    cell_inside = np.stack(
        [
            inside[dx : nx - 1 + dx, dy : ny - 1 + dy, dz : nz - 1 + dz]
            for dx, dy, dz in corners
        ]
    )
    active = cell_inside.any(axis=0) & ~cell_inside.all(axis=0)
    cell_vertex = np.full(active.shape, -1, dtype=np.int64)
    cell_vertex[active] = np.arange(int(active.sum()))

    # Vertex of a cell: mean of the linear-interpolated crossings on its 12 edges.
    idx = np.argwhere(active)
    acc = np.zeros((len(idx), 3))
    cnt = np.zeros(len(idx))
    for axis in range(3):
        others = [a for a in range(3) if a != axis]
        for u in (0, 1):
            for v in (0, 1):
                off = np.zeros(3, dtype=np.int64)
                off[others[0]], off[others[1]] = u, v
                p0 = idx + off
                p1 = p0.copy()
                p1[:, axis] += 1
                f0 = f[p0[:, 0], p0[:, 1], p0[:, 2]]
                f1 = f[p1[:, 0], p1[:, 1], p1[:, 2]]
                cross = (f0 < 0) != (f1 < 0)
                t = np.where(cross, f0 / np.where(cross, f0 - f1, 1.0), 0.0)
                pos = np.broadcast_to(off, (len(idx), 3)).astype(np.float64)
                pos[:, axis] += t
                acc[cross] += pos[cross]
                cnt += cross
    vertices = origin + spacing * (idx + acc / cnt[:, None])

    quads = []
    for axis in range(3):
        a1, a2 = [(axis + 1) % 3, (axis + 2) % 3]
        # Grid edges along `axis` from point q to q + e_axis, with the four cells
        # around them existing (interior in the two other axes).
        sl0 = [slice(None)] * 3
        sl1 = [slice(None)] * 3
        sl0[axis] = slice(0, f.shape[axis] - 1)
        sl1[axis] = slice(1, f.shape[axis])
        for a in (a1, a2):
            sl0[a] = slice(1, f.shape[a] - 1)
            sl1[a] = slice(1, f.shape[a] - 1)
        i0, i1 = inside[tuple(sl0)], inside[tuple(sl1)]
        crossing = np.argwhere(i0 != i1)
        flip = ~i0[
            tuple(crossing.T)
        ]  # surface faces -axis when the far point is inside
        q = crossing.copy()
        q[:, a1] += 1
        q[:, a2] += 1  # back to grid point indices
        # Cells around the edge, counter-clockwise about +axis in the (a1, a2) plane.
        ring = []
        for d1, d2 in ((-1, -1), (0, -1), (0, 0), (-1, 0)):
            c = q.copy()
            c[:, a1] += d1
            c[:, a2] += d2
            ring.append(cell_vertex[c[:, 0], c[:, 1], c[:, 2]])
        quad = np.stack(ring, axis=1)
        quad[flip] = quad[flip][:, ::-1]
        quads.append(quad)
    return vertices, np.concatenate(quads).astype(np.int32)


def _newton_step(sdf, p, h):
    d = sdf(p)
    grad = np.stack(
        [(sdf(p + h * e) - sdf(p - h * e)) / (2 * h) for e in np.eye(3)],
        axis=1,
    )
    g2 = np.maximum((grad * grad).sum(axis=1, keepdims=True), 1e-12)
    return p - d[:, None] * grad / g2


def triangulate(quads):
    """Split quads (F, 4) into triangles (2F, 3) along their 0-2 diagonal."""
    q = np.asarray(quads)
    return np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]]).astype(np.int32)


def mesh_checks(vertices, faces):
    """Closedness facts of a polygon mesh (F, k): edge use counts, Euler number, volume."""
    f = np.asarray(faces)
    k = f.shape[1]
    edges = np.stack([f, np.roll(f, -1, axis=1)], axis=-1).reshape(-1, 2)
    directed = {tuple(e) for e in edges.tolist()}
    und, counts = np.unique(np.sort(edges, axis=1), axis=0, return_counts=True)
    tris = triangulate(f) if k == 4 else f
    v = np.asarray(vertices, dtype=np.float64)
    a, b, c = v[tris[:, 0]], v[tris[:, 1]], v[tris[:, 2]]
    volume = float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
    return {
        "edges_used_twice": bool((counts == 2).all()),
        "opposite_directions": len(directed) == len(edges),
        "euler": len(v) - len(und) + len(f),
        "volume": volume,
    }
