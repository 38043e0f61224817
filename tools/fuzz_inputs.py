"""Fuzz layline's inputs: seeded malformed variants of every input kind, each run through the CLI in-process.

Input kinds: scenario, yacht, experiment and decision-matrix files, polar and certificate files,
results files, weather files, and the CLI's own options. From a valid base of each kind the seeded
generator makes one variant per case: a value replaced (NaN, inf, 1e308, a negative, a huge integer,
text, a NUL character, 200,000 characters, an empty table...), a key deleted or misspelt, the bytes
of the file broken (truncated, not UTF-8, UTF-16, nested 50,000 deep, binary), a results file with
an axis emptied or transposed, an option given garbage. Each case runs the command a user would
run on it (``validate``, ``polar``, ``decide``, ``replay``, ...) through typer's ``CliRunner``; a
case that validates is also raced (scenario cases, ``--race``) where that is quick.

Every case must end in exit 0 with a result, or exit 2 with exactly one line on stderr starting
``error:`` (layline's first-run notice and ``warning:`` notes aside: a Python warning is a second
line); never a traceback, never longer than ``LIMIT_S`` of CPU time (``WALL_LIMIT_S`` on the clock:
the machine may be loaded). A case whose mutation put a value outside every documented bound (NaN,
inf, 1e308, a NUL character, 200,000 characters: ``must_refuse``) must not be accepted.

    python tools/fuzz_inputs.py --cases 2000 --seed 1      # prints counts as JSON
    python tools/fuzz_inputs.py --cases 40 --show          # and the cases that failed

``run(n, seed)`` is what ``tests/test_cli_fuzz.py`` calls with a quick size.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import json
import math
import random
import signal
import sys
import tempfile
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

LIMIT_S = 10.0  # a case using more CPU time than this counts as a hang (a few seconds is the norm)
WALL_LIMIT_S = 120.0  # ... and one running longer than this on the clock (a loaded machine is slow)
FIRST_RUN = "first run of this layline"

BAD_NUMBERS = [math.nan, math.inf, -math.inf, 1e308, -1e308]  # outside every bound: must be refused
ODD_NUMBERS = [0, -1, -1.0, 0.0, 1e-9, 1e9, 2**63 - 1, -(2**63), 3.5, 1, 360.0, -360.0, 1e6, 100]
ODD_VALUES = ["abc", "", True, False, [], {}, [1, 2], {"x": 1}, "2026-07-01", "yesterday at noon"]
BAD_TEXT = ["A\x00B", "x" * 200_000]  # must be refused where a name or text is read
ODD_TEXT = ["", " ", "</script><script>alert(1)</script>", "é" * 50, "a\nb", "\t", "../../etc/passwd"]

SCENARIO = {
    "name": "fuzz",
    "description": "a fuzz base",
    "simulation": {"dt_s": 0.05, "duration_s": 60.0, "record_interval_s": 5.0, "seed": 1,
                   "start_utc": "2026-07-01T12:00:00Z", "origin_lat_deg": 50.8, "origin_lon_deg": -1.3},
    "wind": {"tws_kn": 10.0, "twd_deg": 0.0, "components": [
        {"kind": "oscillating", "amplitude_deg": 5.0, "period_s": 300.0},
        {"kind": "gusts", "mean_interval_s": 60.0, "duration_s": 30.0, "strength_kn": 2.0},
        {"kind": "schedule", "changes": [{"time_s": 30.0, "dtwd_deg": 5.0}]}]},
    "course": {"kind": "windward_leeward", "leg_nm": 0.2, "laps": 1},
    "boats": [{"name": "A", "yacht": "acc-v5", "strategy": "tack_on_headers",
               "helmsman": {"gain_quality": 1.1, "weather_helm_twa_deg": [0.0, 180.0],
                            "weather_helm_rudder_deg": [0.0, 0.0]},
               "trimmer": {"lag_s": 1.0}, "start": {"tack": "port", "behind_line_m": 30.0}}],
}
MARKS_COURSE = {"kind": "marks", "start": {"a_nm": [-0.05, 0.0], "b_nm": [0.05, 0.0]},
                "marks": [{"x_nm": 0.0, "y_nm": 0.2, "rounding": "port"}, {"gate_nm": [[-0.03, 0.0], [0.03, 0.0]]}],
                "finish": {"a_nm": [-0.05, -0.05], "b_nm": [0.05, -0.05]}}


@dataclass
class Case:
    """One fuzz case: files to write, the CLI arguments, and whether the input must be refused."""

    kind: str
    what: str
    args: list[str]
    files: dict[str, bytes] = field(default_factory=dict)
    must_refuse: bool = False
    race: bool = False  # also race it if it validates


# --- mutations -------------------------------------------------------------------------------------


def _leaves(obj, path=()):
    """(path, value) of every leaf and table of a parsed TOML document."""
    if isinstance(obj, dict):
        yield path, obj
        for k, v in obj.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(obj, list):
        yield path, obj
        for i, v in enumerate(obj):
            yield from _leaves(v, path + (i,))
    else:
        yield path, obj


def _set(doc, path, value):
    node = doc
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


def _delete(doc, path):
    node = doc
    for p in path[:-1]:
        node = node[p]
    del node[path[-1]]


def mutate(doc: dict, rng: random.Random, exempt=()) -> tuple[dict, str, bool]:
    """A copy of ``doc`` with one seeded mutation: (doc, description, must_refuse)."""
    d = copy.deepcopy(doc)
    leaves = [(p, v) for p, v in _leaves(d) if p]
    path, value = rng.choice(leaves)
    name = ".".join(str(p) for p in path)
    op = rng.random()
    if isinstance(value, bool):
        new = rng.choice(ODD_VALUES + ODD_NUMBERS)
        _set(d, path, new)
        return d, f"{name} = {new!r}", False
    if isinstance(value, int | float):
        if op < 0.55 and path[-1] not in exempt:
            new = rng.choice(BAD_NUMBERS)
            _set(d, path, new)
            return d, f"{name} = {new!r}", True
        new = rng.choice(ODD_NUMBERS + ODD_VALUES)
        _set(d, path, new)
        return d, f"{name} = {new!r}", False
    if isinstance(value, str):
        if op < 0.4:
            new = rng.choice(BAD_TEXT)
            _set(d, path, new)
            return d, f"{name} = {new[:12]!r}... ({len(new)} chars)", True
        new = rng.choice(ODD_TEXT + ODD_NUMBERS + ODD_VALUES)
        _set(d, path, new)
        return d, f"{name} = {new!r}"[:80], False
    # a table or array
    if op < 0.3:
        _delete(d, path)
        return d, f"del {name}", False
    if op < 0.5 and isinstance(value, dict):
        value["no_such_key"] = 1.0
        return d, f"{name}.no_such_key = 1.0", False
    if op < 0.7 and isinstance(value, list):
        value.extend(copy.deepcopy(value[:1]) * rng.choice([1, 5, 300]))
        return d, f"{name} repeated", False
    new = rng.choice(ODD_VALUES + ODD_NUMBERS)
    _set(d, path, new)
    return d, f"{name} = {new!r}", False


def toml_bytes(doc: dict) -> bytes:
    import tomli_w

    return tomli_w.dumps(doc).encode()


def broken_bytes(good: bytes, rng: random.Random) -> tuple[bytes, str]:
    """The bytes of a text file broken: truncated, not UTF-8, UTF-16, binary, nested deep, empty."""
    k = rng.randrange(8)
    if k == 0:
        cut = rng.randrange(max(1, len(good)))
        return good[:cut], f"truncated at {cut}"
    if k == 1:
        return "# café\n".encode("latin-1") + good, "Latin-1 comment"
    if k == 2:
        return good.decode("utf-8", "replace").encode("utf-16"), "UTF-16"
    if k == 3:
        return bytes(rng.randrange(256) for _ in range(rng.choice([1, 100, 5000]))), "binary"
    if k == 4:
        n = rng.choice([50_000, 100_000])
        return b"x = " + b"[" * n + b"]" * n + b"\n", f"nested {n} deep"
    if k == 5:
        return b"", "empty"
    if k == 6:
        i = rng.randrange(max(1, len(good)))
        return good[:i] + b"\x00" + good[i:], "a NUL byte"
    return good.replace(b"=", b"", 1), "a '=' removed"


# --- the bases and the case generator --------------------------------------------------------------


class Bases:
    """The valid inputs the cases start from (built once in a work directory)."""

    def __init__(self, work: Path):
        from importlib import resources

        self.work = work
        self.yacht_text = resources.files("layline.yacht").joinpath("data", "yd41.toml").read_text(encoding="utf-8")
        self.yacht = tomllib.loads(self.yacht_text)
        repo = Path(__file__).resolve().parents[1]
        self.experiment = tomllib.loads((repo / "tests" / "data" / "exp_tiny.toml").read_text(encoding="utf-8"))
        self.matrix = (repo / "tests" / "data" / "decision_seed_table3.csv").read_bytes()
        self.polar_csv = (b"TWA\\TWS;6;8;10\n0;0;0;0\n45;4.5;5.5;6.0\n90;6.0;7.0;7.5\n150;4.8;6.1;7.0\n"
                          b"180;4.2;5.4;6.6\n")
        self.orc_json = json.dumps({"rms": [{"SailNo": "GBR1", "YachtName": "Fuzz", "Allowances": {
            "WindSpeeds": [6, 8, 10], "WindAngles": [52, 90, 150],
            "R52": [700.0, 600.0, 550.0], "R90": [600.0, 520.0, 480.0], "R150": [750.0, 600.0, 520.0],
            "Beat": [800.0, 700.0, 650.0], "Run": [900.0, 750.0, 650.0],
            "BeatAngle": [42.0, 41.0, 40.0], "GybeAngle": [145.0, 150.0, 160.0]}}]}).encode()
        self._results = None
        self._weather = None

    def results(self) -> Path:
        """A small results file (one tiny race, sailed once)."""
        if self._results is None:
            from layline import results, scenario

            d = copy.deepcopy(SCENARIO)
            d["wind"]["components"] = d["wind"]["components"][:1]
            sc = scenario.scenario_from_dict(d)
            race = scenario.build(sc)
            ds = results.to_dataset(race.run(), race)
            self._results = results.save(ds, self.work / "base-results.nc")
        return self._results

    def weather(self) -> Path:
        """A small gridded wind file (x/y in metres, three times)."""
        if self._weather is None:
            import numpy as np

            from layline.io.weather import write_wind_netcdf

            t = np.array([0.0, 600.0, 1200.0])
            x = np.linspace(-5000.0, 5000.0, 6)
            y = np.linspace(-5000.0, 5000.0, 6)
            u = np.zeros((3, 6, 6))
            v = np.full((3, 6, 6), -5.0)
            self._weather = write_wind_netcdf({"t": t, "x": x, "y": y, "u": u, "v": v}, self.work / "base-wind.nc")
        return self._weather


def _scenario_case(b: Bases, rng: random.Random, i: int) -> Case:
    doc = copy.deepcopy(SCENARIO)
    if rng.random() < 0.2:
        doc["course"] = copy.deepcopy(MARKS_COURSE)
    if rng.random() < 0.15:
        text, what = broken_bytes(toml_bytes(doc), rng)
        return Case("scenario", what, ["validate", f"s{i}.toml"], {f"s{i}.toml": text})
    d, what, must = mutate(doc, rng, exempt=("seed",))
    return Case("scenario", what, ["validate", f"s{i}.toml"], {f"s{i}.toml": toml_bytes(d)}, must, race=True)


def _yacht_case(b: Bases, rng: random.Random, i: int) -> Case:
    if rng.random() < 0.15:
        text, what = broken_bytes(b.yacht_text.encode(), rng)
        must = False
    else:
        d, what, must = mutate(b.yacht, rng)
        text = toml_bytes(d)
    files = {f"y{i}.toml": text}
    if rng.random() < 0.5:
        return Case("yacht", what, ["polar", f"y{i}.toml", "--tws", "10", "--twa", "90"], files, must)
    sc = copy.deepcopy(SCENARIO)
    sc["boats"][0]["yacht"] = f"y{i}.toml"
    files[f"s{i}.toml"] = toml_bytes(sc)
    return Case("yacht", what, ["validate", f"s{i}.toml"], files, must)


def _experiment_case(b: Bases, rng: random.Random, i: int) -> Case:
    if rng.random() < 0.15:
        text, what = broken_bytes(toml_bytes(b.experiment), rng)
        return Case("experiment", what, ["validate", f"e{i}.toml"], {f"e{i}.toml": text})
    d, what, must = mutate(b.experiment, rng, exempt=("seed",))
    return Case("experiment", what, ["validate", f"e{i}.toml"], {f"e{i}.toml": toml_bytes(d)}, must)


def _matrix_case(b: Bases, rng: random.Random, i: int) -> Case:
    rows = [r for r in b.matrix.decode().splitlines() if not r.startswith("#")]
    k = rng.randrange(4)
    if k == 0:
        text, what = broken_bytes(b.matrix, rng)
        must = False
    else:
        r = rng.randrange(1, len(rows))
        cells = rows[r].split(",")
        c = rng.randrange(len(cells))
        if k == 1:
            cells[c] = rng.choice(["nan", "inf", "-inf", "1e308", "-1e308"]) if c else "A\x00B"
            must = True
        elif k == 2:
            cells[c] = "x" * 200_000 if c == 0 else rng.choice(["", "abc", "1e12", "-0"])
            must = c == 0
        else:
            cells = cells[:-1]
            must = False
        rows[r] = ",".join(cells)
        text = ("\n".join(rows) + "\n").encode()
        what = f"row {r} cell {c}: {cells[c][:20] if c < len(cells) else 'removed'!r}"
    opts = rng.choice([[], ["--json"], ["-p", "0.1,0.2,0.3,0.4"], ["-p", "0.5,0.5"], ["-c", "nope"],
                       ["--alpha", rng.choice(["2", "nan", "-1", "0.3"])],
                       ["--risk-aversion", rng.choice(["1e308", "nan", "1e-300", "-5", "0.01"])]])
    return Case("matrix", what, ["decide", f"m{i}.csv", *opts], {f"m{i}.csv": text}, must and not opts[:1] == ["-c"])


def _polar_case(b: Bases, rng: random.Random, i: int) -> Case:
    if rng.random() < 0.5:
        name, good = f"p{i}.csv", b.polar_csv
    else:
        name, good = f"p{i}.json", b.orc_json
    if rng.random() < 0.5:
        text, what = broken_bytes(good, rng)
    else:
        s = good.decode()
        for _ in range(rng.randrange(1, 3)):
            digits = [j for j, ch in enumerate(s) if ch.isdigit()]
            j = rng.choice(digits)
            s = s[:j] + rng.choice(["nan", "inf", "-", "1e308", "", "9999", ";"]) + s[j + 1:]
        text, what = s.encode(), "a number replaced"
    return Case("polar", what, ["polar", "yd41", "--compare", name, "--tws", "10", "--twa", "90"], {name: text})


def _results_case(b: Bases, rng: random.Random, i: int) -> Case:
    import xarray as xr

    base = b.results()
    ds = xr.load_dataset(base)
    name = f"r{i}.nc"
    k = rng.randrange(8)
    if k == 0:
        data = base.read_bytes()
        cut = rng.randrange(len(data))
        path_bytes, what = data[:cut], f"truncated at {cut}"
    else:
        if k == 1:
            ds = ds.isel(time=slice(0, 0))
            what = "zero-length time"
        elif k == 2:
            ds = ds.transpose("time", "boat", "run", ...)
            what = "x stored as (time, boat, run)"
        elif k == 3:
            ds = ds.drop_vars(rng.choice(["status", "x", "event_kind", "heading", "course_px"]))
            what = "a variable dropped"
        elif k == 4:
            ds = ds.assign_coords(boat=["A\x00B"][: ds.sizes["boat"]] * ds.sizes["boat"])
            what = "a boat name with NUL"
        elif k == 5:
            ds["x"] = ds["x"] * math.nan
            what = "x all NaN"
        elif k == 6:
            ds = ds.isel(time=slice(0, 1))
            what = "one time sample"
        else:
            ds["event_boat"] = ds["event_boat"] + 7
            what = "events of boats that are not there"
        p = b.work / f"tmp-{name}"
        for v in list(ds.variables):
            if ds[v].dtype == object:
                ds[v] = ds[v].astype(str)
        try:
            ds.to_netcdf(p, engine="netcdf4")
        except Exception:  # netCDF4 cannot store every variant (an empty time axis with its encoding)
            for v in ds.variables:
                ds[v].encoding = {}
            ds.to_netcdf(p, engine="netcdf4")
        path_bytes = p.read_bytes()
        p.unlink()
    cmd = rng.choice([["replay", name, "-o", f"r{i}.html"], ["plot", name, "--kind", "track", "-o", f"r{i}.png"],
                      ["plot", name, "--kind", "history", "-o", f"r{i}.png"],
                      ["export", name, "-o", f"r{i}.gpx"],
                      ["animate", name, "-o", f"r{i}.gif", "--speed", "60", "--fps", "2"]])
    return Case("results", what, cmd, {name: path_bytes})


def _weather_case(b: Bases, rng: random.Random, i: int) -> Case:
    import numpy as np
    import xarray as xr

    ds = xr.load_dataset(b.weather())
    var = rng.choice([v for v in ds.data_vars])
    k = rng.randrange(6)
    arr = ds[var].values.copy()
    if k == 0:
        arr.flat[rng.randrange(arr.size)] = 1e30
        what, must = f"{var} 1e30 at one node", True
    elif k == 1:
        arr.flat[rng.randrange(arr.size)] = np.nan
        what, must = f"{var} NaN at one node", True
    elif k == 2:
        arr = -arr - 200.0
        what, must = f"{var} -200", True
    elif k == 3:
        ds[var].attrs["units"] = rng.choice(["furlongs", "", "knots", "km/h"])
        what, must = f"{var} units {ds[var].attrs['units']!r}", False
    elif k == 4:
        ds = ds.drop_vars(var)
        what, must = f"{var} dropped", False
    else:
        ds = ds.isel(x=slice(0, 1))
        what, must = "one x", False
    if k < 3:
        ds[var].values[...] = arr
    p = b.work / f"w{i}.nc"
    ds.to_netcdf(p, engine="netcdf4")
    data = p.read_bytes()
    p.unlink()
    sc = copy.deepcopy(SCENARIO)
    sc["wind"] = {"kind": "gridded", "file": f"w{i}.nc"}
    return Case("weather", what, ["validate", f"s{i}.toml"], {f"w{i}.nc": data, f"s{i}.toml": toml_bytes(sc)}, must)


def _option_case(b: Bases, rng: random.Random, i: int) -> Case:
    junk = rng.choice(["nan", "inf", "-inf", "1e308", "-1e308", "abc", "", "-1", "0", "1e-300", "2,3", "95"])
    must = junk in ("nan", "inf", "-inf", "1e308", "-1e308")
    k = rng.randrange(11)
    if k == 0:
        args, must = ["polar", "yd41", "--tws", "10", "--twa", "90", "--heel-max", junk], must or junk in ("95", "-1")
    elif k == 1:
        args = ["polar", "yd41", "--tws", junk, "--twa", "90"]
        must = must or junk == "95"
    elif k == 2:
        args = ["polar", "yd41", "--tws", "10", "--twa", junk]
        must = must
    elif k == 3:
        args = ["decide", str(b.work / "base.csv"), "--risk-aversion", junk]
    elif k == 4:
        # a missing experiment file: a --workers the CLI takes is then refused for the file, and no sweep sails
        args = ["sweep", str(b.work / "no-such-exp.toml"), "--workers", junk, "-o", str(b.work / f"sw{i}")]
    elif k == 5:
        args = [rng.choice(["race", "polar", "sweep", "replay", "nope"]), "--no-such-option"]
        must = False
    elif k == 6:
        args = [rng.choice(["polar", "decide", "replay", "plot", "export", "animate", "sweep"])]
        must = False
    elif k == 7:
        args = ["replay", str(b.results()), "--rate-hz", junk, "-o", f"o{i}.html"]
    elif k == 8:
        # few frames: an animation renders each one (seconds of CPU), whatever its input
        args = ["animate", str(b.results()), "--dpi", junk, "-o", f"o{i}.gif", "--speed", "60", "--fps", "2"]
        must = must or junk == "1e6"
    elif k == 9:
        target = rng.choice(["/dev/null/x", "/proc/x", f"f{i}", ".", f"missing{i}/x.csv"])
        args = ["polar", "yd41", "--tws", "10", "--twa", "90", "-o", target]
        must = target != f"f{i}"  # a file name in the working directory is a fine output
    else:
        args = ["export", str(b.results()), "-o", f"o{i}.gpx", "--interval", junk]
    return Case("option", f"{' '.join(args)[:80]}", args, {}, must)


GENERATORS = {
    "scenario": _scenario_case, "yacht": _yacht_case, "experiment": _experiment_case, "matrix": _matrix_case,
    "polar": _polar_case, "results": _results_case, "weather": _weather_case, "option": _option_case,
}


def cases(n: int, seed: int, bases: Bases) -> list[Case]:
    """``n`` seeded cases, the input kinds in turn."""
    rng = random.Random(seed)
    kinds = list(GENERATORS)
    return [GENERATORS[kinds[i % len(kinds)]](bases, rng, i) for i in range(n)]


# --- running and judging ---------------------------------------------------------------------------


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout


def judge(exit_code: int, stderr: str, exception: BaseException | None, seconds: float, case: Case) -> str:
    """``ok``, ``refused``, or what is wrong (``seconds``: CPU time): ``traceback``, ``hang``, ``absurd``
    (accepted although it must be refused), ``lines`` (an error over several lines), ``code`` (another
    exit code)."""
    if isinstance(exception, _Timeout) or seconds > LIMIT_S:
        return "hang"
    if exception is not None and not isinstance(exception, SystemExit):
        return "traceback"
    # layline's own notes (the first-run notice, "warning: ..." lines of a yacht outside the DSYHS ranges)
    # may come before a result or an error; anything else (a Python warning, a usage block) may not
    lines = [ln for ln in stderr.splitlines() if ln.strip() and not ln.startswith((FIRST_RUN, "warning: "))]
    if exit_code == 0:
        return "absurd" if case.must_refuse else "ok"
    if exit_code == 2:
        return "refused" if len(lines) == 1 and lines[0].startswith("error: ") else "lines"
    return "code"


def run_case(runner, app, case: Case, work: Path) -> tuple[str, float, str]:
    """Write the case's files in a fresh directory, run its command (and a race if it validated)."""
    import os

    d = Path(tempfile.mkdtemp(prefix="case-", dir=work))
    for name, data in case.files.items():
        (d / name).write_bytes(data)
    old = os.getcwd()
    os.chdir(d)
    t0 = time.process_time()
    signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(int(WALL_LIMIT_S))
    try:
        res = runner.invoke(app, case.args)
        verdict = judge(res.exit_code, res.stderr, res.exception, time.process_time() - t0, case)
        detail = res.stderr.strip().splitlines()[-1:] if res.stderr.strip() else []
        if res.exception is not None and not isinstance(res.exception, SystemExit):
            detail = [f"{type(res.exception).__name__}: {res.exception}"[:300]]
        if verdict == "ok" and case.race:
            res = runner.invoke(app, ["race", case.args[1], "-o", "out"])
            verdict = judge(res.exit_code, res.stderr, res.exception, time.process_time() - t0, case)
            if verdict != "ok" and res.exception is not None and not isinstance(res.exception, SystemExit):
                detail = [f"race: {type(res.exception).__name__}: {res.exception}"[:300]]
            elif verdict != "ok":
                detail = ["race: " + (res.stderr.strip().splitlines() or [""])[-1]]
    except _Timeout:
        verdict, detail = "hang", [f"over {WALL_LIMIT_S} s on the clock"]
    finally:
        signal.alarm(0)
        os.chdir(old)
    return verdict, time.process_time() - t0, (detail[0] if detail else "")


