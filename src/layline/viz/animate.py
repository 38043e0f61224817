"""The race animation: the top-down track view of a results dataset with a clock, as GIF or MP4.

Built with ``matplotlib.animation`` on a bare ``Figure`` (Agg canvas, never pyplot): the course,
marks and lines are drawn once (:func:`layline.viz.race.draw_course`); each frame moves the
tracks, the boats (a triangle at each heading), the laylines and the wind dial to the wind at
that time, the now-line of the TWD strip and the clock. GIF through pillow (always available with
matplotlib); MP4 through ffmpeg, only where an ``ffmpeg`` executable is on the PATH.

Frames: race time runs ``speed`` times faster than real time, so at ``fps`` frames per second
consecutive frames are ``speed / fps`` seconds of race apart. :func:`frame_times` lists them from
the first recorded time to the end of the race (the last time a boat is still sailing), the end
included.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.backends.backend_agg import FigureCanvasAgg

from layline.errors import LaylineError, field_error
from layline.files import write_with

__all__ = ["animate_race", "frame_times"]

MAX_FRAMES = 20_000


def _positive(name: str, value) -> float:
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not math.isfinite(value)
        or value <= 0
    ):
        raise field_error(name, value, "a positive number")
    return float(value)


def frame_times(t0: float, t1: float, fps: float, speed: float) -> np.ndarray:
    """Race times [s] of the frames: ``t0, t0 + speed/fps, ...`` up to ``t1``, with ``t1`` itself last."""
    fps = _positive("fps", fps)
    speed = _positive("speed", speed)
    step = speed / fps
    n = int(math.floor((t1 - t0) / step + 1e-9)) + 1
    times = t0 + step * np.arange(max(n, 1))
    if t1 - times[-1] > 1e-6 * step:
        times = np.append(times, t1)
    if times.size > MAX_FRAMES:
        raise field_error(
            "frames", int(times.size), f"at most {MAX_FRAMES} frames: raise --speed or lower --fps"
        )
    return times


def _writer(path: Path, fps: float, dpi: float):
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if shutil.which("ffmpeg") is None or not animation.writers.is_available("ffmpeg"):
            raise LaylineError(
                f"{path}: writing MP4 needs ffmpeg, which is not installed (no `ffmpeg` on the PATH): "
                "install it (e.g. apt-get install ffmpeg) or write a .gif"
            )
        return animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    raise field_error("animation file", str(path), "a name ending in .gif or .mp4")


def animate_race(
    ds: xr.Dataset | str | Path,
    path: str | Path,
    run: int = 0,
    *,
    fps: float = 10.0,
    speed: float = 30.0,
    boats=None,
    dpi: float = 80.0,
    figsize=(7.0, 8.4),
) -> Path:
    """Write the top-down animation of run ``run`` to ``path`` (``.gif`` or ``.mp4``); returns the path.

    ``ds`` is a results dataset or the path of a results file (read with
    :func:`layline.results.load`). ``speed``: race seconds per second of animation; ``fps``: frames
    per second; ``boats``: a name, index or list (default: the fleet). The number of frames is
    ``len(frame_times(...))``. LaylineError for MP4 without ffmpeg; ConfigError for a bad suffix,
    run, boat, fps or speed.
    """
    from matplotlib.animation import FuncAnimation

    from layline.units import KNOT
    from layline.viz.race import (
        draw_course,
        draw_laylines,
        set_laylines,
        set_track_limits,
        set_wind_dial,
        shift_timeline,
        track_axes,
        wind_dial,
    )
    from layline.viz.readout import (
        boat_colors,
        boat_indices,
        boat_names,
        clock_text,
        course_features,
        interpolate_wind,
        manoeuvre_angles,
        race_end_time,
        race_events,
        select_run,
        wind_series,
    )

    out = Path(path)
    fps = _positive("fps", fps)
    speed = _positive("speed", speed)
    dpi = _positive("dpi", dpi)
    writer = _writer(out, fps, dpi)
    if not isinstance(ds, xr.Dataset):
        from layline.results import load

        ds = load(ds)
    d = select_run(ds, run)
    idx = boat_indices(d, boats)
    names = boat_names(d)
    colors = boat_colors(d)
    t = d["time"].values.astype(float)
    times = frame_times(float(t[0]), race_end_time(d), fps, speed)
    x = d["x"].values
    y = d["y"].values
    hdg = np.degrees(d["heading"].values)
    course = course_features(ds, run)
    series = wt, wtwd, _ = wind_series(ds, run)
    tack, gybe = manoeuvre_angles(ds, run)
    events = [
        e
        for e in race_events(ds, run)
        if e["boat_index"] in idx and e["kind"] in ("tack", "gybe", "rounding")
    ]

    def wind(tt):  # (TWD [deg], TWS [kn]) of the readout's wind at race time tt
        twd, tws = interpolate_wind(series, tt)
        return math.degrees(twd), tws / KNOT

    fig, ax, strip = track_axes(None, figsize=figsize)
    FigureCanvasAgg(fig)
    ax.set_aspect("equal", adjustable="box")
    draw_course(ax, course)
    tracks, heads = {}, {}
    for b in idx:
        (tracks[b],) = ax.plot(
            [], [], color=colors[b], lw=1.2, label=names[b], gid=f"track:{names[b]}", zorder=4
        )
        (heads[b],) = ax.plot(
            [],
            [],
            ls="none",
            marker=(3, 0, 0),
            ms=9,
            color=colors[b],
            mec="k",
            mew=0.6,
            zorder=7,
            gid=f"boat:{names[b]}",
            label="_nolegend_",
        )
    marks = ax.scatter([], [], s=20, marker="D", edgecolors="k", linewidths=0.4, zorder=8, gid="events")
    set_track_limits(ax, course, [x[b] for b in idx], [y[b] for b in idx])
    box = course.extent()
    span = max(box[1] - box[0], box[3] - box[2]) if box else 500.0
    twd0, tws0 = wind(times[0])
    lay = draw_laylines(ax, course, twd0, tack, gybe, 1.2 * span)
    dial = wind_dial(ax, twd0, tws0)
    shift = shift_timeline(strip, wt, wtwd, times[0])
    clock = ax.text(
        0.5,
        0.985,
        "",
        transform=ax.transAxes,
        ha="center",
        va="top",
        fontsize=12,
        family="monospace",
        bbox=dict(fc="white", ec="0.7", alpha=0.85),
        gid="clock",
        zorder=10,
    )
    ax.set_xlabel("x, east [m]")
    ax.set_ylabel("y, north [m]")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="upper right", fontsize="small", framealpha=0.85)
    scen = str(ds.attrs.get("scenario_name") or "race")
    ax.set_title(f"{scen}: {speed:g}× real time")
    decimals = 0 if speed / fps >= 1.0 else 1 if speed / fps >= 0.1 else 2

    def draw(k):
        tt = float(times[k])
        n = int(np.searchsorted(t, tt, side="right"))
        for b in idx:
            xb, yb = x[b, :n], y[b, :n]
            ok = np.flatnonzero(np.isfinite(xb) & np.isfinite(yb))
            tracks[b].set_data(xb, yb)
            if ok.size:
                j = ok[-1]
                heads[b].set_data([xb[j]], [yb[j]])
                heads[b].set_marker((3, 0, -float(hdg[b, j])))
            else:
                heads[b].set_data([], [])
        past = [e for e in events if e["t"] <= tt and math.isfinite(e["x"])]
        marks.set_offsets(np.array([[e["x"], e["y"]] for e in past]) if past else np.zeros((0, 2)))
        if past:
            marks.set_facecolor([colors[e["boat_index"]] for e in past])
        twd, tws = wind(tt)
        set_laylines(lay, twd, 1.2 * span)
        set_wind_dial(dial, twd, tws)
        shift["now"].set_xdata([tt / 60.0, tt / 60.0])
        clock.set_text(f"t = {clock_text(tt, decimals)}")
        return []

    anim = FuncAnimation(
        fig, draw, frames=len(times), init_func=lambda: [], blit=False, repeat=False, cache_frame_data=False
    )
    return write_with(out, lambda tmp: anim.save(str(tmp), writer=writer, dpi=dpi), "the animation")
