"""Exported tracks: the Track record, the geographic origin, and the GPX, KML and CZML writers.

Inside layline a track lives in the course frame (x east, y north, metres; SI and radians, compass
angles clockwise from north, heel + to starboard, TWA/AWA + on starboard tack). A ``GeoOrigin``
(latitude, longitude, UTC start time) places that frame on the WGS84 ellipsoid through a local
azimuthal-equidistant projection centred on the origin (pyproj). Headings, courses and wind
directions are turned from grid north to true north at each point (the meridian convergence), so
the exported angles are true bearings. Formats (``reference/formats-and-conventions.md`` §1.2):

``gpx``   GPX 1.1, one ``<trk>`` per boat, UTC times with milliseconds; speed [m/s], course,
          heading, heel and wind [deg, m/s] in ``<extensions>`` under ``LAYLINE_GPX_NS``.
``kml``   KML 2.2 with one ``gx:Track`` per boat: ``<when>``, ``<gx:coord>`` (lon lat alt),
          ``<gx:angles>`` (heading tilt roll; roll = heel, + starboard down).
``czml``  CesiumJS CZML: a document packet with the clock, and per boat a sampled
          ``position`` (``cartographicDegrees``) and ``orientation`` (``unitQuaternion``, Earth
          fixed, built from heading and heel through the local ENU frame of each sample).
``nmea``  an NMEA 0183 instrument stream of one boat: :mod:`layline.io.nmea`.
:func:`layline.io.export.write_tracks` writes any of the four.

The CZML orientation is :func:`layline.frames.ecef_attitude_quaternion`: boat body axes (x forward,
y to port, z up the mast, right-handed; the frame CesiumJS itself gives a model oriented along its
velocity; + heel a positive rotation about x, starboard side down) to ECEF.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from functools import cached_property
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np
import pyproj

from layline import __version__
from layline.errors import ConfigError
from layline.files import write_text
from layline.frames import continuous_quaternions, ecef_attitude_quaternion
from layline.units import KNOT

FORMATS = ("gpx", "kml", "czml", "nmea")
LAYLINE_GPX_NS = "urn:layline:gpx:trackpoint:1"
GPX_NS = "http://www.topografix.com/GPX/1/1"
KML_NS = "http://www.opengis.net/kml/2.2"
GX_NS = "http://www.google.com/kml/ext/2.2"

# Track fields after the position, each optional (NaN when not given).
OPTIONAL_FIELDS = (
    "heading_rad",
    "heel_rad",
    "bsp_ms",
    "sog_ms",
    "cog_rad",
    "tws_ms",
    "twd_rad",
    "twa_rad",
    "aws_ms",
    "awa_rad",
)
# One colour per boat, cycled: (red, green, blue).
_PALETTE = ((228, 26, 28), (55, 126, 184), (77, 175, 74), (152, 78, 163), (255, 127, 0), (166, 86, 40))


# --- records --------------------------------------------------------------------------------


@dataclass(frozen=True)
class GeoOrigin:
    """Where and when the course frame sits: its origin's latitude and longitude [deg, WGS84] and
    the UTC time of ``t = 0``. ``start_utc`` may be an ISO 8601 string; it must carry a zone."""

    lat_deg: float
    lon_deg: float
    start_utc: datetime

    def __post_init__(self) -> None:
        lat, lon = float(self.lat_deg), float(self.lon_deg)
        if not (math.isfinite(lat) and -89.0 <= lat <= 89.0):
            raise ConfigError(f"origin lat_deg = {self.lat_deg!r}: expected a latitude within -89..89°")
        if not (math.isfinite(lon) and -180.0 <= lon <= 180.0):
            raise ConfigError(f"origin lon_deg = {self.lon_deg!r}: expected a longitude within -180..180°")
        start = self.start_utc
        if isinstance(start, str):
            try:
                start = datetime.fromisoformat(start.strip())
            except ValueError:
                raise ConfigError(
                    f"origin start_utc = {self.start_utc!r}: expected ISO 8601, e.g. 2026-07-01T12:00:00Z"
                ) from None
        if not isinstance(start, datetime) or start.tzinfo is None or start.utcoffset() is None:
            raise ConfigError(
                f"origin start_utc = {self.start_utc!r}: expected a zone, e.g. 2026-07-01T12:00:00Z"
            )
        object.__setattr__(self, "lat_deg", lat)
        object.__setattr__(self, "lon_deg", lon)
        object.__setattr__(self, "start_utc", start.astimezone(UTC))

    @property
    def proj4(self) -> str:
        """The PROJ string of the course frame: azimuthal equidistant centred on the origin."""
        return (
            f"+proj=aeqd +lat_0={self.lat_deg!r} +lon_0={self.lon_deg!r} +x_0=0 +y_0=0 +ellps=WGS84 +units=m"
        )

    @cached_property
    def _transformer(self) -> pyproj.Transformer:
        return pyproj.Transformer.from_crs("EPSG:4326", pyproj.CRS.from_proj4(self.proj4), always_xy=True)

    def to_geo(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """Course frame (x east, y north) [m] to (latitude, longitude) [deg, WGS84]."""
        lon, lat = self._transformer.transform(
            np.asarray(x_m, float), np.asarray(y_m, float), direction=pyproj.enums.TransformDirection.INVERSE
        )
        return np.asarray(lat), np.asarray(lon)

    def to_course(self, lat_deg, lon_deg) -> tuple[np.ndarray, np.ndarray]:
        """(latitude, longitude) [deg, WGS84] to the course frame (x east, y north) [m]."""
        x, y = self._transformer.transform(np.asarray(lon_deg, float), np.asarray(lat_deg, float))
        return np.asarray(x), np.asarray(y)

    def grid_convergence_rad(self, x_m, y_m) -> np.ndarray:
        """True bearing [rad] of the course frame's +y axis at (x, y): add it to a course-frame
        bearing to get a true bearing. Zero on the origin's meridian."""
        x = np.asarray(x_m, float)
        y = np.asarray(y_m, float)
        lat0, lon0 = self.to_geo(x, y)
        lat1, lon1 = self.to_geo(x, y + 1.0)
        az, _, _ = pyproj.Geod(ellps="WGS84").inv(lon0, lat0, lon1, lat1)
        return np.radians(np.asarray(az))

    def utc(self, t_s: float) -> datetime:
        """The UTC time of race time ``t_s`` [s], rounded to the microsecond."""
        return self.start_utc + timedelta(microseconds=round(float(t_s) * 1e6))


