"""The case study's figures (matplotlib): the seed's Figs 6-7, two alternatives' tracks in one outcome.

They draw the panels :func:`layline.experiment.casestudy.case_study_tracks` sails (course frame,
metres): each alternative's track, a dot at each of its tacks, a tick at each wind shift. Pass
:func:`case_study_figures` as ``figures`` to :func:`layline.experiment.casestudy.casestudy` (the CLI
does). See :mod:`layline.viz.figure` for the figure conventions.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from layline.viz.figure import save

__all__ = ["case_study_figure", "case_study_figures"]

_STYLES = (("--", "tab:red"), ("-", "k"))  # the first alternative dashed red, the second solid black


def case_study_figure(panel: dict) -> Figure:
    """One figure of ``case_study_tracks``: the tracks of its alternatives with their tacks and the shifts."""
    fig = Figure(figsize=(5.5, 6.0))
    ax = fig.add_subplot(1, 1, 1)
    for tr, (style, color) in zip(panel["tracks"], _STYLES, strict=False):
        t, x, y, tacks = (np.asarray(tr[k], dtype=float) for k in ("t", "x", "y", "tacks_s"))
        n = len(tacks)
        ax.plot(x, y, style, color=color, lw=1.4,
                label=f"{tr['alternative']} ({tr['label']}), {n} tack{'s' if n != 1 else ''}")
        at = np.searchsorted(t, tacks).clip(0, t.size - 1)
        ax.plot(x[at], y[at], "o", ms=4, color=color, ls="none")
        shifts = np.searchsorted(t, panel["shifts_s"]).clip(0, t.size - 1)
        ax.plot(x[shifts], y[shifts], "|", ms=8, color="0.5", ls="none")
    names = [tr["alternative"] for tr in panel["tracks"]]
    ax.set_title(
        f"{panel['outcome']}: {' vs '.join(names)} ({panel['title']}); awa_ref {panel['awa_ref_deg']:g}°, "
        f"tws {panel['tws_ms']:g} m/s",
        fontsize=9,
    )
    ax.set_xlabel("x east [m]")
    ax.set_ylabel("y north [m] (the mark is upwind)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def case_study_figures(panels: list[dict], out_dir: str | Path) -> list[str]:
    """Draw every panel into ``out_dir`` as its ``file`` (PNG); returns the file names."""
    d = Path(out_dir)
    for panel in panels:
        save(case_study_figure(panel), d / panel["file"], dpi=110)
    return [panel["file"] for panel in panels]
