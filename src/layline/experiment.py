"""Experiments: factorial designs of alternatives x weather outcomes, sailed as batches; payoffs; sweeps.

An experiment file (TOML) declares

* ``base``: a scenario file (path relative to the experiment file) or an inline scenario table;
* ``[[factors]]``: ``name``, ``field`` (a scenario field path, e.g. ``wind.tws_ms`` or
  ``boats.*.strategy.awa_up_deg``) and ``levels`` — the design is their full factorial;
* ``[[alternatives]]``: ``name`` and ``overrides`` (field path -> value), e.g. the navigator's
  response to the first header ``{"strategy.override" = "tack"}`` (seed §6.1: A1 tack, A2 do not
  tack, A3 delay);
* ``[[outcomes]]``: ``name`` and ``wind`` (a table merged into the base ``[wind]``: a named weather
  scenario), with an optional ``probability``; or ``monte_carlo = {replicates = N, seed = S}``:
  N replicates of a stochastic wind. Common random numbers: replicate r has the wind seed
  ``SeedSequence(S).spawn(N)[r]`` in every alternative and factor combination (DESIGN §3.10);
* ``[classifier]`` (optional, with one Monte-Carlo outcome): replicates are put into named classes by
  the wind direction change between given times (e.g. S1–S4-like bins), and the class frequencies
  are the estimated outcome probabilities;
* ``[payoff]``: ``kind = "dmg_eq6"`` (seed eq. 6 on the distance made good toward the mark from
  ``t0_s`` to ``t_end_s``, DMG* = u0 x ``dmg_ref_s``), ``"elapsed"``, ``"rank"`` or ``"gain_over"``
  (a ``reference`` alternative, ``measure = "dmg"`` or ``"elapsed"``).

Field paths: the first part is ``simulation``, ``wind``, ``course`` or ``boats``; ``boats.*.x`` sets x
on every boat, ``boats.NAME.x`` or ``boats.K.x`` on one; ``strategy.x``, ``helmsman.x``, ``trimmer.x``,
``start.x`` and ``yacht`` are short for ``boats.*.…``. Setting ``*_ms`` drops a ``*_kn`` sibling and
vice versa. Every variant scenario is validated; a bad path, value or probability is one
``ConfigError`` line naming the field.

Runs x boats flatten into one boat list and sail in one ``race.run`` call per course (``run_experiment``),
or in chunks on ``dask.distributed`` (``sweep``) with each finished chunk written atomically so an
interrupted sweep resumes without recomputing or losing chunks. ``casestudy`` is the seed's §6.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import hashlib
import json
import logging
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path
from typing import Any, Literal

import numpy as np
import xarray as xr
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from layline import scenario as scn
from layline.course import target_point
from layline.crew.navigator import EV_TACK
from layline.decision import (
    PayoffMatrix,
    decide_all,
    finish_ranks,
    payoff_dmg,
    reference_dmg,
)
from layline.errors import ConfigError
from layline.files import write_text, write_with
from layline.inputs import parse_toml, read_text, read_toml, validation_message
from layline.race import STATUS_NAMES, V_TARGET
from layline.race import run as race_run
from layline.wind import build_bank, build_wind, parse_wind
from layline.yacht import dynamics as dyn

log = logging.getLogger(__name__)

MAX_TACKS = 16  # tack times kept per run
PROBABILITY_TOL = 1e-9
_BOAT_SHORTHANDS = ("strategy", "helmsman", "trimmer", "start", "yacht", "color")
_TOP = ("name", "description", "simulation", "wind", "course", "boats")


# --- the experiment file ------------------------------------------------------------------------


class _M(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Level = float | int | str | bool


class Factor(_M):
    """One factor of the full-factorial design: a scenario field and its levels."""

    name: str = Field(min_length=1, pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")
    field: str = Field(min_length=1)
    levels: list[Level] = Field(min_length=1)


class Alternative(_M):
    """A choice of the decider: a name and the scenario overrides that make it."""

    name: str = Field(min_length=1)
    overrides: dict[str, Any] = Field(default_factory=dict)


class MonteCarlo(_M):
    """Replicates of a stochastic wind; replicate r's wind seed is SeedSequence(seed).spawn(replicates)[r]."""

    replicates: int = Field(ge=1, le=10_000_000)
    seed: int = Field(ge=0)


class Outcome(_M):
    """A weather outcome: a wind table merged into the base wind, or Monte-Carlo replicates of it."""

    name: str = Field(min_length=1)
    wind: dict[str, Any] = Field(default_factory=dict)
    probability: float | None = None
    monte_carlo: MonteCarlo | None = None


class WindClass(_M):
    """A class of the classifier: the direction change over each interval lies in [min_deg, max_deg)."""

    name: str = Field(min_length=1)
    min_deg: list[float]
    max_deg: list[float]


class Classifier(_M):
    """Classify replicates by the change of TWD [deg, + = veer] from the previous time to each of ``times_s``.

    The first interval runs from ``reference_s``; the wind is sampled at the payoff boat's start. A
    replicate goes to the first class whose ranges all hold, else to ``other``.
    """

    kind: Literal["twd_change"] = "twd_change"
    reference_s: float
    times_s: list[float] = Field(min_length=1)
    classes: list[WindClass] = Field(min_length=1)

    @model_validator(mode="after")
    def _shape(self):
        n = len(self.times_s)
        for k, c in enumerate(self.classes):
            for nm in ("min_deg", "max_deg"):
                if len(getattr(c, nm)) != n:
                    raise ValueError(f"classes[{k}].{nm} = {getattr(c, nm)}: expected {n} values, one per times_s")
        return self


class Payoff(_M):
    """How a run becomes a payoff (higher is better)."""

    kind: Literal["dmg_eq6", "elapsed", "rank", "gain_over"] = "dmg_eq6"
    boat: str | None = None  # the boat whose payoff counts (default: the first)
    t0_s: float = Field(default=0.0, ge=0.0)
    t_end_s: float | None = Field(default=None, gt=0.0)
    dmg_ref_s: float | None = Field(default=None, gt=0.0)  # DMG* = u0 * dmg_ref_s (default t_end - t0)
    reference: str | None = None  # gain_over: the reference alternative
    measure: Literal["dmg", "elapsed"] = "dmg"  # gain_over: of what
    dnf_elapsed_s: float | None = Field(default=None, gt=0.0)  # elapsed time charged to a non-finisher


