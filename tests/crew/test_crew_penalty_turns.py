"""Penalty turns in the navigator's tick (crew.keepclear.rules_step, rule 44.2): started when clear, broken off
for a boat she must keep clear of, logged when broken off, taken up again the same way round."""

import math

import numpy as np

from layline.crew.helmsman import FIXED_HEADING, build_helm
from layline.crew.keepclear import PEN_BREAK_S, rules_step
from layline.crew.navstate import LEG_BEAT, NS_MODE, NS_PEN_DIR, NS_PEN_TURNED, NS_PENALTY, NS_TARGET, new_nav_state
from layline.crew.observation import O_GW_OTHER, O_GW_T, O_HEADING, O_NEAREST, O_T, O_TWA, new_observation
from layline.crew.strategy import build_nav, strategy_settings
from layline.events import EV_PENALTY, EV_PENALTY_PAUSED

DEG = math.pi / 180.0


def _tick(ns, np_, obs, t, heading):
    obs[O_T] = t
    obs[O_HEADING] = heading % (2.0 * math.pi)
    ev = np.array([-1.0, 0.0, -1.0, 0.0, -1.0, 0.0])
    handled, _ = rules_step(ns, np_, obs, LEG_BEAT, True, False, ev)
    return handled, ev


def test_penalty_turns_broken_off_are_logged_and_taken_up_again_the_same_way_round():
    ns, obs = new_nav_state(), new_observation()
    np_ = build_nav(strategy_settings(None), build_helm().turn_rate, loa=12.0)
    obs[O_TWA] = 40.0 * DEG  # starboard tack
    ns[NS_PENALTY] = 720.0
    # clear of every boat: she starts her turns (heading up first on starboard: clockwise, +1)
    handled, ev = _tick(ns, np_, obs, 0.0, 0.0)
    assert handled and ev[0] == EV_PENALTY and ev[1] == 720.0
    assert ns[NS_PEN_DIR] == 1.0 and ns[NS_MODE] == FIXED_HEADING
    hdg = 0.0
    for k in range(1, 6):  # 100 degrees of turn, 20 a tick
        hdg += 20.0 * DEG
        _tick(ns, np_, obs, 0.2 * k, hdg)
    assert math.isclose(ns[NS_PEN_TURNED], 100.0 * DEG)
    # a boat she must keep clear of, contact within PEN_BREAK_S: the turns are broken off and logged
    obs[O_GW_OTHER] = 3.0
    obs[O_GW_T] = PEN_BREAK_S - 1.0
    obs[O_NEAREST] = 5.0
    _, ev = _tick(ns, np_, obs, 1.2, hdg)
    assert ev[4] == EV_PENALTY_PAUSED and math.isclose(ev[5], 100.0)  # beside the keep-clear event it leads to
    assert ns[NS_PEN_DIR] == 2.0 and ns[NS_PENALTY] == 720.0  # paused, the direction and what is owed kept
    # clear again: taken up the same way round, counting what she had turned
    obs[O_GW_OTHER] = -1.0
    obs[O_GW_T] = math.inf
    obs[O_NEAREST] = math.inf
    handled, ev = _tick(ns, np_, obs, 20.0, hdg)
    assert handled and ev[0] == EV_PENALTY and ns[NS_PEN_DIR] == 1.0
    assert math.isclose(ns[NS_PEN_TURNED], 100.0 * DEG)
    assert math.isclose(ns[NS_TARGET], (hdg + 60.0 * DEG) % (2.0 * math.pi))  # turning on clockwise
