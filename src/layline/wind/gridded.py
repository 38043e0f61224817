"""Gridded wind: a NetCDF-CF (t, x, y) field read into the regular course-frame grid the sampler needs.

What is accepted (formats-and-conventions.md §1.3):

* variables by CF ``standard_name``: ``eastward_wind`` + ``northward_wind`` (air velocity, m s-1), or
  ``wind_speed`` + ``wind_from_direction`` (m s-1 or knots; degrees clockwise from north, where the
  wind comes FROM); or named explicitly;
* coordinates in any dimension order: time (CF dates, decoded by xarray, or plain seconds; optional:
  a grid without time is steady), and either x/y in metres of the course frame (x east, y north) or
  latitude/longitude with a geographic origin. Lat/lon grids are projected with pyproj onto an
  azimuthal equidistant plane centred on the origin and resampled (bilinear in lat/lon) onto a
  regular x/y grid with as many nodes inside the projected data; descending axes and 0-360
  longitudes are handled. The east/north components are kept as they are (the grid convergence of
  the local plane, under 0.01° per km at mid latitudes, is ignored);
* x/y in m or km; plain numeric time in s, min or h; every dimension needs coordinate values;
* size-one extra dimensions (a height level) are dropped; any other extra dimension is an error;
* GRIB files (``.grib``, ``.grb``, ``.grib2``, ``.grb2``) through cfgrib, if installed (the ``grib`` extra).

Times become seconds from ``start_time`` (ISO 8601, UTC) or, without it, from the first time of the
file. All values are stored as u (east) and v (north) [m/s] on (t, y, x), so the sampler
interpolates velocity components, never angles.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from layline.errors import ConfigError, field_error
from layline.units import KNOT

if TYPE_CHECKING:  # xarray is imported where a file is read: building a steady wind needs none of it
    import xarray as xr

log = logging.getLogger(__name__)

GRID_SPEED_MAX = 75.0  # [m/s] the fastest surface wind a weather file may hold (a category-5 hurricane's 70)

_SPEED_UNITS = {
    "m s-1": 1.0,
    "m/s": 1.0,
    "m s**-1": 1.0,
    "m.s-1": 1.0,
    "meter second-1": 1.0,
    "meters/second": 1.0,
    "knot": KNOT,
    "knots": KNOT,
    "kt": KNOT,
    "kn": KNOT,
}
_LEN_UNITS = {"m": 1.0, "metre": 1.0, "meter": 1.0, "metres": 1.0, "meters": 1.0, "km": 1000.0}
_TIME_UNITS = {
    "s": 1.0,
    "sec": 1.0,
    "second": 1.0,
    "seconds": 1.0,
    "min": 60.0,
    "minute": 60.0,
    "minutes": 60.0,
    "h": 3600.0,
    "hour": 3600.0,
    "hours": 3600.0,
}
_DIR_UNITS = {
    "degree": np.pi / 180,
    "degrees": np.pi / 180,
    "degrees_true": np.pi / 180,
    "deg": np.pi / 180,
    "degree_true": np.pi / 180,
    "rad": 1.0,
    "radian": 1.0,
    "radians": 1.0,
}


@dataclass(frozen=True)
class Grid:
    """A regular course-frame wind grid: axes t [s], y [m], x [m] (increasing), u, v [m/s] on (t, y, x)."""

    t: np.ndarray
    y: np.ndarray
    x: np.ndarray
    u: np.ndarray
    v: np.ndarray

    def mean_wind(self) -> tuple[float, float]:
        """Vector-mean wind: (speed [m/s], direction [rad, from])."""
        mu = float(np.mean(self.u))
        mv = float(np.mean(self.v))
        return float(np.hypot(mu, mv)), float(np.mod(np.arctan2(-mu, -mv), 2 * np.pi))

    def uv_at(self, t: float, x, y) -> tuple[np.ndarray, np.ndarray]:
        """The air velocity (u, v) [m/s] at time t [s] and points (x, y) [m]: trilinear, as the compiled
        sampler interpolates the grid (``layline.wind.bank``); NaN outside the grid's box or times."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))

        def cell(axis, v):
            i = np.clip(np.searchsorted(axis, v, side="right") - 1, 0, axis.size - 2)
            return i, (v - axis[i]) / (axis[i + 1] - axis[i]), (v < axis[0]) | (v > axis[-1])

        ix, wx, out_x = cell(self.x, x)
        iy, wy, out_y = cell(self.y, y)
        if self.t.size == 1:
            slices = [(0, 1.0)]
        elif not self.t[0] <= t <= self.t[-1]:
            nan = np.full(x.shape, np.nan)
            return nan, nan.copy()
        else:
            it, wt, _ = cell(self.t, np.asarray(float(t)))
            slices = [(int(it), 1.0 - float(wt)), (int(it) + 1, float(wt))]
        res = []
        for comp in (self.u, self.v):
            acc = np.zeros(x.shape)
            for k, f in slices:
                g = comp[k]
                acc += f * ((1 - wy) * ((1 - wx) * g[iy, ix] + wx * g[iy, ix + 1])
                            + wy * ((1 - wx) * g[iy + 1, ix] + wx * g[iy + 1, ix + 1]))
            acc[out_x | out_y] = np.nan
            res.append(acc)
        return res[0], res[1]

    def mean_wind_at(self, t: float, box=None, n: int = 9) -> tuple[float, float] | None:
        """Vector-mean wind (speed [m/s], direction [rad, from]) at time t [s] over box = (xmin, xmax,
        ymin, ymax) [m] (a point when xmin = xmax and ymin = ymax; None: the grid's box), sampled on an
        n x n lattice; None when no point of it is inside the grid at time t."""
        xmin, xmax, ymin, ymax = box[:4] if box is not None else (self.x[0], self.x[-1], self.y[0], self.y[-1])
        X, Y = np.meshgrid(np.linspace(xmin, xmax, n), np.linspace(ymin, ymax, n))
        u, v = self.uv_at(t, X, Y)
        ok = np.isfinite(u) & np.isfinite(v)
        if not ok.any():
            return None
        mu, mv = float(np.mean(u[ok])), float(np.mean(v[ok]))
        return float(np.hypot(mu, mv)), float(np.mod(np.arctan2(-mu, -mv), 2 * np.pi))

    def check_covers(self, box, where: str = "wind.file", name: object = None) -> None:
        """Raise ConfigError unless the grid covers box = (xmin, xmax, ymin, ymax[, tmin, tmax]) [m, s]."""
        xmin, xmax, ymin, ymax = box[:4]
        ok = self.x[0] <= xmin and xmax <= self.x[-1] and self.y[0] <= ymin and ymax <= self.y[-1]
        want = f"x [{xmin:.1f}, {xmax:.1f}] m, y [{ymin:.1f}, {ymax:.1f}] m"
        have = f"x [{self.x[0]:.1f}, {self.x[-1]:.1f}] m, y [{self.y[0]:.1f}, {self.y[-1]:.1f}] m"
        if len(box) > 4:
            tmin, tmax = box[4:6]
            want += f", t [{tmin:.1f}, {tmax:.1f}] s"
            have += f", t [{self.t[0]:.1f}, {self.t[-1]:.1f}] s"
            if self.t.size > 1:
                ok = ok and self.t[0] <= tmin and tmax <= self.t[-1]
        if not ok:
            raise field_error(where, name, f"a grid covering the course box {want}; it covers {have}")


