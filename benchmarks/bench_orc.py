"""Benchmark of `layline yacht from-orc`: a yacht file from an ORC certificate, fitted to its polar (issue 19).

Prints one JSON object as its last line: ``from_orc_fit_s`` (the worst wall time over the certificates
measured, of reading the certificate, estimating the yacht, fitting it on the winds up to 12 kn, comparing the
fit with the VPP polar at every wind and writing the yacht file — what ``layline yacht from-orc CERT`` does
after start-up, with numba's cache warm), ``from_orc_fit_median_s``, ``evaluations`` (VPP evaluations of the
slowest fit), ``certificates`` and ``threads``; ``first_call_s`` is the first certificate's time in this
process (numba's compile on a cold cache, loading it on a warm one), kept apart. Default: three
certificates of tests/data/orc (a light racer with both kinds of kite and nine winds, a 1970s
cruiser-racer, a modern racer-cruiser); ``--all`` every stored certificate.
Issue 19 asks for at most 60 s per certificate on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
import warnings
from pathlib import Path

from numba import get_num_threads

from layline.fit import compare, fit_yacht
from layline.io.certificates import certificate_polar, read_certificate
from layline.io.yachtfile import write_yacht
from layline.yacht.estimate import estimate_yacht
from layline.yacht.params import yacht_from_dict

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "orc"
DEFAULT = ("sun-fast-3200_FRA45674.json", "swan-38_GER2193.json", "x-41_ESP9041.json")


def from_orc(path: Path, out: Path) -> tuple[float, int]:
    t0 = time.perf_counter()
    cert, table = read_certificate(path)
    target = certificate_polar(table, path)
    res = fit_yacht(estimate_yacht(cert), target)
    compare(yacht_from_dict(res.data), target)
    write_yacht(res.data, out)
    return time.perf_counter() - t0, res.evaluations


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--all", action="store_true", help="every stored certificate")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    files = sorted(p.name for p in DATA.glob("*_*.json")) if args.all else list(DEFAULT)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        from_orc(DATA / files[0], Path(tmp) / "warm.toml")  # compiles on a cold cache, warms a hot one
        first = time.perf_counter() - t0
        times, evals = [], []
        for f in files:
            s, n = from_orc(DATA / f, Path(tmp) / "y.toml")
            times.append(s)
            evals.append(n)
            print(f"{f}: {s:.1f} s, {n} evaluations", flush=True)
    k = max(range(len(times)), key=times.__getitem__)
    print(json.dumps({
        "from_orc_fit_s": round(times[k], 2),
        "from_orc_fit_median_s": round(sorted(times)[len(times) // 2], 2),
        "evaluations": evals[k],
        "certificates": len(times),
        "first_call_s": round(first, 2),
        "threads": get_num_threads(),
    }))


if __name__ == "__main__":
    main()
