"""junctura: a junction-aware shape descriptor for articulated meshes (Rust core).

Every function takes vertices as an (N, 3) float32 or float64 array and triangles as an
(M, 3) array of any integer dtype, releases the GIL while it computes, and raises
JuncturaError (a ValueError) on bad input, naming the argument and what was wrong.
The analysis functions and classes are the native module's (`junctura._native`, typed
in `_native.pyi`); `batch` runs many mesh files on local processes or a Dask cluster.
"""

from ._batch import BatchRecord, batch
from ._native import (
    Analysis,
    CancelToken,
    Junction,
    JuncturaError,
    Part,
    Skeleton,
    __version__,
    _force_panic,
    analyze,
    extract_junctions,
    junction_descriptor,
    mean_curvature,
    mesh_diagnostics,
    mesh_saliency,
    read_mesh,
    shape_radius,
)

__all__ = [
    "Analysis",
    "BatchRecord",
    "CancelToken",
    "Junction",
    "JuncturaError",
    "Part",
    "Skeleton",
    "__version__",
    "analyze",
    "batch",
    "extract_junctions",
    "junction_descriptor",
    "mean_curvature",
    "mesh_diagnostics",
    "mesh_saliency",
    "read_mesh",
    "shape_radius",
]
