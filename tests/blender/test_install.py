"""The extension zip installs like a user's, registers, and carries the right manifest."""

import os
import re
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import addon_utils
import bpy
import pytest
from conftest import MODULE, PLATFORM, ROOT, SITE, addon_zip


# The platform tag of the wheel each platform's zip holds.
WHEEL_TAG = {
    "linux-x64": r"manylinux2014_x86_64\.manylinux_2_17_x86_64",
    "windows-x64": r"win_amd64",
    "macos-arm64": r"macosx_\d+_\d+_arm64",
    "macos-x64": r"macosx_\d+_\d+_x86_64",
}


def test_zip_is_named_like_blenders_tool_names_it_and_holds_the_wheel():
    z = addon_zip()
    cargo = tomllib.loads((ROOT / "Cargo.toml").read_text())
    suffix = PLATFORM.replace("-", "_")
    assert z.name == f"junctura-{cargo['package']['version']}-{suffix}.zip"
    with zipfile.ZipFile(z) as zf:
        names = zf.namelist()
        manifest = tomllib.loads(zf.read("blender_manifest.toml").decode())
    wheels = [n for n in names if n.startswith("wheels/")]
    assert len(wheels) == 1
    assert re.fullmatch(
        rf"wheels/junctura-{cargo['package']['version']}-cp311-abi3-{WHEEL_TAG[PLATFORM]}\.whl",
        wheels[0],
    ), wheels
    assert {
        "__init__.py",
        "operators.py",
        "panel.py",
        "properties.py",
        "updates.py",
        "mesh_io.py",
    } <= set(names)
    assert not [n for n in names if "__pycache__" in n or n.startswith("tests/")]
    assert manifest["id"] == "junctura"
    assert manifest["type"] == "add-on"
    assert manifest["blender_version_min"] == "4.2.0"
    assert manifest["version"] == cargo["package"]["version"]
    assert manifest["license"] == ["SPDX:GPL-3.0-or-later"]
    assert "network" not in manifest.get("permissions", {})
    # Blender's split build appends the platform's own lists, which installs read.
    generated = manifest["build"]["generated"]
    assert generated["platforms"] == [PLATFORM]
    assert [Path(w).name for w in generated["wheels"]] == [Path(w).name for w in wheels]


def test_the_source_manifest_has_one_wheel_per_platform():
    manifest = tomllib.loads((ROOT / "addon" / "blender_manifest.toml").read_text())
    cargo = tomllib.loads((ROOT / "Cargo.toml").read_text())
    assert manifest["platforms"] == list(WHEEL_TAG)
    names = [Path(w).name for w in manifest["wheels"]]
    for p, tag in WHEEL_TAG.items():
        mine = [
            n
            for n in names
            if re.fullmatch(
                rf"junctura-{cargo['package']['version']}-cp311-abi3-{tag}\.whl", n
            )
        ]
        assert len(mine) == 1, (p, names)
    assert len(names) == len(WHEEL_TAG)


def test_install_enables_the_extension_and_unpacks_the_bundled_wheel(installed, core):
    assert installed.__name__ == MODULE
    assert MODULE in bpy.context.preferences.addons
    # The core comes from the extension's own site-packages, not from the venv.
    assert Path(core.__file__).resolve().is_relative_to(SITE.resolve()), core.__file__
    assert callable(core.analyze) and callable(core.extract_junctions)
    assert issubclass(core.JuncturaError, ValueError)


def test_operators_and_panel_exist(installed):
    for op in (
        "junctura_analyze",
        "junctura_clear",
        "junctura_extract",
        "junctura_select_junction",
    ):
        assert hasattr(bpy.ops.mesh, op)
        assert getattr(bpy.ops.mesh, op).get_rna_type() is not None
    assert bpy.types.VIEW3D_PT_junctura.is_registered
    assert bpy.types.VIEW3D_PT_junctura.bl_category == "Junctura"
    assert hasattr(bpy.types.Scene, "junctura")
    assert (
        bpy.ops.mesh.junctura_analyze.get_rna_type().bl_rna.identifier
        == "MESH_OT_junctura_analyze"
    )


def test_preferences_are_keyed_by_the_package_name(installed):
    prefs = bpy.context.preferences.addons[MODULE].preferences
    assert prefs.bl_rna.identifier == "JuncturaPreferences"
    assert prefs.loop_thickness == pytest.approx(0.003)


def test_register_unregister_register(installed):
    addon_utils.disable(MODULE, default_set=True)
    assert not hasattr(bpy.types.Scene, "junctura")
    assert not hasattr(bpy.types, "VIEW3D_PT_junctura")
    assert not hasattr(bpy.ops.mesh, "junctura_analyze") or not _op_registered()
    addon_utils.enable(MODULE, default_set=True)
    assert bpy.types.VIEW3D_PT_junctura.is_registered
    # And the direct calls, twice, as a reload does.
    installed.unregister()
    installed.register()
    installed.unregister()
    installed.register()
    assert _op_registered() and hasattr(bpy.types.Scene, "junctura")
    assert bpy.context.scene.junctura.ray_count == 30


def _op_registered():
    try:
        bpy.ops.mesh.junctura_analyze.get_rna_type()
    except KeyError:
        return False
    return True


EXIT_SCRIPT = r"""
import bpy
import addon_utils  # importable once bpy is

assert addon_utils.enable({module!r}, default_set=False) is not None
settings = bpy.context.scene.junctura
settings.live_update = False
settings.threshold_quantile = 0.75  # a property with an update callback
print("enabled", settings.threshold_quantile)
"""


def test_a_process_that_enabled_the_extension_exits_cleanly(installed, tmp_path):
    # bpy as a module shuts Blender down when the interpreter exits; a reference from
    # the extension that keeps `bpy` alive makes bpy 4.2 crash there (SIGSEGV).
    # The subprocess shares this process's throw-away user folder (the installed files).
    done = subprocess.run(
        [sys.executable, "-c", EXIT_SCRIPT.format(module=MODULE)],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert "enabled 0.75" in done.stdout, done.stdout + done.stderr[-2000:]
    assert done.returncode == 0, done.stderr[-2000:]
