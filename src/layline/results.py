"""The results dataset: one xarray.Dataset per race or sweep, its NetCDF file, and the tables read from it.

DESIGN §5. Dims ``run``, ``boat``, ``time``; every recorded variable of the race kernel
(``kernel.record.RECORD``: state, wind, navigation, accelerations, rates, forces and moments by component,
trim) as (run, boat, time) with CF-style units; per-(run, boat) summaries (status, finish and elapsed
time, elapsed time per leg, tacks, gybes, distance sailed, distance made good toward the next mark);
the event log on its own ``event`` dim (up to ``kernel.boat.MAX_EVENTS`` per boat, the last
``kernel.boat.EVENTS_KEPT`` of them kept for the start, roundings, finish and status changes: a boat that logs
hundreds of manoeuvres loses its later ones from the log, never its passing times; ``tacks`` and
``gybes`` are counted apart from it); the course; and attributes holding the scenario text, the
package version, dt and the integrator. ``save``/``load`` round-trip through NetCDF-4 unchanged;
``load`` rejects a missing, truncated or foreign file with one line that names the problem.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from layline import __version__
from layline.course import W_AX, W_AY, W_BX, W_BY, W_PX, W_PY, W_SIDE
from layline.errors import ConfigError, short_repr
from layline.events import EV_FINISH, EV_GYBE, EV_RECOVERED, EV_ROUNDING, EV_START, EV_TACK, EVENT_NAMES, STATUS_NAMES
from layline.files import write_with
from layline.kernel.record import INTERACTION_VARS, RECORD, TRACK_VARS
from layline.race import RaceOutput
from layline.units import KNOT

FORMAT = "layline-results"
FORMAT_VERSION = 1

def to_dataset(outs: RaceOutput | list[RaceOutput], race=None, scenario_text: str = "",
               coords: dict | None = None, keep_tracks: bool = True) -> xr.Dataset:
    """Build the results dataset from one race output (or several runs of the same fleet and course)."""
    outs = [outs] if isinstance(outs, RaceOutput) else list(outs)
    o0 = outs[0]
    names = [b.name for b in o0.boats]
    n_run, n_boat = len(outs), len(names)
    ds = xr.Dataset(coords={"run": np.arange(n_run), "boat": names})
    if keep_tracks:
        n_time = max(o.time.size for o in outs)
        time = max(outs, key=lambda o: o.time.size).time
        ds = ds.assign_coords(time=("time", time, {"units": "s", "long_name": "time since the start signal"}))
        traj = np.full((n_run, n_boat, len(TRACK_VARS), n_time), np.nan)
        for r, o in enumerate(outs):
            traj[r, :, :, : o.time.size] = o.traj
        interacting = any(o.interaction.on for o in outs)
        for k, v in enumerate(RECORD):
            if v.name in INTERACTION_VARS and not interacting:
                continue
            ds[v.name] = (("run", "boat", "time"), traj[:, :, k, :], {"units": v.unit, "long_name": v.description})
    # summaries
    status = np.array([[STATUS_NAMES[s] for s in o.status] for o in outs], dtype=object)
    ds["status"] = (("run", "boat"), status)
    ds["finish_time"] = (("run", "boat"), np.stack([o.finish_time for o in outs]), {"units": "s"})
    ds["tacks"] = (("run", "boat"), np.stack([o.tacks for o in outs]).astype(np.int64))
    ds["gybes"] = (("run", "boat"), np.stack([o.gybes for o in outs]).astype(np.int64))
    ds["waypoints_passed"] = (("run", "boat"), np.stack([o.target for o in outs]).astype(np.int64))
    ds["yacht"] = (("boat",), np.array([b.yacht_name for b in o0.boats], dtype=object))
    ds["color"] = (("boat",), np.array([b.color for b in o0.boats], dtype=object))
    # passing time of each waypoint (start line, marks, finish) from the event log
    n_wp = int(race.course.n_waypoints) if race is not None else int(max(o.target.max() for o in outs)) + 1
    passing = np.full((n_run, n_boat, n_wp), np.nan)
    ev_rows = []
    for r, o in enumerate(outs):
        for b in range(n_boat):
            for t, kind, val in o.events[b]:
                ev_rows.append((r, b, t, EVENT_NAMES[kind], val))
                if kind in (EV_START, EV_ROUNDING, EV_FINISH):
                    w = int(round(val))
                    if 0 <= w < n_wp and not np.isfinite(passing[r, b, w]):
                        passing[r, b, w] = t
    ds = ds.assign_coords(waypoint=np.arange(n_wp))
    ds["passing_time"] = (("run", "boat", "waypoint"), passing, {"units": "s"})
    ds["leg_time"] = (("run", "boat", "leg"), np.diff(passing, axis=2), {"units": "s",
                      "long_name": "elapsed time of each leg (waypoint k to k+1)"})
    ds["elapsed_time"] = (("run", "boat"), ds["finish_time"].values - passing[:, :, 0], {"units": "s",
                          "long_name": "from crossing the start line to finishing"})
    if keep_tracks:
        x = ds["x"].values
        y = ds["y"].values
        step = np.hypot(np.diff(x, axis=2), np.diff(y, axis=2))
        ds["distance_sailed"] = (("run", "boat"), np.nansum(step, axis=2), {"units": "m"})
    if ev_rows:
        er = list(zip(*ev_rows))
    else:
        er = [[], [], [], [], []]
    ds["event_run"] = (("event",), np.asarray(er[0], dtype=np.int64))
    ds["event_boat"] = (("event",), np.asarray(er[1], dtype=np.int64))
    ds["event_time"] = (("event",), np.asarray(er[2], dtype=float), {"units": "s"})
    ds["event_kind"] = (("event",), np.asarray(er[3], dtype=object))
    ds["event_value"] = (("event",), np.asarray(er[4], dtype=float))
    if any(o.interaction.rules for o in outs):
        _incidents(ds, outs, names)
    if race is not None:
        wp = race.course.model.wp
        ds["course_kind"] = (("waypoint",), race.course.model.kind.astype(np.int64))
        for col, name in ((W_AX, "course_ax"), (W_AY, "course_ay"), (W_BX, "course_bx"), (W_BY, "course_by"),
                          (W_PX, "course_px"), (W_PY, "course_py"), (W_SIDE, "course_side")):
            ds[name] = (("waypoint",), wp[:, col].copy(), {"units": "m" if name != "course_side" else "1"})
        ds["course_label"] = (("waypoint",), np.array(race.course.labels, dtype=object))
        sim = race.scenario.simulation
        ds.attrs.update(
            start_utc=sim.start_utc,
            origin_lat_deg=float(sim.origin_lat_deg) if sim.origin_lat_deg is not None else np.nan,
            origin_lon_deg=float(sim.origin_lon_deg) if sim.origin_lon_deg is not None else np.nan,
            seed=int(sim.seed),
            scenario_name=race.scenario.name,
        )
        scenario_text = scenario_text or race.scenario.text
    for name, values in (coords or {}).items():
        ds = ds.assign_coords({name: ("run", np.asarray(values))})
    ds.attrs.update(
        format=FORMAT,
        format_version=FORMAT_VERSION,
        layline_version=__version__,
        dt_s=float(o0.dt),
        integrator="classical RK4, fixed step (layline.integrate.rk4_step)",
        scenario=scenario_text,
    )
    return ds


def save(ds: xr.Dataset, path: str | Path) -> Path:
    """Write the dataset to NetCDF-4, whole or not at all (``layline.files``: a failed, interrupted or
    disk-full write leaves an earlier file at ``path`` as it was)."""
    enc = {v: {"zlib": True, "complevel": 1} for v in ds.data_vars if ds[v].dtype.kind == "f"}
    return write_with(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4", encoding=enc), "the results file")


def load(path: str | Path) -> xr.Dataset:
    """Read a results file written by ``save``; a missing, truncated or foreign file is a ConfigError."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"results = {str(p)!r}: no such file")
    try:
        ds = xr.load_dataset(p, engine="netcdf4")
    except Exception as exc:  # netCDF4/HDF5 raise OSError, ValueError, RuntimeError for broken files
        raise ConfigError(f"{p}: not a readable NetCDF file ({type(exc).__name__}: {exc})") from None
    if ds.attrs.get("format") != FORMAT:
        raise ConfigError(f"{p}: attribute format = {ds.attrs.get('format')!r}: expected {FORMAT!r} "
                          "(a results file written by layline)")
    missing = [v for v in ("status", "finish_time", "event_kind") if v not in ds]
    if missing:
        raise ConfigError(f"{p}: variables {missing} are missing: expected a complete layline results file")
    _check_layout(ds, p)
    return ds


