"""Polar files: the PolarTable and its readers, writers and comparison (grid CSV, Expedition, ORC JSON).

A polar is boat speed over a grid of true wind speed (columns, knots) and true wind angle (rows,
degrees, 0-180, port mirrors starboard). Files speak knots and degrees, so the table does too: it
is an edge object, and the physics converts it to SI when it builds a model from it. Blank cells
are NaN. Formats (``reference/formats-and-conventions.md`` §1.1):

``csv``        the ``TWA\\TWS`` grid, semicolon-separated: the project's standard. The reader takes
               every grid dialect (qtVlm ``.csv``/``.pol``, OpenCPN, the hrosailing/polar_pi comma
               CSV, ORC-CSV): header token ``TWA\\TWS``, ``TWA/TWS``, ``twa`` or ``twa/tws`` in any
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
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from layline.errors import ConfigError
from layline.files import write_text
from layline.inputs import read_text

if TYPE_CHECKING:  # xarray is imported where a polar becomes a DataArray: reading and writing need none of it
    import xarray as xr

GRID_HEADER_TOKENS = ("twa\\tws", "twa/tws", "twa")
SPEED_MAX_KN = 100.0  # the largest true wind or boat speed a polar may hold [kn]
READ_FORMATS = ("csv", "expedition", "orc-json", "orc-data")
WRITE_FORMATS = ("csv", "opencpn", "qtvlm", "orc-csv", "expedition")
# Names the reader also takes for the grid: every dialect is read by the same grammar.
_GRID_ALIASES = ("csv", "grid", "opencpn", "qtvlm", "orc-csv", "pol")
_OPTIONAL = ("beat_angle_deg", "beat_vmg_kn", "run_angle_deg", "run_vmg_kn")
_DEGREE_SIGNS = "°º"  # the degree sign, and the ordinal indicator often typed for it


# --- the table ------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class PolarTable:
    """Boat speed [kn] on a grid of true wind speed [kn] × true wind angle [deg, 0-180].

    ``bsp_kn[i, j]`` is the speed at ``twa_deg[i]`` and ``tws_kn[j]`` (rows TWA, columns TWS, as in
    the files); NaN marks a blank cell. The optional per-TWS arrays hold the optimum upwind and
    downwind points (``beat_angle_deg``/``beat_vmg_kn``, ``run_angle_deg``/``run_vmg_kn``) as ORC
    certificates publish them. Arrays are copied and made read-only.
    """

    tws_kn: np.ndarray
    twa_deg: np.ndarray
    bsp_kn: np.ndarray
    beat_angle_deg: np.ndarray | None = None
    beat_vmg_kn: np.ndarray | None = None
    run_angle_deg: np.ndarray | None = None
    run_vmg_kn: np.ndarray | None = None
    name: str = ""
    source: str = field(default="")

    def __post_init__(self) -> None:
        tws = _frozen_array(self.tws_kn, "tws_kn", ndim=1)
        twa = _frozen_array(self.twa_deg, "twa_deg", ndim=1)
        bsp = _frozen_array(self.bsp_kn, "bsp_kn", ndim=2)
        if tws.size == 0 or twa.size == 0:
            raise ConfigError(
                f"polar {self.name!r}: empty axis (tws_kn {tws.size}, twa_deg {twa.size} values)"
            )
        if not np.all(np.isfinite(tws)) or np.any(tws < 0) or np.any(tws > SPEED_MAX_KN) or np.any(np.diff(tws) <= 0):
            raise ConfigError(
                f"polar {self.name!r}: tws_kn = {tws.tolist()[:20]}: expected knots, finite, within "
                f"0-{SPEED_MAX_KN:g}, increasing"
            )
        if not np.all(np.isfinite(twa)) or np.any(twa < 0) or np.any(twa > 180) or np.any(np.diff(twa) <= 0):
            raise ConfigError(
                f"polar {self.name!r}: twa_deg = {twa.tolist()}: expected finite, within 0-180, increasing"
            )
        if bsp.shape != (twa.size, tws.size):
            raise ConfigError(
                f"polar {self.name!r}: bsp_kn has shape {bsp.shape}: expected (n_twa, n_tws) = "
                f"({twa.size}, {tws.size})"
            )
        finite = bsp[np.isfinite(bsp)]
        if np.any(np.isinf(bsp)) or np.any(finite < 0):
            raise ConfigError(
                f"polar {self.name!r}: bsp_kn holds negative or infinite speeds: expected >= 0 or NaN"
            )
        if np.any(finite > SPEED_MAX_KN):
            raise ConfigError(
                f"polar {self.name!r}: boat speeds up to {finite.max():g} kn: expected knots, at most "
                f"{SPEED_MAX_KN:g} (a time allowance in s/NM read as a speed?)"
            )
        object.__setattr__(self, "tws_kn", tws)
        object.__setattr__(self, "twa_deg", twa)
        object.__setattr__(self, "bsp_kn", bsp)
        for key in _OPTIONAL:
            value = getattr(self, key)
            if value is None:
                continue
            arr = _frozen_array(value, key, ndim=1)
            if arr.shape != tws.shape:
                raise ConfigError(
                    f"polar {self.name!r}: {key} has {arr.size} values: expected one per TWS ({tws.size})"
                )
            object.__setattr__(self, key, arr)

    @property
    def shape(self) -> tuple[int, int]:
        """(n_twa, n_tws)."""
        return self.bsp_kn.shape

    def bsp_kn_at(self, tws_kn, twa_deg) -> np.ndarray:
        """Boat speed [kn] by bilinear interpolation; port mirrors starboard (``abs(twa)``).

        NaN outside the grid and wherever a cell with non-zero weight is blank: no extrapolation.
        """
        tws_q, twa_q = np.broadcast_arrays(np.asarray(tws_kn, float), np.abs(np.asarray(twa_deg, float)))
        return bilinear(self.twa_deg, self.tws_kn, self.bsp_kn, twa_q, tws_q)

    def to_dataarray(self) -> xr.DataArray:
        """The table as an ``xarray.DataArray`` named ``bsp`` with dims ``("tws", "twa")``.

        Coordinates and values carry CF units (``knot``, ``degree``); the optional beat/run arrays
        become coordinates along ``tws``; ``source`` and ``polar_name`` are attributes.
        """
        coords: dict[str, tuple] = {
            "tws": ("tws", self.tws_kn, {"units": "knot", "long_name": "true wind speed"}),
            "twa": ("twa", self.twa_deg, {"units": "degree", "long_name": "true wind angle"}),
        }
        labels = {
            "beat_angle_deg": ("beat_angle", "degree", "true wind angle of the best upwind VMG"),
            "beat_vmg_kn": ("beat_vmg", "knot", "best upwind velocity made good"),
            "run_angle_deg": ("run_angle", "degree", "true wind angle of the best downwind VMG"),
            "run_vmg_kn": ("run_vmg", "knot", "best downwind velocity made good"),
        }
        for key, (coord, units, long_name) in labels.items():
            value = getattr(self, key)
            if value is not None:
                coords[coord] = ("tws", value, {"units": units, "long_name": long_name})
        import xarray as xr

        return xr.DataArray(
            self.bsp_kn.T.copy(),
            dims=("tws", "twa"),
            coords=coords,
            name="bsp",
            attrs={
                "units": "knot",
                "long_name": "boat speed through water",
                "source": self.source,
                "polar_name": self.name,
            },
        )

    @classmethod
    def from_dataarray(cls, da: xr.DataArray) -> PolarTable:
        """Build a table from a DataArray with dims ``tws`` and ``twa`` (either order).

        Units are read from the attributes: ``knot`` (or ``m s-1``) for speeds, ``degree`` (or
        ``radian``) for angles; missing units mean knots and degrees.
        """
        if set(da.dims) != {"tws", "twa"}:
            raise ConfigError(f"polar DataArray dims = {da.dims}: expected ('tws', 'twa')")
        da = da.transpose("twa", "tws")
        kw = {}
        for key, coord in (
            ("beat_angle_deg", "beat_angle"),
            ("beat_vmg_kn", "beat_vmg"),
            ("run_angle_deg", "run_angle"),
            ("run_vmg_kn", "run_vmg"),
        ):
            if coord in da.coords:
                c = da.coords[coord]
                kw[key] = _to_edge_units(c.values, c.attrs.get("units"), coord)
        return cls(
            tws_kn=_to_edge_units(da["tws"].values, da["tws"].attrs.get("units"), "tws"),
            twa_deg=_to_edge_units(da["twa"].values, da["twa"].attrs.get("units", "degree"), "twa"),
            bsp_kn=_to_edge_units(da.values, da.attrs.get("units"), "bsp"),
            name=str(da.attrs.get("polar_name", "")),
            source=str(da.attrs.get("source", "")),
            **kw,
        )


def _frozen_array(value, name: str, ndim: int) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"polar {name} = {value!r}: expected numbers") from None
    if arr.ndim != ndim:
        raise ConfigError(f"polar {name} has {arr.ndim} dimensions: expected {ndim}")
    arr.setflags(write=False)
    return arr


def _to_edge_units(values, units, what: str) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    u = (units or "").strip().lower()
    if u in ("", "knot", "knots", "kn", "kt", "kts", "degree", "degrees", "deg"):
        return values
    if u in ("m s-1", "m/s", "m s**-1"):
        return values * 3600.0 / 1852.0
    if u in ("radian", "radians", "rad"):
        return np.degrees(values)
    raise ConfigError(f"polar DataArray {what} units = {units!r}: expected knot, m s-1, degree or radian")


def bilinear(x_axis, y_axis, grid, xq, yq) -> np.ndarray:
    """Bilinear interpolation of ``grid[i, j]`` (over ``x_axis[i]``, ``y_axis[j]``) at (xq, yq).

    NaN outside the axes' range and where a corner with non-zero weight is NaN (a query exactly on
    a grid line ignores the blank cells beyond it). Axes must be increasing.
    """
    x_axis = np.asarray(x_axis, float)
    y_axis = np.asarray(y_axis, float)
    grid = np.asarray(grid, float)
    xq, yq = np.broadcast_arrays(np.asarray(xq, float), np.asarray(yq, float))
    i0, i1, wx, okx = _bracket(x_axis, xq)
    j0, j1, wy, oky = _bracket(y_axis, yq)
    out = np.zeros(xq.shape)
    for ii, jj, w in (
        (i0, j0, (1 - wx) * (1 - wy)),
        (i0, j1, (1 - wx) * wy),
        (i1, j0, wx * (1 - wy)),
        (i1, j1, wx * wy),
    ):
        v = grid[ii, jj]
        out += np.where(w == 0.0, 0.0, w * v)
    out[~(okx & oky)] = np.nan
    return out


def _bracket(axis: np.ndarray, q: np.ndarray):
    """Indices (i0, i1) around q, the weight of i1, and whether q is inside the axis."""
    n = axis.size
    inside = (q >= axis[0]) & (q <= axis[-1])
    if n == 1:
        zeros = np.zeros(q.shape, dtype=int)
        return zeros, zeros, np.zeros(q.shape), inside
    i1 = np.clip(np.searchsorted(axis, np.where(np.isfinite(q), q, axis[0]), side="right"), 1, n - 1)
    i0 = i1 - 1
    w = (q - axis[i0]) / (axis[i1] - axis[i0])
    w = np.where(inside, np.clip(w, 0.0, 1.0), 0.0)
    return i0, i1, w, inside


# --- errors and text ------------------------------------------------------------------------


def _where(path, line: int | None = None, column: int | None = None) -> str:
    out = str(path)
    if line is not None:
        out += f": line {line}"
        if column is not None:
            out += f", column {column}"
    return out


def _fail(path, line: int | None, column: int | None, problem: str) -> ConfigError:
    return ConfigError(f"{_where(path, line, column)}: {problem}")


def _read_text(path: Path) -> str:
    # old Windows tools write ° as 0xB0: a file that is not UTF-8 is read as cp1252
    return read_text(path, "polar file", fallback="cp1252")


def _content_lines(text: str):
    """(line number, stripped text) of every line that is not blank or a ``#``/``!`` comment."""
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip().lstrip("\ufeff").strip()
        if not line or line[0] in "#!":
            continue
        yield n, line


