"""Close-hauled leeway and heel of the YD-41: layline's VPP against python-vpp's on the same boat (issue 20).

python-vpp (PyPI, marinlauber/Python-VPP, an ORC-style 3-DOF VPP) sails the YD-41 of physics.md §8.1 in
its README example. This script solves both VPPs at the same points (TWS at 10 m, TWA from the track;
main + jib only) and prints one JSON document: per point both models' boat speed, leeway, heel, flat and
reef, and the differences. It also re-solves each layline point in python-vpp's own hydrodynamics
(``HydroMod``) at layline's speed and heel: the leeway python-vpp's appendage model needs to carry
layline's side force there, which separates the side-force model (lift slopes, hull lift, heel factors)
from the two VPPs' different equilibria (their sails, crew righting moment and heel).

python-vpp is not a dependency of layline and this script installs nothing: it runs python-vpp in the
interpreter given by ``--peer-python`` (or the environment variable PYTHON_VPP_PYTHON), a virtual
environment where ``pip install python-vpp`` was done. Usage:

    python tools/leeway_vs_python_vpp.py --peer-python /path/to/venv/bin/python [--tws 4 6 8 10] [--twa 40 45 52]

Figures (layline at the commit that added this script, python-vpp 1.0.0) are quoted in docs/model.md §5.5.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import warnings

import numpy as np

KNOT = 1852.0 / 3600.0

# run by the peer interpreter: reads {"tws": [m/s], "twa": [deg], "states": [[vb, heel_deg, side_N], ...]}
# from stdin, writes the python-vpp results as JSON. Only python-vpp's public API is used (its README's
# YD-41, main + jib).
PEER = r"""
import json, sys, warnings
import numpy as np
from scipy.optimize import brentq
warnings.simplefilter("ignore")
from python_vpp import VPP, Yacht, Keel, Rudder, Main, Jib
from python_vpp import __version__
from python_vpp.HydroMod import HydroMod
req = json.load(sys.stdin)
def yd41():
    return Yacht(Name="YD41", Lwl=11.90, Vol=6.05, Bwl=3.18, Tc=0.4, WSA=28.20, Tmax=2.30, Amax=1.051,
                 Mass=6500, Ff=1.5, Fa=1.5, Boa=4.2, Loa=12.5,
                 App=[Keel(Cu=1.00, Cl=0.78, Span=1.90), Rudder(Cu=0.48, Cl=0.22, Span=1.15)],
                 Sails=[Main("MN1", P=16.60, E=5.60, Roach=0.1, BAD=1.0),
                        Jib("J1", I=16.20, J=5.10, LPG=5.40, HBI=1.8)])
kn = 0.5144
vpp = VPP(Yacht=yd41())
vpp.set_analysis(tws_range=np.array(req["tws"]) / kn, twa_range=np.array(req["twa"]))
vpp.run()
st = vpp.store[:, :, 0, :]  # [vb kn, heel deg, leeway deg, flat, red]
hydro = HydroMod(yd41())
need = []
for (tws, vb, heel, side) in req["states"]:
    f = lambda lw: hydro.update(vb, heel, lw, 0.0, tws)[1] - side
    try:
        need.append(brentq(f, 0.0, 20.0))
    except ValueError:
        need.append(None)
