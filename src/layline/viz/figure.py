"""Figures on a bare matplotlib ``Figure``: a new figure (or the axes given to draw into) and saving one to a file.

Every plot of :mod:`layline.viz` builds on ``matplotlib.figure.Figure`` directly (never ``pyplot``),
so nothing touches a GUI, a global figure registry or ``plt.show``; it works headless. A plot
function that takes ``ax`` draws into that axes and returns its figure; without ``ax`` it makes a new
figure (:func:`figure_and_axes`). :func:`save` writes a figure to a file.
"""

from __future__ import annotations

import logging
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from layline.errors import ConfigError, field_error
from layline.files import write_with

log = logging.getLogger(__name__)

__all__ = ["figure_and_axes", "save"]


def save(fig: Figure, path: str | Path, dpi: float = 150.0) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix: .png, .pdf, .svg, ...) through a temporary
    file, creating the parent directories; returns the path."""
    p = Path(path)
    fmt = p.suffix.lstrip(".").lower()
    supported = fig.canvas.get_supported_filetypes()
    if fmt not in supported:
        suffixes = sorted("." + k for k in supported)
        raise field_error("figure file", str(p), f"a name ending in one of {suffixes}")
    write_with(p, lambda tmp: fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format=fmt), "the figure")
    log.debug("wrote %s", p)
    return p


def figure_and_axes(ax: Axes | None, *, polar: bool = False, figsize=(7.0, 5.0)) -> tuple[Figure, Axes]:
    """A new figure and its axes (polar with ``polar``), or ``ax`` and its figure when given (a polar
    one when ``polar``: ConfigError otherwise)."""
    if ax is None:
        fig = Figure(figsize=figsize, layout="constrained")
        ax = fig.add_subplot(projection="polar" if polar else None)
        return fig, ax
    if polar and ax.name != "polar":
        raise ConfigError(f"ax: a {ax.name!r} axes was given: expected one made with projection='polar'")
    return ax.figure, ax  # type: ignore[return-value]
