"""Gridded winds from NetCDF-CF files written here with xarray (formats-and-conventions.md §1.3)."""

import math
import sys

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from layline.errors import ConfigError
from layline.units import KNOT
from layline.wind import build_wind, read_grid, sample

T = np.array([0.0, 600.0, 1200.0])
X = np.array([-1000.0, 0.0, 500.0, 2000.0])  # not uniform on purpose
Y = np.array([-500.0, 0.0, 1000.0])


def linear_uv(t, x, y):
    """A wind linear in t, x and y: trilinear interpolation must reproduce it exactly."""
    u = -4.0 + 1e-3 * t + 5e-4 * x - 3e-4 * y
    v = -6.0 - 2e-3 * t + 1e-4 * x + 6e-4 * y
    return u, v


def write_uv(path, dims=("time", "y", "x"), descending_y=False, cf_dates=True):
    """A CF file: u/v by standard name, time as CF dates (or seconds), x/y in metres, any dim order."""
    TT, YY, XX = np.meshgrid(T, Y, X, indexing="ij")
    u, v = linear_uv(TT, YY * 0 + XX, YY)
    y = Y.copy()
    if descending_y:
        u, v, y = u[:, ::-1], v[:, ::-1], y[::-1]
    base = {"time": 0, "y": 1, "x": 2}
    order = [base[d] for d in dims]
    u, v = np.transpose(u, order), np.transpose(v, order)
    if cf_dates:
        time = pd.Timestamp("2026-07-01T12:00:00") + pd.to_timedelta(T, unit="s")
        tattrs = {}
    else:
        time, tattrs = T, {"units": "s", "standard_name": "time"}
    ds = xr.Dataset(
        {
            "uwind": (dims, u, {"standard_name": "eastward_wind", "units": "m s-1"}),
            "vwind": (dims, v, {"standard_name": "northward_wind", "units": "m s-1"}),
        },
        coords={
            "time": ("time", time, tattrs),
            "x": ("x", X, {"units": "m", "standard_name": "projection_x_coordinate"}),
            "y": ("y", y, {"units": "m", "standard_name": "projection_y_coordinate"}),
        },
    )
    ds.to_netcdf(path)
    return path


def expected(t, x, y):
    u, v = linear_uv(t, x, y)
    return np.hypot(u, v), np.mod(np.arctan2(-u, -v), 2 * np.pi)


@pytest.mark.parametrize(
    "dims,desc,dates",
    [(("time", "y", "x"), False, True), (("x", "time", "y"), True, True), (("y", "x", "time"), False, False)],
)
def test_netcdf_round_trip_at_and_between_nodes(tmp_path, dims, desc, dates):
    """Values at the nodes come back exactly; between nodes, trilinear in (t, y, x) on u/v."""
    path = write_uv(tmp_path / "w.nc", dims, desc, dates)
    spec = {"kind": "gridded", "file": str(path)}
    if dates:
        spec["start_time"] = "2026-07-01T12:00:00Z"
    f = build_wind(spec)
    TT, YY, XX = np.meshgrid(T, Y, X, indexing="ij")
    got = f.sample(TT, XX, YY)
    want = expected(TT, XX, YY)
    assert np.allclose(got[0], want[0], rtol=0, atol=1e-12) and np.allclose(got[1], want[1], atol=1e-12)
    r = np.random.default_rng(0)
    t, x, y = r.uniform(0, 1200, 500), r.uniform(-1000, 2000, 500), r.uniform(-500, 1000, 500)
    got = f.sample(t, x, y)
    want = expected(t, x, y)
    assert np.allclose(got[0], want[0], atol=1e-12) and np.allclose(got[1], want[1], atol=1e-12)