class Experiment(_M):
    """A validated experiment (see the module docstring); ``base_scenario`` is the resolved base table."""

    name: str = "experiment"
    description: str = ""
    base: str | dict[str, Any]
    factors: list[Factor] = Field(default_factory=list)
    alternatives: list[Alternative] = Field(min_length=1)
    outcomes: list[Outcome] = Field(min_length=1)
    classifier: Classifier | None = None
    payoff: Payoff = Payoff()
    chunk_runs: int = Field(default=500, ge=1)  # runs per chunk of a sweep
    base_scenario: dict[str, Any] = Field(default_factory=dict, exclude=True)
    text: str = Field(default="", exclude=True)


def _set_unit_sibling(table: dict, key: str) -> None:
    for a, b in (("_ms", "_kn"), ("_kn", "_ms")):
        if key.endswith(a):
            table.pop(key[: -len(a)] + b, None)


def _boat_indices(boats: list, sel: str, path: str, where: str) -> list[int]:
    if sel == "*":
        return list(range(len(boats)))
    names = [b.get("name") for b in boats]
    if sel in names:
        return [names.index(sel)]
    if sel.isdigit() and int(sel) < len(boats):
        return [int(sel)]
    raise ConfigError(f"{where}: field {path!r}: boats.{sel}: expected '*', a boat index or one of {names}")


def set_field(sc: dict, path: str, value: Any, where: str = "override") -> None:
    """Set a scenario field by its path (in place); see the module docstring for the paths."""
    parts = path.split(".")
    if any(not p for p in parts):
        raise ConfigError(f"{where}: field {path!r}: expected a dotted path such as wind.tws_ms")
    if parts[0] in _BOAT_SHORTHANDS:
        parts = ["boats", "*"] + parts
    if parts[0] not in _TOP:
        raise ConfigError(
            f"{where}: field {path!r}: unknown scenario field {parts[0]!r}: expected one of "
            f"{', '.join(_TOP)} (or {', '.join(_BOAT_SHORTHANDS)} for every boat)"
        )
    if parts[0] == "boats":
        if len(parts) < 3:
            raise ConfigError(f"{where}: field {path!r}: expected boats.<*|name|index>.<field>")
        boats = sc.setdefault("boats", [])
        for i in _boat_indices(boats, parts[1], path, where):
            boat = boats[i]
            if parts[2] == "strategy" and isinstance(boat.get("strategy"), str) and len(parts) > 3:
                boat["strategy"] = {"kind": boat["strategy"]}
            _set_in(boat, parts[2:], value, path, where)
        return
    if len(parts) == 1:
        sc[parts[0]] = copy.deepcopy(value)
        return
    _set_in(sc.setdefault(parts[0], {}), parts[1:], value, path, where)


def _set_in(table: Any, parts: list[str], value: Any, path: str, where: str) -> None:
    for p in parts[:-1]:
        if not isinstance(table, dict):
            raise ConfigError(f"{where}: field {path!r}: {p!r} is inside a value that is not a table")
        nxt = table.get(p)
        if nxt is None:
            nxt = table[p] = {}
        table = nxt
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: field {path!r}: the parent is not a table")
    _set_unit_sibling(table, parts[-1])
    table[parts[-1]] = copy.deepcopy(value)


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            _set_unit_sibling(out, k)
            out[k] = copy.deepcopy(v)
    return out


def experiment_from_dict(
    data: dict, where: str = "experiment", base_dir: str | Path | None = None, text: str = ""
) -> Experiment:
    """Validate an experiment table: the file's own fields, the probabilities, and every variant scenario."""
    try:
        exp = Experiment.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(validation_message(exc, where)) from None
    for what, items in (
        ("factors", exp.factors),
        ("alternatives", exp.alternatives),
        ("outcomes", exp.outcomes),
    ):
        names = [x.name for x in items]
        for k, n in enumerate(names):
            if n in names[:k]:
                raise ConfigError(f"{where}: {what}[{k}].name = {n!r}: expected a unique name")
    # probabilities: none or all, each in [0, 1], summing to 1
    probs = [o.probability for o in exp.outcomes]
    given = [p is not None for p in probs]
    if any(given):
        for k, o in enumerate(exp.outcomes):
            if o.probability is None:
                raise ConfigError(
                    f"{where}: outcomes[{k}].probability is missing: expected a probability for "
                    "every outcome once one is given"
                )
            if not (math.isfinite(o.probability) and 0.0 <= o.probability <= 1.0):
                raise ConfigError(
                    f"{where}: outcomes[{k}].probability = {o.probability!r}: expected a probability in [0, 1]"
                )
        s = math.fsum(probs)
        if abs(s - 1.0) > PROBABILITY_TOL:
            raise ConfigError(f"{where}: outcomes[*].probability: the probabilities sum to {s:.12g}: expected 1")
    mc = [k for k, o in enumerate(exp.outcomes) if o.monte_carlo is not None]
    if exp.classifier is not None:
        if len(exp.outcomes) != 1 or not mc:
            raise ConfigError(f"{where}: classifier: expected exactly one outcome, a monte_carlo one, to classify")
        if any(given):
            raise ConfigError(f"{where}: outcomes[0].probability: expected none with a classifier (it estimates them)")
    alts = [a.name for a in exp.alternatives]
    p = exp.payoff
    if p.kind == "gain_over" and p.reference not in alts:
        raise ConfigError(f"{where}: payoff.reference = {p.reference!r}: expected one of the alternatives {alts}")
    # the base scenario
    if isinstance(exp.base, str):
        bp = Path(exp.base)
        if not bp.is_absolute() and base_dir is not None:
            bp = Path(base_dir) / bp
        if not bp.is_file():
            raise ConfigError(f"{where}: base = {exp.base!r}: no such scenario file ({bp})")
        base = parse_toml(read_text(bp, f"{where}: base"), f"{where}: base = {str(bp)!r}")
    else:
        base = copy.deepcopy(exp.base)
    exp = exp.model_copy(update={"base_scenario": base, "text": text})
    sc0 = scn.scenario_from_dict(base, where=f"{where}: base")
    boat_names = [b.name for b in sc0.boats]
    if p.boat is not None and p.boat not in boat_names:
        raise ConfigError(f"{where}: payoff.boat = {p.boat!r}: expected one of the base scenario's boats {boat_names}")
    dt = sc0.simulation.dt_s
    t_end = _t_end(exp, sc0)
    for nm, v in (("t0_s", p.t0_s), ("t_end_s", t_end)):
        if abs(v / dt - round(v / dt)) > 1e-6:
            raise ConfigError(f"{where}: payoff.{nm} = {v}: expected a whole multiple of dt_s = {dt}")
    if not t_end > p.t0_s:
        raise ConfigError(f"{where}: payoff.t_end_s = {t_end}: expected a time after t0_s = {p.t0_s}")
    # every field path and value: validate each variant (factor level, alternative, outcome) on its own
    for k, f in enumerate(exp.factors):
        for lev in f.levels:
            d = copy.deepcopy(base)
            w = f"{where}: factors[{k}] ({f.name}) level {lev!r}"
            set_field(d, f.field, lev, w)
            _validate_variant(d, w)
    for k, a in enumerate(exp.alternatives):
        d = copy.deepcopy(base)
        w = f"{where}: alternatives[{k}] ({a.name})"
        for path, v in a.overrides.items():
            set_field(d, path, v, f"{w}.overrides")
        _validate_variant(d, w)
    for k, o in enumerate(exp.outcomes):
        d = copy.deepcopy(base)
        d["wind"] = _merge(d.get("wind", {}), o.wind)
        _validate_variant(d, f"{where}: outcomes[{k}] ({o.name})")
    return exp


