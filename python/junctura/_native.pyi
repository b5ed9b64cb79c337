"""junctura._native: the Rust core of junctura, re-exported by the package `junctura`.

Every function takes vertices as an (N, 3) float32 or float64 array and triangles as an
(M, 3) array of any integer dtype, releases the GIL while it computes, and raises
JuncturaError (a ValueError) on bad input, naming the argument and what was wrong.
"""

from os import PathLike
from collections.abc import Mapping, Sequence
from typing import Callable, Literal, final

import numpy as np
import numpy.typing as npt

__version__: str

# The module's own list (pyo3 writes it), in the order the names are registered.
__all__ = [
    "JuncturaError",
    "__version__",
    "CancelToken",
    "read_mesh",
    "shape_radius",
    "junction_descriptor",
    "mesh_diagnostics",
    "mean_curvature",
    "mesh_saliency",
    "analyze",
    "extract_junctions",
    "Analysis",
    "Junction",
    "Part",
    "Skeleton",
    "batch_plan",
    "batch_item",
    "batch_summary",
    "_force_panic",
]

class JuncturaError(ValueError):
    """Bad input, a failed (or cancelled) analysis, or a bug in the Rust core (a panic,
    raised as "internal error: <message> (please report it)")."""

@final
class CancelToken:
    """A flag that stops a running analysis from another thread."""

    def __init__(self) -> None: ...
    def cancel(self) -> None:
        """Ask the analysis watching this token to stop; it raises JuncturaError."""
    @property
    def cancelled(self) -> bool:
        """True once cancel() was called."""

def read_mesh(path: str | PathLike[str]) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32]]:
    """Read a triangle mesh from an OFF, OBJ or PLY file.

    Returns:
        (vertices (N, 3) float32, triangles (M, 3) uint32); polygons are fan-triangulated.
    Raises:
        JuncturaError: the file cannot be read or parsed (the message names the path).
    """

def shape_radius(
    vertices: npt.ArrayLike,
    triangles: npt.ArrayLike,
    *,
    ray_count: int = 30,
    cone_angle: float = 120.0,
    aggregate: Literal["median", "weighted_mean"] = "median",
    ray_seed: int = 0,
    sample: Literal["auto", "all", "sparse"] = "auto",
) -> npt.NDArray[np.float32]:
    """Shape radius f(p) per vertex: half the shape diameter function.

    Arguments:
        ray_count: rays per vertex, 1..4096.
        cone_angle: full opening of the ray cone around the inward normal, degrees in (0, 180).
        aggregate: "median" or "weighted_mean" (1/angle weights) of the kept ray lengths.
        ray_seed: seed of each vertex's rotation of the ray spiral, 0..2**32-1; another seed
            casts another, equally valid sample of the cone (the same seed, the same bits).
        sample: which vertices cast rays: "all"; "sparse", a well-spread subset (spaced by
            the shape radius around it, closer on thin parts) with the others interpolated
            along the surface (on the PSB models and dense meshes a median error of a few
            tenths of a percent against "all", docs/benchmarks.md); "auto" (the default) is
            "sparse" above 50,000 vertices and "all" below. diagnostics["sampled_vertices"]
            of analyze says how many cast.
    Returns:
        (N,) float32 in mesh units. On a sphere of radius r with the default cone, 0.75 r.
    Raises:
        JuncturaError: bad arrays, a parameter out of range, or a mesh enclosing no volume.
    """

def junction_descriptor(
    vertices: npt.ArrayLike, shape_radius: npt.ArrayLike, *, k_neighbors: int = 20
) -> npt.NDArray[np.float32]:
    """Junction descriptor F(p) per vertex (Eq. 2): Gaussian-weighted mean |f(x) - f(p)|
    over the k nearest neighbours x of p, sigma the mean neighbour distance.

    Returns:
        (N,) float32 in mesh units.
    Raises:
        JuncturaError: bad arrays, lengths that differ, non-finite values, k_neighbors < 1.
    """

def mesh_diagnostics(vertices: npt.ArrayLike, triangles: npt.ArrayLike) -> dict[str, int]:
    """What validation finds in a mesh: vertex_count, face_count, boundary_edges,
    non_manifold_edges, degenerate_faces, isolated_vertices, components, flipped_components.

    Raises:
        JuncturaError: the mesh is invalid (non-finite or beyond ±1e15, index out of range, empty,
            all faces degenerate).
    """

