"""Exported races: results datasets turned into Track records and GPX, KML, CZML or NMEA 0183 files.

``write_tracks`` writes Track records in any of the formats (GPX, KML, CZML from
:mod:`layline.io.tracks`, NMEA from :mod:`layline.io.nmea`). ``tracks_from_dataset`` reads the
tracks of any dataset with (boat, time) variables;
``tracks_from_results`` those of a layline results dataset (``layline.results``: dims run × boat ×
time, SI and radians, course frame x east, y north), whose variables
map onto ``layline.io.tracks.Track`` fields like this (RESULTS_TRACK_VARIABLES):

==============  =========================================================================
Track field     from the results
==============  =========================================================================
x_m, y_m        ``x``, ``y``
heading_rad     ``heading`` (compass, clockwise from north)
heel_rad        ``heel`` (+ starboard side down)
bsp_ms          ``hypot(u, v)``: speed through the water (u surge, v sway, body axes)
sog_ms          = bsp_ms: the simulated water is still (no current), so over ground = through water
cog_rad         ``heading - leeway``: the direction of travel (leeway = atan2(-v, u), + drifting
                to port, so the track lies to port of the heading when leeway > 0)
tws_ms, twd_rad ``tws``, ``twd`` (the wind field at the boat, reference height; twd where it comes FROM)
twa_rad         ``twa``: the TWA a boat instrument shows, measured from the HEADING (not
                ``twa_track``, which is measured from the direction of travel), signed + starboard
aws_ms, awa_rad ``aws``, ``awa``: apparent wind at the rig's centre of effort, AWA signed + starboard
==============  =========================================================================

After a boat finishes (or stops), its recorded values are NaN: that tail is dropped. The
geographic origin comes from the dataset's attributes ``start_utc``, ``origin_lat_deg`` and
``origin_lon_deg`` (the scenario's ``[simulation]`` table).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import xarray as xr

from layline.errors import ConfigError
from layline.io.nmea import write_nmea
from layline.io.tracks import (
    FORMATS,
    OPTIONAL_FIELDS,
    GeoOrigin,
    Track,
    check_tracks,
    write_czml,
    write_gpx,
    write_kml,
)
from layline.units import KNOT

# Track field -> results variable (bsp/sog/cog are derived, see the module docstring).
RESULTS_TRACK_VARIABLES = {
    "x_m": "x",
    "y_m": "y",
    "heading_rad": "heading",
    "heel_rad": "heel",
    "bsp_ms": "_bsp",
    "sog_ms": "_bsp",
    "cog_rad": "_cog",
    "tws_ms": "tws",
    "twd_rad": "twd",
    "twa_rad": "twa",
    "aws_ms": "aws",
    "awa_rad": "awa",
}
SUFFIXES = {".gpx": "gpx", ".kml": "kml", ".czml": "czml", ".nmea": "nmea", ".nmea0183": "nmea"}


def origin_from_results(ds: xr.Dataset, where: str = "results") -> GeoOrigin:
    """The ``GeoOrigin`` of a results dataset, from its attributes (the scenario's ``[simulation]``)."""
    for name in ("origin_lat_deg", "origin_lon_deg"):
        value = ds.attrs.get(name)
        try:
            ok = value is not None and math.isfinite(float(value))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ConfigError(
                f"{where}: attribute {name} = {value!r}: expected the geographic origin of the course "
                "(set [simulation] origin_lat_deg and origin_lon_deg in the scenario and sail it again)"
            )
    start = ds.attrs.get("start_utc")
    if not start:
        raise ConfigError(
            f"{where}: attribute start_utc = {start!r}: expected the UTC time of the start (ISO 8601)"
        )
    try:
        return GeoOrigin(float(ds.attrs["origin_lat_deg"]), float(ds.attrs["origin_lon_deg"]), str(start))
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _derived(ds: xr.Dataset, where: str) -> xr.Dataset:
    need = ("x", "y", "heading", "u", "v", "leeway")
    missing = [v for v in need if v not in ds]
    if missing:
        raise ConfigError(
            f"{where}: variables {missing} are missing: expected the tracks of a layline results file "
            "(written with trajectories)"
        )
    bsp = np.hypot(ds["u"], ds["v"])
    cog = np.mod(ds["heading"] - ds["leeway"], 2.0 * np.pi)
    return ds.assign(_bsp=bsp.assign_attrs(units="m s-1"), _cog=cog.assign_attrs(units="rad"))


def trim_tail(track: Track) -> Track:
    """The track without the samples after its last finite position (a finished or stopped boat)."""
    ok = np.flatnonzero(track.valid)
    if ok.size == 0:
        raise ConfigError(f"track {track.name!r}: no finite position: nothing to export")
    end = ok[-1] + 1
    if end == len(track):
        return track
    fields = {f.name: getattr(track, f.name) for f in dataclasses.fields(track)}
    return Track(**{k: (v[:end] if isinstance(v, np.ndarray) else v) for k, v in fields.items()})


def thin(track: Track, interval_s: float | None) -> Track:
    """At most one sample per ``interval_s`` [s] (the first of each slot); None: unchanged."""
    if interval_s is None:
        return track
    if not (isinstance(interval_s, int | float) and math.isfinite(interval_s) and interval_s > 0):
        raise ConfigError(f"interval = {interval_s!r}: expected a time step > 0 s")
    slot = np.floor((track.t_s - track.t_s[0]) / interval_s + 1e-9)
    keep = np.r_[True, np.diff(slot) > 0]
    fields = {f.name: getattr(track, f.name) for f in dataclasses.fields(track)}
    return Track(**{k: (v[keep] if isinstance(v, np.ndarray) else v) for k, v in fields.items()})


def tracks_from_results(
    ds: xr.Dataset,
    *,
    run: int | None = None,
    boats: list[str] | None = None,
    interval_s: float | None = None,
    where: str = "results",
) -> list[Track]:
    """One ``Track`` per boat (or per name in ``boats``) of run ``run`` of a results dataset.

    The variables map as the module docstring says; the NaN tail after a finish is dropped;
    ``interval_s`` thins the samples. ``run`` may be omitted when the results hold one run.
    """
    try:
        tracks = tracks_from_dataset(
            _derived(ds, where), run=run, boats=boats, variables=RESULTS_TRACK_VARIABLES
        )
    except ConfigError as exc:
        msg = str(exc)
        raise ConfigError(msg if msg.startswith(f"{where}") else f"{where}: {msg}") from None
    return [thin(trim_tail(tr), interval_s) for tr in tracks]


def tracks_from_dataset(
    ds,
    *,
    run: int | None = None,
    boats: list[str] | None = None,
    variables: Mapping[str, str] | None = None,
) -> list[Track]:
    """Tracks of every boat (or of ``boats``) of one run of a results ``xarray.Dataset``.

    The dataset has dims ``boat`` and ``time`` (and ``run``: pick one with ``run``, an index; it
    may be omitted when there is a single run). ``time`` holds seconds since the start (or
    timedeltas). ``variables`` maps Track fields to variable names (default: the field names, e.g.
    ``x_m``); ``x_m`` and ``y_m`` must exist, the other fields are optional. Variables in
    ``degree`` or ``knot`` (their ``units`` attribute) are converted to radians and m/s. Samples
    with a non-finite time are dropped.

    A layline results dataset (attribute ``format = "layline-results"``, variables ``x``, ``y``,
    ``heading``, ``u``, ``v``, ...) works as it is when ``variables`` is not given: it goes through
    :func:`tracks_from_results` (derived speed and course, the NaN tail after the finish dropped).
    """
    if variables is None and "x_m" not in ds and "x" in ds and ds.attrs.get("format") == "layline-results":
        return tracks_from_results(ds, run=run, boats=boats)
    names = {f: f for f in ("x_m", "y_m") + OPTIONAL_FIELDS}
    names.update(variables or {})
    for required in ("x_m", "y_m"):
        if names[required] not in ds:
            raise ConfigError(f"results: no variable {names[required]!r} for {required}: cannot build tracks")
    if "time" not in ds.coords and "time" not in ds:
        raise ConfigError("results: no 'time' coordinate: cannot build tracks")
    if "run" in ds.dims:
        if run is None:
            if ds.sizes["run"] != 1:
                raise ConfigError(f"results hold {ds.sizes['run']} runs: choose one (run index)")
            run = 0
        if not 0 <= run < ds.sizes["run"]:
            raise ConfigError(f"run = {run}: expected an index below {ds.sizes['run']}")
        ds = ds.isel(run=run)
    if "boat" not in ds.dims:
        raise ConfigError("results: no 'boat' dimension: cannot build tracks")
    labels = (
        [str(b) for b in ds["boat"].values]
        if "boat" in ds.coords
        else [str(k) for k in range(ds.sizes["boat"])]
    )
    wanted = labels if boats is None else list(boats)
    unknown = [b for b in wanted if b not in labels]
    if unknown:
        raise ConfigError(f"boat = {unknown[0]!r}: not in the results (boats: {', '.join(labels)})")
    t = np.asarray(ds["time"].values)
    if np.issubdtype(t.dtype, np.timedelta64):
        t = t / np.timedelta64(1, "s")
    t = t.astype(float)
    out = []
    for label in wanted:
        k = labels.index(label)
        cols = {}
        for key, var in names.items():
            if var not in ds:
                continue
            da = ds[var].isel(boat=k)
            if set(da.dims) != {"time"}:
                raise ConfigError(f"results: {var} has dims {da.dims}: expected (boat, time)")
            values = np.asarray(da.transpose("time").values, float)
            units = str(da.attrs.get("units", "")).strip().lower()
            if units in ("degree", "degrees", "deg"):
                values = np.radians(values)
            elif units in ("knot", "knots", "kn"):
                values = values * KNOT
            cols[key] = values
        ok = np.isfinite(t)
        out.append(Track(name=label, t_s=t[ok], **{key: v[ok] for key, v in cols.items()}))
    return out


def write_tracks(tracks, path: str | Path, format: str, origin: GeoOrigin, **options) -> Path:
    """Write tracks in ``format`` (one of ``FORMATS``); ``options`` go to the per-format writer.

    NMEA carries one boat: pass a single track (the CLI's ``--boat``).
    """
    fmt = str(format).lower()
    if fmt not in FORMATS:
        raise ConfigError(f"track format = {format!r}: expected one of {', '.join(FORMATS)}")
    if fmt == "nmea":
        tracks = check_tracks(tracks)
        if len(tracks) != 1:
            names = ", ".join(t.name for t in tracks[:4])
            raise ConfigError(
                f"nmea: {len(tracks)} tracks ({names}): an NMEA stream holds one boat; choose one"
            )
        return write_nmea(tracks[0], path, origin, **options)
    writer = {"gpx": write_gpx, "kml": write_kml, "czml": write_czml}[fmt]
    return writer(tracks, path, origin, **options)


def format_of(path: str | Path, fmt: str | None) -> str:
    """The export format: ``fmt`` if given, else from the file's suffix."""
    if fmt is None:
        suffix = Path(path).suffix.lower()
        if suffix not in SUFFIXES:
            raise ConfigError(
                f"format = None: expected one of {', '.join(FORMATS)} "
                f"(the output {str(path)!r} has no known suffix)"
            )
        return SUFFIXES[suffix]
    f = str(fmt).strip().lower()
    if f not in FORMATS:
        raise ConfigError(f"format = {fmt!r}: expected one of {', '.join(FORMATS)}")
    return f


def export_results(
    results,
    path: str | Path,
    format: str | None = None,
    *,
    boat: str | None = None,
    run: int | None = None,
    interval_s: float | None = None,
    magvar_deg: float | None = None,
) -> tuple[Path, list[Track]]:
    """Write the tracks of a results dataset (or of a results file, read with ``layline.results.load``).

    format: gpx, kml, czml or nmea (default: from the suffix of ``path``). boat: only that boat
    (NMEA carries one boat, so it is required there when the results hold several). run: the run
    index of a multi-run file. interval_s: at most one sample per interval. magvar_deg: the magnetic
    variation (+ east) of the NMEA stream's magnetic fields (NMEA only; default 0).
    Returns the path written and the tracks.
    """
    fmt = format_of(path, format)
    if isinstance(results, str | Path):
        from layline.results import load

        where = str(results)
        ds = load(results)
    elif isinstance(results, xr.Dataset):
        where = "results"
        ds = results
    else:
        raise ConfigError(f"results = {type(results).__name__}: expected a results Dataset or a file path")
    if magvar_deg is not None and fmt != "nmea":
        raise ConfigError(f"magvar = {magvar_deg!r}: the magnetic variation applies to nmea only, not {fmt}")
    origin = origin_from_results(ds, where)
    boats = None if boat is None else [boat]
    if fmt == "nmea" and boat is None and "boat" in ds.dims and ds.sizes["boat"] > 1:
        names = ", ".join(str(b) for b in ds["boat"].values)
        raise ConfigError(
            f"{where}: {ds.sizes['boat']} boats ({names}): an NMEA stream carries one boat: "
            "choose one (--boat NAME)"
        )
    tracks = tracks_from_results(ds, run=run, boats=boats, interval_s=interval_s, where=where)
    options = {"magvar_deg": float(magvar_deg or 0.0)} if fmt == "nmea" else {}
    name = str(ds.attrs.get("scenario_name") or "layline race")
    if fmt != "nmea":
        options["name"] = name
    out = write_tracks(tracks, path, fmt, origin, **options)
    return out, tracks
