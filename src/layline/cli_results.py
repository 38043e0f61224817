"""The results commands of the command line: ``layline export`` (tracks), ``plot``, ``replay`` and ``animate``.

Registered on the app by ``layline.cli``. Each reads a results file written by ``layline race``
(``replay`` also a ``layline play`` session), checks its numbers and output path before any work
(``layline.cli_guards``) and imports the library modules it needs inside the command.
"""

from __future__ import annotations

from pathlib import Path

import typer

from layline.cli_guards import check_number, console, figure_path, kept
from layline.cli_play import session_replay
from layline.errors import Interrupted


def export_cmd(
    results: Path = typer.Argument(..., help="a results file written by `layline race` (DIR/results.nc)"),
    output: Path = typer.Option(..., "-o", "--output", help="the track file to write"),
    fmt: str | None = typer.Option(None, "--format", help="gpx, kml, czml or nmea (default: the -o suffix)"),
    boat: str | None = typer.Option(None, "--boat", help="only this boat (nmea needs one of several)"),
    run: int | None = typer.Option(None, "--run", help="the run index of a multi-run results file"),
    interval: float | None = typer.Option(None, "--interval", help="at most one sample every S s"),
    magvar: float | None = typer.Option(None, "--magvar", help="magnetic variation, deg, + east (nmea)"),
) -> None:
    """Export the boats' tracks of a race as GPX, KML (gx:Track), CZML or an NMEA 0183 stream."""
    from layline.files import check_file

    if run is not None:
        check_number("--run", run, 0, 10_000_000, whole=True)
    if interval is not None:
        check_number("--interval", interval, 0.0, 86400.0, "s", lo_open=True)
    if magvar is not None:
        check_number("--magvar", magvar, -180.0, 180.0, "deg")
    check_file(output, "--output")

    from layline.io.export import export_results

    path, tracks = export_results(_load_results(results), output, fmt, boat=boat, run=run, interval_s=interval,
                                  magvar_deg=magvar)
    points = sum(len(t) for t in tracks)
    console.print(f"{len(tracks)} boat(s), {points} samples written to {path}", markup=False, highlight=False)

def _load_results(path: Path):
    """A results file via ``layline.results.load`` (ConfigError, one line, for a missing, truncated or
    foreign file)."""
    from layline.results import load

    return load(path)


def _boat_option(text: str | None):
    if text is None:
        return None
    items = [s.strip() for s in text.split(",") if s.strip()]
    return items[0] if len(items) == 1 else items or None


def plot_cmd(
    results: Path = typer.Argument(..., help="a results file (results.nc written by `layline race`)"),
    kind: str = typer.Option(..., "--kind", "-k", help="track, history, fleet or wind-loss"),
    output: Path = typer.Option(..., "-o", "--output", help="the figure file (.png, .svg, .pdf)"),
    boat: str | None = typer.Option(
        None, "--boat", "-b", help="history: the boat (default: the first); track: boats, comma-separated"),
    run: int = typer.Option(0, "--run", help="the run of a multi-run results file"),
    at: float | None = typer.Option(
        None, "--time", help="track: draw the tracks up to this time [s] and the laylines at its wind"),
) -> None:
    """Plot a race from its results: tracks with marks and laylines, a boat's time histories, the fleet, or the
    wind each boat lost to the others' wakes (a race sailed with wind shadow)."""
    from layline.errors import field_error

    kinds = ("track", "history", "fleet", "wind-loss")
    if kind not in kinds:
        raise field_error("--kind", kind, f"one of {', '.join(kinds)}")
    check_number("--run", run, 0, 10_000_000, whole=True)
    if at is not None:
        check_number("--time", at, 0.0, 1.0e6, "s")
    figure_path(output, "--output")

    from layline.viz import race as plots
    from layline.viz.figure import save

    ds = _load_results(results)
    if kind == "track":
        fig = plots.track_plot(ds, run=run, boats=_boat_option(boat), t=at)
    elif kind == "history":
        fig = plots.history_plot(ds, run=run, boat=_boat_option(boat))
    elif kind == "wind-loss":
        fig = plots.wind_loss_plot(ds, run=run, boats=_boat_option(boat))
    else:
        fig = plots.fleet_plot(ds, run=run)
    path = save(fig, output)
    console.print(f"{kind} plot written to {path}", markup=False, highlight=False)


def replay_cmd(
    results: Path = typer.Argument(..., help="a results file (results.nc written by `layline race`) or a session"),
    output: Path = typer.Option(Path("race.html"), "-o", "--output", help="the replay page (.html)"),
    run: int = typer.Option(0, "--run", help="the run of a multi-run results file"),
    rate_hz: float = typer.Option(2.0, "--rate-hz", help="samples per second kept in the page (0-50]"),
    x3d: Path | None = typer.Option(None, "--x3d", help="also write the scene as X3D to this file"),
) -> None:
    """Write the self-contained 3D replay page of a race or a `layline play` session (its decisions marked)."""
    from layline.files import check_file

    check_number("--run", run, 0, 10_000_000, whole=True)
    check_number("--rate-hz", rate_hz, 0.0, 50.0, "Hz", lo_open=True)
    check_file(output, "--output")
    if x3d is not None:
        check_file(x3d, "--x3d")

    from layline.viz.replay import replay_data_from_dataset, write_html
    from layline.viz.x3d import write_x3d

    if results.is_dir():  # a session directory
        return session_replay(results, None if output == Path("race.html") else output, rate_hz)
    ds = _load_results(results)
    data = replay_data_from_dataset(ds, run=run, rate_hz=rate_hz)
    path = write_html(data, output)
    if x3d is not None:
        write_x3d(data, x3d)
    size = path.stat().st_size / 1e6
    console.print(f"replay written to {path} ({size:.1f} MB)", markup=False, highlight=False)
    if x3d is not None:
        console.print(f"X3D scene written to {x3d}", markup=False, highlight=False)


def animate_cmd(
    results: Path = typer.Argument(..., help="a results file (results.nc written by `layline race`)"),
    output: Path = typer.Option(..., "-o", "--output", help="race.gif, or race.mp4 (needs ffmpeg)"),
    run: int = typer.Option(0, "--run", help="the run of a multi-run results file"),
    fps: float = typer.Option(10.0, "--fps", help="frames per second of the animation (1-60)"),
    speed: float = typer.Option(30.0, "--speed", help="race seconds per second of animation (0-10000]"),
    boat: str | None = typer.Option(None, "--boat", "-b", help="only these boats, comma-separated"),
    dpi: float = typer.Option(80.0, "--dpi", help="resolution of the frames (10-600)"),
) -> None:
    """Animate the race seen from above, with a clock, as a GIF (pillow) or an MP4 (ffmpeg)."""
    from layline.files import check_file

    check_number("--run", run, 0, 10_000_000, whole=True)
    check_number("--fps", fps, 1.0, 60.0)
    check_number("--speed", speed, 0.0, 10_000.0, lo_open=True)
    check_number("--dpi", dpi, 10.0, 600.0)
    check_file(output, "--output")

    from layline.viz.animate import animate_race

    ds = _load_results(results)
    try:
        path = animate_race(ds, output, run=run, fps=fps, speed=speed, boats=_boat_option(boat), dpi=dpi)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted; {kept(output, output.exists())}") from None
    console.print(f"animation written to {path}", markup=False, highlight=False)