def _role(ds: xr.Dataset, dim: str) -> str | None:
    var = ds[dim] if dim in ds.variables else None
    attrs = var.attrs if var is not None else {}
    std = str(attrs.get("standard_name", "")).lower()
    axis = str(attrs.get("axis", "")).upper()
    units = str(attrs.get("units", "")).lower()
    name = dim.lower()
    if var is not None and (
        np.issubdtype(var.dtype, np.datetime64) or np.issubdtype(var.dtype, np.timedelta64)
    ):
        return "time"
    if std == "time" or axis == "T" or name in ("time", "t", "valid_time", "step"):
        return "time"
    if std == "latitude" or name in ("lat", "latitude") or units in ("degrees_north", "degree_north"):
        return "lat"
    if std == "longitude" or name in ("lon", "longitude") or units in ("degrees_east", "degree_east"):
        return "lon"
    if std == "projection_x_coordinate" or axis == "X" or name == "x":
        return "x"
    if std == "projection_y_coordinate" or axis == "Y" or name == "y":
        return "y"
    return None


def _find_vars(ds, u_var, v_var, speed_var, direction_var, where):
    by_std = {}
    for name, var in ds.data_vars.items():
        std = var.attrs.get("standard_name")
        if std:
            by_std.setdefault(str(std), name)
    for given, label in (
        (u_var, "u_var"),
        (v_var, "v_var"),
        (speed_var, "speed_var"),
        (direction_var, "direction_var"),
    ):
        if given is not None and given not in ds.data_vars:
            raise field_error(
                f"{where}.{label}", given, f"a variable of the file (it has {sorted(ds.data_vars)})"
            )
    if u_var or v_var:
        if not (u_var and v_var):
            raise field_error(
                f"{where}.v_var" if u_var else f"{where}.u_var", None, "u_var and v_var together"
            )
        return "uv", u_var, v_var
    if speed_var or direction_var:
        if not (speed_var and direction_var):
            raise field_error(f"{where}.direction_var", direction_var, "speed_var and direction_var together")
        return "sd", speed_var, direction_var
    if "eastward_wind" in by_std and "northward_wind" in by_std:
        return "uv", by_std["eastward_wind"], by_std["northward_wind"]
    if "wind_speed" in by_std and "wind_from_direction" in by_std:
        return "sd", by_std["wind_speed"], by_std["wind_from_direction"]
    raise field_error(
        f"{where}.file",
        sorted(ds.data_vars),
        "variables with CF standard_name eastward_wind and northward_wind, or wind_speed and "
        "wind_from_direction (or u_var/v_var, speed_var/direction_var naming them)",
    )


