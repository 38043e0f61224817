"""Weather files: wind from NetCDF-CF and GRIB into the gridded course-frame wind field, and a CF writer.

Reading (``read_weather``) opens the file with ``layline.wind.gridded.open_wind_file``, the one
opener of weather files (also the scenario's ``wind.file``), and hands the dataset to
``layline.wind.gridded.grid_from_dataset``, the one reader of CF wind grids; everything about
variables, grid order, units, descending or 0-360 axes and the lat/lon projection lives there
(formats-and-conventions.md §1.3):

* NetCDF-CF: ``eastward_wind``/``northward_wind`` or ``wind_speed``/``wind_from_direction`` by
  ``standard_name`` (or named), dimensions in any order, time as CF dates (or plain seconds),
  x/y in metres of the course frame or latitude/longitude around a geographic origin;
* GRIB 1/2 (``.grib``, ``.grb``, ``.grib2``, ``.grb2``) through cfgrib, the optional ``grib`` extra
  (``pip install 'layline[grib]'``), opened at 10 m above ground (``u10``/``v10``).

The geographic origin places the course frame on a lat/lon grid: ``origin=(lat_deg, lon_deg)`` or a
``layline.io.tracks.GeoOrigin``. Times become seconds from ``start_time`` (ISO 8601 UTC); without
it a ``GeoOrigin``'s start time is used when the file's times are dates, else the file's first time
is t = 0. Every error is one ``ConfigError`` line that starts with the file's path.

Writing (``wind_dataset``, ``write_wind_netcdf``) produces the CF layout the reader accepts, from a
course-frame ``Grid``, a built ``WindField`` (its grid, or sampled on given axes) or plain arrays.
SI inside; the file holds m s-1, degrees and CF dates, as CF asks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from layline.errors import ConfigError
from layline.files import write_with
from layline.wind.field import WindField
from layline.wind.gridded import Grid, grid_from_dataset, open_wind_file

# --- reading --------------------------------------------------------------------------------


def _origin(origin) -> tuple[float | None, float | None, datetime | None]:
    if origin is None:
        return None, None, None
    if hasattr(origin, "lat_deg") and hasattr(origin, "lon_deg"):
        return float(origin.lat_deg), float(origin.lon_deg), getattr(origin, "start_utc", None)
    try:
        lat, lon = (float(v) for v in origin)
    except (TypeError, ValueError):
        raise ConfigError(
            f"origin = {origin!r}: expected (latitude, longitude) in degrees or a GeoOrigin"
        ) from None
    if not (math.isfinite(lat) and -90.0 <= lat <= 90.0 and math.isfinite(lon)):
        raise ConfigError(f"origin = {origin!r}: expected a latitude within -90..90° and a finite longitude")
    return lat, lon, None


def _has_dates(ds: xr.Dataset) -> bool:
    return any(np.issubdtype(ds[c].dtype, np.datetime64) for c in ds.coords)


def _iso(when) -> str | None:
    if when is None:
        return None
    if isinstance(when, datetime):
        if when.tzinfo is not None:
            when = when.astimezone(UTC).replace(tzinfo=None)
        return when.isoformat()
    return str(when)


def grid_from_weather(
    ds: xr.Dataset,
    *,
    origin=None,
    start_time=None,
    u_var: str | None = None,
    v_var: str | None = None,
    speed_var: str | None = None,
    direction_var: str | None = None,
    box=None,
    where: str = "wind",
    name: str | None = None,
) -> Grid:
    """A course-frame ``Grid`` from an open weather dataset (see ``read_weather``); no file prefix.

    name: how the coverage error names the grid (default: the file's ``source`` encoding, if any).
    """
    lat, lon, start = _origin(origin)
    if start_time is None and start is not None and _has_dates(ds):
        start_time = start
    grid = grid_from_dataset(
        ds,
        origin_lat_deg=lat,
        origin_lon_deg=lon,
        start_time=_iso(start_time),
        u_var=u_var,
        v_var=v_var,
        speed_var=speed_var,
        direction_var=direction_var,
        where=where,
    )
    if box is not None:
        if name is None and ds.encoding.get("source"):
            name = Path(ds.encoding["source"]).name
        grid.check_covers(box, where=f"{where}.file", name=name)
    return grid


def read_weather(
    path: str | Path,
    origin=None,
    start_time=None,
    *,
    grib_filter: Mapping | None = None,
    where: str = "wind",
    **kw,
) -> Grid:
    """Read the wind of a NetCDF-CF or GRIB file into a course-frame ``Grid`` (t [s], y, x [m], u, v [m/s]).

    origin: (lat_deg, lon_deg) or a ``GeoOrigin``, needed for a lat/lon grid. start_time: the UTC
    time of t = 0 (ISO 8601 string or aware datetime); default the GeoOrigin's start when the file
    has dates, else the file's first time. grib_filter: cfgrib ``filter_by_keys`` for a GRIB file
    (default 10 m above ground). ``kw`` as for :func:`grid_from_weather`: u_var/v_var or
    speed_var/direction_var name the variables when their CF standard names are missing; box:
    (xmin, xmax, ymin, ymax[, tmin, tmax]) [m, s] the grid must cover. A problem is a
    ``ConfigError`` whose line starts with the path, then the place (``wind.file``,
    ``wind.origin_lat_deg``, ...) and what was expected.
    """
    p = Path(path)
    try:
        ds = open_wind_file(p, f"{where}.file", grib_filter=grib_filter)
        return grid_from_weather(ds, origin=origin, start_time=start_time, where=where, name=p.name, **kw)
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None


# --- writing --------------------------------------------------------------------------------


def _start(start_utc) -> np.datetime64 | None:
    if start_utc is None:
        return None
    if isinstance(start_utc, datetime):
        if start_utc.tzinfo is None:
            raise ConfigError(f"start_utc = {start_utc!r}: expected an aware UTC time (tzinfo)")
        start_utc = start_utc.astimezone(UTC).replace(tzinfo=None).isoformat()
    text = str(start_utc).strip()
    if text.endswith("Z"):
        text = text[:-1]
    elif text.endswith("+00:00"):
        text = text[:-6]
    try:
        return np.datetime64(text, "ns")
    except ValueError:
        raise ConfigError(
            f"start_utc = {start_utc!r}: expected ISO 8601 UTC, e.g. 2026-07-01T12:00:00Z"
        ) from None


def _arrays_from(data, t, x, y) -> dict:
    """Normalise the writer's input into a dict of numpy arrays (see ``wind_dataset``)."""
    if isinstance(data, WindField):
        if t is None and x is None and y is None:
            if data.grid is None:
                raise ConfigError(
                    "wind field: not gridded: give the axes t, x, y [s, m] to sample it on"
                )
            data = data.grid
        else:
            if t is None or x is None or y is None:
                raise ConfigError("wind field: give all three axes t, x, y [s, m] to sample it on")
            tt, yy, xx = (np.asarray(a, float) for a in (t, y, x))
            T, Y, X = np.meshgrid(tt, yy, xx, indexing="ij")
            tws, twd = data.sample(T, X, Y)
            return {"time": tt, "y": yy, "x": xx, "u": -tws * np.sin(twd), "v": -tws * np.cos(twd)}
    if isinstance(data, Grid):
        return {"time": data.t, "y": data.y, "x": data.x, "u": data.u, "v": data.v}
    if isinstance(data, Mapping):
        out = {("time" if k == "t" else k): v for k, v in data.items()}
        allowed = {"time", "x", "y", "lat", "lon", "u", "v", "speed", "direction"}
        extra = sorted(set(out) - allowed)
        if extra:
            raise ConfigError(f"wind arrays: unknown keys {extra}: expected {sorted(allowed)}")
        return out
    raise ConfigError(
        f"wind data = {type(data).__name__}: expected a Grid, a WindField or a mapping of arrays"
    )


def wind_dataset(
    data,
    *,
    start_utc=None,
    origin=None,
    speed_direction: bool = False,
    t=None,
    x=None,
    y=None,
    title: str = "layline wind field",
) -> xr.Dataset:
    """A CF-1.8 wind dataset with dims (time, y, x) or (time, lat, lon).

    data: a course-frame ``Grid``; a ``WindField`` (its grid, or sampled on the axes ``t``, ``x``,
    ``y`` [s, m]); or a mapping with ``time`` (seconds since the start, or datetime64), either
    ``x``/``y`` [m, course frame] or ``lat``/``lon`` [deg], and either ``u``/``v`` [m/s, toward
    east/north] or ``speed`` [m/s] and ``direction`` [deg, where the wind comes FROM], each of shape
    (time, y|lat, x|lon). start_utc: the UTC time of t = 0; the time axis is then written as CF
    dates (``seconds since start``), else as plain seconds (units ``s``, race time). origin:
    (lat_deg, lon_deg) of an x/y grid, recorded as a CF ``azimuthal_equidistant`` grid mapping.
    speed_direction: write ``wind_speed`` + ``wind_from_direction`` instead of u/v.
    """
    a = _arrays_from(data, t, x, y)
    geo = "lat" in a or "lon" in a
    ykey, xkey = ("lat", "lon") if geo else ("y", "x")
    for k in ("time", ykey, xkey):
        if k not in a:
            raise ConfigError(f"wind arrays: no {k!r}: expected time and x/y or lat/lon axes")
    time = np.asarray(a["time"])
    ya = np.asarray(a[ykey], float)
    xa = np.asarray(a[xkey], float)
    shape = (time.size, ya.size, xa.size)
    if "u" in a and "v" in a:
        u, v = np.asarray(a["u"], float), np.asarray(a["v"], float)
    elif "speed" in a and "direction" in a:
        spd = np.asarray(a["speed"], float)
        d = np.radians(np.asarray(a["direction"], float))
        u, v = -spd * np.sin(d), -spd * np.cos(d)
    else:
        raise ConfigError("wind arrays: expected u and v, or speed and direction")
    for name, arr in (("u", u), ("v", v)):
        if arr.shape != shape:
            raise ConfigError(
                f"wind arrays: {name} has shape {arr.shape}: expected (time, {ykey}, {xkey}) = {shape}"
            )
    dims = ("time", ykey, xkey)
    start = _start(start_utc)
    if np.issubdtype(time.dtype, np.datetime64):
        tvals, tattrs = time.astype("datetime64[ns]"), {"standard_name": "time", "axis": "T"}
        tenc = {"units": f"seconds since {str(start or time.astype('datetime64[s]')[0])}", "dtype": "float64"}
    elif start is not None:
        secs = np.asarray(time, float)
        tvals = start + np.round(secs * 1e9).astype("timedelta64[ns]")
        tattrs = {"standard_name": "time", "axis": "T"}
        tenc = {"units": f"seconds since {str(start.astype('datetime64[s]'))}", "dtype": "float64"}
    else:
        tvals = np.asarray(time, float)
        tattrs = {"units": "s", "long_name": "time since the race start", "axis": "T"}
        tenc = {}
    if geo:
        coords = {
            "lat": ("lat", ya, {"standard_name": "latitude", "units": "degrees_north", "axis": "Y"}),
            "lon": ("lon", xa, {"standard_name": "longitude", "units": "degrees_east", "axis": "X"}),
        }
    else:
        coords = {
            "y": ("y", ya, {"standard_name": "projection_y_coordinate", "units": "m", "axis": "Y",
                            "long_name": "course frame, north"}),
            "x": ("x", xa, {"standard_name": "projection_x_coordinate", "units": "m", "axis": "X",
                            "long_name": "course frame, east"}),
        }
    coords["time"] = ("time", tvals, tattrs)
    ds = xr.Dataset(coords=coords)
    mapping = {}
    if not geo and origin is not None:
        lat0, lon0, _ = _origin(origin)
        ds["crs"] = ((), np.int32(0), {
            "grid_mapping_name": "azimuthal_equidistant",
            "latitude_of_projection_origin": lat0,
            "longitude_of_projection_origin": lon0,
            "false_easting": 0.0,
            "false_northing": 0.0,
            "reference_ellipsoid_name": "WGS84",
        })
        mapping = {"grid_mapping": "crs"}
    if speed_direction:
        spd = np.hypot(u, v)
        ds["wind_speed"] = (dims, spd, {"standard_name": "wind_speed", "units": "m s-1", **mapping})
        ds["wind_from_direction"] = (dims, np.mod(np.degrees(np.arctan2(-u, -v)), 360.0), {
            "standard_name": "wind_from_direction", "units": "degree",
            "long_name": "where the wind comes from, clockwise from north", **mapping})
    else:
        ds["u"] = (dims, u, {"standard_name": "eastward_wind", "units": "m s-1", **mapping})
        ds["v"] = (dims, v, {"standard_name": "northward_wind", "units": "m s-1", **mapping})
    ds.attrs.update(Conventions="CF-1.8", title=title, source="layline")
    if tenc:
        ds["time"].encoding.update(tenc)
    return ds


def write_wind_netcdf(data, path: str | Path, **kw) -> Path:
    """Write a wind field in CF layout to NetCDF-4 (see ``wind_dataset`` for ``data`` and the options)."""
    ds = wind_dataset(data, **kw)
    enc = {v: {"zlib": True, "complevel": 1} for v in ds.data_vars if ds[v].ndim == 3}
    enc.update({c: {"_FillValue": None} for c in ds.coords})  # CF: coordinates have no missing values
    return write_with(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4", encoding=enc), "the wind file")
