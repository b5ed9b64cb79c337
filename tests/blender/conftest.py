"""Fixtures for the Blender tests: bpy as a module, the extension installed from its zip.

The extension is installed the way a user installs it (`extensions.package_install_files`
into the `user_default` repository, enabled on install, bundled wheel unpacked) into a
throw-away user folder: `BLENDER_USER_RESOURCES` points at a temporary directory that is
set before bpy is imported and deleted at the end. The developer's own Blender
configuration is never read or written.

The zip is `$JUNCTURA_ADDON_ZIP`, or else the newest `dist/junctura-*-<platform>.zip`
for this machine's platform (`make addon` builds linux_x64, `make addon-all` every one). The shared extension site-packages folder is put first on
`sys.path`, so the tests import the bundled `junctura` even when another copy is
installed in the virtual environment.
"""

import importlib
import os
import platform
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
USER = Path(tempfile.mkdtemp(prefix="junctura-blender-user-"))
os.environ["BLENDER_USER_RESOURCES"] = str(USER)
SITE = USER / "extensions" / ".local" / "lib" / "python3.11" / "site-packages"
SITE.mkdir(parents=True, exist_ok=True)
sys.path.insert(0, str(SITE))
sys.path.insert(0, str(ROOT / "scripts"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

bpy = pytest.importorskip("bpy")

MODULE = "bl_ext.user_default.junctura"


def blender_platform():
    """This machine's platform as Blender names it: linux-x64, windows-x64, macos-arm64, ..."""
    system = {"Linux": "linux", "Windows": "windows", "Darwin": "macos"}[platform.system()]
    machine = platform.machine().lower()
    arch = {"x86_64": "x64", "amd64": "x64", "arm64": "arm64", "aarch64": "arm64"}[machine]
    return f"{system}-{arch}"


PLATFORM = blender_platform()


def addon_zip():
    """The extension zip under test."""
    env = os.environ.get("JUNCTURA_ADDON_ZIP")
    if env:
        return Path(env)
    found = sorted(
        (ROOT / "dist").glob(f"junctura-*-{PLATFORM.replace('-', '_')}.zip"),
        key=lambda p: p.stat().st_mtime,
    )
    return found[-1] if found else None


_EXIT_STATUS = {}


def pytest_sessionfinish(session, exitstatus):
    """Delete the throw-away user folder."""
    shutil.rmtree(USER, ignore_errors=True)
    _EXIT_STATUS["status"] = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    """End the process once pytest is done, without Blender's exit handlers: bpy 4.2.23
    crashes in them (SIGSEGV) once Blender's own add-ons have run in the process (Rigify
    enabled, a glTF export), and bpy 4.5.18 hangs in them after Rigify has generated a rig
    (a destructor waits for its delayed-close thread); 5.0.1 exits cleanly.
    `test_install.py` checks in a process of its own that enabling the extension leaves
    the exit clean."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(_EXIT_STATUS.get("status", 0))


@pytest.fixture(scope="session")
def installed():
    """Install and enable the extension from its zip: returns the add-on module."""
    z = addon_zip()
    if z is None or not z.is_file():
        pytest.fail("no extension zip: run `make addon` (or set JUNCTURA_ADDON_ZIP)")
    # A copy imported earlier in this process (tests/py, from the venv) would shadow the
    # bundled one: forget it, so the add-on and these tests import the extension's wheel.
    for name in [
        m for m in sys.modules if m == "junctura" or m.startswith("junctura.")
    ]:
        del sys.modules[name]
    result = bpy.ops.extensions.package_install_files(
        filepath=str(z), repo="user_default", enable_on_install=True
    )
    assert result == {"FINISHED"}, result
    importlib.invalidate_caches()
    return importlib.import_module(MODULE)


@pytest.fixture(scope="session")
def core(installed):
    """The bundled `junctura` module (from the extension's site-packages)."""
    import junctura

    return junctura


@pytest.fixture
def empty_file(installed):
    """An empty file with the extension registered."""
    bpy.ops.wm.read_homefile(use_empty=True)
    yield bpy.context
    bpy.ops.wm.read_homefile(use_empty=True)


@pytest.fixture(scope="session")
def figure_arrays():
    """The four-limbed figure: (vertices (N, 3) float32, quads (F, 4) int32, Figure)."""
    import junctura_figure

    fig = junctura_figure.four_limbed()
    v, q = junctura_figure.figure_mesh(fig, spacing=0.1)
    return v, q, fig


@pytest.fixture
def figure(empty_file, figure_arrays):
    """The figure as the active, selected mesh object "Figure" in an empty file."""
    from helpers import add_mesh_object

    v, q, _ = figure_arrays
    return add_mesh_object("Figure", v, q)