def test_direction_is_interpolated_through_u_v_not_angles(tmp_path):
    """Halfway between a 350° and a 10° wind of equal speed is 0° (not 180°), and a bit weaker."""
    spd, d = 5.0, np.radians([350.0, 10.0])
    u = (-spd * np.sin(d))[None, None, :].repeat(2, axis=1)
    v = (-spd * np.cos(d))[None, None, :].repeat(2, axis=1)
    ds = xr.Dataset(
        {
            "u": (("time", "y", "x"), u, {"standard_name": "eastward_wind", "units": "m s-1"}),
            "v": (("time", "y", "x"), v, {"standard_name": "northward_wind", "units": "m s-1"}),
        },
        coords={"time": ("time", [0.0], {"units": "s"}), "x": [0.0, 100.0], "y": [0.0, 100.0]},
    )
    ds.to_netcdf(tmp_path / "d.nc")
    f = build_wind({"kind": "gridded", "file": str(tmp_path / "d.nc")})
    tws, twd = f.sample(0.0, 50.0, 50.0)
    assert abs((float(np.degrees(twd)) + 180.0) % 360.0 - 180.0) < 1e-9
    assert tws == pytest.approx(5.0 * math.cos(math.radians(10.0)))


def test_speed_and_from_direction_in_knots(tmp_path):
    """wind_speed in knots and wind_from_direction in degrees (CF names) are converted to SI u/v."""
    sp = np.full((2, 2, 2), 10.0)
    dr = np.full((2, 2, 2), 45.0)
    ds = xr.Dataset(
        {
            "ws": (("time", "lat_m", "lon_m"), sp, {"standard_name": "wind_speed", "units": "knots"}),
            "wd": (
                ("time", "lat_m", "lon_m"),
                dr,
                {"standard_name": "wind_from_direction", "units": "degree"},
            ),
        },
        coords={
            "time": ("time", [0.0, 3600.0], {"units": "s", "axis": "T"}),
            "lat_m": ("lat_m", [0.0, 500.0], {"axis": "Y", "units": "m"}),
            "lon_m": ("lon_m", [0.0, 500.0], {"axis": "X", "units": "m"}),
        },
    )
    ds.to_netcdf(tmp_path / "k.nc")
    f = build_wind({"kind": "gridded", "file": str(tmp_path / "k.nc")})
    tws, twd = f.sample(1800.0, 250.0, 250.0)
    assert tws == pytest.approx(10 * KNOT) and np.degrees(twd) == pytest.approx(45.0)


def test_lat_lon_grid_projected_to_the_course_frame(tmp_path):
    """A lat/lon grid (descending latitude, 0-360 longitudes) around an origin: the wind at the course
    point of a grid node is that node's wind; a wind varying with longitude is east-west in x."""
    lat = np.array([45.02, 45.0, 44.98])
    lon = np.array([359.97, 359.99, 0.01, 0.03])  # straddles the meridian, written as 0-360
    lon_signed = np.where(lon > 180, lon - 360, lon)
    u = np.broadcast_to(-3.0 - 50.0 * lon_signed[None, None, :], (1, 3, 4)).copy()
    v = np.full((1, 3, 4), -4.0)
    ds = xr.Dataset(
        {
            "u10": (
                ("time", "latitude", "longitude"),
                u,
                {"standard_name": "eastward_wind", "units": "m s-1"},
            ),
            "v10": (
                ("time", "latitude", "longitude"),
                v,
                {"standard_name": "northward_wind", "units": "m s-1"},
            ),
        },
        coords={
            "time": pd.to_datetime(["2026-07-01T12:00"]),
            "latitude": ("latitude", lat, {"units": "degrees_north"}),
            "longitude": ("longitude", lon, {"units": "degrees_east"}),
        },
    )
    ds.to_netcdf(tmp_path / "ll.nc")
    f = build_wind(
        {"kind": "gridded", "file": str(tmp_path / "ll.nc"), "origin_lat_deg": 45.0, "origin_lon_deg": 0.0}
    )
    # 0.01° of longitude at 45°N is ~786.8 m east; the wind there has u = -3 - 0.5
    tws, twd = f.sample(0.0, 786.8, 0.0)
    assert tws == pytest.approx(math.hypot(-3.5, -4.0), abs=2e-3)
    tws0, _ = f.sample(0.0, 0.0, 0.0)
    assert tws0 == pytest.approx(5.0, abs=1e-6)
    with pytest.raises(ConfigError, match="origin_lat_deg"):
        build_wind({"kind": "gridded", "file": str(tmp_path / "ll.nc")})


