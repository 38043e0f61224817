"""The layline command line: a thin shell over library calls that turns errors into one line.

Every command converts units at the edge (knots, degrees, nautical miles in; SI to the library),
checks its numbers against their bounds and its output paths before any work, calls the library,
and prints with rich. Every failure the user can cause is one line on stderr: a ``LaylineError``
(bad input, an unwritable output) and a usage error (an unknown option or command, a missing
argument, a value that is not a number) exit with code 2; Ctrl-C stops a command with code 130 and
a line saying what was kept. Never a traceback. A race or sweep that would take more than a few
minutes says so first and beyond ``HARD_LIMIT_S`` asks for ``--force``; the first run on a machine
says that it compiles, and about how long that takes (with a spinner on a terminal).

The command modules are imported inside each command, so ``layline --help``, ``yachts`` and
``validate`` load neither the race kernel nor xarray, scipy or pandas.
"""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

import typer
from rich.console import Console
from typer.core import TyperGroup

from layline.errors import Interrupted, LaylineError

# the cost of a race, from benchmarks/bench_race.py: one acc-v5 with its crew sails a 900 s leg (18,000
# steps) in 27 ms, 1.5 us a boat-step, recording included; 2 us leaves room for a loaded machine
STEP_COST_S = 2.0e-6
NOTICE_S = 120.0  # a race or sweep estimated to take longer says so before it starts
HARD_LIMIT_S = 4 * 3600.0  # beyond this (or RECORD_LIMIT_BYTES of records) it needs --force
RECORD_LIMIT_BYTES = 4.0e9
POLAR_POINT_COST_S = 4.0e-3  # one (TWS, TWA) point of the VPP, all sail sets (the 7 x 32 YD-41 polar: 0.8 s)
MAX_LIST = 200  # numbers in a comma-separated option
MAX_WORKERS = 4 * (os.cpu_count() or 1)  # local worker processes of a sweep (more only slow it down)


