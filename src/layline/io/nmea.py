"""NMEA 0183: one boat's instrument stream (RMC, VHW, HDG, MWV, MWD, XDR) from a Track, with checksums.

Per sample (``reference/formats-and-conventions.md`` §1.2): RMC from the GPS (talker ``GP``), then
VHW, HDG, MWV apparent and true, MWD and XDR roll (talker ``II`` by default), ``*hh`` checksums and
CR LF line ends. Positions and bearings come from :func:`layline.io.tracks.geo_track` (true
bearings); magnetic fields use ``magvar_deg`` (default 0: the simulated world has no magnetic
variation, so magnetic = true). Angles of MWV are 0-359.9° clockwise from the bow.
"""

from __future__ import annotations

import math
from datetime import timedelta
from pathlib import Path

import numpy as np

from layline.errors import ConfigError
from layline.files import write_text
from layline.io.tracks import GeoOrigin, Track, geo_track
from layline.units import KNOT

__all__ = ["nmea_checksum", "nmea_lines", "nmea_sentence", "write_nmea"]


def nmea_checksum(body: str) -> str:
    """The two hex digits of the XOR of every character of ``body`` (between ``$`` and ``*``)."""
    x = 0
    for ch in body.encode("ascii"):
        x ^= ch
    return f"{x:02X}"


def nmea_sentence(body: str) -> str:
    """``$`` + body + ``*hh`` + CR LF."""
    return f"${body}*{nmea_checksum(body)}\r\n"


def _angle(value_deg: float) -> str:
    """An angle in [0, 360) with one decimal, wrapped after rounding (359.96 -> 0.0)."""
    if not math.isfinite(value_deg):
        return ""
    v = round(value_deg % 360.0, 1)
    return f"{0.0 if v >= 360.0 else v:.1f}"


def _ddmm(value_deg: float, width: int, hemis: str) -> tuple[str, str]:
    """Degrees and decimal minutes (``ddmm.mmmmmm`` / ``dddmm.mmmmmm``) and the hemisphere letter."""
    if not math.isfinite(value_deg):
        return "", ""
    a = abs(value_deg)
    deg = int(a)
    minutes = round((a - deg) * 60.0, 6)
    if minutes >= 60.0:
        deg, minutes = deg + 1, 0.0
    return f"{deg:0{width}d}{minutes:09.6f}", hemis[0] if value_deg >= 0 else hemis[1]


def _kn(value_ms: float, spec: str = ".2f") -> str:
    return format(value_ms / KNOT, spec) if math.isfinite(value_ms) else ""


def nmea_lines(
    track: Track,
    origin: GeoOrigin,
    *,
    interval_s: float | None = None,
    magvar_deg: float = 0.0,
    talker: str = "II",
) -> list[str]:
    """The NMEA 0183 stream of one boat: per sample RMC, VHW, HDG, MWV (R), MWV (T), MWD, XDR.

    ``interval_s`` thins the samples to at most one per interval (None: every sample).
    ``magvar_deg`` is the magnetic variation (+ east): magnetic = true - variation. RMC comes from
    the GPS (talker ``GP``); the rest use ``talker``. Missing values give empty fields (and status
    V in RMC and MWV). Angles of MWV are 0-359.9° clockwise from the bow.
    """
    if not isinstance(track, Track):
        raise ConfigError(f"nmea: {type(track).__name__}: expected one Track")
    if len(talker) != 2 or not talker.isalpha() or not talker.isupper():
        raise ConfigError(f"nmea talker = {talker!r}: expected two capital letters, e.g. II")
    if not math.isfinite(magvar_deg):
        raise ConfigError(f"nmea magvar_deg = {magvar_deg!r}: expected a finite number")
    geo = geo_track(track, origin)
    index = np.arange(len(track))
    if interval_s is not None:
        if not interval_s > 0:
            raise ConfigError(f"nmea interval_s = {interval_s!r}: expected > 0 s")
        slot = np.floor((track.t_s - track.t_s[0]) / interval_s + 1e-9)
        index = index[np.r_[True, np.diff(slot) > 0]]
    var_text = f"{abs(magvar_deg):.1f}"
    var_dir = "E" if magvar_deg >= 0 else "W"
    heel_deg = np.degrees(track.heel_rad)
    twa_deg = np.degrees(track.twa_rad)
    awa_deg = np.degrees(track.awa_rad)
    lines = []
    for i in index:
        when = origin.start_utc + timedelta(milliseconds=10 * round(float(track.t_s[i]) * 100.0))
        hms = when.strftime("%H%M%S") + f".{when.microsecond // 10000:02d}"
        lat, ns = _ddmm(geo.lat[i], 2, "NS")
        lon, ew = _ddmm(geo.lon[i], 3, "EW")
        fix = bool(lat and lon)
        cog = _angle(geo.cog_deg[i])
        lines.append(
            nmea_sentence(
                f"GPRMC,{hms},{'A' if fix else 'V'},{lat},{ns},{lon},{ew},{_kn(track.sog_ms[i])},{cog},"
                f"{when:%d%m%y},{var_text},{var_dir},{'A' if fix else 'N'}"
            )
        )
        hdg_t = _angle(geo.heading_deg[i])
        hdg_m = _angle(geo.heading_deg[i] - magvar_deg)
        bsp = track.bsp_ms[i]
        kmh = format(bsp * 3.6, ".2f") if math.isfinite(bsp) else ""
        lines.append(nmea_sentence(f"{talker}VHW,{hdg_t},T,{hdg_m},M,{_kn(bsp)},N,{kmh},K"))
        lines.append(nmea_sentence(f"{talker}HDG,{hdg_m},,,{var_text},{var_dir}"))
        for angle, speed, ref in ((awa_deg[i], track.aws_ms[i], "R"), (twa_deg[i], track.tws_ms[i], "T")):
            a, s = _angle(angle), _kn(speed)
            lines.append(nmea_sentence(f"{talker}MWV,{a},{ref},{s},N,{'A' if a and s else 'V'}"))
        tws = track.tws_ms[i]
        tws_ms = format(tws, ".2f") if math.isfinite(tws) else ""
        twd_t = _angle(geo.twd_deg[i])
        twd_m = _angle(geo.twd_deg[i] - magvar_deg)
        lines.append(nmea_sentence(f"{talker}MWD,{twd_t},T,{twd_m},M,{_kn(tws)},N,{tws_ms},M"))
        heel = f"{heel_deg[i]:.1f}" if math.isfinite(heel_deg[i]) else ""
        lines.append(nmea_sentence(f"{talker}XDR,A,{heel},D,ROLL"))
    return lines


def write_nmea(
    track: Track,
    path: str | Path,
    origin: GeoOrigin,
    *,
    interval_s: float | None = None,
    magvar_deg: float = 0.0,
    talker: str = "II",
) -> Path:
    """Write one boat's NMEA 0183 stream (see ``nmea_lines``); lines end in CR LF."""
    lines = nmea_lines(track, origin, interval_s=interval_s, magvar_deg=magvar_deg, talker=talker)
    return write_text(path, "".join(lines), "the NMEA stream")