def run(n: int, seed: int, show: bool | str = False, race: bool = True) -> dict:
    """Run ``n`` seeded cases; the counts by verdict and input kind, the worst time, the failures."""
    import warnings

    from typer.testing import CliRunner

    from layline.cli import app

    warnings.simplefilter("default")  # a Python warning printed before an error counts against it ("lines")
    counts: dict[str, int] = {}
    by_kind: dict[str, dict[str, int]] = {}
    failures = []
    worst = 0.0
    with tempfile.TemporaryDirectory(prefix="layline-fuzz-") as tmp:
        work = Path(tmp)
        bases = Bases(work)
        (work / "base.csv").write_bytes(bases.matrix)
        (work / "base-exp.toml").write_bytes(toml_bytes(bases.experiment))
        runner = CliRunner()
        # warm the compile cache first (the results base has sailed a race): a case's time is its own, not a
        # first run's compile (which says so in one line and is timed in the README)
        runner.invoke(app, ["polar", "yd41", "--tws", "10", "--twa", "90"])
        for case in cases(n, seed, bases):
            if not race:
                case.race = False
            verdict, seconds, detail = run_case(runner, app, case, work)
            worst = max(worst, seconds)
            counts[verdict] = counts.get(verdict, 0) + 1
            k = by_kind.setdefault(case.kind, {})
            k[verdict] = k.get(verdict, 0) + 1
            if show == "all":
                print(json.dumps({"kind": case.kind, "what": case.what, "verdict": verdict, "detail": detail}),
                      file=sys.stderr)
            if verdict not in ("ok", "refused"):
                failures.append({"kind": case.kind, "what": case.what, "args": case.args[:6], "verdict": verdict,
                                 "detail": detail})
                if show is True:
                    print(json.dumps(failures[-1]), file=sys.stderr)
    bad = {v: counts.get(v, 0) for v in ("traceback", "hang", "absurd", "lines", "code")}
    return {"cases": n, "seed": seed, "counts": counts, "by_kind": by_kind, **bad,
            "worst_case_cpu_s": round(worst, 2), "failures": failures[:50]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--show", action="store_true", help="print each failing case as it happens (stderr)")
    ap.add_argument("--show-all", action="store_true", help="print every case and its verdict (stderr)")
    ap.add_argument("--no-race", action="store_true", help="do not race the scenario cases that validate")
    a = ap.parse_args(argv)
    with contextlib.redirect_stdout(sys.stderr):  # only the JSON on stdout
        out = run(a.cases, a.seed, "all" if a.show_all else a.show, race=not a.no_race)
    print(json.dumps(out, indent=1))
    return 0 if not any(out[v] for v in ("traceback", "hang", "absurd", "lines", "code")) else 1


if __name__ == "__main__":
    sys.exit(main())