class _OneLineGroup(TyperGroup):
    """Typer's group with every error the user can cause as one line (also under ``typer.testing.CliRunner``)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        code = _run(lambda: super(_OneLineGroup, self).main(
            args=args, prog_name="layline", complete_var=complete_var, standalone_mode=False, **extra))
        if standalone_mode:
            sys.exit(code)
        return code


app = typer.Typer(
    cls=_OneLineGroup,
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="layline: simulate a yacht and its crew, race a fleet, decide strategy.",
)
# rich sizes its tables to the terminal, and to 80 columns when writing to a pipe or a log, where the
# results table (about 105 columns) would be cut to "31:…"; COLUMNS, when set, still rules
_WIDTH = None if sys.stdout.isatty() or "COLUMNS" in os.environ else 132
console = Console(width=_WIDTH)
err_console = Console(stderr=True)


def _say(text: str) -> None:
    err_console.print(text, markup=False, highlight=False, soft_wrap=True)


def _run(call) -> int:
    """Run the click command; every failure the user can cause becomes one line on stderr and an exit code."""
    try:
        rv = call()
    except Interrupted as exc:
        _say(str(exc))
        return 130
    except LaylineError as exc:
        _say(f"error: {exc}")
        return 2
    except KeyboardInterrupt:
        _say("interrupted; nothing written")
        return 130
    except Exception as exc:
        # click's exceptions (typer's vendored copy of click, or click itself): matched by their names
        kinds = {c.__name__ for c in type(exc).__mro__}
        ctx = getattr(exc, "ctx", None)
        if "NoArgsIsHelpError" in kinds:
            typer.echo(ctx.get_help() if ctx is not None else exc.format_message())
            return 0
        if "Abort" in kinds:
            _say("interrupted; nothing written")
            return 130
        if "ClickException" not in kinds:
            raise
        msg = " ".join(exc.format_message().split())
        if "UsageError" in kinds:
            cmd = ctx.command_path if ctx is not None else "layline"
            _say(f"error: {cmd}: {msg} (see '{cmd} --help')")
        else:
            _say(f"error: {msg}")
        return 2
    return rv if isinstance(rv, int) else 0


@app.callback()
def _root() -> None:
    """layline: simulate a yacht and its crew, race a fleet, decide strategy."""


# --- numbers and paths at the edge ------------------------------------------------------------


def _check(field: str, value, lo: float, hi: float, unit: str = "", *, lo_open: bool = False, whole: bool = False):
    """A CLI number within its range (finite), else a ConfigError naming the option, the value and the range."""
    from layline.inputs import Between

    return Between(lo, hi, unit, lo_open=lo_open).check(field, value, whole=whole)


def parse_float_list(text: str | None, field: str, lo: float = -1e300, hi: float = 1e300, unit: str = "",
                     *, lo_open: bool = False) -> list[float] | None:
    """Parse ``"4,6,8"`` into floats, each finite and in range, at most ``MAX_LIST`` of them; a bad item is
    a ConfigError naming the option."""
    from layline.errors import field_error

    if text is None:
        return None
    items = [s.strip() for s in text.split(",") if s.strip()]
    if not items:
        raise field_error(field, text, "a comma-separated list of numbers")
    if len(items) > MAX_LIST:
        raise field_error(field, f"{len(items)} numbers", f"at most {MAX_LIST}")
    out = []
    for s in items:
        try:
            v = float(s)
        except ValueError:
            raise field_error(field, s, "a number in a comma-separated list") from None
        out.append(_check(field, v, lo, hi, unit, lo_open=lo_open))
    return out


def _figure_file(path: Path, field: str) -> Path:
    """A figure's output path: a suffix matplotlib writes, a place that can be written."""
    from layline.errors import field_error
    from layline.files import check_file

    formats = (".png", ".pdf", ".svg", ".svgz", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff", ".webp")
    if path.suffix.lower() not in formats:
        raise field_error(field, str(path), f"a name ending in one of {', '.join(formats)}")
    return check_file(path, field)


def _kept(path: Path, existed: bool) -> str:
    return f"{path} unchanged" if existed else "nothing written"


@contextlib.contextmanager
def _first_run(cold: bool, what: str, seconds: str):
    """Before a compile on a cold cache: one line saying so and about how long (a spinner on a terminal);
    nothing when the cache is warm. Yields a function that stops the spinner."""
    if not cold:
        yield lambda: None
        return
    from layline import _cache_root, source_digest

    where = _cache_root(source_digest())
    _say(f"first run of this layline: compiling {what} into {where}, about {seconds} (once; later runs start "
         "at once)")
    status = err_console.status(f"compiling {what}…", spinner="dots") if err_console.is_terminal else None
    if status is not None:
        status.start()
    stopped = []

    def stop():
        if status is not None and not stopped:
            stopped.append(True)
            status.stop()

    try:
        yield stop
    finally:
        stop()


def _vpp_cold() -> bool:
    """Whether the VPP's compiled solver is missing from layline's compile cache."""
    cache = os.environ.get("NUMBA_CACHE_DIR")
    if not cache:
        return False
    tag = f"py{sys.version_info.major}{sys.version_info.minor}"
    return next(Path(cache).glob(f"*/vpp.solve_grid-*.{tag}.nbi"), None) is None


def _cost(what: str, seconds: float, record_bytes: float, force: bool, detail: str) -> None:
    """Say what a long job costs before it starts; beyond the hard limits refuse it unless ``force``."""
    from layline.errors import ConfigError

    def hm(s):
        return f"{s / 3600.0:.1f} h" if s >= 3600.0 else f"{s / 60.0:.0f} min" if s >= 60.0 else f"{s:.0f} s"

    big = seconds > HARD_LIMIT_S or record_bytes > RECORD_LIMIT_BYTES
    if big and not force:
        raise ConfigError(
            f"{what}: {detail}: about {hm(seconds)} and {record_bytes / 1e9:.1f} GB of records on this machine's "
            f"benchmark figures: expected at most {hm(HARD_LIMIT_S)} and {RECORD_LIMIT_BYTES / 1e9:.0f} GB, or "
            "--force to run it anyway")
    if seconds > NOTICE_S or big:
        _say(f"{what}: {detail}: about {hm(seconds)} on this machine's benchmark figures")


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
    compare: Path | None = typer.Option(None, "--compare", help="a published polar to put beside ours"),
    boat: str | None = typer.Option(None, "--boat", help="which boat of a multi-boat ORC file to compare with"),
    heel_max: float | None = typer.Option(None, "--heel-max", help="heel limit in degrees, 1-60 (default: the "
                                          "yacht's)"),
) -> None:
    """Solve the steady-state polar of a yacht (VPP on the same forces as the simulator)."""
    import math
    import warnings

    from layline.errors import field_error
    from layline.files import check_file

    # every argument and output path checked before the yacht is read or a point is solved
    tws_kn = parse_float_list(tws, "--tws", 0.0, 60.0, "kn", lo_open=True)
    twa_deg = parse_float_list(twa, "--twa", 0.0, 180.0, "deg")
    if heel_max is not None:
        _check("--heel-max", heel_max, 1.0, 60.0, "deg")
    if fmt not in ("csv", "opencpn", "qtvlm", "orc-csv", "expedition"):
        raise field_error("--format", fmt, "one of csv, opencpn, qtvlm, orc-csv, expedition")
    if output is not None:
        check_file(output, "--output")
    if plot is not None:
        _figure_file(plot, "--plot")

    import numpy as np
    from rich.table import Table

    from layline.io.polars import PolarTable, compare_polars, polar_to_text, read_polar, write_polar
    from layline.units import KNOT
    from layline.yacht.params import load_yacht

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        y = load_yacht(yacht)
    for w in caught:
        _say(f"warning: {w.message}")
    theirs = read_polar(compare, boat=boat) if compare is not None else None
    default_tws = theirs.tws_kn.tolist() if theirs is not None else [6, 8, 10, 12, 14, 16, 20]
    default_twa = theirs.twa_deg.tolist() if theirs is not None else [
        32, 36, 40, 45, 52, 60, 70, 75, 80, 90, 100, 110, 120, 135, 150, 165, 180]
    tws_kn = sorted(set(tws_kn or default_tws))
    twa_deg = sorted(set(twa_deg or default_twa))
    solve_twa = [a for a in twa_deg if a > 0.0]
    hmax = math.radians(heel_max) if heel_max is not None else None
    points = len(tws_kn) * len(solve_twa)
    if points * POLAR_POINT_COST_S > 30.0:
        _say(f"polar: {points} points, about {points * POLAR_POINT_COST_S:.0f} s")
    try:
        with _first_run(_vpp_cold(), "the VPP solver", "10-40 s"):
            from layline.vpp import polar as solve_polar

            p = solve_polar(y, np.asarray(tws_kn) * KNOT, np.radians(solve_twa), heel_max=hmax)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted; {_kept(output, output.exists()) if output else 'nothing written'}") \
            from None
    bsp = p.speed_kn().T  # (n_twa, n_tws)
    if len(solve_twa) < len(twa_deg):  # TWA 0: head to wind, no drive
        bsp = np.vstack([np.zeros((1, bsp.shape[1])), bsp])
    table = PolarTable(
        tws_kn=np.asarray(tws_kn), twa_deg=np.asarray(twa_deg), bsp_kn=bsp,
        beat_angle_deg=np.degrees(p.beat_twa), beat_vmg_kn=p.beat_vmg / KNOT,
        run_angle_deg=np.degrees(p.run_twa), run_vmg_kn=p.run_vmg / KNOT, name=y.name, source="layline VPP",
    )
    if output is not None:
        write_polar(table, output, fmt)
        console.print(f"polar written to {output}", markup=False, highlight=False)
    else:
        console.print(polar_to_text(table, fmt), markup=False, highlight=False)
    t = Table(title=f"{y.name}: best VMG")
    for col in ("TWS kn", "beat TWA", "beat BSP kn", "beat VMG kn", "run TWA", "run BSP kn", "run VMG kn"):
        t.add_column(col, justify="right")
    for i, w in enumerate(tws_kn):
        t.add_row(f"{w:g}", f"{math.degrees(p.beat_twa[i]):.1f}", f"{p.beat_speed[i] / KNOT:.2f}",
                  f"{p.beat_vmg[i] / KNOT:.2f}", f"{math.degrees(p.run_twa[i]):.1f}",
                  f"{p.run_speed[i] / KNOT:.2f}", f"{p.run_vmg[i] / KNOT:.2f}")
    console.print(t)
    if not p.feasible.all():
        bad = [(tws_kn[i], solve_twa[j]) for i, j in zip(*np.nonzero(~p.feasible))]
        _say(f"warning: no equilibrium within the heel and rudder limits at (TWS kn, TWA deg) {bad}")
    if theirs is not None:
        ds = compare_polars(table, theirs)
        diff = ds["diff_pct"].to_pandas()
        ct = Table(title=f"ours vs {compare.name}: difference in % of theirs (rows TWA, columns TWS kn)")
        ct.add_column("TWA")
        for w in diff.index:
            ct.add_column(f"{w:g}", justify="right")
        for a in diff.columns:
            ct.add_row(f"{a:g}", *[("" if np.isnan(v) else f"{v:+.1f}") for v in diff[a].values])
        console.print(ct)
        vals = np.abs(ds["diff_pct"].values)
        vals = vals[np.isfinite(vals)]
        if vals.size:
            console.print(f"median |difference| {np.median(vals):.2f} %, max {vals.max():.2f} %")
    if plot is not None:
        from layline.viz.figure import save
        from layline.viz.polar import polar_diagram

        fig = polar_diagram(
            np.asarray(tws_kn), np.asarray(twa_deg), bsp,
            beat=(np.degrees(p.beat_twa), p.beat_speed / KNOT), run=(np.degrees(p.run_twa), p.run_speed / KNOT),
            title=f"{y.name} polar (layline VPP)",
        )
        if theirs is not None:
            ax = fig.axes[0]
            for j in range(theirs.tws_kn.size):
                ax.plot(np.radians(theirs.twa_deg), theirs.bsp_kn[:, j], "k:", lw=0.8,
                        label=f"{compare.name}" if j == 0 else None)
            ax.legend(loc="lower left", fontsize=7)
        save(fig, plot)
        console.print(f"polar diagram written to {plot}", markup=False, highlight=False)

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

    _check("--alpha", alpha, 0.0, 1.0)
    if risk_aversion is not None:
        _check("--risk-aversion", risk_aversion, -1e6, 1e6, "1/payoff")
    m = PayoffMatrix.from_csv(matrix)
    p = parse_float_list(probabilities, "--probabilities")  # the library names the outcome of a bad one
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
    output: Path = typer.Option(
        Path("casestudy"), "-o", "--output", help="Directory for the JSON, report and figures."
    ),
) -> None:
    """The seed paper's case study (§6): tack, do not tack or delay on a 10° header; payoffs and criteria."""
    import time as _time

    from layline.files import check_dir

    check_dir(output, "--output", files=("casestudy.json", "casestudy.md"))

    from layline import precompile

    cold = precompile.cold()
    precompile.start()  # on a cold compile cache a second process compiles the crew meanwhile

    from rich.markup import escape
    from rich.table import Table

    t0 = _time.perf_counter()
    existed = (output / "casestudy.json").exists()
    try:
        with _first_run(cold, "the race kernel", "10-60 s"):
            from layline.experiment import casestudy
            from layline.viz.casestudy import case_study_figures

            out = casestudy(output, figures=case_study_figures)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted; {output} may hold some of the new files" if existed or output.exists()
                          else "interrupted; nothing written") from None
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