def _factor(var, table, default, where):
    units = var.attrs.get("units")
    if units is None:
        log.warning("%s: variable %s has no units; taking %s", where, var.name, default)
        units = default
    key = str(units).strip().lower()
    if key not in table:
        raise field_error(f"{where}.file", f"{var.name}.units = {units}", f"one of {sorted(table)}")
    return table[key]


def _arrange(var: xr.DataArray, ds: xr.Dataset, where: str):
    """Transpose to (time, y|lat, x|lon), dropping size-one extra dims. Returns (array, roles)."""
    roles = {}
    for d in var.dims:
        r = _role(ds, d)
        if r is None or r in roles.values():
            if var.sizes[d] == 1:
                var = var.isel({d: 0})
                continue
            raise field_error(f"{where}.file", f"dimension {d!r}", "time, x/y or lat/lon coordinates (CF)")
        if d not in ds.coords:
            raise field_error(f"{where}.file", f"dimension {d!r}", "coordinate values along every dimension")
        roles[d] = r
    found = set(roles.values())
    if found >= {"x", "y"}:
        order = ["time", "y", "x"]
    elif found >= {"lat", "lon"}:
        order = ["time", "lat", "lon"]
    else:
        raise field_error(f"{where}.file", sorted(roles), "x and y (metres) or lat and lon coordinates")
    if not found <= set(order):
        raise field_error(f"{where}.file", sorted(roles), "x/y or lat/lon, not a mix")
    inv = {r: d for d, r in roles.items()}
    var = var.transpose(*[inv[r] for r in order if r in inv])
    return var, inv


def _seconds(ds, tdim, start_time, where):
    vals = ds[tdim].values if tdim in ds.variables else np.arange(ds.sizes[tdim], dtype=float)
    if np.issubdtype(vals.dtype, np.timedelta64):
        if "valid_time" in ds.coords and ds["valid_time"].dims == (tdim,):
            vals = ds["valid_time"].values
        else:
            return vals.astype("timedelta64[ns]").astype(np.int64) / 1e9
    if np.issubdtype(vals.dtype, np.datetime64):
        vals = vals.astype("datetime64[ns]")
        if start_time is not None:
            try:
                t0 = np.datetime64(str(start_time).replace("Z", "").replace("+00:00", ""), "ns")
            except ValueError:
                raise field_error(f"{where}.start_time", start_time, "an ISO 8601 UTC time") from None
        else:
            t0 = vals[0]
        return (vals - t0).astype(np.int64) / 1e9
    if start_time is not None:
        raise field_error(
            f"{where}.start_time", start_time, "no start_time: the file's time is in seconds already"
        )
    units = str(ds[tdim].attrs.get("units", "s")).strip().lower()
    if units not in _TIME_UNITS:
        raise field_error(
            f"{where}.file", f"{tdim}.units = {units}", f"CF dates or one of {sorted(_TIME_UNITS)}"
        )
    return np.asarray(vals, dtype=float) * _TIME_UNITS[units]


def _sorted_axis(a, label, where):
    """The axis sorted ascending and the order that sorts the data; error on repeats."""
    a = np.asarray(a, dtype=float)
    order = np.argsort(a, kind="stable")
    a = a[order]
    if a.size > 1 and not np.all(np.diff(a) > 0):
        raise field_error(f"{where}.file", f"{label} axis", "strictly monotonic coordinates without repeats")
    return a, order