@dataclass(frozen=True, eq=False)
class Track:
    """One boat's recorded track in the course frame (SI, radians): arrays of one length.

    ``t_s`` is seconds since the origin's start time, strictly increasing. Every field after
    ``y_m`` may be omitted (NaN): writers then leave that value out. Angles: ``heading_rad``,
    ``cog_rad`` and ``twd_rad`` (wind FROM) are compass bearings, clockwise from north;
    ``heel_rad`` is + with the starboard side down; ``twa_rad`` and ``awa_rad`` are signed,
    + when the wind comes over starboard. A non-finite position marks a gap.
    """

    name: str
    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    heading_rad: np.ndarray | None = None
    heel_rad: np.ndarray | None = None
    bsp_ms: np.ndarray | None = None
    sog_ms: np.ndarray | None = None
    cog_rad: np.ndarray | None = None
    tws_ms: np.ndarray | None = None
    twd_rad: np.ndarray | None = None
    twa_rad: np.ndarray | None = None
    aws_ms: np.ndarray | None = None
    awa_rad: np.ndarray | None = None

    def __post_init__(self) -> None:
        t = _column(self.t_s, "t_s", self.name)
        n = t.size
        if n == 0:
            raise ConfigError(f"track {self.name!r}: t_s is empty: expected at least one sample")
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ConfigError(f"track {self.name!r}: t_s must be finite and strictly increasing")
        object.__setattr__(self, "t_s", t)
        for key in ("x_m", "y_m") + OPTIONAL_FIELDS:
            value = getattr(self, key)
            arr = np.full(n, np.nan) if value is None else _column(value, key, self.name)
            if arr.size != n:
                raise ConfigError(f"track {self.name!r}: {key} has {arr.size} samples: expected {n} (as t_s)")
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)
        t.setflags(write=False)

    def __len__(self) -> int:
        return self.t_s.size

    @property
    def valid(self) -> np.ndarray:
        """Samples with a finite position."""
        return np.isfinite(self.x_m) & np.isfinite(self.y_m)


def _column(value, key: str, name: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"track {name!r}: {key} = {value!r}: expected an array of numbers") from None
    if arr.ndim != 1:
        raise ConfigError(f"track {name!r}: {key} has {arr.ndim} dimensions: expected 1")
    return arr