def mean_curvature(vertices: npt.ArrayLike, triangles: npt.ArrayLike) -> npt.NDArray[np.float32]:
    """Mean curvature H per vertex (cotangent Laplacian with mixed Voronoi areas, Meyer et al. 2003).

    Returns:
        (N,) float32, positive where the surface is convex (1/r on a sphere of radius r).
    Raises:
        JuncturaError: bad arrays.
    """

def mesh_saliency(vertices: npt.ArrayLike, triangles: npt.ArrayLike) -> npt.NDArray[np.float32]:
    """Mesh saliency per vertex (Lee, Varshney, Jacobs 2005): centre-surround differences of
    Gaussian-weighted mean curvature at five scales, with their non-linear normalisation.

    Raises:
        JuncturaError: bad arrays.
    """

@final
class Junction:
    """One junction: where a rigger puts a joint."""

    @property
    def index(self) -> int:
        """Position in Analysis.junctions (and the id in junction_per_vertex)."""
    @property
    def center(self) -> npt.NDArray[np.float32]:
        """(3,) joint position, inside the limb on its axis: with method "junctura", the loop's
        centroid slid toward the body while the cross-sections keep the loop's perimeter (the
        base of the limb); on a uniform tube (an elbow) and with method "paper", the centroid."""
    @property
    def normal(self) -> npt.NDArray[np.float32]:
        """(3,) unit normal of the loop's best-fitting plane, pointing from the thicker side to the thinner one."""
    @property
    def radius(self) -> float:
        """Mean distance of the loop from its centroid."""
    @property
    def loop(self) -> npt.NDArray[np.float32]:
        """(K, 3) closed handle loop on the surface (first point not repeated)."""
    @property
    def vertices(self) -> npt.NDArray[np.uint32]:
        """(M,) the junction's vertices, ascending."""
    @property
    def weights(self) -> npt.NDArray[np.float32]:
        """(M,) 1 on the loop, falling smoothly to 0 at the region's border."""
    @property
    def score(self) -> float:
        """The descriptor value that ranked this junction."""
    @property
    def parts(self) -> npt.NDArray[np.int32]:
        """(2,) the part on the body side of the loop and the part on the limb side
        (indices into Analysis.parts; the same part twice when the loop does not separate
        the surface, as around a handle)."""

@final
class Part:
    """One part of the mesh cut along the handle loops."""

    @property
    def index(self) -> int:
        """Position in Analysis.parts (parts are ordered by area, the largest first)."""
    @property
    def face_count(self) -> int:
        """Faces in the part (Analysis.part_per_face == index)."""
    @property
    def area(self) -> float:
        """Surface area of those faces."""
    @property
    def center(self) -> npt.NDArray[np.float32]:
        """(3,) centre near the part's medial axis: the area-weighted mean of its vertices
        pushed inward by their shape radius."""
    @property
    def junctions(self) -> npt.NDArray[np.int32]:
        """The junctions on the part's border, ascending."""

@final
class Skeleton:
    """Joints at the junctions, inner joints where a part's axis bends (elbows, knees),
    a tip at the end of every leaf part, the root at the central part; one bone per joint
    with children."""

    @property
    def joints(self) -> npt.NDArray[np.float32]:
        """(J, 3) joint positions, in the mesh's frame; joint 0 is the root."""
    @property
    def parents(self) -> npt.NDArray[np.int32]:
        """(J,) parent joint, -1 for the root."""
    @property
    def names(self) -> list[str]:
        """J unique names: "root", "spine_01" (along the root part, where its children
        leave it at several levels), "joint_07" (at junction 7), "joint_07_bend1",
        "joint_07_tip", "contact_03" (where part 3, linked to the rest by no junction,
        touches it), "root_tip" (a mesh with no junction)."""
    @property
    def part_of_joint(self) -> npt.NDArray[np.int32]:
        """(J,) the part each joint leads into."""
    @property
    def bones(self) -> npt.NDArray[np.int32]:
        """(B, 2) head and tail joint of every bone; a bone turns about its head."""
    @property
    def bone_names(self) -> list[str]:
        """B names: the head joint's."""
    @property
    def bone_parents(self) -> npt.NDArray[np.int32]:
        """(B,) parent bone, -1 for the root bone."""
    @property
    def root_part(self) -> int:
        """The part the root joint is in."""

