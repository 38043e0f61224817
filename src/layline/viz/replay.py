"""The 3D race replay: its data schema, the data from arrays or from results, and the self-contained page.

The replay data is built from arrays (:func:`replay_data_from_arrays`) or from a results dataset
through the race readout (:func:`replay_data_from_dataset`, :mod:`layline.viz.readout`) and checked
(:func:`validate_replay_data`); :func:`write_html` writes the page, :func:`write_replay` a results
file's page (and its X3D scene, :mod:`layline.viz.x3d`). The page is one HTML file that works
offline: the viewer bundle (our JavaScript on three.js, built from ``web/`` into the package-data
file ``viz/assets/replay.bundle.js``) and the race data as ``<script id="race-data"
type="application/json">``. Nothing is fetched from the network.

Replay data (schema version 1)
------------------------------
Course frame: local east-north (x east, y north, metres) round the course origin. Times in
seconds from the start gun (negative before it). Angles in degrees, speeds in knots. ``null``
in an optional array means "no value at this sample" (shown as "–")::

    {
      "meta":   {"schema": 1, "generator": "layline 0.1.0", "title": "...",
                 "hull_length_m": 10.0,           # default drawn length of every boat
                 "start_utc": "2026-06-01T12:00:00Z",  # optional: the clock also shows UTC
                 "dt_s": 0.5, ...},               # free-form otherwise
      "course": {"marks": [{"name": "W", "x": 0.0, "y": 1852.0, "side": "port",  # side the
                            "laylines": "upwind"}],   # mark is left to: "port" | "starboard";
                                                  # optional laylines: "upwind" | "downwind",
                                                  # drawn at the current TWD with
                                                  # meta.tack_angle_deg / meta.gybe_angle_deg
                                                  # (the angle turned through in a tack/gybe)
                 "lines": [{"name": "start", "kind": "start",      # "start"|"finish"|"gate"|"line"
                            "x1": -150.0, "y1": 0.0, "x2": 150.0, "y2": 0.0}]},
      "wind":   {"t": [...], "twd_deg": [...], "tws_kn": [...]},   # course-wide true wind;
                                                  # TWD is where the wind comes FROM
      "boats":  [{"name": "A", "color": "#e6194b", "loa_m": 10.0 (optional),
                  "t": [...],                     # strictly increasing
                  "x": [...], "y": [...],         # required, metres
                  "heading_deg": [...],           # required, compass, clockwise from north
                  "heel_deg": [...],              # required, + = starboard side down
                  "rudder_deg": [...],            # optional, + turns the boat to starboard
                                                  #   (trailing edge to starboard)
                  "sheet_deg": [...],             # optional, boom angle off the centreline
                                                  #   (>= 0); the sails swing to leeward,
                                                  #   opposite the sign of awa_deg (twa_deg)
                  "bsp_kn": [...], "vmg_kn": [...],
                  "twa_deg": [...], "awa_deg": [...],   # signed: + = wind over starboard
                  "dtm_m": [...],                 # distance to the next mark
                  "rank": [...],                  # position in the fleet (1 = leading)
                  "sail_set": [...],              # optional: set carried (0 main + jib, k kite k)
                  "sails": ["jib", "asymmetric"], # optional: each set's kind (viz.sails.SAIL_KINDS)
                  "reef": [...], "flat": [...],   # optional: reef, flattening (1 = full sail, power)
                  "tws_kn": [...], "dtws_kn": [...], "dtwd_deg": [...], "disturber": [...],
                  "shadow_m": [...], "mast_m": 19.4}],  # optional (wind shadow): viz.replay_interaction
      "events": [{"t": 312.5, "boat": "A", "kind": "tack"}],  # kind: "tack" | "gybe" |
                                                  # "rounding" | "start" | "finish" | other;
                                                  # optional "mark": name of the mark
      "decisions": [{"t": 200.0, "boat": "A", "kind": "header", "chosen": "tack", "by": "sailor",
                     "label": "Tack now"}],       # optional: the decisions of `layline play`
      "incidents": [{"t": 97.5, "boat": "B2", "other": "B0", "rule": "12", "contact": false, "x": 1.0,
                     "y": 250.0}],                # optional (rules): at the boat at fault's position
      "penalties": [{"boat": "B2", "t0": 136.0, "t1": 170.0, "deg": 720, "done": true}]   # optional (rules)
    }

Every array of a boat has the length of its ``t``. The page interpolates linearly between
samples (headings and wind angles the short way round; ``rank`` is held from the last sample)
and holds the first and last values outside a boat's samples. Numbers are rounded to what the
picture needs (0.1 m, 0.1°, 0.01 kn, 0.01 s) so a six-boat 30-minute race at 2 Hz is about 2 MB.

Frames: three.js is Y-up, so the page draws a course point ``(x, y, z)`` at ``(x, z, -y)``
(:func:`layline.frames.enu_to_yup`); a boat's own axes at zero heading and heel are bow -Z (north),
starboard +X, mast +Y; its attitude is :func:`layline.frames.yup_attitude_quaternion`, which the page
mirrors exactly (``web/src/orientation.js``).
"""