def _scheduler_client(address: str):
    """A ``distributed.Client`` on a scheduler address; one ConfigError line within a few seconds when the
    address is not one or nobody answers there."""
    import re

    from layline.errors import ConfigError, field_error

    if not re.fullmatch(r"(?:(?:tcp|tls|ws|wss|inproc|ucx)://)?[\w.\-\[\]:]+:\d{1,5}", address.strip()):
        raise field_error("--scheduler", address, "a dask scheduler address such as tcp://127.0.0.1:8786")
    import logging

    from distributed import Client

    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL)
    try:
        return Client(address.strip(), timeout="3s")
    except (OSError, TimeoutError, ValueError) as exc:
        why = " ".join(str(exc).split())[:160] or type(exc).__name__
        raise ConfigError(f"--scheduler = {address!r}: no dask scheduler answers there within 3 s ({why}): "
                          "expected a running scheduler (`dask scheduler`), or no --scheduler for a local cluster") \
            from None


def check_experiment(exp) -> None:
    """Reject what the sweep's build would, before a worker starts: ``scenario.check`` (the course laid, a
    gridded wind's file read and covering the course, a wind at every start) on the base scenario with
    every factor level, alternative and outcome (each at least once, not their product)."""
    from layline import scenario as scn
    from layline.experiment import RunSpec, variant

    n = max([len(exp.alternatives), len(exp.outcomes), *[len(f.levels) for f in exp.factors]])
    seen = set()
    for k in range(n):
        rs = RunSpec(0, tuple(k % len(f.levels) for f in exp.factors), k % len(exp.alternatives),
                     k % len(exp.outcomes), 0)
        key = (rs.combo, rs.alternative, rs.outcome)
        if key in seen:
            continue
        seen.add(key)
        parts = [f"{f.name}={f.levels[j]!r}" for f, j in zip(exp.factors, rs.combo, strict=True)]
        parts += [f"alternative {exp.alternatives[rs.alternative].name}", f"outcome {exp.outcomes[rs.outcome].name}"]
        where = f"{exp.name} ({', '.join(parts)})"
        sc = scn.scenario_from_dict(variant(exp, rs), where=where)
        _in_file(where, scn.check, sc)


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

    _check("--workers", workers, 1, MAX_WORKERS, whole=True)
    if chunk_runs is not None:
        _check("--chunk-runs", chunk_runs, 1, 1_000_000, whole=True)
    if stop_after is not None:
        _check("--stop-after", stop_after, 1, 1_000_000, whole=True)
    check_dir(output, "--output", files=("results.nc", "manifest.json", "chunks.log"))
    if (output / "chunks").exists() and not (output / "chunks").is_dir():
        from layline.files import OutputError

        raise OutputError(f"--output = {str(output)!r}: {str(output / 'chunks')!r} is a file: expected a directory")

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from layline import precompile
    from layline import scenario as scn
    from layline.experiment import load_experiment, n_runs, sweep

    exp = load_experiment(experiment)
    check_experiment(exp)
    base = scn.size(scn.scenario_from_dict(exp.base_scenario, where=str(experiment)))
    runs = n_runs(exp)
    seconds = runs * base.boat_steps * STEP_COST_S / (1 if scheduler else workers)
    _cost(f"sweep {exp.name}", seconds, 0.0, force,
          f"{runs} runs x {base.boats} boats x {base.steps} steps")
    address = scheduler
    if address is None:
        import dask

        address = dask.config.get("scheduler-address", None)
    client = _scheduler_client(address) if address else None
    cold = precompile.cold() and client is None
    counts = {"done": 0, "total": None}
    try:
        with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                      TextColumn("{task.fields[runs]}"), TimeRemainingColumn(), console=err_console,
                      transient=True) as prog:
            task = prog.add_task(f"sweep {exp.name}: chunks", total=None, runs="")

            def tick(done, total, runs_done, runs_total):
                counts.update(done=done, total=total)
                prog.update(task, completed=done, total=total, runs=f"runs {runs_done}/{runs_total}")

            if cold:
                _say("first run of this layline: the workers compile the race kernel, about 10-60 s (once)")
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