@final
class Analysis:
    """Per-vertex fields and the junctions found from them."""

    @property
    def shape_radius(self) -> npt.NDArray[np.float32]:
        """(N,) shape radius f."""
    @property
    def descriptor(self) -> npt.NDArray[np.float32]:
        """(N,) the field the junctions were extracted from."""
    @property
    def junction_per_vertex(self) -> npt.NDArray[np.int32]:
        """(N,) junction index per vertex, -1 outside every junction."""
    @property
    def junctions(self) -> list[Junction]:
        """The junctions, ordered by index."""
    @property
    def diagnostics(self) -> dict[str, object]:
        """Mesh diagnostics, counters and "timings" (seconds per stage: "prepare", "bvh",
        "shape_radius", "descriptor", "junctions", "rig" one after another, "denoise" after
        "prepare" when measured, "proxy" (the simplified copy of a mesh over 100,000
        vertices) made during "bvh"; the descriptor's "neighbour_graph" is built during "bvh",
        on the other threads). "welded_vertices" counts the input vertices that were
        copies of another (within 1e-5 of the bounding-box diagonal, as exporters write
        them along seams): the analysis runs on the welded surface at unit scale, and every
        copy gets its vertex's results. With method "junctura", "parts" counts the loose
        parts junctions were looked for on ("open_parts" of them open), and
        "small_pieces" (under 1 % of the area: eyes, teeth, buttons), "shells" (open and
        enclosing no volume: planes, hair cards) and "convex_pieces" (spheres, boxes) the
        ones skipped; "boundary_loops" counts holes and open ends; "reoriented_faces" the
        faces turned to agree with their neighbours; "proxy_vertices" (above 100,000
        vertices) the vertices of the simplified copy the junctions were extracted on
        (every vertex gets the results of its nearest one). The rig's counters: "joined_pieces"
        (loose pieces no junction names, joined to the part nearest them), "merged_fragments",
        "contact_joints" (pieces attached where they touch the rest), "cycle_junctions"
        (junctions left out of the skeleton because they close a cycle of parts)."""
    @property
    def part_per_face(self) -> npt.NDArray[np.int32]:
        """(M,) part per triangle: the mesh cut along the handle loops (every face in one
        part; a mesh split along seams is cut as one surface)."""
    @property
    def parts(self) -> list[Part]:
        """The parts, the largest first."""
    @property
    def skeleton(self) -> Skeleton:
        """The skeleton on the part graph."""
    @property
    def skin_bones(self) -> npt.NDArray[np.int32]:
        """(N, 4) bone indices per vertex (Skeleton.bones), strongest first, -1 unused."""
    @property
    def skin_weights(self) -> npt.NDArray[np.float32]:
        """(N, 4) their weights, summing to 1: rigid inside a part, blended across each
        junction's band (half and half on its loop) and around inner joints; loose pieces
        bound rigidly."""

def analyze(
    vertices: npt.ArrayLike,
    triangles: npt.ArrayLike,
    *,
    ray_count: int = 30,
    cone_angle: float = 120.0,
    aggregate: Literal["median", "weighted_mean"] = "median",
    k_neighbors: int = 20,
    threshold_quantile: float = 0.5,
    junction_count: int | None = None,
    descriptor: Literal["junction", "shape_radius", "mean_curvature", "saliency", "random"] = "junction",
    method: Literal["junctura", "paper"] = "junctura",
    denoise: bool = True,
    ray_seed: int = 0,
    sample: Literal["auto", "all", "sparse"] = "auto",
    root_part: int | None = None,
    progress: Callable[[float, str], object] | None = None,
    cancel: CancelToken | None = None,
) -> Analysis:
    """Shape radius, descriptor and junctions of a mesh.

    Arguments:
        threshold_quantile: candidate vertices have a descriptor above this quantile, in [0, 1).
        junction_count: force exactly this many junctions, or None to choose automatically.
        descriptor: the field to extract from: the junction descriptor, or a baseline
            ("shape_radius", "mean_curvature" (|H|), "saliency") or a seeded "random" control.
        method: "junctura" (the default) or "paper" (the paper's steps as written).
        denoise: with method "junctura", smooth a noisy (scanned, perturbed) mesh first with
            Taubin passes: only when it is rough (median dihedral roughness above 0.03) and
            its bending is more than 0.4 concave (noise folds both ways; a clean mesh,
            however coarse, bends mostly outward). diagnostics["denoise_passes"] says how
            many ran (the shape radius and the loops are then those of the smoothed
            surface); diagnostics["roughness"] and ["concave_share"] give the input's
            measures, and diagnostics["noise_removed"] how far the smoothing moved the
            vertices (RMS over the bounding-box diagonal, about the noise's sigma; 0 when
            nothing was smoothed). On a smoothed mesh a cut is trusted less the closer its
            radius is to that amplitude. False never smooths.
        ray_seed: as in shape_radius; scoring over several seeds shows how much of a result
            is ray noise (`junctura evaluate --ray-seed N`).
        sample: as in shape_radius.
        root_part: the part (an index into Analysis.parts) the skeleton's root is in;
            None or -1 for the central part (the one whose removal leaves the most
            balanced pieces).
        progress: called as progress(fraction, stage) from the calling thread while it runs.
        cancel: a CancelToken; cancel() from another thread stops the run with JuncturaError.
    Raises:
        JuncturaError: bad input, a parameter out of range, a cancelled run, or an exception
            raised by progress (re-raised as is).
    """

