"""Operators: analyse, re-extract, clear, select a junction, build a rig.

Each operator works on the active mesh object, from any mode (it leaves edit or paint
mode for the duration and returns to it). The order is that of rigify's Generate:
checks first, then the work, errors reported as `{'ERROR'}` with `{'CANCELLED'}`,
an INFO report on success, the mode restored in `finally`. Nothing is written before
the analysis has succeeded, so a failed or cancelled run leaves the file as it was.
Objects whose outputs cannot be written are refused before anything is read: linked
from a library, a mesh shared by several objects (their outputs would mix), an
analysis of the object already running.

`mesh.junctura_analyze` runs synchronously in `execute()` (scripts, `--background`,
redo-last). Invoked from the interface it reads the mesh, runs the analysis on a worker
thread (the Rust core releases the GIL) and polls it from a modal timer that shows the
progress in the status bar; Esc cancels.
"""

from contextlib import contextmanager

import bpy
from bpy.props import BoolProperty, EnumProperty, IntProperty

from . import analysis, mesh_io, metarig, rig
from .colormap import coolwarm_linear, normalize
from .properties import AnalysisProperties, parameters, preferences

# Names of the objects with an analysis running in the background.
_RUNNING = set()


class OperatorError(Exception):
    """A check failed; the message is reported to the user."""


# What the messages call an object of each type that is not a mesh.
_TYPE_NOUNS = {
    "ARMATURE": "an armature",
    "CAMERA": "a camera",
    "CURVE": "a curve",
    "CURVES": "a hair curves object",
    "EMPTY": "an empty",
    "FONT": "a text object",
    "GPENCIL": "a Grease Pencil object",
    "GREASEPENCIL": "a Grease Pencil object",
    "LATTICE": "a lattice",
    "LIGHT": "a light",
    "LIGHT_PROBE": "a light probe",
    "META": "a metaball",
    "POINTCLOUD": "a point cloud",
    "SPEAKER": "a speaker",
    "SURFACE": "a surface",
    "VOLUME": "a volume",
}


def type_noun(object_type):
    """An object type as a noun with its article: "an empty", "a curve", ..."""
    noun = _TYPE_NOUNS.get(object_type)
    if noun is None:
        name = object_type.lower().replace("_", " ")
        noun = f"{'an' if name[:1] in 'aeiou' else 'a'} {name} object"
    return noun


def plural(count, noun, many=None):
    """`count noun`, with the plural for any count but 1: "1 junction", "2 junctions"."""
    return f"{count} {noun if count == 1 else (many or noun + 's')}"


def active_mesh(context, write=True):
    """The active object if it is a mesh (that can be written to, if `write`), else
    OperatorError."""
    ob = context.active_object
    if ob is None:
        raise OperatorError("there is no active object: select a mesh object")
    if ob.type != "MESH":
        raise OperatorError(
            f'the active object "{ob.name}" is {type_noun(ob.type)}, not a mesh'
        )
    if write:
        problem = write_problem(ob)
        if problem is not None:
            raise OperatorError(problem)
    return ob


def write_problem(ob):
    """Why the outputs cannot be written into the mesh object `ob`, or None."""
    if ob.library is not None:
        return (
            f'the object "{ob.name}" is linked from the library "{ob.library.filepath}", '
            "so it cannot be changed: make it local (Object > Relations > Make Local) "
            "to analyse it"
        )
    if ob.data.library is not None:
        return (
            f'the mesh "{ob.data.name}" of "{ob.name}" is linked from the library '
            f'"{ob.data.library.filepath}", so it cannot be changed: make it local '
            "(Object > Relations > Make Local > Selected Objects and Data) to analyse it"
        )
    users = [o.name for o in bpy.data.objects if o.data == ob.data]
    if len(users) > 1:
        names = ", ".join(f'"{n}"' for n in sorted(users))
        return (
            f'the mesh "{ob.data.name}" of "{ob.name}" is shared by {len(users)} objects '
            f"({names}), whose outputs would mix: make it single-user (Object > "
            "Relations > Make Single User > Object & Data) first"
        )
    if ob.name in _RUNNING:
        return f'an analysis of "{ob.name}" is already running'
    return None


