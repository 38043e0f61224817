"""Benchmark of the quick commands as whole processes, warm compile cache (issue 15 item 11).

Prints one JSON object as its LAST line: ``cli_yachts_s`` (``layline yachts``: start the interpreter, import,
read the built-in yachts, print the table, exit), ``cli_help_s`` (``layline --help``) and ``cli_validate_s``
(``layline validate tests/data/small_race.toml``: the scenario read, every table validated, the course laid,
the wind built and sampled at every start). Each is the median of ``--runs`` runs after one warm-up run (which
also fills the compile cache), measured with ``time.perf_counter`` around ``subprocess.run``. Also the
modules each command imported that a quick command should not (``*_heavy``): the race kernel, xarray, pandas,
matplotlib, scipy's interpolate/optimize (numba itself imports ``scipy`` and ``scipy.linalg`` for BLAS).
The target of ``cli_yachts_s`` is 0.6 s on an idle machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("layline.race", "layline.targets", "layline.vpp", "xarray", "pandas", "matplotlib", "scipy.interpolate",
         "scipy.optimize", "dask", "distributed")
COMMANDS = {
    "cli_yachts_s": ["yachts"],
    "cli_help_s": ["--help"],
    "cli_validate_s": ["validate", str(ROOT / "tests" / "data" / "small_race.toml")],
}
PROBE = ("import sys; from layline.cli import main; main({args!r}); "
         "print('MODULES', ' '.join(sorted(m for m in sys.modules if m in {heavy!r})), file=sys.stderr)")


def heavy_modules(args: list[str]) -> list[str]:
    """The heavy modules loaded by ``layline ARGS`` (run in a fresh interpreter)."""
    code = PROBE.format(args=args, heavy=set(HEAVY))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    line = [ln for ln in r.stderr.splitlines() if ln.startswith("MODULES")]
    return line[-1].split()[1:] if line else ["?"]


def measure(runs: int) -> dict:
    out = {}
    for key, args in COMMANDS.items():
        cmd = [sys.executable, "-m", "layline", *args]
        subprocess.run(cmd, capture_output=True, cwd=ROOT)  # warm-up (and the compile cache)
        times = []
        for _ in range(runs):
            t0 = time.perf_counter()
            subprocess.run(cmd, capture_output=True, cwd=ROOT, check=True)
            times.append(time.perf_counter() - t0)
        out[key] = round(statistics.median(times), 3)
        out[key.replace("_s", "_min_s")] = round(min(times), 3)
        out[key.replace("_s", "_heavy")] = heavy_modules(args)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    a = ap.parse_args(argv)
    print(json.dumps(measure(a.runs)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
