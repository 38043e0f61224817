"""The design of an experiment: its runs (factors x alternatives x outcomes x replicates), scenarios, wind seeds.

Runs are numbered in a fixed order: factor combination (the full factorial, first factor slowest),
alternative, outcome, replicate. Common random numbers (DESIGN §3.10): replicate r of a Monte-Carlo
outcome has the wind seed ``SeedSequence(S).spawn(N)[r]`` in every alternative and factor
combination, so alternatives are compared in the same winds.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from itertools import product

import numpy as np

from layline.experiment.schema import Experiment, Outcome, merge_tables, set_field


@dataclass(frozen=True)
class RunSpec:
    """One run of the design: indices of its factor levels, alternative, outcome and replicate."""

    index: int
    combo: tuple[int, ...]
    alternative: int
    outcome: int
    replicate: int


def combos(exp: Experiment) -> list[tuple[int, ...]]:
    """The factor-level index tuples of the full factorial (one empty tuple without factors)."""
    return list(product(*[range(len(f.levels)) for f in exp.factors]))


def n_replicates(o: Outcome) -> int:
    return o.monte_carlo.replicates if o.monte_carlo is not None else 1


def design(exp: Experiment) -> list[RunSpec]:
    """Every run, in a fixed order: factor combination, alternative, outcome, replicate."""
    out = []
    for c in combos(exp):
        for a in range(len(exp.alternatives)):
            for k, o in enumerate(exp.outcomes):
                for r in range(n_replicates(o)):
                    out.append(RunSpec(len(out), c, a, k, r))
    return out


def n_runs(exp: Experiment) -> int:
    return len(combos(exp)) * len(exp.alternatives) * sum(n_replicates(o) for o in exp.outcomes)


def run_spec(exp: Experiment, i: int) -> RunSpec:
    """The i-th run of ``design(exp)`` without building the whole list."""
    reps = [n_replicates(o) for o in exp.outcomes]
    per_alt = sum(reps)
    per_combo = per_alt * len(exp.alternatives)
    cs = combos(exp)
    c, rest = divmod(i, per_combo)
    a, rest = divmod(rest, per_alt)
    k = 0
    while rest >= reps[k]:
        rest -= reps[k]
        k += 1
    return RunSpec(i, cs[c], a, k, rest)


def variant(exp: Experiment, rs: RunSpec) -> dict:
    """The scenario table of a run: base + factor levels + the alternative's overrides + the outcome's "
    "wind."""
    d = copy.deepcopy(exp.base_scenario)
    for f, j in zip(exp.factors, rs.combo, strict=True):
        set_field(d, f.field, f.levels[j])
    for path, v in exp.alternatives[rs.alternative].overrides.items():
        set_field(d, path, v)
    d["wind"] = merge_tables(d.get("wind", {}), exp.outcomes[rs.outcome].wind)
    return d


def wind_seed(exp: Experiment, rs: RunSpec, sim_seed: int):
    """The wind's seed: the replicate's child SeedSequence (common to every alternative), else the "
    "scenario's."""
    o = exp.outcomes[rs.outcome]
    if o.monte_carlo is None:
        return sim_seed
    # the replicate-th child of SeedSequence(seed).spawn(replicates), made directly (spawning all of them
    # for every run cost 20 ms a run at 5000 replicates)
    return np.random.SeedSequence(o.monte_carlo.seed, spawn_key=(rs.replicate,))


def check(exp: Experiment) -> None:
    """Reject what a sweep's build would, before any worker starts (``layline validate`` and ``layline sweep``):
    ``scenario.check`` (the course laid, a gridded wind's file read and covering the course, a wind at every
    start) on the base scenario with every factor level, alternative and outcome, each at least once (the
    k-th check takes level k of every factor, alternative k and outcome k, wrapped), not their product."""
    from layline import scenario as scn
    from layline.errors import ConfigError

    n = max([len(exp.alternatives), len(exp.outcomes), *[len(f.levels) for f in exp.factors]])
    seen = set()
    for k in range(n):
        rs = RunSpec(0, tuple(k % len(f.levels) for f in exp.factors), k % len(exp.alternatives),
                     k % len(exp.outcomes), 0)
        key = (rs.combo, rs.alternative, rs.outcome)
        if key in seen:
            continue
        seen.add(key)
        parts = [f"{f.name}={f.levels[j]!r}" for f, j in zip(exp.factors, rs.combo, strict=True)]
        parts += [f"alternative {exp.alternatives[rs.alternative].name}", f"outcome {exp.outcomes[rs.outcome].name}"]
        where = f"{exp.name} ({', '.join(parts)})"
        sc = scn.scenario_from_dict(variant(exp, rs), where=where)
        try:
            scn.check(sc)
        except ConfigError as exc:
            if str(exc).startswith(f"{where}:"):
                raise
            raise ConfigError(f"{where}: {exc}") from None