json.dump({"version": __version__, "store": st.tolist(), "leeway_for_layline_state": need}, sys.stdout)
"""


def layline_points(tws: np.ndarray, twa_deg: np.ndarray) -> dict:
    """layline's polar (main + jib) at the points, with the hydrodynamic side force of each equilibrium."""
    from layline.vpp import polar
    from layline.yacht import dynamics as dyn
    from layline.yacht.model import build_model
    from layline.yacht.params import load_yacht

    y = load_yacht("yd41")
    m = build_model(y)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = polar(y, tws, np.radians(twa_deg), sail_sets=["jib"])
    side = np.zeros(p.speed.shape)
    beta0 = np.zeros(p.speed.shape)
    ystate = dyn.new_state()
    dy = np.zeros(dyn.NSTATE)
    rec = np.zeros(dyn.NREC)
    for i in range(tws.size):
        for j in range(twa_deg.size):
            u, v, phi, delta = p.solution[i, j, :4]
            ystate[:] = 0.0
            ystate[dyn.IU], ystate[dyn.IV], ystate[dyn.IPHI], ystate[dyn.IDELTA] = u, v, phi, delta
            cmd = dyn.new_command(flat=p.flat[i, j], reef=p.reef[i, j])
            cmd[dyn.C_DELTA] = delta
            cmd[dyn.C_CREW] = 1.0
            dyn.evaluate(ystate, cmd, tws[i], p.twa[j] - p.leeway[i, j], m, dy, rec)
            names = dyn.REC_NAMES
            side[i, j] = abs(sum(rec[names.index(k)] for k in ("Y_hull", "Y_keel", "Y_rudder")))
            beta0[i, j] = (m.beta0_coef * abs(phi)) ** 2  # Keuning & Verwerft zero-lift leeway [deg]
    return {"p": p, "side": side, "beta0_deg": beta0}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--peer-python", default=os.environ.get("PYTHON_VPP_PYTHON"),
                    help="interpreter of a virtual environment with python-vpp installed (or PYTHON_VPP_PYTHON)")
    ap.add_argument("--tws", type=float, nargs="+", default=[4.0, 6.0, 8.0, 10.0], help="true wind speeds [m/s]")
    ap.add_argument("--twa", type=float, nargs="+", default=[40.0, 45.0, 52.0], help="true wind angles [deg]")
    a = ap.parse_args(argv)
    if not a.peer_python:
        print("--peer-python: not given (nor PYTHON_VPP_PYTHON): expected the python of a venv with python-vpp",
              file=sys.stderr)
        return 2
    tws = np.array(a.tws)
    twa = np.array(a.twa)
    ll = layline_points(tws, twa)
    p = ll["p"]
    states = [[float(tws[i]), float(p.speed[i, j]), abs(math.degrees(p.heel[i, j])), float(ll["side"][i, j])]
              for i in range(tws.size) for j in range(twa.size)]
    req = json.dumps({"tws": tws.tolist(), "twa": twa.tolist(), "states": states})
    run = subprocess.run([a.peer_python, "-c", PEER], input=req, capture_output=True, text=True, check=False)
    if run.returncode != 0:
        print(f"--peer-python {a.peer_python}: python-vpp failed:\n{run.stderr.strip()}", file=sys.stderr)
        return 2
    peer = json.loads(run.stdout)
    st = np.array(peer["store"])
    need = peer["leeway_for_layline_state"]
    points = []
    k = 0
    for i in range(tws.size):
        for j in range(twa.size):
            pv = st[i, j]
            lay = {
                "speed_kn": round(float(p.speed[i, j] / KNOT), 3),
                "leeway_deg": round(math.degrees(p.leeway[i, j]), 2),
                "heel_deg": round(abs(math.degrees(p.heel[i, j])), 2),
                "flat": round(float(p.flat[i, j]), 3),
                "reef": round(float(p.reef[i, j]), 3),
                "side_force_N": round(float(ll["side"][i, j]), 1),
                "beta0_deg": round(float(ll["beta0_deg"][i, j]), 2),
            }
            ok = pv[0] > 0.0
            peer_pt = {
                "speed_kn": round(float(pv[0]), 3) if ok else None,
                "leeway_deg": round(float(pv[2]), 2) if ok else None,
                "heel_deg": round(float(pv[1]), 2) if ok else None,
                "flat": round(float(pv[3]), 3) if ok else None,
                "red": round(float(pv[4]), 3) if ok else None,
                "leeway_for_layline_state_deg": None if need[k] is None else round(need[k], 2),
            }
            points.append({
                "tws": float(tws[i]), "twa_deg": float(twa[j]), "layline": lay, "python_vpp": peer_pt,
                "leeway_diff_deg": round(lay["leeway_deg"] - peer_pt["leeway_deg"], 2) if ok else None,
                "heel_diff_deg": round(lay["heel_deg"] - peer_pt["heel_deg"], 2) if ok else None,
            })
            k += 1
    print(json.dumps({"yacht": "YD-41 (physics.md §8.1), main + jib", "python_vpp_version": peer["version"],
                      "points": points}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
