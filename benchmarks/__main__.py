"""Every benchmark in one run (``make bench``, ``python -m benchmarks``): one JSON of all their figures.

Runs each ``benchmarks/<name>.py`` in turn (one at a time, so no two compete for the cores) as
``python -m benchmarks.<name>`` from the repository root, reads the JSON object its last line prints, and
writes one JSON (``-o``, default ``out/bench.json``; to a temporary file renamed) with:

- ``commit`` (``git rev-parse HEAD``) and ``dirty`` (tracked files changed since it), ``date`` (UTC, ISO
  8601) and ``wall_s`` (the whole run);
- ``machine``: ``cpu_count``, ``load_average_start`` and ``load_average_end`` (1, 5, 15 min), ``platform``,
  ``python``;
- ``quick``: whether every script ran at its ``--quick`` size;
- ``scripts``: per script its ``size`` ("full" or "quick"), ``argv``, ``wall_s``, ``returncode`` and
  ``figures`` (the script's JSON), or ``error`` (the end of its stderr) when it failed.

Sizes: the scripts whose figures the README quotes (``README_FIGURES``) run at full size, the others at
their ``--quick`` size; ``--quick`` runs all of them quick (a smoke run of the machinery, not figures to
quote). A script without a ``--quick`` option always runs at its one size ("full"). ``--only NAME ...``
runs some of them. The README's figures are taken from one full run, at the commit it states. Exit
status 1 if any script failed (the JSON is written all the same).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

from layline.files import write_text

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent
README_FIGURES = ("bench_physics", "bench_race", "bench_decision", "bench_orc", "random_races", "bench_interaction",
                  "bench_play", "bench_cli", "bench_polar_vs_python_vpp")
# options that change how a script runs, not what it measures (random_races: its figures do not
# depend on the number of processes, and nothing else runs beside it)
EXTRA_ARGS = {"random_races": ["--jobs", str(os.cpu_count() or 1)]}


def scripts() -> list[str]:
    """The benchmark scripts, by module name."""
    return sorted(p.stem for p in HERE.glob("*.py") if not p.stem.startswith("_"))


def _git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()


def last_json(stdout: str) -> dict | None:
    """The JSON object on the last line of stdout that holds one."""
    for line in reversed(stdout.strip().splitlines()):
        line = line.strip()
        if line.startswith("{"):
            try:
                return json.loads(line)
            except json.JSONDecodeError:
                continue
    return None


def has_quick(name: str) -> bool:
    """Whether the script takes ``--quick`` (a script without one always runs at its only size)."""
    return '"--quick"' in (HERE / f"{name}.py").read_text(encoding="utf-8")


def run_script(name: str, quick: bool) -> dict:
    size = "quick" if has_quick(name) and (quick or name not in README_FIGURES) else "full"
    argv = [sys.executable, "-m", f"benchmarks.{name}", *(["--quick"] if size == "quick" else []),
            *EXTRA_ARGS.get(name, [])]
    print(f"bench: {name} ({size}) ...", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    res = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
    row = {"size": size, "argv": argv[1:], "wall_s": round(time.perf_counter() - t0, 1),
           "returncode": res.returncode}
    figures = last_json(res.stdout)
    if res.returncode == 0 and figures is not None:
        row["figures"] = figures
    else:
        tail = (res.stderr.strip().splitlines() or [""])[-20:]
        row["error"] = "\n".join(tail) or f"no JSON line on stdout ({res.stdout[-500:]!r})"
        if figures is not None:
            row["figures"] = figures
    print(f"bench: {name} {'ok' if 'error' not in row else 'FAILED'} in {row['wall_s']} s", file=sys.stderr,
          flush=True)
    return row


def write_json(obj: dict, path: Path) -> None:
    """The figures as JSON, through a temporary file (``layline.files.write_text``)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text(path, json.dumps(obj, indent=1) + "\n", "the figures")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="every script at its --quick size")
    ap.add_argument("--only", nargs="+", metavar="NAME", help=f"some of: {', '.join(scripts())}")
    ap.add_argument("-o", "--output", type=Path, default=ROOT / "out" / "bench.json")
    ns = ap.parse_args(argv)
    names = scripts()
    if ns.only:
        unknown = sorted(set(ns.only) - set(names))
        if unknown:
            ap.error(f"--only {' '.join(unknown)}: expected some of {', '.join(names)}")
        names = [n for n in names if n in ns.only]
    t0 = time.perf_counter()
    out = {
        "format": 1,
        "commit": _git("rev-parse", "HEAD"),
        "dirty": bool(_git("status", "--porcelain", "--untracked-files=no")),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "machine": {"cpu_count": os.cpu_count(), "load_average_start": [round(v, 2) for v in os.getloadavg()],
                    "platform": platform.platform(), "python": platform.python_version()},
        "quick": ns.quick,
        "scripts": {},
    }
    for name in names:
        out["scripts"][name] = run_script(name, ns.quick)
    out["machine"]["load_average_end"] = [round(v, 2) for v in os.getloadavg()]
    out["wall_s"] = round(time.perf_counter() - t0, 1)
    write_json(out, ns.output)
    failed = [n for n, row in out["scripts"].items() if "error" in row]
    print(f"bench: {len(names) - len(failed)}/{len(names)} scripts ok, figures in {ns.output}"
          + (f"; failed: {', '.join(failed)}" if failed else ""), file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
