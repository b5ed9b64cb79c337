"""junctura.batch on local processes: the same result files and summary as `junctura
batch`, a bad mesh a failed record, a second run resumed, bad settings refused up front,
and junctura importing and running without dask (fixtures in conftest.py)."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import junctura

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "target" / "release" / "junctura"


def test_local_processes_write_every_result_and_record_the_bad_mesh(meshes, local_run, results):
    folder, good = meshes
    out, records, seen = local_run
    assert [Path(r.mesh).name for r in records] == ["broken.off"] + [f"{n}.off" for n in good]
    bad, *done = records
    assert bad.status == "failed" and bad.junctions is None
    assert "broken.off" in bad.error
    for r in done:
        assert r.status == "done", r
        assert r.junctions >= 4 and r.joints > r.junctions and r.seconds > 0
        result = json.loads(Path(r.result).read_text())
        assert len(result["junctions"]) == r.junctions
    assert sorted(seen, key=lambda r: r.mesh) == records
    files, rows = results(out)
    assert sorted(files) == [f"{n}.junctura.json" for n in good]
    assert [row["status"] for row in rows] == ["failed", "done", "done", "done"]
    assert rows[0]["error"] == bad.error
    summary = json.loads((out / "summary.json").read_text())
    assert [m["junctions"] for m in summary["meshes"]] == [r.junctions for r in records]


def test_a_second_run_skips_what_is_done(meshes, local_run, tmp_path):
    folder, _ = meshes
    out, first, _ = local_run
    shutil.copytree(out, tmp_path / "out")
    again = junctura.batch(folder, tmp_path / "out", workers=1)
    assert [r.status for r in again] == ["failed", "skipped", "skipped", "skipped"]
    assert again[0].error == first[0].error


@pytest.mark.skipif(not CLI.is_file(), reason="no target/release/junctura (cargo build --release)")
def test_the_command_line_writes_the_same_files(meshes, local_run, results, tmp_path):
    folder, _ = meshes
    out, _, _ = local_run
    run = subprocess.run(
        [str(CLI), "batch", str(folder), "--out", str(tmp_path), "--workers", "2"],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    assert "1 failed" in run.stdout
    assert results(tmp_path) == results(out)


def test_a_bad_setting_stops_the_batch_before_it_starts(meshes, tmp_path):
    folder, _ = meshes
    with pytest.raises(junctura.JuncturaError, match="ray_count"):
        junctura.batch(folder, tmp_path / "out", ray_count=0)
    with pytest.raises(junctura.JuncturaError, match="format"):
        junctura.batch(folder, tmp_path / "out", format="xml")
    with pytest.raises(junctura.JuncturaError, match="no such file"):
        junctura.batch(tmp_path / "nothing", tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_junctura_imports_and_runs_a_batch_without_dask(meshes, tmp_path):
    folder, _ = meshes
    code = (
        "import sys\n"
        "sys.modules['dask'] = sys.modules['distributed'] = None\n"
        "import junctura\n"
        f"r = junctura.batch([{str(folder / 'four.off')!r}], {str(tmp_path)!r}, workers=1)\n"
        "print(r[0].status, r[0].junctions)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    status, junctions = run.stdout.split()
    assert status == "done" and int(junctions) >= 4


