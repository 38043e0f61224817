"""ORC certificates as files: their measured particulars and their polar, in both JSON forms layline reads.

Two forms (``reference/formats-and-conventions.md`` §1.1):

``orc-json``  the ORC data service's certificate JSON (one certificate, or ``{"rms": [...]}`` with several:
              pick one with ``boat``): ``LOA``, ``MB``, ``Draft``, ``Dspl_Measurement``, ``Dspl_Sailing``,
              ``CrewWT``, ``WSS``, ``IMSL``, ``Area_Main``, ``Area_Jib``, ``Area_Sym``, ``Area_Asym``
              (metres, square metres, kilograms) and ``Allowances`` (time allowances, s/NM).
``orc-data``  the jieter/orc-data per-boat JSON: ``boat.sizes`` (``loa``, ``beam``, ``draft``,
              ``displacement``, ``genoa``, ``main``, ``spinnaker``, ``spinnaker_asym``, ``crew``,
              ``wetted_surface``) and ``vpp`` (speeds already in knots).

``read_certificate`` returns the particulars as a ``yacht.estimate.Certificate`` (SI) and the polar as a
``PolarTable`` (knots, degrees); ``certificate_polar`` turns the table into the SI arrays the fit takes,
after checking that the polar is complete. A bad certificate — a missing field, a value in the wrong units,
a polar with holes, a NaN — is one ``ConfigError`` line naming the file, the field, its value and what was
expected (the CLI exits with code 2).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from layline.errors import ConfigError
from layline.fit import CertificatePolar
from layline.io.polar_json import ORC_FORMS, _load_json, _select_certificate, parse_orc_certificate, parse_orc_data
from layline.io.polar_table import PolarTable
from layline.io.polars import detect_format
from layline.units import DEG, KNOT
from layline.yacht.estimate import Certificate

FORMS = ORC_FORMS

# plausible ranges of the particulars in the certificate's own units: a value outside is most likely in
# other units (feet, tonnes, square feet) or a typing slip, and is rejected with the field named
_RANGES = {
    "loa": (3.0, 40.0, "m", "a length over all in metres (not feet)"),
    "beam": (1.0, 12.0, "m", "a maximum beam in metres"),
    "draft": (0.3, 7.0, "m", "a draft in metres"),
    "displacement": (200.0, 150000.0, "kg", "a displacement in kilograms (not tonnes)"),
    "sailing_displacement": (200.0, 150000.0, "kg", "a displacement in kilograms (not tonnes)"),
    "crew_mass": (0.0, 5000.0, "kg", "a crew weight in kilograms"),
    "wetted_surface": (1.0, 400.0, "m2", "a wetted surface in square metres"),
    "imsl": (2.0, 40.0, "m", "a sailing length in metres"),
    "main_area": (1.0, 1500.0, "m2", "a mainsail area in square metres"),
    "jib_area": (1.0, 1500.0, "m2", "a headsail area in square metres"),
    "sym_spinnaker_area": (0.0, 4000.0, "m2", "a spinnaker area in square metres (0 for none)"),
    "asym_spinnaker_area": (0.0, 4000.0, "m2", "a spinnaker area in square metres (0 for none)"),
}

# the fields of each form: Certificate attribute -> (key, required)
_ORC_JSON = {
    "loa": ("LOA", True),
    "beam": ("MB", True),
    "draft": ("Draft", True),
    "displacement": ("Dspl_Measurement", True),
    "sailing_displacement": ("Dspl_Sailing", False),
    "crew_mass": ("CrewWT", True),
    "wetted_surface": ("WSS", False),
    "imsl": ("IMSL", False),
    "main_area": ("Area_Main", True),
    "jib_area": ("Area_Jib", True),
    "sym_spinnaker_area": ("Area_Sym", False),
    "asym_spinnaker_area": ("Area_Asym", False),
}
_ORC_DATA = {
    "loa": ("loa", True),
    "beam": ("beam", True),
    "draft": ("draft", True),
    "displacement": ("displacement", True),
    "crew_mass": ("crew", True),
    "wetted_surface": ("wetted_surface", False),
    "main_area": ("main", True),
    "jib_area": ("genoa", True),
    "sym_spinnaker_area": ("spinnaker", False),
    "asym_spinnaker_area": ("spinnaker_asym", False),
}


def _fail(path, problem: str) -> ConfigError:
    return ConfigError(f"{path}: {problem}")


def _value(src: dict, key: str, where: str, path, attr: str, required: bool) -> float | None:
    v = src.get(key)
    if v is None or v == "":
        if required:
            raise _fail(path, f"{where}{key} is missing: expected {_RANGES[attr][3]}")
        return None
    if isinstance(v, bool):
        raise _fail(path, f"{where}{key} = {v!r}: expected a number")
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise _fail(path, f"{where}{key} = {v!r}: expected a number") from None
    if not math.isfinite(x):
        raise _fail(path, f"{where}{key} = {v!r}: expected a finite number")
    lo, hi, unit, what = _RANGES[attr]
    if not lo <= x <= hi:
        raise _fail(path, f"{where}{key} = {v!r}: expected {what}, {lo:g}-{hi:g} {unit}")
    if x == 0.0 and lo == 0.0 and required:
        raise _fail(path, f"{where}{key} = {v!r}: expected {what}")
    return x


def _particulars(src: dict, fields: dict, where: str, path) -> dict:
    out = {}
    for attr, (key, required) in fields.items():
        out[attr] = _value(src, key, where, path, attr, required)
    for k in ("sym_spinnaker_area", "asym_spinnaker_area"):
        out[k] = out.get(k) or 0.0
    if out["beam"] >= out["loa"]:
        raise _fail(path, f"{where}{fields['beam'][0]} = {out['beam']:g} m: expected less than the length over "
                          f"all {out['loa']:g} m")
    if out.get("imsl") is not None and out["imsl"] > out["loa"]:
        out["imsl"] = None  # a sailing length beyond the hull's length is no waterline estimate
    return out


def _year(v) -> int | None:
    try:
        y = int(str(v).strip()[:4])
    except (TypeError, ValueError):
        return None
    return y if 1800 <= y <= 2200 else None


def _text(v) -> str:
    return str(v or "").strip()


def read_certificate(path: str | Path, boat: str | None = None) -> tuple[Certificate, PolarTable]:
    """The particulars and the polar of an ORC certificate file (either JSON form)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"certificate = {str(path)!r}: no such file; expected {FORMS}")
    fmt = detect_format(path)
    if fmt not in ("orc-json", "orc-data"):
        raise _fail(path, f"not an ORC certificate ({fmt} polar): expected {FORMS}")
    data = _load_json(path)
    if fmt == "orc-data":
        boat_t = data.get("boat") if isinstance(data, dict) else None
        sizes = boat_t.get("sizes") if isinstance(boat_t, dict) else None
        if not isinstance(sizes, dict):
            raise _fail(path, "boat.sizes is missing: expected the particulars (loa, beam, draft, displacement, ...)")
        vals = _particulars(sizes, _ORC_DATA, "boat.sizes.", path)
        si = boat_t.get("stability_index")
        cert = Certificate(
            name=_text(data.get("name")), sail_number=_text(data.get("sailnumber")),
            yacht_class=_text(boat_t.get("type")), designer=_text(boat_t.get("designer")),
            year=_year(boat_t.get("year")), stability_index=float(si) if isinstance(si, int | float) and si > 0
            else None, source=str(path), **vals,
        )
        table = parse_orc_data(data, path)
    else:
        rec = _select_certificate(data, path, boat)
        vals = _particulars(rec, _ORC_JSON, "", path)
        if vals["asym_spinnaker_area"] == 0.0 and rec.get("Area_ASym") is not None:
            vals["asym_spinnaker_area"] = _value(rec, "Area_ASym", "", path, "asym_spinnaker_area", False) or 0.0
        si = rec.get("Stability_Index")
        cert = Certificate(
            name=_text(rec.get("YachtName")), sail_number=_text(rec.get("SailNo")), yacht_class=_text(rec.get("Class")),
            designer=_text(rec.get("Designer")), year=_year(rec.get("Age_Year")),
            stability_index=float(si) if isinstance(si, int | float) and si > 0 else None, source=str(path), **vals,
        )
        table = parse_orc_certificate(rec, path)
    return cert, table


