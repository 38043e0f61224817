"""Sweeps on dask.distributed: 2 workers = 1 worker = in process; an interrupted sweep resumes without
recomputing a chunk; a worker killed mid-sweep loses and duplicates no run. tests/data/exp_tiny.toml:
8 runs of 150 s in 4 chunks of 2 (chunk_runs = 1 where more chunks in flight are wanted)."""

import os
import signal
from pathlib import Path

import numpy as np
import pytest

from layline import experiment as ex
from layline.errors import ConfigError
from layline.experiment.sweep import read_chunk

pytestmark = pytest.mark.slow
DATA = Path(__file__).parents[1] / "data"
VARS = ("run_payoff", "dmg", "x1", "y1", "tacks", "tack_time", "finish_time")


@pytest.fixture(scope="module")
def tiny():
    return ex.load_experiment(DATA / "exp_tiny.toml")


@pytest.fixture(scope="module")
def reference(tiny):
    return ex.run_experiment(tiny)  # in this process, one batch


@pytest.fixture(scope="module")
def client2():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()


def _same(a, b):
    for v in VARS:
        np.testing.assert_array_equal(a.dataset[v].values, b.dataset[v].values, err_msg=v)


def _chunks(d: Path):
    return sorted((d / "chunks").glob("chunk-*.nc"))


def _log(d: Path):
    return (d / "chunks.log").read_text().splitlines()


def test_two_workers_equal_one_worker(tiny, reference, client2, tmp_path):
    two = ex.sweep(tiny, tmp_path / "two", client=client2)
    one = ex.sweep(tiny, tmp_path / "one", workers=1)  # its own LocalCluster with a single worker
    _same(two, reference)
    _same(one, reference)
    assert len(_chunks(tmp_path / "two")) == 4 and (tmp_path / "two" / "results.nc").is_file()
    assert np.ptp(reference.dataset["run_payoff"].values) > 0  # the runs are not all alike


def test_interrupted_sweep_resumes_without_recomputing(tiny, reference, client2, tmp_path):
    d = tmp_path / "s"
    assert ex.sweep(tiny, d, client=client2, stop_after=2) is None
    first = {p.name: p.stat().st_mtime_ns for p in _chunks(d)}
    assert 2 <= len(first) < 4
    with pytest.raises(ConfigError, match="--resume"):
        ex.sweep(tiny, d, client=client2)  # not without --resume
    seen = []
    res = ex.sweep(tiny, d, client=client2, resume=True, progress=lambda *a: seen.append(a))
    _same(res, reference)
    assert seen[0] == (len(first), 4, 2 * len(first), 8)  # the resumed sweep starts from the written chunks
    after = {p.name: p.stat().st_mtime_ns for p in _chunks(d)}
    assert len(after) == 4 and all(after[k] == v for k, v in first.items())
    lines = _log(d)
    assert sorted(lines) == sorted(set(lines)) and len(lines) == 4  # every chunk written exactly once
    # a different experiment in the same directory is refused
    other = tiny.model_copy(update={"chunk_runs": 3})
    with pytest.raises(ConfigError, match="another sweep"):
        ex.sweep(other, d, client=client2, resume=True)


def test_killed_sweep_process_resumes(tiny, reference, tmp_path):
    """The CLI process stops after one chunk (--stop-after, as a kill would leave it), then --resume."""
    from layline.cli import main

    d = tmp_path / "k"
    exp_file = DATA / "exp_tiny.toml"
    assert main(["sweep", str(exp_file), "-o", str(d), "--workers", "1", "--stop-after", "1"]) == 0
    assert len(_chunks(d)) == 1
    assert main(["sweep", str(exp_file), "-o", str(d), "--workers", "1", "--resume"]) == 0
    assert len(_log(d)) == 4 == len(set(_log(d)))
    res = ex.sweep(tiny, d, resume=True)  # all chunks there: nothing to sail, no cluster
    _same(res, reference)


def test_killed_worker_loses_and_duplicates_nothing(tiny, reference, client2, tmp_path):
    exp = tiny.model_copy(update={"chunk_runs": 1})
    pids = client2.run(os.getpid)
    victim = sorted(pids.values())[0]
    killed = []

    def progress(done, total, runs, n):
        if done >= 1 and not killed:
            os.kill(victim, signal.SIGKILL)  # the nanny restarts it; its tasks are rescheduled
            killed.append(done)

    d = tmp_path / "w"
    res = ex.sweep(exp, d, client=client2, progress=progress)
    assert killed and killed[0] < 8
    _same(res, reference)
    runs = np.concatenate(
        [read_chunk(p, ex.experiment_hash(exp), i, i + 1)["run"] for i, p in enumerate(_chunks(d))]
    )
    assert sorted(runs.tolist()) == list(range(8))
    assert len(_log(d)) == 8 == len(set(_log(d)))
    client2.wait_for_workers(2, timeout=60)
