"""The update callback of the scene settings, in a module that imports nothing.

bpy 4.2 keeps a reference to every PropertyGroup class it registered, even after
unregistering it. A callback defined beside the class (in `properties`) would keep that
module's globals alive with it, and through them `bpy` itself: bpy run as a Python
module (pip install bpy) then never shuts Blender down, and the process crashes
(SIGSEGV) as it exits. This module's globals lead to nothing of Blender's.
"""


def on_extraction_change(self, context):
    """Re-extract the active object's junctions from its cached descriptor when an
    extraction parameter (threshold, junction count, method) changes, if Live Update
    is on."""
    if not self.live_update:
        return
    from .operators import live_reextract

    live_reextract(context, self)
