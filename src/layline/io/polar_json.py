"""The JSON polar files (read only): an ORC certificate of the ORC data service, and the jieter/orc-data
per-boat JSON.

The formats are described in ``layline.io.polars`` (``reference/formats-and-conventions.md`` §1.1);
``layline.io.certificates`` reads the particulars of the same files.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np

from layline.errors import ConfigError
from layline.io.polar_table import PolarTable
from layline.io.polar_text import _fail, _read_text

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
