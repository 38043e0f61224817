"""Weather files (layline.io.weather): NetCDF-CF and GRIB wind into the gridded field, and races in it.

Sources: ``reference/formats-and-conventions.md`` §1.3 (CF standard names eastward_wind,
northward_wind, wind_speed, wind_from_direction in m s-1 and degree; time as CF ``seconds since``
dates; GRIB 10 m u/v through cfgrib with ``step``/``valid_time``, descending latitude and 0-360
longitudes; TWD_from = atan2(-u, -v), the check value u = v = -5 m/s -> 45°, 13.7 kn) and DESIGN §4
(twd where the wind comes from). The files are written here with xarray (or eccodes), and the wind
the boats record is checked against the file interpolated independently with xarray ``.interp``
at positions turned into lat/lon with our own pyproj transformer.
"""

import math
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyproj
import pytest
import xarray as xr

from helpers.ci import require_module
from layline.cli import main
from layline.errors import ConfigError
from layline.io.weather import read_weather, wind_dataset, write_wind_netcdf
from layline.wind.gridded import GRIB_HINT

DATA = Path(__file__).parents[1] / "data"
LAT0, LON0 = 50.80, -1.30
START = pd.Timestamp("2026-07-01T12:00:00")
KM_LAT = 111.2  # km per degree of latitude (only to shape the test wind; the checks use pyproj)
KM_LON = 111.32 * math.cos(math.radians(LAT0))


def aeqd():
    plane = f"+proj=aeqd +lat_0={LAT0} +lon_0={LON0} +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs"
    return pyproj.Transformer.from_crs("EPSG:4326", plane, always_xy=True)


def to_latlon(x, y):
    lon, lat = aeqd().transform(np.asarray(x, float), np.asarray(y, float), direction="INVERSE")
    return np.asarray(lat), np.asarray(lon)


def test_wind_from_u_v_check_value(tmp_path):
    """formats-and-conventions §1.3: u = v = -5 m/s is a wind FROM 45°, 13.7 kn."""
    p = write_wind_netcdf(
        {"time": [0.0], "x": [-10.0, 10.0], "y": [-10.0, 10.0], "u": np.full((1, 2, 2), -5.0),
         "v": np.full((1, 2, 2), -5.0)},
        tmp_path / "w.nc", speed_direction=True,
    )
    ds = xr.open_dataset(p)
    assert ds["wind_speed"].attrs["standard_name"] == "wind_speed"
    assert float(ds["wind_from_direction"][0, 0, 0]) == pytest.approx(45.0)
    assert float(ds["wind_speed"][0, 0, 0]) / (1852 / 3600) == pytest.approx(13.74, abs=0.01)
    g = read_weather(p)
    tws, twd = float(np.hypot(g.u, g.v).mean()), g.mean_wind()[1]
    assert tws == pytest.approx(5 * math.sqrt(2)) and math.degrees(twd) == pytest.approx(45.0)


# --- the CF writer and the reader agree with xarray on any grid order --------------------------


def smooth_wind(t_s, x_km, y_km):
    """Speed [m/s] and direction FROM [deg]: varying in space and in time, never near calm."""
    speed = 6.0 + 0.25 * y_km + 0.8 * np.sin(2 * np.pi * t_s / 1200.0) + 0.1 * x_km
    direction = 350.0 + 6.0 * np.sin(2 * np.pi * x_km / 8.0) + 12.0 * t_s / 900.0 + 1.5 * y_km
    return speed, direction


def geo_file(path, dims=("lon", "time", "lat"), lon360=True, descending_lat=True, t0_offset_s=-60.0):
    """A CF lat/lon wind file written by xarray: speed + direction, CF dates, a chosen axis order.

    Times start ``-t0_offset_s`` seconds before the race's start (12:00Z) and run past 15 min.
    """
    t = np.array([0.0, 300.0, 600.0, 1020.0]) + t0_offset_s  # race seconds of the file's times
    lat = np.arange(50.76, 50.8601, 0.0025)
    lon = np.arange(-1.36, -1.2399, 0.004)
    T, LA, LO = np.meshgrid(t, lat, lon, indexing="ij")
    spd, wd = smooth_wind(T, (LO - LON0) * KM_LON, (LA - LAT0) * KM_LAT)
    da_lat = lat[::-1] if descending_lat else lat
    if descending_lat:
        spd, wd = spd[:, ::-1], wd[:, ::-1]
    ds = xr.Dataset(
        {
            "ws": (("time", "lat", "lon"), spd, {"standard_name": "wind_speed", "units": "m s-1"}),
            "wd": (("time", "lat", "lon"), np.mod(wd, 360.0),
                   {"standard_name": "wind_from_direction", "units": "degree"}),
        },
        coords={
            "time": ("time", START + pd.to_timedelta(t, unit="s"), {"standard_name": "time"}),
            "lat": ("lat", da_lat, {"standard_name": "latitude", "units": "degrees_north"}),
            "lon": ("lon", np.mod(lon, 360.0) if lon360 else lon,
                    {"standard_name": "longitude", "units": "degrees_east"}),
        },
        attrs={"Conventions": "CF-1.8"},
    ).transpose(*dims)
    ds["time"].encoding.update(units="seconds since 2026-07-01 00:00:00", dtype="float64")
    ds.to_netcdf(path)
    return path