# [commands: files]


@app.command("export")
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
        _check("--run", run, 0, 10_000_000, whole=True)
    if interval is not None:
        _check("--interval", interval, 0.0, 86400.0, "s", lo_open=True)
    if magvar is not None:
        _check("--magvar", magvar, -180.0, 180.0, "deg")
    check_file(output, "--output")

    from layline.io.export import export_results

    path, tracks = export_results(_load_results(results), output, fmt, boat=boat, run=run, interval_s=interval,
                                  magvar_deg=magvar)
    points = sum(len(t) for t in tracks)
    console.print(f"{len(tracks)} boat(s), {points} samples written to {path}", markup=False, highlight=False)

# [commands: replay]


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


@app.command("plot")
def plot_cmd(
    results: Path = typer.Argument(..., help="a results file (results.nc written by `layline race`)"),
    kind: str = typer.Option(..., "--kind", "-k", help="track, history or fleet"),
    output: Path = typer.Option(..., "-o", "--output", help="the figure file (.png, .svg, .pdf)"),
    boat: str | None = typer.Option(
        None, "--boat", "-b", help="history: the boat (default: the first); track: boats, comma-separated"),
    run: int = typer.Option(0, "--run", help="the run of a multi-run results file"),
    at: float | None = typer.Option(
        None, "--time", help="track: draw the tracks up to this time [s] and the laylines at its wind"),
) -> None:
    """Plot a race from its results: tracks with marks and laylines, a boat's time histories, or the fleet."""
    from layline.errors import field_error

    kinds = ("track", "history", "fleet")
    if kind not in kinds:
        raise field_error("--kind", kind, f"one of {', '.join(kinds)}")
    _check("--run", run, 0, 10_000_000, whole=True)
    if at is not None:
        _check("--time", at, 0.0, 1.0e6, "s")
    _figure_file(output, "--output")

    from layline.viz import race as plots
    from layline.viz.figure import save

    ds = _load_results(results)
    if kind == "track":
        fig = plots.track_plot(ds, run=run, boats=_boat_option(boat), t=at)
    elif kind == "history":
        fig = plots.history_plot(ds, run=run, boat=_boat_option(boat))
    else:
        fig = plots.fleet_plot(ds, run=run)
    path = save(fig, output)
    console.print(f"{kind} plot written to {path}", markup=False, highlight=False)


