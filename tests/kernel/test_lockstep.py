"""The lockstep fleet (DESIGN rule 11, issue 16): boats that interact sail the same step together.

Invariants (DESIGN §10): boats out of each other's reach sail bit for bit as they do alone; results do
not depend on the number of threads; a snapshot resumes bit-identically (rule 12). Two-boat races: a boat
to leeward and astern of another on the same tack is headed and loses VMG; the boat to windward and ahead
loses nothing; a navigator that tacks away for clear air gets its speed back (issue 16's validation).
"""

import math

import numpy as np
import pytest

from layline import scenario
from layline.events import EV_DIRTY_AIR, EV_TACK
from layline.kernel.lockstep import advance_lockstep, advance_lockstep_serial
from layline.kernel.record import index
from layline.race import Policy

L = 24.0  # the acc-v5's length [m]
TWD = 10.0  # the wind 10 deg right of the course: starboard tack is the lifted one from the start
HEADING = math.radians(TWD - 36.0)  # about the acc-v5's starboard beat in 6 m/s


def _pos(ahead, lee, back=40.0):
    """A start ``ahead`` lengths ahead and ``lee`` lengths to leeward of (0, -back) on starboard tack."""
    ah = np.array([math.sin(HEADING), math.cos(HEADING)])
    stb = np.array([math.cos(HEADING), -math.sin(HEADING)])
    p = np.array([0.0, -back]) + ahead * L * ah - lee * L * stb  # leeward of starboard tack: to port
    return {"x_m": float(p[0]), "y_m": float(p[1]), "tack": "starboard"}


def _race(boats, shadow=True, duration=120.0, strategy=None, seed=1, policies=None):
    strat = strategy or {"kind": "layline", "tack_on_headers": False}
    d = {"name": "two", "simulation": {"dt_s": 0.05, "duration_s": duration, "record_interval_s": 1.0, "seed": seed},
         "wind": {"tws_ms": 6.0, "twd_deg": TWD}, "course": {"kind": "upwind_beat", "leg_nm": 3.0, "twd_deg": 0.0},
         "boats": [{"name": n, "yacht": "acc-v5", "strategy": strat if n != "A" else
                    {"kind": "layline", "tack_on_headers": False}, "start": s} for n, s in boats],
         "interaction": {"wind_shadow": shadow}}
    return scenario.build(scenario.scenario_from_dict(d), policies=policies)


def _same(a, b, ia, ib):
    return np.array_equal(a.traj[ia], b.traj[ib], equal_nan=True) and a.events[ia] == b.events[ib]


def test_boats_out_of_reach_sail_as_they_do_alone():
    boats = [("A", _pos(0, 0)), ("B", _pos(0, 120))]  # 2.9 km apart, abeam
    both = _race(boats).run()
    for i, b in enumerate(boats):
        alone = _race([b], shadow=False).run()
        assert _same(both, alone, i, 0), b[0]
    assert np.all(both.traj[:, index("disturber")][np.isfinite(both.traj[:, index("disturber")])] == -1.0)


def test_the_same_fleet_on_one_and_two_threads_and_again():
    boats = [("A", _pos(0, 0)), ("B", _pos(-2, 2.5)), ("C", _pos(-1, -3))]
    race = _race(boats, duration=90.0)

    def sail(parallel):
        r = race.runner(parallel=parallel)  # three boats: on one thread unless asked (race.PARALLEL_MIN_BOATS)
        assert r._kernel is (advance_lockstep if parallel else advance_lockstep_serial)
        return r.sail()

    one, two, again = sail(False), sail(True), race.run()
    for i in range(3):
        assert _same(one, two, i, i) and _same(one, again, i, i)
    assert np.nanmin(one.traj[1, index("dtwd")]) < -0.1 * math.pi / 180.0  # they did interact


def test_an_interacting_race_resumes_from_a_snapshot_bit_identically():
    race = _race([("A", _pos(0, 0)), ("B", _pos(-2, 2.5))], duration=90.0)
    whole = race.run()
    r = race.runner()
    r.advance(777)
    snap = r.snapshot()
    r.advance(1500)
    r2 = race.runner()
    r2.restore(snap)
    resumed = r2.sail()
    assert _same(whole, resumed, 0, 0) and _same(whole, resumed, 1, 1)


def _mean(out, b, name, sl=slice(30, 120)):
    return float(np.nanmean(out.traj[b, index(name)][sl]))


def _vmg(out, b, t0=30, t1=120):
    """Made good toward the undisturbed wind over [t0, t1] s, from the track (the recorded ``vmg`` is the
    instruments', against the wind the boat feels)."""
    x, y = out.traj[b, index("x")], out.traj[b, index("y")]
    tw = math.radians(TWD)
    return ((x[t1] - x[t0]) * math.sin(tw) + (y[t1] - y[t0]) * math.cos(tw)) / (t1 - t0)


@pytest.fixture(scope="module")
def pair():
    """B 2.5 lengths to leeward and half a length astern of A, both on starboard; and each alone."""
    a, b = _pos(0, 0), _pos(-0.5, 2.5)
    return _race([("A", a), ("B", b)]).run(), _race([("A", a)], shadow=False).run(), \
        _race([("B", b)], shadow=False).run()


