"""Exported tracks (layline.io.tracks, io.nmea, io.export.write_tracks): projection, GPX, KML, CZML, NMEA 0183.

Sources: ``reference/formats-and-conventions.md`` §1.2 (GPX 1.1, KML ``gx:Track``, CZML position and
ECEF ``unitQuaternion`` through the local ENU frame, NMEA framing and the RMC/VHW/HDG/MWV/MWD/XDR
fields) and §4.1 (heading clockwise from north, heel + to starboard, TWA/AWA + on starboard, MWV
0-359° clockwise from the bow). Independent oracles: gpxpy (GPX), pynmea2 (NMEA), pyproj Geod and
geocentric transforms (geodesy), ``xml.etree`` (KML). The rotations themselves are tested in test_frames.py.
"""

import functools
import json
import math
import operator
import xml.etree.ElementTree as ET
from datetime import UTC, datetime, timedelta

import numpy as np
import pyproj
import pytest

from layline.errors import ConfigError
from layline.frames import quaternion_rotate
from layline.io.export import tracks_from_dataset, write_tracks
from layline.io.nmea import nmea_checksum, nmea_lines
from layline.io.tracks import (
    FORMATS,
    LAYLINE_GPX_NS,
    GeoOrigin,
    Track,
    czml_packets,
    gpx_text,
    kml_text,
)

KN = 1852.0 / 3600.0
START = datetime(2026, 7, 1, 12, 0, 0, tzinfo=UTC)
GEOD = pyproj.Geod(ellps="WGS84")


@pytest.fixture
def origin():
    return GeoOrigin(43.2, 5.3, "2026-07-01T12:00:00Z")


def sailing(name, heading_deg, heel_deg, twa_deg, awa_deg, *, x0=0.0, y0=0.0, n=121, dt=0.5):
    """A boat on a straight course-frame line at 6.5 kn, with constant attitude and wind."""
    t = np.arange(n) * dt
    h = np.radians(heading_deg)
    v = 6.5 * KN
    full = np.ones(n)
    return Track(
        name=name,
        t_s=t,
        x_m=x0 + v * t * np.sin(h),
        y_m=y0 + v * t * np.cos(h),
        heading_rad=h * full,
        heel_rad=np.radians(heel_deg) * full,
        bsp_ms=v * full,
        sog_ms=v * full,
        cog_rad=h * full,
        tws_ms=12 * KN * full,
        twd_rad=np.radians(5.0) * full,
        twa_rad=np.radians(twa_deg) * full,
        aws_ms=17 * KN * full,
        awa_rad=np.radians(awa_deg) * full,
    )


@pytest.fixture
def fleet():
    starboard = sailing("Starboard", 45.0, -15.0, 40.0, 26.0)  # wind over starboard, heels to port
    port = sailing("Port", 325.0, 15.0, -40.0, -26.0, x0=-300.0, y0=-100.0)
    far = sailing("Far east", 0.0, 0.0, 5.0, 3.0, x0=20000.0, y0=500.0)  # 20 km off the meridian
    return [starboard, port, far]


# --- projection -----------------------------------------------------------------------------


def test_course_frame_round_trip_and_axes(origin):
    rng = np.random.default_rng(7)
    x, y = rng.uniform(-30000, 30000, (2, 500))
    lat, lon = origin.to_geo(x, y)
    xb, yb = origin.to_course(lat, lon)
    assert np.max(np.hypot(xb - x, yb - y)) < 1e-3
    lat0, lon0 = origin.to_geo(0.0, 0.0)
    assert abs(lat0 - 43.2) < 1e-12 and abs(lon0 - 5.3) < 1e-12
    # x is east and y is north, in true metres from the origin (an independent geodesic)
    for (dx, dy), azimuth in (((0.0, 1000.0), 0.0), ((1000.0, 0.0), 90.0), ((-700.0, -700.0), -135.0)):
        la, lo = origin.to_geo(dx, dy)
        az, _, dist = GEOD.inv(5.3, 43.2, float(lo), float(la))
        assert abs(az - azimuth) < 1e-6
        assert abs(dist - math.hypot(dx, dy)) < 1e-6


