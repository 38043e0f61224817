"""Benchmark: ``layline polar`` against python-vpp on the same 35 points of the YD-41, both as whole processes.

The grid: TWS 6, 8, 10, 12, 14, 16, 20 kn (layline's default) x TWA 45, 60, 90, 120, 150 deg: 35 points, all
sail sets (layline's jib, A2, A5; python-vpp's README YD-41 with main, jib and the A2 kite). Each side is timed
as a whole process with ``time.perf_counter`` around ``subprocess.run``: the interpreter's start, the imports,
building the yacht, solving the 35 points and printing (layline: its CSV and the VMG table; python-vpp:
``VPP.run()`` then ``write_csv``). layline runs warm (one unmeasured run first fills the numba cache); the best
of ``--runs`` runs of each side is reported.

python-vpp (PyPI ``python-vpp``, marinlauber/Python-VPP) is not a dependency of layline: it runs in the
interpreter given by ``--peer-python``, the environment variable ``PYTHON_VPP_PYTHON``, or
``/work/venvs/python-vpp/bin/python`` when it exists; without one the JSON says so (``python_vpp_s: null``).

Prints one JSON object as its LAST line: ``polar35_layline_s``, ``polar35_python_vpp_s``,
``polar35_speedup`` (python-vpp's time / layline's; issue 15 item 11 asks for at least 5),
``polar35_speedup_median_of_pairs`` (the two run in turn, the median of each pair's ratio) and the versions.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TWS_KN = [6, 8, 10, 12, 14, 16, 20]
TWA_DEG = [45, 60, 90, 120, 150]
DEFAULT_PEER = Path("/work/venvs/python-vpp/bin/python")

PEER = r"""
import sys, warnings
import numpy as np
warnings.simplefilter("ignore")
from python_vpp import VPP, Yacht, Keel, Rudder, Main, Jib, Kite
yacht = Yacht(Name="YD41", Lwl=11.90, Vol=6.05, Bwl=3.18, Tc=0.4, WSA=28.20, Tmax=2.30, Amax=1.051, Mass=6500,
              Ff=1.5, Fa=1.5, Boa=4.2, Loa=12.5,
              App=[Keel(Cu=1.00, Cl=0.78, Span=1.90), Rudder(Cu=0.48, Cl=0.22, Span=1.15)],
              Sails=[Main("MN1", P=16.60, E=5.60, Roach=0.1, BAD=1.0), Jib("J1", I=16.20, J=5.10, LPG=5.40, HBI=1.8),
                     Kite("A2", area=150.0, vce=9.55)])
vpp = VPP(Yacht=yacht)
vpp.set_analysis(tws_range=np.array(%(tws)r, dtype=float), twa_range=np.array(%(twa)r, dtype=float))
vpp.run()
vpp.write_csv(sys.argv[1])
"""


def _time(cmd, cwd: Path, env=None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, check=True)
    return time.perf_counter() - t0


def _best(cmd, runs: int, cwd: Path, env=None) -> float:
    return min(_time(cmd, cwd, env) for _ in range(runs))


def _peer(arg: str | None) -> Path | None:
    for cand in (arg, os.environ.get("PYTHON_VPP_PYTHON"), DEFAULT_PEER):
        if cand and Path(cand).is_file():
            return Path(cand)
    return None


def measure(runs: int, peer: Path | None) -> dict:
    from layline import __version__

    tws = ",".join(str(t) for t in TWS_KN)
    twa = ",".join(str(a) for a in TWA_DEG)
    out = {"grid": {"tws_kn": TWS_KN, "twa_deg": TWA_DEG, "points": len(TWS_KN) * len(TWA_DEG)},
           "layline_version": __version__}
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        cmd = [sys.executable, "-m", "layline", "polar", "yd41", "--tws", tws, "--twa", twa, "-o", "yd41.csv"]
        subprocess.run(cmd, cwd=d, capture_output=True, check=True)  # warm the compile cache
        if peer is None:
            out["polar35_layline_s"] = round(_best(cmd, runs, d), 3)
            out.update(polar35_python_vpp_s=None, polar35_speedup=None,
                       python_vpp="not found: give --peer-python (a venv with `pip install python-vpp`)")
            return out
        (d / "peer.py").write_text(PEER % {"tws": TWS_KN, "twa": TWA_DEG})
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        ver = subprocess.run([str(peer), "-c", "import importlib.metadata as m; print(m.version('python-vpp'))"],
                             capture_output=True, text=True, env=env)
        out["python_vpp_version"] = ver.stdout.strip() or "?"
        # the two sides in turn, so that a slow spell of a shared host falls on both (each side's best, and
        # the median of the ratios of the pairs)
        lay, pvp = [], []
        for _ in range(runs):
            lay.append(_time(cmd, d))
            pvp.append(_time([str(peer), "peer.py", "pvpp.csv"], d, env))
        out["polar35_layline_s"] = round(min(lay), 3)
        out["polar35_python_vpp_s"] = round(min(pvp), 3)
        out["polar35_speedup"] = round(out["polar35_python_vpp_s"] / out["polar35_layline_s"], 1)
        out["polar35_speedup_median_of_pairs"] = round(float(sorted(p / q for p, q in zip(pvp, lay))[runs // 2]), 1)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--peer-python", default=None, help="an interpreter with python-vpp installed")
    a = ap.parse_args(argv)
    print(json.dumps(measure(a.runs, _peer(a.peer_python))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