def test_a_boat_to_leeward_and_astern_is_headed_and_loses_vmg(pair):
    both, _, b_alone = pair
    header = -_mean(both, 1, "dtwd")  # starboard tack: a header turns the wind left
    assert header > 0.5 * math.pi / 180.0
    assert _vmg(both, 1) < 0.995 * _vmg(b_alone, 0)
    src = both.traj[1, index("disturber")][30:120]
    assert np.all(src[np.isfinite(src)] == 0.0)  # A is who disturbs it


def test_the_boat_to_windward_and_ahead_loses_nothing(pair):
    both, a_alone, _ = pair
    assert abs(_mean(both, 0, "dtwd")) < 0.15 * abs(_mean(both, 1, "dtwd"))
    assert abs(_vmg(both, 0) / _vmg(a_alone, 0) - 1.0) < 0.002


def test_deeper_in_the_wake_the_loss_is_larger(pair):
    both, _, b_alone = pair
    deep = _race([("A", _pos(0, 0)), ("B", _pos(-2.0, 1.0))]).run()
    alone = _race([("B", _pos(-2.0, 1.0))], shadow=False).run()
    loss_near = 1.0 - _vmg(both, 1) / _vmg(b_alone, 0)
    loss_deep = 1.0 - _vmg(deep, 1) / _vmg(alone, 0)
    assert loss_deep > max(2.0 * loss_near, 0.01), (loss_near, loss_deep)


CLEAR = {"kind": "layline", "tack_on_headers": False, "clear_air": True, "clear_air_loss": 0.01,
         "clear_air_s": 10.0}


def test_a_boat_that_tacks_away_for_clear_air_regains_its_speed():
    out = _race([("A", _pos(0, 0)), ("B", _pos(-2.0, 1.0))], strategy=CLEAR, duration=240.0).run()
    ev = out.events[1]
    dirty = [t for t, k, _ in ev if k == EV_DIRTY_AIR]
    tacks = [t for t, k, _ in ev if k == EV_TACK]
    assert dirty and tacks and tacks[0] == dirty[0] and dirty[0] < 60.0
    # from 60 s after the tack: clear air and the speed of a boat sailing alone on port tack
    port_alone = _race([("B", {**_pos(-2.0, 1.0), "tack": "port"})], shadow=False, duration=240.0).run()
    after = slice(int(tacks[0]) + 60, int(tacks[0]) + 100)
    assert abs(_mean(out, 1, "dtwd", after)) < 0.1 * math.pi / 180.0
    speed = np.hypot(out.traj[1, index("u")][after], out.traj[1, index("v")][after]).mean()
    ref = np.hypot(port_alone.traj[0, index("u")][100:200], port_alone.traj[0, index("v")][100:200]).mean()
    assert abs(speed / ref - 1.0) < 0.02


class _Asked(Policy):
    def __init__(self, answer):
        self.answer = answer
        self.asked = []

    def decide(self, event, observation):
        self.asked.append((event, observation["t"], observation["air_loss"]))
        return self.answer if event == "clear_air" else "rule"


@pytest.mark.parametrize("answer", ["ignore", "tack"])
def test_a_python_policy_answers_the_clear_air_decision(answer):
    pol = _Asked(answer)
    out = _race([("A", _pos(0, 0)), ("B", _pos(-2.0, 1.0))], strategy=CLEAR, duration=90.0,
                policies={"B": pol}).run()
    asked = [a for a in pol.asked if a[0] == "clear_air"]
    assert asked and asked[0][2] >= 0.01
    tacks = [t for t, k, _ in out.events[1] if k == EV_TACK]
    if answer == "tack":
        assert tacks and abs(tacks[0] - asked[0][1]) < 1e-9
    else:
        assert not tacks or tacks[0] > asked[0][1] + 10.0


def test_twenty_boats_with_the_rules_sail_the_same_on_one_and_two_threads():
    """The threads share out each span's boats as they go (``kernel.atomic``): in a crowd with the rules on,
    boat by boat, the same tracks, events and incidents as on one thread."""
    boats = [{"name": f"B{i:02d}", "yacht": "acc-v5", "strategy": "tack_on_headers",
              "start": {"behind_line_m": 30.0 + 50.0 * (i % 2)}} for i in range(20)]
    d = {"name": "crowd", "simulation": {"dt_s": 0.05, "duration_s": 300.0, "record_interval_s": 1.0, "seed": 3},
         "wind": {"tws_ms": 6.0, "twd_deg": 0.0},
         "course": {"kind": "windward_leeward", "leg_nm": 0.6, "start_line_nm": 0.3}, "boats": boats,
         "interaction": {"wind_shadow": True, "rules": True}}
    race = scenario.build(scenario.scenario_from_dict(d))
    r1, r2 = race.runner(parallel=False), race.runner(parallel=True)
    assert r2._kernel is advance_lockstep
    one, two = r1.sail(), r2.sail()
    for i in range(20):
        assert _same(one, two, i, i), boats[i]["name"]
    assert one.incidents == two.incidents and len(one.incidents) >= 1  # the start and the beat: they met