from __future__ import annotations

import dataclasses
import html
import json
import math
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path

import numpy as np
import xarray as xr

from layline import __version__
from layline.errors import LaylineError, field_error
from layline.files import write_text
from layline.units import KNOT
from layline.viz import replay_interaction as meet
from layline.viz.readout import (
    boat_colors,
    boat_lengths,
    boat_names,
    course_features,
    default_colors,
    degrees,
    fleet_progress,
    manoeuvre_angles,
    race_events,
    select_run,
    wind_series,
)
from layline.viz.sails import SAIL_KINDS, sail_kinds

SCHEMA_VERSION = 1
BUNDLE_NAME = "replay.bundle.js"
LICENSE_NAME = "THREE_LICENSE"
BUILD_COMMAND = "`make install` (or `npm --prefix web ci && npm --prefix web run build`)"

# decimals kept in the JSON, per field (what the picture and the read-outs need)
DECIMALS = {
    "t": 2, "x": 1, "y": 1, "heading_deg": 1, "heel_deg": 1, "rudder_deg": 1, "sheet_deg": 1, "bsp_kn": 2,
    "vmg_kn": 2, "twa_deg": 1, "awa_deg": 1, "dtm_m": 0, "rank": 0, "twd_deg": 1, "tws_kn": 2, "sail_set": 0,
    "reef": 2, "flat": 2, **meet.AIR_DECIMALS,
}
REQUIRED_BOAT_FIELDS = ("t", "x", "y", "heading_deg", "heel_deg")
OPTIONAL_BOAT_FIELDS = ("rudder_deg", "sheet_deg", "bsp_kn", "vmg_kn", "twa_deg", "awa_deg", "dtm_m", "rank",
                        "sail_set", "reef", "flat", *meet.AIR_FIELDS)
MARK_SIDES = ("port", "starboard")
LAYLINE_KINDS = ("upwind", "downwind")
LINE_KINDS = ("start", "finish", "gate", "line")


# --- building and checking the data -------------------------------------------------------------


def _rounded(values, decimals: int, field: str, where: str, required: bool) -> list:
    a = np.asarray(values, dtype=float)
    finite = np.isfinite(a)
    if required and not finite.all():
        k = int(np.flatnonzero(~finite)[0])
        raise field_error(f"{field}[{k}]", float(a[k]), "a finite number", where)
    r = np.round(a, decimals)
    out = r.astype(np.int64).tolist() if decimals == 0 and finite.all() else r.tolist()
    if decimals == 0 and not finite.all():
        out = [int(v) if math.isfinite(v) else None for v in out]
    elif not finite.all():
        out = [v if math.isfinite(v) else None for v in out]
    return out


def _per_boat(value, n_boat: int, n_time: int, field: str):
    a = np.asarray(value, dtype=float)
    if a.ndim == 1 and n_boat == 1:
        a = a[None, :]
    if a.shape != (n_boat, n_time):
        raise field_error(f"{field}.shape", a.shape, f"(n_boat, n_time) = ({n_boat}, {n_time})", "replay data")
    return a


def _check_rate(name: str, rate_hz) -> None:
    if rate_hz is not None and (
        isinstance(rate_hz, bool) or not isinstance(rate_hz, int | float) or not math.isfinite(rate_hz) or rate_hz <= 0
    ):
        raise field_error(name, rate_hz, "a positive sampling rate in Hz (or None for every sample)")