def _number(
    cell: str, path, line: int, column: int, what: str, *, blank_ok: bool, decimal_comma: bool
) -> float:
    s = cell.strip().rstrip(_DEGREE_SIGNS).strip()
    if s == "":
        if blank_ok:
            return math.nan
        raise _fail(path, line, column, f"{what} is blank: expected a number")
    if decimal_comma and re.fullmatch(r"[-+]?\d*,\d+", s):
        s = s.replace(",", ".")
    try:
        value = float(s)
    except ValueError:
        raise _fail(path, line, column, f"{what} = {cell.strip()!r} is not a number") from None
    if math.isnan(value):
        if blank_ok:
            return math.nan
        raise _fail(path, line, column, f"{what} = {cell.strip()!r}: expected a number")
    if math.isinf(value):
        raise _fail(path, line, column, f"{what} = {cell.strip()!r}: expected a finite number")
    return value


def _fmt(value: float, spec: str, blank: str = "") -> str:
    if not math.isfinite(value):
        return blank
    text = format(value, spec)
    return "0" if text in ("-0", "-0.0") else text


# --- the TWA\TWS grid -----------------------------------------------------------------------


def _header_token(line: str) -> str:
    return re.split(r"[;,\t ]+", line.strip(), maxsplit=1)[0].lower()


