"""The example sweep on a Dask LocalCluster with worker processes, sending
pickled Problem objects, gives exactly the in-process results."""

import importlib.util

import numpy as np
import pytest

from conftest import ROOT

distributed = pytest.importorskip("dask.distributed")

# Worker processes take seconds to start: `./test.sh --quick` skips these.
pytestmark = pytest.mark.slow


def load_example():
    path = ROOT / "crates" / "rlsp-py" / "examples" / "dask_sweep.py"
    spec = importlib.util.spec_from_file_location("dask_sweep", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_sweep_on_worker_processes_equals_in_process():
    example = load_example()
    cell_list = example.cells()
    assert len(cell_list) == 12
    local = [example.run_cell(*c) for c in cell_list]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        remote = example.sweep(client, cell_list)
        workers = client.run(lambda: __import__("os").getpid())
    assert len(set(workers.values())) == 2
    for a, b in zip(local, remote):
        assert (a["problem"], a["horizon"], a["seed"], a["steps"]) == (b["problem"], b["horizon"], b["seed"], b["steps"])
        assert a["log_likelihood"] == b["log_likelihood"]
        np.testing.assert_array_equal(a["theta"], b["theta"])


def slow_cell(problem, horizon, seed):
    """A cell slow enough that a worker dies in the middle of one; returns
    the result object itself, pickled back from the worker."""
    import time

    time.sleep(0.4)
    return problem.infer(horizon=horizon, seed=seed)


def test_a_sweep_survives_a_worker_killed_midway():
    import os
    import signal

    example = load_example()
    cell_list = example.cells()
    local = [p.infer(horizon=h, seed=s) for p, h, s in cell_list]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        futures = [client.submit(slow_cell, p, h, s, pure=False) for p, h, s in cell_list]
        distributed.wait(futures, return_when="FIRST_COMPLETED")
        before = client.run(os.getpid)
        victim = sorted(before.values())[0]
        os.kill(victim, signal.SIGKILL)
        remote = client.gather(futures)
        after = client.run(os.getpid)
    # The killed worker's cells ran again elsewhere (or on its restart).
    assert victim not in after.values()
    assert len(remote) == len(local) == 12
    for a, b in zip(local, remote):
        assert isinstance(b, type(a))
        assert a.log_likelihood == b.log_likelihood
        np.testing.assert_array_equal(a.theta, b.theta)
