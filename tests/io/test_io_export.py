"""Exporting a real race (layline.io.export, ``layline export``): GPX, KML, CZML and NMEA from results.

Source of the layouts: ``reference/formats-and-conventions.md`` §1.2 (GPX 1.1 trkpt lat/lon/time,
KML ``gx:Track`` with ``<when>``/``<gx:coord>`` lon lat alt, CZML ``cartographicDegrees`` samples
``[t, lon, lat, h]`` in seconds since ``epoch``, NMEA framing with the XOR checksum and the RMC,
VHW, HDG, MWV, MWD, XDR fields) and DESIGN §4 (TWA from the heading, signed; leeway; heel). The
race is ``tests/data/small_race.toml`` (origin 50.80 N, 1.30 W). Independent oracles: pyproj
(our own azimuthal-equidistant transformer, not layline's), gpxpy, ``xml.etree``, ``json``,
pynmea2 and a checksum written here.
"""

import functools
import json
import math
import operator
import xml.etree.ElementTree as ET
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
import pyproj
import pytest
import xarray as xr

from layline.cli import main
from layline.errors import ConfigError
from layline.io.export import export_results, origin_from_results, tracks_from_dataset, tracks_from_results
from layline.results import load, save

DATA = Path(__file__).parents[1] / "data"
KN = 1852.0 / 3600.0
START = datetime(2026, 7, 1, 12, 0, 0, tzinfo=UTC)
LAT0, LON0 = 50.80, -1.30


@pytest.fixture(scope="module")
def results(small_race_file):
    """The small race (sailed once per session, tests/conftest.py) as a results file."""
    return small_race_file


@pytest.fixture(scope="module")
def ds(results):
    return load(results)


def course_xy(lat, lon):
    """Our own projection back to the course frame: azimuthal equidistant at the scenario's origin."""
    plane = f"+proj=aeqd +lat_0={LAT0} +lon_0={LON0} +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs"
    fwd = pyproj.Transformer.from_crs("EPSG:4326", plane, always_xy=True)
    x, y = fwd.transform(np.asarray(lon, float), np.asarray(lat, float))
    return np.asarray(x), np.asarray(y)


def sailed(ds, boat):
    """Course-frame time, x, y of one boat while it raced (finite samples)."""
    d = ds.isel(run=0).sel(boat=boat)
    x, y = d["x"].values, d["y"].values
    ok = np.isfinite(x)
    return d["time"].values[ok], x[ok], y[ok]


def run_cli(capsys, *args):
    rc = main(list(map(str, args)))
    out, err = capsys.readouterr()
    return rc, out, err