def _sniff_delimiter(header: str) -> str | None:
    """The delimiter of the header line: ``;``, TAB or ``,``; None means runs of spaces."""
    for delim in (";", "\t", ","):
        if delim in header:
            return delim
    return None


def _split(line: str, delim: str | None) -> list[str]:
    if delim is None:
        return line.split()
    return [c.strip() for c in line.split(delim)]


def parse_grid(text: str, path="<text>", *, keep_zero_row: bool = False, name: str = "") -> PolarTable:
    """Parse the ``TWA\\TWS`` grid grammar (any dialect) from text; ``path`` names it in errors."""
    lines = list(_content_lines(text))
    description = ""
    header_at = None
    for k, (_, line) in enumerate(lines[:2]):
        if _header_token(line) in GRID_HEADER_TOKENS:
            header_at = k
            break
    if header_at is None:
        first = lines[0][0] if lines else None
        raise _fail(
            path, first, None, "no header line: expected a first cell TWA\\TWS, TWA/TWS, twa/tws or twa"
        )
    if header_at == 1:
        description = lines[0][1]
    header_no, header = lines[header_at]
    delim = _sniff_delimiter(header)
    decimal_comma = delim != ","
    cells = _split(header, delim)
    if len(cells) > 2 and cells[-1] == "":
        cells = cells[:-1]
    if len(cells) < 2:
        raise _fail(path, header_no, None, "the header has no TWS columns")
    tws = []
    for c, cell in enumerate(cells[1:], start=2):
        v = _number(cell, path, header_no, c, "TWS", blank_ok=False, decimal_comma=decimal_comma)
        if v < 0:
            raise _fail(path, header_no, c, f"TWS = {cell} kn: expected >= 0")
        if tws and v <= tws[-1]:
            raise _fail(path, header_no, c, f"TWS = {cell} kn after {tws[-1]:g}: expected increasing")
        tws.append(v)
    n = len(tws)
    twa: list[float] = []
    rows: list[list[float]] = []
    for line_no, line in lines[header_at + 1 :]:
        cells = _split(line, delim)
        if len(cells) == n + 2 and cells[-1] == "":
            cells = cells[:-1]
        if len(cells) != n + 1:
            raise _fail(
                path,
                line_no,
                None,
                f"{len(cells)} cells: expected {n + 1} (TWA and {n} TWS columns, ragged row)",
            )
        angle = _number(cells[0], path, line_no, 1, "TWA", blank_ok=False, decimal_comma=decimal_comma)
        if not 0.0 <= angle <= 180.0:
            raise _fail(path, line_no, 1, f"TWA = {cells[0]}°: expected within 0-180°")
        if twa and angle <= twa[-1]:
            raise _fail(path, line_no, 1, f"TWA = {cells[0]}° after {twa[-1]:g}°: expected increasing")
        row = []
        for c, cell in enumerate(cells[1:], start=2):
            what = f"BSP at TWS {tws[c - 2]:g} kn"
            v = _number(cell, path, line_no, c, what, blank_ok=True, decimal_comma=decimal_comma)
            if v < 0:
                raise _fail(path, line_no, c, f"{what} = {cell}: expected >= 0")
            row.append(v)
        if not twa and not keep_zero_row and angle == 0.0 and all(v == 0.0 or math.isnan(v) for v in row):
            continue  # the ORC-CSV row of zeros (qtVlm and OpenCPN add a TWA 0 row themselves)
        twa.append(angle)
        rows.append(row)
    if not rows:
        raise _fail(path, header_no, None, "no TWA rows after the header")
    return PolarTable(
        tws_kn=np.array(tws),
        twa_deg=np.array(twa),
        bsp_kn=np.array(rows),
        name=name or description,
        source=str(path),
    )


