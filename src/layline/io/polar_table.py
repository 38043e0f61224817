"""The polar table: boat speed [kn] over true wind speed [kn] and angle [deg], its checks, lookups and
DataArray form.

A polar is boat speed over a grid of true wind speed (columns, knots) and true wind angle (rows,
degrees, 0-180, port mirrors starboard). Files speak knots and degrees, so the table does too: it
is an edge object, and the physics converts it to SI when it builds a model from it. Blank cells
are NaN. The files it is read from and written to: ``layline.io.polars``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from layline.errors import ConfigError

if TYPE_CHECKING:  # xarray is imported where a polar becomes a DataArray: reading and writing need none of it
    import xarray as xr


SPEED_MAX_KN = 100.0  # the largest true wind or boat speed a polar may hold [kn]
_OPTIONAL = ("beat_angle_deg", "beat_vmg_kn", "run_angle_deg", "run_vmg_kn")


@dataclass(frozen=True, eq=False)
class PolarTable:
    """Boat speed [kn] on a grid of true wind speed [kn] × true wind angle [deg, 0-180].

    ``bsp_kn[i, j]`` is the speed at ``twa_deg[i]`` and ``tws_kn[j]`` (rows TWA, columns TWS, as in
    the files); NaN marks a blank cell. The optional per-TWS arrays hold the optimum upwind and
    downwind points (``beat_angle_deg``/``beat_vmg_kn``, ``run_angle_deg``/``run_vmg_kn``) as ORC
    certificates publish them. Arrays are copied and made read-only.
    """

    tws_kn: np.ndarray
    twa_deg: np.ndarray
    bsp_kn: np.ndarray
    beat_angle_deg: np.ndarray | None = None
    beat_vmg_kn: np.ndarray | None = None
    run_angle_deg: np.ndarray | None = None
    run_vmg_kn: np.ndarray | None = None
    name: str = ""
    source: str = field(default="")

    def __post_init__(self) -> None:
        tws = _frozen_array(self.tws_kn, "tws_kn", ndim=1)
        twa = _frozen_array(self.twa_deg, "twa_deg", ndim=1)
        bsp = _frozen_array(self.bsp_kn, "bsp_kn", ndim=2)
        if tws.size == 0 or twa.size == 0:
            raise ConfigError(
                f"polar {self.name!r}: empty axis (tws_kn {tws.size}, twa_deg {twa.size} values)"
            )
        if not np.all(np.isfinite(tws)) or np.any(tws < 0) or np.any(tws > SPEED_MAX_KN) or np.any(np.diff(tws) <= 0):
            raise ConfigError(
                f"polar {self.name!r}: tws_kn = {tws.tolist()[:20]}: expected knots, finite, within "
                f"0-{SPEED_MAX_KN:g}, increasing"
            )
        if not np.all(np.isfinite(twa)) or np.any(twa < 0) or np.any(twa > 180) or np.any(np.diff(twa) <= 0):
            raise ConfigError(
                f"polar {self.name!r}: twa_deg = {twa.tolist()}: expected finite, within 0-180, increasing"
            )
        if bsp.shape != (twa.size, tws.size):
            raise ConfigError(
                f"polar {self.name!r}: bsp_kn has shape {bsp.shape}: expected (n_twa, n_tws) = "
                f"({twa.size}, {tws.size})"
            )
        finite = bsp[np.isfinite(bsp)]
        if np.any(np.isinf(bsp)) or np.any(finite < 0):
            raise ConfigError(
                f"polar {self.name!r}: bsp_kn holds negative or infinite speeds: expected >= 0 or NaN"
            )
        if np.any(finite > SPEED_MAX_KN):
            raise ConfigError(
                f"polar {self.name!r}: boat speeds up to {finite.max():g} kn: expected knots, at most "
                f"{SPEED_MAX_KN:g} (a time allowance in s/NM read as a speed?)"
            )
        object.__setattr__(self, "tws_kn", tws)
        object.__setattr__(self, "twa_deg", twa)
        object.__setattr__(self, "bsp_kn", bsp)
        for key in _OPTIONAL:
            value = getattr(self, key)
            if value is None:
                continue
            arr = _frozen_array(value, key, ndim=1)
            if arr.shape != tws.shape:
                raise ConfigError(
                    f"polar {self.name!r}: {key} has {arr.size} values: expected one per TWS ({tws.size})"
                )
            object.__setattr__(self, key, arr)

    @property
    def shape(self) -> tuple[int, int]:
        """(n_twa, n_tws)."""
        return self.bsp_kn.shape

    def bsp_kn_at(self, tws_kn, twa_deg) -> np.ndarray:
        """Boat speed [kn] by bilinear interpolation; port mirrors starboard (``abs(twa)``).

        NaN outside the grid and wherever a cell with non-zero weight is blank: no extrapolation.
        """
        tws_q, twa_q = np.broadcast_arrays(np.asarray(tws_kn, float), np.abs(np.asarray(twa_deg, float)))
        return bilinear(self.twa_deg, self.tws_kn, self.bsp_kn, twa_q, tws_q)

    def to_dataarray(self) -> xr.DataArray:
        """The table as an ``xarray.DataArray`` named ``bsp`` with dims ``("tws", "twa")``.

        Coordinates and values carry CF units (``knot``, ``degree``); the optional beat/run arrays
        become coordinates along ``tws``; ``source`` and ``polar_name`` are attributes.
        """
        coords: dict[str, tuple] = {
            "tws": ("tws", self.tws_kn, {"units": "knot", "long_name": "true wind speed"}),
            "twa": ("twa", self.twa_deg, {"units": "degree", "long_name": "true wind angle"}),
        }
        labels = {
            "beat_angle_deg": ("beat_angle", "degree", "true wind angle of the best upwind VMG"),
            "beat_vmg_kn": ("beat_vmg", "knot", "best upwind velocity made good"),
            "run_angle_deg": ("run_angle", "degree", "true wind angle of the best downwind VMG"),
            "run_vmg_kn": ("run_vmg", "knot", "best downwind velocity made good"),
        }
        for key, (coord, units, long_name) in labels.items():
            value = getattr(self, key)
            if value is not None:
                coords[coord] = ("tws", value, {"units": units, "long_name": long_name})
        import xarray as xr

        return xr.DataArray(
            self.bsp_kn.T.copy(),
            dims=("tws", "twa"),
            coords=coords,
            name="bsp",
            attrs={
                "units": "knot",
                "long_name": "boat speed through water",
                "source": self.source,
                "polar_name": self.name,
            },
        )

    @classmethod
    def from_dataarray(cls, da: xr.DataArray) -> PolarTable:
        """Build a table from a DataArray with dims ``tws`` and ``twa`` (either order).

        Units are read from the attributes: ``knot`` (or ``m s-1``) for speeds, ``degree`` (or
        ``radian``) for angles; missing units mean knots and degrees.
        """
        if set(da.dims) != {"tws", "twa"}:
            raise ConfigError(f"polar DataArray dims = {da.dims}: expected ('tws', 'twa')")
        da = da.transpose("twa", "tws")
        kw = {}
        for key, coord in (
            ("beat_angle_deg", "beat_angle"),
            ("beat_vmg_kn", "beat_vmg"),
            ("run_angle_deg", "run_angle"),
            ("run_vmg_kn", "run_vmg"),
        ):
            if coord in da.coords:
                c = da.coords[coord]
                kw[key] = _to_edge_units(c.values, c.attrs.get("units"), coord)
        return cls(
            tws_kn=_to_edge_units(da["tws"].values, da["tws"].attrs.get("units"), "tws"),
            twa_deg=_to_edge_units(da["twa"].values, da["twa"].attrs.get("units", "degree"), "twa"),
            bsp_kn=_to_edge_units(da.values, da.attrs.get("units"), "bsp"),
            name=str(da.attrs.get("polar_name", "")),
            source=str(da.attrs.get("source", "")),
            **kw,
        )


def _frozen_array(value, name: str, ndim: int) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"polar {name} = {value!r}: expected numbers") from None
    if arr.ndim != ndim:
        raise ConfigError(f"polar {name} has {arr.ndim} dimensions: expected {ndim}")
    arr.setflags(write=False)
    return arr


def _to_edge_units(values, units, what: str) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    u = (units or "").strip().lower()
    if u in ("", "knot", "knots", "kn", "kt", "kts", "degree", "degrees", "deg"):
        return values
    if u in ("m s-1", "m/s", "m s**-1"):
        return values * 3600.0 / 1852.0
    if u in ("radian", "radians", "rad"):
        return np.degrees(values)
    raise ConfigError(f"polar DataArray {what} units = {units!r}: expected knot, m s-1, degree or radian")


def bilinear(x_axis, y_axis, grid, xq, yq) -> np.ndarray:
    """Bilinear interpolation of ``grid[i, j]`` (over ``x_axis[i]``, ``y_axis[j]``) at (xq, yq).

    NaN outside the axes' range and where a corner with non-zero weight is NaN (a query exactly on
    a grid line ignores the blank cells beyond it). Axes must be increasing.
    """
    x_axis = np.asarray(x_axis, float)
    y_axis = np.asarray(y_axis, float)
    grid = np.asarray(grid, float)
    xq, yq = np.broadcast_arrays(np.asarray(xq, float), np.asarray(yq, float))
    i0, i1, wx, okx = _bracket(x_axis, xq)
    j0, j1, wy, oky = _bracket(y_axis, yq)
    out = np.zeros(xq.shape)
    for ii, jj, w in (
        (i0, j0, (1 - wx) * (1 - wy)),
        (i0, j1, (1 - wx) * wy),
        (i1, j0, wx * (1 - wy)),
        (i1, j1, wx * wy),
    ):
        v = grid[ii, jj]
        out += np.where(w == 0.0, 0.0, w * v)
    out[~(okx & oky)] = np.nan
    return out


def _bracket(axis: np.ndarray, q: np.ndarray):
    """Indices (i0, i1) around q, the weight of i1, and whether q is inside the axis."""
    n = axis.size
    inside = (q >= axis[0]) & (q <= axis[-1])
    if n == 1:
        zeros = np.zeros(q.shape, dtype=int)
        return zeros, zeros, np.zeros(q.shape), inside
    i1 = np.clip(np.searchsorted(axis, np.where(np.isfinite(q), q, axis[0]), side="right"), 1, n - 1)
    i0 = i1 - 1
    w = (q - axis[i0]) / (axis[i1] - axis[i0])
    w = np.where(inside, np.clip(w, 0.0, 1.0), 0.0)
    return i0, i1, w, inside
