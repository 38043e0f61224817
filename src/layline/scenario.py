"""Scenarios: the validated TOML description of a race — simulation, wind, course and boats — and its build.

A scenario file has the tables ``[simulation]`` (dt, duration, record interval, seed, crew rates,
geographic origin), ``[wind]`` (``layline.wind.spec``), ``[course]`` (``layline.course``) and one
``[[boats]]`` entry per boat (name, yacht, strategy, helmsman and trimmer settings, start). Unknown
keys are errors; every problem becomes one ``ConfigError`` line naming the field, the value and what
was expected (DESIGN §9). ``build`` turns a scenario into the race kernel's inputs: compiled yachts,
crews and navigators, the wind bank and the course, with each boat released at its VPP equilibrium
close-hauled (or reaching) at the start. ``check`` rejects what ``build`` would (the course laid, the
wind built, a wind at every start) without the targets, the crews or the race: ``layline validate``.

A course without its own ``twd_deg`` is laid to the wind: a steady wind's ``twd_deg``, or a gridded
wind's direction at the start (t = 0) over the course area.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from layline.course import W_RX, W_RY, Course, Marks, build_course, parse_course
from layline.crew.helmsman import build_helm, helm_settings
from layline.crew.strategy import StrategySettings, build_nav, strategy_settings
from layline.crew.trimmer import build_trim, trim_settings
from layline.errors import ConfigError
from layline.inputs import (
    PATH_CHARS,
    TEXT_CHARS,
    Between,
    IsoTime,
    Text,
    parse_toml,
    problem,
    read_toml,
    validation_message,
)
from layline.interaction.spec import Interaction
from layline.units import DEG, KNOT, NAUTICAL_MILE, wrap_pi
from layline.wind import WindField, WindSpec, build_bank, build_wind, parse_wind
from layline.yacht import dynamics as dyn
from layline.yacht.params import Yacht, builtin_names, load_yacht
from layline.yacht.sails import optimal_sheet

if TYPE_CHECKING:
    from layline.race import BoatEntry, RaceOutput, Runner
    from layline.targets import Targets

DT_MIN = 1.0e-3  # smallest time step [s]: below it a race of minutes takes hours (issue 21)
DT_MAX = 0.2  # largest stable step for the 4-DOF model with its crew [s]
DURATION_MAX = 7 * 86400.0  # longest race [s]
START_WIND_MAX = 60.0 * KNOT  # the most wind a boat starts in [m/s] (the wind's bound, docs/inputs.md)
POSITION_MAX_M = 200.0 * NAUTICAL_MILE  # a start position within 200 nm of the course origin [m]
COLORS = ("#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#42d4f4", "#f032e6", "#bfef45", "#469990",
          "#9a6324", "#800000", "#000075")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Simulation(_Model):
    """The ``[simulation]`` table."""

    dt_s: Annotated[float, Between(DT_MIN, DT_MAX, "s")] = 0.05  # at most DT_MAX for a stable integration
    duration_s: Annotated[float, Between(1.0, DURATION_MAX, "s")] = 3600.0
    record_interval_s: Annotated[float, Between(DT_MIN, 3600.0, "s")] = 1.0
    seed: Annotated[int, Between(0, 2**63 - 1)] = 0
    helm_period_s: Annotated[float, Between(DT_MIN, 10.0, "s")] = 0.2
    trim_period_s: Annotated[float, Between(DT_MIN, 10.0, "s")] = 0.4
    start_utc: Annotated[str, IsoTime()] = "2026-07-01T12:00:00Z"
    origin_lat_deg: Annotated[float, Between(-90.0, 90.0, "deg")] | None = None
    origin_lon_deg: Annotated[float, Between(-180.0, 180.0, "deg")] | None = None

    @model_validator(mode="after")
    def _steps(self):
        for name in ("record_interval_s", "helm_period_s", "trim_period_s"):
            v = getattr(self, name)
            k = v / self.dt_s
            if abs(k - round(k)) > 1e-9 * max(1.0, k) or round(k) < 1:
                raise problem(name, v, f"a whole multiple of dt_s = {self.dt_s}")
        return self


class Start(_Model):
    """Where and how a boat starts: a position in the course frame, a tack; default from the start line."""

    x_m: Annotated[float, Between(-POSITION_MAX_M, POSITION_MAX_M, "m")] | None = None
    y_m: Annotated[float, Between(-POSITION_MAX_M, POSITION_MAX_M, "m")] | None = None
    tack: Literal["port", "starboard"] | None = None
    behind_line_m: Annotated[float, Between(0.0, 5000.0, "m")] = 30.0


class BoatSpec(_Model):
    """One ``[[boats]]`` entry."""

    name: Annotated[str, Text(min_chars=1)]
    yacht: Annotated[str, Text(PATH_CHARS, min_chars=1)]
    color: Annotated[str, Text(32)] | None = None
    strategy: str | dict = "tack_on_headers"
    helmsman: dict = Field(default_factory=dict)
    trimmer: dict = Field(default_factory=dict)
    start: Start = Start()

    @model_validator(mode="before")
    @classmethod
    def _table(cls, data):
        if not isinstance(data, dict | BoatSpec):
            raise ValueError("expected a table (a [[boats]] entry with a name and a yacht)")
        return data

    @field_validator("strategy", mode="before")
    @classmethod
    def _strategy(cls, v):
        if not isinstance(v, str | dict):  # else pydantic names the union's members: strategy.str = 5
            raise ValueError("expected a strategy name or a table")
        return v


class InteractionSpec(_Model):
    """The ``[interaction]`` table: how the boats of a race meet (DESIGN rule 11, docs/model.md §14).

    Off by default: a race of boats that do not interact is bit-identical to what layline sailed before
    boats met, and the wake model's decay is calibrated to sailors' rules of thumb, not yet checked
    against wind-tunnel data (docs/model.md §14.5); turn it on to study wind shadow.
    """

    wind_shadow: bool = False  # each rig's wake disturbs the wind of the boats in it
    rules: bool = False  # the racing rules (RRS Part 2): crews keep clear, incidents are judged (docs/rules.md)
    penalty: Literal["two_turns", "one_turn", "none"] = "two_turns"  # what a breach costs (RRS 44.2)
    every_s: Annotated[float, Between(0.0, 2.0, "s", lo_open=True)] = 0.2  # how often the rules are judged
    # how often the wakes are evaluated (a wake changes over seconds: docs/model.md 14.6)
    shadow_every_s: Annotated[float, Between(0.0, 5.0, "s", lo_open=True)] = 0.5


class Scenario(_Model):
    """A validated scenario; ``text`` keeps the file it came from (stored with the results)."""

    name: Annotated[str, Text(min_chars=1)] = "race"
    description: Annotated[str, Text(TEXT_CHARS, lines=True)] = ""
    simulation: Simulation = Simulation()
    interaction: InteractionSpec = InteractionSpec()
    wind: dict
    course: dict
    boats: list[BoatSpec] = Field(min_length=1, max_length=1000)
    text: str = Field(default="", exclude=True)

    @model_validator(mode="after")
    def _interaction_steps(self):
        for name in ("every_s", "shadow_every_s"):
            v = getattr(self.interaction, name)
            k = v / self.simulation.dt_s
            if abs(k - round(k)) > 1e-9 * max(1.0, k) or round(k) < 1:
                raise ValueError(f"interaction.{name} = {v}: expected a whole multiple of simulation.dt_s = "
                                 f"{self.simulation.dt_s}")
        return self

    @model_validator(mode="after")
    def _unique(self):
        names = [b.name for b in self.boats]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"boats: names {dup} repeat: expected a unique name per boat")
        return self


def scenario_from_dict(data: dict, where: str = "scenario", text: str = "") -> Scenario:
    """Validate a scenario table and every sub-table (wind, course, boats' yachts and crews)."""
    try:
        sc = Scenario.model_validate({**data, "text": text})
    except ValidationError as exc:
        raise ConfigError(validation_message(exc, where)) from None
    parse_wind(sc.wind, where=f"{where}: wind")
    parse_course(sc.course, where=f"{where}: course")
    for i, b in enumerate(sc.boats):
        w = f"{where}: boats[{i}] ({b.name})"
        _load_yacht(b.yacht, f"{w}.yacht")
        strategy_settings(b.strategy, where=f"{w}.strategy")
        helm_settings(b.helmsman, where=f"{w}.helmsman")
        trim_settings(b.trimmer, where=f"{w}.trimmer")
    return sc


def load(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file. A gridded wind's relative ``file`` and a boat's relative
    ``yacht`` file are found next to the scenario file (as given, from the working directory, only if they
    are not there)."""
    data, text = read_toml(path, "scenario")
    w = data.get("wind")
    if isinstance(w, dict) and isinstance(w.get("file"), str):
        f = Path(w["file"]).expanduser()
        beside = Path(path).parent / f
        if not f.is_absolute() and beside.exists():
            data = {**data, "wind": {**w, "file": str(beside)}}
    boats = data.get("boats")
    if isinstance(boats, list):
        out = []
        for b in boats:
            y = b.get("yacht") if isinstance(b, dict) else None
            if isinstance(y, str) and y.lower().endswith(".toml") and not Path(y).is_absolute():
                beside = Path(path).parent / Path(y).expanduser()
                if beside.is_file():
                    b = {**b, "yacht": str(beside)}
            out.append(b)
        data = {**data, "boats": out}
    return scenario_from_dict(data, where=str(path), text=text)


def default_text() -> str:
    """The embedded default scenario's TOML text."""
    return resources.files("layline").joinpath("data", "default_race.toml").read_text(encoding="utf-8")


def default() -> Scenario:
    """The embedded default: six acc-v5 boats, different strategies, two laps of a 1 nm windward-leeward."""
    text = default_text()
    return scenario_from_dict(parse_toml(text, "default scenario"), where="default scenario", text=text)


@dataclass(frozen=True)
class Size:
    """How big a race is: boats, time steps, recorded samples (what its cost is estimated from)."""

    boats: int
    steps: int
    records: int

    @property
    def boat_steps(self) -> int:
        return self.boats * self.steps


def size(sc: Scenario) -> Size:
    """The size of a scenario's race (without building it)."""
    sim = sc.simulation
    steps = int(round(sim.duration_s / sim.dt_s))
    every = int(round(sim.record_interval_s / sim.dt_s))
    return Size(len(sc.boats), steps, steps // every + 1)


@functools.lru_cache(maxsize=16)
def _builtin_yacht(name: str) -> Yacht:
    """A built-in yacht (immutable, read once per process)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_yacht(name)


def _load_yacht(name: str, where: str) -> Yacht:
    try:
        if name in builtin_names():
            return _builtin_yacht(name)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return load_yacht(name)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def yacht_targets(y: Yacht, tws: float, builtin: str | None = None) -> Targets:
    """The crew's VPP targets of a yacht at a wind speed, from its target table (``layline.targets``)."""
    from layline.targets import table_for

    return table_for(y, builtin).at(tws)


@dataclass
class Race:
    """A built scenario: everything ``race.run`` needs, plus what the results need to describe it."""

    scenario: Scenario
    boats: list[BoatEntry]
    wind: list[WindField]
    course: Course
    dt: float
    duration: float
    record_every: int
    helm_every: int
    trim_every: int
    yachts: dict[str, Yacht]
    interaction: Interaction = Interaction()

    def runner(self, record: bool = True, parallel: bool | None = None) -> Runner:
        """The race ready to be sailed step by step (``race.Runner``; ``parallel`` None: on the threads from
        ``race.PARALLEL_MIN_BOATS`` boats, else as given)."""
        from layline.race import Runner

        return Runner(self.boats, build_bank(self.wind), self.course.model, self.dt, self.duration,
                      self.record_every, helm_every=self.helm_every, trim_every=self.trim_every, record=record,
                      parallel=parallel, interaction=self.interaction)

    def run(self, progress=None, record: bool = True) -> RaceOutput:
        """Sail the race."""
        return self.runner(record).sail(progress)


def _first_leg_is_beat(course: Course, x: float, y: float, twd: float, beat_twa: float) -> bool:
    from layline.course import bearing_distance

    j = 1 if course.n_waypoints > 1 else 0
    brg, _ = bearing_distance(course.model, j, x, y)
    return abs(wrap_pi(brg - twd)) < beat_twa + 5.0 * DEG


def initial_state(info: Targets, tws: float, twd: float, tack: float, x: float, y: float,
                  beat: bool, heading: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A boat near equilibrium: close-hauled on ``tack`` (+1 starboard) when ``beat``, else on ``heading``.

    The equilibrium (first sail set, trimmed and depowered as the VPP trims it) is the target table's at
    the start wind; the command starts with that flat and reef, which the trimmer takes over."""
    m = info.model
    if beat:
        twa = info.beat_twa
        z = info.beat_eq
    else:
        twa = abs(wrap_pi(twd - heading)) if heading is not None else 90.0 * DEG
        twa = min(max(twa, info.beat_twa), 175.0 * DEG)
        z = info.equilibrium_at(twa)
    if z is None:  # no equilibrium within the limits: start slowly, upright, and let the crew settle
        z = np.array([0.5 * tws, 0.0, 0.0, 0.0, 1.0, 1.0])
    U, V, phi, delta, flat, reef = z
    lee = math.atan2(-V, U)
    s = tack
    state = dyn.new_state()
    state[dyn.IX] = x
    state[dyn.IY] = y
    state[dyn.IPSI] = (twd - s * (twa - lee)) % (2.0 * math.pi)
    state[dyn.IPHI] = s * phi
    state[dyn.IU] = U
    state[dyn.IV] = s * V
    state[dyn.IDELTA] = s * delta
    cmd = dyn.new_command(flat=float(flat), reef=float(reef))
    cmd[dyn.C_CREW] = s
    cmd[dyn.C_DELTA] = s * delta
    rec = np.zeros(dyn.NREC)
    dyn.evaluate(state, cmd, tws, twd, m, np.zeros(dyn.NSTATE), rec)
    awa = rec[dyn.REC_NAMES.index("awa")]
    g = s * optimal_sheet(abs(awa), m.sheet_min, m.sheet_max)
    state[dyn.IGAMMA] = g
    cmd[dyn.C_GAMMA] = g
    return state, cmd


def _wind_spec(sc: Scenario) -> WindSpec:
    """The scenario's ``[wind]`` spec; a gridded wind without its own origin is placed by
    ``[simulation]``'s origin (io/weather, issue 7)."""
    sim = sc.simulation
    spec = parse_wind(sc.wind, where="wind")
    if spec.kind == "gridded" and spec.origin_lat_deg is None and sim.origin_lat_deg is not None \
            and sim.origin_lon_deg is not None:
        spec = spec.model_copy(update={"origin_lat_deg": sim.origin_lat_deg, "origin_lon_deg": sim.origin_lon_deg})
    return spec


def _course_origin_m(spec) -> tuple[float, float]:
    """Where a course starts [m]: a laid course's origin, a list course's start line centre."""
    if isinstance(spec, Marks):
        a, b = np.asarray(spec.start.a_nm), np.asarray(spec.start.b_nm)
        return tuple(float(c) for c in 0.5 * (a + b) * NAUTICAL_MILE)
    return tuple(float(c) for c in np.asarray(spec.origin_nm) * NAUTICAL_MILE)


def lay_course(course_table: dict, wind_spec: WindSpec, field: WindField | None = None) -> Course:
    """Build the course, laid to the wind's mean direction unless the table gives ``twd_deg``.

    A steady wind: its ``twd_deg``. A gridded wind without ``twd_deg``: the grid's wind at the start
    (t = 0), first at the course's origin, then the vector mean over the area of the course laid to
    that (the grid's whole mean if the origin is off the grid, which the build then rejects)."""
    table = dict(course_table)
    spec = parse_course(table, where="course")
    if "twd_deg" in table or not hasattr(spec, "twd_deg"):
        return build_course(spec)

    def laid(twd_deg: float) -> Course:
        return build_course(parse_course({**table, "twd_deg": twd_deg}, where="course"))

    twd0 = _mean_twd_deg(wind_spec)
    if twd0 is not None:
        return laid(twd0)
    grid = field.grid if field is not None else None
    if grid is None:
        return build_course(spec)
    ox, oy = _course_origin_m(spec)
    at_origin = grid.mean_wind_at(0.0, (ox, ox, oy, oy), n=1)
    twd = at_origin[1] if at_origin is not None else grid.mean_wind()[1]
    course = laid(round(math.degrees(twd), 6))
    over_area = grid.mean_wind_at(0.0, course.box())
    if over_area is not None:
        course = laid(round(math.degrees(over_area[1]), 6))
    return course


def _wind_and_course(sc: Scenario, wind_fields: list[WindField] | None) -> tuple[list[WindField], Course]:
    """The wind (built from the scenario's seed unless given) and the course laid to it; a gridded wind
    built here must cover the course (2 km round it)."""
    wind_spec = _wind_spec(sc)
    if wind_fields is None:
        field = build_wind(wind_spec, np.random.default_rng(sc.simulation.seed))
        course = lay_course(sc.course, wind_spec, field)
        if field.grid is not None:
            field.grid.check_covers(course.box(2000.0), name=str(wind_spec.file))
        return [field], course
    return list(wind_fields), lay_course(sc.course, wind_spec, wind_fields[0])


def _start_points(sc: Scenario, course: Course) -> list[tuple[float, float]]:
    """Each boat's start [m]: given, or spread along the start line, behind it: on its pre-start side,
    along the line's normal (which points along the course; downwind of a line square to the wind, but
    a line laid for a reaching first leg is crossed across the wind)."""
    start = course.model.wp[0]
    ax, ay, bx, by = start[0], start[1], start[2], start[3]
    nx, ny = start[W_RX], start[W_RY]
    n = len(sc.boats)
    out = []
    for i, b in enumerate(sc.boats):
        f = (i + 1) / (n + 1)
        px, py = ax + f * (bx - ax), ay + f * (by - ay)
        back = b.start.behind_line_m
        x = b.start.x_m if b.start.x_m is not None else px - back * nx
        y = b.start.y_m if b.start.y_m is not None else py - back * ny
        out.append((float(x), float(y)))
    return out


def _start_wind(field: WindField, x: float, y: float, where: str) -> tuple[float, float]:
    """The wind (tws [m/s], twd [rad]) a boat starts in at t = 0; ConfigError if there is none to sail in."""
    tws0, twd0 = (float(v) for v in field.sample(0.0, x, y))
    if not (math.isfinite(tws0) and 0.2 < tws0 <= START_WIND_MAX):
        raise ConfigError(f"{where}.start: the wind at ({x:.0f}, {y:.0f}) m is {tws0:.4g} m/s: "
                          f"expected a wind to sail in, above 0.2 and at most {START_WIND_MAX:.2f} m/s (60 kn)")
    return tws0, twd0


def check(sc: Scenario) -> Course:
    """Reject what ``build`` would, without building the race: the course laid (marks on top of each
    other, a line or gate of zero length, a line along its leg), the wind built (a gridded file read and
    covering the course) and a wind to sail in at every boat's start at t = 0. No target table, crew or
    race kernel: milliseconds (plus reading a gridded file), once numba's cache holds the wind sampler.
    Returns the course."""
    wind_fields, course = _wind_and_course(sc, None)
    for i, (b, (x, y)) in enumerate(zip(sc.boats, _start_points(sc, course), strict=True)):
        _start_wind(wind_fields[0], x, y, f"boats[{i}] ({b.name})")
    return course


def build(sc: Scenario, policies: dict | None = None, wind_fields: list[WindField] | None = None) -> Race:
    """Build a scenario into a ``Race``: compiled yachts and crews, the wind, the course, the start."""
    from layline.race import BoatEntry

    sim = sc.simulation
    wind_fields, course = _wind_and_course(sc, wind_fields)
    field = wind_fields[0]
    policies = policies or {}
    unknown = sorted(set(policies) - {b.name for b in sc.boats})
    if unknown:
        raise ConfigError(f"policies: boats {unknown} are not in the scenario ({[b.name for b in sc.boats]})")
    seeds = np.random.SeedSequence(sim.seed).spawn(len(sc.boats))
    infos: dict[str, Targets] = {}
    yachts: dict[str, Yacht] = {}
    entries: list[BoatEntry] = []
    for i, (b, (x, yy)) in enumerate(zip(sc.boats, _start_points(sc, course), strict=True)):
        where = f"boats[{i}] ({b.name})"
        y = _load_yacht(b.yacht, f"{where}.yacht")
        yachts[b.yacht] = y
        tws0, twd0 = _start_wind(field, x, yy, where)
        tws_key = round(tws0, 2)  # the targets depend on the start wind to 1 cm/s only
        key = f"{b.yacht}@{tws_key:.2f}"
        if key not in infos:
            infos[key] = yacht_targets(y, tws_key, b.yacht if b.yacht in builtin_names() else None)
        info = infos[key]
        strat: StrategySettings = strategy_settings(b.strategy, where=f"{where}.strategy")
        upd = {}
        table = b.strategy if isinstance(b.strategy, dict) else {}
        if "awa_up_deg" not in table:
            upd["awa_up_deg"] = min(max(math.degrees(info.beat_awa), 8.0), 40.0)
        elif "upwind_steering" not in table:
            upd["upwind_steering"] = "awa"  # an explicit awa_ref: the seed's fixed-awa beat
        if "twa_up_heading_deg" not in table:
            upd["twa_up_heading_deg"] = math.degrees(info.beat_twa - info.beat_leeway)
        if "awa_down_deg" not in table:
            upd["awa_down_deg"] = min(max(math.degrees(info.run_awa), 95.0), 175.0)
        if "twa_up_deg" not in table:
            upd["twa_up_deg"] = math.degrees(info.beat_twa)
        if "twa_down_deg" not in table:
            upd["twa_down_deg"] = min(math.degrees(info.run_twa), 179.0)
        strat = strat.model_copy(update=upd)
        rng_b = np.random.default_rng(seeds[i])
        hs = helm_settings(b.helmsman, where=f"{where}.helmsman")
        wh = np.array([np.abs(info.polar_twa), info.polar_rudder])
        order = np.argsort(wh[0])
        wh = wh[:, order]
        wh[0] = np.maximum.accumulate(wh[0] + np.arange(wh.shape[1]) * 1e-9)
        helm = build_helm(hs, rudder_max=info.model.rudder_max, rng=rng_b, weather_helm=wh)
        trim_table = dict(b.trimmer)
        trim_table.setdefault("set_twa_ranges_deg", info.set_ranges_deg)
        trim = build_trim(trim_settings(trim_table, where=f"{where}.trimmer"), sheet_min=info.model.sheet_min,
                          sheet_max=info.model.sheet_max, shift_time=y.crew.shift_time_s)
        beat = _first_leg_is_beat(course, x, yy, twd0, info.beat_twa)
        if b.start.tack is not None:
            tack = 1.0 if b.start.tack == "starboard" else -1.0
        else:
            tack = 1.0
        heading = None
        if not beat:
            from layline.course import bearing_distance

            heading, _ = bearing_distance(course.model, 1, x, yy)
            tack = 1.0 if wrap_pi(twd0 - heading) >= 0.0 else -1.0
        state, cmd = initial_state(info, tws0, twd0, tack, x, yy, beat, heading)
        entries.append(
            BoatEntry(
                name=b.name,
                model=info.model,
                helm=helm,
                trim=trim,
                nav=build_nav(strat, helm.turn_rate, python_policy=b.name in policies, loa=y.hull.loa),
                state=state,
                command=cmd,
                wind_index=0,
                policy=policies.get(b.name),
                yacht_name=y.name,
                color=b.color or COLORS[i % len(COLORS)],
            )
        )
    dt = sim.dt_s
    return Race(
        scenario=sc,
        boats=entries,
        wind=list(wind_fields),
        course=course,
        dt=dt,
        duration=sim.duration_s,
        record_every=int(round(sim.record_interval_s / dt)),
        helm_every=int(round(sim.helm_period_s / dt)),
        trim_every=int(round(sim.trim_period_s / dt)),
        yachts=yachts,
        interaction=Interaction(wind_shadow=sc.interaction.wind_shadow, rules=sc.interaction.rules,
                                penalty=sc.interaction.penalty, every=int(round(sc.interaction.every_s / dt)),
                                shadow_every=int(round(sc.interaction.shadow_every_s / dt))),
    )


def _mean_twd_deg(spec) -> float | None:
    base = getattr(spec, "base", None)
    for obj in (spec, base):
        if obj is None:
            continue
        for name in ("twd_deg", "direction_deg"):
            v = getattr(obj, name, None)
            if isinstance(v, int | float):
                return float(v)
    return None