def format_grid(table: PolarTable, dialect: str = "csv") -> str:
    """The table as grid text in one of the dialects ``csv``, ``opencpn``, ``qtvlm``, ``orc-csv``."""
    if dialect == "csv":
        corner, spec, blank, zero_row = "TWA\\TWS", ".6g", "", False
    elif dialect == "opencpn":
        corner, spec, blank, zero_row = "twa/tws", ".5g", "", False
    elif dialect == "qtvlm":
        corner, spec, blank, zero_row = "TWA\\TWS", ".6g", "0", False
    elif dialect == "orc-csv":
        corner, spec, blank, zero_row = "twa/tws", ".6g", "", True
    else:
        raise ConfigError(f"grid dialect = {dialect!r}: expected one of csv, opencpn, qtvlm, orc-csv")
    lines = [";".join([corner] + [_fmt(v, spec) for v in table.tws_kn])]
    if zero_row and table.twa_deg[0] != 0.0:
        lines.append(";".join(["0"] * (table.tws_kn.size + 1)))
    for i, angle in enumerate(table.twa_deg):
        lines.append(";".join([_fmt(angle, spec)] + [_fmt(v, spec, blank) for v in table.bsp_kn[i]]))
    return "\n".join(lines) + "\n"


# --- Expedition -----------------------------------------------------------------------------