def test_missing_variables_and_uncovered_box_are_clear_errors(tmp_path):
    ds = xr.Dataset({"temp": (("x", "y"), np.zeros((2, 2)))}, coords={"x": [0.0, 1.0], "y": [0.0, 1.0]})
    ds.to_netcdf(tmp_path / "bad.nc")
    with pytest.raises(
        ConfigError, match=r"wind\.file = \['temp'\]: expected variables with CF standard_name"
    ):
        build_wind({"kind": "gridded", "file": str(tmp_path / "bad.nc")})
    with pytest.raises(ConfigError, match=r"wind\.file = .*nope\.nc.*existing NetCDF-CF or GRIB file"):
        build_wind({"kind": "gridded", "file": str(tmp_path / "nope.nc")})
    path = write_uv(tmp_path / "w.nc", cf_dates=False)
    with pytest.raises(ConfigError, match=r"covering the course box x \[-1000\.0, 2500\.0\] m"):
        build_wind({"kind": "gridded", "file": str(path)}, box=(-1000.0, 2500.0, 0.0, 500.0))
    f = build_wind({"kind": "gridded", "file": str(path)}, box=(-900.0, 1900.0, -400.0, 900.0, 0.0, 1200.0))
    out = sample(f.bank, 0, 100.0, 2500.0, 0.0)
    assert math.isnan(out[0]) and math.isnan(out[1])  # outside the grid: NaN, never a clamped wind


def test_read_grid_axes_sorted(tmp_path):
    path = write_uv(tmp_path / "w.nc", descending_y=True, cf_dates=False)
    g = read_grid(path)
    assert np.all(np.diff(g.y) > 0) and g.u.shape == (3, 3, 4)


def test_gridded_base_plus_perturbations_and_mixed_bank(tmp_path):
    """A gridded base sums with perturbations (here a +10° step), and a bank mixing a grid with a steady
    field gives each field its own values."""
    from layline.wind import build_bank

    path = write_uv(tmp_path / "w.nc", cf_dates=False)
    shifted = build_wind(
        {
            "kind": "gridded",
            "file": str(path),
            "components": [{"kind": "schedule", "changes": [{"time_s": 600.0, "dtwd_deg": 10.0}]}],
        }
    )
    t, x, y = np.array([100.0, 700.0]), np.array([300.0, -200.0]), np.array([50.0, 400.0])
    tws, twd = shifted.sample(t, x, y)
    want_s, want_d = expected(t, x, y)
    assert np.allclose(tws, want_s, atol=1e-12)
    assert np.allclose(np.degrees(np.mod(twd - want_d + np.pi, 2 * np.pi) - np.pi), [0.0, 10.0], atol=1e-9)
    steady = build_wind({"tws_kn": 7.0, "twd_deg": 33.0})
    bank = build_bank([steady, shifted])
    for i in range(2):
        assert sample(bank, 1, t[i], x[i], y[i]) == (tws[i], twd[i])
        assert sample(bank, 0, t[i], x[i], y[i]) == pytest.approx((7.0 * KNOT, math.radians(33.0)))


def test_grib_needs_the_grib_extra(tmp_path, monkeypatch):
    """GRIB goes through cfgrib (optional extra); without it the error says what to install (cfgrib hidden
    here, so the test runs whether or not the extra is installed)."""
    monkeypatch.setitem(sys.modules, "cfgrib", None)  # import cfgrib -> ImportError
    p = tmp_path / "w.grib2"
    p.write_bytes(b"GRIB")
    with pytest.raises(ConfigError, match=r"wind\.file = .*w\.grib2.*pip install 'layline\[grib\]'"):
        build_wind({"kind": "gridded", "file": str(p)})


