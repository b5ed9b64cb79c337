"""Junctura for Blender: find the junctions of articulated meshes.

The junctions are where a limb meets the body. The analysis (Rust, in the bundled
`junctura` wheel) follows "Junction-aware shape descriptor for 3D articulated models
using local shape-radius variation" [JASD]; the project README lists the references
and what differs from the paper.

Use it from View3D > Sidebar > Junctura, or from a script:
`bpy.ops.mesh.junctura_analyze()` on the active mesh object, `bpy.ops.mesh.junctura_clear()`.

Modules: `properties` declares, `panel` draws, `operators` orchestrate, `mesh_io` is the
only one touching mesh data; `analysis`, `colormap` and `nearest` use numpy only;
`updates` holds the settings' update callback (it imports nothing).
"""

import bpy

from . import operators, panel, properties

_CLASSES = properties.CLASSES + operators.CLASSES + panel.CLASSES


def register():
    """Register the classes and `Scene.junctura`."""
    for cls in _CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.junctura = bpy.props.PointerProperty(
        type=properties.JuncturaSettings
    )


def unregister():
    """Unregister everything `register` added (data written into meshes stays)."""
    del bpy.types.Scene.junctura
    for cls in reversed(_CLASSES):
        bpy.utils.unregister_class(cls)
