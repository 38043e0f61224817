"""The polar diagram (matplotlib): boat speed against true wind angle per wind speed, with the best VMG angles.

Angles and speeds arrive in degrees and knots (plots are an edge of the package, DESIGN §4); see
:mod:`layline.viz.figure` for the figure and ``ax`` conventions.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from layline.errors import field_error
from layline.viz.figure import figure_and_axes

__all__ = ["best_vmg_angles", "polar_diagram"]


def _polar_table(tws_kn, twa_deg, bsp_kn) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    tws = np.atleast_1d(np.asarray(tws_kn, dtype=float))
    twa = np.atleast_1d(np.asarray(twa_deg, dtype=float))
    bsp = np.asarray(bsp_kn, dtype=float)
    if tws.ndim != 1 or twa.ndim != 1:
        raise field_error("tws_kn/twa_deg", (tws.shape, twa.shape), "1-D lists of wind speeds and angles")
    if bsp.ndim == 1 and tws.size == 1:
        bsp = bsp[:, None]
    if bsp.shape != (twa.size, tws.size):
        raise field_error(
            "bsp_kn shape", bsp.shape, f"({twa.size}, {tws.size}): one row per TWA, one column per TWS"
        )
    for name, arr in (("tws_kn", tws), ("twa_deg", twa), ("bsp_kn", bsp)):
        if not np.all(np.isfinite(arr)):
            raise field_error(name, arr.tolist(), "finite numbers")
    if np.any(twa < 0) or np.any(twa > 180) or np.any(np.diff(twa) <= 0):
        raise field_error("twa_deg", twa.tolist(), "strictly increasing angles in [0, 180] degrees")
    if np.any(bsp < 0):
        raise field_error("bsp_kn", bsp.tolist(), "non-negative boat speeds [kn]")
    return tws, twa, bsp


def best_vmg_angles(twa_deg, bsp_kn, step_deg: float = 0.25) -> tuple[tuple[float, float] | None, ...]:
    """Best upwind and downwind VMG points of one polar curve: ``((twa_deg, bsp_kn) | None, ...)``.

    The curve is interpolated linearly in TWA on a ``step_deg`` grid; upwind is the largest
    ``bsp cos(twa)`` below 90 degrees, downwind the largest ``-bsp cos(twa)`` above 90 degrees.
    ``None`` where the table has no angle on that side.
    """
    twa = np.asarray(twa_deg, dtype=float)
    bsp = np.asarray(bsp_kn, dtype=float)
    grid = np.arange(twa[0], twa[-1] + 0.5 * step_deg, step_deg)
    grid = grid[grid <= twa[-1]]
    speed = np.interp(grid, twa, bsp)
    vmg = speed * np.cos(np.deg2rad(grid))
    out: list[tuple[float, float] | None] = []
    for side, sign in ((grid < 90.0, 1.0), (grid > 90.0, -1.0)):
        if not np.any(side):
            out.append(None)
            continue
        k = int(np.argmax(np.where(side, sign * vmg, -np.inf)))
        out.append((float(grid[k]), float(speed[k])))
    return tuple(out)


def _marks(given, tws: np.ndarray, computed: list, what: str) -> np.ndarray | None:
    """(k, 2) array of (twa_deg, bsp_kn) marks per TWS, or None; NaN rows are skipped marks."""
    if given is None:
        rows = [(np.nan, np.nan) if c is None else c for c in computed]
        arr = np.array(rows, dtype=float)
        return None if np.all(np.isnan(arr)) else arr
    try:
        a_deg, v_kn = given
        a = np.asarray(a_deg, dtype=float).ravel()
        v = np.asarray(v_kn, dtype=float).ravel()
        arr = np.column_stack([a, v]) if a.size == v.size else np.empty((0, 2))
    except (TypeError, ValueError):
        arr = np.empty((0, 2))
    if arr.shape != (tws.size, 2):
        raise field_error(what, given, f"(twa_deg, bsp_kn): two lists of {tws.size} numbers, one per TWS")
    return arr


def polar_diagram(
    tws_kn: Sequence[float] | np.ndarray,
    twa_deg: Sequence[float] | np.ndarray,
    bsp_kn: Sequence[Sequence[float]] | np.ndarray,
    *,
    beat: tuple[Sequence[float], Sequence[float]] | None = None,
    run: tuple[Sequence[float], Sequence[float]] | None = None,
    mark_best: bool = True,
    vmg: bool = False,
    title: str | None = None,
    ax: Axes | None = None,
) -> Figure:
    """The polar diagram: boat speed against true wind angle, one curve per true wind speed.

    Parameters
    ----------
    tws_kn : true wind speeds [kn], one curve each (``k`` values).
    twa_deg : true wind angles [deg], strictly increasing in [0, 180] (``n`` values).
    bsp_kn : boat speeds [kn], shape ``(n, k)`` (rows TWA, columns TWS, as a polar table).
    beat, run : the best upwind / downwind VMG points as ``(twa_deg[k], bsp_kn[k])``; when not
        given they are found on the curves (:func:`best_vmg_angles`). NaN skips a mark.
    mark_best : draw the beat and run marks (scatter markers, not lines).
    vmg : add one dashed curve per TWS of ``|bsp cos(twa)|`` [kn] (VMG along the wind axis).
    ax : a polar axes to draw into; a new figure otherwise.

    0 deg (head to wind) is at the top and angles grow clockwise (starboard-tack half plane);
    the radial axis is boat speed in knots. Lines carry ``gid`` ``"bsp"`` or ``"vmg"`` and the
    TWS in their label; marks are collections with ``gid`` ``"beat"`` and ``"run"``.
    """
    tws, twa, bsp = _polar_table(tws_kn, twa_deg, bsp_kn)
    fig, ax = figure_and_axes(ax, polar=True, figsize=(6.5, 6.5))
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    ax.set_thetamin(0)
    ax.set_thetamax(180)
    theta = np.deg2rad(twa)
    colors = [f"C{k % 10}" for k in range(tws.size)]
    for k, w in enumerate(tws):
        ax.plot(theta, bsp[:, k], color=colors[k], lw=1.8, label=f"TWS {w:g} kn", gid="bsp")
    if vmg:
        for k, w in enumerate(tws):
            ax.plot(theta, np.abs(bsp[:, k] * np.cos(theta)), color=colors[k], lw=1.0, ls="--",
                    label=f"VMG at TWS {w:g} kn", gid="vmg")
    if mark_best:
        computed = [best_vmg_angles(twa, bsp[:, k]) for k in range(tws.size)]
        for what, marker, idx, given in (("beat", "^", 0, beat), ("run", "v", 1, run)):
            pts = _marks(given, tws, [c[idx] for c in computed], what)
            if pts is None:
                continue
            ok = np.all(np.isfinite(pts), axis=1)
            label = "best VMG upwind (beat)" if what == "beat" else "best VMG downwind (run)"
            ax.scatter(np.deg2rad(pts[ok, 0]), pts[ok, 1], marker=marker, s=60, zorder=5,
                       c=[colors[k] for k in np.flatnonzero(ok)], edgecolors="k", linewidths=0.8,
                       label=label, gid=what)
    ax.set_thetagrids(range(0, 181, 30))
    ax.set_xlabel("true wind angle TWA [°]")
    ax.set_ylabel("boat speed [kn]", labelpad=28)
    ax.set_rlabel_position(95)
    ax.set_ylim(0, max(1e-9, float(bsp.max())) * 1.08)
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, -0.02), fontsize="small", frameon=False)
    if title:
        ax.set_title(title)
    return fig
