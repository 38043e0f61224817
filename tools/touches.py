"""Take apart the touching hulls of one of tools/fleet_starts.py's races (issue 17): what each crew saw and did.

    .venv/bin/python tools/touches.py K                 every touch of race K: the pair's last 12 s, their
                                                        events from 40 s before, the incidents between them
    .venv/bin/python tools/touches.py K --at 297.4      only the touches within a second of these times
    .venv/bin/python tools/touches.py K --probe G R T0 T1 [--every S]
                                                        boat G's view of the rules every S s (0.4) from T0 to
                                                        T1, and boat R's crew: the race sailed again to T0

A touch is an episode of ``fleet_starts.touching`` (two hulls touching in the 0.2 s records). The probe reads
the kernel's state between steps (``race.Runner.advance``): G's steering mode and target, her keep-clear
state, what the rules' kernel told her crew (the boat she must keep clear of, the time to contact, the rule,
the least bear-away and head-up that clear, whether a tack is clear, rule 14), and R's heading, speed, mode,
target and whether a boat is keeping clear of her. Angles in degrees; TWA signed, + over starboard.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import fleet_starts as fs  # noqa: E402

from layline.crew import navstate as N  # noqa: E402
from layline.crew import observation as O  # noqa: E402
from layline.events import EVENT_NAMES  # noqa: E402
from layline.kernel.record import index  # noqa: E402
from layline.yacht import dynamics as dyn  # noqa: E402

D = math.degrees


def report(k: int, at: list[float]) -> None:
    out = fs.race(k)
    tr = out.traj
    ix, iy, ih, iu = index("x"), index("y"), index("heading"), index("u")
    rec = float(out.time[1] - out.time[0])
    for tt, a, b in fs.touching(out):
        if at and not any(abs(tt - x) < 1.0 for x in at):
            continue
        print(f"touch at {tt} s: B{a:02d} and B{b:02d}")
        j1 = int(round(tt / rec))
        for j in range(max(0, j1 - int(round(12.0 / rec))), j1 + 1, max(1, int(round(1.0 / rec)))):
            dx, dy = tr[b, ix, j] - tr[a, ix, j], tr[b, iy, j] - tr[a, iy, j]
            print(f"  t {out.time[j]:6.1f}  apart {math.hypot(dx, dy):5.1f} m"
                  f"  bearing {D(math.atan2(dx, dy)) % 360:4.0f}"
                  f"  | B{a:02d} heading {D(tr[a, ih, j]) % 360:4.0f} u {tr[a, iu, j]:4.2f}"
                  f"  | B{b:02d} heading {D(tr[b, ih, j]) % 360:4.0f} u {tr[b, iu, j]:4.2f}")
        for q in (a, b):
            ev = [(round(t, 1), EVENT_NAMES[kind], round(v, 1)) for t, kind, v in out.events[q]
                  if tt - 40 <= t <= tt + 3]
            print(f"  events B{q:02d}: {ev}")
        names = {f"B{a:02d}", f"B{b:02d}"}
        print("  incidents:", [(round(i["t"], 1), i["boat"], i["other"], i["rule"], i["contact"]) for i in out.incidents
                               if abs(i["t"] - tt) < 40 and {i["boat"], i["other"]} & names])


def probe(k: int, g: int, r: int, t0: float, t1: float, every: float) -> None:
    race = fs.build(k)
    run = race.runner()
    step = int(round(t0 / race.dt))
    run.advance(step)
    while step * race.dt <= t1:
        s = run.state
        o, n = s.OBS[g], s.NS[g]
        yg, yr = s.Y[g], s.Y[r]
        dx, dy = yr[dyn.IX] - yg[dyn.IX], yr[dyn.IY] - yg[dyn.IY]
        print(f"t {step * race.dt:6.1f} apart {math.hypot(dx, dy):5.1f} | G heading {D(yg[dyn.IPSI]) % 360:4.0f} "
              f"twa {D(o[O.O_TWA]):5.0f} mode {n[N.NS_MODE]:.0f} target {D(n[N.NS_TARGET]):6.1f} "
              f"avoid {n[N.NS_AVOID]:.0f}/{n[N.NS_AVOID_OTHER]:.0f} | keep clear of {o[O.O_GW_OTHER]:.0f} "
              f"in {o[O.O_GW_T]:5.1f} s rule {o[O.O_GW_RULE]:.0f} down {D(o[O.O_GW_DOWN]):5.1f} "
              f"up {D(o[O.O_GW_UP]):5.1f} tack ok {o[O.O_TACK_OK]:.0f} r14 {o[O.O_R14]:.0f} "
              f"| R heading {D(yr[dyn.IPSI]) % 360:4.0f} twa {D(s.OBS[r, O.O_TWA]):5.0f} u {yr[dyn.IU]:4.2f} "
              f"mode {s.NS[r, N.NS_MODE]:.0f} target {D(s.NS[r, N.NS_TARGET]):6.1f} "
              f"kept clear of {s.OBS[r, O.O_ROW_BUSY]:.0f}")
        step += max(1, int(round(every / race.dt)))
        run.advance(step)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("k", type=int, help="the race (fleet_starts' k)")
    ap.add_argument("--at", type=float, nargs="*", default=[], help="only the touches near these times [s]")
    ap.add_argument("--probe", type=float, nargs=4, metavar=("G", "R", "T0", "T1"))
    ap.add_argument("--every", type=float, default=0.4, help="the probe's interval [s]")
    ns = ap.parse_args()
    warnings.simplefilter("ignore")
    if ns.probe:
        g, r, t0, t1 = ns.probe
        probe(ns.k, int(g), int(r), t0, t1, ns.every)
    else:
        report(ns.k, ns.at)


if __name__ == "__main__":
    main()
