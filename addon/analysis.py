"""The bridge between mesh arrays and the `junctura` core (numpy only, no bpy).

`run_analysis` and `run_extraction` call `junctura.analyze` / `junctura.extract_junctions`
and turn the result into `Outputs`: per-vertex arrays for the *original* vertices of
the object (carried over from the analysed vertices when a modifier changed the
topology) and one `Loop` per junction. A junction that no original vertex belongs to
(it lies only on geometry a modifier generates, such as a Mirror modifier's other
half) is left out, and the junctions kept are numbered 0, 1, ... in the core's order.
`AnalysisJob` runs the analysis in a worker thread for the interactive operator; the
Rust side releases the GIL, reports progress through a callback and stops when its
`CancelToken` is cancelled.
"""

import threading
from dataclasses import dataclass, field

import numpy as np

# Defaults of the analysis, equal to `junctura.analyze`'s keyword defaults
# (`tests/blender/test_properties.py` compares them). junction_count 0 = automatic.
DEFAULTS = {
    "ray_count": 30,
    "cone_angle": 120.0,
    "aggregate": "median",
    "k_neighbors": 20,
    "threshold_quantile": 0.5,
    "junction_count": 0,
    "descriptor": "junction",
    "method": "junctura",
    "denoise": True,
}

# The parameters that only the extraction (after the descriptor) depends on.
EXTRACTION_KEYS = ("threshold_quantile", "junction_count", "method")


def core():
    """The `junctura` module, bundled with the extension as a wheel.

    Raises ValueError with a hint when it cannot be imported (for example an
    extension zip built for another platform).
    """
    try:
        import junctura
    except ImportError as e:
        raise ValueError(
            f"the junctura Python module cannot be imported ({e}): "
            "reinstall the extension built for this platform"
        ) from e
    return junctura


def analyze_kwargs(params):
    """Keyword arguments for `junctura.analyze` from the add-on's parameter dict."""
    kw = {k: params[k] for k in DEFAULTS}
    kw["junction_count"] = int(kw["junction_count"]) or None
    return kw


def extract_kwargs(params):
    """Keyword arguments for `junctura.extract_junctions`: the extraction keys, and the
    analysis's `denoise` (the cached fields are those of the surface it analysed; runs
    recorded before the option existed smoothed noisy meshes too)."""
    kw = {k: params[k] for k in EXTRACTION_KEYS}
    kw["junction_count"] = int(kw["junction_count"]) or None
    kw["denoise"] = bool(params.get("denoise", DEFAULTS["denoise"]))
    return kw


@dataclass
class Loop:
    """One junction's handle loop and summary, in the mesh's object space."""

    junction_id: int
    points: np.ndarray
    center: np.ndarray
    normal: np.ndarray
    radius: float
    vertex_count: int


@dataclass
class RigOutputs:
    """The skeleton and skin weights of a result, per original vertex."""

    joints: np.ndarray
    parents: np.ndarray
    names: list
    bones: np.ndarray
    bone_names: list
    bone_parents: np.ndarray
    root_part: int
    part_count: int
    part_of_joint: np.ndarray
    part_centres: np.ndarray
    skin_bones: np.ndarray
    skin_weights: np.ndarray


@dataclass
class Outputs:
    """What gets written into the object, per original vertex and per junction.

    `weights[k]` and `loops[k]` belong to junction k, the id in `junction_per_vertex`;
    `left_out` counts the junctions of the core's result that no original vertex
    belongs to, which are in none of these.
    """

    shape_radius: np.ndarray
    descriptor: np.ndarray
    junction_per_vertex: np.ndarray
    weights: list = field(default_factory=list)
    loops: list = field(default_factory=list)
    diagnostics: dict = field(default_factory=dict)
    left_out: int = 0
    rig: RigOutputs | None = None


def run_analysis(arrays, params, progress=None, cancel=None, root_part=None):
    """Analyse `arrays` (a `mesh_io.MeshArrays`) with `params`: returns `Outputs`;
    the skeleton's root in `root_part` (None: the central part).

    Raises ValueError (`junctura.JuncturaError` included) on bad input, a failed
    analysis or a cancelled run.
    """
    jc = core()
    _check_faces(arrays)
    extra = {}
    if progress is not None:
        extra["progress"] = progress
    if cancel is not None:
        extra["cancel"] = cancel
    if root_part is not None:
        extra["root_part"] = int(root_part)
    result = jc.analyze(
        arrays.vertices, arrays.triangles, **analyze_kwargs(params), **extra
    )
    return outputs_from_result(result, arrays)


