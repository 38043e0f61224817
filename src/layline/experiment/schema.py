"""The experiment file: its schema (pydantic), field paths into a scenario, validation, loading, hashing.

An experiment file (TOML) declares

* ``base``: a scenario file (path relative to the experiment file) or an inline scenario table;
* ``[[factors]]``: ``name``, ``field`` (a scenario field path, e.g. ``wind.tws_ms`` or
  ``boats.*.strategy.awa_up_deg``) and ``levels`` — the design is their full factorial;
* ``[[alternatives]]``: ``name`` and ``overrides`` (field path -> value), e.g. the navigator's
  response to the first header ``{"strategy.override" = "tack"}`` (seed §6.1: A1 tack, A2 do not
  tack, A3 delay);
* ``[[outcomes]]``: ``name`` and ``wind`` (a table merged into the base ``[wind]``: a named weather
  scenario), with an optional ``probability``; or ``monte_carlo = {replicates = N, seed = S}``:
  N replicates of a stochastic wind (:mod:`layline.experiment.design` gives their seeds);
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
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from layline import scenario as scn
from layline.errors import ConfigError
from layline.inputs import PATH_CHARS, TEXT_CHARS, Between, Text, parse_toml, read_text, read_toml, validation_message

PROBABILITY_TOL = 1e-9
MAX_RUNS = 10_000_000  # runs of one experiment (the design lists them; a sweep of more is not one machine's)
# the bounds of every number (docs/inputs.md): times within a race (scn.DURATION_MAX), directions within a turn
Time = Annotated[float, Between(0.0, scn.DURATION_MAX, "s")]
PosTime = Annotated[float, Between(0.0, scn.DURATION_MAX, "s", lo_open=True)]
Name = Annotated[str, Text(min_chars=1)]
_BOAT_SHORTHANDS = ("strategy", "helmsman", "trimmer", "start", "yacht", "color")
_TOP = ("name", "description", "simulation", "wind", "course", "boats")


class _M(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Level = float | int | str | bool


class Factor(_M):
    """One factor of the full-factorial design: a scenario field and its levels."""

    name: Annotated[str, Text(min_chars=1)] = Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")
    field: Annotated[str, Text(min_chars=1)]
    levels: list[Level] = Field(min_length=1, max_length=1000)  # each level is validated in its variant


class Alternative(_M):
    """A choice of the decider: a name and the scenario overrides that make it."""

    name: Name
    overrides: dict[str, Any] = Field(default_factory=dict)  # each override is validated in its variant


class MonteCarlo(_M):
    """Replicates of a stochastic wind; replicate r's wind seed is SeedSequence(seed).spawn(replicates)[r]."""

    replicates: Annotated[int, Between(1, MAX_RUNS)]
    seed: Annotated[int, Between(0, 2**63 - 1)]


class Outcome(_M):
    """A weather outcome: a wind table merged into the base wind, or Monte-Carlo replicates of it."""

    name: Name
    wind: dict[str, Any] = Field(default_factory=dict)  # validated merged into the base wind
    probability: Annotated[float, Between(0.0, 1.0)] | None = None
    monte_carlo: MonteCarlo | None = None


class WindClass(_M):
    """A class of the classifier: the direction change over each interval lies in [min_deg, max_deg)."""

    name: Name
    min_deg: list[Annotated[float, Between(-360.0, 360.0, "deg")]] = Field(max_length=100)
    max_deg: list[Annotated[float, Between(-360.0, 360.0, "deg")]] = Field(max_length=100)


class Classifier(_M):
    """Classify replicates by the change of TWD [deg, + = veer] from the previous time to each of ``times_s``.

    The first interval runs from ``reference_s``; the wind is sampled at the payoff boat's start. A
    replicate goes to the first class whose ranges all hold, else to ``other``.
    """

    kind: Literal["twd_change"] = "twd_change"
    reference_s: Time
    times_s: list[Time] = Field(min_length=1, max_length=100)
    classes: list[WindClass] = Field(min_length=1, max_length=100)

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
    boat: Name | None = None  # the boat whose payoff counts (default: the first)
    t0_s: Time = 0.0
    t_end_s: PosTime | None = None
    dmg_ref_s: PosTime | None = None  # DMG* = u0 * dmg_ref_s (default t_end - t0)
    reference: Name | None = None  # gain_over: the reference alternative
    measure: Literal["dmg", "elapsed"] = "dmg"  # gain_over: of what
    dnf_elapsed_s: PosTime | None = None  # elapsed time charged to a non-finisher


class Experiment(_M):
    """A validated experiment (see the module docstring); ``base_scenario`` is the resolved base table."""

    name: Name = "experiment"
    description: Annotated[str, Text(TEXT_CHARS, lines=True)] = ""
    base: Annotated[str, Text(PATH_CHARS, min_chars=1)] | dict[str, Any]  # a table: validated as a scenario
    factors: list[Factor] = Field(default_factory=list, max_length=20)
    alternatives: list[Alternative] = Field(min_length=1, max_length=1000)
    outcomes: list[Outcome] = Field(min_length=1, max_length=1000)
    classifier: Classifier | None = None
    payoff: Payoff = Payoff()
    chunk_runs: Annotated[int, Between(1, 1_000_000)] = 500  # runs per chunk of a sweep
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


def merge_tables(base: dict, over: dict) -> dict:
    """A deep copy of ``base`` with ``over`` merged in (tables recursively; setting ``*_ms`` drops a
    ``*_kn`` sibling and vice versa)."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge_tables(out[k], v)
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
    runs = math.prod(len(f.levels) for f in exp.factors) * len(exp.alternatives) * sum(
        o.monte_carlo.replicates if o.monte_carlo is not None else 1 for o in exp.outcomes)
    if runs > MAX_RUNS:
        raise ConfigError(f"{where}: the design has {runs} runs (factor levels x alternatives x outcomes and "
                          f"replicates): expected at most {MAX_RUNS}")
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
    t_end = payoff_end_s(exp, sc0)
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
        d["wind"] = merge_tables(d.get("wind", {}), o.wind)
        _validate_variant(d, f"{where}: outcomes[{k}] ({o.name})")
    return exp


def _validate_variant(d: dict, where: str) -> None:
    scn.scenario_from_dict(d, where=where)


def load_experiment(path: str | Path) -> Experiment:
    """Read and validate an experiment TOML file."""
    data, text = read_toml(path, "experiment")
    return experiment_from_dict(data, where=str(path), base_dir=Path(path).parent, text=text)


def payoff_end_s(exp: Experiment, sc: scn.Scenario) -> float:
    """The end of the payoff interval [s]: ``payoff.t_end_s``, else the scenario's duration."""
    return exp.payoff.t_end_s if exp.payoff.t_end_s is not None else sc.simulation.duration_s


def experiment_hash(exp: Experiment) -> str:
    """A digest of everything that determines the runs (for resuming a sweep safely)."""
    d = exp.model_dump(mode="json")
    d["base_scenario"] = exp.base_scenario
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def exp_payload(exp: Experiment) -> dict:
    """A plain, picklable description of a validated experiment (rebuilt on the worker)."""
    return {"data": exp.model_dump(mode="json"), "base": exp.base_scenario, "text": exp.text}


def experiment_from_payload(payload: dict) -> Experiment:
    """The experiment of an :func:`exp_payload` (on a worker: the tables were validated when it was made)."""
    data = dict(payload["data"])
    data["base"] = payload["base"]
    exp = Experiment.model_validate(data)
    return exp.model_copy(update={"base_scenario": payload["base"], "text": payload["text"]})