def test_units_of_axes_and_dimensions_without_coordinates(tmp_path):
    """x/y in km and time in hours are converted; a dimension without coordinate values is an error
    (not silently taken as 0, 1, 2 ... metres)."""
    u = np.full((2, 2, 2), -3.0)
    v = np.stack([np.full((2, 2), -4.0), np.full((2, 2), -8.0)])
    attrs_u = {"standard_name": "eastward_wind", "units": "m s-1"}
    attrs_v = {"standard_name": "northward_wind", "units": "m s-1"}
    ds = xr.Dataset(
        {"u": (("time", "y", "x"), u, attrs_u), "v": (("time", "y", "x"), v, attrs_v)},
        coords={
            "time": ("time", [0.0, 1.0], {"units": "hours"}),
            "x": ("x", [0.0, 2.0], {"units": "km"}),
            "y": ("y", [0.0, 2.0], {"units": "km"}),
        },
    )
    ds.to_netcdf(tmp_path / "km.nc")
    f = build_wind({"kind": "gridded", "file": str(tmp_path / "km.nc")})
    tws, _ = f.sample(1800.0, 1500.0, 1900.0)  # half an hour in: v halfway between -4 and -8
    assert tws == pytest.approx(math.hypot(3.0, 6.0))
    assert math.isnan(f.sample(0.0, 2500.0, 0.0)[0])
    ds2 = xr.Dataset(
        {"u": (("time", "y", "x"), u, attrs_u), "v": (("time", "y", "x"), v, attrs_v)},
        coords={"time": ("time", [0.0, 60.0], {"units": "s"})},
    )
    ds2.to_netcdf(tmp_path / "nocoord.nc")
    with pytest.raises(ConfigError, match=r"dimension 'y'.*expected coordinate values along every dimension"):
        build_wind({"kind": "gridded", "file": str(tmp_path / "nocoord.nc")})


def write_direction_grid(path, twd_deg, times=(0.0, 3600.0), tws=6.0, half=8000.0):
    """A grid uniform in space, from ``twd_deg[k]`` at ``times[k]`` (plain seconds), 5 x 5 nodes."""
    d = np.radians(np.asarray(twd_deg, dtype=float))[:, None, None] * np.ones((1, 5, 5))
    axis = np.linspace(-half, half, 5)
    ds = xr.Dataset(
        {
            "u": (("time", "y", "x"), -tws * np.sin(d), {"standard_name": "eastward_wind", "units": "m s-1"}),
            "v": (("time", "y", "x"), -tws * np.cos(d), {"standard_name": "northward_wind", "units": "m s-1"}),
        },
        coords={"time": ("time", list(times), {"units": "s"}), "x": ("x", axis, {"units": "m"}),
                "y": ("y", axis, {"units": "m"})},
    )
    ds.to_netcdf(path)
    return path


def _gridded_scenario(path, course):
    from layline import scenario

    return scenario.scenario_from_dict(
        {"simulation": {"duration_s": 600.0}, "wind": {"kind": "gridded", "file": str(path)}, "course": course,
         "boats": [{"name": "A", "yacht": "yd41"}, {"name": "B", "yacht": "acc-v5"}]})


@pytest.mark.parametrize("course", [{"kind": "upwind_beat", "leg_nm": 0.4},
                                    {"kind": "windward_leeward", "leg_nm": 0.4, "laps": 1}])
def test_a_gridded_wind_without_twd_lays_the_course_to_the_grids_wind_at_the_start(tmp_path, course):
    """No tws/twd with a gridded wind: the course is laid to the grid's wind at t = 0 over the course
    (230 deg; the grid veers to 260 deg an hour later, so its mean over all times, 245 deg, is wrong),
    not to 0 deg (it was: the beat became a broad reach with the boats on the course side of the line)."""
    from layline import scenario
    from layline.course import bearing_distance

    path = write_direction_grid(tmp_path / "sw.nc", [230.0, 260.0])
    c = scenario.check(_gridded_scenario(path, course))
    assert math.degrees(c.model.twd) == pytest.approx(230.0, abs=1e-6)
    brg, dist = bearing_distance(c.model, 1, *c.model.wp[0, 7:9])  # start line centre to the windward mark
    assert math.degrees(brg) == pytest.approx(230.0, abs=1e-6) and dist == pytest.approx(0.4 * 1852.0)
    # a course table's own twd_deg still rules
    c = scenario.check(_gridded_scenario(path, {**course, "twd_deg": 200.0}))
    assert math.degrees(c.model.twd) == pytest.approx(200.0)