@app.command("replay")
def replay_cmd(
    results: Path = typer.Argument(..., help="a results file (results.nc written by `layline race`)"),
    output: Path = typer.Option(Path("race.html"), "-o", "--output", help="the replay page (.html)"),
    run: int = typer.Option(0, "--run", help="the run of a multi-run results file"),
    rate_hz: float = typer.Option(2.0, "--rate-hz", help="samples per second kept in the page (0-50]"),
    x3d: Path | None = typer.Option(None, "--x3d", help="also write the scene as X3D to this file"),
) -> None:
    """Write the self-contained 3D replay page of a race (and optionally its X3D scene)."""
    from layline.files import check_file

    _check("--run", run, 0, 10_000_000, whole=True)
    _check("--rate-hz", rate_hz, 0.0, 50.0, "Hz", lo_open=True)
    check_file(output, "--output")
    if x3d is not None:
        check_file(x3d, "--x3d")

    from layline.viz.replay import replay_data_from_dataset, write_html
    from layline.viz.x3d import write_x3d

    ds = _load_results(results)
    data = replay_data_from_dataset(ds, run=run, rate_hz=rate_hz)
    path = write_html(data, output)
    if x3d is not None:
        write_x3d(data, x3d)
    size = path.stat().st_size / 1e6
    console.print(f"replay written to {path} ({size:.1f} MB)", markup=False, highlight=False)
    if x3d is not None:
        console.print(f"X3D scene written to {x3d}", markup=False, highlight=False)


