"""Yacht files written by layline: a yacht description (the dict ``yacht.params`` validates) as TOML text.

The writer knows the shape of a yacht description: top-level scalars, the ``estimated`` list (names, or
inline tables with the field and its rule, one a line), the tables ``[hull]``, ``[keel]``, ``[rudder]``,
``[rig]``, ``[stability]``, ``[mass]``, ``[crew]``, ``[fit]``, and ``[[kites]]``. Values are strings,
booleans, integers, floats (``repr``, which round-trips) and lists of them; ``None`` is left out. The
file is written to a temporary file beside the target and renamed (``layline.files``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from layline.errors import ConfigError
from layline.files import write_text

_ORDER = ("hull", "keel", "rudder", "rig", "stability", "mass", "crew", "fit")


def _scalar(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ConfigError(f"yacht file value {v!r}: expected a finite number")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_scalar(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_scalar(x)}" for k, x in v.items() if x is not None) + " }"
    raise ConfigError(f"yacht file value {v!r}: expected a string, number, boolean or list")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def _table_lines(d: dict) -> list[str]:
    lines = []
    for k, v in d.items():
        if v is None:
            continue
        if isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            lines.append(f"{_key(k)} = [")
            lines += [f"    {_scalar(x)}," for x in v]
            lines.append("]")
        else:
            lines.append(f"{_key(k)} = {_scalar(v)}")
    return lines


def yacht_to_toml(data: dict, header: str = "") -> str:
    """The TOML text of a yacht description; ``header`` becomes leading comment lines."""
    lines = [f"# {h}" if h else "#" for h in header.splitlines()] if header else []
    top = {k: v for k, v in data.items() if k not in _ORDER and k != "kites" and not isinstance(v, dict)}
    lines += _table_lines(top)
    for name in _ORDER:
        if data.get(name) is not None:
            lines += ["", f"[{name}]"] + _table_lines(data[name])
    for k in data.get("kites") or []:
        lines += ["", "[[kites]]"] + _table_lines(k)
    unknown = [k for k, v in data.items() if isinstance(v, dict) and k not in _ORDER]
    if unknown:
        raise ConfigError(f"yacht file tables {unknown}: expected only {', '.join(_ORDER)} and kites")
    return "\n".join(lines) + "\n"


def write_yacht(data: dict, path: str | Path, header: str = "") -> Path:
    """Write a yacht description as a TOML yacht file (temporary file + rename)."""
    return write_text(path, yacht_to_toml(data, header), "the yacht file")
