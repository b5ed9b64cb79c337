"""Build the Blender extension zips: `dist/junctura-<version>-<platform>.zip`.

One zip per platform (`linux_x64`, `windows_x64`, `macos_arm64`, `macos_x64`), each
holding the abi3 wheel of its platform. Steps:
1. check that `addon/blender_manifest.toml` and `Cargo.toml` carry the same version, and
   that the manifest lists exactly one wheel for each of its `platforms`;
2. copy `addon/` to `target/addon-build/junctura/` with the wheels of the requested
   platforms (`--platforms`, default `linux-x64`; `all` for every platform of the
   manifest), found in the `--wheels` folders (default `target/wheels`). When fewer
   platforms than the manifest's are requested, the copy's manifest lists only those
   platforms and their wheels;
3. build with Blender's own extension tool, `extension build --split-platforms`: the
   `blender` binary when one is on PATH, otherwise the same tool's script shipped in the
   bpy package (`bpy/<v>/scripts/addons_core/bl_pkg/cli/blender_ext.py`);
4. validate every zip with the same tool, check that it holds its platform's wheel and
   no other, and print its path.

Run from the repository root: `python scripts/build_addon.py [--platforms all]
[--wheels DIR ...]`. Exits non-zero with a message on the first problem. Needs Python
>= 3.11 (tomllib); bpy is not imported.
"""

import argparse
import importlib.util
import json
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ADDON = ROOT / "addon"
STAGE = ROOT / "target" / "addon-build" / "junctura"

# Blender's platform names and the wheel platform tags that run there.
WHEEL_TAGS = {
    "linux-x64": re.compile(r"^manylinux\w*_x86_64$"),
    "windows-x64": re.compile(r"^win_amd64$"),
    "macos-arm64": re.compile(r"^macosx_\d+_\d+_(arm64|universal2)$"),
    "macos-x64": re.compile(r"^macosx_\d+_\d+_(x86_64|universal2)$"),
}


def fail(message):
    """Print `message` and exit with status 1."""
    print(f"build_addon: error: {message}", file=sys.stderr)
    sys.exit(1)


def wheel_platforms(name):
    """The Blender platforms a wheel file name is for (its tags after the ABI tag;
    `a.b` joins several, as in `manylinux2014_x86_64.manylinux_2_17_x86_64`)."""
    tags = Path(name).stem.split("-")[-1].split(".")
    return {p for p, tag in WHEEL_TAGS.items() if any(tag.match(t) for t in tags)}


def extension_tool():
    """The command prefix of Blender's extension tool: the binary or the bpy script."""
    blender = shutil.which("blender")
    if blender:
        return [blender, "--factory-startup", "--command", "extension"]
    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        fail(
            "neither a `blender` binary on PATH nor the bpy package (pip install bpy==5.0.1)"
        )
    for base in spec.submodule_search_locations:
        found = sorted(
            Path(base).glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py")
        )
        if found:
            return [sys.executable, str(found[-1])]
    fail("the bpy package has no scripts/addons_core/bl_pkg/cli/blender_ext.py")
    return None


def run(cmd):
    """Run a command, echoing it; exit on failure."""
    print("+", " ".join(cmd))
    done = subprocess.run(cmd, check=False)
    if done.returncode != 0:
        fail(f"command failed with status {done.returncode}: {' '.join(cmd)}")


def toml_list(key, values):
    """A TOML line `key = ["a", "b"]` (the values are plain file and platform names)."""
    return f"{key} = [{', '.join(json.dumps(v) for v in values)}]"


def staged_manifest(text, platforms, wheels):
    """The manifest text with its `platforms` and `wheels` lists replaced."""
    out, n = re.subn(
        r"(?m)^platforms = \[[^\]]*\]", toml_list("platforms", platforms), text
    )
    if n != 1:
        fail("addon/blender_manifest.toml: no single `platforms = [...]` line")
    out, n = re.subn(r"(?ms)^wheels = \[.*?\]", toml_list("wheels", wheels), out)
    if n != 1:
        fail("addon/blender_manifest.toml: no single `wheels = [...]` list")
    return out