_COURSE_VARS = ("course_kind", "course_ax", "course_ay", "course_bx", "course_by", "course_px", "course_py",
                "course_side", "course_label")


_LAYOUT = {**{v: ("run", "boat", "time") for v in TRACK_VARS},
           **{v: ("waypoint",) for v in _COURSE_VARS},
           **{v: ("run", "boat") for v in ("status", "finish_time", "tacks", "gybes", "waypoints_passed",
                                          "elapsed_time", "distance_sailed")},
           "passing_time": ("run", "boat", "waypoint"), "leg_time": ("run", "boat", "leg"),
           **{v: ("event",) for v in ("event_run", "event_boat", "event_time", "event_kind", "event_value")}}


def _check_layout(ds: xr.Dataset, p: Path) -> None:
    """What every reader of a results file relies on: the variables on their dimensions in their order,
    at least one run, boat and (with tracks) time sample, finite increasing times, printable unique boat
    names, events that point at existing runs and boats. A ConfigError naming the first thing wrong."""
    from layline.inputs import Text

    course = [v for v in ds.data_vars if str(v).startswith("course_")]
    # the interaction's variables are recorded only when boats interacted (a race of boats that sail alone
    # is bit-identical to one from before boats met)
    solo = [v for v in TRACK_VARS if v not in INTERACTION_VARS]
    wanted = [*(solo if "time" in ds.dims else ()), *(_COURSE_VARS if course else ())]
    missing = [v for v in wanted if v not in ds]
    if missing:
        raise ConfigError(f"{p}: variables {missing[:5]}{' ...' if len(missing) > 5 else ''} are missing: "
                          "expected a complete layline results file")
    for v, dims in _LAYOUT.items():
        if v in ds and ds[v].dims != dims:
            raise ConfigError(f"{p}: variable {v} has dimensions {ds[v].dims}: expected {dims}")
    for dim in ("run", "boat") + (("time",) if "time" in ds.dims else ()):
        if ds.sizes.get(dim, 0) < 1:
            raise ConfigError(f"{p}: dimension {dim} has length {ds.sizes.get(dim, 0)}: expected at least 1")
    if "time" in ds.coords:
        t = np.asarray(ds["time"].values, dtype=float)
        if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)):
            raise ConfigError(f"{p}: coordinate time: expected finite times, increasing")
    names = [str(b) for b in ds["boat"].values]
    rule = Text(min_chars=1)
    for b, name in enumerate(names):
        why = rule.problem(name)
        if why is not None:
            raise ConfigError(f"{p}: boat[{b}] = {short_repr(name)}: expected {why}")
    if len(set(names)) != len(names):
        raise ConfigError(f"{p}: boat names {names}: expected unique names")
    for v, n in (("event_run", ds.sizes["run"]), ("event_boat", ds.sizes["boat"])):
        idx = np.asarray(ds[v].values) if v in ds else np.zeros(0, dtype=np.int64)
        if idx.size and (idx.min() < 0 or idx.max() >= n):
            raise ConfigError(f"{p}: variable {v}: indices {int(idx.min())}-{int(idx.max())}: expected 0-{n - 1}")


