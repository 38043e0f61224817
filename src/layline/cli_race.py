"""The race commands of the command line: ``layline validate`` (a scenario or an experiment) and ``layline race``.

Registered on the app by ``layline.cli``; what they check and print is described in each command's help.
Both check their paths and numbers before any work (``layline.cli_guards``): ``race`` its output
directory, the race's cost (``--force`` beyond the limits), says so before a first compile, shows a
progress bar, and on Ctrl-C exits 130 saying that the earlier results are unchanged.
"""

from __future__ import annotations

from pathlib import Path

import typer

from layline.cli_guards import STEP_COST_S, cold, console, cost_notice, err_console, first_run, kept
from layline.errors import Interrupted


def _is_experiment(path: Path) -> bool:
    """Whether a TOML file is an experiment (it has ``base`` and ``alternatives``) rather than a scenario."""
    from layline.inputs import read_toml

    data, _ = read_toml(path, "file")
    return "base" in data and "alternatives" in data


def validate(path: Path = typer.Argument(..., help="a scenario or an experiment TOML file")) -> None:
    """Check a scenario file as `layline race` would, without sailing it: every table, yacht and crew
    setting, the course laid, the wind built (a gridded file read) and a wind at every boat's start;
    an experiment file as `layline sweep` would (every factor level, alternative and outcome, each
    checked as a scenario); the first problem found as one line."""
    if _is_experiment(path):
        from layline.experiment import load_experiment, n_runs
        from layline.experiment.design import check as check_design

        exp = load_experiment(path)
        check_design(exp)
        console.print(f"{path}: valid experiment {exp.name!r} with {n_runs(exp)} runs", markup=False,
                      highlight=False)
        return
    from layline.scenario import check, load, size

    sc = load(path)
    with first_run(cold("bank.sample"), "the wind sampler and the course", "10-40 s"):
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
    cost_notice(f"race {sc.name}", n.boat_steps * STEP_COST_S, n.boats * n.records * len(TRACK_VARS) * 8 * 2.0, force,
          f"{n.boats} boats x {n.steps} steps, {n.records} samples a boat")
    is_cold = precompile.cold()
    precompile.start()  # on a cold compile cache a second process compiles the crew meanwhile

    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    t0 = _time.perf_counter()
    try:
        with first_run(is_cold, "the race kernel", "10-60 s") as compiled:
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
        raise Interrupted(f"interrupted; {kept(results_path, existed)}") from None
    console.print(_race_table(ds, f"{sc.name}: {len(built.boats)} boats"))
    if built.interaction.rules:
        from layline.results import incident_table

        inc = incident_table(ds)
        at_fault = inc["boat"].value_counts()
        console.print(f"racing rules: {len(inc)} incidents ({int(inc['contact'].sum())} with contact); penalties "
                      f"({built.interaction.penalty}): " + (", ".join(f"{b} {n}" for b, n in at_fault.items()) or
                                                            "none"), markup=False, highlight=False)
    console.print(f"results written to {path} ({_time.perf_counter() - t0:.1f} s)", markup=False, highlight=False)
    if replay:
        from layline.viz.replay import write_replay

        try:
            html = write_replay(ds, Path(output) / "race.html")
        except KeyboardInterrupt:
            raise Interrupted(f"interrupted; {path} written, the replay not") from None
        console.print(f"replay written to {html}", markup=False, highlight=False)
