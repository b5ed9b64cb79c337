"""Property declarations: the analysis parameters, the scene settings, the preferences.

The parameters carry the names and defaults of the Python API (`junctura.analyze`):
`ray_count`, `cone_angle`, `aggregate`, `k_neighbors`, `threshold_quantile`,
`junction_count` (0 = automatic, None in Python), `descriptor`, `method`. The operator
`mesh.junctura_analyze` and the scene settings `Scene.junctura` (what the panel shows)
share them through `AnalysisProperties`.
"""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from .analysis import DEFAULTS
from .updates import on_extraction_change

AGGREGATE_ITEMS = (
    ("median", "Median", "Median of the ray lengths kept after outlier removal"),
    (
        "weighted_mean",
        "Weighted Mean",
        "Mean of the ray lengths, weighted by 1 / their angle to the axis",
    ),
)

DESCRIPTOR_ITEMS = (
    (
        "junction",
        "Junction",
        "Junction-aware descriptor: local variation of the shape radius",
    ),
    ("shape_radius", "Shape Radius", "The shape radius itself (baseline)"),
    (
        "mean_curvature",
        "Mean Curvature",
        "Mean curvature, cotangent Laplacian (baseline)",
    ),
    ("saliency", "Mesh Saliency", "Mesh saliency of Lee et al. 2005 (baseline)"),
    ("random", "Random", "Seeded random values (control)"),
)

METHOD_ITEMS = (
    ("junctura", "Junctura", "Automatic grouping of the junction candidates"),
    ("paper", "Paper", "The paper's steps as written (K-means++ clustering)"),
)


def _analysis_annotations(update=None):
    """The shared parameter properties; `update` is called when an extraction
    parameter (threshold, junction count, method) changes."""
    extra = {} if update is None else {"update": update}
    return {
        "ray_count": IntProperty(
            name="Rays",
            description="Rays cast per vertex to measure the shape radius",
            default=DEFAULTS["ray_count"],
            min=1,
            soft_max=200,
        ),
        "cone_angle": FloatProperty(
            name="Cone Angle",
            description="Full opening of the ray cone around the inward normal, in degrees",
            default=DEFAULTS["cone_angle"],
            min=1.0,
            max=179.0,
        ),
        "aggregate": EnumProperty(
            name="Aggregate",
            description="How the ray lengths of a vertex are combined",
            items=AGGREGATE_ITEMS,
            default=DEFAULTS["aggregate"],
        ),
        "k_neighbors": IntProperty(
            name="Neighbours",
            description="Nearest neighbours in the junction descriptor (k of the paper)",
            default=DEFAULTS["k_neighbors"],
            min=1,
            soft_max=200,
        ),
        "descriptor": EnumProperty(
            name="Descriptor",
            description="Per-vertex field the junctions are extracted from",
            items=DESCRIPTOR_ITEMS,
            default=DEFAULTS["descriptor"],
        ),
        "threshold_quantile": FloatProperty(
            name="Threshold",
            description="Quantile of the descriptor above which vertices are junction candidates",
            default=DEFAULTS["threshold_quantile"],
            min=0.0,
            max=0.999,
            subtype="FACTOR",
            **extra,
        ),
        "junction_count": IntProperty(
            name="Junctions",
            description="Number of junctions to find (0 = automatic)",
            default=DEFAULTS["junction_count"],
            min=0,
            soft_max=32,
            **extra,
        ),
        "method": EnumProperty(
            name="Method",
            description="How junction candidates are grouped into junctions",
            items=METHOD_ITEMS,
            default=DEFAULTS["method"],
            **extra,
        ),
        "denoise": BoolProperty(
            name="Smooth Noisy Meshes",
            description=(
                "With the Junctura method, analyse a noisy (scanned) mesh after smoothing "
                "a copy of it; clean meshes, however coarse, are analysed as they are"
            ),
            default=DEFAULTS["denoise"],
        ),
        "use_modifiers": BoolProperty(
            name="Use Modifiers",
            description="Analyse the mesh with its modifiers and shape keys applied",
            default=True,
        ),
    }


class AnalysisProperties:
    """Mixin: the analysis parameters as operator properties."""

    __annotations__ = _analysis_annotations()


def parameters(props):
    """The parameter dict (API names, plus `use_modifiers`) of an operator or settings."""
    keys = list(DEFAULTS) + ["use_modifiers"]
    return {k: getattr(props, k) for k in keys}


class JuncturaSettings(bpy.types.PropertyGroup):
    """The panel's parameters, stored on the scene as `Scene.junctura`."""

    __annotations__ = {
        **_analysis_annotations(update=on_extraction_change),
        "live_update": BoolProperty(
            name="Live Update",
            description=(
                "Re-extract the junctions of the active object from its cached descriptor "
                "as soon as the threshold, junction count or method changes (no rays cast)"
            ),
            default=True,
        ),
        "root_part": IntProperty(
            name="Root Part",
            description=(
                "The part the rig's root bone is in (an index into the parts, the "
                "largest first); -1 for the central part, whose removal leaves the most "
                "balanced pieces"
            ),
            default=-1,
            min=-1,
        ),
        "bind": BoolProperty(
            name="Bind",
            description=(
                "Bind the mesh to the rig: an Armature modifier and one vertex group "
                "per bone with junctura's skin weights"
            ),
            default=True,
        ),
    }


class JuncturaPreferences(bpy.types.AddonPreferences):
    """Add-on preferences: how the results are displayed."""

    # The extension's module name (`bl_ext.<repo>.junctura`); set in `register()`.
    bl_idname = __package__

    loop_thickness: FloatProperty(
        name="Loop Thickness",
        description="Bevel radius of the handle loop curves, relative to the mesh's bounding-box diagonal",
        default=0.003,
        min=0.0,
        soft_max=0.05,
        precision=4,
    )

    def draw(self, context):
        """Draw the preferences."""
        self.layout.prop(self, "loop_thickness")


def preferences(context):
    """The add-on's preferences, or None when the add-on is not enabled as such
    (for example imported directly by a script)."""
    addon = context.preferences.addons.get(__package__)
    return addon.preferences if addon is not None else None


CLASSES = (JuncturaSettings, JuncturaPreferences)
