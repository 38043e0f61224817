"""The text polar files: the TWA\\TWS grid in all its dialects and the Expedition polar, read and written;
and the reading helpers every polar reader shares (one-line errors naming the file, line and column).

The formats are described in ``layline.io.polars`` (``reference/formats-and-conventions.md`` §1.1).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from layline.errors import ConfigError
from layline.inputs import read_text
from layline.io.polar_table import PolarTable

GRID_HEADER_TOKENS = ("twa\\tws", "twa/tws", "twa")
_DEGREE_SIGNS = "°º"  # the degree sign, and the ordinal indicator often typed for it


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