def test_grid_mean_wind_at_a_time_over_a_box(tmp_path):
    g = read_grid(write_direction_grid(tmp_path / "w.nc", [230.0, 260.0]))
    spd, twd = g.mean_wind_at(1800.0, (-500.0, 500.0, -500.0, 500.0))
    assert spd == pytest.approx(6.0 * math.cos(math.radians(15.0))) and math.degrees(twd) == pytest.approx(245.0)
    assert g.mean_wind_at(0.0, (100.0, 100.0, 200.0, 200.0), n=1)[1] == pytest.approx(math.radians(230.0))
    assert g.mean_wind_at(-10.0) is None and g.mean_wind_at(0.0, (9000.0, 9500.0, 0.0, 10.0)) is None
    path = write_uv(tmp_path / "lin.nc", cf_dates=False)  # the numpy sampler equals the compiled one
    lin = read_grid(path)
    f = build_wind({"kind": "gridded", "file": str(path)})
    t, x, y = 700.0, np.array([-900.0, 30.0, 1700.0]), np.array([-400.0, 20.0, 900.0])
    u, v = lin.uv_at(t, x, y)
    tws, twd = f.sample(t, x, y)
    assert np.allclose(np.hypot(u, v), tws) and np.allclose(np.mod(np.arctan2(-u, -v), 2 * np.pi), twd)


@pytest.mark.parametrize("case", ["missing", "not_netcdf", "uncovered"])
def test_validate_reads_the_gridded_file_as_race_does(tmp_path, capsys, case):
    """``layline validate`` opens the wind file and builds the course and the wind as ``layline race``
    does: a missing file, one that is not NetCDF and a grid short of the course are one line each (exit
    2) from both, naming wind.file, its value and what was expected (race's message for a file that is
    not NetCDF ran to three lines, xarray's)."""
    import tomli_w

    from layline import scenario
    from layline.cli import main

    wind_file = {"missing": tmp_path / "nope.nc", "not_netcdf": tmp_path / "w.nc",
                 "uncovered": write_direction_grid(tmp_path / "small.nc", [230.0, 230.0], half=300.0)}[case]
    if case == "not_netcdf":
        wind_file.write_text("this is not a NetCDF file\n")
    needle = {"missing": f"wind.file = '{wind_file}': expected an existing NetCDF-CF or GRIB file",
              "not_netcdf": f"wind.file = '{wind_file}': expected a readable NetCDF-CF file (no installed reader",
              "uncovered": "wind.file = "}[case]
    p = tmp_path / "s.toml"
    p.write_text(tomli_w.dumps({"wind": {"kind": "gridded", "file": str(wind_file)},
                                "course": {"kind": "upwind_beat", "leg_nm": 0.4},
                                "boats": [{"name": "A", "yacht": "yd41"}]}))
    rc = main(["validate", str(p)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith(f"error: {p}: ") and needle in err[0], err
    if case == "uncovered":
        assert "expected a grid covering the course box" in err[0]
    with pytest.raises(ConfigError) as info:
        scenario.build(scenario.load(p))
    assert "\n" not in str(info.value) and str(info.value) in err[0]


def test_a_relative_wind_file_is_found_next_to_the_scenario(tmp_path, monkeypatch):
    """A scenario that names its grid by a relative path works from any working directory: the path is
    taken from the scenario file's directory (it was taken from the working directory)."""
    import tomli_w

    from layline import scenario

    d = tmp_path / "race"
    d.mkdir()
    write_direction_grid(d / "wind.nc", [230.0, 230.0])
    p = d / "s.toml"
    p.write_text(tomli_w.dumps({"wind": {"kind": "gridded", "file": "wind.nc"},
                                "course": {"kind": "upwind_beat", "leg_nm": 0.4},
                                "boats": [{"name": "A", "yacht": "yd41"}]}))
    monkeypatch.chdir(tmp_path)
    race = scenario.build(scenario.load(p))
    assert race.course.model.twd == pytest.approx(math.radians(230.0), abs=1e-6)