@contextmanager
def object_mode(ob):
    """Switch `ob` (the active object) to OBJECT mode, and back afterwards."""
    mode = ob.mode
    if mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")
    try:
        yield
    finally:
        if mode != "OBJECT" and bpy.context.active_object == ob:
            bpy.ops.object.mode_set(mode=mode)


def read_for(context, ob, use_modifiers):
    """The geometry to analyse (OBJECT mode): evaluated if `use_modifiers`, without the
    deformation of a junctura rig the object is bound to (its rest shape is analysed,
    whatever the pose)."""
    if not use_modifiers:
        return mesh_io.read_mesh(ob, None)
    mods = [m for m in ob.modifiers if m.name == rig.MODIFIER and m.type == "ARMATURE"]
    shown = [m.show_viewport for m in mods]
    try:
        for m in mods:
            m.show_viewport = False
        return mesh_io.read_mesh(ob, context.evaluated_depsgraph_get())
    finally:
        for m, was in zip(mods, shown, strict=True):
            m.show_viewport = was


def _bevel_depth(context, arrays):
    prefs = preferences(context)
    rel = prefs.loop_thickness if prefs is not None else 0.003
    v = arrays.vertices
    diagonal = (
        float(((v.max(axis=0) - v.min(axis=0)) ** 2).sum() ** 0.5) if len(v) else 0.0
    )
    return rel * diagonal


def _run_record(params, arrays, outputs, groups):
    p = dict(params)
    return {
        "parameters": p,
        "vertex_count": int(arrays.original_vertex_count),
        "analysed_vertex_count": len(arrays.vertices),
        "mapping": "identity" if arrays.to_original is None else "nearest_vertex",
        "shape": dict(arrays.shape),
        "junction_radius": [float(loop.radius) for loop in outputs.loops],
        "junction_vertex_count": [int(loop.vertex_count) for loop in outputs.loops],
        "junction_group": list(groups),
        "junctions_left_out": int(outputs.left_out),
    }


def write_outputs(context, ob, arrays, outputs, params, fields=True):
    """Write an analysis into `ob` (OBJECT mode), replacing the previous one.

    With `fields=False` (a re-extraction) the shape radius, descriptor and colour
    attributes are left as they are.
    """
    me = ob.data
    if fields:
        mesh_io.write_point_attribute(me, mesh_io.SHAPE_RADIUS, outputs.shape_radius)
        mesh_io.write_point_attribute(me, mesh_io.DESCRIPTOR, outputs.descriptor)
        colors = coolwarm_linear(normalize(outputs.descriptor))
        mesh_io.write_color_attribute(me, mesh_io.COLOR, colors)
    mesh_io.write_point_attribute(
        me, mesh_io.JUNCTION, outputs.junction_per_vertex, "INT"
    )
    groups = mesh_io.write_vertex_groups(ob, outputs.weights)
    mesh_io.write_loops(ob, outputs.loops, _bevel_depth(context, arrays))
    ob[mesh_io.RUN] = _run_record(params, arrays, outputs, groups)
    me.update()


def describe_shape(shape):
    """The shape a run analysed, in words ("" for a mesh without shape keys)."""
    kind = shape.get("kind", "mesh")
    basis = shape.get("basis", "")
    keys = dict(shape.get("keys", {}))
    if kind == "basis":
        return (
            f'its basis shape "{basis}"'
            " (Use Modifiers is off, so no shape key is applied)"
        )
    if kind == "pinned":
        return (
            f'its shape key "{next(iter(keys), "")}" alone (pinned with Shape Key Lock)'
        )
    if kind == "absolute":
        return f"its absolute shape keys at evaluation time {shape.get('eval_time', 0.0):g}"
    if kind == "mix" and keys:
        mix = ", ".join(f'"{name}" at {value:.2f}' for name, value in keys.items())
        return f"the mix of its shape keys: {mix}"
    if kind == "mix":
        return f'its basis shape "{basis}" (no other shape key has a value)'
    return ""