def file_wind_at(path, t_s, lat, lon):
    """The file's wind interpolated by xarray (linear in time, lat, lon of u and v): (tws, twd_deg)."""
    ds = xr.open_dataset(path).load()
    ds = ds.assign_coords(lon=((ds["lon"] + 180.0) % 360.0) - 180.0).sortby(["lat", "lon", "time"])
    d = np.radians(ds["wd"])
    u = -ds["ws"] * np.sin(d)
    v = -ds["ws"] * np.cos(d)
    pts = {
        "time": xr.DataArray(START + pd.to_timedelta(np.asarray(t_s), unit="s"), dims="p"),
        "lat": xr.DataArray(np.asarray(lat), dims="p"),
        "lon": xr.DataArray(np.asarray(lon), dims="p"),
    }
    ui = u.interp(pts).values
    vi = v.interp(pts).values
    return np.hypot(ui, vi), np.mod(np.degrees(np.arctan2(-ui, -vi)), 360.0)


def angle_diff(a, b):
    return (np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0


def test_read_weather_any_grid_order_matches_xarray(tmp_path):
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-3000.0, 3000.0, (2, 300))
    t = rng.uniform(0.0, 900.0, 300)
    lat, lon = to_latlon(x, y)
    ref = None
    for k, dims in enumerate((("time", "lat", "lon"), ("lon", "time", "lat"), ("lat", "lon", "time"))):
        p = geo_file(tmp_path / f"g{k}.nc", dims=dims, lon360=k != 0, descending_lat=k != 1)
        g = read_weather(p, origin=(LAT0, LON0), start_time="2026-07-01T12:00:00Z")
        assert g.t[0] == -60.0 and g.t[-1] == 960.0  # CF dates to race seconds from start_time
        # the grid sampled bilinearly vs xarray on the file
        from scipy.interpolate import RegularGridInterpolator

        pts = np.column_stack([t, y, x])
        gu = RegularGridInterpolator((g.t, g.y, g.x), g.u)(pts)
        gv = RegularGridInterpolator((g.t, g.y, g.x), g.v)(pts)
        tws, twd = file_wind_at(p, t, lat, lon)
        assert np.max(np.abs(np.hypot(gu, gv) - tws)) < 0.01
        assert np.max(np.abs(angle_diff(np.degrees(np.arctan2(-gu, -gv)), twd))) < 0.1
        if ref is None:
            ref = (g.u, g.v)
        else:  # the same wind whatever the order of the axes in the file
            np.testing.assert_allclose(g.u, ref[0], atol=1e-9)
            np.testing.assert_allclose(g.v, ref[1], atol=1e-9)


