"""junctura.batch on a two-worker Dask LocalCluster (processes): the local run's results,
a task whose worker dies run again, and a task lost for good a failed record."""

import json
import os
import sys
from pathlib import Path

import pytest

import junctura

distributed = pytest.importorskip("distributed")


class KillWorkerOnce(distributed.WorkerPlugin):
    """Ends the worker process the first time any worker starts a task (a marker file
    says it happened), as a crash or an out-of-memory kill would."""

    def __init__(self, marker):
        self.marker = marker

    def transition(self, key, start, finish, **kwargs):
        if finish == "executing" and not os.path.exists(self.marker):
            with open(self.marker, "w"):
                pass
            os._exit(1)


def local_cluster():
    return distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        env={"RAYON_NUM_THREADS": "1"},
    )


def test_a_dask_cluster_gives_the_local_results(meshes, local_run, results, tmp_path):
    folder, _ = meshes
    out, local, _ = local_run
    with local_cluster() as cluster, distributed.Client(cluster) as client:
        records = junctura.batch(folder, tmp_path, client=client)
    assert [(r.mesh, r.status, r.junctions, r.joints, r.error) for r in records] == [
        (r.mesh, r.status, r.junctions, r.joints, r.error) for r in local
    ]
    assert results(tmp_path) == results(out)


def test_a_task_whose_worker_dies_runs_again(meshes, local_run, results, tmp_path):
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    folder, _ = meshes
    _, local, _ = local_run
    marker = tmp_path / "killed"
    with local_cluster() as cluster, distributed.Client(cluster) as client:
        client.register_plugin(KillWorkerOnce(str(marker)))
        records = junctura.batch(folder, tmp_path / "out", client=client)
    assert marker.exists(), "no worker was killed"
    assert [(r.status, r.junctions) for r in records] == [(r.status, r.junctions) for r in local]


def test_a_task_lost_for_good_is_a_failed_record(meshes, tmp_path):
    import cloudpickle
    import dask

    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    folder, _ = meshes
    marker = tmp_path / "killed"
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with local_cluster() as cluster, distributed.Client(cluster) as client:
            client.register_plugin(KillWorkerOnce(str(marker)))
            records = junctura.batch(folder, tmp_path / "out", client=client)
    lost = [r for r in records if r.error and "KilledWorker" in r.error]
    assert lost, records
    assert all(r.status == "failed" for r in lost)
    others = [r for r in records if r not in lost]
    assert all(r.status == "done" or Path(r.mesh).name == "broken.off" for r in others), others
    rows = json.loads((tmp_path / "out" / "summary.json").read_text())["meshes"]
    assert [(m["status"], m["error"]) for m in rows] == [(r.status, r.error) for r in records]