def extract_junctions(
    vertices: npt.ArrayLike,
    triangles: npt.ArrayLike,
    shape_radius: npt.ArrayLike,
    descriptor: npt.ArrayLike,
    *,
    threshold_quantile: float = 0.5,
    junction_count: int | None = None,
    method: Literal["junctura", "paper"] = "junctura",
    denoise: bool = True,
    root_part: int | None = None,
) -> Analysis:
    """Junctions from per-vertex fields already computed (no rays are cast): on analyze's
    shape_radius and descriptor it reproduces analyze's junctions (given the same method
    and denoise, a noisy mesh is smoothed the same way before the extraction).

    The surface made from the mesh before any ray (welded, at unit scale, smoothed, and
    above 100,000 vertices its simplified copy) is kept from the last analyze or
    extract_junctions call and used again when the vertices and triangles are the same,
    bit for bit, with the same method and denoise. Its BVH is kept too, so analyze on the
    same mesh again (another ray count or seed) does not build it, and so are the candidate
    cuts of the last extraction with the fields it came from: extracting again from the
    same shape_radius and descriptor (bit for bit), with a seed quantile
    max(threshold_quantile, 0.7) at or above theirs, re-scores them instead of cutting them
    again, with the same junctions. Re-extracting at another threshold takes about 12 ms on
    a 14k-vertex mesh and 0.4 s on a 1M-vertex one (the rig most of it). One mesh is kept
    at a time.

    Raises:
        JuncturaError: bad arrays or parameters.
    """

def batch_plan(
    inputs: Sequence[str | PathLike[str]],
    out_dir: str | PathLike[str],
    *,
    format: Literal["json", "npz"] = "json",
    blender: bool = False,
    ray_count: int = 30,
    cone_angle: float = 120.0,
    aggregate: Literal["median", "weighted_mean"] = "median",
    k_neighbors: int = 20,
    ray_seed: int = 0,
) -> list[tuple[str, str]]:
    """The meshes of a batch with their result files, as `junctura batch` names them.

    Arguments:
        inputs: mesh files, and folders searched for OFF, OBJ and PLY files (with
            blender=True also glTF, GLB, FBX and .blend files).
        out_dir: the folder of the results (`<name>.junctura.json` or `.npz`).
        format: "json" or "npz".
        blender: list the files read through Blender too.
        ray_count, cone_angle, aggregate, k_neighbors, ray_seed: as in analyze(); checked here.
    Returns:
        [(mesh, result file)] in the order the batch runs them.
    Raises:
        JuncturaError: an input that does not exist, two meshes with one result file, or a
            bad setting.
    """

def batch_item(
    mesh: str | PathLike[str],
    result: str | PathLike[str],
    *,
    format: Literal["json", "npz"] = "json",
    force: bool = False,
    blender: bool = False,
    blender_program: str | PathLike[str] | None = None,
    ray_count: int = 30,
    cone_angle: float = 120.0,
    aggregate: Literal["median", "weighted_mean"] = "median",
    k_neighbors: int = 20,
    ray_seed: int = 0,
) -> dict[str, str | int | float | None]:
    """Analyse and rig one mesh into its result file, as `junctura batch` does.

    Arguments:
        mesh, result: a pair from batch_plan().
        force: analyse again when the result is there (otherwise it is skipped).
        blender: read glTF, GLB, FBX and .blend files through Blender.
        blender_program: a `blender` executable or a Python with bpy; None: `blender` on
            PATH, else a python3 on PATH that can import bpy.
    Returns:
        The mesh's summary row: mesh, result, status ("done", "skipped" or "failed"),
        vertices, junctions, joints, seconds (None unless done), error (None unless failed).
        A mesh that cannot be read, converted or analysed is a "failed" row, not an exception.
    Raises:
        JuncturaError: a bad setting.
    """

def batch_summary(out_dir: str | PathLike[str], rows: Sequence[Mapping[str, str | int | float | None]]) -> None:
    """Write summary.json and summary.csv into out_dir from batch_item() rows, as
    `junctura batch` does.

    Raises:
        JuncturaError: a row that is not a summary row, or a file that cannot be written.
    """

def _force_panic(site: str) -> None: ...