def find_wheel(name, folders):
    """The first `folders/name` that exists, or exit with a message."""
    for folder in folders:
        if (folder / name).is_file():
            return folder / name
    built = sorted(p.name for f in folders for p in f.glob("junctura-*.whl"))
    fail(
        f"the manifest lists wheel {name} but {', '.join(map(str, folders))} hold "
        f"{built or 'no wheel'}: build it (make wheel, make wheels-cross) or update "
        "`wheels` in addon/blender_manifest.toml"
    )
    return None


def main():
    """Build and validate the extension zips."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--wheels",
        type=Path,
        action="append",
        help="a folder holding built wheels (repeatable; default target/wheels)",
    )
    ap.add_argument(
        "--platforms",
        default="linux-x64",
        help="comma-separated Blender platforms, or `all` (default linux-x64)",
    )
    ap.add_argument("--output-dir", type=Path, default=ROOT / "dist")
    args = ap.parse_args()
    folders = args.wheels or [ROOT / "target" / "wheels"]

    text = (ADDON / "blender_manifest.toml").read_text()
    manifest = tomllib.loads(text)
    cargo = tomllib.loads((ROOT / "Cargo.toml").read_text())
    version = manifest["version"]
    if version != cargo["package"]["version"]:
        fail(
            f"addon/blender_manifest.toml has version {version} but Cargo.toml has "
            f"{cargo['package']['version']}: make them equal"
        )

    every = manifest["platforms"]
    listed = [Path(w).name for w in manifest.get("wheels", [])]
    wheel_of = {}
    for p in every:
        if p not in WHEEL_TAGS:
            fail(f"addon/blender_manifest.toml: unknown platform {p!r}")
        mine = [w for w in listed if p in wheel_platforms(w)]
        if len(mine) != 1:
            fail(f"addon/blender_manifest.toml lists {mine or 'no wheel'} for {p}: list one")
        wheel_of[p] = mine[0]
    if args.platforms == "all":
        platforms = list(every)
    else:
        platforms = [p.strip() for p in args.platforms.split(",") if p.strip()]
        unknown = [p for p in platforms if p not in every]
        if unknown or not platforms:
            fail(f"--platforms {args.platforms}: choose from {', '.join(every)} or all")
    wheels = sorted({wheel_of[p] for p in platforms}, key=listed.index)

    if STAGE.exists():
        shutil.rmtree(STAGE)
    shutil.copytree(
        ADDON, STAGE, ignore=shutil.ignore_patterns("wheels", "__pycache__", "*.pyc")
    )
    (STAGE / "wheels").mkdir()
    for name in wheels:
        shutil.copy2(find_wheel(name, folders), STAGE / "wheels" / name)
    if platforms != every:
        (STAGE / "blender_manifest.toml").write_text(
            staged_manifest(text, platforms, [f"./wheels/{w}" for w in wheels])
        )

    args.output_dir.mkdir(parents=True, exist_ok=True)
    tool = extension_tool()
    run(
        tool
        + [
            "build",
            "--source-dir",
            str(STAGE),
            "--output-dir",
            str(args.output_dir),
            "--split-platforms",
        ]
    )
    for p in platforms:
        z = args.output_dir / f"junctura-{version}-{p.replace('-', '_')}.zip"
        if not z.is_file():
            fail(f"the extension tool did not write {z}")
        run(tool + ["validate", str(z)])
        with zipfile.ZipFile(z) as zf:
            held = [Path(n).name for n in zf.namelist() if n.startswith("wheels/")]
        if held != [wheel_of[p]]:
            fail(f"{z.name} holds wheels {held}, expected [{wheel_of[p]}]")
        print(f"built {z.relative_to(ROOT) if z.is_relative_to(ROOT) else z}")


if __name__ == "__main__":
    main()
