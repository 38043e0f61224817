"""The race readout: what every picture reads from the results (course, laylines, wind, ranks, events, colours).

Layer 5 (DESIGN §1): reads the dataset of :mod:`layline.results` (SI units, radians; dims run ×
boat × time) and never simulates. The track plot, the history and fleet plots
(:mod:`layline.viz.race`), the animation (:mod:`layline.viz.animate`) and the replay page and X3D
scene (:mod:`layline.viz.replay`) all read the race through this module, so they show the same
course, the same laylines, the same wind, the same ranks and events and the same boat colours.

Conventions taken from the dataset (``layline.race.TRACK_VARS``): heading compass (clockwise from
north), heel + starboard side down, rudder + turns the bow to starboard, sheet signed (+ set for
starboard tack), TWA/AWA signed (+ wind over starboard), twd where the wind comes from.

Colours: one rule for every picture (:func:`boat_colors`): a boat keeps its recorded ``color``
when it is ``#rrggbb`` and no boat before it has it; any other boat gets the first colour of
:func:`default_colors` no boat uses.

Course: waypoint kinds 0 mark, 1 gate, 2 line (``course_kind``). The first line is the start, a
line that is the last waypoint the finish. Marks at the same place with the same rounding side
(a windward mark rounded on every lap) are drawn once; so is a line used as start and finish. A
mark gets laylines when the boats beat to it (``"upwind"``) or run to it (``"downwind"``), judged
from the recorded ``leg_kind`` while it was their target (from the course geometry if nobody
sailed to it). A gate the boats run to also gets its two ends as marks with downwind laylines:
the end on the left going through the gate is rounded to port, the right one to starboard.

Laylines need the angle a boat turns through: the tack angle is twice the mean ``|twa_track|``
of every boat's beat samples (leg kind beat, after its start, 15° < |TWA| < 90°: a tack in
progress is left out), the gybe angle twice ``180° − mean |twa_track|`` of the run samples
(90° < |TWA| <= 180°). The wind of the picture is the mean over the boats still sailing (TWD as
a circular mean). The rank at each time orders the boats by waypoints passed, then distance to
the next waypoint; finished boats by finish time.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from layline.errors import ConfigError, LaylineError, field_error

__all__ = [
    "SHOWN_EVENTS", "CourseFeatures", "FleetProgress", "Line", "Mark", "boat_colors", "boat_indices",
    "boat_lengths", "boat_names", "boat_yachts", "clock_text", "course_features", "default_colors", "degrees",
    "fleet_progress", "interpolate_wind", "layline_bearings_deg", "manoeuvre_angles", "race_end_time",
    "race_events", "select_run", "wind_at", "wind_series", "wrap180_deg",
]

LEG_BEAT, LEG_REACH, LEG_RUN = 0, 1, 2  # layline.crew.navstate's leg kinds, as recorded in leg_kind
WP_MARK, WP_GATE, WP_LINE = 0, 1, 2  # layline.course's waypoint kinds, as recorded in course_kind
# events of the log shown in the pictures (the others, e.g. "recovered" or "shift", are crew detail)
SHOWN_EVENTS = ("start", "tack", "gybe", "layline", "rounding", "finish", "capsize", "diverged", "out_of_time")
_BEAT_TWA_DEG = (15.0, 90.0)
_RUN_TWA_DEG = (90.0, 180.0)
_HEX = re.compile(r"#[0-9a-fA-F]{6}")


# --- the run and its boats ------------------------------------------------------------------------


def select_run(ds: xr.Dataset, run: int = 0) -> xr.Dataset:
    """One run of a results dataset (``ds.isel(run=run)``), with its trajectories.

    ConfigError when ``run`` is not an index of the dataset or the dataset has no trajectories
    (a sweep that kept summaries only).
    """
    if not isinstance(ds, xr.Dataset):
        raise field_error("results", type(ds).__name__, "an xarray.Dataset from layline.results")
    n_run = int(ds.sizes.get("run", 0))
    if isinstance(run, bool) or not isinstance(run, int | np.integer) or not 0 <= int(run) < n_run:
        raise field_error("run", run, f"a run index in 0..{n_run - 1} (the dataset has {n_run} runs)")
    missing = [v for v in ("x", "y", "heading", "heel") if v not in ds]
    if "time" not in ds.dims or missing:
        raise ConfigError(
            f"results: no trajectories (variables {missing or ['time']} missing): "
            "expected a results file written with its tracks (layline race, or a sweep with tracks kept)"
        )
    return ds.isel(run=int(run))


def boat_names(d: xr.Dataset) -> list[str]:
    """The boats' names, in the dataset's order."""
    return [str(b) for b in d["boat"].values]


def boat_indices(d: xr.Dataset, boats=None) -> list[int]:
    """Indices of the boats named by ``boats`` (a name, an index or a list of them; None: every boat),
    in the order given, without repeats; ConfigError naming a boat the results do not have."""
    names = boat_names(d)
    if boats is None:
        return list(range(len(names)))
    items = [boats] if isinstance(boats, str | int | np.integer) else list(boats)
    out = []
    for b in items:
        if isinstance(b, int | np.integer) and not isinstance(b, bool):
            if not 0 <= int(b) < len(names):
                raise field_error("boat", b, f"a boat index in 0..{len(names) - 1}")
            out.append(int(b))
        elif str(b) in names:
            out.append(names.index(str(b)))
        else:
            raise field_error("boat", b, f"the name of a boat in the results: {names}")
    if not out:
        raise field_error("boats", boats, f"at least one boat of {names}")
    return list(dict.fromkeys(out))


def race_end_time(d: xr.Dataset) -> float:
    """The last recorded time [s] at which any boat of the run ``d`` is still sailing (the end of the
    race in the pictures)."""
    t = d["time"].values.astype(float)
    alive = np.isfinite(d["x"].values).any(axis=0)
    return float(t[np.flatnonzero(alive)[-1]]) if alive.any() else float(t[-1])


def boat_yachts(ds: xr.Dataset, names: Sequence[str]) -> list:
    """Each boat's yacht (:class:`layline.yacht.params.Yacht`): as named in the scenario text the dataset
    keeps (or a built-in yacht of the dataset's yacht name); None where the yacht cannot be read. Boats of
    one yacht share one object."""
    import tomllib

    from layline.yacht.params import builtin_names, load_yacht

    given: dict[str, str] = {}
    try:
        sc = tomllib.loads(str(ds.attrs.get("scenario") or ""))
        given = {str(b.get("name")): str(b.get("yacht")) for b in sc.get("boats", []) if isinstance(b, dict)}
    except (tomllib.TOMLDecodeError, AttributeError, TypeError):
        given = {}
    shown = [str(v) for v in ds["yacht"].values] if "yacht" in ds else [""] * len(names)
    builtin = {n.lower(): n for n in builtin_names()}
    cache: dict = {}
    out = []
    for name, yname in zip(names, shown, strict=True):
        key = given.get(name) or builtin.get(yname.lower(), "")
        if key not in cache:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    cache[key] = load_yacht(key) if key else None
            except (LaylineError, OSError, AttributeError, ValueError):
                cache[key] = None
        out.append(cache[key])
    return out


def boat_lengths(ds: xr.Dataset, names: Sequence[str]) -> list[float | None]:
    """Each boat's length overall [m] from its yacht (:func:`boat_yachts`); None where it cannot be read."""
    return [float(y.hull.loa) if y is not None else None for y in boat_yachts(ds, names)]


# --- colours, angles and the clock ----------------------------------------------------------------


def default_colors(n: int) -> list[str]:
    """``n`` distinguishable colours (#rrggbb): hues a golden angle apart, two lightness bands."""
    out = []
    for i in range(n):
        h = (i * 137.508 + 5.0) % 360.0
        light = 0.55 if i % 2 == 0 else 0.42
        out.append(_hsl_hex(h, 0.78, light))
    return out


def _hsl_hex(h: float, s: float, l: float) -> str:
    c = (1 - abs(2 * l - 1)) * s
    x = c * (1 - abs((h / 60.0) % 2 - 1))
    m = l - c / 2
    r, g, b = [(c, x, 0), (x, c, 0), (0, c, x), (0, x, c), (x, 0, c), (c, 0, x)][int(h // 60) % 6]
    return "#" + "".join(f"{round((v + m) * 255):02x}" for v in (r, g, b))


def boat_colors(d: xr.Dataset) -> list[str]:
    """The colour (#rrggbb, lower case) of each boat in every picture: the one colour rule.

    A boat keeps its recorded ``color`` when that is ``#rrggbb`` and no boat before it has it;
    every other boat (no ``color`` variable, a colour name, a repeated colour) gets the first of
    :func:`default_colors` that no boat uses, so the colours are distinct.
    """
    n = d.sizes["boat"]
    given = [str(c).lower() for c in np.atleast_1d(d["color"].values)] if "color" in d else [""] * n
    out: list[str | None] = []
    for c in given:
        out.append(c if _HEX.fullmatch(c) and c not in out else None)
    spare = (c for c in default_colors(2 * n) if c not in out)
    return [c if c is not None else next(spare) for c in out]


def wrap180_deg(a_deg):
    """Angles [deg] wrapped into [-180, 180)."""
    return (np.asarray(a_deg, dtype=float) + 180.0) % 360.0 - 180.0


def degrees(d: xr.Dataset, name: str, wrap: bool = False):
    """The variable ``name`` of ``d`` [rad] in degrees (wrapped into [-180, 180) with ``wrap``), or None
    when the dataset does not have it."""
    if name not in d:
        return None
    a = np.degrees(d[name].values.astype(float))
    return wrap180_deg(a) if wrap else a


def clock_text(t: float, decimals: int = 0) -> str:
    """``m:ss`` (or ``-m:ss`` before the start) of a race time [s]; "–" when not finite."""
    if not math.isfinite(t):
        return "–"
    sign = "-" if t < 0 else ""
    t = abs(t)
    m, s = divmod(t, 60.0)
    width = 2 if decimals == 0 else 3 + decimals
    return f"{sign}{int(m)}:{s:0{width}.{decimals}f}"


# --- the course -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Mark:
    """A mark as drawn: course position [m], the side it is left to, its laylines (or None)."""

    name: str
    x: float
    y: float
    side: str  # "port" | "starboard"
    laylines: str | None = None  # None | "upwind" | "downwind"
    waypoints: tuple[int, ...] = ()
    gate_end: bool = False


@dataclass(frozen=True)
class Line:
    """A start, finish or other line, or a gate, from (x1, y1) to (x2, y2) [m]."""

    name: str
    kind: str  # "start" | "finish" | "gate" | "line"
    x1: float
    y1: float
    x2: float
    y2: float
    waypoints: tuple[int, ...] = ()


@dataclass(frozen=True)
class CourseFeatures:
    """The marks and lines of a course, the waypoint labels and the aim points [m] of the waypoints."""

    marks: list[Mark] = field(default_factory=list)
    lines: list[Line] = field(default_factory=list)
    labels: list[str] = field(default_factory=list)
    aim: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def extent(self) -> tuple[float, float, float, float] | None:
        """(xmin, xmax, ymin, ymax) [m] of every mark and line end, or None without a course."""
        pts = [(m.x, m.y) for m in self.marks] + [(ln.x1, ln.y1) for ln in self.lines]
        pts += [(ln.x2, ln.y2) for ln in self.lines]
        if not pts:
            return None
        a = np.asarray(pts, dtype=float)
        return float(a[:, 0].min()), float(a[:, 0].max()), float(a[:, 1].min()), float(a[:, 1].max())


def _merged_name(labels: Sequence[str]) -> str:
    unique = list(dict.fromkeys(labels))
    if len(unique) == 1:
        return unique[0]
    stems = {re.sub(r"\s*\d+$", "", s) for s in unique}
    return stems.pop() if len(stems) == 1 and all(stems) else " / ".join(unique)


def _leg_kind_to(d: xr.Dataset, j: int) -> int | None:
    """The leg kind the boats sailed while waypoint j was their target (the most frequent), or None."""
    if "leg_kind" not in d or "target_waypoint" not in d:
        return None
    target = d["target_waypoint"].values
    kind = d["leg_kind"].values
    sel = (target == j) & np.isfinite(kind)
    if not sel.any():
        return None
    counts = np.bincount(kind[sel].astype(np.int64).clip(0, 2), minlength=3)
    return int(np.argmax(counts))


def _leg_kind_from_geometry(aim: np.ndarray, j: int, twd: float | None) -> int | None:
    if j == 0 or twd is None or not np.isfinite(twd):
        return None
    dx, dy = aim[j] - aim[j - 1]
    if math.hypot(dx, dy) == 0.0:
        return None
    off = abs(float(wrap180_deg(math.degrees(math.atan2(dx, dy) - twd))))  # 0: the leg goes straight upwind
    return LEG_BEAT if off < 60.0 else LEG_RUN if off > 120.0 else LEG_REACH


def course_features(ds: xr.Dataset, run: int = 0) -> CourseFeatures:
    """The marks (merged where they coincide) and lines of the course in ``ds``, as the pictures draw them.

    A dataset without ``course_*`` variables (built without its race) has no course: empty lists.
    """
    d = select_run(ds, run)
    if "course_kind" not in ds:
        return CourseFeatures()
    kind = ds["course_kind"].values.astype(np.int64)
    n = kind.size
    col = {k: ds[f"course_{k}"].values.astype(float) for k in ("ax", "ay", "bx", "by", "px", "py", "side")}
    labels = (
        [str(s) for s in ds["course_label"].values]
        if "course_label" in ds
        else [f"waypoint {j}" for j in range(n)]
    )
    aim = np.column_stack([col["px"], col["py"]])
    twd0 = None
    if "twd" in d:
        w = d["twd"].values[:, 0]
        w = w[np.isfinite(w)]
        twd0 = float(np.arctan2(np.sin(w).mean(), np.cos(w).mean())) if w.size else None

    def leg_kind(j):
        k = _leg_kind_to(d, j)
        return k if k is not None else _leg_kind_from_geometry(aim, j, twd0)

    marks: dict[tuple, dict] = {}
    lines: dict[tuple, dict] = {}
    for j in range(n):
        if kind[j] == WP_MARK:
            side = "starboard" if col["side"][j] > 0 else "port"
            lk = leg_kind(j)
            lay = "upwind" if lk == LEG_BEAT else "downwind" if lk == LEG_RUN else None
            key = (round(col["px"][j], 3), round(col["py"][j], 3), side)
            m = marks.setdefault(key, {"labels": [], "waypoints": [], "laylines": None, "gate_end": False})
            m["labels"].append(labels[j])
            m["waypoints"].append(j)
            m["laylines"] = m["laylines"] or lay
            continue
        a = (col["ax"][j], col["ay"][j])
        b = (col["bx"][j], col["by"][j])
        if kind[j] == WP_GATE:
            lkind = "gate"
        else:
            lkind = "start" if j == 0 else "finish" if j == n - 1 else "line"
        key = tuple(round(float(v), 3) for end in sorted([a, b]) for v in end)
        ln = lines.setdefault(key, {"labels": [], "waypoints": [], "kind": lkind, "ends": (a, b)})
        ln["labels"].append(labels[j])
        ln["waypoints"].append(j)
        if kind[j] == WP_GATE and j > 0 and leg_kind(j) == LEG_RUN:
            ux, uy = aim[j] - aim[j - 1]  # direction of travel into the gate
            for end in (a, b):
                left = ux * (end[1] - aim[j][1]) - uy * (end[0] - aim[j][0]) > 0.0
                side = "port" if left else "starboard"
                ekey = (round(end[0], 3), round(end[1], 3), side)
                m = marks.setdefault(
                    ekey, {"labels": [], "waypoints": [], "laylines": "downwind", "gate_end": True}
                )
                m["labels"].append(f"{labels[j]} {'L' if left else 'R'}")
                m["waypoints"].append(j)
    return CourseFeatures(
        marks=[
            Mark(
                _merged_name(m["labels"]),
                float(k[0]),
                float(k[1]),
                k[2],
                m["laylines"],
                tuple(m["waypoints"]),
                m["gate_end"],
            )
            for k, m in marks.items()
        ],
        lines=[
            Line(
                _merged_name(ln["labels"]),
                ln["kind"],
                float(ln["ends"][0][0]),
                float(ln["ends"][0][1]),
                float(ln["ends"][1][0]),
                float(ln["ends"][1][1]),
                tuple(ln["waypoints"]),
            )
            for ln in lines.values()
        ],
        labels=labels,
        aim=aim,
    )


# --- wind and manoeuvre angles --------------------------------------------------------------------


def wind_series(ds: xr.Dataset, run: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The wind of the picture: ``(t [s], twd [rad, 0..2 pi), tws [m/s])`` at every recorded time where a
    boat is sailing; the mean over those boats (TWD as a circular mean)."""
    d = select_run(ds, run)
    t = d["time"].values.astype(float)
    if "twd" not in d or "tws" not in d:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    twd = d["twd"].values
    tws = d["tws"].values
    ok = np.isfinite(twd) & np.isfinite(tws)
    n = ok.sum(axis=0)
    keep = n > 0
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(ok, np.sin(twd), 0.0).sum(axis=0)
        c = np.where(ok, np.cos(twd), 0.0).sum(axis=0)
        w = np.where(ok, tws, 0.0).sum(axis=0) / np.maximum(n, 1)
    mean_twd = np.mod(np.arctan2(s, c), 2.0 * np.pi)
    return t[keep], mean_twd[keep], w[keep]


def wind_at(ds: xr.Dataset, t: float | None = None, run: int = 0) -> tuple[float, float]:
    """``(twd [rad], tws [m/s])`` of :func:`wind_series` at time ``t`` [s] (the last sample if None);
    NaN without wind data."""
    return interpolate_wind(wind_series(ds, run), t)


def interpolate_wind(series: tuple[np.ndarray, np.ndarray, np.ndarray], t: float | None) -> tuple[float, float]:
    """``(twd [rad, 0..2 pi), tws [m/s])`` of a :func:`wind_series` at time ``t`` [s] (the last sample if
    None): linear in time, TWD the short way round; NaN without wind data."""
    wt, twd, tws = series
    if wt.size == 0:
        return math.nan, math.nan
    if t is None:
        return float(twd[-1]), float(tws[-1])
    un = np.unwrap(twd)
    return float(np.mod(np.interp(t, wt, un), 2.0 * np.pi)), float(np.interp(t, wt, tws))


def _after_start(d: xr.Dataset) -> np.ndarray:
    t = d["time"].values
    if "passing_time" in d:
        t0 = d["passing_time"].values[:, 0]
        t0 = np.where(np.isfinite(t0), t0, np.inf)
        return t[None, :] >= t0[:, None]
    return np.ones((d.sizes["boat"], t.size), dtype=bool)


def manoeuvre_angles(ds: xr.Dataset, run: int = 0) -> tuple[float | None, float | None]:
    """``(tack_angle_deg, gybe_angle_deg)``: the angles the boats turned through, from their mean
    ``|twa_track|`` on beats and runs (see the module docstring); None where no boat beat (ran)."""
    d = select_run(ds, run)
    if "twa_track" not in d or "leg_kind" not in d:
        return None, None
    a = np.abs(wrap180_deg(np.degrees(d["twa_track"].values)))
    leg = d["leg_kind"].values
    racing = _after_start(d) & np.isfinite(a)
    beat = racing & (leg == LEG_BEAT) & (a > _BEAT_TWA_DEG[0]) & (a < _BEAT_TWA_DEG[1])
    run_ = racing & (leg == LEG_RUN) & (a > _RUN_TWA_DEG[0]) & (a <= _RUN_TWA_DEG[1])
    tack = 2.0 * float(a[beat].mean()) if beat.any() else None
    gybe = 2.0 * (180.0 - float(a[run_].mean())) if run_.any() else None
    tack = tack if tack is not None and 0.0 < tack < 180.0 else None
    gybe = gybe if gybe is not None and 0.0 < gybe < 180.0 else None
    return tack, gybe


def layline_bearings_deg(twd_deg: float, kind: str, angle_deg: float) -> dict[str, float]:
    """Compass bearings [deg] from a mark along its two laylines, ``{"starboard": ..., "port": ...}``.

    Upwind: a starboard-tack boat close-hauled heads TWD − tack/2 and fetches the mark coming up
    the line that runs from the mark toward TWD + 180 − tack/2 (port: + tack/2). Downwind: running
    on starboard it heads TWD + 180 + gybe/2, so its layline runs from the mark toward TWD + gybe/2
    (port: − gybe/2). The same rule as the replay page.
    """
    h = 0.5 * angle_deg
    if kind == "upwind":
        return {"starboard": (twd_deg + 180.0 - h) % 360.0, "port": (twd_deg + 180.0 + h) % 360.0}
    return {"starboard": (twd_deg + h) % 360.0, "port": (twd_deg - h) % 360.0}


# --- the fleet ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FleetProgress:
    """Where each boat is in the race at every recorded time (arrays (n_boat, n_time) on ``t``).

    ``passed``: waypoints passed (the start line is waypoint 0); ``remaining_m``: distance to the
    next waypoint plus the course legs after it to the finish [m] (0 once finished; the legs are
    between aim points, so this is a rhumb-line distance, not sailed distance); ``rank``: position
    in the fleet, 1 = leading (ties share a rank); ``behind_m``: remaining distance minus the
    smallest remaining distance of the fleet at that time [m].
    """

    t: np.ndarray
    names: list[str]
    passed: np.ndarray
    remaining_m: np.ndarray
    rank: np.ndarray
    behind_m: np.ndarray


def _ffill(a: np.ndarray) -> np.ndarray:
    """Forward-fill NaNs along the last axis (a stopped boat keeps its last value)."""
    a = np.asarray(a, dtype=float)
    idx = np.where(np.isfinite(a), np.arange(a.shape[-1]), 0)
    np.maximum.accumulate(idx, axis=-1, out=idx)
    out = np.take_along_axis(a, idx, axis=-1)
    return out


def fleet_progress(ds: xr.Dataset, run: int = 0) -> FleetProgress:
    """Ranks and distances of the fleet over time (see :class:`FleetProgress`)."""
    d = select_run(ds, run)
    t = d["time"].values.astype(float)
    n_boat = d.sizes["boat"]
    if "passing_time" in d:
        pt = d["passing_time"].values.astype(float)  # (n_boat, n_wp)
    else:
        pt = np.full((n_boat, 0), np.nan)
    n_wp = pt.shape[1]
    with np.errstate(invalid="ignore"):
        passed = (pt[:, None, :] <= t[None, :, None]).sum(axis=-1)
    dtm = _ffill(d["mark_distance"].values) if "mark_distance" in d else np.zeros((n_boat, t.size))
    dtm = np.where(np.isfinite(dtm), dtm, np.inf)
    finished = (passed >= n_wp) & (n_wp > 0)
    if "course_px" in ds and ds["course_px"].size == n_wp and n_wp > 1:
        aim = np.column_stack([ds["course_px"].values, ds["course_py"].values]).astype(float)
        legs = np.hypot(*np.diff(aim, axis=0).T)
        after = np.concatenate(
            [np.cumsum(legs[::-1])[::-1], [0.0]]
        )  # from waypoint j's aim point to the finish
    else:
        after = np.zeros(max(n_wp, 1))
    k = np.clip(passed, 0, max(n_wp - 1, 0))
    remaining = np.where(finished, 0.0, dtm + after[k])
    ft = d["finish_time"].values.astype(float) if "finish_time" in d else np.full(n_boat, np.nan)
    ft = np.where(np.isfinite(ft), ft, 1e8)
    with np.errstate(invalid="ignore"):
        score = np.where(finished, n_wp * 1e9 + (1e8 - ft[:, None]), passed * 1e9 - np.minimum(dtm, 1e8))
    rank = 1 + (score[None, :, :] > score[:, None, :]).sum(axis=1)
    finite_rem = np.where(np.isfinite(remaining), remaining, np.nan)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        best = np.nanmin(finite_rem, axis=0)
    behind = finite_rem - best[None, :]
    return FleetProgress(
        t=t,
        names=boat_names(d),
        passed=passed,
        remaining_m=finite_rem,
        rank=rank.astype(float),
        behind_m=behind,
    )


# --- events ---------------------------------------------------------------------------------------


def race_events(ds: xr.Dataset, run: int = 0, kinds: Sequence[str] = SHOWN_EVENTS) -> list[dict]:
    """The logged events of a run whose kind is in ``kinds``, in time order: dicts with ``t`` [s],
    ``boat`` (name), ``boat_index``, ``kind``, ``mark`` (the waypoint's label for a start, rounding or
    finish, else None) and the boat's position ``x``, ``y`` [m] interpolated at ``t``."""
    d = select_run(ds, run)
    if "event_kind" not in ds:
        return []
    names = boat_names(d)
    labels = [str(s) for s in ds["course_label"].values] if "course_label" in ds else []
    t = d["time"].values.astype(float)
    ev_run = ds["event_run"].values if "event_run" in ds else np.zeros(ds.sizes.get("event", 0), dtype=int)
    sel = np.flatnonzero(ev_run == run)
    out = []
    for i in sel:
        kind = str(ds["event_kind"].values[i])
        if kind not in kinds:
            continue
        b = int(ds["event_boat"].values[i])
        te = float(ds["event_time"].values[i])
        if not 0 <= b < len(names) or not math.isfinite(te):
            continue
        mark = None
        if kind in ("start", "rounding", "finish"):
            w = int(round(float(ds["event_value"].values[i])))
            mark = labels[w] if 0 <= w < len(labels) else None
        xb = d["x"].values[b]
        yb = d["y"].values[b]
        ok = np.isfinite(xb) & np.isfinite(yb)
        x = float(np.interp(te, t[ok], xb[ok])) if ok.any() else math.nan
        y = float(np.interp(te, t[ok], yb[ok])) if ok.any() else math.nan
        out.append({"t": te, "boat": names[b], "boat_index": b, "kind": kind, "mark": mark, "x": x, "y": y})
    out.sort(key=lambda e: (e["t"], e["boat_index"]))
    return out