@app.command("animate")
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

    _check("--run", run, 0, 10_000_000, whole=True)
    _check("--fps", fps, 1.0, 60.0)
    _check("--speed", speed, 0.0, 10_000.0, lo_open=True)
    _check("--dpi", dpi, 10.0, 600.0)
    check_file(output, "--output")

    from layline.viz.animate import animate_race

    ds = _load_results(results)
    try:
        path = animate_race(ds, output, run=run, fps=fps, speed=speed, boats=_boat_option(boat), dpi=dpi)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted; {_kept(output, output.exists())}") from None
    console.print(f"animation written to {path}", markup=False, highlight=False)

# [commands: race]


def _is_experiment(path: Path) -> bool:
    """Whether a TOML file is an experiment (it has ``base`` and ``alternatives``) rather than a scenario."""
    from layline.inputs import read_toml

    data, _ = read_toml(path, "file")
    return "base" in data and "alternatives" in data


@app.command()
def validate(path: Path = typer.Argument(..., help="a scenario or an experiment TOML file")) -> None:
    """Check a scenario file as `layline race` would, without sailing it: every table, yacht and crew
    setting, the course laid, the wind built (a gridded file read) and a wind at every boat's start;
    an experiment file as `layline sweep` would (every factor level, alternative and outcome, each
    checked as a scenario); the first problem found as one line."""
    if _is_experiment(path):
        from layline.experiment import load_experiment, n_runs

        exp = load_experiment(path)
        check_experiment(exp)
        console.print(f"{path}: valid experiment {exp.name!r} with {n_runs(exp)} runs", markup=False,
                      highlight=False)
        return
    from layline.scenario import check, load, size

    sc = load(path)
    _in_file(path, check, sc)
    n = size(sc)
    console.print(f"{path}: valid scenario {sc.name!r} with {len(sc.boats)} boats, {n.steps} steps "
                  f"(about {max(1.0, n.boat_steps * STEP_COST_S):.0f} s to sail)", markup=False, highlight=False)