@dataclass(frozen=True, eq=False)
class GeoTrack:
    """A track on the globe: latitude, longitude [deg] and true bearings [deg], the form every writer needs."""

    lat: np.ndarray
    lon: np.ndarray
    heading_deg: np.ndarray
    cog_deg: np.ndarray
    twd_deg: np.ndarray


def geo_track(track: Track, origin: GeoOrigin) -> GeoTrack:
    """``track`` placed at ``origin``: positions in degrees, heading, course and TWD as true bearings
    (grid north turned to true north by the meridian convergence at each point)."""
    lat, lon = origin.to_geo(track.x_m, track.y_m)
    conv = np.zeros(len(track))
    ok = track.valid
    if ok.any():
        conv[ok] = origin.grid_convergence_rad(track.x_m[ok], track.y_m[ok])

    def true_deg(a):
        return np.mod(np.degrees(a + conv), 360.0)

    return GeoTrack(lat, lon, true_deg(track.heading_rad), true_deg(track.cog_rad), true_deg(track.twd_rad))


def _iso(origin: GeoOrigin, t_s: float) -> str:
    """UTC ISO 8601 with milliseconds and a ``Z``."""
    when = origin.start_utc + timedelta(milliseconds=round(float(t_s) * 1000.0))
    return when.strftime("%Y-%m-%dT%H:%M:%S.") + f"{when.microsecond // 1000:03d}Z"


def _unique_names(tracks) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for k, tr in enumerate(tracks):
        base = tr.name or f"boat {k + 1}"
        seen[base] = seen.get(base, 0) + 1
        out.append(base if seen[base] == 1 else f"{base} ({seen[base]})")
    return out


def check_tracks(tracks) -> list[Track]:
    """``tracks`` (one Track or an iterable) as a non-empty list of Track records; ConfigError otherwise."""
    tracks = [tracks] if isinstance(tracks, Track) else list(tracks)
    if not tracks:
        raise ConfigError("tracks: empty: expected at least one boat's track")
    for tr in tracks:
        if not isinstance(tr, Track):
            raise ConfigError(f"tracks: {type(tr).__name__}: expected layline.io.tracks.Track records")
    return tracks


# --- GPX ------------------------------------------------------------------------------------


def _num(value: float, spec: str) -> str | None:
    return format(float(value), spec) if math.isfinite(value) else None


def gpx_text(tracks, origin: GeoOrigin, name: str = "layline race") -> str:
    """GPX 1.1 text: one ``<trk>`` per boat, a new ``<trkseg>`` after each gap in positions."""
    tracks = check_tracks(tracks)
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<gpx version="1.1" creator={quoteattr("layline " + __version__)} xmlns="{GPX_NS}"'
        f' xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xmlns:ll="{LAYLINE_GPX_NS}"'
        f' xsi:schemaLocation="{GPX_NS} http://www.topografix.com/GPX/1/1/gpx.xsd">',
        f"  <metadata><name>{escape(name)}</name><time>{_iso(origin, 0.0)}</time></metadata>",
    ]
    for label, tr in zip(_unique_names(tracks), tracks, strict=True):
        geo = geo_track(tr, origin)
        ext_values = (
            ("sog", tr.sog_ms, ".3f"),
            ("cog", geo.cog_deg, ".2f"),
            ("heading", geo.heading_deg, ".2f"),
            ("heel", np.degrees(tr.heel_rad), ".2f"),
            ("bsp", tr.bsp_ms, ".3f"),
            ("tws", tr.tws_ms, ".3f"),
            ("twd", geo.twd_deg, ".2f"),
            ("twa", np.degrees(tr.twa_rad), ".2f"),
            ("aws", tr.aws_ms, ".3f"),
            ("awa", np.degrees(tr.awa_rad), ".2f"),
        )
        out.append(f"  <trk><name>{escape(label)}</name>")
        open_seg = False
        for i in range(len(tr)):
            if not tr.valid[i]:
                if open_seg:
                    out.append("    </trkseg>")
                    open_seg = False
                continue
            if not open_seg:
                out.append("    <trkseg>")
                open_seg = True
            ext = "".join(
                f"<ll:{tag}>{text}</ll:{tag}>"
                for tag, arr, spec in ext_values
                if (text := _num(arr[i], spec)) is not None
            )
            ext = (
                f"<extensions><ll:TrackPointExtension>{ext}</ll:TrackPointExtension></extensions>"
                if ext
                else ""
            )
            out.append(
                f'      <trkpt lat="{geo.lat[i]:.9f}" lon="{geo.lon[i]:.9f}">'
                f"<time>{_iso(origin, tr.t_s[i])}</time>{ext}</trkpt>"
            )
        if open_seg:
            out.append("    </trkseg>")
        out.append("  </trk>")
    out.append("</gpx>")
    return "\n".join(out) + "\n"