def grid_from_dataset(
    ds: xr.Dataset,
    *,
    origin_lat_deg: float | None = None,
    origin_lon_deg: float | None = None,
    start_time: str | None = None,
    u_var: str | None = None,
    v_var: str | None = None,
    speed_var: str | None = None,
    direction_var: str | None = None,
    where: str = "wind",
) -> Grid:
    """Read a CF wind dataset into a course-frame ``Grid`` (see the module docstring)."""
    mode, a_name, b_name = _find_vars(ds, u_var, v_var, speed_var, direction_var, where)
    a, roles = _arrange(ds[a_name], ds, where)
    b, roles_b = _arrange(ds[b_name], ds, where)
    if roles_b != roles or a.shape != b.shape:
        raise field_error(f"{where}.file", f"{a_name}, {b_name}", "the two wind variables on the same grid")
    av = np.asarray(a.values, dtype=float)
    bv = np.asarray(b.values, dtype=float)
    for arr, name in ((av, a_name), (bv, b_name)):
        if not np.all(np.isfinite(arr)):
            raise field_error(
                f"{where}.file", f"{name}: {int(np.sum(~np.isfinite(arr)))} missing values", "finite values"
            )
    if mode == "uv":
        f = _factor(a, _SPEED_UNITS, "m s-1", where)
        u, v = av * f, bv * _factor(b, _SPEED_UNITS, "m s-1", where)
    else:
        spd = av * _factor(a, _SPEED_UNITS, "m s-1", where)
        if np.any(spd < 0):
            raise field_error(f"{where}.file", f"{a_name} min {float(spd.min())}", "wind speeds >= 0")
        d = bv * _factor(b, _DIR_UNITS, "degree", where)
        u, v = -spd * np.sin(d), -spd * np.cos(d)
    fastest = float(np.max(np.hypot(u, v))) if u.size else 0.0
    if fastest > GRID_SPEED_MAX:
        raise field_error(f"{where}.file", f"{a_name}, {b_name}: a wind of {fastest:.4g} m/s",
                          f"wind speeds of at most {GRID_SPEED_MAX:g} m/s at every node (a surface wind)")
    if "time" in roles:
        t = _seconds(ds, roles["time"], start_time, where)
    else:
        t = np.zeros(1)
        u, v = u[None], v[None]
    geo = "lat" in roles
    ya = np.asarray(ds[roles["lat" if geo else "y"]].values, dtype=float)
    xa = np.asarray(ds[roles["lon" if geo else "x"]].values, dtype=float)
    if not geo:
        for dim in (roles["x"], roles["y"]):
            units = str(ds[dim].attrs.get("units", "m")).strip().lower()
            if units not in _LEN_UNITS:
                raise field_error(f"{where}.file", f"{dim}.units = {units}", f"one of {sorted(_LEN_UNITS)}")
        xa = xa * _LEN_UNITS[str(ds[roles["x"]].attrs.get("units", "m")).strip().lower()]
        ya = ya * _LEN_UNITS[str(ds[roles["y"]].attrs.get("units", "m")).strip().lower()]
    if geo:
        if origin_lat_deg is None or origin_lon_deg is None:
            raise field_error(
                f"{where}.origin_lat_deg",
                origin_lat_deg,
                "the geographic origin of the course frame for a lat/lon grid",
            )
        xa = (xa - origin_lon_deg + 180.0) % 360.0 - 180.0 + origin_lon_deg
    t, ot = _sorted_axis(t, "time", where)
    ya_s, oy = _sorted_axis(ya, "y/lat", where)
    xa_s, ox = _sorted_axis(xa, "x/lon", where)
    u = u[ot][:, oy][:, :, ox]
    v = v[ot][:, oy][:, :, ox]
    if ya_s.size < 2 or xa_s.size < 2:
        raise field_error(
            f"{where}.file", f"{xa_s.size} x {ya_s.size} nodes", "at least 2 x 2 nodes in space"
        )
    if geo:
        return _project(t, ya_s, xa_s, u, v, origin_lat_deg, origin_lon_deg)
    return Grid(t=t, y=ya_s, x=xa_s, u=np.ascontiguousarray(u), v=np.ascontiguousarray(v))


