"""Assembly: the results of an experiment (dataset, payoff matrices, probabilities) from its runs' summaries.

Each run's payoff (:class:`layline.experiment.schema.Payoff`) is placed on the grid factors x
alternatives x outcomes x replicates; a payoff matrix per factor combination is the mean over the
replicates (with Monte-Carlo standard errors), its columns the outcomes or, with a classifier, the
classes of the replicates with their frequencies as the probabilities. ``run_experiment`` sails
every run (in this process or on a ``dask.distributed`` client) and assembles them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from layline import scenario as scn
from layline.decision import PayoffMatrix, decide_all, finish_ranks, payoff_dmg, reference_dmg
from layline.errors import ConfigError
from layline.events import STATUS_NAMES
from layline.experiment.batch import concat_summaries, sail, sail_chunk
from layline.experiment.design import combos, design, n_replicates, n_runs
from layline.experiment.schema import Experiment, exp_payload, payoff_end_s


@dataclass
class ExperimentResult:
    """An experiment's results: the dataset, one payoff matrix per factor combination, the probabilities."""

    experiment: Experiment
    dataset: xr.Dataset
    matrices: dict[tuple, PayoffMatrix]  # key: the factor levels, in factor order
    probabilities: tuple[float, ...] | None
    summaries: dict[str, np.ndarray]

    def combination(self, key: tuple) -> dict:
        return {f.name: v for f, v in zip(self.experiment.factors, key, strict=True)}

    def decide(self, key: tuple = (), probabilities=None, **kw):
        """``decision.decide_all`` on one factor combination's matrix (default probabilities: the "
        "experiment's)."""
        p = probabilities if probabilities is not None else self.probabilities
        return decide_all(self.matrices[key], p, **kw)


def _classify(exp: Experiment, twd: np.ndarray) -> np.ndarray:
    """Class index per run (len(classes) = other) from TWD samples [deg] at reference_s, times_s..."""
    cl = exp.classifier
    d = np.diff(twd, axis=1)
    d = (d + 180.0) % 360.0 - 180.0
    out = np.full(twd.shape[0], len(cl.classes), dtype=np.int64)
    for c in range(len(cl.classes) - 1, -1, -1):
        lo = np.asarray(cl.classes[c].min_deg)
        hi = np.asarray(cl.classes[c].max_deg)
        ok = np.all((d >= lo) & (d < hi), axis=1)
        out[ok] = c
    return out


def _run_payoffs(exp: Experiment, s: dict, grid_shape: tuple, idx: tuple) -> np.ndarray:
    """The payoff of each run (placed in the grid of factors x alternatives x outcomes x replicates)."""
    p = exp.payoff
    base = scn.scenario_from_dict(exp.base_scenario, where="base")
    t_end = payoff_end_s(exp, base)
    dmg = np.full(grid_shape, np.nan)
    dmg[idx] = s["dmg"]
    ft = np.full(grid_shape, np.nan)
    ft[idx] = s["finish_time"]
    u0 = np.full(grid_shape, np.nan)
    u0[idx] = s["u0"]
    present = np.zeros(grid_shape, dtype=bool)
    present[idx] = True
    dnf = p.dnf_elapsed_s if p.dnf_elapsed_s is not None else base.simulation.duration_s
    if p.kind == "dmg_eq6":
        ref_s = p.dmg_ref_s if p.dmg_ref_s is not None else t_end - p.t0_s
        out = np.full(grid_shape, np.nan)
        for ix in zip(*np.nonzero(present), strict=True):
            out[ix] = payoff_dmg(dmg[ix], reference_dmg(u0[ix], ref_s))
        return out
    elapsed = np.where(np.isfinite(ft), ft, dnf)
    if p.kind == "elapsed":
        out = np.where(present, -elapsed, np.nan)
        return out
    a_axis = len(exp.factors)
    if p.kind == "rank":
        moved = np.moveaxis(ft, a_axis, -1)
        pres = np.moveaxis(present, a_axis, -1)
        ranks = np.full(moved.shape, np.nan)
        for ix in np.ndindex(moved.shape[:-1]):
            if pres[ix].all():
                ranks[ix] = -finish_ranks(moved[ix])
        return np.moveaxis(ranks, -1, a_axis)
    # gain over a reference alternative
    r = [a.name for a in exp.alternatives].index(p.reference)
    meas = dmg if p.measure == "dmg" else -elapsed
    ref = np.take(meas, [r], axis=a_axis)
    return np.where(present, meas - ref, np.nan)