def test_grid_convergence_matches_the_spherical_estimate(origin):
    assert abs(float(origin.grid_convergence_rad(0.0, 3000.0))) < 1e-12  # on the origin's meridian
    gamma = math.degrees(float(origin.grid_convergence_rad(20000.0, 0.0)))
    dlon = 20000.0 / (111320.0 * math.cos(math.radians(43.2)))
    assert gamma == pytest.approx(dlon * math.sin(math.radians(43.2)), rel=0.02)  # east: grid north is east


def test_origin_and_track_validation():
    with pytest.raises(ConfigError, match="expected a zone"):
        GeoOrigin(43.0, 5.0, datetime(2026, 7, 1, 12))
    with pytest.raises(ConfigError, match="lat_deg = 95"):
        GeoOrigin(95, 5.0, START)
    with pytest.raises(ConfigError, match="ISO 8601"):
        GeoOrigin(43.0, 5.0, "noon")
    assert GeoOrigin(43.0, 5.0, "2026-07-01T14:00:00+02:00").start_utc == START
    with pytest.raises(ConfigError, match="x_m has 2 samples: expected 3"):
        Track("A", [0, 1, 2], [0, 1], [0, 1, 2])
    with pytest.raises(ConfigError, match="strictly increasing"):
        Track("A", [0, 1, 1], [0, 1, 2], [0, 1, 2])
    t = Track("A", [0, 1], [0, 1], [0, 1])
    assert np.all(np.isnan(t.heel_rad)) and len(t) == 2


# --- GPX ------------------------------------------------------------------------------------


def test_gpx_parses_with_gpxpy_to_the_same_points_and_times(origin, fleet):
    gpxpy = pytest.importorskip("gpxpy")
    gpx = gpxpy.parse(gpx_text(fleet, origin))
    assert [trk.name for trk in gpx.tracks] == [tr.name for tr in fleet]
    for trk, tr in zip(gpx.tracks, fleet, strict=True):
        (seg,) = trk.segments
        assert len(seg.points) == len(tr)
        lat = np.array([p.latitude for p in seg.points])
        lon = np.array([p.longitude for p in seg.points])
        x, y = origin.to_course(lat, lon)
        assert np.max(np.hypot(x - tr.x_m, y - tr.y_m)) < 0.1
        times = np.array([(p.time - START).total_seconds() for p in seg.points])
        np.testing.assert_allclose(times, tr.t_s, atol=5e-4)  # half-second steps survive exactly
        assert seg.points[1].time.microsecond == 500000
        ext = {e.tag.split("}")[1]: float(e.text) for e in seg.points[3].extensions[0]}
        assert seg.points[3].extensions[0].tag == f"{{{LAYLINE_GPX_NS}}}TrackPointExtension"
        assert ext["heel"] == pytest.approx(math.degrees(tr.heel_rad[3]), abs=0.01)
        assert ext["twa"] == pytest.approx(math.degrees(tr.twa_rad[3]), abs=0.01)
        assert ext["sog"] == pytest.approx(tr.sog_ms[3], abs=1e-3)
    # heel is + to starboard: the starboard-tack boat heels to port (negative)
    assert float(gpx.tracks[0].segments[0].points[0].extensions[0].find(f"{{{LAYLINE_GPX_NS}}}heel").text) < 0


def test_gpx_course_is_the_true_bearing_between_exported_points(origin, fleet):
    gpxpy = pytest.importorskip("gpxpy")
    far = fleet[2]
    pts = gpxpy.parse(gpx_text([far], origin)).tracks[0].segments[0].points
    az, _, _ = GEOD.inv(pts[0].longitude, pts[0].latitude, pts[-1].longitude, pts[-1].latitude)
    cog = float(pts[0].extensions[0].find(f"{{{LAYLINE_GPX_NS}}}cog").text)
    heading = float(pts[0].extensions[0].find(f"{{{LAYLINE_GPX_NS}}}heading").text)
    assert az > 0.1  # 20 km east of the origin, grid north is a tenth of a degree east of true
    assert cog == pytest.approx(az, abs=0.01) and heading == pytest.approx(az, abs=0.01)


def test_gpx_gap_starts_a_new_segment(origin):
    gpxpy = pytest.importorskip("gpxpy")
    x = np.array([0.0, 1.0, np.nan, 3.0, 4.0])
    tr = Track("gappy", np.arange(5.0), x, x)
    gpx = gpxpy.parse(gpx_text(tr, origin))
    assert [len(s.points) for s in gpx.tracks[0].segments] == [2, 2]


