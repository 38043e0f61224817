"""Six 20-boat starts with wind shadow and the racing rules: how often the crews meet in ways they do not
resolve (issue 17). The first is tests/interaction/test_fleet_rules.py's race.

    .venv/bin/python tools/fleet_starts.py [--races 6] [--first 0]

Each race: twenty yd41s on a 0.5 nm start line, 40 and 65 m behind it in turn, a 0.5 nm windward-leeward
course, an oscillating wind (6°, 300 s), 700 s (the start, the first beat and the windward mark); race k
has TWS 5, 4, 6, 7, 5, 6 m/s in turn, seed 5 + k and the six strategies rotated by k. The races are
deterministic (the seed changes nothing in them), so past the sixth the oscillation's period grows by 20 s
every six races (``--first 6``: six more). Prints one line per
race and, last, a JSON object: incidents, incidents with contact, episodes of two hulls touching in the
0.2 s records (a pair that touches in consecutive records is one episode), boats that rounded the
windward mark.
"""

from __future__ import annotations

import argparse
import json
import warnings

import numpy as np

from layline import scenario
from layline.events import EV_ROUNDING
from layline.interaction import hull as H
from layline.kernel.record import index

STRATEGIES = ("tack_on_headers", "layline", "favour_left", "favour_right", "conservative", "aggressive")
TWS = (5.0, 4.0, 6.0, 7.0, 5.0, 6.0)


def build(k: int):
    """Race k, built (``scenario.Race``), not yet sailed."""
    d = {"name": "fleet20", "simulation": {"dt_s": 0.05, "duration_s": 700.0, "record_interval_s": 0.2,
                                           "seed": 5 + k},
         "wind": {"tws_ms": TWS[k % len(TWS)], "twd_deg": 0.0,
                  "components": [{"kind": "oscillating", "amplitude_deg": 6.0, "period_s": 300.0 + 20.0 * (k // 6)}]},
         "course": {"kind": "windward_leeward", "leg_nm": 0.5, "laps": 1, "start_line_nm": 0.5, "rounding": "port"},
         "boats": [{"name": f"B{i:02d}", "yacht": "yd41", "strategy": STRATEGIES[(i + k) % len(STRATEGIES)],
                    "start": {"behind_line_m": 40.0 + 25.0 * (i % 2)}} for i in range(20)],
         "interaction": {"wind_shadow": True, "rules": True}}
    return scenario.build(scenario.scenario_from_dict(d))


def race(k: int):
    """Race k, sailed (``race.RaceOutput``)."""
    return build(k).run()


def touching(out) -> list[tuple[float, int, int]]:
    """The episodes of two hulls touching: (time [s], boat, boat) where a pair first touches."""
    ix, iy, ih = index("x"), index("y"), index("heading")
    polys = [H.hull_polygon(b.model.loa, b.model.bmax) for b in out.boats]
    placed = [np.zeros_like(p) for p in polys]
    tr = out.traj
    dt = float(out.time[1] - out.time[0]) if len(out.time) > 1 else 0.2
    prev: set = set()
    found = []
    for k in range(tr.shape[2]):
        ok = np.isfinite(tr[:, ix, k])
        now = set()
        for b in np.flatnonzero(ok):
            H.place(polys[b], tr[b, ix, k], tr[b, iy, k], tr[b, ih, k], placed[b])
        for a in np.flatnonzero(ok):
            close = (np.abs(tr[:, ix, k] - tr[a, ix, k]) < 30.0) & (np.abs(tr[:, iy, k] - tr[a, iy, k]) < 30.0)
            near = np.flatnonzero(ok & close)
            for b in near[near > a]:
                if H.distance(placed[a], placed[b]) <= 0.0:
                    now.add((int(a), int(b)))
        found += [(round(k * dt, 1), a, b) for a, b in sorted(now - prev)]
        prev = now
    return found


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--races", type=int, default=6)
    ap.add_argument("--first", type=int, default=0, help="the first race's k")
    ns = ap.parse_args()
    warnings.simplefilter("ignore")
    total = {"incidents": 0, "contact_incidents": 0, "touching": 0, "rounded_windward_mark": 0, "boats": 0}
    for k in range(ns.first, ns.first + ns.races):
        out = race(k)
        inc = out.incidents
        touch = touching(out)
        rounded = sum(any(kind == EV_ROUNDING and int(v) == 1 for _, kind, v in ev) for ev in out.events)
        print(f"race {k} (TWS {TWS[k % len(TWS)]:g} m/s): {len(inc)} incidents "
              f"({sum(1 for i in inc if i['contact'])} with contact; rules {sorted(i['rule'] for i in inc)}), "
              f"{len(touch)} times hulls touching {touch[:8]}, {rounded}/20 rounded the windward mark", flush=True)
        total["incidents"] += len(inc)
        total["contact_incidents"] += sum(1 for i in inc if i["contact"])
        total["touching"] += len(touch)
        total["rounded_windward_mark"] += rounded
        total["boats"] += len(out.boats)
    print(json.dumps(total))


if __name__ == "__main__":
    main()