def _summary(ob, outputs, record=None):
    n = len(outputs.loops)
    text = f'found {plural(n, "junction")} on "{ob.name}"'
    passes = int(outputs.diagnostics.get("denoise_passes", 0))
    if passes:
        removed = 100.0 * float(outputs.diagnostics.get("noise_removed", 0.0))
        smoothing = plural(passes, "smoothing pass", "smoothing passes")
        text += (
            f" (the mesh was noisy: analysed after {smoothing}, which moved the"
            f" vertices by {removed:.1f}% of its size; the object is unchanged)"
        )
    if record is None:
        return text
    shape = describe_shape(record.get("shape", {}))
    if shape:
        text += f"; analysed {shape}"
    left_out = int(record.get("junctions_left_out", 0))
    if left_out:
        text += (
            f"; left out {plural(left_out, 'junction')} with none of the object's"
            " vertices (on geometry its modifiers generate)"
        )
    no_group = [
        f"{k:02d}" for k, g in enumerate(record.get("junction_group", [])) if not g
    ]
    if no_group:
        text += (
            f"; {'junction' if len(no_group) == 1 else 'junctions'} {listing(no_group)} "
            f"{'has' if len(no_group) == 1 else 'have'} no vertex group"
            " (no vertex with a weight above 0)"
        )
    return text


def listing(words):
    """Words joined as in a sentence: "a", "a and b", "a, b and c"."""
    words = list(words)
    if len(words) < 2:
        return "".join(words)
    return f"{', '.join(words[:-1])} and {words[-1]}"