# --- KML ------------------------------------------------------------------------------------


def kml_text(tracks, origin: GeoOrigin, name: str = "layline race") -> str:
    """KML 2.2 text with one ``gx:Track`` per boat (times, lon lat alt, heading tilt roll).

    ``<gx:angles>`` holds the true heading, tilt 0 and roll = heel [deg] (+ starboard down).
    Boat speed, heel, TWA and TWS also travel as ``gx:SimpleArrayData`` for Google Earth's profile.
    """
    tracks = check_tracks(tracks)
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<kml xmlns="{KML_NS}" xmlns:gx="{GX_NS}">',
        "<Document>",
        f"  <name>{escape(name)}</name>",
        '  <Schema id="layline_sample">',
        '    <gx:SimpleArrayField name="bsp_kn" type="float"><displayName>BSP [kn]</displayName>'
        "</gx:SimpleArrayField>",
        '    <gx:SimpleArrayField name="heel_deg" type="float"><displayName>heel [deg]</displayName>'
        "</gx:SimpleArrayField>",
        '    <gx:SimpleArrayField name="twa_deg" type="float"><displayName>TWA [deg]</displayName>'
        "</gx:SimpleArrayField>",
        '    <gx:SimpleArrayField name="tws_kn" type="float"><displayName>TWS [kn]</displayName>'
        "</gx:SimpleArrayField>",
        "  </Schema>",
    ]
    for k, (label, tr) in enumerate(zip(_unique_names(tracks), tracks, strict=True)):
        geo = geo_track(tr, origin)
        r, g, b = _PALETTE[k % len(_PALETTE)]
        idx = np.flatnonzero(tr.valid)
        heel = np.degrees(tr.heel_rad)
        out += [
            "  <Placemark>",
            f"    <name>{escape(label)}</name>",
            f"    <Style><LineStyle><color>ff{b:02x}{g:02x}{r:02x}</color><width>2</width>"
            "</LineStyle></Style>",
            "    <gx:Track>",
        ]
        out += [f"      <when>{_iso(origin, tr.t_s[i])}</when>" for i in idx]
        out += [f"      <gx:coord>{geo.lon[i]:.9f} {geo.lat[i]:.9f} 0</gx:coord>" for i in idx]
        if np.isfinite(tr.heading_rad).any() or np.isfinite(heel).any():
            out += [
                f"      <gx:angles>{_num(geo.heading_deg[i], '.2f') or 0} 0 {_num(heel[i], '.2f') or 0}"
                "</gx:angles>"
                for i in idx
            ]
        out.append('      <ExtendedData><SchemaData schemaUrl="#layline_sample">')
        for field_name, values in (
            ("bsp_kn", tr.bsp_ms / KNOT),
            ("heel_deg", heel),
            ("twa_deg", np.degrees(tr.twa_rad)),
            ("tws_kn", tr.tws_ms / KNOT),
        ):
            cells = "".join(f"<gx:value>{_num(values[i], '.3f') or ''}</gx:value>" for i in idx)
            out.append(f'        <gx:SimpleArrayData name="{field_name}">{cells}</gx:SimpleArrayData>')
        out += ["      </SchemaData></ExtendedData>", "    </gx:Track>", "  </Placemark>"]
    out += ["</Document>", "</kml>"]
    return "\n".join(out) + "\n"


# --- CZML -----------------------------------------------------------------------------------