def _in_file(path: Path | str | None, fn, *args):
    """``fn(*args)`` with a ConfigError's line led by the scenario file it came from (as ``load``'s are)."""
    from layline.errors import ConfigError

    try:
        return fn(*args)
    except ConfigError as exc:
        if path is None or str(exc).startswith(f"{path}:"):
            raise
        raise ConfigError(f"{path}: {exc}") from None


def _race_table(ds, title: str):
    import math

    from rich.table import Table

    from layline.results import summary_table

    df = summary_table(ds)
    legs = [c for c in df.columns if c.startswith("leg")]
    t = Table(title=title)
    for col in ["pos", "boat", "status", "finish", *[f"leg {c[3:-2]}" for c in legs], "tacks", "gybes", "sailed nm"]:
        t.add_column(col, justify="right" if col not in ("boat", "status") else "left")

    def mmss(v):
        return "" if not math.isfinite(v) else f"{int(v // 60)}:{v % 60:04.1f}"

    for _, r in df.iterrows():
        t.add_row(str(r["position"]), r["boat"], r["status"], mmss(r["finish_time_s"]), *[mmss(r[c]) for c in legs],
                  str(r["tacks"]), str(r["gybes"]), f"{r.get('distance_nm', float('nan')):.2f}")
    return t


@app.command()
def race(
    scenario: Path | None = typer.Argument(None, help="a scenario TOML file (default: the embedded default race)"),
    output: Path = typer.Option(Path("out"), "-o", "--output", help="directory for results.nc (and the replay)"),
    replay: bool = typer.Option(False, "--replay", help="also write DIR/race.html, the 3D replay"),
    force: bool = typer.Option(False, "--force", help="Sail a race beyond the size limit (see the README)."),
) -> None:
    """Sail a race: a fleet of yachts and crews round the course; writes DIR/results.nc."""
    import time as _time

    from layline.files import check_dir

    files = ("results.nc", "race.html") if replay else ("results.nc",)
    check_dir(output, "--output", files=files)
    results_path = Path(output) / "results.nc"
    existed = results_path.exists()

    from layline import precompile
    from layline import scenario as scn

    sc = scn.load(scenario) if scenario is not None else scn.default()
    n = scn.size(sc)
    from layline.kernel.record import TRACK_VARS

    # the records (float64 per variable and sample), held twice while the dataset is built
    _cost(f"race {sc.name}", n.boat_steps * STEP_COST_S, n.boats * n.records * len(TRACK_VARS) * 8 * 2.0, force,
          f"{n.boats} boats x {n.steps} steps, {n.records} samples a boat")
    cold = precompile.cold()
    precompile.start()  # on a cold compile cache a second process compiles the crew meanwhile

    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    t0 = _time.perf_counter()
    try:
        with _first_run(cold, "the race kernel", "10-60 s") as compiled:
            from layline.results import save, to_dataset

            built = _in_file(scenario, scn.build, sc)
            prog = Progress(TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.fields[clock]}"),
                            TimeRemainingColumn(), console=err_console, transient=True)
            task = prog.add_task(f"sailing {sc.name}", total=built.duration, clock="0:00")

            def tick(t):
                if not prog.live.is_started:
                    compiled()
                    prog.start()
                prog.update(task, completed=t, clock=f"{int(t // 60)}:{int(t % 60):02d}")

            try:
                out = built.run(progress=tick)
            finally:
                prog.stop()
        ds = to_dataset(out, built)
        path = save(ds, results_path)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted; {_kept(results_path, existed)}") from None
    console.print(_race_table(ds, f"{sc.name}: {len(built.boats)} boats"))
    console.print(f"results written to {path} ({_time.perf_counter() - t0:.1f} s)", markup=False, highlight=False)
    if replay:
        from layline.viz.replay import write_replay

        try:
            html = write_replay(ds, Path(output) / "race.html")
        except KeyboardInterrupt:
            raise Interrupted(f"interrupted; {path} written, the replay not") from None
        console.print(f"replay written to {html}", markup=False, highlight=False)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``layline`` script (and of the tests): the exit code."""
    return app(args=argv, standalone_mode=False)


def _entry() -> None:
    from layline import precompile

    code = main()
    precompile.stop()
    # end without the interpreter's teardown: freeing the modules numba compiled took 0.4 s of a cold
    # ``layline race``. Every file a command writes is closed when it returns (a sweep closes its dask
    # cluster); the streams are flushed here.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    _entry()