class MESH_OT_junctura_analyze(AnalysisProperties, bpy.types.Operator):
    """Find the junctions of the active mesh and write them into it"""

    bl_idname = "mesh.junctura_analyze"
    bl_label = "Analyze Junctions"
    bl_options = {"REGISTER", "UNDO"}  # noqa: RUF012 - Blender requires a set here

    def execute(self, context):
        """Run the analysis synchronously from the operator's properties."""
        params = parameters(self)
        try:
            ob = active_mesh(context)
            with object_mode(ob):
                arrays = read_for(context, ob, params["use_modifiers"])
                outputs = analysis.run_analysis(arrays, params)
                write_outputs(context, ob, arrays, outputs, params)
        except (OperatorError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, _summary(ob, outputs, ob[mesh_io.RUN]))
        return {"FINISHED"}

    def invoke(self, context, event):
        """Interface path: analyse on a worker thread with a modal progress timer."""
        if bpy.app.background or context.window is None:
            return self.execute(context)
        params = parameters(self)
        try:
            ob = active_mesh(context)
            with object_mode(ob):
                arrays = read_for(context, ob, params["use_modifiers"])
            analysis._check_faces(arrays)
            self._job = analysis.AnalysisJob(arrays, params)
        except (OperatorError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self._object_name = ob.name
        self._params = params
        _RUNNING.add(ob.name)
        self._job.start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        """Poll the worker; Esc cancels it."""
        if event.type == "ESC" and event.value == "PRESS":
            self._job.cancel()
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        if self._job.is_alive():
            percent = round(100 * self._job.fraction)
            context.workspace.status_text_set(
                f"Junctura: {self._job.stage} {percent}%   (Esc to cancel)"
            )
            return {"RUNNING_MODAL"}
        return self._finish(context)

    def _finish(self, context):
        context.window_manager.event_timer_remove(self._timer)
        context.workspace.status_text_set(None)
        _RUNNING.discard(self._object_name)
        job = self._job
        try:
            if job.cancelled:
                # Esc was pressed: nothing is written, even if the analysis had ended.
                raise OperatorError("the analysis was cancelled")
            if job.error is not None:
                raise job.error
            ob = bpy.data.objects.get(self._object_name)
            if ob is None or ob.type != "MESH":
                raise OperatorError(f'the object "{self._object_name}" is gone')
            if len(ob.data.vertices) != job.arrays.original_vertex_count:
                raise OperatorError(f'the mesh "{ob.name}" changed during the analysis')
            problem = write_problem(ob)
            if problem is not None:
                raise OperatorError(problem)
            with _active(context, ob), object_mode(ob):
                write_outputs(context, ob, job.arrays, job.outputs, self._params)
        except (OperatorError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, _summary(ob, job.outputs, ob[mesh_io.RUN]))
        return {"FINISHED"}

    def cancel(self, context):
        """Blender is closing the operator (file loaded, window closed)."""
        self._job.cancel()
        context.window_manager.event_timer_remove(self._timer)
        _RUNNING.discard(self._object_name)


@contextmanager
def _active(context, ob):
    # The mode switch works on the active object; the user may have changed it.
    layer = context.view_layer
    previous = layer.objects.active
    layer.objects.active = ob
    try:
        yield
    finally:
        if previous is not None and previous.name in layer.objects:
            layer.objects.active = previous


def extract(context, ob, params, root_part=None):
    """Re-extract junctions of `ob` from its cached fields with the extraction
    parameters in `params` (OBJECT mode), the rig's root in `root_part`. Returns the
    `Outputs` written."""
    record = ob.get(mesh_io.RUN)
    me = ob.data
    radius = mesh_io.read_point_attribute(me, mesh_io.SHAPE_RADIUS)
    descriptor = mesh_io.read_point_attribute(me, mesh_io.DESCRIPTOR)
    if (
        record is None
        or "parameters" not in record
        or radius is None
        or descriptor is None
    ):
        raise OperatorError(f'"{ob.name}" has no cached analysis: run Analyze first')
    if record.get("mapping") != "identity":
        raise OperatorError(
            f'"{ob.name}" was analysed with modifiers that change its topology: run Analyze again'
        )
    run_params = dict(record["parameters"].to_dict())
    arrays = read_for(context, ob, bool(run_params["use_modifiers"]))
    if len(arrays.vertices) != len(radius):
        raise OperatorError(
            f'the mesh "{ob.name}" changed since its analysis: run Analyze again'
        )
    recorded = record.get("shape")
    recorded = recorded.to_dict() if hasattr(recorded, "to_dict") else recorded
    if recorded is not None and recorded != arrays.shape:
        raise OperatorError(
            f'the shape keys of "{ob.name}" changed since its analysis (it analysed '
            f"{describe_shape(recorded) or 'no shape key'}, now "
            f"{describe_shape(arrays.shape) or 'no shape key'}): run Analyze again"
        )
    run_params.update({k: params[k] for k in analysis.EXTRACTION_KEYS})
    outputs = analysis.run_extraction(
        arrays, radius, descriptor, run_params, root_part=root_part
    )
    write_outputs(context, ob, arrays, outputs, run_params, fields=False)
    return outputs


class MESH_OT_junctura_extract(bpy.types.Operator):
    """Re-extract the junctions from the cached descriptor with the panel's threshold, junction count and method (no rays cast)"""

    bl_idname = "mesh.junctura_extract"
    bl_label = "Re-extract Junctions"
    bl_options = {"REGISTER", "UNDO"}  # noqa: RUF012 - Blender requires a set here

    __annotations__ = {
        k: v
        for k, v in AnalysisProperties.__annotations__.items()
        if k in analysis.EXTRACTION_KEYS
    }

    def execute(self, context):
        """Re-extract from the properties alone."""
        params = {k: getattr(self, k) for k in analysis.EXTRACTION_KEYS}
        try:
            ob = active_mesh(context)
            with object_mode(ob):
                outputs = extract(context, ob, params)
        except (OperatorError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, _summary(ob, outputs, ob[mesh_io.RUN]))
        return {"FINISHED"}


def live_reextract(context, settings):
    """Settings update hook: re-extract the active object if it has a cached analysis.

    Runs only in OBJECT mode (the panel offers Re-extract otherwise) and never raises:
    an update callback has no way to report, so problems are printed.
    """
    ob = context.active_object
    if ob is None or ob.type != "MESH" or mesh_io.RUN not in ob or ob.mode != "OBJECT":
        return
    if write_problem(ob) is not None:
        return
    params = {k: getattr(settings, k) for k in analysis.EXTRACTION_KEYS}
    try:
        extract(context, ob, params)
    except (OperatorError, ValueError) as e:
        print(f"junctura: {e}")


def rig_outputs(context, ob, root_part):
    """The junctions and rig of `ob` (OBJECT mode), written as an analysis writes them:
    re-extracted from its cached analysis with that run's own parameters when it has a
    usable one (no rays cast), else from a new analysis with the scene's parameters."""
    record = ob.get(mesh_io.RUN)
    if record is not None and "parameters" in record:
        run_params = dict(record["parameters"].to_dict())
        try:
            return extract(
                context,
                ob,
                {k: run_params[k] for k in analysis.EXTRACTION_KEYS},
                root_part,
            )
        except OperatorError:
            pass  # no usable cache: analyse again
    params = parameters(context.scene.junctura)
    arrays = read_for(context, ob, params["use_modifiers"])
    outputs = analysis.run_analysis(arrays, params, root_part=root_part)
    write_outputs(context, ob, arrays, outputs, params)
    return outputs


class OBJECT_OT_junctura_build_rig(bpy.types.Operator):
    """Build an armature from the junctions of the active mesh (bones at the junctions, elbows and tips) and bind the mesh to it"""

    bl_idname = "object.junctura_build_rig"
    bl_label = "Build Rig"
    bl_options = {"REGISTER", "UNDO"}  # noqa: RUF012 - Blender requires a set here

    root_part: IntProperty(
        name="Root Part",
        description="The part the root bone is in; -1 for the central part",
        default=-1,
        min=-1,
    )
    bind: BoolProperty(
        name="Bind",
        description="Add an Armature modifier and one vertex group per bone",
        default=True,
    )

    def execute(self, context):
        """Analyse (or re-extract) with the rig, then write the armature."""
        try:
            ob = active_mesh(context)
            problem = rig.rig_problem(context, ob)
            if problem is not None:
                raise OperatorError(problem)
            root = None if self.root_part < 0 else int(self.root_part)
            with object_mode(ob):
                outputs = rig_outputs(context, ob, root)
                if outputs.rig is None or not outputs.rig.bone_names:
                    raise OperatorError(f'no bone could be placed on "{ob.name}"')
                arm_ob = rig.write_rig(context, ob, outputs.rig, bind=self.bind)
        except (OperatorError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        r = outputs.rig
        text = (
            f'built "{arm_ob.name}": {plural(len(r.bone_names), "bone")} on '
            f'{plural(r.part_count, "part")} (root in part {r.root_part})'
        )
        if self.bind:
            text += f', "{ob.name}" bound to it'
        self.report({"INFO"}, text)
        return {"FINISHED"}


class OBJECT_OT_junctura_fit_metarig(bpy.types.Operator):
    """Add Rigify's metarig with its bones moved onto the junctions' joints of the active mesh, ready for Rigify's Generate"""

    bl_idname = "object.junctura_fit_metarig"
    bl_label = "Fit Rigify Metarig"
    bl_options = {"REGISTER", "UNDO"}  # noqa: RUF012 - Blender requires a set here

    kind: EnumProperty(
        name="Kind",
        description="Which of Rigify's metarigs",
        items=[
            ("HUMAN", "Human", "Rigify's basic human: spine, neck, head, arms, legs"),
            (
                "QUADRUPED",
                "Quadruped",
                "Rigify's basic quadruped: spine, tail, neck, head, four legs",
            ),
        ],
        default="HUMAN",
    )

    def execute(self, context):
        """Analyse (or re-extract), then add and fit the metarig."""
        try:
            ob = active_mesh(context)
            problem = rig.rig_problem(context, ob)
            if problem is not None:
                raise OperatorError(problem)
            with object_mode(ob):
                outputs = rig_outputs(context, ob, None)
                if outputs.rig is None or len(outputs.rig.joints) < 2:
                    raise OperatorError(f'no joint could be placed on "{ob.name}"')
                meta, placed, missing = metarig.fit_metarig(
                    context, ob, outputs.rig, self.kind, mesh_io.read_positions(ob.data)
                )
        except (OperatorError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        text = (
            f'fitted Rigify\'s {self.kind.lower()} metarig "{meta.name}": '
            f'{plural(len(placed), "bone")} on the joints'
        )
        if missing:
            text += (
                f"; not found: {listing(missing)} (their bones are where Rigify put "
                "them, scaled to the character)"
            )
        self.report({"WARNING"} if missing else {"INFO"}, text)
        return {"FINISHED"}


class MESH_OT_junctura_clear(bpy.types.Operator):
    """Remove everything Junctura wrote on the active mesh object, and nothing else"""

    bl_idname = "mesh.junctura_clear"
    bl_label = "Clear Junctions"
    bl_options = {"REGISTER", "UNDO"}  # noqa: RUF012 - Blender requires a set here

    def execute(self, context):
        """Remove the attributes, vertex groups, loop curves and run record."""
        try:
            ob = active_mesh(context)
            with object_mode(ob):
                rig_names = rig.remove_rig(ob) + metarig.remove_metarigs(ob)
                found = mesh_io.clear(ob)
        except OperatorError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        n = len(found.attributes) + len(found.vertex_groups) + len(found.loop_objects)
        n += int(found.has_run) + len(rig_names)
        if found.is_empty() and not rig_names:
            self.report({"INFO"}, f'"{ob.name}" has no Junctura outputs to remove')
        else:
            self.report(
                {"INFO"}, f'removed {plural(n, "Junctura output")} from "{ob.name}"'
            )
        return {"FINISHED"}


class MESH_OT_junctura_select_junction(bpy.types.Operator):
    """Select the vertices of one junction in edit mode and frame them"""

    bl_idname = "mesh.junctura_select_junction"
    bl_label = "Select Junction"
    bl_options = {"REGISTER", "UNDO"}  # noqa: RUF012 - Blender requires a set here

    index: IntProperty(name="Junction", description="Junction id", default=0, min=0)
    frame: BoolProperty(
        name="Frame", description="Frame the selection in the view", default=True
    )

    def execute(self, context):
        """Select junction `index` (from `junctura_junction`) and enter edit mode."""
        try:
            ob = active_mesh(context, write=False)
            if ob.library is not None or ob.data.library is not None:
                raise OperatorError(write_problem(ob))
            mode = ob.mode
            with object_mode(ob):
                ids = mesh_io.read_point_attribute(ob.data, mesh_io.JUNCTION, "INT")
                if ids is None:
                    raise OperatorError(
                        f'"{ob.name}" has no junctions: run Analyze first'
                    )
                mask = ids == self.index
                if not mask.any():
                    raise OperatorError(f'"{ob.name}" has no junction {self.index}')
                if mode != "EDIT" and not bpy.ops.object.mode_set.poll():
                    raise OperatorError(
                        f'"{ob.name}" cannot enter edit mode (it is disabled in the '
                        f"viewport), so junction {self.index:02d} cannot be selected: "
                        "enable it in the viewport first"
                    )
                mesh_io.select_vertices(ob.data, mask)
                group = mesh_io.group_name(self.index)
                if group in ob.vertex_groups:
                    ob.vertex_groups.active_index = ob.vertex_groups[group].index
            if ob.mode != "EDIT":
                bpy.ops.object.mode_set(mode="EDIT")
        except OperatorError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        if self.frame and context.area is not None and context.area.type == "VIEW_3D":
            bpy.ops.view3d.view_selected()
        return {"FINISHED"}


CLASSES = (
    MESH_OT_junctura_analyze,
    MESH_OT_junctura_extract,
    MESH_OT_junctura_clear,
    MESH_OT_junctura_select_junction,
    OBJECT_OT_junctura_build_rig,
    OBJECT_OT_junctura_fit_metarig,
)