# --- KML ------------------------------------------------------------------------------------


def test_kml_gx_track_positions_times_and_angles(origin, fleet):
    ns = {"k": "http://www.opengis.net/kml/2.2", "gx": "http://www.google.com/kml/ext/2.2"}
    root = ET.fromstring(kml_text(fleet, origin).encode())
    marks = root.findall(".//k:Placemark", ns)
    assert [m.find("k:name", ns).text for m in marks] == [tr.name for tr in fleet]
    for mark, tr in zip(marks, fleet, strict=True):
        track = mark.find("gx:Track", ns)
        whens = [w.text for w in track.findall("k:when", ns)]
        coords = np.array([c.text.split() for c in track.findall("gx:coord", ns)], float)
        angles = np.array([a.text.split() for a in track.findall("gx:angles", ns)], float)
        assert len(whens) == len(coords) == len(angles) == len(tr)
        t = [(datetime.fromisoformat(w) - START).total_seconds() for w in whens]
        np.testing.assert_allclose(t, tr.t_s, atol=5e-4)
        x, y = origin.to_course(coords[:, 1], coords[:, 0])  # lon lat alt
        assert np.max(np.hypot(x - tr.x_m, y - tr.y_m)) < 0.1
        np.testing.assert_allclose(coords[:, 2], 0.0)
        np.testing.assert_allclose(angles[:, 2], np.degrees(tr.heel_rad), atol=0.01)  # roll = heel
        true_heading = np.degrees(tr.heading_rad + origin.grid_convergence_rad(tr.x_m, tr.y_m)) % 360
        np.testing.assert_allclose(angles[:, 0], true_heading, atol=0.01)
        bsp = mark.find(".//gx:SimpleArrayData[@name='bsp_kn']", ns)
        assert float(bsp[0].text) == pytest.approx(6.5, abs=1e-3)


# --- CZML and the orientation math ----------------------------------------------------------


def enu_basis_from_pyproj(lat_deg, lon_deg):
    """East, north, up unit vectors in ECEF by finite differences of pyproj's geocentric transform."""
    to_ecef = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
    p = np.array(to_ecef.transform(lon_deg, lat_deg, 0.0))
    eps = 1e-6
    east = np.array(to_ecef.transform(lon_deg + eps, lat_deg, 0.0)) - np.array(
        to_ecef.transform(lon_deg - eps, lat_deg, 0.0)
    )
    north = np.array(to_ecef.transform(lon_deg, lat_deg + eps, 0.0)) - np.array(
        to_ecef.transform(lon_deg, lat_deg - eps, 0.0)
    )
    up = np.array(to_ecef.transform(lon_deg, lat_deg, 1.0)) - p
    return [v / np.linalg.norm(v) for v in (east, north, up)]


def test_czml_document_positions_and_orientation(origin, fleet):
    packets = json.loads(json.dumps(czml_packets(fleet, origin)))  # plain JSON all the way
    doc = packets[0]
    assert doc["id"] == "document" and doc["version"] == "1.0"
    assert doc["clock"]["interval"] == "2026-07-01T12:00:00.000Z/2026-07-01T12:01:00.000Z"
    assert [p["name"] for p in packets[1:]] == [tr.name for tr in fleet]
    for packet, tr in zip(packets[1:], fleet, strict=True):
        assert packet["position"]["epoch"] == "2026-07-01T12:00:00.000Z"
        samples = np.array(packet["position"]["cartographicDegrees"]).reshape(-1, 4)
        np.testing.assert_allclose(samples[:, 0], tr.t_s)
        x, y = origin.to_course(samples[:, 2], samples[:, 1])
        assert np.max(np.hypot(x - tr.x_m, y - tr.y_m)) < 0.1
        quats = np.array(packet["orientation"]["unitQuaternion"]).reshape(-1, 5)
        np.testing.assert_allclose(quats[:, 0], tr.t_s)
        q = quats[:, 1:]
        np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-8)
        assert np.all(np.sum(q[1:] * q[:-1], axis=1) > 0)  # sign-continuous for interpolation
        for k in (0, len(tr) - 1):
            east, north, up = enu_basis_from_pyproj(samples[k, 2], samples[k, 1])
            fwd = quaternion_rotate(q[k], [1.0, 0.0, 0.0])
            mast = quaternion_rotate(q[k], [0.0, 0.0, 1.0])
            psi = tr.heading_rad[k] + float(origin.grid_convergence_rad(tr.x_m[k], tr.y_m[k]))
            # forward points along the true heading, level
            assert fwd @ east == pytest.approx(math.sin(psi), abs=1e-6)
            assert fwd @ north == pytest.approx(math.cos(psi), abs=1e-6)
            assert fwd @ up == pytest.approx(0.0, abs=1e-6)
            # the mast leans to starboard by the heel (starboard = heading + 90°)
            starboard = math.cos(psi) * east - math.sin(psi) * north
            assert mast @ starboard == pytest.approx(math.sin(tr.heel_rad[k]), abs=1e-6)
            assert mast @ up == pytest.approx(math.cos(tr.heel_rad[k]), abs=1e-6)
    assert packets[1]["properties"]["heel_deg"]["number"][1] == pytest.approx(-15.0)


