"""Batch sailing: the runs of an experiment built and sailed as one kernel call per course; per-run summaries.

Runs x boats flatten into one boat list (DESIGN §7) and sail in one ``race.run`` call per course and
time settings. A run's summary holds what the payoffs need (DMG toward the mark between the payoff
times, finish and end times, status, tacks) and the wind samples of the classifier. ``sail_chunk``
is the same for a worker of a sweep (:mod:`layline.experiment.sweep`).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from layline import scenario as scn
from layline.course import target_point
from layline.events import EV_TACK
from layline.experiment.design import RunSpec, run_spec, variant, wind_seed
from layline.experiment.schema import Experiment, experiment_from_payload
from layline.kernel.record import V_TARGET
from layline.race import run as race_run
from layline.wind import build_bank, build_wind, parse_wind
from layline.yacht import dynamics as dyn

MAX_TACKS = 16  # tack times kept per run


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


def concat_summaries(parts: list[dict]) -> dict:
    """Per-run summaries of several batches as one, in run order."""
    keys = parts[0].keys()
    out = {k: np.concatenate([p[k] for p in parts]) for k in keys}
    order = np.argsort(out["run"], kind="stable")
    return {k: v[order] for k, v in out.items()}


def sail_chunk(payload: dict, start: int, stop: int, threads: int | None = None) -> dict:
    """A worker's task: sail runs start..stop-1 as one batch; returns their summaries (pure, "
    "deterministic)."""
    if threads is not None:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    exp = experiment_from_payload(payload)
    return sail(exp, range(start, stop))[0]
