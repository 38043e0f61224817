"""The layline command line: a thin shell over library calls that turns errors into one line.

Every command converts units at the edge (knots, degrees, nautical miles in; SI to the library),
checks its numbers and output paths before any work, calls the library, and prints with rich. The
guards (one-line errors, exit codes 2 and 130, bounds, notices before a long or a first run) are
``layline.cli_guards``; ``validate`` and ``race`` are ``layline.cli_race``; ``export``, ``plot``, ``replay``
and ``animate`` are ``layline.cli_results``. Command modules are imported inside each command, so
``--help``, ``yachts`` and ``validate`` load no race kernel, xarray, scipy or pandas.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
from pathlib import Path

import typer

from layline import cli_race, cli_results
from layline.cli_guards import (
    MAX_WORKERS,
    POLAR_POINT_COST_S,
    STEP_COST_S,
    OneLineGroup,
    check_number,
    cold,
    console,
    cost_notice,
    err_console,
    figure_path,
    first_run,
    kept,
    parse_numbers,
    say,
)
from layline.cli_play import debrief_cmd, play_cmd  # the interactive race (issue 18)
from layline.cli_polars import (  # the polar reports and the `layline yacht` commands
    _compare_report,
    _json_grid,
    _json_list,
    _polar_plot,
    _print_best_vmg,
    _print_compare,
    yacht_app,
)
from layline.errors import Interrupted

app = typer.Typer(
    cls=OneLineGroup,
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="layline: simulate a yacht and its crew, race a fleet, decide strategy.",
)


@app.callback()
def _root() -> None:
    """layline: simulate a yacht and its crew, race a fleet, decide strategy."""


# --- commands: each block below is self-contained -------------------------------------------


@app.command()
def version() -> None:
    """Print the layline version."""
    from layline import __version__

    console.print(f"layline {__version__}")

# [commands: physics]


@app.command()
def yachts() -> None:
    """List the built-in yachts."""
    import warnings

    from rich.table import Table

    from layline.yacht.params import builtin_names, load_yacht, sail_set_names

    table = Table(title="built-in yachts")
    for col in ("name", "yacht", "LOA m", "LWL m", "mass kg", "main+jib m2", "sail sets"):
        table.add_column(col)
    for name in builtin_names():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            y = load_yacht(name)
        table.add_row(
            name, y.name, f"{y.hull.loa:.2f}", f"{y.hull.lwl:.2f}", f"{y.mass_total:.0f}",
            f"{y.rig.main_area + y.rig.jib_area:.1f}", ", ".join(sail_set_names(y)),
        )
    console.print(table)


@app.command()
def polar(
    yacht: str = typer.Argument(..., help="a built-in yacht name (see `layline yachts`) or a yacht TOML file"),
    tws: str | None = typer.Option(None, "--tws", help="true wind speeds in knots (0-60], comma-separated"),
    twa: str | None = typer.Option(None, "--twa", help="true wind angles in degrees (0-180), comma-separated"),
    output: Path | None = typer.Option(None, "-o", "--output", help="write the polar to this file"),
    fmt: str = typer.Option("csv", "--format", help="polar file format: csv, opencpn, qtvlm, orc-csv, expedition"),
    plot: Path | None = typer.Option(None, "--plot", help="write a polar diagram (PNG, SVG or PDF)"),
    compare: Path | None = typer.Option(
        None, "--compare", help="a published polar to put beside ours: a polar file, an ORC certificate JSON or a "
        "jieter/orc-data JSON"),
    boat: str | None = typer.Option(None, "--boat", help="which boat of a multi-boat ORC file to compare with"),
    heel_max: float | None = typer.Option(None, "--heel-max", help="heel limit in degrees, 1-60 (default: the "
                                          "yacht's)"),
    as_json: bool = typer.Option(False, "--json", help="print every table as one JSON object instead"),
) -> None:
    """Solve the steady-state polar of a yacht (VPP on the same forces as the simulator)."""
    import json
    import math
    import warnings

    from layline.errors import ConfigError, field_error
    from layline.files import check_file

    # every argument and output path checked before the yacht is read or a point is solved
    tws_kn = parse_numbers(tws, "--tws", 0.0, 60.0, "kn", lo_open=True)
    twa_deg = parse_numbers(twa, "--twa", 0.0, 180.0, "deg")
    if heel_max is not None:
        check_number("--heel-max", heel_max, 1.0, 60.0, "deg")
    if fmt not in ("csv", "opencpn", "qtvlm", "orc-csv", "expedition"):
        raise field_error("--format", fmt, "one of csv, opencpn, qtvlm, orc-csv, expedition")
    if output is not None:
        check_file(output, "--output")
    if plot is not None:
        figure_path(plot, "--plot")
    if compare is not None and not compare.is_file():
        raise ConfigError(f"--compare = {str(compare)!r}: no such file")

    import numpy as np

    from layline.io.polars import PolarTable, compare_polars, polar_to_text, read_polar, write_polar
    from layline.units import KNOT
    from layline.yacht.params import load_yacht

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        y = load_yacht(yacht)
    for w in caught:
        say(f"warning: {w.message}")
    theirs = read_polar(compare, boat=boat) if compare is not None else None
    default_tws = theirs.tws_kn.tolist() if theirs is not None else [6, 8, 10, 12, 14, 16, 20]
    default_twa = theirs.twa_deg.tolist() if theirs is not None else [
        32, 36, 40, 45, 52, 60, 70, 75, 80, 90, 100, 110, 120, 135, 150, 165, 180]
    tws_kn = sorted(set(tws_kn or default_tws))
    twa_deg = sorted(set(twa_deg or default_twa))
    solve_twa = [a for a in twa_deg if a > 0.0]
    hmax = math.radians(heel_max) if heel_max is not None else None
    points = len(tws_kn) * len(solve_twa)
    long = points * POLAR_POINT_COST_S > 30.0
    if long:
        say(f"polar: {points} points, about {points * POLAR_POINT_COST_S:.0f} s")
    is_cold = cold("vpp.solve_grid")
    busy = err_console.status(f"solving {points} points…") if long and not is_cold and err_console.is_terminal \
        else contextlib.nullcontext()  # one compiled call: a spinner, not a bar
    try:
        with first_run(is_cold, "the VPP solver", "20-60 s"), busy:
            from layline.vpp import polar as solve_polar

            p = solve_polar(y, np.asarray(tws_kn) * KNOT, np.radians(solve_twa), heel_max=hmax)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted; {kept(output, output.exists()) if output else 'nothing written'}") \
            from None
    bsp = p.speed_kn().T  # (n_twa, n_tws)
    if len(solve_twa) < len(twa_deg):  # TWA 0: head to wind, no drive
        bsp = np.vstack([np.zeros((1, bsp.shape[1])), bsp])
    table = PolarTable(
        tws_kn=np.asarray(tws_kn), twa_deg=np.asarray(twa_deg), bsp_kn=bsp,
        beat_angle_deg=np.degrees(p.beat_twa), beat_vmg_kn=p.beat_vmg / KNOT,
        run_angle_deg=np.degrees(p.run_twa), run_vmg_kn=p.run_vmg / KNOT, name=y.name, source="layline VPP",
    )
    best = {
        "tws_kn": tws_kn, "beat_twa_deg": np.degrees(p.beat_twa), "beat_bsp_kn": p.beat_speed / KNOT,
        "beat_vmg_kn": p.beat_vmg / KNOT, "run_twa_deg": np.degrees(p.run_twa), "run_bsp_kn": p.run_speed / KNOT,
        "run_vmg_kn": p.run_vmg / KNOT,
    }
    infeasible = [[tws_kn[i], solve_twa[j]] for i, j in zip(*np.nonzero(~p.feasible))]
    report: dict = {"yacht": y.name, "tws_kn": tws_kn, "twa_deg": twa_deg, "bsp_kn": _json_grid(bsp),
                    "best_vmg": {k: _json_list(v) for k, v in best.items()}, "infeasible": infeasible}
    if output is not None:
        write_polar(table, output, fmt)
        if not as_json:
            console.print(f"polar written to {output}", markup=False, highlight=False)
    elif not as_json:
        console.print(polar_to_text(table, fmt), markup=False, highlight=False)
    if not as_json:
        _print_best_vmg(f"{y.name}: best VMG", best)
    if infeasible and not as_json:
        say(f"warning: no equilibrium within the heel and rudder limits at (TWS kn, TWA deg) "
            f"{[tuple(b) for b in infeasible]}")
    if theirs is not None:
        report["compare"] = _compare_report(compare_polars(table, theirs), compare.name)
        if not as_json:
            _print_compare(report["compare"], compare.name)
    if plot is not None:
        _polar_plot(plot, y.name, np.asarray(tws_kn), np.asarray(twa_deg), bsp, best,
                    theirs=theirs, theirs_label=compare.name if compare is not None else "")
        if not as_json:
            console.print(f"polar diagram written to {plot}", markup=False, highlight=False)
    if as_json:
        typer.echo(json.dumps(report, indent=1, allow_nan=False))


app.add_typer(yacht_app, name="yacht")  # layline yacht from-orc / fit (cli_polars.py)

# [commands: decision]


@app.command("decide")
def decide_cmd(
    matrix: Path = typer.Argument(
        ..., help="Payoff matrix CSV: header of outcome names, then one row per alternative."
    ),
    probabilities: str | None = typer.Option(
        None, "--probabilities", "-p", help="Outcome probabilities P1,P2,... (one per outcome, sum 1)."
    ),
    criterion: str = typer.Option(
        "all", "--criterion", "-c",
        help="expected_value, maximin, maximax, average, hurwicz, minimax_regret, expected_utility, "
        "dominance (or several, comma-separated), or all.",
    ),
    alpha: float = typer.Option(0.5, "--alpha", help="Hurwicz optimism in [0, 1] (1 = MaxiMax)."),
    risk_aversion: float | None = typer.Option(
        None, "--risk-aversion",
        help="CARA coefficient a [1/payoff] for expected utility; default 1/(payoff spread).",
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the full result as JSON."),
) -> None:
    """Rank the alternatives of a payoff matrix by decision criteria (higher payoff is better)."""
    import json

    from rich.markup import escape
    from rich.table import Table

    from layline.decision import PayoffMatrix, decide_all

    check_number("--alpha", alpha, 0.0, 1.0)
    if risk_aversion is not None:
        check_number("--risk-aversion", risk_aversion, -1e6, 1e6, "1/payoff")
    m = PayoffMatrix.from_csv(matrix)
    p = parse_numbers(probabilities, "--probabilities")  # the library names the outcome of a bad one
    names = None if criterion.strip().lower() == "all" else [c for c in criterion.split(",") if c.strip()]
    report = decide_all(m, p, alpha=alpha, risk_aversion=risk_aversion, criteria=names)
    if as_json:
        typer.echo(json.dumps(report.to_dict(), indent=2, allow_nan=False))
        return

    console.print(_payoff_table(m, report.probabilities, title=f"payoff matrix {m.name}"))

    for name, res in report.results.items():
        t = Table(title=escape(res.title))
        t.add_column("rank", justify="right")
        t.add_column("alternative")
        t.add_column("score", justify="right")
        if res.score_stderr is not None:
            t.add_column("± se", justify="right")
        if name == "minimax_regret":
            t.add_column("max regret", justify="right")
        if name == "expected_utility":
            t.add_column(escape("E[u]"), justify="right")
        if name == "dominance":
            t.add_column("strictly dominated by")
            t.add_column("weakly dominated by")
        for a in res.ranking:
            row = [str(res.rank_of(a)), escape(a), f"{res.score_of(a):.6g}"]
            if res.score_stderr is not None:
                row.append(f"{res.score_stderr[res.alternatives.index(a)]:.2g}")
            if name == "minimax_regret":
                row.append(f"{res.max_regret[res.alternatives.index(a)]:.6g}")
            if name == "expected_utility":
                row.append(f"{res.params['expected_utility'][a]:.6g}")
            if name == "dominance":
                row.append(escape(", ".join(res.strictly_dominated_by[a])) or "-")
                row.append(escape(", ".join(res.weakly_dominated_by[a])) or "-")
            t.add_row(*row)
        console.print(t)
        if res.ties:
            console.print("  ties: " + "; ".join(" = ".join(g) for g in res.ties), markup=False)
    for name, why in report.skipped.items():
        console.print(f"{name}: skipped ({why}; give --probabilities)", markup=False)


@app.command("casestudy")
def casestudy_cmd(
    output: Path = typer.Option(Path("casestudy"), "-o", "--output", help="Directory for the JSON, report, figures."),
) -> None:
    """The seed paper's case study (§6): tack, do not tack or delay on a 10° header; payoffs and criteria."""
    import time as _time

    from layline import precompile
    from layline.files import check_dir

    check_dir(output, "--output", files=("casestudy.json", "casestudy.md"))
    is_cold = precompile.cold()
    precompile.start()  # on a cold compile cache a second process compiles the crew meanwhile

    from rich.markup import escape
    from rich.table import Table

    t0 = _time.perf_counter()
    try:
        with first_run(is_cold, "the race kernel", "10-60 s"):
            from layline.experiment import casestudy
            from layline.viz.casestudy import case_study_figures

            out = casestudy(output, figures=case_study_figures)
    except KeyboardInterrupt:  # each file is written whole (layline.files), or not at all
        raise Interrupted(f"interrupted; the files of {output} written so far are whole, the rest unchanged") from None
    for e in out["combinations"]:
        t = Table(title=f"awa_ref {e['awa_ref_deg']:g}°, tws {e['tws_ms']:g} m/s: ours (seed {e['seed']['table']})")
        t.add_column("alternative")
        for o in e["outcomes"]:
            t.add_column(o, justify="right")
        for a in e["alternatives"]:
            t.add_row(a, *(f"{v:.2f} ({s:.2f})" for v, s in zip(e["payoff"][a], e["seed"]["payoff"][a], strict=True)))
        console.print(t)
        cr = e["criteria"]["criteria"]
        for c in ("maximin", "maximax", "average", "expected_value"):
            console.print(f"  {escape(cr[c]['title'])}: " + " > ".join(r["alternative"] for r in cr[c]["ranking"]),
                          markup=False)
    failed = [k for k, v in out["checks"].items() if v is False]
    console.print(f"seed findings not reproduced: {', '.join(failed) if failed else 'none'}", markup=False)
    console.print(f"written to {output} ({_time.perf_counter() - t0:.1f} s)", markup=False)