# --- NMEA 0183 ------------------------------------------------------------------------------


def test_nmea_checksum_of_the_classic_example():
    # the RMC example of the NMEA FAQ and countless receiver manuals: *6A
    assert nmea_checksum("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W") == "6A"


def test_nmea_stream_checksums_and_pynmea2(origin, fleet):
    pynmea2 = pytest.importorskip("pynmea2")
    for tr in fleet[:2]:
        lines = nmea_lines(tr, origin, magvar_deg=-1.5)
        assert len(lines) == 7 * len(tr)
        kinds = []
        for k, line in enumerate(lines):
            assert line.startswith("$") and line.endswith("\r\n") and len(line) <= 82
            body, given = line[1:-2].split("*")
            assert given == f"{functools.reduce(operator.xor, body.encode(), 0):02X}"
            msg = pynmea2.parse(line.strip(), check=True)
            kinds.append(type(msg).__name__)
            i = k // 7
            if isinstance(msg, pynmea2.types.talker.RMC):
                x, y = origin.to_course(msg.latitude, msg.longitude)
                assert math.hypot(x - tr.x_m[i], y - tr.y_m[i]) < 0.02
                assert abs((msg.datetime - START).total_seconds() - tr.t_s[i]) < 0.006
                assert float(msg.spd_over_grnd) == pytest.approx(6.5, abs=0.006)
                assert (msg.status, msg.mag_var_dir) == ("A", "W")
            elif isinstance(msg, pynmea2.types.talker.MWV):
                ref_angle = tr.awa_rad[i] if msg.reference == "R" else tr.twa_rad[i]
                assert float(msg.wind_angle) == pytest.approx(math.degrees(ref_angle) % 360, abs=0.051)
                assert msg.status == "A" and msg.wind_speed_units == "N"
            elif isinstance(msg, pynmea2.types.talker.XDR):
                assert (msg.type, msg.units, msg.id) == ("A", "D", "ROLL")
                assert float(msg.value) == pytest.approx(math.degrees(tr.heel_rad[i]), abs=0.051)
            elif isinstance(msg, pynmea2.types.talker.HDG):
                # magnetic = true - variation (1.5° W: magnetic is larger)
                assert float(msg.heading) == pytest.approx(
                    (math.degrees(tr.heading_rad[i]) + 1.5) % 360, abs=0.06
                )
            elif isinstance(msg, pynmea2.types.talker.MWD):
                assert float(msg.direction_true) == pytest.approx(5.0, abs=0.06)
                assert float(msg.wind_speed_knots) == pytest.approx(12.0, abs=0.006)
            elif isinstance(msg, pynmea2.types.talker.VHW):
                assert float(msg.water_speed_knots) == pytest.approx(6.5, abs=0.006)
        assert kinds[:7] == ["RMC", "VHW", "HDG", "MWV", "MWV", "MWD", "XDR"]
    # port tack: the wind is on the port bow, so MWV's clockwise angle is past 180°
    port_mwv = pynmea2.parse(nmea_lines(fleet[1], origin)[3].strip())
    assert port_mwv.reference == "R" and 300 < float(port_mwv.wind_angle) < 360
    star_xdr = pynmea2.parse(nmea_lines(fleet[0], origin)[6].strip())
    assert float(star_xdr.value) < 0  # starboard tack heels to port


