"""The sidebar panel (View3D > Sidebar > Junctura). It only draws.

It shows the scene's parameters (`Scene.junctura`), Analyze and Clear buttons, and
after a run the list of junctions (id, radius, vertex count) read from the object's
`junctura_run` record; clicking a junction selects its vertices and frames them. Below,
the rig's root-part picker, Build Rig and Fit Rigify Metarig.
"""

import bpy

from . import mesh_io
from .properties import parameters

# Parameters shown in each section, by property name.
_SHAPE_RADIUS = ("ray_count", "cone_angle", "aggregate")
_DESCRIPTOR = ("descriptor", "k_neighbors")
_EXTRACTION = ("threshold_quantile", "junction_count", "method")


class VIEW3D_PT_junctura(bpy.types.Panel):
    """Junction analysis of the active mesh object"""

    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Junctura"
    bl_label = "Junctura"

    @classmethod
    def poll(cls, context):
        """Shown for a mesh object."""
        ob = context.active_object
        return ob is not None and ob.type == "MESH"

    def draw(self, context):
        """Parameters, buttons, and the junctions of the last run."""
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.junctura
        ob = context.active_object

        col = layout.column(align=True)
        col.label(text="Shape Radius")
        for name in _SHAPE_RADIUS:
            col.prop(settings, name)
        col = layout.column(align=True)
        col.label(text="Descriptor")
        for name in _DESCRIPTOR:
            col.prop(settings, name)
        col.prop(settings, "use_modifiers")
        col.prop(settings, "denoise")

        row = layout.row(align=True)
        row.scale_y = 1.4
        op = row.operator("mesh.junctura_analyze", text="Analyze", icon="PLAY")
        for key, value in parameters(settings).items():
            setattr(op, key, value)
        row.operator("mesh.junctura_clear", text="Clear", icon="TRASH")

        col = layout.column(align=True)
        col.label(text="Junctions")
        for name in _EXTRACTION:
            col.prop(settings, name)
        col.prop(settings, "live_update")
        record = ob.get(mesh_io.RUN)
        if record is None:
            layout.label(text="Not analysed yet", icon="INFO")
            self.draw_rig(layout, settings)
            return
        if not settings.live_update or ob.mode != "OBJECT":
            op = layout.operator(
                "mesh.junctura_extract", text="Re-extract", icon="FILE_REFRESH"
            )
            for key in ("threshold_quantile", "junction_count", "method"):
                setattr(op, key, getattr(settings, key))
        self.draw_junctions(layout, record)
        self.draw_rig(layout, settings)

    @staticmethod
    def draw_rig(layout, settings):
        """The rig's options and Build Rig."""
        col = layout.column(align=True)
        col.label(text="Rig")
        col.prop(settings, "root_part")
        col.prop(settings, "bind")
        op = layout.operator(
            "object.junctura_build_rig", text="Build Rig", icon="ARMATURE_DATA"
        )
        op.root_part = settings.root_part
        op.bind = settings.bind
        row = layout.row(align=True)
        op = row.operator(
            "object.junctura_fit_metarig", text="Fit Rigify Metarig", icon="OUTLINER_OB_ARMATURE"
        )
        op.kind = "HUMAN"
        op = row.operator("object.junctura_fit_metarig", text="Quadruped")
        op.kind = "QUADRUPED"

    @staticmethod
    def draw_junctions(layout, record):
        """One row per junction: a select button with its id, its radius, its size."""
        radius = list(record.get("junction_radius", []))
        counts = list(record.get("junction_vertex_count", []))
        box = layout.box()
        if not radius:
            box.label(text="No junction found", icon="INFO")
            return
        header = box.row()
        header.label(text="Junction")
        header.label(text="Radius")
        header.label(text="Vertices")
        for k, (r, n) in enumerate(zip(radius, counts, strict=True)):
            row = box.row(align=True)
            op = row.operator(
                "mesh.junctura_select_junction",
                text=mesh_io.group_name(k).removeprefix("junctura_junction_"),
                icon="RESTRICT_SELECT_OFF",
            )
            op.index = k
            row.label(text=f"{r:.4g}")
            row.label(text=str(n))


CLASSES = (VIEW3D_PT_junctura,)