def parse_expedition(text: str, path="<text>", *, name: str = "") -> PolarTable:
    """Parse an Expedition polar: rows ``TWS TWA1 BSP1 TWA2 BSP2 ...``; the TWA axis is the union."""
    tws: list[float] = []
    pairs: list[dict[float, float]] = []
    for line_no, line in _content_lines(text):
        cells = [c for c in re.split(r"[\t ;,]+", line) if c != ""]
        values = [
            _number(
                c,
                path,
                line_no,
                k,
                "TWS" if k == 1 else ("TWA" if k % 2 == 0 else "BSP"),
                blank_ok=False,
                decimal_comma=False,
            )
            for k, c in enumerate(cells, start=1)
        ]
        if len(values) % 2 != 1:
            raise _fail(
                path,
                line_no,
                None,
                f"{len(values) - 1} values after TWS: expected TWA/BSP pairs (ragged row)",
            )
        speed = values[0]
        if speed < 0:
            raise _fail(path, line_no, 1, f"TWS = {cells[0]} kn: expected >= 0")
        if tws and speed <= tws[-1]:
            raise _fail(path, line_no, 1, f"TWS = {cells[0]} kn after {tws[-1]:g}: expected increasing")
        row: dict[float, float] = {}
        last = -math.inf
        for k in range(1, len(values), 2):
            angle, bsp = values[k], values[k + 1]
            if not 0.0 <= angle <= 180.0:
                raise _fail(path, line_no, k + 1, f"TWA = {cells[k]}°: expected within 0-180°")
            if angle <= last:
                raise _fail(path, line_no, k + 1, f"TWA = {cells[k]}° after {last:g}°: expected increasing")
            if bsp < 0:
                raise _fail(path, line_no, k + 2, f"BSP = {cells[k + 1]} kn: expected >= 0")
            row[angle] = bsp
            last = angle
        tws.append(speed)
        pairs.append(row)
    if not tws:
        raise _fail(path, None, None, "no TWS rows: expected lines 'TWS TWA1 BSP1 TWA2 BSP2 ...'")
    twa = sorted(set().union(*pairs))
    if not twa:
        raise _fail(path, None, None, "no TWA/BSP pairs in any row")
    bsp = np.full((len(twa), len(tws)), np.nan)
    index = {a: i for i, a in enumerate(twa)}
    for j, row in enumerate(pairs):
        for angle, v in row.items():
            bsp[index[angle], j] = v
    return PolarTable(tws_kn=np.array(tws), twa_deg=np.array(twa), bsp_kn=bsp, name=name, source=str(path))


