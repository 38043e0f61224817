"""The random check: seeded random short races sailed through the library, and what went wrong in them, as JSON.

Each race ``i`` of a run with seed ``S`` is drawn from its own generator ``numpy.random.default_rng([S, i])``,
so a race is re-run alone from ``(S, i)`` whatever the size of the run (``--seed S --race i``, which also
writes its scenario with ``--write-scenario FILE.toml``). What is drawn:

- the wind: 3-12 m/s (uniform) from anywhere; a steady base or (one race in five) a gridded base, a
  NetCDF written for the race (2 x 2 km nodes, every hour for 3 h, speed within +-15 % and direction
  within +-12 deg of the base, varying in space and time); plus 0-2 components drawn from every kind the
  scenario knows (schedule, oscillating, persistent, gusts, stochastic shifts) with moderate parameters
  (shifts of 3-20 deg, speed changes of 5-20 % of the base speed);
- the course: every kind the scenario knows (windward-leeward, triangle, upwind beat, a list of marks
  and gates) with legs of 0.25-0.6 nm, one or two laps, either rounding side;
- 1-4 boats, each of the two built-in yachts (yd41, acc-v5) at random, with a random crew and strategy:
  helmsman (kp, ki_per_s, kd_s, lag_s, tack_rate_deg_s, turn_rate_deg_s, gain_quality, noise_deg) and
  trimmer (mode, lag_s, bias_deg, heel_limit_deg, kp_heel, ki_heel_per_s, kd_heel_s, trim_rate_deg_s,
  tack_delay_s, depower_heel_deg) parameters drawn log-uniformly between half and twice their defaults
  (``noise_deg`` uniform in [0, 1.5], ``bias_deg`` in [-5, 5], ``heel_limit_deg`` in [18, 32],
  ``depower_heel_deg`` in [heel limit - 8, heel limit], then clipped to the settings' valid ranges): a
  plausible crew, not the edges of what validates; half the boats a built-in strategy, the other half a
  strategy table (tack on headers or not, header 4-20 deg, reaction 0-30 s, tack interval 10-90 s,
  overstand 0-8 deg, a favoured side with a corridor, steering the beat by TWA or AWA);
- the time allowed: 900 s plus the course's length (start to finish through every mark) at 0.8 m/s.

Each race is built with ``scenario.build`` and sailed with ``Race.run`` (dt 0.05 s, records every 1 s).
Findings, per boat then counted:

- ``status``: what the kernel reported (finished, out of time, capsized, diverged; DESIGN rule 7);
- rounding turn: for every rounding event (a mark rounded or a gate passed, ``EV_ROUNDING``) at time t,
  the boat's recorded heading (1 s records, unwrapped) over [t - 60 s, t + 60 s] (``ROUND_WINDOW_S``); the
  turn is its range, max - min, in degrees: a clean rounding turns 90-180 deg, a tack or gybe beside it
  adds its angle in the same direction at most, a loop round the mark adds 360. A race counts in
  ``races_rounding_turn_over_270`` (and ``..._over_300``) when any of its boats has a rounding whose turn
  exceeds 270 deg (300 deg). The same range over the last 120 s before a finish is ``finish_turn_deg``
  (a boat circling the finish line);
- heel excess: the largest recorded |heel| (1 s records, from the start of the race to the boat's stop)
  less that boat's trimmer ``heel_limit_deg``; a race counts in ``races_heel_over_limit_by_15`` when any
  of its boats exceeds its limit by more than 15 deg (a capsized boat counts: it heeled past 80 deg).

The JSON (the last line printed; ``-o FILE`` also writes it, to a temporary file renamed) has the counts,
the boats per status, the counts above, and ``worst``: the races with the largest rounding turns and heel
excesses and the boats that did not finish (diverged and capsized first; up to ``--worst`` each), each
with its seed, race index and a one-line summary of its scenario. No finding is judged here: the figures
are what the README quotes.
``--quick`` sails 12 races (a CI-sized run, well under a minute on a warm cache); the default is 1000.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from layline.files import write_text

ROUND_WINDOW_S = 60.0  # heading range taken over [t - W, t + W] round a rounding [s]
FINISH_WINDOW_S = 120.0  # ... over [t - W, t] before a finish [s]
TURN_LIMITS_DEG = (270.0, 300.0)
HEEL_EXCESS_DEG = 15.0
QUICK_RACES = 12
FULL_RACES = 1000
YACHTS = ("yd41", "acc-v5")
COURSE_KINDS = ("windward_leeward", "triangle", "upwind_beat", "marks")
COMPONENT_KINDS = ("schedule", "oscillating", "persistent", "gusts", "stochastic_shifts")
STRATEGIES = ("tack_on_headers", "layline", "favour_left", "favour_right", "conservative", "aggressive")
SPEED_FLOOR_MS = 0.8  # the time allowed: the course's length at this speed ...
TIME_MARGIN_S = 900.0  # ... plus this

# (name, default, lo, hi) of the crew settings drawn log-uniformly in [default / 2, 2 default] ∩ [lo, hi]
HELM = (("kp", 1.2, 0.0, 20.0), ("ki_per_s", 0.08, 0.0, 10.0), ("kd_s", 2.5, 0.0, 50.0), ("lag_s", 0.3, 0.0, 10.0),
        ("tack_rate_deg_s", 5.0, 0.0, 90.0), ("turn_rate_deg_s", 6.0, 0.0, 90.0), ("gain_quality", 1.0, 0.0, 5.0))
TRIM = (("lag_s", 1.0, 0.0, 30.0), ("kp_heel", 0.5, 0.0, 20.0), ("ki_heel_per_s", 0.15, 0.0, 20.0),
        ("kd_heel_s", 1.0, 0.0, 20.0), ("trim_rate_deg_s", 10.0, 0.0, 90.0), ("tack_delay_s", 1.5, 0.0, 30.0))


def _r(x: float, nd: int = 3) -> float:
    return round(float(x), nd)


def _loguniform(rng, default: float, lo: float, hi: float) -> float:
    v = default * 2.0 ** rng.uniform(-1.0, 1.0)
    return _r(min(max(v, lo), hi), 4)


def _component(rng, kind: str, tws: float) -> dict:
    """A wind component of ``kind``; its speed changes are fractions of the base speed ``tws`` [m/s]."""
    if kind == "schedule":
        changes, t = [], 0.0
        for _ in range(int(rng.integers(1, 4))):
            t += float(rng.uniform(120.0, 600.0))
            ch = {"time_s": _r(t, 1), "ramp_s": _r(rng.choice([0.0, rng.uniform(10.0, 120.0)]), 1),
                  "dtwd_deg": _r(rng.uniform(-20.0, 20.0), 2)}
            if rng.random() < 0.4:
                ch["dtws_ms"] = _r(tws * rng.uniform(-0.1, 0.1), 3)
            changes.append(ch)
        return {"kind": kind, "changes": changes}
    if kind == "oscillating":
        c = {"kind": kind, "amplitude_deg": _r(rng.uniform(3.0, 15.0), 2), "period_s": _r(rng.uniform(180.0, 900.0), 1),
             "random_phase": True}
        if rng.random() < 0.5:
            c["speed_amplitude_ms"] = _r(tws * rng.uniform(0.05, 0.15), 3)
        return c
    if kind == "persistent":
        return {"kind": kind, "rate_deg_per_min": _r(rng.uniform(-1.5, 1.5), 3),
                "start_s": _r(rng.uniform(0.0, 600.0), 1), "end_s": _r(rng.uniform(900.0, 2400.0), 1)}
    if kind == "gusts":
        return {"kind": kind, "mean_interval_s": _r(rng.uniform(45.0, 240.0), 1),
                "duration_s": _r(rng.uniform(20.0, 90.0), 1), "strength_ms": _r(tws * rng.uniform(0.08, 0.2), 3),
                "lull_fraction": _r(rng.uniform(0.0, 0.5), 2),
                "veer_deg_per_ms": _r(rng.uniform(-3.0, 3.0), 2), "width_nm": _r(rng.uniform(0.2, 0.8), 2)}
    return {"kind": kind, "mean_interval_s": _r(rng.uniform(60.0, 300.0), 1),
            "magnitude_sd_deg": _r(rng.uniform(3.0, 12.0), 2), "persistence_s": _r(rng.uniform(120.0, 600.0), 1)}


def _gridded_file(rng, path: Path, tws: float, twd_deg: float) -> None:
    """A NetCDF-CF wind on a 2 km grid over +-8 km, every hour for 3 h (the course frame, metres): past
    the race's time allowed (the sampler has no wind after a grid's last time: a boat there diverges)."""
    import xarray as xr

    axis = np.arange(-8000.0, 8000.1, 2000.0)
    n = axis.size
    times = [0.0, 3600.0, 7200.0, 10800.0]
    spd = tws * (1.0 + rng.uniform(-0.15, 0.15, (len(times), n, n)))
    d = np.radians(twd_deg + rng.uniform(-12.0, 12.0, (len(times), n, n)))
    ds = xr.Dataset(
        {"u": (("time", "y", "x"), -spd * np.sin(d), {"standard_name": "eastward_wind", "units": "m s-1"}),
         "v": (("time", "y", "x"), -spd * np.cos(d), {"standard_name": "northward_wind", "units": "m s-1"})},
        coords={"time": ("time", times, {"units": "s"}), "x": ("x", axis, {"units": "m"}),
                "y": ("y", axis, {"units": "m"})},
    )
    tmp = path.with_name(path.name + ".tmp")
    ds.to_netcdf(tmp)
    os.replace(tmp, path)


def _marks_course(rng, twd_deg: float) -> dict:
    """A list course laid to the wind: a beat to the first mark, then 1-2 more marks or a gate, a finish."""
    th = math.radians(twd_deg)
    up = np.array([math.sin(th), math.cos(th)])
    right = np.array([math.cos(th), -math.sin(th)])
    side = str(rng.choice(["port", "starboard"]))

    def pt(u, r):
        return [_r(c, 4) for c in u * up + r * right]

    first = rng.uniform(0.3, 0.6)
    marks = [{**dict(zip(("x_nm", "y_nm"), pt(first, 0.0), strict=True)), "rounding": side}]
    if rng.random() < 0.5:  # a reach out to a wing mark, back down to a leeward gate
        wing = rng.uniform(0.2, 0.4) * (1.0 if side == "port" else -1.0)
        marks.append({**dict(zip(("x_nm", "y_nm"), pt(0.5 * first, -wing), strict=True)), "rounding": side})
    marks.append({"gate_nm": [pt(0.05, -0.025), pt(0.05, 0.025)]})
    finish = {"a_nm": pt(first * 0.6, -0.05), "b_nm": pt(first * 0.6, 0.05)}
    return {"kind": "marks", "start": {"a_nm": pt(0.0, -0.05), "b_nm": pt(0.0, 0.05)}, "marks": marks,
            "finish": finish, "twd_deg": _r(twd_deg, 3)}


def _course(rng, kind: str, twd_deg: float) -> dict:
    side = str(rng.choice(["port", "starboard"]))
    leg = _r(rng.uniform(0.25, 0.6), 3)
    if kind == "windward_leeward":
        return {"kind": kind, "leg_nm": leg, "laps": int(rng.integers(1, 3)), "rounding": side,
                "leeward": str(rng.choice(["gate", "mark"]))}
    if kind == "triangle":
        return {"kind": kind, "leg_nm": leg, "laps": 1, "rounding": side,
                "reach_angle_deg": _r(rng.uniform(45.0, 70.0), 2)}
    if kind == "upwind_beat":
        return {"kind": kind, "leg_nm": leg, "finish": str(rng.choice(["line", "mark"])), "rounding": side}
    return _marks_course(rng, twd_deg)


def _crew(rng) -> tuple[dict, dict]:
    helm = {n: _loguniform(rng, d, lo, hi) for n, d, lo, hi in HELM}
    helm["noise_deg"] = _r(rng.uniform(0.0, 1.5), 3)
    trim = {n: _loguniform(rng, d, lo, hi) for n, d, lo, hi in TRIM}
    trim["mode"] = str(rng.choice(["optimal", "sheeting"]))
    trim["bias_deg"] = _r(rng.uniform(-5.0, 5.0), 3)
    trim["heel_limit_deg"] = _r(rng.uniform(18.0, 32.0), 3)
    trim["depower_heel_deg"] = _r(trim["heel_limit_deg"] - rng.uniform(0.0, 8.0), 3)
    return helm, trim


def _strategy(rng):
    if rng.random() < 0.5:
        return str(rng.choice(STRATEGIES))
    s = {"kind": "random", "tack_on_headers": bool(rng.random() < 0.7), "header_deg": _r(rng.uniform(4.0, 20.0), 2),
         "reaction_s": _r(rng.uniform(0.0, 30.0), 2), "min_tack_interval_s": _r(rng.uniform(10.0, 90.0), 1),
         "overstand_deg": _r(rng.uniform(0.0, 8.0), 2), "upwind_steering": str(rng.choice(["twa", "awa"]))}
    fav = str(rng.choice(["none", "left", "right"]))
    if fav != "none":
        s["favour"] = fav
        s["corridor_nm"] = _r(rng.uniform(0.1, 0.3), 3)
    return s


def draw_scenario(seed: int, index: int, workdir: Path) -> dict:
    """Race ``index`` of a run with ``seed``: the scenario table (a gridded wind's file written in workdir)."""
    rng = np.random.default_rng([seed, index])
    tws = _r(rng.uniform(3.0, 12.0), 3)
    twd = _r(rng.uniform(0.0, 360.0), 3)
    gridded = rng.random() < 0.2
    comps = [_component(rng, str(k), tws) for k in rng.choice(COMPONENT_KINDS, int(rng.integers(0, 3)), replace=False)]
    if gridded:
        path = workdir / f"wind-{seed}-{index}.nc"
        _gridded_file(rng, path, tws, twd)
        wind = {"kind": "gridded", "file": str(path), "components": comps}
    else:
        wind = {"tws_ms": tws, "twd_deg": twd, "components": comps}
    kind = str(rng.choice(COURSE_KINDS))
    course = _course(rng, kind, twd)
    boats = []
    for b in range(int(rng.integers(1, 5))):
        helm, trim = _crew(rng)
        boats.append({"name": f"B{b + 1}", "yacht": str(rng.choice(YACHTS)), "strategy": _strategy(rng),
                      "helmsman": helm, "trimmer": trim})
    sim = {"dt_s": 0.05, "duration_s": 3600.0, "record_interval_s": 1.0, "seed": int(rng.integers(0, 2**31))}
    return {"name": f"random-{seed}-{index}", "simulation": sim, "wind": wind, "course": course, "boats": boats,
            "_meta": {"tws_ms": tws, "twd_deg": twd, "wind_base": "gridded" if gridded else "steady"}}


def _course_length_m(course) -> float:
    """Start to finish through every waypoint's aim point [m]."""
    from layline.course import W_PX, W_PY

    p = course.model.wp[:, [W_PX, W_PY]]
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


def summary(d: dict) -> str:
    """One line: course, wind, boats."""
    c = d["course"]
    if c["kind"] == "marks":
        cs = f"marks ({len(c['marks'])} marks/gates, {c['marks'][0]['rounding']})"
    else:
        cs = f"{c['kind']} {c['leg_nm']} nm" + (f" x{c['laps']}" if "laps" in c else "") + f" {c['rounding']}"
    m = d["_meta"]
    comps = "+".join(k["kind"] for k in d["wind"]["components"]) or "no components"
    boats = ", ".join(f"{b['name']} {b['yacht']} {b['strategy'] if isinstance(b['strategy'], str) else 'table'}"
                      f" (heel limit {b['trimmer']['heel_limit_deg']:.0f})" for b in d["boats"])
    return f"{cs}; {m['wind_base']} {m['tws_ms']:.1f} m/s from {m['twd_deg']:.0f} deg, {comps}; {boats}"


def turn_deg(t: np.ndarray, heading: np.ndarray, t0: float, t1: float) -> float:
    """The range (max - min) of the unwrapped heading [rad] recorded at times t in [t0, t1], in degrees."""
    ok = np.isfinite(heading)
    t, h = t[ok], np.unwrap(heading[ok])
    w = (t >= t0) & (t <= t1)
    return float(np.degrees(np.ptp(h[w]))) if w.any() else 0.0


def sail(seed: int, index: int, workdir: Path) -> dict:
    """Draw, build and sail race ``index``; its findings per boat."""
    from layline import scenario
    from layline.errors import ConfigError
    from layline.events import EV_FINISH, EV_ROUNDING, STATUS_NAMES
    from layline.kernel.record import index as var

    d = draw_scenario(seed, index, workdir)
    table = {k: v for k, v in d.items() if k != "_meta"}
    try:
        race = scenario.build(scenario.scenario_from_dict(table, where=d["name"]))
    except ConfigError as exc:  # a draw the scenario rejects is a finding too, not the end of the run
        return {"seed": seed, "race": index, "summary": summary(d), "rejected": str(exc), "boats": []}
    duration = TIME_MARGIN_S + _course_length_m(race.course) / SPEED_FLOOR_MS
    race.duration = round(duration, 1)
    d["simulation"]["duration_s"] = race.duration
    out = race.run()
    ih, iphi = var("heading"), var("heel")
    boats = []
    for b, spec in enumerate(d["boats"]):
        hdg, heel = out.traj[b, ih], out.traj[b, iphi]
        rounds = [(ev_t, int(v)) for ev_t, k, v in out.events[b] if k == EV_ROUNDING]
        turns = [turn_deg(out.time, hdg, tr - ROUND_WINDOW_S, tr + ROUND_WINDOW_S) for tr, _ in rounds]
        fin = [ev_t for ev_t, k, _ in out.events[b] if k == EV_FINISH]
        finish_turn = turn_deg(out.time, hdg, fin[0] - FINISH_WINDOW_S, fin[0]) if fin else None
        worst = int(np.argmax(turns)) if turns else None
        heel = heel[np.isfinite(heel)]  # NaN after the boat stopped (and a diverged boat's last record)
        max_heel = float(np.degrees(np.abs(heel).max())) if heel.size else float("nan")
        boats.append({
            "boat": spec["name"], "yacht": spec["yacht"], "status": STATUS_NAMES[int(out.status[b])],
            "finish_time_s": _r(out.finish_time[b], 2) if math.isfinite(out.finish_time[b]) else None,
            "max_rounding_turn_deg": _r(turns[worst], 1) if turns else 0.0,
            "max_turn_at": ({"t_s": _r(rounds[worst][0], 1), "waypoint": rounds[worst][1]} if turns else None),
            "finish_turn_deg": _r(finish_turn, 1) if finish_turn is not None else None,
            "max_heel_deg": _r(max_heel, 2), "heel_limit_deg": spec["trimmer"]["heel_limit_deg"],
            "heel_excess_deg": _r(max_heel - spec["trimmer"]["heel_limit_deg"], 2),
        })
    return {"seed": seed, "race": index, "summary": summary(d), "duration_s": race.duration, "boats": boats}


def _sail_one(args) -> dict:
    seed, index, workdir = args
    warnings.simplefilter("ignore")
    return sail(seed, index, Path(workdir))


def findings(races: list[dict], seed: int, n_worst: int) -> dict:
    """The counts and the worst cases of sailed races (``sail`` rows)."""
    from layline.events import STATUS_NAMES

    boats = [(r, b) for r in races for b in r["boats"]]
    rejected = [r for r in races if "rejected" in r]
    out = {"seed": seed, "races": len(races) - len(rejected), "boats": len(boats),
           "boats_by_status": {s: sum(b["status"] == s for _, b in boats) for s in STATUS_NAMES if s != "racing"}}
    racing = sum(b["status"] == "racing" for _, b in boats)
    if racing:  # a boat still racing at the end is a kernel bug: say so
        out["boats_by_status"]["racing"] = racing
    for lim in TURN_LIMITS_DEG:
        out[f"races_rounding_turn_over_{lim:.0f}"] = sum(
            any(b["max_rounding_turn_deg"] > lim for b in r["boats"]) for r in races)
    out[f"races_finish_turn_over_{TURN_LIMITS_DEG[0]:.0f}"] = sum(
        any((b["finish_turn_deg"] or 0.0) > TURN_LIMITS_DEG[0] for b in r["boats"]) for r in races)
    out[f"races_heel_over_limit_by_{HEEL_EXCESS_DEG:.0f}"] = sum(
        any(b["heel_excess_deg"] > HEEL_EXCESS_DEG for b in r["boats"]) for r in races)
    out["races_rejected"] = len(rejected)  # drawn scenarios that scenario.build refused (ConfigError)
    out["definitions"] = {
        "rounding_turn": f"range of the unwrapped heading within {ROUND_WINDOW_S:.0f} s either side of a rounding "
                         "event (mark or gate), 1 s records [deg]",
        "finish_turn": f"range of the unwrapped heading over the {FINISH_WINDOW_S:.0f} s before the finish [deg]",
        "heel_excess": "largest recorded |heel| (1 s records) less the boat's trimmer heel_limit_deg [deg]",
    }

    def case(r, b, key):
        return {"seed": r["seed"], "race": r["race"], "boat": b["boat"], key: b[key], "status": b["status"],
                "summary": r["summary"],
                "rerun": f"python benchmarks/random_races.py --seed {r['seed']} --race {r['race']}"}

    by_turn = sorted(boats, key=lambda rb: -rb[1]["max_rounding_turn_deg"])[:n_worst]
    by_heel = sorted(boats, key=lambda rb: -rb[1]["heel_excess_deg"])[:n_worst]
    severity = {"diverged": 0, "capsized": 1, "racing": 2, "out_of_time": 3}
    unfinished = sorted((rb for rb in boats if rb[1]["status"] != "finished"),
                        key=lambda rb: severity[rb[1]["status"]])[:n_worst]
    out["worst"] = {
        "rounding_turn": [case(r, b, "max_rounding_turn_deg") | {"at": b["max_turn_at"]} for r, b in by_turn],
        "heel_excess": [case(r, b, "heel_excess_deg") for r, b in by_heel],
        "not_finished": [case(r, b, "finish_time_s") for r, b in unfinished],
        "rejected": [{"seed": r["seed"], "race": r["race"], "error": r["rejected"], "summary": r["summary"]}
                     for r in rejected[:n_worst]],
    }
    return out


class _Serial:
    """``map`` in this process (the pool of one job)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    @staticmethod
    def map(fn, items):
        return map(fn, items)


def run(seed: int, n: int, jobs: int = 1, n_worst: int = 5, first: int = 0,
        progress: int = 0) -> tuple[dict, list[dict]]:
    """Sail races first .. first + n - 1 of ``seed``; returns (findings, the per-race rows). ``progress``:
    a line on stderr every that many races (0: none)."""
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory(prefix="layline-random-") as work:
        args = [(seed, i, work) for i in range(first, first + n)]
        races = []
        with ProcessPoolExecutor(jobs) if jobs > 1 else _Serial() as pool:
            for r in pool.map(_sail_one, args):
                races.append(r)
                if progress and len(races) % progress == 0:
                    print(f"random_races: {len(races)}/{n} races", file=sys.stderr, flush=True)
    return findings(races, seed, n_worst), races


def _write_json(obj: dict, path: Path) -> None:
    """The figures as JSON, through a temporary file (``layline.files.write_text``)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text(path, json.dumps(obj, indent=1) + "\n", "the figures")


def _write_scenario(seed: int, index: int, path: Path) -> None:
    """Race (seed, index)'s scenario as TOML (a gridded wind's NetCDF beside it), with its time allowed."""
    import tomli_w

    from layline import scenario

    path.parent.mkdir(parents=True, exist_ok=True)
    d = draw_scenario(seed, index, path.parent)
    table = {k: v for k, v in d.items() if k != "_meta"}
    race = scenario.build(scenario.scenario_from_dict(table, where=d["name"]))
    table["simulation"]["duration_s"] = round(TIME_MARGIN_S + _course_length_m(race.course) / SPEED_FLOOR_MS, 1)
    if "file" in table["wind"]:
        table["wind"]["file"] = Path(table["wind"]["file"]).name  # found next to the scenario file
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(f"# {summary(d)}\n" + tomli_w.dumps(table), encoding="utf-8")
    os.replace(tmp, path)


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=f"{QUICK_RACES} races instead of {FULL_RACES}")
    ap.add_argument("--races", type=int, default=None, help="number of races (overrides --quick)")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--race", type=int, default=None, help="sail only this race of the seed (re-run a worst case)")
    ap.add_argument("--write-scenario", type=Path, default=None, help="with --race: write its scenario TOML here")
    ap.add_argument("--jobs", type=int, default=1, help="processes (the figures do not depend on it)")
    ap.add_argument("--worst", type=int, default=10, help="worst cases listed per finding")
    ap.add_argument("--progress", type=int, default=0, help="a line on stderr every N races")
    ap.add_argument("-o", "--output", type=Path, default=None, help="also write the JSON here")
    ns = ap.parse_args(argv)
    if ns.race is not None and ns.write_scenario is not None:
        _write_scenario(ns.seed, ns.race, ns.write_scenario)
    n = 1 if ns.race is not None else (ns.races if ns.races is not None else (QUICK_RACES if ns.quick else FULL_RACES))
    t0 = time.perf_counter()
    res, races = run(ns.seed, n, ns.jobs, ns.worst, first=ns.race or 0, progress=ns.progress)
    res["wall_s"] = _r(time.perf_counter() - t0, 1)
    if ns.race is not None:
        res["race_rows"] = races
    if ns.output is not None:
        _write_json(res, ns.output)
    print(json.dumps(res))
    return res


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