def summary_table(ds: xr.Dataset, run: int = 0) -> pd.DataFrame:
    """Position, boat, status, finish and elapsed time, time per leg, tacks, gybes, distance sailed."""
    d = ds.isel(run=run)
    rows = []
    for b, name in enumerate(d["boat"].values):
        row = {
            "boat": str(name),
            "status": str(d["status"].values[b]),
            "finish_time_s": float(d["finish_time"].values[b]),
            "elapsed_s": float(d["elapsed_time"].values[b]),
            "tacks": int(d["tacks"].values[b]),
            "gybes": int(d["gybes"].values[b]),
        }
        if "distance_sailed" in d:
            row["distance_nm"] = float(d["distance_sailed"].values[b]) / 1852.0
        for k, t in enumerate(d["leg_time"].values[b]):
            row[f"leg{k + 1}_s"] = float(t)
        rows.append(row)
    df = pd.DataFrame(rows)
    finished = df["status"] == "finished"
    df["position"] = np.nan
    order = df[finished].sort_values("finish_time_s").index
    df.loc[order, "position"] = np.arange(1, len(order) + 1)
    # the rest by waypoints passed, then by distance to the next mark at the end
    passed = d["waypoints_passed"].values
    rest = df[~finished].copy()
    if len(rest):
        rest["_wp"] = passed[rest.index]
        rest = rest.sort_values("_wp", ascending=False)
        df.loc[rest.index, "position"] = np.arange(len(order) + 1, len(df) + 1)
    df["position"] = df["position"].astype(int)
    return df.sort_values("position").reset_index(drop=True)