def _validate_variant(d: dict, where: str) -> None:
    scn.scenario_from_dict(d, where=where)


def load_experiment(path: str | Path) -> Experiment:
    """Read and validate an experiment TOML file."""
    data, text = read_toml(path, "experiment")
    return experiment_from_dict(data, where=str(path), base_dir=Path(path).parent, text=text)


def _t_end(exp: Experiment, sc: scn.Scenario) -> float:
    return exp.payoff.t_end_s if exp.payoff.t_end_s is not None else sc.simulation.duration_s


def experiment_hash(exp: Experiment) -> str:
    """A digest of everything that determines the runs (for resuming a sweep safely)."""
    d = exp.model_dump(mode="json")
    d["base_scenario"] = exp.base_scenario
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


# --- the design ----------------------------------------------------------------------------------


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
    d["wind"] = _merge(d.get("wind", {}), exp.outcomes[rs.outcome].wind)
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


# --- sailing a batch -----------------------------------------------------------------------------


SUMMARY_VARS = (
    "u0",
    "x0",
    "y0",
    "x1",
    "y1",
    "mark_brg",
    "dmg",
    "finish_time",
    "end_time",
    "status",
    "tacks",
    "tack_time",
    "tack_why",
    "twd_class",
)


def _start_points(race: scn.Race) -> list[tuple[float, float]]:
    """Where ``scenario.build`` samples the wind at t = 0: each boat's start and its point on the start "
    "line."""
    wp = race.course.model.wp[0]
    n = len(race.boats)
    pts = []
    for i, e in enumerate(race.boats):
        f = (i + 1) / (n + 1)
        pts.append((wp[0] + f * (wp[2] - wp[0]), wp[1] + f * (wp[3] - wp[1])))
        pts.append((float(e.state[dyn.IX]), float(e.state[dyn.IY])))
    return pts


def _start_wind(fld, pts) -> tuple:
    """The wind at t = 0 at the start points, exactly (the build's only use of the wind)."""
    out = []
    for x, y in pts:
        out.extend(float(v) for v in fld.sample(0.0, x, y))
    return tuple(out)


@dataclass
class _Batch:
    """Runs sharing one course and time settings: one ``race.run`` call."""

    race: scn.Race
    entries: list = field(default_factory=list)
    fields: list = field(default_factory=list)
    runs: list = field(default_factory=list)  # (RunSpec, boat index of the payoff boat in entries)


def _prepare(exp: Experiment, specs: Sequence[RunSpec]) -> list[_Batch]:
    """Build every run's boats and wind; group them into batches that share a course (one kernel call each).

    Runs whose scenario differs only in the wind share a ``scenario.build`` as long as their winds at
    t = 0 at the start points are the same (the only way the wind enters the build); else they are
    built once per distinct start wind. Either way the boats equal ``scenario.build(sc, wind_fields=
    [the run's wind])`` exactly (tested).
    """
    groups: dict[str, tuple[scn.Race, list, dict]] = {}
    batches: dict[tuple, _Batch] = {}
    pname = exp.payoff.boat
    for rs in specs:
        d = variant(exp, rs)
        wind = d.pop("wind")
        key = (
            json.dumps(d, sort_keys=True, default=str)
            + "|"
            + json.dumps({k: wind.get(k) for k in ("twd_deg", "direction_deg")}, sort_keys=True)
        )
        d["wind"] = wind
        if key not in groups:
            race0 = scn.build(scn.scenario_from_dict(d, where=f"run {rs.index}"))
            pts = _start_points(race0)
            groups[key] = (race0, pts, {_start_wind(race0.wind[0], pts): race0})
        race0, pts, built = groups[key]
        spec = parse_wind(wind, where=f"run {rs.index}: wind")
        seed = wind_seed(exp, rs, race0.scenario.simulation.seed)
        fld = build_wind(spec, np.random.default_rng(seed), box=race0.course.box(2000.0))
        sig = _start_wind(fld, pts)
        if sig not in built:
            built[sig] = scn.build(scn.scenario_from_dict(d, where=f"run {rs.index}"), wind_fields=[fld])
        race = built[sig]
        m = race.course.model
        bkey = (m.kind.tobytes(), m.wp.tobytes(), race.dt, race.duration, race.helm_every, race.trim_every)
        if bkey not in batches:
            batches[bkey] = _Batch(race=race)
        bt = batches[bkey]
        k = len(bt.fields)
        bt.fields.append(fld)
        names = [e.name for e in race.boats]
        ib = names.index(pname) if pname is not None else 0
        bt.runs.append((rs, len(bt.entries) + ib))
        for e in race.boats:
            bt.entries.append(dataclasses.replace(e, wind_index=k, run=rs.index))
    return list(batches.values())


def _record_every(exp: Experiment, race: scn.Race, record_s: float | None) -> int:
    dt = race.dt
    n_steps = int(round(race.duration / dt))
    if record_s is not None:
        return max(1, int(round(record_s / dt)))
    t_end = exp.payoff.t_end_s if exp.payoff.t_end_s is not None else race.duration
    s0 = int(round(exp.payoff.t0_s / dt))
    s1 = min(int(round(t_end / dt)), n_steps)
    return max(1, math.gcd(math.gcd(s0, s1), n_steps))