def format_expedition(table: PolarTable) -> str:
    """The table as an Expedition polar (TAB-separated; blank cells are left out of their row)."""
    lines = [f"!Expedition polar - {table.name or 'layline'}", "!TWS\tTWA\tBSP\tTWA\tBSP ... (kn, deg)"]
    for j, speed in enumerate(table.tws_kn):
        cells = [_fmt(speed, ".6g")]
        for i, angle in enumerate(table.twa_deg):
            v = table.bsp_kn[i, j]
            if math.isfinite(v):
                cells += [_fmt(angle, ".6g"), _fmt(v, ".6g")]
        lines.append("\t".join(cells))
    return "\n".join(lines) + "\n"


# --- ORC JSON -------------------------------------------------------------------------------

_ORC_TWS_KEYS = ("WindSpeeds", "WindSpeed", "windSpeeds", "TWS", "tws")
# the two certificate forms, as every error about a certificate names them
ORC_FORMS = ("an ORC certificate JSON (ORC data service: Allowances with WindSpeeds and R52 ... R150, or rms: [...]) "
             "or a jieter/orc-data JSON (vpp: {angles, speeds, '52': [...], ...})")


def _json_numbers(value, path, key: str, n: int | None, *, allowance: bool) -> np.ndarray:
    """A JSON array of numbers (null -> NaN); allowances [s/NM] become speeds 3600/TA [kn]."""
    if not isinstance(value, list):
        raise _fail(path, None, None, f"{key} = {value!r}: expected an array of numbers")
    if n is not None and len(value) != n:
        raise _fail(path, None, None, f"{key} has {len(value)} values: expected {n} (one per wind speed)")
    out = np.empty(len(value))
    for k, v in enumerate(value):
        if v is None or v == "":
            out[k] = np.nan
            continue
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise _fail(path, None, None, f"{key}[{k}] = {v!r}: expected a number") from None
        if not math.isfinite(x):
            raise _fail(path, None, None, f"{key}[{k}] = {v!r}: expected a finite number")
        if allowance:
            if x < 0:
                raise _fail(path, None, None, f"{key}[{k}] = {v!r} s/NM: expected a positive time allowance")
            x = 3600.0 / x if x > 0 else np.nan  # 0 marks a missing allowance
        out[k] = x
    return out


def _load_json(path: Path):
    text = _read_text(path)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise _fail(path, exc.lineno, exc.colno, f"not valid JSON ({exc.msg})") from None
    except RecursionError:
        raise _fail(path, None, None, "JSON nested too deep: expected a polar or certificate file") from None


def _certificate_label(cert: dict) -> str:
    return " ".join(str(cert.get(k) or "").strip() for k in ("SailNo", "YachtName")).strip()


def _select_certificate(data, path, boat: str | None) -> dict:
    if isinstance(data, dict) and "Allowances" in data:
        return data
    certs = data.get("rms") if isinstance(data, dict) else data
    if not isinstance(certs, list) or not all(isinstance(c, dict) for c in certs):
        raise _fail(path, None, None, f"no ORC certificate: expected {ORC_FORMS}")
    if boat is not None:
        want = re.sub(r"[\s\-/]", "", boat).lower()
        found = [
            c
            for c in certs
            if re.sub(r"[\s\-/]", "", str(c.get("SailNo") or "")).lower() == want
            or str(c.get("YachtName") or "").strip().lower() == boat.strip().lower()
        ]
        if not found:
            raise _fail(
                path, None, None, f"boat = {boat!r}: no certificate with that sail number or yacht name"
            )
        certs = found[:1]
    if len(certs) != 1:
        names = ", ".join(_certificate_label(c) for c in certs[:3])
        raise _fail(
            path, None, None, f"{len(certs)} certificates ({names}, ...): choose one by sail number or name"
        )
    return certs[0]