def test_writer_round_trip_xy_grid(tmp_path):
    t = np.array([0.0, 450.0, 900.0])
    x = np.linspace(-3000.0, 3000.0, 13)
    y = np.linspace(-2500.0, 3500.0, 11)
    T, Y, X = np.meshgrid(t, y, x, indexing="ij")
    spd, wd = smooth_wind(T, X / 1000.0, Y / 1000.0)
    data = {"time": t, "x": x, "y": y, "speed": spd, "direction": wd}
    p = write_wind_netcdf(data, tmp_path / "xy.nc", start_utc="2026-07-01T12:00:00Z", origin=(LAT0, LON0))
    raw = xr.open_dataset(p)
    assert raw["u"].attrs == {"standard_name": "eastward_wind", "units": "m s-1", "grid_mapping": "crs"}
    assert raw["crs"].attrs["grid_mapping_name"] == "azimuthal_equidistant"
    assert np.issubdtype(raw["time"].dtype, np.datetime64) and raw["time"].values[0] == np.datetime64(START)
    g = read_weather(p, start_time="2026-07-01T12:00:00Z")
    np.testing.assert_allclose(g.t, t)
    np.testing.assert_allclose(np.hypot(g.u, g.v), spd, atol=1e-12)
    np.testing.assert_allclose(angle_diff(np.degrees(np.arctan2(-g.u, -g.v)), wd), 0.0, atol=1e-9)
    # written back from the Grid: the same grid again (plain race seconds without start_utc)
    p2 = write_wind_netcdf(g, tmp_path / "again.nc")
    g2 = read_weather(p2)
    for a, b in ((g.t, g2.t), (g.x, g2.x), (g.y, g2.y), (g.u, g2.u), (g.v, g2.v)):
        np.testing.assert_allclose(a, b)
    with pytest.raises(ConfigError, match=r"u has shape \(3, 11, 12\): expected \(time, y, x\)"):
        wind_dataset({"time": t, "x": x, "y": y, "u": spd[:, :, 1:], "v": spd[:, :, 1:]})
    with pytest.raises(ConfigError, match="expected u and v, or speed and direction"):
        wind_dataset({"time": t, "x": x, "y": y, "u": spd})


# --- a race in a CF file's wind -------------------------------------------------------------------


def scenario_text(wind_table: str) -> str:
    """tests/data/small_race.toml with its [wind] table (and components) replaced."""
    text = (DATA / "small_race.toml").read_text()
    head, rest = text.split("[wind]", 1)
    tail = rest[rest.index("[course]"):]
    return head + wind_table + "\n" + tail


def test_a_cf_wind_file_drives_a_race_and_the_boats_record_its_wind(tmp_path):
    from layline import scenario
    from layline.results import to_dataset

    path = geo_file(tmp_path / "wind.nc")
    # no origin in [wind]: the scenario's [simulation] origin (50.80 N, 1.30 W) places the course
    sc_path = tmp_path / "race.toml"
    sc_path.write_text(scenario_text(
        f'[wind]\nkind = "gridded"\nfile = "{path}"\nstart_time = "2026-07-01T12:00:00Z"\n'
    ))
    race = scenario.build(scenario.load(sc_path))
    ds = to_dataset(race.run(), race).isel(run=0)
    n_checked = 0
    worst_tws = worst_twd = 0.0
    for b in ds["boat"].values:
        d = ds.sel(boat=b)
        ok = np.isfinite(d["x"].values) & np.isfinite(d["tws"].values)
        assert ok.sum() > 200, b  # the boat sailed for minutes in the file's wind
        t = d["time"].values[ok]
        x, y = d["x"].values[ok], d["y"].values[ok]
        lat, lon = to_latlon(x, y)
        tws, twd = file_wind_at(path, t, lat, lon)
        worst_tws = max(worst_tws, float(np.max(np.abs(d["tws"].values[ok] - tws))))
        worst_twd = max(worst_twd, float(np.max(np.abs(angle_diff(np.degrees(d["twd"].values[ok]), twd)))))
        n_checked += ok.sum()
        # the wind really changed along the track, so matching it is not trivial
        assert np.degrees(np.ptp(np.unwrap(np.radians(twd)))) > 3.0 and np.ptp(tws) > 0.5
    # measured: 2e-6 m/s and 4e-5 deg; an origin 110 m off gives 0.03 m/s and 0.17 deg, a file read
    # from its first time (60 s early) 0.2 m/s and 0.9 deg
    assert worst_tws < 1e-3, worst_tws  # m/s
    assert worst_twd < 0.01, worst_twd  # degrees
    assert n_checked > 400


def test_the_file_time_axis_is_aligned_by_start_time(tmp_path):
    """Without start_time, t = 0 is the file's first time (60 s early here): a different wind."""
    path = geo_file(tmp_path / "wind.nc")
    aligned = read_weather(path, origin=(LAT0, LON0), start_time="2026-07-01T12:00:00Z")
    first = read_weather(path, origin=(LAT0, LON0))
    np.testing.assert_allclose(first.t, aligned.t + 60.0)


# --- malformed weather files through `layline race` -------------------------------------------------