def _position(out, b: int, t: float, rec: int, dt: float) -> tuple[float, float, float]:
    """(x, y, target waypoint) of boat b at time t: its record, or where it stopped if it stopped before t."""
    if out.end_time[b] < t - 1e-9:
        fs = out.final_state[b]
        return float(fs[dyn.IX]), float(fs[dyn.IY]), float(out.target[b])
    slot = int(round(t / dt / rec))
    tr = out.traj[b]
    return float(tr[dyn.IX, slot]), float(tr[dyn.IY, slot]), float(tr[V_TARGET, slot])


def sail(exp: Experiment, run_ids: Sequence[int], record_s: float | None = None, progress=None):
    """Sail the given runs of the design as one batch per course; returns (summaries, outputs).

    ``summaries`` maps each of ``SUMMARY_VARS`` (and ``run``) to an array over the runs in the order
    given; ``outputs`` is a list of ``(RaceOutput, [(RunSpec, boat index)])`` — with trajectories every
    ``record_s`` seconds if given, else only at the payoff times.
    """
    specs = [run_spec(exp, int(i)) for i in run_ids]
    order = {rs.index: k for k, rs in enumerate(specs)}
    n = len(specs)
    cl = exp.classifier
    n_cls = len(cl.times_s) + 1 if cl is not None else 1
    res = {
        "run": np.array([rs.index for rs in specs], dtype=np.int64),
        **{v: np.full(n, np.nan) for v in ("u0", "x0", "y0", "x1", "y1", "mark_brg", "dmg", "finish_time", "end_time")},
        "status": np.zeros(n, dtype=np.int64),
        "tacks": np.zeros(n, dtype=np.int64),
        "tack_time": np.full((n, MAX_TACKS), np.nan),
        "tack_why": np.full((n, MAX_TACKS), np.nan),
        "twd_class": np.full((n, n_cls), np.nan),
    }
    outputs = []
    t0 = exp.payoff.t0_s
    for bt in _prepare(exp, specs):
        race = bt.race
        rec = _record_every(exp, race, record_s)
        bank = build_bank(bt.fields)
        out = race_run(
            bt.entries,
            bank,
            race.course.model,
            race.dt,
            race.duration,
            rec,
            helm_every=race.helm_every,
            trim_every=race.trim_every,
            progress=progress,
            record=True,
        )
        t_end = min(exp.payoff.t_end_s if exp.payoff.t_end_s is not None else race.duration, race.duration)
        cm = race.course.model
        for rs, b in bt.runs:
            k = order[rs.index]
            e = bt.entries[b]
            res["u0"][k] = float(e.state[dyn.IU])
            x0, y0, tg = _position(out, b, t0, rec, race.dt)
            x1, y1, _ = _position(out, b, t_end, rec, race.dt)
            j = int(min(max(tg, 0), cm.kind.shape[0] - 1))
            px, py = target_point(cm, j, x0, y0)
            dist = math.hypot(px - x0, py - y0)
            ux, uy = ((px - x0) / dist, (py - y0) / dist) if dist > 0 else (0.0, 0.0)
            res["x0"][k], res["y0"][k], res["x1"][k], res["y1"][k] = x0, y0, x1, y1
            res["mark_brg"][k] = math.atan2(ux, uy) % (2 * math.pi)
            res["dmg"][k] = (x1 - x0) * ux + (y1 - y0) * uy
            res["finish_time"][k] = out.finish_time[b]
            res["end_time"][k] = out.end_time[b]
            res["status"][k] = out.status[b]
            res["tacks"][k] = out.tacks[b]
            tk = [(t, v) for t, kind, v in out.events[b] if kind == EV_TACK][:MAX_TACKS]
            for m, (t, v) in enumerate(tk):
                res["tack_time"][k, m] = t
                res["tack_why"][k, m] = v
            if cl is not None:
                sx, sy = float(e.state[dyn.IX]), float(e.state[dyn.IY])
                ts = [cl.reference_s] + list(cl.times_s)
                _, twd = bt.fields[e.wind_index].sample(np.asarray(ts), sx, sy)
                res["twd_class"][k] = np.degrees(twd)
        outputs.append((out, bt.runs))
    return res, outputs


def _concat(parts: list[dict]) -> dict:
    keys = parts[0].keys()
    out = {k: np.concatenate([p[k] for p in parts]) for k in keys}
    order = np.argsort(out["run"], kind="stable")
    return {k: v[order] for k, v in out.items()}


# --- results -------------------------------------------------------------------------------------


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
    t_end = _t_end(exp, base)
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
        return assemble(exp, _concat(parts))
    size = chunks or n
    parts = [sail(exp, range(i, min(i + size, n)), progress=progress)[0] for i in range(0, n, size)]
    return assemble(exp, _concat(parts))


# --- sweeps on dask.distributed --------------------------------------------------------------------


def exp_payload(exp: Experiment) -> dict:
    """A plain, picklable description of a validated experiment (rebuilt on the worker)."""
    return {"data": exp.model_dump(mode="json"), "base": exp.base_scenario, "text": exp.text}


def _from_payload(payload: dict) -> Experiment:
    data = dict(payload["data"])
    data["base"] = payload["base"]
    exp = Experiment.model_validate(data)
    return exp.model_copy(update={"base_scenario": payload["base"], "text": payload["text"]})


def sail_chunk(payload: dict, start: int, stop: int, threads: int | None = None) -> dict:
    """A worker's task: sail runs start..stop-1 as one batch; returns their summaries (pure, "
    "deterministic)."""
    if threads is not None:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    exp = _from_payload(payload)
    return sail(exp, range(start, stop))[0]


def _chunk_path(out_dir: Path, i: int) -> Path:
    return out_dir / "chunks" / f"chunk-{i:05d}.nc"