def manoeuvres(ds: xr.Dataset, run: int = 0) -> pd.DataFrame:
    """Every tack and gybe: duration, minimum speed, heading and track change, distance lost.

    Duration runs from the call to the recovery (speed back to the navigator's fraction of its pre-tack
    value, or 60 s if none is logged); the heading change and the track change (of the course through
    the water, heading - leeway: what a tacking angle read off the track is) are measured between the
    call and the end; close-hauled they differ by the leeway on both tacks;
    the distance lost is what the boat would have made good toward (or away from) the wind at its
    pre-manoeuvre VMG over the same time, minus what it made good.
    """
    d = ds.isel(run=run)
    if "time" not in d.dims:
        return pd.DataFrame()
    t = d["time"].values
    ev_r = ds["event_run"].values
    rows = []
    for b, name in enumerate(d["boat"].values):
        sel = (ev_r == run) & (ds["event_boat"].values == b)
        times = ds["event_time"].values[sel]
        kinds = ds["event_kind"].values[sel]
        x = d["x"].values[b]
        y = d["y"].values[b]
        spd = np.hypot(d["u"].values[b], d["v"].values[b])
        hdg = d["heading"].values[b]
        trk = hdg - d["leeway"].values[b]
        vmg = d["vmg"].values[b]
        twd = d["twd"].values[b]
        for i, (t0, kind) in enumerate(zip(times, kinds)):
            if kind not in (EVENT_NAMES[EV_TACK], EVENT_NAMES[EV_GYBE]):
                continue
            later = [tt for tt, kk in zip(times[i + 1:], kinds[i + 1:]) if kk == EVENT_NAMES[EV_RECOVERED]]
            t1 = later[0] if later else t0 + 60.0
            i0 = int(np.searchsorted(t, t0))
            i1 = min(int(np.searchsorted(t, t1)), t.size - 1)
            if i0 >= t.size or not np.isfinite(x[i0]) or i1 <= i0:
                continue
            seg = slice(i0, i1 + 1)
            up = twd[i0]
            ux, uy = math.sin(up), math.cos(up)  # unit vector toward the wind
            made = (x[i1] - x[i0]) * ux + (y[i1] - y[i0]) * uy
            expected = vmg[i0] * (t[i1] - t[i0])
            dh = math.degrees((hdg[i1] - hdg[i0] + math.pi) % (2 * math.pi) - math.pi)
            dk = math.degrees((trk[i1] - trk[i0] + math.pi) % (2 * math.pi) - math.pi)
            rows.append({
                "boat": str(name), "kind": kind, "time_s": float(t0), "duration_s": float(t[i1] - t[i0]),
                "speed_before_kn": float(spd[i0] / KNOT), "min_speed_kn": float(np.nanmin(spd[seg]) / KNOT),
                "min_speed_fraction": float(np.nanmin(spd[seg]) / spd[i0]) if spd[i0] > 0 else np.nan,
                "heading_change_deg": dh,
                "track_change_deg": dk,
                "distance_lost_m": float(math.copysign(1.0, vmg[i0]) * (expected - made)),
            })
    return pd.DataFrame(rows)


def _incidents(ds: xr.Dataset, outs, names) -> None:
    """The racing rules' incident table on its own ``incident`` dim (kernel.encounters): when, the run, the boat
    at fault and the other (-1: a mark), the rule, contact or not, and where both were."""
    rows = [(r, inc) for r, o in enumerate(outs) for inc in o.incidents]
    idx = {n: i for i, n in enumerate(names)}
    ds["incident_time"] = (("incident",), np.array([i["t"] for _, i in rows], dtype=float), {"units": "s"})
    ds["incident_run"] = (("incident",), np.array([r for r, _ in rows], dtype=np.int64))
    ds["incident_boat"] = (("incident",), np.array([idx[i["boat"]] for _, i in rows], dtype=np.int64),
                           {"long_name": "the boat at fault (index on the boat dim)"})
    ds["incident_other"] = (("incident",), np.array([idx[i["other"]] if i["other"] is not None else -1
                                                      for _, i in rows], dtype=np.int64),
                            {"long_name": "the other boat (-1: a mark, rule 31)"})
    ds["incident_rule"] = (("incident",), np.array([i["rule"] for _, i in rows], dtype=object),
                           {"long_name": "the rule broken (RRS 2025-2028 number)"})
    ds["incident_contact"] = (("incident",), np.array([i["contact"] for _, i in rows], dtype=np.int64))
    for key in ("x", "y", "x_other", "y_other"):
        ds[f"incident_{key}"] = (("incident",), np.array([i[key] for _, i in rows], dtype=float), {"units": "m"})


def incident_table(ds: xr.Dataset) -> pd.DataFrame:
    """The incidents of a results dataset (empty when the race was sailed without the rules)."""
    if "incident_time" not in ds:
        return pd.DataFrame(columns=["run", "time_s", "boat", "other", "rule", "contact"])
    names = [str(n) for n in ds["boat"].values]
    return pd.DataFrame({
        "run": ds["incident_run"].values,
        "time_s": ds["incident_time"].values,
        "boat": [names[int(b)] for b in ds["incident_boat"].values],
        "other": [names[int(b)] if b >= 0 else "mark" for b in ds["incident_other"].values],
        "rule": [str(r) for r in ds["incident_rule"].values],
        "contact": ds["incident_contact"].values.astype(bool),
    })