def run_race_cli(capsys, tmp_path, wind_table):
    sc = tmp_path / "bad.toml"
    sc.write_text(scenario_text(wind_table))
    rc = main(["race", str(sc), "-o", str(tmp_path / "out")])
    _, err = capsys.readouterr()
    lines = [s for s in err.strip().splitlines() if s.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err, err
    return rc, lines[0]


def test_missing_variables_are_one_line_naming_file_place_and_problem(tmp_path, capsys):
    path = geo_file(tmp_path / "novars.nc")
    ds = xr.open_dataset(path).load()
    ds["ws"].attrs.pop("standard_name")
    bad = tmp_path / "no_speed.nc"
    ds.to_netcdf(bad)
    rc, line = run_race_cli(capsys, tmp_path, f'[wind]\nkind = "gridded"\nfile = "{bad}"\n')
    assert rc == 2
    assert str(bad) in line  # the file
    assert "wind.file" in line  # the place
    assert "wind_speed" in line and "expected variables with CF standard_name" in line  # the problem
    table = f'[wind]\nkind = "gridded"\nfile = "{bad}"\nspeed_var = "gust"\ndirection_var = "wd"\n'
    rc, line = run_race_cli(capsys, tmp_path, table)
    assert rc == 2 and str(bad) in line and "wind.speed_var = 'gust'" in line


def test_a_grid_that_does_not_cover_the_course_is_one_line(tmp_path, capsys):
    ds = xr.open_dataset(geo_file(tmp_path / "full.nc")).load()
    small = tmp_path / "small.nc"
    ds.sel(lat=slice(50.81, 50.79)).to_netcdf(small)  # descending latitude: 2.2 km north-south only
    rc, line = run_race_cli(capsys, tmp_path, f'[wind]\nkind = "gridded"\nfile = "{small}"\n')
    assert rc == 2
    assert str(small) in line and "wind.file" in line
    assert re.search(r"expected a grid covering the course box .* it covers", line)
    # the same through the library, with the file first
    head = rf"^{re.escape(str(small))}: wind.file = 'small.nc': expected a grid"
    with pytest.raises(ConfigError, match=head):
        read_weather(small, origin=(LAT0, LON0), box=(-500.0, 500.0, -2000.0, 2000.0))


def test_library_errors_start_with_the_file(tmp_path):
    missing = r"nothere.nc: wind.file = '.*nothere.nc': expected an existing NetCDF-CF or GRIB file"
    with pytest.raises(ConfigError, match=missing):
        read_weather(tmp_path / "nothere.nc")
    junk = tmp_path / "junk.nc"
    junk.write_text("not a netcdf file")
    with pytest.raises(ConfigError, match=r"junk.nc: wind.file = '.*junk.nc': expected a readable NetCDF-CF file"):
        read_weather(junk)
    path = geo_file(tmp_path / "g.nc")
    with pytest.raises(ConfigError, match=r"g.nc: wind.origin_lat_deg = None: expected the geographic"):
        read_weather(path)


# --- GRIB -----------------------------------------------------------------------------------------


def test_grib_without_cfgrib_names_the_extra(tmp_path, monkeypatch):
    p = tmp_path / "wind.grib2"
    p.write_bytes(b"GRIB")
    monkeypatch.setitem(sys.modules, "cfgrib", None)  # import cfgrib -> ImportError
    with pytest.raises(ConfigError) as info:
        read_weather(p, origin=(LAT0, LON0))
    msg = str(info.value)
    assert msg.startswith(str(p)) and GRIB_HINT in msg and "\n" not in msg
    assert GRIB_HINT == "pip install 'layline[grib]'"


def write_grib(path, lat, lon, steps_h, u_of, v_of):
    """A GRIB2 of 10 m u/v (paramId 165/166) on a regular lat/lon grid, north to south, one step each."""
    eccodes = require_module("eccodes", GRIB_HINT)
    with open(path, "wb") as fh:
        for step in steps_h:
            for param, fn in ((165, u_of), (166, v_of)):
                h = eccodes.codes_grib_new_from_samples("regular_ll_sfc_grib2")
                eccodes.codes_set(h, "paramId", param)
                eccodes.codes_set(h, "typeOfFirstFixedSurface", 103)
                eccodes.codes_set(h, "scaleFactorOfFirstFixedSurface", 0)
                eccodes.codes_set(h, "scaledValueOfFirstFixedSurface", 10)
                eccodes.codes_set(h, "dataDate", 20260701)
                eccodes.codes_set(h, "dataTime", 1200)
                eccodes.codes_set(h, "stepUnits", 1)
                eccodes.codes_set(h, "forecastTime", int(step))
                eccodes.codes_set(h, "Ni", lon.size)
                eccodes.codes_set(h, "Nj", lat.size)
                eccodes.codes_set(h, "latitudeOfFirstGridPointInDegrees", float(lat[0]))
                eccodes.codes_set(h, "latitudeOfLastGridPointInDegrees", float(lat[-1]))
                eccodes.codes_set(h, "longitudeOfFirstGridPointInDegrees", float(lon[0]))
                eccodes.codes_set(h, "longitudeOfLastGridPointInDegrees", float(lon[-1]))
                eccodes.codes_set(h, "jDirectionIncrementInDegrees", float(abs(lat[1] - lat[0])))
                eccodes.codes_set(h, "iDirectionIncrementInDegrees", float(lon[1] - lon[0]))
                LA, LO = np.meshgrid(lat, lon, indexing="ij")
                eccodes.codes_set_values(h, fn(step, LA, LO).ravel())
                eccodes.codes_write(h, fh)
                eccodes.codes_release(h)
    return path


def test_tiny_grib2_reads_through_cfgrib(tmp_path):
    require_module("cfgrib", GRIB_HINT)  # .ci/run installs the grib extra: under CI this test runs
    lat = np.array([50.90, 50.85, 50.80, 50.75, 50.70])  # north to south, as GRIB usually is
    lon = np.array([358.55, 358.60, 358.65, 358.70, 358.75, 358.80, 358.85])  # 0-360: -1.45 .. -1.15

    def u_of(step, la, lo):
        return -2.0 + 10.0 * (la - LAT0) + 0.5 * step

    def v_of(step, la, lo):
        return -6.0 + 8.0 * (lo - (360.0 + LON0)) - 0.25 * step

    p = write_grib(tmp_path / "wind.grib2", lat, lon, (0, 1), u_of, v_of)
    raw = xr.open_dataset(p, engine="cfgrib", backend_kwargs={"indexpath": ""})
    assert {"u10", "v10"} <= set(raw.data_vars)
    g = read_weather(p, origin=(LAT0, LON0), start_time="2026-07-01T12:00:00Z")
    np.testing.assert_allclose(g.t, [0.0, 3600.0])
    assert g.x[0] < -5000.0 and g.x[-1] > 5000.0 and g.y[0] < -5000.0 and g.y[-1] > 5000.0
    # u, v are linear in lat/lon: the projected grid holds exactly the field at each node's lat/lon
    X, Y = np.meshgrid(g.x, g.y)
    la, lo = to_latlon(X, Y)
    for k, step in enumerate((0, 1)):
        np.testing.assert_allclose(g.u[k], u_of(step, la, lo + 360.0), atol=1e-4)
        np.testing.assert_allclose(g.v[k], v_of(step, la, lo + 360.0), atol=1e-4)


def test_a_geo_origin_brings_its_start_time_and_a_built_field_can_be_written(tmp_path):
    from layline.io.tracks import GeoOrigin
    from layline.wind import build_wind

    path = geo_file(tmp_path / "wind.nc")
    g = read_weather(path, origin=GeoOrigin(LAT0, LON0, "2026-07-01T12:00:00Z"))
    assert g.t[0] == -60.0  # dates aligned to the origin's start time, not to the file's first time
    # any built wind field, sampled on axes, written in CF layout and read back
    field = build_wind({"tws_kn": 12.0, "twd_deg": 30.0, "tws_gradient_kn_per_nm": 2.0})
    t, x, y = np.array([0.0, 600.0]), np.linspace(-2000.0, 2000.0, 5), np.linspace(-1000.0, 3000.0, 6)
    p = write_wind_netcdf(field, tmp_path / "field.nc", t=t, x=x, y=y, start_utc="2026-07-01T12:00:00Z")
    back = read_weather(p, start_time="2026-07-01T12:00:00Z")
    T, Y, X = np.meshgrid(t, y, x, indexing="ij")
    tws, twd = field.sample(T, X, Y)
    np.testing.assert_allclose(np.hypot(back.u, back.v), tws, atol=1e-9)
    np.testing.assert_allclose(np.mod(np.arctan2(-back.u, -back.v), 2 * np.pi), twd, atol=1e-9)
    assert np.ptp(tws) > 0.1  # the gradient shows: the sampling went through the field, not its mean
    with pytest.raises(ConfigError, match="not gridded: give the axes"):
        write_wind_netcdf(field, tmp_path / "no.nc")