def parse_orc_certificate(data, path="<json>", *, boat: str | None = None) -> PolarTable:
    """An ORC certificate (decoded JSON) as a table; the TWS axis comes from ``Allowances``."""
    cert = _select_certificate(data, path, boat)
    allowances = cert.get("Allowances")
    if not isinstance(allowances, dict):
        raise _fail(path, None, None, "Allowances: expected an object with WindSpeeds and R52 ... R150")
    key = next((k for k in _ORC_TWS_KEYS if k in allowances), None)
    if key is None:
        raise _fail(path, None, None, "Allowances has no wind speed axis: expected WindSpeeds")
    tws = _json_numbers(allowances[key], path, f"Allowances.{key}", None, allowance=False)
    angle_keys = sorted(
        ((float(m.group(1)), k) for k in allowances if (m := re.fullmatch(r"R(\d+(?:\.\d+)?)", k))),
        key=lambda p: p[0],
    )
    if not angle_keys:
        raise _fail(path, None, None, "Allowances has no R<angle> arrays: expected R52 ... R150")
    n = tws.size
    bsp = np.array(
        [_json_numbers(allowances[k], path, f"Allowances.{k}", n, allowance=True) for _, k in angle_keys]
    )
    for angle, k in angle_keys:
        if angle > 180:
            raise _fail(path, None, None, f"Allowances.{k}: TWA {angle:g}°: expected within 0-180°")
    extra = {}
    for field_name, k, is_allowance in (
        ("beat_angle_deg", "BeatAngle", False),
        ("beat_vmg_kn", "Beat", True),
        ("run_angle_deg", "GybeAngle", False),
        ("run_vmg_kn", "Run", True),
    ):
        if k in allowances:
            extra[field_name] = _json_numbers(
                allowances[k], path, f"Allowances.{k}", n, allowance=is_allowance
            )
    try:
        return PolarTable(
            tws_kn=tws,
            twa_deg=np.array([a for a, _ in angle_keys]),
            bsp_kn=bsp,
            name=_certificate_label(cert),
            source=str(path),
            **extra,
        )
    except ConfigError as exc:
        raise _fail(path, None, None, str(exc)) from None


def parse_orc_data(data, path="<json>") -> PolarTable:
    """A jieter/orc-data per-boat JSON (decoded) as a table: ``vpp`` speeds are already knots."""
    vpp = data.get("vpp") if isinstance(data, dict) else None
    if not isinstance(vpp, dict):
        raise _fail(path, None, None, f"no vpp object: expected {ORC_FORMS}")
    for k in ("angles", "speeds"):
        if k not in vpp:
            raise _fail(path, None, None, f"vpp has no {k!r}")
    tws = _json_numbers(vpp["speeds"], path, "vpp.speeds", None, allowance=False)
    twa = _json_numbers(vpp["angles"], path, "vpp.angles", None, allowance=False)
    rows = []
    for angle in twa:
        k = f"{angle:g}"
        if k not in vpp:
            raise _fail(
                path, None, None, f"vpp has no {k!r} array for the angle {angle:g}° listed in vpp.angles"
            )
        rows.append(_json_numbers(vpp[k], path, f"vpp.{k}", tws.size, allowance=False))
    extra = {
        f: _json_numbers(vpp[k], path, f"vpp.{k}", tws.size, allowance=False)
        for f, k in (
            ("beat_angle_deg", "beat_angle"),
            ("beat_vmg_kn", "beat_vmg"),
            ("run_angle_deg", "run_angle"),
            ("run_vmg_kn", "run_vmg"),
        )
        if k in vpp
    }
    label = " ".join(str(data.get(k) or "").strip() for k in ("sailnumber", "name")).strip()
    try:
        return PolarTable(
            tws_kn=tws, twa_deg=twa, bsp_kn=np.array(rows), name=label, source=str(path), **extra
        )
    except ConfigError as exc:
        raise _fail(path, None, None, str(exc)) from None


# --- entry points ---------------------------------------------------------------------------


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


# --- comparison -----------------------------------------------------------------------------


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