def czml_packets(
    tracks, origin: GeoOrigin, name: str = "layline race", multiplier: float = 10.0
) -> list[dict]:
    """CZML packets: the document (clock over the whole race) and one packet per boat.

    Times are seconds since ``epoch`` = the origin's start time. Each boat has ``position``
    (``cartographicDegrees`` samples, height 0), ``orientation`` (``unitQuaternion`` samples
    ``[t, x, y, z, w]``, ECEF, kept sign-continuous for interpolation), a ``path``, a ``point``,
    a ``label`` and sampled custom ``properties`` (``bsp_kn``, ``heel_deg``, ``twa_deg``, ``tws_kn``).
    """
    tracks = check_tracks(tracks)
    epoch = _iso(origin, 0.0)
    starts = [tr.t_s[tr.valid][0] for tr in tracks if tr.valid.any()]
    stops = [tr.t_s[tr.valid][-1] for tr in tracks if tr.valid.any()]
    if not starts:
        raise ConfigError("tracks: no boat has a finite position: nothing to write")
    t0, t1 = min(starts), max(stops)
    packets: list[dict] = [
        {
            "id": "document",
            "name": name,
            "version": "1.0",
            "clock": {
                "interval": f"{_iso(origin, t0)}/{_iso(origin, t1)}",
                "currentTime": _iso(origin, t0),
                "multiplier": multiplier,
                "range": "LOOP_STOP",
                "step": "SYSTEM_CLOCK_MULTIPLIER",
            },
        }
    ]
    for k, (label, tr) in enumerate(zip(_unique_names(tracks), tracks, strict=True)):
        ok = tr.valid
        if not ok.any():
            continue
        geo = geo_track(tr, origin)
        t = tr.t_s[ok]
        lat, lon = geo.lat[ok], geo.lon[ok]
        position = np.column_stack([t, lon, lat, np.zeros_like(t)]).ravel()
        rgba = [*_PALETTE[k % len(_PALETTE)], 255]
        packet: dict = {
            "id": f"boat/{label}",
            "name": label,
            "availability": f"{_iso(origin, t[0])}/{_iso(origin, t[-1])}",
            "position": {"epoch": epoch, "cartographicDegrees": _rounded(position, (3, 9, 9, 3))},
            "path": {
                "material": {"solidColor": {"color": {"rgba": rgba}}},
                "width": 2,
                "leadTime": 0,
                "resolution": 1,
            },
            "point": {"pixelSize": 8, "color": {"rgba": rgba}},
            "label": {"text": label, "pixelOffset": {"cartesian2": [0, -16]}, "scale": 0.6},
        }
        heading = np.radians(geo.heading_deg[ok])
        heel = np.nan_to_num(tr.heel_rad[ok], nan=0.0)
        has_heading = np.isfinite(heading)
        if has_heading.any():
            q = ecef_attitude_quaternion(
                lat[has_heading], lon[has_heading], heading[has_heading], heel[has_heading]
            )
            q = continuous_quaternions(q)
            samples = np.column_stack([t[has_heading], q]).ravel()
            packet["orientation"] = {"epoch": epoch, "unitQuaternion": _rounded(samples, (3, 9, 9, 9, 9))}
        props = {}
        for prop, values in (
            ("bsp_kn", tr.bsp_ms[ok] / KNOT),
            ("heel_deg", np.degrees(tr.heel_rad[ok])),
            ("twa_deg", np.degrees(tr.twa_rad[ok])),
            ("tws_kn", tr.tws_ms[ok] / KNOT),
        ):
            fin = np.isfinite(values)
            if fin.any():
                props[prop] = {
                    "epoch": epoch,
                    "number": _rounded(np.column_stack([t[fin], values[fin]]).ravel(), (3, 4)),
                }
        if props:
            packet["properties"] = props
        packets.append(packet)
    return packets


def _rounded(flat: np.ndarray, digits: tuple[int, ...]) -> list[float]:
    """A flat sample list with per-column rounding (times to ms, angles to 1e-9 deg)."""
    cols = len(digits)
    return [round(float(v), digits[i % cols]) for i, v in enumerate(flat)]


def czml_text(tracks, origin: GeoOrigin, name: str = "layline race", multiplier: float = 10.0) -> str:
    """CZML as JSON text (see ``czml_packets``)."""
    return json.dumps(czml_packets(tracks, origin, name, multiplier), separators=(",", ":")) + "\n"


# --- files ----------------------------------------------------------------------------------


def write_gpx(tracks, path: str | Path, origin: GeoOrigin, *, name: str = "layline race") -> Path:
    """Write GPX 1.1 (see ``gpx_text``)."""
    return write_text(path, gpx_text(tracks, origin, name), "the GPX file")


def write_kml(tracks, path: str | Path, origin: GeoOrigin, *, name: str = "layline race") -> Path:
    """Write KML with ``gx:Track`` (see ``kml_text``)."""
    return write_text(path, kml_text(tracks, origin, name), "the KML file")


def write_czml(
    tracks, path: str | Path, origin: GeoOrigin, *, name: str = "layline race", multiplier: float = 10.0
) -> Path:
    """Write CZML (see ``czml_packets``)."""
    return write_text(path, czml_text(tracks, origin, name, multiplier), "the CZML file")
