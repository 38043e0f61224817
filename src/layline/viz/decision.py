"""Decision figures (matplotlib): the payoff matrix as a heat map and the ranking of every criterion as bars.

They read :class:`layline.decision.PayoffMatrix` and :func:`layline.decision.decide_all` results (or
their ``to_dict()``); see :mod:`layline.viz.figure` for the figure and ``ax`` conventions.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from layline.decision import DecisionReport, PayoffMatrix
from layline.errors import field_error
from layline.viz.figure import figure_and_axes

__all__ = ["criteria_bars", "payoff_heatmap"]

_SCORE_LABELS = {
    "expected_value": "expected payoff",
    "maximin": "worst payoff",
    "maximax": "best payoff",
    "average": "mean payoff",
    "hurwicz": "α·best + (1 − α)·worst",
    "minimax_regret": "−(maximum regret)",
    "expected_utility": "certainty equivalent",
    "dominance": "−(number of dominators)",
}


def payoff_heatmap(
    matrix: PayoffMatrix,
    ax: Axes | None = None,
    *,
    value_label: str = "payoff",
    decimals: int = 2,
    cmap: str = "viridis",
    title: str | None = None,
) -> Figure:
    """The payoff matrix as a heat map: alternatives down, outcomes across, each cell annotated
    with its payoff (and ``± standard error`` when the matrix has them). ``value_label`` names
    the payoff and its unit on the colour bar (e.g. ``"payoff, eq. 6 [%]"``)."""
    size = (1.6 + 1.3 * len(matrix.outcomes), 1.2 + 0.6 * len(matrix.alternatives))
    fig, ax = figure_and_axes(ax, figsize=size)
    v = matrix.values
    im = ax.imshow(v, cmap=cmap, aspect="auto")
    ax.set_xticks(range(len(matrix.outcomes)), labels=list(matrix.outcomes))
    ax.set_yticks(range(len(matrix.alternatives)), labels=list(matrix.alternatives))
    ax.set_xlabel("outcome")
    ax.set_ylabel("alternative")
    ax.tick_params(top=False, bottom=True)
    for i in range(v.shape[0]):
        for j in range(v.shape[1]):
            text = f"{v[i, j]:.{decimals}f}"
            if matrix.stderr is not None:
                text += f"\n± {matrix.stderr[i, j]:.{decimals}f}"
            r, g, b, _ = im.cmap(im.norm(v[i, j]))
            dark = 0.299 * r + 0.587 * g + 0.114 * b < 0.5
            ax.text(j, i, text, ha="center", va="center", fontsize="small",
                    color="white" if dark else "black", gid="payoff")
    cb = fig.colorbar(im, ax=ax)
    cb.set_label(value_label)
    ax.set_title(title if title is not None else (matrix.name or "payoff matrix"))
    return fig


def _report_dict(report: DecisionReport | Mapping[str, Any]) -> dict[str, Any]:
    if isinstance(report, DecisionReport):
        return report.to_dict()
    if isinstance(report, Mapping) and isinstance(report.get("criteria"), Mapping):
        return dict(report)
    raise field_error("report", type(report).__name__, "a decide_all() result or its to_dict()")


def criteria_bars(
    report: DecisionReport | Mapping[str, Any],
    *,
    criteria: Sequence[str] | None = None,
    ncols: int | None = None,
    title: str | None = None,
) -> Figure:
    """One panel per criterion of a :func:`~layline.decision.decide_all` result (or its
    ``to_dict()``, e.g. read back from JSON): horizontal bars of every alternative's score, best
    at the top, annotated with the score and rank; the chosen alternatives are hatched.
    An alternative keeps its colour in every panel."""
    d = _report_dict(report)
    crit = d["criteria"]
    names = list(crit) if criteria is None else list(criteria)
    unknown = [n for n in names if n not in crit]
    if unknown:
        raise field_error("criteria", unknown, f"criteria present in the result: {list(crit)}")
    if not names:
        raise field_error("criteria", names, "at least one criterion")
    alternatives = list(d["matrix"]["alternatives"])
    colour = {a: f"C{k % 10}" for k, a in enumerate(alternatives)}
    ncols = ncols or min(3, len(names))
    nrows = math.ceil(len(names) / ncols)
    fig = Figure(figsize=(4.2 * ncols, 0.9 + (0.45 * len(alternatives) + 0.9) * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for k, name in enumerate(names):
        ax = axes[k // ncols][k % ncols]
        res = crit[name]
        rows = res["ranking"]
        y = np.arange(len(rows))[::-1]
        scores = [np.nan if r["score"] is None else r["score"] for r in rows]
        bars = ax.barh(y, scores, color=[colour[r["alternative"]] for r in rows], gid=name)
        for bar, r in zip(bars, rows, strict=True):
            if r["rank"] == 1:
                bar.set_hatch("//")
                bar.set_edgecolor("k")
        ax.set_yticks(y, labels=[r["alternative"] for r in rows])
        ax.set_title(res.get("title", name), fontsize="medium")
        ax.set_xlabel(_SCORE_LABELS.get(name, "score"))
        ax.bar_label(bars, labels=[f"{s:.4g}  (#{r['rank']})" for s, r in zip(scores, rows, strict=True)],
                     padding=3, fontsize="small")
        ax.margins(x=0.45)
        ax.axvline(0.0, color="0.6", lw=0.6)
    for k in range(len(names), nrows * ncols):
        axes[k // ncols][k % ncols].set_visible(False)
    name = d["matrix"].get("name") or ""
    fig.suptitle(title if title is not None else f"decision criteria {name}".strip())
    return fig