@app.command("sweep")
def sweep_cmd(
    experiment: Path = typer.Argument(..., help="An experiment TOML file."),
    output: Path = typer.Option(Path("sweep"), "-o", "--output", help="Directory for chunks/ and results.nc."),
    workers: int = typer.Option(2, "--workers", "-w", help="Worker processes of the local cluster (at most 4 per "
                                "core)."),
    scheduler: str | None = typer.Option(None, "--scheduler", help="A dask scheduler address (default: "
                                         "DASK_SCHEDULER_ADDRESS, else a local cluster)."),
    resume: bool = typer.Option(False, "--resume", help="Skip the chunks already written in DIR."),
    chunk_runs: int | None = typer.Option(None, "--chunk-runs", help="Runs per chunk (default: the file's)."),
    force: bool = typer.Option(False, "--force", help="Sail a sweep beyond the size limit (see the README)."),
    stop_after: int | None = typer.Option(None, "--stop-after", hidden=True, help="Stop after N chunks (tests)."),
) -> None:
    """Sail an experiment's runs in chunks on dask.distributed; resumable; writes DIR/results.nc."""
    from layline.files import check_dir

    check_number("--workers", workers, 1, MAX_WORKERS, whole=True)
    if chunk_runs is not None:
        check_number("--chunk-runs", chunk_runs, 1, 1_000_000, whole=True)
    if stop_after is not None:
        check_number("--stop-after", stop_after, 1, 1_000_000, whole=True)
    check_dir(output, "--output", files=("results.nc", "manifest.json", "chunks.log"), dirs=("chunks",))

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from layline import precompile
    from layline import scenario as scn
    from layline.experiment import load_experiment, n_runs, sweep
    from layline.experiment.design import check as check_design
    from layline.experiment.sweep import connect

    # a Ctrl-C cancels callbacks of dask's IO loop, whose errors tornado logs with a traceback of their own
    for name in ("tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL)
    exp = load_experiment(experiment)
    check_design(exp)
    base = scn.size(scn.scenario_from_dict(exp.base_scenario, where=str(experiment)))
    runs = n_runs(exp)
    seconds = runs * base.boat_steps * STEP_COST_S / (1 if scheduler else workers)
    cost_notice(f"sweep {exp.name}", seconds, 0.0, force,
          f"{runs} runs x {base.boats} boats x {base.steps} steps")
    address = scheduler
    if address is None:
        import dask

        address = dask.config.get("scheduler-address", None)
    client = connect(address) if address else None
    is_cold = precompile.cold() and client is None
    counts = {"done": 0, "total": None}
    try:
        with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                      TextColumn("{task.fields[runs]}"), TimeRemainingColumn(), console=err_console,
                      transient=True) as prog:
            task = prog.add_task(f"sweep {exp.name}: chunks", total=None, runs="")

            def tick(done, total, runs_done, runs_total):
                counts.update(done=done, total=total)
                prog.update(task, completed=done, total=total, runs=f"runs {runs_done}/{runs_total}")

            if is_cold:
                say("first run of this layline: the workers compile the race kernel, about 10-60 s (once)")
            res = sweep(exp, output, client=client, workers=workers, resume=resume, chunk_runs=chunk_runs,
                        stop_after=stop_after, progress=tick)
    except KeyboardInterrupt:
        total = counts["total"]
        kept = f"{counts['done']} of {total} chunks kept in {output}" if total else "no chunk written"
        raise Interrupted(f"interrupted; {kept}" + (", resume with --resume" if counts["done"] else "")) from None
    finally:
        if client is not None:
            with contextlib.suppress(Exception):
                client.close(timeout=2)
    if res is None:
        console.print(f"stopped after {stop_after} chunks; finish with --resume", markup=False)
        return
    for m in res.matrices.values():
        t = _payoff_table(m, res.probabilities)
        console.print(t)
    console.print(f"results written to {output / 'results.nc'}", markup=False)


