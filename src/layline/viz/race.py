"""Race figures (matplotlib) from a results dataset: the track view, a boat's time histories, the fleet over time.

Everything drawn of the course, the wind, the laylines, the ranks, the events and the boat colours
comes from the race readout (:mod:`layline.viz.readout`), shared with the replay page and the
animation; the pieces of the track view (course, laylines, wind dial, TWD strip, limits) are public
so :mod:`layline.viz.animate` draws the same. The dataset is SI (:mod:`layline.results`); the
figures show knots, degrees, kN and minutes (DESIGN §4). Drawn artists carry a ``gid``
(``"track:NAME"``, ``"mark:NAME"``, ``"layline:MARK:TACK"``, ``"line:KIND"``, ...) so tests and
callers can find them. See :mod:`layline.viz.figure` for the figure and ``ax`` conventions.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from layline.errors import ConfigError, field_error
from layline.units import KNOT
from layline.viz.readout import (
    boat_colors,
    boat_indices,
    boat_names,
    clock_text,
    course_features,
    fleet_progress,
    layline_bearings_deg,
    manoeuvre_angles,
    race_end_time,
    race_events,
    select_run,
    wind_at,
    wind_series,
    wrap180_deg,
)

__all__ = [
    "draw_course",
    "draw_laylines",
    "fleet_plot",
    "history_plot",
    "set_laylines",
    "set_track_limits",
    "set_wind_dial",
    "shift_timeline",
    "track_axes",
    "track_plot",
    "wind_dial",
]

_LINE_COLORS = {"start": "#c9a100", "finish": "0.15", "gate": "#ff8c1a", "line": "0.45"}
_SIDE_COLORS = {"port": "#d7263d", "starboard": "#1b9e4b"}
_MARK_COLOR = "#ff8c1a"
_EVENT_STYLE = {  # kind: (marker, size, legend label)
    "tack": ("D", 22, "tack"),
    "gybe": ("s", 22, "gybe"),
    "rounding": ("v", 55, "rounding"),
    "finish": ("*", 90, "finish"),
    "capsize": ("X", 70, "capsize"),
    "diverged": ("X", 70, "diverged"),
    "out_of_time": ("X", 70, "out of time"),
}
_FORCE_COMPONENTS = ("hull", "keel", "rudder", "sails", "windage")


def draw_course(ax: Axes, course, *, labels: bool = True, radius_m: float | None = None) -> dict:
    """Draw the lines (dashed, coloured by kind), the marks (orange dots) and a curved arrow at each
    mark showing the side it is left to (red anticlockwise: port; green clockwise: starboard) of a
    :class:`~layline.viz.readout.CourseFeatures`. Returns the artists by gid."""
    out: dict = {}
    box = course.extent()
    span = max(box[1] - box[0], box[3] - box[2], 1.0) if box else 100.0
    r = radius_m if radius_m is not None else max(0.035 * span, 12.0)
    for ln in course.lines:
        color = _LINE_COLORS.get(ln.kind, "0.4")
        (art,) = ax.plot([ln.x1, ln.x2], [ln.y1, ln.y2], ls="--", lw=1.5, color=color, zorder=2,
                         gid=f"line:{ln.kind}", label="_nolegend_")
        ax.plot([ln.x1, ln.x2], [ln.y1, ln.y2], ls="none", marker="s", ms=4, color=color, zorder=2,
                gid=f"line-end:{ln.kind}", label="_nolegend_")
        out[f"line:{ln.name}"] = art
        if labels:
            ax.annotate(ln.name, ((ln.x1 + ln.x2) / 2, (ln.y1 + ln.y2) / 2), xytext=(0, -10),
                        textcoords="offset points", ha="center", va="top", fontsize=7, color=color)
    for m in course.marks:
        size = 28 if m.gate_end else 60
        art = ax.scatter([m.x], [m.y], s=size, marker="o", c=_MARK_COLOR, edgecolors="k", linewidths=0.8,
                         zorder=6, gid=f"mark:{m.name}", label="_nolegend_")
        out[f"mark:{m.name}"] = art
        rr = 0.6 * r if m.gate_end else r
        # port: anticlockwise over the top from east to west; starboard: clockwise from west to east
        a, b, rad = ((m.x + rr, m.y), (m.x - rr, m.y), 1.0) if m.side == "port" else (
            (m.x - rr, m.y), (m.x + rr, m.y), -1.0)
        ax.annotate("", xy=b, xytext=a, zorder=6, gid=f"rounding-side:{m.side}",
                    arrowprops=dict(arrowstyle="-|>", color=_SIDE_COLORS[m.side], lw=1.4,
                                    connectionstyle=f"arc3,rad={rad}", shrinkA=0, shrinkB=0))
        if labels and not m.gate_end:
            ax.annotate(f"{m.name} ({m.side})", (m.x, m.y), xytext=(8, -8), textcoords="offset points",
                        fontsize=7, ha="left", va="top", color=_SIDE_COLORS[m.side])
    return out


def draw_laylines(ax: Axes, course, twd_deg: float, tack_angle_deg: float | None,
                  gybe_angle_deg: float | None, length_m: float) -> list[dict]:
    """Draw the laylines of every mark that has them at the wind ``twd_deg`` (starboard green, port
    red, dotted), ``length_m`` long. Returns ``[{"line", "mark", "kind", "tack", "angle"}]`` for
    :func:`set_laylines` (the animation turns them with the wind)."""
    items = []
    for m in course.marks:
        angle = {"upwind": tack_angle_deg, "downwind": gybe_angle_deg}.get(m.laylines or "")
        if angle is None:
            continue
        for tack in ("starboard", "port"):
            (line,) = ax.plot([m.x, m.x], [m.y, m.y], ls=":", lw=1.4, color=_SIDE_COLORS[tack], zorder=3,
                              gid=f"layline:{m.name}:{tack}", label="_nolegend_")
            items.append({"line": line, "mark": m, "kind": m.laylines, "tack": tack, "angle": angle})
    set_laylines(items, twd_deg, length_m)
    return items


def set_laylines(items: list[dict], twd_deg: float, length_m: float) -> None:
    """Turn the laylines drawn by :func:`draw_laylines` to the wind ``twd_deg``."""

    for it in items:
        m = it["mark"]
        if not math.isfinite(twd_deg):
            it["line"].set_data([m.x, m.x], [m.y, m.y])
            continue
        brg = math.radians(layline_bearings_deg(twd_deg, it["kind"], it["angle"])[it["tack"]])
        it["line"].set_data([m.x, m.x + length_m * math.sin(brg)], [m.y, m.y + length_m * math.cos(brg)])


def wind_dial(ax: Axes, twd_deg: float, tws_kn: float, rect=(0.01, 0.80, 0.17, 0.17)) -> dict:
    """A small dial in a corner of ``ax``: an arrow blowing the way the wind goes (from ``twd_deg``)
    and ``TWD ddd° / TWS kn`` under it. Returns ``{"ax", "arrow", "text"}`` for :func:`set_wind_dial`."""
    dial = ax.inset_axes(rect)
    dial.set_xlim(-1.25, 1.25)
    dial.set_ylim(-1.25, 1.25)
    dial.set_aspect("equal", adjustable="box")
    dial.set_axis_off()
    dial.set_gid("wind")
    dial.add_patch(_circle((0.0, 0.0), 1.0))
    dial.text(0.0, 1.08, "N", ha="center", va="bottom", fontsize=6, color="0.4")
    arrow = dial.quiver([0.0], [0.0], [0.0], [0.0], angles="xy", scale_units="xy", scale=1.0, pivot="middle",
                        width=0.06, headwidth=2.6, headlength=2.6, headaxislength=2.3, color="#1f5c85",
                        gid="wind-arrow")
    text = dial.text(0.0, -1.2, "", ha="center", va="top", fontsize=7)
    out = {"ax": dial, "arrow": arrow, "text": text}
    set_wind_dial(out, twd_deg, tws_kn)
    return out


def _circle(xy, r):
    from matplotlib.patches import Circle

    return Circle(xy, r, fill=False, ec="0.6", lw=0.8)


def set_wind_dial(dial: dict, twd_deg: float, tws_kn: float) -> None:
    """Point the wind dial of :func:`wind_dial` at a new wind."""
    if not math.isfinite(twd_deg):
        dial["arrow"].set_UVC([0.0], [0.0])
        dial["text"].set_text("wind –")
        return
    to = math.radians(twd_deg + 180.0)  # the wind blows toward TWD + 180
    dial["arrow"].set_UVC([1.7 * math.sin(to)], [1.7 * math.cos(to)])
    speed = f", {tws_kn:.1f} kn" if math.isfinite(tws_kn) else ""
    dial["text"].set_text(f"wind from {twd_deg % 360:03.0f}°{speed}")


def shift_timeline(ax: Axes, wind_t, twd_rad, t_now: float | None, *, small: bool = False) -> dict:
    """The wind direction against time: TWD [°] (compass, continuous through north) against time
    [min] into ``ax`` (a strip under the track view, or an inset), with a vertical line at ``t_now``.
    Returns ``{"ax", "now"}`` (the animation moves ``now`` with ``set_xdata``)."""
    from matplotlib.ticker import FuncFormatter

    ax.set_gid("shift")
    wt = np.asarray(wind_t, dtype=float)
    twd = np.degrees(np.unwrap(np.asarray(twd_rad, dtype=float))) if wt.size else np.zeros(0)
    if twd.size:
        twd = twd - 360.0 * np.floor(np.nanmedian(twd) / 360.0 + 0.5)  # near 0 when the wind is northerly
    ax.plot(wt / 60.0, twd, color="#1f5c85", lw=1.0, gid="twd")
    t0 = t_now if t_now is not None else (wt[-1] if wt.size else 0.0)
    now = ax.axvline(t0 / 60.0, color="k", lw=0.8, gid="now")
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v % 360:.0f}"))
    fs = 6 if small else "small"
    ax.set_xlabel("time since the start signal [min]" if not small else "time [min]", fontsize=fs, labelpad=1)
    ax.set_ylabel("TWD [°]", fontsize=fs, labelpad=1)
    ax.tick_params(labelsize=fs, pad=1, length=2)
    ax.grid(True, lw=0.3, alpha=0.5)
    return {"ax": ax, "now": now}


def track_axes(ax: Axes | None = None, figsize=(8.0, 9.6)) -> tuple[Figure, Axes, Axes]:
    """The axes of a track view: without ``ax`` a new figure with the plan view over a TWD strip;
    with ``ax``, that axes and a TWD inset in its lower right corner. Returns (figure, plan, strip)."""
    if ax is None:
        fig = Figure(figsize=figsize, layout="constrained")
        gs = fig.add_gridspec(2, 1, height_ratios=[6.0, 1.0])
        plan = fig.add_subplot(gs[0])
        strip = fig.add_subplot(gs[1])
        return fig, plan, strip
    strip = ax.inset_axes((0.66, 0.05, 0.32, 0.16))
    strip.patch.set_alpha(0.85)
    return ax.figure, ax, strip  # type: ignore[return-value]


def set_track_limits(ax: Axes, course, xs, ys, margin: float = 0.08) -> None:
    """Fit the plan view ``ax`` to the course and the tracks ``xs``, ``ys`` [m] with a margin, then fix it
    (the animation draws into fixed limits)."""
    pts_x, pts_y = [np.asarray(x, float) for x in xs], [np.asarray(y, float) for y in ys]
    box = course.extent()
    allx = np.concatenate([*pts_x, [box[0], box[1]] if box else []])
    ally = np.concatenate([*pts_y, [box[2], box[3]] if box else []])
    allx, ally = allx[np.isfinite(allx)], ally[np.isfinite(ally)]
    if allx.size == 0:
        return
    x0, x1, y0, y1 = allx.min(), allx.max(), ally.min(), ally.max()
    pad = margin * max(x1 - x0, y1 - y0, 50.0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_autoscale_on(False)


def track_plot(ds, run: int = 0, boats=None, t: float | None = None, *, ax: Axes | None = None,
               title: str | None = None) -> Figure:
    """The race seen from above: course, marks with their rounding side, start/finish lines and gates,
    the laylines at the wind at time ``t`` (default: the end of the race), a wind dial and a TWD
    timeline inset, one track per boat (up to ``t``) with its position, and markers for tacks, gybes,
    roundings and the finish; a legend names the boats (the style of the seed's Figs 6-7).

    ``ds`` is a results dataset (:mod:`layline.results`); ``boats`` a name, an index or a list of
    them (default: the whole fleet); ``t`` [s] since the start signal. Lines ``gid`` ``"track:NAME"``,
    marks ``"mark:NAME"``, laylines ``"layline:MARK:TACK"``, course lines ``"line:KIND"``, events
    ``"events:KIND"``, inset axes ``"wind"`` and ``"shift"``.
    """

    d = select_run(ds, run)
    idx = boat_indices(d, boats)
    names = boat_names(d)
    colors = boat_colors(d)
    time = d["time"].values.astype(float)
    t_end = race_end_time(d)
    if t is None:
        t = t_end
    elif not (isinstance(t, int | float) and math.isfinite(t) and time[0] <= t <= time[-1]):
        raise field_error("t", t, f"a time in seconds within the results, {time[0]:g}..{time[-1]:g}")
    t = float(t)
    course = course_features(ds, run)
    given = ax is not None
    fig, ax, strip = track_axes(ax)
    ax.set_aspect("equal", adjustable="box")
    draw_course(ax, course)
    shown = time <= t + 1e-9
    xs, ys = [], []
    for b in idx:
        x = d["x"].values[b][shown]
        y = d["y"].values[b][shown]
        ax.plot(x, y, color=colors[b], lw=1.3, label=names[b], gid=f"track:{names[b]}", zorder=4)
        ok = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
        if ok.size:
            k = ok[-1]
            hdg = math.degrees(float(d["heading"].values[b][shown][k]))
            ax.plot([x[k]], [y[k]], ls="none", marker=(3, 0, -hdg), ms=9, color=colors[b], mec="k", mew=0.6,
                    zorder=7, gid=f"boat:{names[b]}", label="_nolegend_")
        xs.append(x)
        ys.append(y)
    events = [e for e in race_events(ds, run) if e["boat_index"] in idx and e["t"] <= t + 1e-9]
    for kind, (marker, size, label) in _EVENT_STYLE.items():
        evs = [e for e in events if e["kind"] == kind and math.isfinite(e["x"])]
        if not evs:
            continue
        ax.scatter([e["x"] for e in evs], [e["y"] for e in evs], s=size, marker=marker,
                   c=[colors[e["boat_index"]] for e in evs], edgecolors="k", linewidths=0.5, zorder=8,
                   label=label, gid=f"events:{kind}")
    set_track_limits(ax, course, xs, ys)
    twd, tws = wind_at(ds, t, run)
    tack, gybe = manoeuvre_angles(ds, run)
    box = course.extent()
    span = max(box[1] - box[0], box[3] - box[2]) if box else 500.0
    draw_laylines(ax, course, math.degrees(twd), tack, gybe, 1.2 * span)
    wind_dial(ax, math.degrees(twd), tws / KNOT)
    wt, wtwd, _ = wind_series(ds, run)
    shift_timeline(strip, wt, wtwd, t, small=given)
    ax.set_xlabel("x, east [m]")
    ax.set_ylabel("y, north [m]")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="upper right", fontsize="small", framealpha=0.85)
    scen = str(ds.attrs.get("scenario_name") or "race")
    wind_txt = f"; laylines at TWD {math.degrees(twd) % 360:.0f}°" if math.isfinite(twd) else ""
    ax.set_title(title if title is not None else f"{scen}: tracks to {clock_text(t)}{wind_txt}")
    return fig


def history_plot(ds, run: int = 0, boat=None, *, title: str | None = None) -> Figure:
    """Time histories of one boat (default: the first), one panel each, sharing the time axis [min]:
    boat speed [kn], VMG [kn], heel [°], leeway [°], rudder [°], sheeting angle [°], AWA and TWA [°],
    surge force X and side force Y by component (hull, keel, rudder, sails, windage) [kN]. Tacks and
    gybes are dotted vertical lines, roundings and the finish solid. Panels carry a ``gid``
    (``"speed"``, ``"vmg"``, ``"heel"``, ``"leeway"``, ``"rudder"``, ``"sheet"``, ``"wind_angles"``,
    ``"surge_force"``, ``"side_force"``); a panel whose variables are not in the dataset is left out.
    """

    d = select_run(ds, run)
    b = boat_indices(d, 0 if boat is None else boat)[0]
    name = str(d["boat"].values[b])
    kn = KNOT
    t = d["time"].values.astype(float)
    ok = np.isfinite(d["x"].values[b])
    sel = slice(int(np.flatnonzero(ok)[0]), int(np.flatnonzero(ok)[-1]) + 1) if ok.any() else slice(None)
    tm = t[sel] / 60.0

    def var(v, scale=1.0, deg=False, wrap=False):
        if v not in d:
            return None
        a = d[v].values[b][sel].astype(float)
        if deg:
            a = wrap180_deg(np.degrees(a)) if wrap else np.degrees(a)
        return a * scale

    speed = var("boat_speed", 1 / kn)
    if speed is None and "u" in d and "v" in d:
        speed = np.hypot(var("u"), var("v")) / kn
    panels = [
        ("speed", "boat speed [kn]", [("boat speed", speed)]),
        ("vmg", "VMG [kn]", [("VMG", var("vmg", 1 / kn))]),
        ("heel", "heel [°]\n(+ stbd down)", [("heel", var("heel", deg=True))]),
        ("leeway", "leeway [°]", [("leeway", var("leeway", deg=True))]),
        ("rudder", "rudder [°]\n(+ bow to stbd)", [("rudder", var("rudder", deg=True))]),
        ("sheet", "sheeting angle [°]\n(+ stbd tack)", [("sheet", var("sheet", deg=True))]),
        ("wind_angles", "AWA, TWA [°]\n(+ wind over stbd)",
         [("AWA", var("awa", deg=True, wrap=True)), ("TWA", var("twa", deg=True, wrap=True))]),
        ("surge_force", "surge force X [kN]", [(c, var(f"X_{c}", 1e-3)) for c in _FORCE_COMPONENTS]),
        ("side_force", "side force Y [kN]", [(c, var(f"Y_{c}", 1e-3)) for c in _FORCE_COMPONENTS]),
    ]
    panels = [(g, lab, [(n, a) for n, a in series if a is not None]) for g, lab, series in panels]
    panels = [p for p in panels if p[2]]
    if not panels:
        raise ConfigError(f"results: boat {name!r} has no recorded variables to plot")
    fig = Figure(figsize=(9.0, 1.55 * len(panels) + 1.0), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    events = [e for e in race_events(ds, run) if e["boat_index"] == b]
    for ax, (gid, label, series) in zip(axes, panels, strict=True):
        ax.set_gid(gid)
        for k, (sname, a) in enumerate(series):
            ax.plot(tm, a, lw=1.0, color=f"C{k}", label=sname, gid=f"{gid}:{sname}")
        for e in events:
            if e["kind"] in ("tack", "gybe"):
                ax.axvline(e["t"] / 60.0, color="0.55", lw=0.6, ls=":", zorder=0)
            elif e["kind"] in ("rounding", "finish", "start"):
                ax.axvline(e["t"] / 60.0, color="0.35", lw=0.8, ls="-", zorder=0)
        ax.set_ylabel(label, fontsize="small")
        ax.grid(True, lw=0.3, alpha=0.5)
        if len(series) > 1:
            ax.legend(loc="upper right", fontsize="x-small", ncol=len(series), framealpha=0.8)
    axes[-1].set_xlabel("time since the start signal [min]")
    yacht = f" ({d['yacht'].values[b]})" if "yacht" in d else ""
    scen = str(ds.attrs.get("scenario_name") or "race")
    fig.suptitle(title if title is not None else f"{name}{yacht}, {scen}: time histories "
                 "(dotted: tacks and gybes; solid: start, roundings, finish)", fontsize="medium")
    return fig


def fleet_plot(ds, run: int = 0, *, title: str | None = None) -> Figure:
    """The fleet over time: position in the fleet (1 = leading; from waypoints passed and distance to the
    next mark) and distance behind the leader along the course [m], one line per boat each, against
    time [min]. Lines carry ``gid`` ``"rank:NAME"`` and ``"behind:NAME"``; panels ``"rank"`` and
    ``"behind"``."""

    d = select_run(ds, run)
    prog = fleet_progress(ds, run)
    colors = boat_colors(d)
    t_end = race_end_time(d)
    keep = prog.t <= t_end + 1e-9
    tm = prog.t[keep] / 60.0
    n = len(prog.names)
    fig = Figure(figsize=(9.0, 6.5), layout="constrained")
    ax_rank, ax_gap = fig.subplots(2, 1, sharex=True)
    ax_rank.set_gid("rank")
    ax_gap.set_gid("behind")
    for b, name in enumerate(prog.names):
        ax_rank.step(tm, prog.rank[b][keep], where="post", color=colors[b], lw=1.4, label=name,
                     gid=f"rank:{name}")
        ax_gap.plot(tm, prog.behind_m[b][keep], color=colors[b], lw=1.2, label=name, gid=f"behind:{name}")
    ax_rank.set_ylim(n + 0.5, 0.5)
    ax_rank.set_yticks(range(1, n + 1))
    ax_rank.set_ylabel("position in the fleet\n[rank, 1 = leading]")
    ax_gap.set_ylabel("distance behind the leader\nalong the course [m]")
    ax_gap.set_xlabel("time since the start signal [min]")
    for ax in (ax_rank, ax_gap):
        ax.grid(True, lw=0.3, alpha=0.5)
    ax_rank.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small", frameon=False)
    scen = str(ds.attrs.get("scenario_name") or "race")
    fig.suptitle(title if title is not None else f"{scen}: the fleet over time", fontsize="medium")
    return fig