def run_extraction(arrays, shape_radius, descriptor, params, root_part=None):
    """Re-extract junctions from cached per-vertex fields (no rays cast): `Outputs`."""
    jc = core()
    _check_faces(arrays)
    extra = {} if root_part is None else {"root_part": int(root_part)}
    result = jc.extract_junctions(
        arrays.vertices,
        arrays.triangles,
        np.ascontiguousarray(shape_radius, dtype=np.float32),
        np.ascontiguousarray(descriptor, dtype=np.float32),
        **extract_kwargs(params),
        **extra,
    )
    return outputs_from_result(result, arrays)


def _check_faces(arrays):
    if len(arrays.vertices) == 0:
        raise ValueError("the mesh has no vertices")
    if len(arrays.triangles) == 0:
        raise ValueError("the mesh has no faces")


def outputs_from_result(result, arrays):
    """Carry a junctura result over to the original vertices of the object.

    Junctions that keep no original vertex (in `junction_per_vertex`) are left out and
    the others renumbered in order, so every junction written has vertices to select.
    """
    n = len(arrays.vertices)
    m = arrays.to_original

    def per_original(values):
        values = np.asarray(values)
        if len(values) != n:
            raise ValueError(
                f"the analysis returned {len(values)} values for {n} vertices"
            )
        return values if m is None else values[m]

    found = per_original(result.junction_per_vertex).astype(np.int32)
    count = len(result.junctions)
    sizes = np.bincount(found[found >= 0], minlength=count)
    kept = [j for j in result.junctions if sizes[int(j.index)] > 0]
    # New ids: kept junctions 0, 1, ... in order; -1 for the rest (and for -1 itself).
    renumber = np.full(count + 1, -1, dtype=np.int32)
    for new_id, j in enumerate(kept):
        renumber[int(j.index)] = new_id
    junction_per_vertex = renumber[found]
    weights, loops = [], []
    for new_id, j in enumerate(kept):
        dense = np.zeros(n, dtype=np.float32)
        dense[np.asarray(j.vertices, dtype=np.int64)] = np.asarray(
            j.weights, dtype=np.float32
        )
        weights.append(per_original(dense))
        loops.append(
            Loop(
                junction_id=new_id,
                points=np.asarray(j.loop, dtype=np.float32).reshape(-1, 3),
                center=np.asarray(j.center, dtype=np.float32),
                normal=np.asarray(j.normal, dtype=np.float32),
                radius=float(j.radius),
                vertex_count=int(sizes[int(j.index)]),
            )
        )
    rig = None
    sk = getattr(result, "skeleton", None)
    if sk is not None:
        rig = RigOutputs(
            joints=np.asarray(sk.joints, dtype=np.float32).reshape(-1, 3),
            parents=np.asarray(sk.parents, dtype=np.int32),
            names=list(sk.names),
            bones=np.asarray(sk.bones, dtype=np.int32).reshape(-1, 2),
            bone_names=list(sk.bone_names),
            bone_parents=np.asarray(sk.bone_parents, dtype=np.int32),
            root_part=int(sk.root_part),
            part_count=len(result.parts),
            part_of_joint=np.asarray(sk.part_of_joint, dtype=np.int32),
            part_centres=np.array(
                [np.asarray(p.center, dtype=np.float32) for p in result.parts]
            ).reshape(-1, 3),
            skin_bones=per_original(result.skin_bones).astype(np.int32),
            skin_weights=per_original(result.skin_weights).astype(np.float32),
        )
    return Outputs(
        rig=rig,
        shape_radius=per_original(result.shape_radius).astype(np.float32),
        descriptor=per_original(result.descriptor).astype(np.float32),
        junction_per_vertex=junction_per_vertex,
        weights=weights,
        loops=loops,
        diagnostics=dict(result.diagnostics),
        left_out=count - len(kept),
    )


class AnalysisJob(threading.Thread):
    """`run_analysis` on a worker thread, with progress and cancellation.

    Touches no Blender data: the caller reads the mesh before `start()` and writes
    the `outputs` after the thread has finished, both on the main thread.
    """

    def __init__(self, arrays, params):
        super().__init__(name="junctura-analysis", daemon=True)
        self.arrays = arrays
        self.params = dict(params)
        self.fraction = 0.0
        self.stage = "starting"
        self.outputs = None
        self.error = None
        self._token = core().CancelToken()

    def _progress(self, fraction, stage):
        self.fraction = float(fraction)
        self.stage = str(stage)

    def cancel(self):
        """Ask the analysis to stop; it then fails with "the analysis was cancelled"."""
        self._token.cancel()

    @property
    def cancelled(self):
        """True once `cancel()` was called (even if the analysis had already ended)."""
        return bool(self._token.cancelled)

    def run(self):
        """Thread body: keeps the result or the error for the main thread."""
        try:
            self.outputs = run_analysis(
                self.arrays, self.params, progress=self._progress, cancel=self._token
            )
        except ValueError as e:
            self.error = e
        except BaseException as e:  # noqa: BLE001 - a panic or a bug, reported on the main thread
            self.error = ValueError(f"the analysis failed: {e!r}")