def assemble(exp: Experiment, s: dict) -> ExperimentResult:
    """The dataset and payoff matrices from the per-run summaries of every run of the design."""
    if s["run"].size != n_runs(exp) or not np.array_equal(s["run"], np.arange(n_runs(exp))):
        raise ConfigError(f"experiment {exp.name}: {s['run'].size} runs sailed: expected all {n_runs(exp)}")
    fac = exp.factors
    nrep = max(n_replicates(o) for o in exp.outcomes)
    shape = tuple(len(f.levels) for f in fac) + (len(exp.alternatives), len(exp.outcomes), nrep)
    specs = design(exp)
    idx = tuple(
        np.array(v, dtype=np.int64)
        for v in zip(*[(*rs.combo, rs.alternative, rs.outcome, rs.replicate) for rs in specs], strict=True)
    )
    dims = tuple(f.name for f in fac) + ("alternative", "run_outcome", "replicate")
    coords = {f.name: list(f.levels) for f in fac}
    coords.update(
        alternative=[a.name for a in exp.alternatives],
        run_outcome=[o.name for o in exp.outcomes],
        replicate=np.arange(nrep),
    )
    ds = xr.Dataset(coords=coords)

    def grid(v, fill=np.nan, dtype=float):
        g = np.full(shape + s[v].shape[1:], fill, dtype=dtype)
        g[idx] = s[v]
        return g

    for v in ("u0", "dmg", "finish_time", "x0", "y0", "x1", "y1"):
        ds[v] = (dims, grid(v))
    ds["status"] = (dims, grid("status", -1, np.int64))
    ds["tacks"] = (dims, grid("tacks", -1, np.int64))
    ds["tack_time"] = (dims + ("tack",), grid("tack_time"))
    ds["tack_why"] = (dims + ("tack",), grid("tack_why"))
    pay = _run_payoffs(exp, s, shape, idx)
    ds["run_payoff"] = (dims, pay)
    ds["u0"].attrs["units"] = "m s-1"
    ds["dmg"].attrs.update(units="m", long_name="distance made good toward the mark, t0 to t_end")
    ds.attrs.update(
        experiment=exp.name,
        payoff_kind=exp.payoff.kind,
        experiment_text=exp.text,
        status_names=",".join(STATUS_NAMES),
    )
    fdims = tuple(f.name for f in fac)
    a_ax = len(fac)
    # matrix columns: the outcomes, or the classes of the classified replicates
    probs: tuple[float, ...] | None = None
    if exp.classifier is not None:
        cls = _classify(exp, s["twd_class"])
        rep_cls = np.full(nrep, -1, dtype=np.int64)
        first = [rs.index for rs in specs if rs.combo == specs[0].combo and rs.alternative == 0]
        rep_cls[:] = cls[first]
        names = [c.name for c in exp.classifier.classes] + ["other"]
        counts = np.bincount(rep_cls, minlength=len(names))
        keep = [c for c in range(len(names)) if counts[c] > 0]
        ds["replicate_class"] = (("replicate",), np.array([names[c] for c in rep_cls], dtype=object))
        col_names = [names[c] for c in keep]
        vals = np.full(shape[: a_ax + 1] + (len(keep),), np.nan)
        ses = np.full_like(vals, np.nan)
        for m, c in enumerate(keep):
            sel = pay[..., 0, :][..., rep_cls == c]
            vals[..., m] = sel.mean(axis=-1)
            nn = sel.shape[-1]
            ses[..., m] = sel.std(axis=-1, ddof=1) / math.sqrt(nn) if nn > 1 else 0.0
        probs = tuple(float(counts[c] / nrep) for c in keep)
        has_se = True
    else:
        col_names = [o.name for o in exp.outcomes]
        with np.errstate(invalid="ignore"):
            vals = np.nanmean(pay, axis=-1)
        reps = np.array([n_replicates(o) for o in exp.outcomes])
        ses = np.zeros_like(vals)
        has_se = bool(np.any(reps > 1))
        for k, r in enumerate(reps):
            if r > 1:
                ses[..., k] = np.nanstd(pay[..., k, :r], axis=-1, ddof=1) / math.sqrt(r)
        if exp.outcomes[0].probability is not None:
            probs = tuple(float(o.probability) for o in exp.outcomes)
    ds = ds.assign_coords(outcome=col_names)
    ds["payoff"] = (fdims + ("alternative", "outcome"), vals)
    if has_se:
        ds["payoff_stderr"] = (fdims + ("alternative", "outcome"), ses)
    if probs is not None:
        ds["probability"] = (("outcome",), np.array(probs))
        ds["probability"].attrs["source"] = "estimated from the replicates" if exp.classifier else "given"
    matrices = {}
    for c in combos(exp):
        key = tuple(f.levels[j] for f, j in zip(fac, c, strict=True))
        name = ", ".join(f"{f.name}={v}" for f, v in zip(fac, key, strict=True)) or exp.name
        matrices[key] = PayoffMatrix(
            tuple(a.name for a in exp.alternatives),
            tuple(col_names),
            vals[c],
            ses[c] if has_se else None,
            name=name,
        )
    return ExperimentResult(exp, ds, matrices, probs, s)


def run_experiment(exp: Experiment, client=None, chunks: int | None = None, progress=None) -> ExperimentResult:
    """Sail every run of the experiment and assemble the results.

    Without a client all runs sail in this process, as one batch per course (``chunks`` = runs per
    batch to bound memory). With a ``dask.distributed`` client, chunks of ``chunks`` (default
    ``exp.chunk_runs``) runs go to the workers.
    """
    n = n_runs(exp)
    if client is not None:
        size = chunks or exp.chunk_runs
        futs = [client.submit(sail_chunk, exp_payload(exp), i, min(i + size, n), pure=False) for i in range(0, n, size)]
        parts = client.gather(futs)
        return assemble(exp, concat_summaries(parts))
    size = chunks or n
    parts = [sail(exp, range(i, min(i + size, n)), progress=progress)[0] for i in range(0, n, size)]
    return assemble(exp, concat_summaries(parts))
