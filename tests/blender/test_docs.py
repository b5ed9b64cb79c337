"""The headless example of README.md runs as documented: plain Python with bpy,
the extension enabled from the (throw-away) user preferences, every mesh of a .blend
analysed and the file saved."""

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import bpy
import pytest
from conftest import ROOT, addon_zip

SETUP = r"""
import sys
sys.path[:0] = [{scripts!r}]
import bpy
import numpy as np
import junctura_figure
import blender_session

assert bpy.ops.extensions.package_install_files(
    filepath={zip!r}, repo="user_default", enable_on_install=True) == {{"FINISHED"}}
bpy.ops.wm.save_userpref()
bpy.ops.wm.read_homefile(use_empty=True)
v, q = junctura_figure.figure_mesh(spacing=0.2)
a = blender_session.add_mesh_object(bpy, "A", v, q)
b = blender_session.add_mesh_object(bpy, "B", v * 2.0, q)
b.rotation_euler = (0.5, 1.0, 0.0)
pts = blender_session.add_mesh_object(bpy, "Points", np.eye(3), np.zeros((0, 3), np.int32))
bpy.ops.wm.save_as_mainfile(filepath={blend!r})
"""


def example():
    text = (ROOT / "README.md").read_text()
    block = re.search(
        r"<!-- analyze_blend.py[^>]*-->\s*```python\n(.*?)```", text, re.DOTALL
    )
    assert block, "README.md lost its analyze_blend.py block"
    return block.group(1)


def test_the_documented_headless_script_analyses_every_mesh(installed, tmp_path):
    user = Path(tempfile.mkdtemp(prefix="junctura-docs-user-", dir=tmp_path))
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(user))
    blend = tmp_path / "scene.blend"
    setup = SETUP.format(
        scripts=str(ROOT / "scripts"), zip=str(addon_zip()), blend=str(blend)
    )
    done = subprocess.run(
        [sys.executable, "-c", setup],
        check=False,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-3000:]

    script = tmp_path / "analyze_blend.py"
    script.write_text(example())
    if bpy.app.version < (4, 5) and "read_userpref()" in script.read_text():
        # bpy 4.2 as a module crashes (SIGSEGV) in wm.read_userpref() headless, as it
        # reloads the icon textures without a GPU; addon_utils.enable() works there.
        pytest.skip("the README block calls wm.read_userpref(), which crashes bpy 4.2")
    done = subprocess.run(
        [sys.executable, str(script), str(blend)],
        check=False,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.splitlines()
    assert any(re.fullmatch(r"A: [1-9]\d* junctions", s) for s in lines), done.stdout
    assert any(re.fullmatch(r"B: [1-9]\d* junctions", s) for s in lines), done.stdout
    assert any(s.startswith("Points: ") and "no faces" in s for s in lines), done.stdout

    bpy.ops.wm.open_mainfile(filepath=str(blend))
    try:
        objects = bpy.data.objects
        for name in ("A", "B"):
            me = objects[name].data
            assert len(me.attributes["junctura_descriptor"].data) == len(me.vertices)
            assert "junctura_run" in objects[name]
            assert [
                c.name for c in objects[name].children if "junctura_junction_id" in c
            ]
        assert "junctura_descriptor" not in objects["Points"].data.attributes
    finally:
        bpy.ops.wm.read_homefile(use_empty=True)


@pytest.fixture(autouse=True)
def _needs_zip():
    if addon_zip() is None:
        pytest.fail("no extension zip: run `make addon`")