def _write_chunk(path: Path, s: dict, digest: str, i: int) -> None:
    ds = xr.Dataset(
        {k: (("run",) + tuple(f"{k}_{j}" for j in range(v.ndim - 1)), v) for k, v in s.items() if k != "run"},
        coords={"run": s["run"]},
    )
    ds.attrs.update(experiment_hash=digest, chunk=i)
    write_with(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"), f"chunk {i}")


def _read_chunk(path: Path, digest: str, start: int, stop: int) -> dict | None:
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
                got = _read_chunk(p, digest, a, b)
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
                own = client = Client(address)
            else:
                from distributed import LocalCluster

                # a failed chunk's error reaches the caller as its exception: the workers' own log of it
                # (dask's "Compute Failed" block) is silenced
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=logging.ERROR)
                own = client = Client(cluster)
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
            for fut in as_completed(futs):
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
            # our own is closed within seconds with its shutdown noise silenced (issue 21)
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
    res = assemble(exp, _concat([parts[i] for i in range(len(bounds))]))
    ds = res.dataset.copy()
    for v in list(ds.variables):
        if ds[v].dtype == object:
            ds[v] = ds[v].astype(str)
    write_with(out_dir / "results.nc", lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"), "the sweep results")
    return res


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


# --- the seed's case study (§6, Appendix A) --------------------------------------------------------

#: The seed paper's payoff matrices (Scarponi, Shenoi, Turnock, Conti; §6.2 Table 3 and Appendix A
#: Tables 4–6), keyed by (awa_ref [deg], tws [m/s]); rows A1 tack, A2 do not tack, A3 delay tack;
#: columns S1–S4. Table 6's caption is lost in our copy of the paper: by the order of Appendix A
#: (25/4, 25/6, 30/4, then 30/6) it is awa_ref = 30°, tws = 6 m/s.
SEED_TABLES: dict[tuple[float, float], dict] = {
    (25.0, 4.0): {
        "table": "Table 3",
        "rows": {
            "A1": [62.47, 72.94, 51.77, 58.77],
            "A2": [34.69, 66.67, 47.29, 55.80],
            "A3": [59.88, 69.71, 48.43, 55.45],
        },
    },
    (25.0, 6.0): {
        "table": "Table 4",
        "rows": {
            "A1": [80.84, 88.92, 70.72, 76.56],
            "A2": [55.19, 83.04, 66.98, 74.54],
            "A3": [76.61, 84.79, 66.40, 72.23],
        },
    },
    (30.0, 4.0): {
        "table": "Table 5",
        "rows": {
            "A1": [42.60, 55.16, 28.95, 37.15],
            "A2": [9.67, 47.62, 24.01, 34.25],
            "A3": [38.83, 51.42, 25.16, 33.36],
        },
    },
    (30.0, 6.0): {
        "table": "Table 6",
        "rows": {
            "A1": [69.22, 80.38, 56.28, 63.23],
            "A2": [37.97, 72.83, 52.26, 61.94],
            "A3": [63.70, 74.92, 50.73, 57.67],
        },
    },
}
CASE_STUDY_P = (0.05, 0.12, 0.15, 0.68)  # seed §6.3, a high-dispersion distribution over S1–S4
CASE_ALTERNATIVES = {
    "A1": ("tack", "tack immediately"),
    "A2": ("ignore", "do not tack"),
    "A3": ("delay", "delay the tack by 60 s"),
}


def case_study_experiment() -> Experiment:
    """The seed's §6.1 as an experiment: acc-v5 on port in a northerly, +10° header at 200 s, S1–S4, 800 s.

    Navigator: reaction 0 s and no TWD filter (the seed's navigator reacts at once to a step), a
    header threshold of 9.5° so that a step of exactly 10° counts as "10° or more" whatever the
    rounding; the first header at or after 200 s is answered by the alternative. The mark is 10 nm
    upwind, so no layline is reached in 800 s; DMG toward it from 200 s to 800 s, DMG* = u0 x 600 s.
    """
    from layline.wind.spec import case_study_wind

    outcomes = []
    for k in range(1, 5):
        spec = case_study_wind(k, 4.0, 0.0)
        comps = [c.model_dump(mode="json", exclude_defaults=True) | {"kind": c.kind} for c in spec.components]
        outcomes.append({"name": f"S{k}", "wind": {"components": comps}, "probability": CASE_STUDY_P[k - 1]})
    data = {
        "name": "seed-case-study",
        "description": "Scarponi et al. §6: tack, do not tack or delay on a 10 degree header",
        "base": {
            "name": "case-study",
            "simulation": {"dt_s": 0.05, "duration_s": 800.0, "record_interval_s": 1.0, "seed": 1},
            "wind": {"tws_ms": 4.0, "twd_deg": 0.0},
            "course": {"kind": "upwind_beat", "leg_nm": 10.0},
            "boats": [
                {
                    "name": "acc",
                    "yacht": "acc-v5",
                    "start": {"tack": "port"},
                    "strategy": {
                        "kind": "case-study",
                        "header_deg": 9.5,
                        "reaction_s": 0.0,
                        "twd_filter_s": 0.0,
                        "override_after_s": 200.0,
                        "override_delay_s": 60.0,
                    },
                }
            ],
        },
        "factors": [
            {"name": "awa_ref_deg", "field": "boats.*.strategy.awa_up_deg", "levels": [25.0, 30.0]},
            {"name": "tws_ms", "field": "wind.tws_ms", "levels": [4.0, 6.0]},
        ],
        "alternatives": [{"name": a, "overrides": {"strategy.override": v[0]}} for a, v in CASE_ALTERNATIVES.items()],
        "outcomes": outcomes,
        "payoff": {"kind": "dmg_eq6", "t0_s": 200.0, "t_end_s": 800.0, "dmg_ref_s": 600.0},
    }
    return experiment_from_dict(data, where="case study")


def case_study_tack_cost(exp: Experiment | None = None) -> list[dict]:
    """What one tack costs in our simulation, per factor combination of the case study.

    A wind "blip" (+10° at 200 s, back at 200.3 s) makes A1 tack at 200 s and A2 not; afterwards the
    wind is the same steady northerly for both, on mirror-image tacks, so the difference of their
    distances made good upwind (north) over 200–800 s is the tack's cost (positive: the tack loses).
    Also the steady close-hauled state at 199 s and the lowest speed in the tack.
    """
    from layline.race import TRACK_VARS

    exp = exp or case_study_experiment()
    d = exp.model_dump(mode="json")
    d["base"] = exp.base_scenario
    d["outcomes"] = [
        {
            "name": "blip",
            "wind": {
                "components": [
                    {
                        "kind": "schedule",
                        "changes": [
                            {"time_s": 200.0, "dtwd_deg": 10.0},
                            {"time_s": 200.3, "dtwd_deg": -10.0},
                        ],
                    }
                ]
            },
        }
    ]
    d["alternatives"] = [a for a in d["alternatives"] if a["name"] in ("A1", "A2")]
    e2 = experiment_from_dict(d, where="tack cost")
    _, outputs = sail(e2, range(n_runs(e2)), record_s=1.0)
    v = {n: i for i, n in enumerate(TRACK_VARS)}
    rows: dict[tuple, dict] = {}
    for out, runs in outputs:
        for rs, b in runs:
            tr = out.traj[b]
            key = tuple(f.levels[j] for f, j in zip(e2.factors, rs.combo, strict=True))
            r = rows.setdefault(key, {"awa_ref_deg": float(key[0]), "tws_ms": float(key[1])})
            dy = float(tr[dyn.IY, 800] - tr[dyn.IY, 200])
            if rs.alternative == 0:
                r["dy_tack_m"] = dy
                r["min_speed_in_tack_ms"] = float(np.nanmin(tr[v["u"], 200:260]))
            else:
                r["dy_no_tack_m"] = dy
                r["twa_deg"] = abs(float(np.degrees(tr[v["twa"], 199])))
                r["speed_ms"] = float(tr[v["u"], 199])
                r["vmg_ms"] = float(tr[v["vmg"], 199])
                r["u0_ms"] = float(tr[v["u"], 0])
                r["twa0_deg"] = abs(float(np.degrees(tr[v["twa"], 0])))
                r["awa0_deg"] = abs(float(np.degrees(tr[v["awa_inst"], 0])))  # what the helmsman steers by
    for r in rows.values():
        r["tack_cost_m"] = r["dy_no_tack_m"] - r["dy_tack_m"]
        r["tack_cost_payoff"] = 100.0 * r["tack_cost_m"] / (600.0 * r["u0_ms"])
    return list(rows.values())


def _tack_list(ds: xr.Dataset, sel: dict) -> list[float]:
    tt = ds["tack_time"].sel(sel).values.ravel()
    return [round(float(t), 2) for t in tt if np.isfinite(t)]


def casestudy(out_dir: str | Path | None = None, result: ExperimentResult | None = None) -> dict:
    """The seed's case study (§6): payoffs, criteria, tacks; with ``out_dir`` also JSON, Markdown and figures.

    Writes ``casestudy.json``, ``casestudy.md``, ``fig6_S2_A1_A2.png`` and ``fig7_S4_A2_A3.png``.
    """
    res = result if result is not None else run_experiment(case_study_experiment())
    exp = res.experiment
    ds = res.dataset
    entries = []
    for key, m in res.matrices.items():
        awa, tws = key
        sel = {"awa_ref_deg": awa, "tws_ms": tws}
        rep = decide_all(m, CASE_STUDY_P)
        seed = SEED_TABLES[(float(awa), float(tws))]
        tacks = {
            a: {o: _tack_list(ds, {**sel, "alternative": a, "run_outcome": o}) for o in m.outcomes}
            for a in m.alternatives
        }
        entries.append(
            {
                "awa_ref_deg": float(awa),
                "tws_ms": float(tws),
                "alternatives": list(m.alternatives),
                "outcomes": list(m.outcomes),
                "payoff": {a: [round(float(v), 4) for v in m.values[i]] for i, a in enumerate(m.alternatives)},
                "u0_ms": float(ds["u0"].sel(sel).values[0, 0, 0]),
                "dmg_m": {
                    a: [round(float(v), 2) for v in ds["dmg"].sel({**sel, "alternative": a}).values[:, 0]]
                    for a in m.alternatives
                },
                "tacks": tacks,
                "seed": {"table": seed["table"], "payoff": seed["rows"]},
                "difference": {
                    a: [round(float(v) - s, 2) for v, s in zip(m.values[i], seed["rows"][a], strict=True)]
                    for i, a in enumerate(m.alternatives)
                },
                "criteria": rep.to_dict(),
            }
        )
    out = {
        "experiment": exp.name,
        "probabilities": list(CASE_STUDY_P),
        "combinations": entries,
        "checks": case_study_checks(entries),
    }
    if out_dir is not None:
        d = Path(out_dir)
        d.mkdir(parents=True, exist_ok=True)
        (d / "casestudy.json").write_text(json.dumps(out, indent=1, allow_nan=False), encoding="utf-8")
        figs = _case_study_figures(exp, d)
        out["tack_cost"] = case_study_tack_cost(exp)
        (d / "casestudy.json").write_text(json.dumps(out, indent=1, allow_nan=False), encoding="utf-8")
        (d / "casestudy.md").write_text(_case_study_report(out, figs), encoding="utf-8")
        out["files"] = [str(d / "casestudy.json"), str(d / "casestudy.md")] + [str(d / f) for f in figs]
    return out


def case_study_checks(entries: list[dict]) -> dict:
    """The seed's findings (§6.2–6.3) checked on our tables: each True or False, with what was found."""
    chk = {}
    for e in entries:
        tag = f"awa{e['awa_ref_deg']:g}_tws{e['tws_ms']:g}"
        crit = e["criteria"]["criteria"]
        for c in ("maximin", "maximax", "average"):
            rk = [r["alternative"] for r in crit[c]["ranking"]]
            chk[f"{tag}.{c}.A1_first_A3_second"] = rk[:2] == ["A1", "A3"]
        rk = [r["alternative"] for r in crit["expected_value"]["ranking"]]
        chk[f"{tag}.expected_value.ranking"] = "".join(a[1] for a in rk)
        vals = [v for row in e["payoff"].values() for v in row]
        chk[f"{tag}.payoffs_in_0_100"] = all(0.0 <= v <= 100.0 for v in vals)
        t = e["tacks"]
        chk[f"{tag}.A1_S2_one_tack"] = len(t["A1"]["S2"]) == 1
        chk[f"{tag}.A2_S2_tacks_at_320"] = len(t["A2"]["S2"]) == 1 and abs(t["A2"]["S2"][0] - 320.0) < 1.0
        chk[f"{tag}.A3_S4_two_tacks"] = len(t["A3"]["S4"]) == 2
        chk[f"{tag}.A2_S4_no_tack"] = len(t["A2"]["S4"]) == 0
        chk[f"{tag}.S2_best_outcome_each_row"] = all(row.index(max(row)) == 1 for row in e["payoff"].values())
        chk[f"{tag}.A2_above_A3_in_S4"] = e["payoff"]["A2"][3] > e["payoff"]["A3"][3]
    return chk


def _case_study_figures(exp: Experiment, d: Path) -> list[str]:
    """Fig. 6 (S2, A1 vs A2, awa_ref 25°, tws 4 m/s) and Fig. 7 (S4, A2 vs A3, awa_ref 25°, tws 6 m/s)."""
    from matplotlib.figure import Figure

    alts = [a.name for a in exp.alternatives]
    outs = [o.name for o in exp.outcomes]
    want = [
        ("fig6_S2_A1_A2.png", (0, 0), "S2", ("A1", "A2"), "seed Fig. 6"),
        ("fig7_S4_A2_A3.png", (0, 1), "S4", ("A2", "A3"), "seed Fig. 7"),
    ]
    ids = []
    for _, combo, o, pair, _ in want:
        for a in pair:
            ids.append(
                next(
                    rs.index
                    for rs in design(exp)
                    if rs.combo == combo and rs.alternative == alts.index(a) and rs.outcome == outs.index(o)
                )
            )
    _, outputs = sail(exp, ids, record_s=1.0)
    tracks = {}
    for out, runs in outputs:
        for rs, b in runs:
            ev = [t for t, kind, _ in out.events[b] if kind == EV_TACK]
            tracks[rs.index] = (out.time, out.traj[b, dyn.IX], out.traj[b, dyn.IY], ev)
    files = []
    k = 0
    for fname, combo, o, pair, title in want:
        fig = Figure(figsize=(5.5, 6.0))
        ax = fig.add_subplot(1, 1, 1)
        for a, style in zip(pair, ("--", "-"), strict=True):
            t, x, y, ev = tracks[ids[k]]
            k += 1
            ax.plot(
                x,
                y,
                style,
                color="k" if style == "-" else "tab:red",
                lw=1.4,
                label=f"{a} ({CASE_ALTERNATIVES[a][1]}), {len(ev)} tack{'s' if len(ev) != 1 else ''}",
            )
            for te in ev:
                j = int(round(te))
                ax.plot(x[j], y[j], "o", ms=4, color="k" if style == "-" else "tab:red")
            for ts in (200, 320, 440):
                if o == "S2" and ts == 440:
                    continue
                ax.plot(x[ts], y[ts], "|", ms=8, color="0.5")
        f = exp.factors
        ax.set_title(
            f"{o}: {pair[0]} vs {pair[1]} ({title}); awa_ref {f[0].levels[combo[0]]:g}°, "
            f"tws {f[1].levels[combo[1]]:g} m/s",
            fontsize=9,
        )
        ax.set_xlabel("x east [m]")
        ax.set_ylabel("y north [m] (mark 10 nm north)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
        fig.tight_layout()
        fig.savefig(d / fname, dpi=110)
        files.append(fname)
    return files


def _fmt_row(vals) -> str:
    return " | ".join(f"{v:.2f}" for v in vals)


def _case_study_report(out: dict, figs: list[str]) -> str:
    L = [
        "# The seed's case study (§6) in layline",
        "",
        "Scarponi, Shenoi, Turnock, Conti, §6 and Appendix A, re-sailed with our acc-v5 model and automatic crew:",
        "port tack in a northerly at the VPP equilibrium, a +10° header at t0 = 200 s, outcomes S1–S4, "
        "alternatives A1 tack / A2 do not tack / A3 delay 60 s, stop at 800 s; payoff by eq. 6 from the "
        "distance "
        "made good toward the mark (10 nm upwind) over 200–800 s, DMG* = u0 × 600 s with u0 the surge "
        "speed at "
        "t = 0. The navigator tacks on any later header of 10° (threshold 9.5° so a step of exactly 10° "
        "counts; "
        "no reaction delay and no direction filter, since the seed's shifts are steps). 48 runs in one "
        "batch; "
        "`casestudy.json` has every number, the tack times and all criteria.",
        "",
    ]
    for e in out["combinations"]:
        L += [
            f"## awa_ref = {e['awa_ref_deg']:g}°, tws = {e['tws_ms']:g} m/s (seed {e['seed']['table']})",
            "",
            f"u0 = {e['u0_ms']:.3f} m/s, DMG* = {600 * e['u0_ms']:.0f} m.",
            "",
            "| | ours S1 | S2 | S3 | S4 | seed S1 | S2 | S3 | S4 | ours − seed S1 | S2 | S3 | S4 |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for a in e["alternatives"]:
            L.append(
                f"| {a} {CASE_ALTERNATIVES[a][1]} | {_fmt_row(e['payoff'][a])} | "
                f"{_fmt_row(e['seed']['payoff'][a])} | "
                f"{' | '.join(f'{v:+.2f}' for v in e['difference'][a])} |"
            )
        L += [
            "",
            "Tacks (time s): "
            + "; ".join(
                f"{a} {o}: {', '.join(f'{t:g}' for t in e['tacks'][a][o]) or 'none'}"
                for a in e["alternatives"]
                for o in e["outcomes"]
            ),
            "",
        ]
        cr = e["criteria"]["criteria"]
        L += ["| criterion | ranking (score) |", "|---|---|"]
        for c in (
            "maximin",
            "maximax",
            "average",
            "expected_value",
            "hurwicz",
            "minimax_regret",
            "dominance",
        ):
            if c in cr:
                L.append(
                    f"| {cr[c]['title']} | "
                    + " > ".join(f"{r['alternative']} ({r['score']:.2f})" for r in cr[c]["ranking"])
                    + " |"
                )
        seed_ev = _seed_ev(e["seed"]["payoff"])
        L += [
            "",
            f"Seed's table under P = {tuple(out['probabilities'])}: "
            + " > ".join(f"{a} ({v:.2f})" for a, v in seed_ev),
            "",
        ]
    chk = out["checks"]
    bad = [k for k, v in chk.items() if v is False]
    L += ["## The seed's findings, checked", "", "| check | result |", "|---|---|"]
    L += [f"| {k} | {v} |" for k, v in chk.items()]
    L += ["", "Failed: " + (", ".join(bad) if bad else "none"), ""]
    L += _explanation(out)
    L += ["## Tracks", ""]
    for f in figs:
        L += [f"![{f}]({f})", ""]
    return "\n".join(L) + "\n"


def _seed_ev(rows: dict) -> list[tuple[str, float]]:
    ev = {a: sum(p * v for p, v in zip(CASE_STUDY_P, r, strict=True)) for a, r in rows.items()}
    return sorted(ev.items(), key=lambda kv: -kv[1])


def _explanation(out: dict) -> list[str]:
    es = out["combinations"]
    diffs = np.array([v for e in es for row in e["difference"].values() for v in row])
    tc = {(r["awa_ref_deg"], r["tws_ms"]): r for r in out.get("tack_cost", [])}
    L = [
        "## Where and why ours differ",
        "",
        f"Over the 48 cells ours − seed is {diffs.mean():+.2f} payoff points on average (mean |difference| "
        f"{np.abs(diffs).mean():.2f}, largest {diffs[np.argmax(np.abs(diffs))]:+.2f}). The yacht is not the "
        "seed's "
        "M566 IACC with Masuyama's manoeuvring data: ours is the acc-v5 of our yacht library with our own "
        "hull, "
        "appendage and sail force models (docs/model.md), and our automatic crew. Eq. 6 is DMG / (u0 × 600 "
        "s), "
        "so a payoff measures the ground made toward the mark relative to the speed at t = 0, and it "
        "depends on "
        "how high the boat sails at a given awa_ref and on what a tack costs. Our numbers for both:",
        "",
        "| awa_ref | tws m/s | u0 m/s | TWA / AWA at t = 0 (VPP best VMG) | steady TWA at awa_ref | "
        "speed m/s (÷ tws) | VMG m/s | lowest speed in a tack m/s | cost of one tack m (payoff points) |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for e in es:
        r = tc.get((e["awa_ref_deg"], e["tws_ms"]))
        if r is None:
            continue
        L.append(
            f"| {r['awa_ref_deg']:g}° | {r['tws_ms']:g} | {r['u0_ms']:.2f} | "
            f"{r['twa0_deg']:.1f}° / {r['awa0_deg']:.1f}° | {r['twa_deg']:.1f}° | "
            f"{r['speed_ms']:.2f} ({r['speed_ms'] / r['tws_ms']:.2f}) | {r['vmg_ms']:.2f} | "
            f"{r['min_speed_in_tack_ms']:.2f} | {r['tack_cost_m']:+.1f} ({r['tack_cost_payoff']:+.2f}) |"
        )
    L += [
        "",
        "(Tack cost: a wind blip makes A1 tack at 200 s in an otherwise steady northerly; the difference "
        "of the distance made good upwind over 200–800 s between not tacking and tacking. Negative = the "
        "tack "
        "gains ground.)",
        "",
    ]
    rows = list(tc.values()) or [
        {"awa0_deg": np.nan, "twa_deg": np.nan, "twa0_deg": np.nan, "speed_ms": np.nan, "min_speed_in_tack_ms": np.nan}
    ]

    def rng(f):
        v = [f(r) for r in rows]
        return f"{min(v):.0f}–{max(v):.0f}"

    below = rng(lambda r: r["twa_deg"] - r["twa0_deg"])
    loss = rng(lambda r: 100.0 * (1.0 - r["min_speed_in_tack_ms"] / r["speed_ms"]))
    L += [
        "1. **Pointing.** u0 is the VPP equilibrium at the best-VMG beating angle, which for our acc-v5 is "
        f"at a very small apparent wind angle (the table, as the masthead instruments read it: "
        f"{rng(lambda r: r['awa0_deg'])}°, where a real IACC beats at about 18–22°). "
        "The helmsman then steers to the seed's awa_ref = 25° or 30° on the instruments, which for our boat "
        "is a close reach "
        f"(TWA {rng(lambda r: r['twa_deg'])}°, {below}° below its best VMG). Every alternative pays "
        "for that in the same way; the headed tack (A2 in S1) suffers most, because 10° more off "
        "the wind brings the course close to a right angle with the mark. The model element: the "
        "acc-v5's sail and hull forces at small AWA "
        "(its drive close to the wind, hence the VPP's narrow beat) and its light-air speed (above the wind "
        "speed at 4 m/s).",
        "",
    ]
    neg = [
        (e["awa_ref_deg"], e["tws_ms"], a, o, v)
        for e in es
        for a, row in e["payoff"].items()
        for o, v in zip(e["outcomes"], row, strict=True)
        if not 0.0 <= v <= 100.0
    ]
    if neg:
        L += [
            "2. **Payoffs outside [0, 100].** "
            + "; ".join(f"awa_ref {a:g}°, tws {t:g} m/s, {al} in {o}: {v:.2f}" for a, t, al, o, v in neg)
            + ". The boat sails a course a little more than 90° from the mark's bearing (the mark is 10 nm "
            "north; at t0 the boat is already well east of the rhumb line, so the mark bears a few degrees "
            "west of north), and the distance made good toward the mark is slightly negative. That is what "
            "eq. 6 says of a boat sailing away from the mark at right angles or more; we do not clip it.",
            "",
        ]
    else:
        L += ["2. **Payoffs in [0, 100]** everywhere.", ""]
    s4 = [
        (
            e["awa_ref_deg"],
            e["tws_ms"],
            e["payoff"]["A2"][3] - e["payoff"]["A3"][3],
            e["seed"]["payoff"]["A2"][3] - e["seed"]["payoff"]["A3"][3],
        )
        for e in es
    ]
    L += [
        "3. **A2 against A3 in S4 — the finding of §6.3 that we do not reproduce.** The seed has A2 (no "
        "tack, 120 s headed) slightly above A3 (60 s headed, then two tacks), so under P = "
        "{0.05, 0.12, 0.15, "
        "0.68} A2 is second after A1 in the seed's Tables 4 and 6 (tws 6 m/s; in its own Tables 3 and 5 A3 is "
        "second under expected value too, see the seed's rankings above). A2 − A3 in S4, ours vs seed: "
        + "; ".join(f"awa {a:g}°/tws {t:g}: {d:+.2f} vs {sd:+.2f}" for a, t, d, sd in s4)
        + f". In ours a tack does not cost ground (the table above): the boat loses {loss} % of its speed in "
        f"the turn, but it turns through head to wind from a close reach, {below}° below its best VMG, and "
        "the seconds it spends heading nearly upwind make more ground toward the mark than the speed it "
        "loses costs; so two tacks to spend 60 s on the lifted tack always pay, and A3 stays second under expected "
        "value too. The model elements responsible: the yacht's light-air speed (our acc-v5 sails faster "
        "than the wind, so awa_ref 25–30° is a reach) and its tacking dynamics (the helmsman's tack through "
        "the TWA at 5°/s, which from a reaching angle spends seconds heading upwind). We report it and do not tune it "
        "away.",
        "",
        "4. **What holds.** In all four combinations A1 is chosen under MaxiMin, MaxiMax and average and A3 "
        "comes second; S2 gives every alternative its highest payoff; and the tacks fall as §6.2–6.3 "
        "describe (A1 in S2 tacks once, A2 in S2 tacks on the second header at 320 s, A3 in S4 tacks twice, "
        "A2 in S4 never). See the checks above.",
        "",
    ]
    return L
