"""Benchmark of boats that interact: the cost of wind shadow as a ratio to the same fleet sailing alone.

Prints one JSON object as its last line: ``fleet20_interact_ratio`` (per boat-step time of a 20-boat
windward-leeward race with wind shadow and the racing rules over the same race with neither, both warm, in
one run, on the same threads), ``fleet200_interact_ratio`` (200 boats on a 3 nm start line and a beat: the
neighbour grids keep the cost near linear), the same with wind shadow alone (``*_shadow_ratio``), the
absolute per boat-step times in microseconds, and how many boats felt a wake at the end. The 20-boat
kinds are also sailed on one thread (``fleet20_serial_*``): there the ratios are the interaction's own
work, without the threads' meeting at every evaluation (the lockstep fleet's parallel regions end at each
evaluation of the wakes and of the rules; the fleet sailing alone runs each boat to the end of its chunk in
one). ``--quick`` sails shorter races.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np

from layline import scenario
from layline.kernel.lockstep import D_SRC

WIND = {"tws_ms": 6.0, "twd_deg": 0.0}


def _race(n: int, duration: float, shadow: bool, course: dict, rules: bool = False):
    boats = [{"name": f"B{i:03d}", "yacht": "acc-v5", "strategy": "tack_on_headers",
              "start": {"behind_line_m": 30.0 + 50.0 * (i % 2)}} for i in range(n)]
    d = {"name": f"fleet{n}", "simulation": {"dt_s": 0.05, "duration_s": duration, "record_interval_s": 5.0,
                                             "seed": 3},
         "wind": WIND, "course": course, "boats": boats, "interaction": {"wind_shadow": shadow, "rules": rules}}
    return scenario.build(scenario.scenario_from_dict(d))


def per_boat_step_us(n: int, duration: float, course: dict, repeat: int = 3, parallel: bool | None = None) -> dict:
    out = {}
    kinds = (("off", False, False), ("shadow", True, False), ("both", True, True))
    races = {key: _race(n, duration, shadow, course, rules) for key, shadow, rules in kinds}
    best = {}
    for race in races.values():
        race.runner(parallel=parallel).sail()  # compile and warm
    # the kinds in turn, ``repeat`` rounds, the best of each: a machine whose speed drifts (a shared host)
    # slows every kind alike instead of the one that happened to run then
    for _ in range(repeat):
        for key, shadow, _rules in kinds:
            r = races[key].runner(parallel=parallel)
            t0 = time.perf_counter()
            res = r.sail()
            el = time.perf_counter() - t0
            steps = float(np.sum(res.end_time / races[key].dt))
            best[key] = min(best.get(key, float("inf")), el / steps * 1e6)
            if shadow:
                out[f"{key}_disturbed"] = int(np.sum(r.state.DIST[:, D_SRC] >= 0))
    out.update(best)
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    dur20 = 300.0 if args.quick else 900.0
    dur200 = 120.0 if args.quick else 300.0
    f20 = per_boat_step_us(20, dur20, {"kind": "windward_leeward", "leg_nm": 0.6, "start_line_nm": 0.3})
    f20s = per_boat_step_us(20, dur20, {"kind": "windward_leeward", "leg_nm": 0.6, "start_line_nm": 0.3},
                            parallel=False)
    f200 = per_boat_step_us(200, dur200, {"kind": "upwind_beat", "leg_nm": 2.0, "start_line_nm": 3.0})
    print(json.dumps({
        "fleet20_interact_ratio": round(f20["both"] / f20["off"], 3),
        "fleet20_shadow_ratio": round(f20["shadow"] / f20["off"], 3),
        "fleet20_us_per_boat_step": {k: round(f20[k], 3) for k in ("off", "shadow", "both")},
        "fleet20_serial_interact_ratio": round(f20s["both"] / f20s["off"], 3),
        "fleet20_serial_shadow_ratio": round(f20s["shadow"] / f20s["off"], 3),
        "fleet20_serial_us_per_boat_step": {k: round(f20s[k], 3) for k in ("off", "shadow", "both")},
        "fleet200_interact_ratio": round(f200["both"] / f200["off"], 3),
        "fleet200_shadow_ratio": round(f200["shadow"] / f200["off"], 3),
        "fleet200_us_per_boat_step": {k: round(f200[k], 3) for k in ("off", "shadow", "both")},
        "fleet200_boats_disturbed_at_end": f200["both_disturbed"],
        "quick": args.quick,
    }))


if __name__ == "__main__":
    main()
