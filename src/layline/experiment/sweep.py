"""The sweep: an experiment's runs in chunks on dask.distributed, each finished chunk written, resumable.

A chunk is sailed by a worker (:func:`layline.experiment.batch.sail_chunk`) and written atomically
to ``DIR/chunks`` as it finishes, with the experiment's hash, so an interrupted sweep resumes without
recomputing or losing chunks (DESIGN §7). The local cluster is in-process unless a scheduler address
is given (``--scheduler`` or ``DASK_SCHEDULER_ADDRESS``).
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr

from layline.errors import ConfigError
from layline.experiment.assembly import ExperimentResult, assemble
from layline.experiment.batch import concat_summaries, sail_chunk
from layline.experiment.design import n_runs
from layline.experiment.schema import Experiment, exp_payload, experiment_hash
from layline.files import write_text, write_with


def _chunk_path(out_dir: Path, i: int) -> Path:
    return out_dir / "chunks" / f"chunk-{i:05d}.nc"


def _write_chunk(path: Path, s: dict, digest: str, i: int) -> None:
    ds = xr.Dataset(
        {k: (("run",) + tuple(f"{k}_{j}" for j in range(v.ndim - 1)), v) for k, v in s.items() if k != "run"},
        coords={"run": s["run"]},
    )
    ds.attrs.update(experiment_hash=digest, chunk=i)
    _write_local(path, ds, f"chunk {i}")


def _write_local(path: Path, ds: xr.Dataset, what: str) -> None:
    """Write a dataset held in memory with a lock of this process. With a ``distributed`` client as the default
    scheduler, xarray takes a lock on the scheduler for every write (a round trip, and a Ctrl-C during it left
    the driver waiting on that lock for ever: issue 21); the data here is in memory, so no lock is shared."""
    import dask

    with dask.config.set(scheduler="synchronous"):
        write_with(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"), what)


def read_chunk(path: Path, digest: str, start: int, stop: int) -> dict | None:
    try:
        ds = xr.load_dataset(path, engine="netcdf4")
    except Exception:  # a broken file counts as not done
        return None
    run = ds["run"].values
    if ds.attrs.get("experiment_hash") != digest or not np.array_equal(run, np.arange(start, stop)):
        return None
    out = {"run": run.astype(np.int64)}
    for k in ds.data_vars:
        out[k] = ds[k].values
    return out


def sweep(
    exp: Experiment,
    out_dir: str | Path,
    *,
    client=None,
    workers: int = 1,
    scheduler: str | None = None,
    resume: bool = False,
    chunk_runs: int | None = None,
    stop_after: int | None = None,
    progress: Callable[[int, int, int, int], None] | None = None,
) -> ExperimentResult | None:
    """Sail an experiment in chunks on dask.distributed; each finished chunk is written to DIR/chunks.

    ``client``: an existing ``distributed.Client``; else ``scheduler`` (or the dask config's
    ``scheduler-address``, i.e. ``DASK_SCHEDULER_ADDRESS``) to connect to, else an in-process
    ``LocalCluster`` of ``workers`` single-threaded worker processes. ``resume`` skips chunks already
    written (a directory holding another experiment's chunks is an error). ``stop_after``: stop after
    writing that many chunks in this call (returns None; for testing interruption). ``progress(chunks_done,
    n_chunks, runs_done, n_runs)`` is called as chunks finish. Writes DIR/results.nc and returns the result.
    """
    out_dir = Path(out_dir)
    (out_dir / "chunks").mkdir(parents=True, exist_ok=True)
    n = n_runs(exp)
    size = chunk_runs or exp.chunk_runs
    bounds = [(i, min(i + size, n)) for i in range(0, n, size)]
    digest = experiment_hash(exp)
    manifest = {
        "experiment": exp.name,
        "experiment_hash": digest,
        "n_runs": n,
        "chunk_runs": size,
        "n_chunks": len(bounds),
    }
    mpath = out_dir / "manifest.json"
    existing = sorted((out_dir / "chunks").glob("chunk-*.nc"))
    if mpath.is_file():
        old = json.loads(mpath.read_text())
        if old != manifest and (resume or existing):
            raise ConfigError(
                f"{out_dir}: holds the chunks of another sweep ({old.get('experiment')!r}, "
                f"{old.get('n_runs')} runs in chunks of {old.get('chunk_runs')}): expected the same "
                "experiment and chunk size to resume, or another output directory"
            )
    if existing and not resume:
        raise ConfigError(
            f"{out_dir}: {len(existing)} finished chunks are there already: pass --resume to "
            "finish that sweep, or choose another output directory"
        )
    write_text(mpath, json.dumps(manifest, indent=1), "the sweep manifest")
    parts: dict[int, dict] = {}
    if resume:
        for i, (a, b) in enumerate(bounds):
            p = _chunk_path(out_dir, i)
            if p.is_file():
                got = read_chunk(p, digest, a, b)
                if got is not None:
                    parts[i] = got
    todo = [i for i in range(len(bounds)) if i not in parts]
    done_runs = sum(bounds[i][1] - bounds[i][0] for i in parts)
    if progress is not None:
        progress(len(parts), len(bounds), done_runs, n)
    own = None
    if todo:
        from distributed import Client, as_completed

        if client is None:
            import dask

            address = scheduler or dask.config.get("scheduler-address", None)
            if address:
                own = client = connect(address)
            else:
                from distributed import LocalCluster

                # a failed chunk's error reaches the caller as its exception: the workers' own log of it
                # (dask's "Compute Failed" block) is silenced
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=logging.ERROR)
                own = client = Client(cluster, set_as_default=False)  # ours: not the caller's dask scheduler
        futs = {}
        try:
            session = os.urandom(4).hex()  # a cancelled future of an earlier call must not be reused
            # the payload (the experiment's validated tables) is small: it travels with each task rather
            # than by a broadcast scatter, which waits on every worker (a worker busy compiling or still
            # running a cancelled chunk of an earlier call can hold it for minutes)
            payload = exp_payload(exp)
            futs = {
                client.submit(
                    sail_chunk,
                    payload,
                    bounds[i][0],
                    bounds[i][1],
                    1,
                    pure=False,
                    key=f"layline-{digest}-chunk-{i:05d}-{session}",
                ): i
                for i in todo
            }
            written = 0
            log_path = out_dir / "chunks.log"
            for fut in as_completed(futs, loop=client.loop):  # the client is not the default one
                i = futs[fut]
                s = fut.result()
                _write_chunk(_chunk_path(out_dir, i), s, digest, i)
                with contextlib.suppress(OSError), open(log_path, "a", encoding="utf-8") as fh:  # a log only
                    fh.write(f"chunk {i} runs {bounds[i][0]}-{bounds[i][1] - 1} written\n")
                parts[i] = s
                written += 1
                done_runs += bounds[i][1] - bounds[i][0]
                if progress is not None:
                    progress(len(parts), len(bounds), done_runs, n)
                if stop_after is not None and written >= stop_after and len(parts) < len(bounds):
                    for f in futs:
                        f.cancel()
                    return None
        except BaseException:
            # Ctrl-C or a failed chunk: the chunks written stay; the rest is cancelled, and a cluster of
            # our own is closed within milliseconds with its shutdown noise silenced (issue 21)
            for f in futs:
                f.cancel()
            if own is not None:
                _quiet_close(own)
                own = None
            raise
        finally:
            if own is not None:
                cluster = getattr(own, "cluster", None)
                own.close()
                if cluster is not None:
                    cluster.close()
    res = assemble(exp, concat_summaries([parts[i] for i in range(len(bounds))]))
    ds = res.dataset.copy()
    for v in list(ds.variables):
        if ds[v].dtype == object:
            ds[v] = ds[v].astype(str)
    _write_local(out_dir / "results.nc", ds, "the sweep results")
    return res


CONNECT_TIMEOUT_S = 3.0  # a scheduler that does not answer in this time is not there


def connect(address: str, timeout_s: float = CONNECT_TIMEOUT_S):
    """A ``distributed.Client`` on a scheduler address; one ConfigError line within ``timeout_s`` when the
    text is not an address or nobody answers there (``distributed`` alone retries for 30 s, then raises an
    ``OSError`` through a traceback)."""
    import re

    from layline.errors import field_error

    text = address.strip()
    if not re.fullmatch(r"(?:(?:tcp|tls|ws|wss|inproc|ucx)://)?[\w.\-\[\]:]+:\d{1,5}", text):
        raise field_error("--scheduler", address, "a dask scheduler address such as tcp://127.0.0.1:8786")
    from distributed import Client

    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL)
    try:
        return Client(text, timeout=f"{timeout_s:g}s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        why = " ".join(str(exc).split())[:160] or type(exc).__name__
        raise ConfigError(f"--scheduler = {address!r}: no dask scheduler answers there within {timeout_s:g} s "
                          f"({why}): expected a running scheduler (`dask scheduler`), or no --scheduler for a "
                          "local cluster") from None


def _quiet_close(client) -> None:
    """Close a client and its local cluster at once, after an interruption, without dask's shutdown tracebacks.

    A worker busy in a compiled chunk cannot hear a polite close (that waited for the chunk, seconds): the
    local worker processes are killed first (each nanny's process), then the cluster closes in milliseconds.
    """
    import signal

    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL)
    cluster = getattr(client, "cluster", None)
    for nanny in list(getattr(cluster, "workers", {}).values()):
        pid = getattr(getattr(getattr(nanny, "process", None), "process", None), "pid", None)
        if pid:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(BaseException):
        client.close(timeout=1)
    if cluster is not None:
        with contextlib.suppress(BaseException):
            cluster.close(timeout=1)
