"""Fixtures of the batch tests: a folder of meshes (three synthetic figures from
scripts/junctura_figure.py as OFF files, and one file that is not a mesh) and one local
run of junctura.batch over it."""

import csv
import json
import sys
from pathlib import Path

import pytest

import junctura

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import junctura_figure  # noqa: E402


def write_off(path, vertices, quads):
    tris = junctura_figure.triangulate(quads)
    lines = [f"OFF\n{len(vertices)} {len(tris)} 0\n"]
    lines += [f"{x!r} {y!r} {z!r}\n" for x, y, z in vertices.tolist()]
    lines += [f"3 {a} {b} {c}\n" for a, b, c in tris.tolist()]
    path.write_text("".join(lines))


@pytest.fixture(scope="session")
def meshes(tmp_path_factory):
    """A folder with three figures and a garbage file: (folder, names of the good ones)."""
    d = tmp_path_factory.mktemp("meshes")
    figures = {
        "four": junctura_figure.four_limbed(),
        "tilted": junctura_figure.four_limbed(tilt=0.1),
        "human": junctura_figure.humanoid(),
    }
    for name, fig in figures.items():
        v, q = junctura_figure.figure_mesh(fig, spacing=0.12)
        write_off(d / f"{name}.off", v, q)
    (d / "broken.off").write_bytes(b"OFF\n\x00\xffnot a mesh at all\n")
    return d, sorted(figures)


def read_results(out):
    """{result file name: its JSON without the timings}, and the summary rows."""
    files = {}
    for p in sorted(out.glob("*.junctura.json")):
        r = json.loads(p.read_text())
        r.pop("timings")
        files[p.name] = r
    with open(out / "summary.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        row.pop("seconds")
        row["result"] = Path(row["result"]).name
    return files, rows


@pytest.fixture(scope="session")
def local_run(meshes, tmp_path_factory):
    """junctura.batch on two local processes: (out folder, records, progress calls)."""
    folder, _ = meshes
    out = tmp_path_factory.mktemp("local")
    seen = []
    records = junctura.batch(folder, out, workers=2, progress=seen.append)
    return out, records, seen


@pytest.fixture(scope="session")
def results():
    """read_results: a batch's result files (without timings) and summary rows."""
    return read_results
