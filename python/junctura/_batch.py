"""`junctura.batch`: many mesh files, one result file each and a summary, on local
processes or on a Dask cluster.

Each mesh is one task: `_native.batch_item` reads, analyses and rigs it and writes its
result file, exactly as `junctura batch` does (the same Rust code, the same file names
from `_native.batch_plan`, the same `summary.json` and `summary.csv` from
`_native.batch_summary`). Results are gathered as the tasks finish; a mesh that fails,
and a task that a cluster loses for good, is a "failed" record, never an exception.
"""

import concurrent.futures
import importlib.util
import multiprocessing
import os
import sys
import uuid
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from . import _native

_FIELDS = ("mesh", "result", "status", "vertices", "junctions", "joints", "seconds", "error")


@dataclass(frozen=True)
class BatchRecord:
    """What became of one mesh: a row of the batch's summary."""

    mesh: str
    """The mesh file."""
    result: str
    """Its result file."""
    status: str
    """"done" (analysed and written), "skipped" (its result was there) or "failed"."""
    vertices: int | None
    """Vertices of the mesh (None unless done)."""
    junctions: int | None
    """Junctions found (None unless done)."""
    joints: int | None
    """Joints of the skeleton (None unless done)."""
    seconds: float | None
    """Seconds to read, analyse, rig and write it (None unless done)."""
    error: str | None
    """Why it failed (None unless failed)."""


def _failed(mesh: str, result: str, error: BaseException) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(_FIELDS)
    row.update(mesh=mesh, result=result, status="failed", error=f"{type(error).__name__}: {error}")
    return row


def _blender_program(blender: bool | str | os.PathLike[str]) -> str | None:
    """The program for `blender`, resolved where the task runs: the path given, or this
    interpreter when it has bpy, or None (Rust looks on PATH)."""
    if blender is True:
        return sys.executable if importlib.util.find_spec("bpy") is not None else None
    return os.fspath(blender) if blender else None


def _run_one(mesh: str, result: str, options: dict[str, Any]) -> dict[str, Any]:
    """One task: one mesh into its result file; its summary row."""
    options = dict(options)
    blender = options.pop("blender")
    return _native.batch_item(
        mesh, result, blender=bool(blender), blender_program=_blender_program(blender), **options
    )


def _start_process(threads: int) -> None:
    """A local worker process: its share of the cores for the analysis (rayon reads the
    variable when it starts its threads, at the first analysis)."""
    os.environ.setdefault("RAYON_NUM_THREADS", str(threads))


def _on_dask(client: Any, plan: list[tuple[str, str]], options: dict[str, Any]) -> Iterable[tuple[int, dict[str, Any]]]:
    from distributed import as_completed

    run = uuid.uuid4().hex[:8]
    futures = {
        client.submit(_run_one, mesh, result, options, key=f"junctura-batch-{run}-{i}", pure=False): i
        for i, (mesh, result) in enumerate(plan)
    }
    for future in as_completed(futures):
        i = futures[future]
        try:
            row = future.result()
        except Exception as e:  # a lost task (KilledWorker), a missing junctura on a worker
            row = _failed(*plan[i], e)
        future.release()
        yield i, row


def _on_processes(plan: list[tuple[str, str]], options: dict[str, Any], workers: int) -> Iterable[tuple[int, dict[str, Any]]]:
    threads = max(1, (os.cpu_count() or 1) // workers)
    with concurrent.futures.ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_start_process,
        initargs=(threads,),
    ) as pool:
        futures = {pool.submit(_run_one, mesh, result, options): i for i, (mesh, result) in enumerate(plan)}
        for future in concurrent.futures.as_completed(futures):
            i = futures[future]
            try:
                row = future.result()
            except Exception as e:  # a worker process that died (BrokenProcessPool)
                row = _failed(*plan[i], e)
            yield i, row


def batch(
    paths: str | os.PathLike[str] | Iterable[str | os.PathLike[str]],
    out_dir: str | os.PathLike[str],
    client: Any = None,
    *,
    workers: int | None = None,
    format: Literal["json", "npz"] = "json",
    force: bool = False,
    blender: bool | str | os.PathLike[str] = False,
    ray_count: int = 30,
    cone_angle: float = 120.0,
    aggregate: Literal["median", "weighted_mean"] = "median",
    k_neighbors: int = 20,
    ray_seed: int = 0,
    progress: Callable[[BatchRecord], object] | None = None,
) -> list[BatchRecord]:
    """Analyse and rig many meshes, one result file each, as `junctura batch` does.

    Arguments:
        paths: mesh files (OFF, OBJ, PLY), and folders searched for them.
        out_dir: the results (`<name>.junctura.json` or `.npz`), `summary.json` and
            `summary.csv`, the same files as `junctura batch --out out_dir`.
        client: a `dask.distributed.Client`: each mesh is a task on its cluster (the
            workers need junctura installed and the paths readable and writable). None:
            local processes.
        workers: local processes when there is no client (None: one per core); each uses
            its share of the cores.
        format: "json" or "npz" (the per-vertex arrays for numpy.load).
        force: analyse again meshes whose result is there (otherwise they are skipped).
        blender: also read glTF, GLB, FBX and .blend files, through Blender: True (the
            interpreter running the task when it has bpy, else `blender` or a python3 with
            bpy on PATH), or the path of a `blender` executable or a Python with bpy.
        ray_count, cone_angle, aggregate, k_neighbors, ray_seed: as in analyze().
        progress: called with each record, in this process, as its mesh finishes.
    Returns:
        One record per mesh, in the order of the summary; failures are records.
    Raises:
        JuncturaError: an input that does not exist, two meshes with one result file, or a
            bad setting (before any mesh is analysed).
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    inputs = [os.fspath(p) for p in paths]
    settings: dict[str, Any] = {
        "ray_count": ray_count,
        "cone_angle": cone_angle,
        "aggregate": aggregate,
        "k_neighbors": k_neighbors,
        "ray_seed": ray_seed,
    }
    plan = _native.batch_plan(inputs, out_dir, format=format, blender=bool(blender), **settings)
    if workers is not None and workers < 1:
        raise _native.JuncturaError(f"workers = {workers} is invalid: expected an integer >= 1 or None")
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    options = {"format": format, "force": force, "blender": blender, **settings}
    rows: list[dict[str, Any] | None] = [None] * len(plan)
    if plan:
        if client is not None:
            finished = _on_dask(client, plan, options)
        else:
            finished = _on_processes(plan, options, min(workers or os.cpu_count() or 1, len(plan)))
        for i, row in finished:
            rows[i] = row
            if progress is not None:
                progress(BatchRecord(**row))
    done = [r for r in rows if r is not None]
    _native.batch_summary(out_dir, done)
    return [BatchRecord(**r) for r in done]