def one_line_error(err):
    lines = [s for s in err.strip().splitlines() if s.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    assert "Traceback" not in err
    return lines[0]


# --- the adapter ----------------------------------------------------------------------------


def test_dataset_to_tracks_mapping_is_explicit(ds):
    """bsp = hypot(u, v), cog = heading - leeway, sog = bsp, twa from the heading, NaN tail dropped."""
    # boat B stops recording after 300 s, as a boat that finished (the results hold NaN after it)
    cut = ds.copy(deep=True)
    stop = 301
    for v in cut.data_vars:
        if cut[v].dims == ("run", "boat", "time"):
            cut[v][:, 1, stop:] = np.nan
    tracks = tracks_from_results(cut)
    assert [t.name for t in tracks] == ["A", "B"]
    d = cut.isel(run=0)
    for k, tr in enumerate(tracks):
        x = d["x"].values[k]
        n = int(np.flatnonzero(np.isfinite(x))[-1]) + 1
        assert len(tr) == n and np.all(tr.valid)  # the NaN tail is not exported
        if k == 1:
            assert n == stop and tr.t_s[-1] == 300.0
        if k == 0 and d["status"].values[k] == "finished":
            assert tr.t_s[-1] <= float(d["finish_time"].values[k]) < tr.t_s[-1] + 1.0
        u, v = d["u"].values[k, :n], d["v"].values[k, :n]
        np.testing.assert_allclose(tr.bsp_ms, np.hypot(u, v))
        np.testing.assert_allclose(tr.sog_ms, tr.bsp_ms)
        cog = np.mod(d["heading"].values[k, :n] - d["leeway"].values[k, :n], 2 * np.pi)
        np.testing.assert_allclose(tr.cog_rad, cog)
        np.testing.assert_allclose(tr.twa_rad, d["twa"].values[k, :n])  # the instrument's TWA
        np.testing.assert_allclose(tr.awa_rad, d["awa"].values[k, :n])
        np.testing.assert_allclose(tr.heel_rad, d["heel"].values[k, :n])
        np.testing.assert_allclose(tr.twd_rad, d["twd"].values[k, :n])
        # the race has leeway: the choices above are distinguishable from the alternatives
        assert np.max(np.abs(d["leeway"].values[k, :n])) > math.radians(2.0)
    # tracks_from_dataset works on a results dataset out of the box (same tracks)
    again = tracks_from_dataset(cut, boats=["B"])
    np.testing.assert_array_equal(again[0].x_m, tracks[1].x_m)


def test_origin_comes_from_the_attributes_and_is_required(ds):
    o = origin_from_results(ds)
    assert (o.lat_deg, o.lon_deg, o.start_utc) == (LAT0, LON0, START)
    bare = ds.copy()
    bare.attrs = {**ds.attrs, "origin_lat_deg": np.nan}
    with pytest.raises(ConfigError, match=r"attribute origin_lat_deg = nan: expected the geographic origin"):
        origin_from_results(bare)
    bare.attrs = {k: v for k, v in ds.attrs.items() if k != "start_utc"}
    with pytest.raises(ConfigError, match="attribute start_utc"):
        origin_from_results(bare)


# --- positions and times in every format ------------------------------------------------------


def test_gpx_kml_czml_positions_project_back_within_0_1_m(ds, tmp_path):
    worst = {}
    for fmt in ("gpx", "kml", "czml"):
        path, _ = export_results(ds, tmp_path / f"race.{fmt}")
        got = {}
        if fmt == "gpx":
            import gpxpy

            with open(path, encoding="utf-8") as fh:
                g = gpxpy.parse(fh)
            for trk in g.tracks:
                pts = [p for seg in trk.segments for p in seg.points]
                got[trk.name] = (
                    np.array([(p.time - START).total_seconds() for p in pts]),
                    np.array([p.latitude for p in pts]),
                    np.array([p.longitude for p in pts]),
                )
        elif fmt == "kml":
            ns = {"k": "http://www.opengis.net/kml/2.2", "gx": "http://www.google.com/kml/ext/2.2"}
            root = ET.parse(path).getroot()
            for pm in root.iter(f"{{{ns['k']}}}Placemark"):
                name = pm.find("k:name", ns).text
                trk = pm.find("gx:Track", ns)
                when = [datetime.fromisoformat(w.text) for w in trk.findall("k:when", ns)]
                coord = np.array([[float(c) for c in e.text.split()] for e in trk.findall("gx:coord", ns)])
                got[name] = (np.array([(w - START).total_seconds() for w in when]), coord[:, 1], coord[:, 0])
        else:
            packets = json.loads(Path(path).read_text())
            assert packets[0]["id"] == "document"
            for p in packets[1:]:
                assert datetime.fromisoformat(p["position"]["epoch"]) == START
                s = np.array(p["position"]["cartographicDegrees"]).reshape(-1, 4)
                got[p["name"]] = (s[:, 0], s[:, 2], s[:, 1])
        assert sorted(got) == ["A", "B"]
        for boat, (t, lat, lon) in got.items():
            t_ref, x_ref, y_ref = sailed(ds, boat)
            assert t.size == t_ref.size  # every raced sample, and none of the NaN tail
            np.testing.assert_allclose(t, t_ref, atol=1e-3)
            x, y = course_xy(lat, lon)
            err = np.hypot(x - x_ref, y - y_ref)
            worst[(fmt, boat)] = float(err.max())
            assert err.max() < 0.1, (fmt, boat, err.max())
    # the boats sailed a real course: hundreds of metres, so 0.1 m is a tight check
    t_ref, x_ref, y_ref = sailed(ds, "A")
    assert np.ptp(y_ref) > 400.0
    assert max(worst.values()) < 0.01  # 9 decimals of a degree: millimetres


def test_gpx_parses_with_gpxpy_to_the_same_points_and_times(ds, tmp_path):
    import gpxpy

    path, tracks = export_results(ds, tmp_path / "race.gpx")
    with open(path, encoding="utf-8") as fh:
        g = gpxpy.parse(fh)
    assert g.version == "1.1" and g.creator.startswith("layline")
    assert [t.name for t in g.tracks] == ["A", "B"]
    for trk, tr in zip(g.tracks, tracks, strict=True):
        assert len(trk.segments) == 1  # no gap inside a race, the finished tail is gone
        pts = trk.segments[0].points
        assert len(pts) == len(tr)
        origin = origin_from_results(ds)
        lat, lon = origin.to_geo(tr.x_m, tr.y_m)
        np.testing.assert_allclose([p.latitude for p in pts], lat, atol=1e-9)
        np.testing.assert_allclose([p.longitude for p in pts], lon, atol=1e-9)
        assert [p.time for p in pts] == [START + timedelta(seconds=float(t)) for t in tr.t_s]


# --- NMEA --------------------------------------------------------------------------------------


def xor(body):
    return functools.reduce(operator.xor, body.encode("ascii"), 0)


def test_nmea_stream_verifies_parses_and_carries_the_instrument_values(ds, tmp_path):
    pynmea2 = pytest.importorskip("pynmea2")
    path, (tr,) = export_results(ds, tmp_path / "b.nmea", boat="B", magvar_deg=-2.5)
    raw = Path(path).read_bytes().decode("ascii")
    lines = raw.split("\r\n")
    assert lines[-1] == "" and all(lines[:-1])  # every sentence ends in CR LF
    lines = lines[:-1]
    kinds = {}
    for line in lines:
        assert line.startswith("$") and line[-3] == "*"
        assert int(line[-2:], 16) == xor(line[1:-3]), line
        msg = pynmea2.parse(line, check=True)
        kinds.setdefault(msg.sentence_type, []).append(msg)
    assert sorted(kinds) == ["HDG", "MWD", "MWV", "RMC", "VHW", "XDR"]
    n = len(tr)
    assert len(kinds["RMC"]) == n and len(kinds["MWV"]) == 2 * n
    d = ds.isel(run=0).sel(boat="B")
    sl = slice(0, n)
    # positions (ddmm.mmmmmm) and times
    lat = np.array([m.latitude for m in kinds["RMC"]])
    lon = np.array([m.longitude for m in kinds["RMC"]])
    x, y = course_xy(lat, lon)
    assert np.max(np.hypot(x - d["x"].values[sl], y - d["y"].values[sl])) < 0.1
    assert all(m.status == "A" for m in kinds["RMC"])  # no empty fix from the NaN tail
    assert kinds["RMC"][-1].datetime.replace(tzinfo=UTC) == START + timedelta(seconds=float(tr.t_s[-1]))

    def close_deg(a, b, tol):
        return np.abs((np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0) <= tol

    # true bearings = course-frame bearings + the meridian convergence, (lon - lon0) sin(lat) on the
    # sphere (0.02 deg at 2 km east or west of the origin); then 0.1 deg rounding
    conv = (lon - LON0) * np.sin(np.radians(lat))
    heading = np.degrees(d["heading"].values[sl]) + conv
    cog = np.degrees(d["heading"].values[sl] - d["leeway"].values[sl]) + conv
    twa = np.degrees(d["twa"].values[sl])
    twa_track = np.degrees(d["twa_track"].values[sl])
    rmc_cog = np.array([float(m.true_course) for m in kinds["RMC"]])
    assert close_deg(rmc_cog, cog, 0.052).all()
    assert not close_deg(rmc_cog, heading, 0.5).all()  # COG is not the heading (leeway)
    vhw = kinds["VHW"]
    assert close_deg([float(m.heading_true) for m in vhw], heading, 0.052).all()
    assert close_deg([float(m.heading_magnetic) for m in vhw], heading + 2.5, 0.052).all()  # 2.5 W
    bsp_kn = np.hypot(d["u"].values[sl], d["v"].values[sl]) / KN
    np.testing.assert_allclose([float(m.water_speed_knots) for m in vhw], bsp_kn, atol=0.006)
    np.testing.assert_allclose([float(m.spd_over_grnd) for m in kinds["RMC"]], bsp_kn, atol=0.006)
    mwv_t = [m for m in kinds["MWV"] if m.reference == "T"]
    mwv_r = [m for m in kinds["MWV"] if m.reference == "R"]
    assert close_deg([float(m.wind_angle) for m in mwv_t], twa % 360.0, 0.06).all()
    assert not close_deg([float(m.wind_angle) for m in mwv_t], twa_track % 360.0, 0.5).all()
    awa = np.degrees(d["awa"].values[sl])
    assert close_deg([float(m.wind_angle) for m in mwv_r], awa % 360.0, 0.06).all()
    assert (np.array([float(m.wind_angle) for m in mwv_t]) > 180.0).any()  # port tack: 0-359 from the bow
    np.testing.assert_allclose([float(m.wind_speed) for m in mwv_t], d["tws"].values[sl] / KN, atol=0.006)
    np.testing.assert_allclose([float(m.wind_speed) for m in mwv_r], d["aws"].values[sl] / KN, atol=0.006)
    twd = np.degrees(d["twd"].values[sl]) + conv
    assert close_deg([float(m.direction_true) for m in kinds["MWD"]], twd, 0.052).all()
    heel = np.degrees(d["heel"].values[sl])
    np.testing.assert_allclose([float(m.data[1]) for m in kinds["XDR"]], heel, atol=0.051)


# --- the command line ----------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["gpx", "kml", "czml", "nmea"])
def test_cli_writes_each_format(results, ds, tmp_path, capsys, fmt):
    out = tmp_path / f"race.{fmt}"
    extra = ["--boat", "A"] if fmt == "nmea" else []
    rc, stdout, err = run_cli(capsys, "export", results, "--format", fmt, "-o", out, *extra)
    assert rc == 0, err
    assert "written to" in stdout
    text = out.read_text(encoding="utf-8")
    if fmt == "gpx":
        import gpxpy

        assert [t.name for t in gpxpy.parse(text).tracks] == ["A", "B"]
    elif fmt == "kml":
        assert ET.fromstring(text).tag.endswith("kml") and text.count("<gx:Track>") == 2
    elif fmt == "czml":
        assert [p["id"] for p in json.loads(text)] == ["document", "boat/A", "boat/B"]
    else:
        assert text.startswith("$GPRMC,120000.00,A,") and text.count("$GPRMC") == sailed(ds, "A")[0].size


def test_cli_boat_run_interval_and_format_from_the_suffix(results, ds, tmp_path, capsys):
    import gpxpy

    rc, _, err = run_cli(capsys, "export", results, "--boat", "B", "-o", tmp_path / "b.gpx")
    assert rc == 0, err
    g = gpxpy.parse((tmp_path / "b.gpx").read_text())
    assert [t.name for t in g.tracks] == ["B"]
    assert len(g.tracks[0].segments[0].points) == sailed(ds, "B")[0].size
    rc, _, err = run_cli(capsys, "export", results, "--boat", "A", "--interval", "5",
                         "-o", tmp_path / "a.nmea")
    assert rc == 0, err
    n = sailed(ds, "A")[0].size
    assert (tmp_path / "a.nmea").read_text().count("$GPRMC") == math.ceil(n / 5)
    # a second run, shifted 100 m east: --run picks it
    d2 = ds.copy(deep=True)
    d2["x"] = d2["x"] + 100.0
    both = xr.concat([ds, d2], dim="run", data_vars="minimal", coords="minimal", compat="override")
    both = both.assign_coords(run=[0, 1])
    two = save(both, tmp_path / "two.nc")
    rc, _, err = run_cli(capsys, "export", two, "--run", "1", "-o", tmp_path / "r1.gpx")
    assert rc == 0, err
    pts = gpxpy.parse((tmp_path / "r1.gpx").read_text()).tracks[0].segments[0].points
    x, y = course_xy([p.latitude for p in pts], [p.longitude for p in pts])
    _, x_ref, y_ref = sailed(ds, "A")
    assert np.max(np.abs(x - (x_ref + 100.0))) < 0.1 and np.max(np.abs(y - y_ref)) < 0.1
    rc, _, err = run_cli(capsys, "export", two, "-o", tmp_path / "r.gpx")
    assert rc == 2 and "2 runs" in one_line_error(err)


def test_cli_nmea_with_several_boats_needs_boat(results, tmp_path, capsys):
    rc, _, err = run_cli(capsys, "export", results, "--format", "nmea", "-o", tmp_path / "x.nmea")
    assert rc == 2
    line = one_line_error(err)
    assert "2 boats (A, B)" in line and "--boat" in line
    assert not (tmp_path / "x.nmea").exists()


def test_cli_bad_inputs_are_one_line_and_exit_2(results, ds, tmp_path, capsys):
    cases = {}
    cases["missing"] = (tmp_path / "nope.nc", "no such file")
    trunc = tmp_path / "truncated.nc"
    trunc.write_bytes(Path(results).read_bytes()[:4000])
    cases["truncated"] = (trunc, "not a readable NetCDF file")
    foreign = tmp_path / "foreign.nc"
    xr.Dataset({"a": ("t", np.arange(3.0))}).to_netcdf(foreign)
    cases["foreign"] = (foreign, "expected 'layline-results'")
    no_origin = ds.copy()
    no_origin.attrs = {**ds.attrs, "origin_lat_deg": np.nan, "origin_lon_deg": np.nan}
    cases["no origin"] = (save(no_origin, tmp_path / "no_origin.nc"), "attribute origin_lat_deg")
    for label, (path, expected) in cases.items():
        rc, _, err = run_cli(capsys, "export", path, "--format", "gpx", "-o", tmp_path / "o.gpx")
        assert rc == 2, label
        assert expected in one_line_error(err), (label, err)
    for args, expected in (
        (["--boat", "Z", "-o", tmp_path / "o.gpx"], "boat = 'Z': not in the results (boats: A, B)"),
        (["-o", tmp_path / "o.txt"], "format = None"),
        (["--format", "shp", "-o", tmp_path / "o.shp"], "format = 'shp'"),
        (["--magvar", "3", "-o", tmp_path / "o.kml"], "nmea only"),
        (["--boat", "A", "--interval", "0", "-o", tmp_path / "o.nmea"], "interval = 0.0"),
    ):
        rc, _, err = run_cli(capsys, "export", results, *args)
        assert rc == 2 and expected in one_line_error(err), (args, err)
    assert not (tmp_path / "o.gpx").exists()