def _kept_samples(t: np.ndarray, sailing: np.ndarray, rate_hz: float | None) -> np.ndarray:
    """Indices of the samples kept at ``rate_hz``: every k-th time (k from the median step), the last
    one, and each row's first and last ``sailing`` sample (so the page holds a boat exactly where it
    finished). None keeps every sample."""
    n = t.size
    if n == 0:
        return np.zeros(0, dtype=int)
    stride = 1
    if rate_hz is not None and n > 2:
        dt = float(np.median(np.diff(t)))
        stride = max(1, int(round((1.0 / rate_hz) / dt))) if dt > 0 else 1
    keep = set(range(0, n, stride)) | {n - 1}
    for row in sailing:
        ok = np.flatnonzero(row)
        if ok.size:
            keep |= {int(ok[0]), int(ok[-1])}
    return np.array(sorted(keep), dtype=int)


def replay_data_from_arrays(
    t,
    x,
    y,
    heading_deg,
    heel_deg,
    *,
    names: Sequence[str] | None = None,
    colors: Sequence[str] | None = None,
    rudder_deg=None,
    sheet_deg=None,
    bsp_kn=None,
    vmg_kn=None,
    twa_deg=None,
    awa_deg=None,
    dtm_m=None,
    rank=None,
    sail_set=None,
    reef=None,
    flat=None,
    marks: Sequence[Mapping] = (),
    lines: Sequence[Mapping] = (),
    wind_t=None,
    twd_deg=None,
    tws_kn=None,
    events: Sequence[Mapping] = (),
    meta: Mapping | None = None,
    max_rate_hz: float | None = 2.0,
    air: Mapping | None = None,
    incidents: Sequence[Mapping] | None = None,
    penalties: Sequence[Mapping] | None = None,
) -> dict:
    """The replay data (the schema in this module's docstring) from arrays of a race.

    ``t`` is the common time axis, seconds from the start gun, shape ``(n_time,)``; the boat
    arrays are ``(n_boat, n_time)`` (or ``(n_time,)`` for one boat), in the units their names
    say. A sample where a boat's x, y, heading or heel is not finite (a boat not yet started or
    already frozen) is left out of that boat's track. ``twd_deg``/``tws_kn`` are arrays on
    ``wind_t`` (default ``t``) or single numbers. Samples are thinned to at most ``max_rate_hz``
    (None keeps all), keeping each boat's first and last finite sample, and rounded (see
    ``DECIMALS``). Marks, lines and events are mappings with the schema's keys (other keys are
    ignored). Boats that interact (:mod:`layline.viz.replay_interaction`): ``air`` maps the
    disturbed-air fields (``AIR_FIELDS``) to boat arrays; ``incidents`` and ``penalties`` are the
    schema's lists (absent from the data when None). Raises :class:`~layline.errors.ConfigError`
    naming a bad field.
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) < 1:
        raise field_error("t.shape", t.shape, "(n_time,) with n_time >= 1", "replay data")
    hx = np.asarray(x, dtype=float)
    n_boat = 1 if hx.ndim == 1 else hx.shape[0]
    n_time = len(t)
    names = [f"boat {i + 1}" for i in range(n_boat)] if names is None else [str(n) for n in names]
    if len(names) != n_boat or len(set(names)) != len(names):
        raise field_error("names", names, f"{n_boat} distinct names, one per boat", "replay data")
    colors = default_colors(n_boat) if colors is None else [str(c) for c in colors]
    if len(colors) != n_boat:
        raise field_error("colors", colors, f"{n_boat} colours, one per boat", "replay data")

    required = {
        "x": _per_boat(x, n_boat, n_time, "x"),
        "y": _per_boat(y, n_boat, n_time, "y"),
        "heading_deg": _per_boat(heading_deg, n_boat, n_time, "heading_deg"),
        "heel_deg": _per_boat(heel_deg, n_boat, n_time, "heel_deg"),
    }
    given = dict(rudder_deg=rudder_deg, sheet_deg=sheet_deg, bsp_kn=bsp_kn, vmg_kn=vmg_kn, twa_deg=twa_deg,
                 awa_deg=awa_deg, dtm_m=dtm_m, rank=rank, sail_set=sail_set, reef=reef, flat=flat)
    for k, v in (air or {}).items():
        if k not in meet.AIR_FIELDS:
            raise field_error("air", k, f"one of {meet.AIR_FIELDS}", "replay data")
        given[k] = v
    optional = {k: _per_boat(v, n_boat, n_time, k) for k, v in given.items() if v is not None}
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise field_error("t", "not strictly increasing finite times", "strictly increasing seconds", "replay data")

    _check_rate("max_rate_hz", max_rate_hz)
    finite = np.logical_and.reduce([np.isfinite(a) for a in required.values()])
    keep_idx = _kept_samples(t, finite, max_rate_hz)

    boats = []
    for i, name in enumerate(names):
        idx = keep_idx[finite[i, keep_idx]]
        where = f"boat {name!r}"
        if len(idx) == 0:
            raise field_error("x", "no finite samples", "at least one sample with finite x, y, heading, heel", where)
        b: dict = {"name": name, "color": colors[i], "t": _rounded(t[idx], DECIMALS["t"], "t", where, True)}
        for k, a in required.items():
            vals = a[i, idx]
            if k == "heading_deg":
                # wrapped after the rounding too: 359.96 rounds to 360.0, which is 0.0
                vals = np.mod(np.round(np.mod(vals, 360.0), DECIMALS[k]), 360.0)
            b[k] = _rounded(vals, DECIMALS[k], k, where, True)
        for k, a in optional.items():
            b[k] = _rounded(a[i, idx], DECIMALS[k], k, where, False)
        boats.append(b)

    wt = t if wind_t is None else np.asarray(wind_t, dtype=float)
    wind = {"t": [], "twd_deg": [], "tws_kn": []}
    if twd_deg is not None:
        twd = np.broadcast_to(np.asarray(twd_deg, dtype=float), wt.shape)
        tws = np.broadcast_to(np.asarray(np.nan if tws_kn is None else tws_kn, dtype=float), wt.shape)
        widx = _kept_samples(wt, np.ones((1, wt.size), dtype=bool), max_rate_hz)
        wind = {
            "t": _rounded(wt[widx], DECIMALS["t"], "t", "wind", True),
            "twd_deg": _rounded(np.mod(twd[widx], 360.0), DECIMALS["twd_deg"], "twd_deg", "wind", True),
            "tws_kn": _rounded(tws[widx], DECIMALS["tws_kn"], "tws_kn", "wind", False),
        }

    dt_s = float(np.median(np.diff(t[keep_idx]))) if len(keep_idx) > 1 else 0.0
    m = {"schema": SCHEMA_VERSION, "generator": f"layline {__version__}", "title": "layline race replay"}
    m["dt_s"] = round(dt_s, 3)
    m.update(dict(meta or {}))
    data = {
        "meta": m,
        "course": {
            "marks": [{"name": str(mk["name"]), "x": float(mk["x"]), "y": float(mk["y"]),
                       "side": mk.get("side", "port")} | ({"laylines": mk["laylines"]} if mk.get("laylines") else {})
                      for mk in marks],
            "lines": [{"name": str(ln.get("name", ln.get("kind", "line"))), "kind": ln.get("kind", "line"),
                       **{k: float(ln[k]) for k in ("x1", "y1", "x2", "y2")}} for ln in lines],
        },
        "wind": wind,
        "boats": boats,
        "events": [
            {"t": round(float(e["t"]), 2), "boat": str(e["boat"]), "kind": str(e["kind"])}
            | ({"mark": str(e["mark"])} if e.get("mark") is not None else {})
            for e in events
        ],
    }
    for key, items in (("incidents", incidents), ("penalties", penalties)):
        if items is not None:
            data[key] = [dict(e) for e in items]
    validate_replay_data(data)
    return data


def _finite_list(values, field: str, where: str, allow_null: bool) -> int:
    if not isinstance(values, list):
        raise field_error(field, type(values).__name__, "a list of numbers", where)
    for k, v in enumerate(values):
        if v is None and allow_null:
            continue
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise field_error(f"{field}[{k}]", v, "a finite number" + (" or null" if allow_null else ""), where)
    return len(values)


def validate_replay_data(data: Mapping) -> None:
    """Check replay data against the schema; raise ConfigError naming the first bad field."""
    if not isinstance(data, Mapping):
        raise field_error("replay data", type(data).__name__, "a mapping with meta, course, wind, boats, events")
    for key in ("meta", "course", "wind", "boats", "events"):
        if key not in data:
            raise field_error(key, None, "present (schema: meta, course, wind, boats, events)", "replay data")
    for key in ("meta", "course", "wind"):
        if not isinstance(data[key], Mapping):
            raise field_error(key, type(data[key]).__name__, "a mapping", "replay data")
    for key, items in (
        ("course.marks", data["course"].get("marks", [])),
        ("course.lines", data["course"].get("lines", [])),
        ("boats", data["boats"]),
        ("events", data["events"]),
    ):
        if not isinstance(items, list) or not all(isinstance(v, Mapping) for v in items):
            raise field_error(key, type(items).__name__, "a list of mappings", "replay data")
    course = data["course"]
    for i, mk in enumerate(course.get("marks", [])):
        where = f"course.marks[{i}]"
        for k in ("name", "x", "y", "side"):
            if k not in mk:
                raise field_error(k, None, "present", where)
        if mk["side"] not in MARK_SIDES:
            raise field_error("side", mk["side"], "'port' or 'starboard'", where)
        if "laylines" in mk:
            if mk["laylines"] not in LAYLINE_KINDS:
                raise field_error("laylines", mk["laylines"], "'upwind' or 'downwind'", where)
            key = "tack_angle_deg" if mk["laylines"] == "upwind" else "gybe_angle_deg"
            angle = data["meta"].get(key)
            if isinstance(angle, bool) or not isinstance(angle, int | float) or not 0 < angle < 180:
                raise field_error(
                    f"meta.{key}",
                    angle,
                    f"an angle in (0, 180) degrees for the laylines of mark {mk['name']!r}",
                )
        _finite_list([mk["x"], mk["y"]], "x, y", where, False)
    for i, ln in enumerate(course.get("lines", [])):
        where = f"course.lines[{i}]"
        if ln.get("kind") not in LINE_KINDS:
            raise field_error("kind", ln.get("kind"), f"one of {LINE_KINDS}", where)
        _finite_list([ln.get(k) for k in ("x1", "y1", "x2", "y2")], "x1, y1, x2, y2", where, False)
    wind = data["wind"]
    nw = _finite_list(wind.get("t", []), "t", "wind", False)
    if _finite_list(wind.get("twd_deg", []), "twd_deg", "wind", False) != nw:
        raise field_error("twd_deg", f"{len(wind.get('twd_deg', []))} values", f"{nw} values, one per wind.t", "wind")
    if _finite_list(wind.get("tws_kn", []), "tws_kn", "wind", True) != nw:
        raise field_error("tws_kn", f"{len(wind.get('tws_kn', []))} values", f"{nw} values, one per wind.t", "wind")
    boats = data["boats"]
    if not isinstance(boats, list) or not boats:
        raise field_error("boats", boats if not isinstance(boats, list) else "[]", "a non-empty list", "replay data")
    names = set()
    for i, b in enumerate(boats):
        where = f"boats[{i}]"
        if "name" not in b:
            raise field_error("name", None, "present", where)
        if b["name"] in names:
            raise field_error("name", b["name"], "a name no other boat has", where)
        names.add(b["name"])
        n = _finite_list(b.get("t"), "t", where, False)
        if n == 0:
            raise field_error("t", "[]", "at least one sample", where)
        if any(b2 <= b1 for b1, b2 in zip(b["t"], b["t"][1:], strict=False)):
            raise field_error("t", "not increasing", "strictly increasing times", where)
        for k in REQUIRED_BOAT_FIELDS[1:]:
            if k not in b:
                raise field_error(k, None, "present", where)
            if _finite_list(b[k], k, where, False) != n:
                raise field_error(k, f"{len(b[k])} values", f"{n} values, one per t", where)
        for k in OPTIONAL_BOAT_FIELDS:
            if k in b and _finite_list(b[k], k, where, True) != n:
                raise field_error(k, f"{len(b[k])} values", f"{n} values, one per t", where)
        sails = b.get("sails")
        if sails is not None and (not isinstance(sails, list) or any(k not in SAIL_KINDS for k in sails)):
            raise field_error("sails", sails, f"a list of sail kinds ({', '.join(SAIL_KINDS)})", where)
    for i, e in enumerate(data.get("decisions", [])):
        where = f"decisions[{i}]"
        if not isinstance(e, Mapping) or e.get("boat") not in names:
            raise field_error("boat", e.get("boat") if isinstance(e, Mapping) else e, "the name of a boat in the data",
                              where)
        _finite_list([e.get("t")], "t", where, False)
        if not isinstance(e.get("kind"), str):
            raise field_error("kind", e.get("kind"), "a decision kind such as 'header'", where)
    meet.validate_encounters(data, names)
    for i, e in enumerate(data["events"]):
        where = f"events[{i}]"
        if e.get("boat") not in names:
            raise field_error("boat", e.get("boat"), "the name of a boat in the data", where)
        _finite_list([e.get("t")], "t", where, False)
        if not isinstance(e.get("kind"), str):
            raise field_error("kind", e.get("kind"), "a string such as 'tack' or 'rounding'", where)


# --- from a results dataset ---------------------------------------------------------------------


def replay_data_from_dataset(ds: xr.Dataset, run: int = 0, rate_hz: float | None = 2.0) -> dict:
    """The replay data (the schema above) of run ``run`` of a results dataset, read through the readout.

    Samples are thinned to ``rate_hz`` (every k-th recorded sample; None keeps every one), keeping
    each boat's first and last sample; a boat's samples after it stopped (NaN) are left out, so the
    page holds it where it finished. Units: degrees and knots; ``sheet_deg`` is the size of the
    sheeting angle. From :mod:`layline.viz.readout`: the colours (:func:`boat_colors`), ``rank``
    (:func:`fleet_progress`), the course, the wind (:func:`wind_series`), the events
    (:func:`race_events`: the start, tacks, gybes, laylines, roundings, the finish, failures).
    ConfigError for a bad ``run`` or ``rate_hz``.
    """
    _check_rate("rate_hz", rate_hz)
    d = select_run(ds, run)
    names = boat_names(d)
    t = d["time"].values.astype(float)
    if "boat_speed" in d:
        bsp = d["boat_speed"].values / KNOT
    elif "u" in d and "v" in d:
        bsp = np.hypot(d["u"].values, d["v"].values) / KNOT
    else:
        bsp = None
    sheet = degrees(d, "sheet")
    prog = fleet_progress(ds, run)
    dtm = d["mark_distance"].values if "mark_distance" in d else None
    wt, twd, tws = wind_series(ds, run)
    course = course_features(ds, run)
    tack, gybe = manoeuvre_angles(ds, run)
    angle = {"upwind": tack, "downwind": gybe}
    marks = [dataclasses.asdict(m) for m in course.marks]
    for mk in marks:  # laylines are drawn with the angle the boats turned through
        if mk["laylines"] and angle[mk["laylines"]] is None:
            mk["laylines"] = None
    rank = np.where(np.isfinite(d["x"].values), prog.rank, np.nan)

    title = str(ds.attrs.get("scenario_name") or "layline race")
    if ds.sizes.get("run", 1) > 1:
        title += f", run {run}"
    meta: dict = {"title": f"{title} (layline race replay)", "source": "layline results", "run": int(run)}
    if ds.attrs.get("scenario_name"):
        meta["scenario"] = str(ds.attrs["scenario_name"])
    start = ds.attrs.get("start_utc")
    if isinstance(start, str) and start:
        meta["start_utc"] = start
    for k in ("origin_lat_deg", "origin_lon_deg", "seed"):
        v = ds.attrs.get(k)
        if isinstance(v, int | float | np.integer | np.floating) and math.isfinite(float(v)):
            meta[k] = float(v) if k != "seed" else int(v)
    if tack is not None:
        meta["tack_angle_deg"] = round(tack, 1)
    if gybe is not None:
        meta["gybe_angle_deg"] = round(gybe, 1)
    for name, c in ds.coords.items():  # swept factors, alternatives, outcomes of this run
        if c.dims == ("run",) and name != "run":
            v = c.values[int(run)]
            v = v.item() if hasattr(v, "item") else v
            if isinstance(v, str) or (isinstance(v, int | float) and math.isfinite(v)):
                meta.setdefault("run_coords", {})[str(name)] = v
    loa = boat_lengths(ds, names)
    if loa and loa[0]:
        meta["hull_length_m"] = round(loa[0], 2)
    air = meet.air_arrays(d, masts := meet.mast_heights(ds, names, loa)) if "dtws" in d else None
    ends = [float(t[np.flatnonzero(np.isfinite(row))[-1]]) if np.isfinite(row).any() else float(t[-1])
            for row in d["x"].values]

    data = replay_data_from_arrays(
        t, d["x"].values, d["y"].values, np.degrees(d["heading"].values), np.degrees(d["heel"].values),
        names=names,
        colors=boat_colors(d),
        rudder_deg=degrees(d, "rudder"),
        sheet_deg=None if sheet is None else np.abs(sheet),
        bsp_kn=bsp,
        vmg_kn=d["vmg"].values / KNOT if "vmg" in d else None,
        twa_deg=degrees(d, "twa", wrap=True),
        awa_deg=degrees(d, "awa", wrap=True),
        dtm_m=dtm,
        rank=rank,
        sail_set=d["sail_set"].values if "sail_set" in d else None,
        reef=d["reef"].values if "reef" in d else None,
        flat=d["flat"].values if "flat" in d else None,
        marks=marks,
        lines=[dataclasses.asdict(ln) for ln in course.lines],
        wind_t=wt if wt.size else None,
        twd_deg=np.degrees(twd) if wt.size else None,
        tws_kn=tws / KNOT if wt.size else None,
        events=race_events(ds, run),
        meta=meta,
        max_rate_hz=rate_hz,
        air=air,
        incidents=meet.incidents(ds, run, names),
        penalties=meet.penalty_turns(ds, run, names, ends) if "incident_time" in ds else None,
    )
    kinds = sail_kinds(ds, names)  # viz.sails
    for i, (b, length, k) in enumerate(zip(data["boats"], loa, kinds, strict=True)):
        if length:
            b["loa_m"] = round(length, 2)
        if air is not None:
            b["mast_m"] = round(masts[i], 2)
        if k:
            b["sails"] = k
    return data


# --- the page -----------------------------------------------------------------------------------


def _asset(name: str) -> str:
    path = resources.files("layline.viz").joinpath("assets", name)
    if not path.is_file():
        raise LaylineError(
            f"the replay viewer bundle layline/viz/assets/{name} is missing (a source checkout where "
            f"the JavaScript build has not run): build it with {BUILD_COMMAND}"
        )
    return path.read_text(encoding="utf-8")


def load_bundle() -> str:
    """The viewer bundle (three.js + our viewer, one IIFE); LaylineError naming the build if absent."""
    return _asset(BUNDLE_NAME)


def _json_for_script(data: Mapping) -> str:
    text = json.dumps(data, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    # inside <script>, "<" only appears in strings: escaping it keeps "</script>" out of the page
    return text.replace("<", "\\u003c").replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


def replay_html(data: Mapping, connect_src: str | None = None) -> str:
    """The self-contained replay page for ``data`` (validated first), as text; ``connect_src``: the one
    address the page may connect to (the live page's WebSocket, ``layline play``)."""
    validate_replay_data(data)
    bundle = load_bundle().replace("</script", "<\\/script")
    try:
        licence = _asset(LICENSE_NAME).replace("--", "- -")
    except LaylineError:
        licence = "three.js is released under the MIT License, Copyright 2010-2026 three.js authors."
    title = html.escape(str(data["meta"].get("title", "layline race replay")))
    csp = "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:" + (
        f"; connect-src {html.escape(connect_src)}" if connect_src else "")
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f'<meta http-equiv="Content-Security-Policy" content="{csp}">\n'
        '<link rel="icon" href="data:,">\n'
        f"<title>{title}</title>\n"
        f"<!-- written by layline {__version__}: race data below, then the viewer bundle (layline's viewer "
        "and three.js, MIT License; the licence text is at the end of the page) -->\n"
        "</head>\n<body>\n"
        f'<script id="race-data" type="application/json">{_json_for_script(data)}</script>\n'
        f"<script>{bundle}</script>\n"
        f"<!-- three.js licence:\n{licence}\n-->\n"
        "</body>\n</html>\n"
    )


def write_html(data: Mapping, path) -> Path:
    """Write the self-contained replay page of ``data`` to ``path`` (through a temporary file, creating
    the folder); returns the path.

    Raises :class:`~layline.errors.LaylineError` naming the build command when the viewer
    bundle has not been built, and :class:`~layline.errors.ConfigError` for bad data.
    """
    return write_text(path, replay_html(data), "the replay page")


def write_replay(ds: xr.Dataset | str | Path, path: str | Path, run: int = 0, rate_hz: float | None = 2.0) -> Path:
    """Write the self-contained replay page of run ``run`` of a results dataset to ``path``; returns the path.

    ``ds`` is a results dataset or the path of a results file (read with
    :func:`layline.results.load`, which rejects a missing, truncated or foreign file). The X3D scene
    of the same data: ``layline.viz.x3d.write_x3d(replay_data_from_dataset(ds, run), path)``.
    LaylineError naming the build command when the viewer bundle is missing.
    """
    if not isinstance(ds, xr.Dataset):
        from layline.results import load

        ds = load(ds)
    return write_html(replay_data_from_dataset(ds, run=run, rate_hz=rate_hz), path)