def test_nmea_missing_values_give_empty_fields_and_status_v(origin):
    pynmea2 = pytest.importorskip("pynmea2")
    tr = Track("bare", [0.0, 1.0], [0.0, 1.0], [0.0, 1.0])
    lines = nmea_lines(tr, origin)
    mwv = pynmea2.parse(lines[3].strip(), check=True)
    assert mwv.status == "V" and mwv.data[0] == "" and mwv.data[2] == ""
    assert pynmea2.parse(lines[0].strip(), check=True).status == "A"  # position known, course not
    gap = Track("lost", [0.0], [np.nan], [np.nan])
    assert pynmea2.parse(nmea_lines(gap, origin)[0].strip(), check=True).status == "V"


def test_nmea_interval_thins_samples_and_time_rounds_to_centiseconds(origin, fleet):
    pynmea2 = pytest.importorskip("pynmea2")
    lines = nmea_lines(fleet[0], origin, interval_s=2.0)  # 0.5 s records over 60 s
    rmc = [pynmea2.parse(s.strip()) for s in lines if s.startswith("$GPRMC")]
    assert [(m.datetime - START).total_seconds() for m in rmc] == [2.0 * k for k in range(31)]
    odd = Track("odd", [0.004, 59.996], [0.0, 1.0], [0.0, 1.0])
    stamps = [pynmea2.parse(s.strip()).datetime for s in nmea_lines(odd, origin) if s.startswith("$GPRMC")]
    assert stamps == [START, START + timedelta(minutes=1)]  # 59.996 s rounds up into the next minute


# --- files ----------------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", FORMATS)
def test_write_tracks_every_format(tmp_path, origin, fleet, fmt):
    tracks = fleet[:1] if fmt == "nmea" else fleet
    path = write_tracks(tracks, tmp_path / f"race.{fmt}", fmt, origin)
    data = path.read_bytes()
    if fmt == "nmea":
        assert data.count(b"\r\n") == 7 * len(fleet[0]) and b"\n\n" not in data
    elif fmt == "czml":
        assert len(json.loads(data)) == 1 + len(fleet)
    else:
        ET.fromstring(data)  # well-formed XML


def test_write_tracks_rejects_bad_requests(tmp_path, origin, fleet):
    with pytest.raises(ConfigError, match="NMEA stream holds one boat"):
        write_tracks(fleet, tmp_path / "x.nmea", "nmea", origin)
    with pytest.raises(ConfigError, match="expected one of gpx, kml, czml, nmea"):
        write_tracks(fleet, tmp_path / "x.shp", "shp", origin)
    with pytest.raises(ConfigError, match="expected at least one"):
        write_tracks([], tmp_path / "x.gpx", "gpx", origin)


def test_tracks_from_a_results_dataset():
    xr = pytest.importorskip("xarray")
    t = np.arange(4.0)
    x = np.arange(2 * 3 * 4, dtype=float).reshape(2, 3, 4)  # run, boat, time
    ds = xr.Dataset(
        {
            "x": (("run", "boat", "time"), x),
            "y": (("run", "boat", "time"), -x),
            "heel": (("run", "boat", "time"), np.full((2, 3, 4), 10.0), {"units": "degree"}),
            "bsp_ms": (("run", "boat", "time"), np.full((2, 3, 4), 3.0)),
        },
        coords={"run": [0, 1], "boat": ["A", "B", "C"], "time": t},
    )
    with pytest.raises(ConfigError, match="2 runs: choose one"):
        tracks_from_dataset(ds, variables={"x_m": "x", "y_m": "y"})
    with pytest.raises(ConfigError, match="no variable 'x_m'"):
        tracks_from_dataset(ds, run=0)
    tracks = tracks_from_dataset(
        ds, run=1, boats=["B"], variables={"x_m": "x", "y_m": "y", "heel_rad": "heel"}
    )
    (b,) = tracks
    assert b.name == "B"
    np.testing.assert_array_equal(b.x_m, x[1, 1])
    np.testing.assert_array_equal(b.y_m, -x[1, 1])
    np.testing.assert_allclose(b.heel_rad, math.radians(10.0))  # degrees in the file, radians inside
    np.testing.assert_array_equal(b.bsp_ms, 3.0)
    assert np.all(np.isnan(b.twa_rad))
    with pytest.raises(ConfigError, match="boat = 'Z'"):
        tracks_from_dataset(ds, run=0, boats=["Z"], variables={"x_m": "x", "y_m": "y"})
