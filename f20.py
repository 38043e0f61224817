import sys, time, warnings, dataclasses
import numpy as np
warnings.simplefilter("ignore")
sys.path.insert(0, "/work/main")  # benchmarks only
from benchmarks.bench_interaction import _race
from layline.race import Runner
from layline.wind.field import build_bank
course = {"kind": "windward_leeward", "leg_nm": 0.6, "start_line_nm": 0.3}
par = sys.argv[1] == "par"
kinds = (("off", False, False), ("shadow", True, False), ("rules", False, True), ("both", True, True))
races = {k: _race(20, 300.0, s, course, r) for k, s, r in kinds}
def mk(race, inter=None):
    return Runner(race.boats, build_bank(race.wind), race.course.model, race.dt, race.duration, race.record_every,
                  helm_every=race.helm_every, trim_every=race.trim_every, record=True, parallel=par,
                  interaction=inter or race.interaction)
extra = {"rules_every40": dataclasses.replace(races["rules"].interaction, every=40)}
for r in races.values(): mk(r).sail()
for k, it in extra.items(): mk(races["rules"], it).sail()
best = {}
for _ in range(3):
    for k in list(races) + list(extra):
        race = races.get(k, races["rules"])
        ru = mk(race, extra.get(k)); t0 = time.perf_counter(); res = ru.sail(); el = time.perf_counter() - t0
        steps = float(np.sum(res.end_time / race.dt)); best[k] = min(best.get(k, 1e9), el / steps * 1e6)
print("par" if par else "serial", {k: round(v, 3) for k, v in best.items()}, {k: round(v / best["off"], 3) for k, v in best.items()})