def _payoff_table(m, probabilities, title: str | None = None):
    """A rich table of a payoff matrix (± standard errors, probabilities)."""
    from rich.markup import escape
    from rich.table import Table

    t = Table(title=escape(m.name if title is None else title))
    t.add_column("alternative")
    for o in m.outcomes:
        t.add_column(escape(o), justify="right")
    for i, a in enumerate(m.alternatives):
        cells = [f"{v:.4g}" for v in m.values[i]]
        if m.stderr is not None:
            cells = [f"{c} ± {s:.2g}" for c, s in zip(cells, m.stderr[i], strict=True)]
        t.add_row(escape(a), *cells)
    if probabilities is not None:
        t.add_row("P", *(f"{p:.3g}" for p in probabilities))
    return t


# [commands: files and replay] (layline.cli_results)

app.command("export")(cli_results.export_cmd)
app.command("plot")(cli_results.plot_cmd)
app.command("replay")(cli_results.replay_cmd)
app.command("animate")(cli_results.animate_cmd)

# [commands: race] (layline.cli_race)

app.command()(cli_race.validate)
app.command()(cli_race.race)
app.command("play")(play_cmd)
app.command("debrief")(debrief_cmd)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``layline`` script (and of the tests): the exit code."""
    return app(args=argv, standalone_mode=False)


def _entry() -> None:
    from layline import precompile

    code = main()
    precompile.stop()
    # end without the interpreter's teardown (freeing numba's modules took 0.4 s of a cold race): every file
    # a command writes is closed when it returns (a sweep closes its dask cluster); the streams flush here
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    _entry()