def _project(t, lat, lon, u, v, lat0, lon0) -> Grid:
    from pyproj import Transformer
    from scipy.interpolate import RegularGridInterpolator

    plane = f"+proj=aeqd +lat_0={lat0} +lon_0={lon0} +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs"
    fwd = Transformer.from_crs("EPSG:4326", plane, always_xy=True)
    inv = Transformer.from_crs(plane, "EPSG:4326", always_xy=True)
    LON, LAT = np.meshgrid(lon, lat)
    X, Y = fwd.transform(LON, LAT)
    xmin, xmax = float(np.max(X[:, 0])), float(np.min(X[:, -1]))
    ymin, ymax = float(np.max(Y[0, :])), float(np.min(Y[-1, :]))
    if not (xmax > xmin and ymax > ymin):
        raise ConfigError("wind.file: the lat/lon grid does not project to a usable box around the origin")
    xs = np.linspace(xmin, xmax, lon.size)
    ys = np.linspace(ymin, ymax, lat.size)
    XS, YS = np.meshgrid(xs, ys)
    qlon, qlat = inv.transform(XS, YS)
    qlon = (qlon - lon0 + 180.0) % 360.0 - 180.0 + lon0
    pts = np.column_stack([qlat.ravel(), qlon.ravel()])
    pts[:, 0] = np.clip(pts[:, 0], lat[0], lat[-1])  # round-off at the hull edge only
    pts[:, 1] = np.clip(pts[:, 1], lon[0], lon[-1])
    uo = np.empty((t.size, lat.size, lon.size))
    vo = np.empty_like(uo)
    for i in range(t.size):
        uo[i] = RegularGridInterpolator((lat, lon), u[i])(pts).reshape(XS.shape)
        vo[i] = RegularGridInterpolator((lat, lon), v[i])(pts).reshape(XS.shape)
    return Grid(t=t, y=ys, x=xs, u=uo, v=vo)


GRIB_SUFFIXES = (".grib", ".grb", ".grib2", ".grb2")
# GRIB messages of the wind at 10 m above ground (formats-and-conventions.md §1.3: ``u10``/``v10`` carry the
# CF standard names eastward_wind/northward_wind; ``step`` with ``valid_time`` is the time axis)
GRIB_LEVEL = {"typeOfLevel": "heightAboveGround", "level": 10}
GRIB_HINT = "pip install 'layline[grib]'"


def open_wind_file(path: str | Path, field: str = "wind.file", *, grib_filter=None) -> xr.Dataset:
    """Open a NetCDF-CF or GRIB weather file as an ``xarray.Dataset``, loaded into memory, file closed.

    The one opener of weather files. GRIB (by its suffix, ``GRIB_SUFFIXES``) goes through cfgrib, the
    optional ``grib`` extra, with ``grib_filter`` as its ``filter_by_keys`` (default ``GRIB_LEVEL``,
    10 m above ground). A missing or unreadable file, or GRIB without cfgrib, is one ConfigError
    line ``field = 'path': expected ...``.
    """
    p = Path(path)
    if not p.is_file():
        raise field_error(field, str(path), "an existing NetCDF-CF or GRIB file")
    open_kw = {}
    if p.suffix.lower() in GRIB_SUFFIXES:
        try:
            import cfgrib  # noqa: F401
        except ImportError:
            raise field_error(
                field, str(path), f"a NetCDF-CF file, or cfgrib and eccodes installed for GRIB ({GRIB_HINT})"
            ) from None
        keys = dict(GRIB_LEVEL if grib_filter is None else grib_filter)
        open_kw = {"engine": "cfgrib", "backend_kwargs": {"filter_by_keys": keys, "indexpath": ""}}
    kind = "GRIB" if open_kw else "NetCDF-CF"
    try:
        import xarray as xr

        ds = xr.open_dataset(p, **open_kw)
    except Exception as exc:  # netCDF4, HDF5 and eccodes raise OSError, ValueError, RuntimeError, ...
        raise field_error(field, str(path), f"a readable {kind} file ({_why(exc)})") from None
    with ds:
        try:
            return ds.load()
        except Exception as exc:  # a header that opens over data that does not read
            raise field_error(field, str(path), f"a readable {kind} file ({_why(exc)})") from None


def read_grid(path: str | Path, where: str = "wind", **kw) -> Grid:
    """Read a NetCDF-CF or GRIB file (:func:`open_wind_file`) into a ``Grid``; ``kw`` go to
    :func:`grid_from_dataset`."""
    return grid_from_dataset(open_wind_file(path, f"{where}.file"), where=where, **kw)


def _why(exc: Exception) -> str:
    """A reader's exception in a few words, on one line (xarray's "no backend" message runs to three)."""
    text = str(exc).strip()
    if "did not find a match in any of xarray's currently installed IO backends" in text:
        return "no installed reader recognises its format"
    first = text.splitlines()[0].strip() if text else ""
    return first or type(exc).__name__
