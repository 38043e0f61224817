r"""Polar files: which format a file is, reading and writing any of them, and comparing two polars.

A polar is boat speed over a grid of true wind speed (columns, knots) and true wind angle (rows,
degrees, 0-180, port mirrors starboard). Files speak knots and degrees, so the table does too: it
is an edge object, and the physics converts it to SI when it builds a model from it. Blank cells
are NaN. Formats (``reference/formats-and-conventions.md`` §1.1):

``csv``        the ``TWA\TWS`` grid, semicolon-separated: the project's standard. The reader takes
               every grid dialect (qtVlm ``.csv``/``.pol``, OpenCPN, the hrosailing/polar_pi comma
               CSV, ORC-CSV): header token ``TWA\TWS``, ``TWA/TWS``, ``twa`` or ``twa/tws`` in any
               case, delimiter sniffed among ``;``, TAB, ``,`` and spaces, BOM and ``°`` stripped,
               ``#``/``!`` comments and blank lines skipped, one description line before the header
               allowed, one trailing empty field tolerated, the ORC-CSV all-zero first row dropped.
``opencpn``    the grid with a ``twa/tws`` header and ``%.5g`` cells (weather_routing_pi's writer).
``qtvlm``      the grid with every cell filled (a blank cell is written as 0, as qtVlm demands).
``orc-csv``    the grid as the jieter/orc-data export writes it: ``twa/tws`` and a row of zeros.
``expedition`` one row per TWS: ``TWS  TWA1 BSP1  TWA2 BSP2 ...`` (TAB), ``!`` comments. The rows
               may carry different angles: the reader builds the union axis, NaN where a row has
               no value.
``orc-json``   an ORC certificate (ORC data service JSON, read only): ``Allowances`` with
               ``WindSpeeds`` and ``R52 ... R150`` time allowances [s/NM]; speed [kn] = 3600 / TA.
``orc-data``   the jieter/orc-data per-boat JSON (read only): ``vpp`` with speeds already in knots.

A malformed file raises ``ConfigError`` with one line naming the file, the place (line and column,
or the JSON key) and the problem.

The table is ``io/polar_table.py``; the text formats (the grids, Expedition) ``io/polar_text.py``; the
JSON formats (ORC) ``io/polar_json.py``. The names a user needs are importable from here.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from layline.errors import ConfigError
from layline.files import write_text
from layline.io.polar_json import ORC_FORMS, _load_json, parse_orc_certificate, parse_orc_data
from layline.io.polar_table import SPEED_MAX_KN as SPEED_MAX_KN
from layline.io.polar_table import PolarTable
from layline.io.polar_table import bilinear as bilinear
from layline.io.polar_text import (
    GRID_HEADER_TOKENS,
    _content_lines,
    _fail,
    _header_token,
    _read_text,
    format_expedition,
    format_grid,
    parse_expedition,
    parse_grid,
)

if TYPE_CHECKING:  # xarray is imported where a polar becomes a DataArray: reading and writing need none of it
    import xarray as xr

READ_FORMATS = ("csv", "expedition", "orc-json", "orc-data")
WRITE_FORMATS = ("csv", "opencpn", "qtvlm", "orc-csv", "expedition")
# Names the reader also takes for the grid: every dialect is read by the same grammar.
_GRID_ALIASES = ("csv", "grid", "opencpn", "qtvlm", "orc-csv", "pol")


def detect_format(path: str | Path) -> str:
    """The polar format of a file, from its content: one of ``READ_FORMATS``."""
    path = Path(path)
    text = _read_text(path)
    stripped = text.lstrip("\ufeff \t\r\n")
    if stripped[:1] in "{[":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise _fail(path, exc.lineno, exc.colno, f"not valid JSON ({exc.msg})") from None
        except RecursionError:
            raise _fail(path, None, None, "JSON nested too deep: expected a polar or certificate file") from None
        if isinstance(data, dict) and "vpp" in data:
            return "orc-data"
        return "orc-json"
    first = stripped.splitlines()[0].strip().lower() if stripped else ""
    if first.startswith("!expedition"):
        return "expedition"
    content = [line for _, line in _content_lines(text)][:2]
    if any(_header_token(line) in GRID_HEADER_TOKENS for line in content):
        return "csv"
    if content and all(re.fullmatch(r"[-+0-9.eE\s]+", line) for line in content):
        return "expedition"
    if content and re.search(r"\d[;,]", content[0]):
        return "csv"  # a grid that lost its header: the grid reader says so
    raise _fail(
        path, None, None, "unknown polar format: expected a TWA\\TWS grid, an Expedition polar, " + ORC_FORMS
    )


def read_polar(
    path: str | Path, format: str | None = None, *, boat: str | None = None, keep_zero_row: bool = False
) -> PolarTable:
    """Read a polar file; ``format`` is one of ``READ_FORMATS`` (a grid dialect name also works).

    ``boat`` picks one certificate from an ORC file that holds several (sail number or name).
    ``keep_zero_row`` keeps the all-zero TWA 0 first row of an ORC-CSV grid.
    """
    path = Path(path)
    fmt = detect_format(path) if format is None else format.lower()
    if fmt in _GRID_ALIASES:
        return parse_grid(_read_text(path), path, keep_zero_row=keep_zero_row)
    if fmt == "expedition":
        return parse_expedition(_read_text(path), path)
    if fmt == "orc-json":
        return parse_orc_certificate(_load_json(path), path, boat=boat)
    if fmt == "orc-data":
        return parse_orc_data(_load_json(path), path)
    raise ConfigError(f"polar format = {format!r}: expected one of {', '.join(READ_FORMATS)}")


def polar_to_text(table: PolarTable, format: str = "csv") -> str:
    """The table as the text of a polar file; ``format`` is one of ``WRITE_FORMATS``."""
    fmt = format.lower()
    if fmt == "expedition":
        return format_expedition(table)
    if fmt in WRITE_FORMATS:
        return format_grid(table, fmt)
    raise ConfigError(f"polar format = {format!r}: expected one of {', '.join(WRITE_FORMATS)}")


def write_polar(table: PolarTable, path: str | Path, format: str = "csv") -> Path:
    """Write the table to ``path`` in ``format`` (one of ``WRITE_FORMATS``, LF line ends; through a
    temporary file, creating the folder)."""
    return write_text(path, polar_to_text(table, format), "the polar file")


def compare_polars(ours: PolarTable, theirs: PolarTable) -> xr.Dataset:
    """Ours beside theirs on THEIR grid: speeds [kn] and differences in % by point.

    ``ours`` is interpolated bilinearly onto the (TWS, TWA) points of ``theirs`` (NaN outside our
    grid and at blank cells). ``diff_pct = 100 (ours - theirs) / theirs``. Dims ``("tws", "twa")``
    as in ``PolarTable.to_dataarray``. Where both tables carry beat/run optimum arrays, their
    differences are added along ``tws`` (VMG in %, angles in degrees).
    """
    tws_q, twa_q = np.meshgrid(theirs.tws_kn, theirs.twa_deg)  # shape (n_twa, n_tws)
    ours_on = ours.bsp_kn_at(tws_q, twa_q)
    theirs_v = theirs.bsp_kn
    with np.errstate(divide="ignore", invalid="ignore"):
        pct = np.where(theirs_v > 0, 100.0 * (ours_on - theirs_v) / theirs_v, np.nan)
    coords = {
        "tws": ("tws", theirs.tws_kn, {"units": "knot"}),
        "twa": ("twa", theirs.twa_deg, {"units": "degree"}),
    }
    data = {
        "ours_kn": (
            ("tws", "twa"),
            ours_on.T,
            {"units": "knot", "long_name": f"ours ({ours.name or ours.source})"},
        ),
        "theirs_kn": (
            ("tws", "twa"),
            theirs_v.T.copy(),
            {"units": "knot", "long_name": f"theirs ({theirs.name or theirs.source})"},
        ),
        "diff_kn": (("tws", "twa"), (ours_on - theirs_v).T, {"units": "knot", "long_name": "ours - theirs"}),
        "diff_pct": (
            ("tws", "twa"),
            pct.T,
            {"units": "percent", "long_name": "100 (ours - theirs) / theirs"},
        ),
    }
    for key, label, relative in (
        ("beat_vmg_kn", "beat_vmg_diff_pct", True),
        ("run_vmg_kn", "run_vmg_diff_pct", True),
        ("beat_angle_deg", "beat_angle_diff_deg", False),
        ("run_angle_deg", "run_angle_diff_deg", False),
    ):
        a, b = getattr(ours, key), getattr(theirs, key)
        if a is None or b is None:
            continue
        a_on = _interp_1d(ours.tws_kn, a, theirs.tws_kn)
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.where(b > 0, 100.0 * (a_on - b) / b, np.nan) if relative else a_on - b
        data[label] = ("tws", d, {"units": "percent" if relative else "degree"})
    import xarray as xr

    return xr.Dataset(data, coords=coords, attrs={"ours": ours.source, "theirs": theirs.source})


def _interp_1d(x: np.ndarray, y: np.ndarray, xq: np.ndarray) -> np.ndarray:
    """Linear interpolation, NaN outside [x0, xn]."""
    out = np.interp(xq, x, y)
    out[(xq < x[0]) | (xq > x[-1])] = np.nan
    return out