def certificate_polar(table: PolarTable, path="<certificate>") -> CertificatePolar:
    """The certificate's polar in SI for the fit; a hole, a NaN, a missing optimum or a speed in the wrong
    units is one ConfigError line naming the field."""
    for i, a in enumerate(table.twa_deg):
        for j, w in enumerate(table.tws_kn):
            v = table.bsp_kn[i, j]
            if not np.isfinite(v) or v <= 0.0:
                raise _fail(path, f"the polar has a hole at TWA {a:g} deg, TWS {w:g} kn (speed {v!r}): expected a "
                                  "boat speed at every angle and wind")
    if np.nanmax(table.bsp_kn) > 60.0:
        raise _fail(path, f"boat speeds up to {np.nanmax(table.bsp_kn):g} kn: expected knots (a time allowance "
                          "in s/NM read as a speed?)")
    if np.any(table.tws_kn <= 0.0) or table.tws_kn.max() > 60.0:
        raise _fail(path, f"wind speeds {table.tws_kn.tolist()}: expected knots, 0-60")
    opt = {}
    for attr, label, unit in (("beat_angle_deg", "beat angle", "deg"), ("beat_vmg_kn", "beat VMG", "kn"),
                              ("run_angle_deg", "run (gybe) angle", "deg"), ("run_vmg_kn", "run VMG", "kn")):
        v = getattr(table, attr)
        if v is None:
            raise _fail(path, f"the polar has no {label}: expected BeatAngle, Beat, GybeAngle and Run "
                              "(beat_angle, beat_vmg, run_angle, run_vmg)")
        for j, x in enumerate(v):
            if not np.isfinite(x) or x <= 0.0:
                raise _fail(path, f"the {label} at TWS {table.tws_kn[j]:g} kn is {x!r}: expected a value in {unit}")
        opt[attr] = np.asarray(v, dtype=float)
    if np.any(opt["beat_angle_deg"] > 90.0) or np.any(opt["run_angle_deg"] < 90.0) or np.any(
            opt["run_angle_deg"] > 180.0):
        raise _fail(path, f"beat angles {opt['beat_angle_deg'].tolist()} / run angles "
                          f"{opt['run_angle_deg'].tolist()} deg: expected a beat below 90 and a run within 90-180")
    return CertificatePolar(
        tws=np.asarray(table.tws_kn) * KNOT, twa=np.asarray(table.twa_deg) * DEG,
        speed=np.asarray(table.bsp_kn).T * KNOT, beat_twa=opt["beat_angle_deg"] * DEG,
        beat_vmg=opt["beat_vmg_kn"] * KNOT, run_twa=opt["run_angle_deg"] * DEG, run_vmg=opt["run_vmg_kn"] * KNOT,
        label=" ".join(s for s in (table.name, Path(str(path)).name) if s),
    )
