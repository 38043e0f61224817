"""Keeping clear in the navigator's tick (crew.keepclear.rules_step): a crew that steered round a boat holds
that course past the closest approach, but not past a rounding."""

import math

import numpy as np

from layline.crew.helmsman import FIXED_TWA, build_helm
from layline.crew.keepclear import AVOID_NONE, AVOID_STEER, rules_step
from layline.crew.navstate import LEG_BEAT, LEG_RUN, NS_AVOID, NS_LEG, NS_MODE, NS_TARGET, new_nav_state
from layline.crew.observation import (
    O_GW_DOWN,
    O_GW_OTHER,
    O_GW_RULE,
    O_GW_T,
    O_GW_UP,
    O_HEADING,
    O_NEAREST,
    O_T,
    O_TACK_OK,
    O_TWA,
    new_observation,
)
from layline.crew.strategy import build_nav, strategy_settings

DEG = math.pi / 180.0


def _tick(ns, np_, obs, t, kind):
    obs[O_T] = t
    ev = np.array([-1.0, 0.0, -1.0, 0.0, -1.0, 0.0])
    handled, _ = rules_step(ns, np_, obs, kind, True, False, ev)
    return handled


def _steering_clear():
    """A crew running on port (TWA -150, leg 2) told to keep clear of boat 1 under rule 11, 20 s from the
    closest approach: she steers round it."""
    ns, obs = new_nav_state(), new_observation()
    np_ = build_nav(strategy_settings(None), build_helm().turn_rate, loa=12.0)
    ns[NS_LEG] = 2.0
    ns[NS_MODE] = FIXED_TWA
    ns[NS_TARGET] = -150.0 * DEG
    obs[O_TWA] = -150.0 * DEG
    obs[O_HEADING] = 150.0 * DEG
    obs[O_NEAREST] = 20.0
    obs[O_TACK_OK] = 1.0
    obs[O_GW_OTHER] = 1.0
    obs[O_GW_T] = 20.0
    obs[O_GW_RULE] = 11.0
    obs[O_GW_UP] = 10.0 * DEG
    obs[O_GW_DOWN] = 25.0 * DEG
    assert _tick(ns, np_, obs, 0.0, LEG_RUN)
    assert ns[NS_AVOID] == AVOID_STEER and math.isclose(ns[NS_TARGET], -140.0 * DEG)  # heads up 10°
    obs[O_GW_OTHER] = -1.0  # clear on this course
    obs[O_GW_T] = math.inf
    return ns, np_, obs


def test_a_crew_clear_on_her_new_course_holds_it_until_past_the_closest_approach():
    ns, np_, obs = _steering_clear()
    assert _tick(ns, np_, obs, 5.0, LEG_RUN)  # the rules still steer: she holds her course
    assert ns[NS_AVOID] == AVOID_STEER and math.isclose(ns[NS_TARGET], -140.0 * DEG)
    assert not _tick(ns, np_, obs, 24.0, LEG_RUN)  # past it (20 s + 3 s): back to her own course
    assert ns[NS_AVOID] == AVOID_NONE and math.isclose(ns[NS_TARGET], -150.0 * DEG)


def test_past_a_rounding_the_hold_ends_and_the_new_leg_is_sailed():
    """Three boats running into a leeward gate held their running courses for 20-60 s after it, away from the
    windward mark, each waiting for a closest approach that never came."""
    ns, np_, obs = _steering_clear()
    ns[NS_LEG] = 3.0  # she has rounded: the next leg, a beat
    assert not _tick(ns, np_, obs, 5.0, LEG_BEAT)  # the leg logic has her from this tick
    assert ns[NS_AVOID] == AVOID_NONE
