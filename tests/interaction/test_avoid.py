"""Judging a turn to keep clear (interaction.avoid): the turn is made at the helmsman's rate, not at once, and at
each boat's own helmsman's rate (the navigator's parameters carry it)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from layline import scenario
from layline.crew.strategy import P_TURN_RATE
from layline.interaction.avoid import (
    TURN_STEP,
    best_turn,
    closest_approach,
    turn_to_clear,
    turned_approach,
    turned_step,
)

DEG = math.pi / 180.0
TURN_RATE = 6.0 * DEG  # the helmsman's default turn rate (crew.helmsman.HelmSettings.turn_rate_deg_s)


def test_no_turn_is_the_straight_closest_approach():
    t0, d0 = closest_approach(30.0, 40.0, 0.0, -2.0, 60.0)  # relative to us: we sail north at 4, she at 2
    t, d, px, py, qx, qy = turned_approach(0.0, 0.0, 4.0, 0.0, 0.0, 30.0, 40.0, 0.0, 2.0, 60.0, TURN_RATE)
    assert math.isclose(t, t0) and math.isclose(d, d0)
    assert math.isclose(px, 0.0) and math.isclose(py, 4.0 * t) and math.isclose(qy, 40.0 + 2.0 * t)


@pytest.mark.parametrize("rate_deg_s", [3.0, 6.0, 12.0])
def test_after_the_turn_the_boat_is_where_the_arc_ends(rate_deg_s):
    """A 90 degree turn at the helmsman's rate is a quarter circle of radius r = speed / rate: from north,
    clockwise, it ends at (r, r) heading east. A still 'boat' on that line 1 km east is met after the turn, on
    it."""
    speed = 4.0
    rate = rate_deg_s * DEG
    tau = 90.0 * DEG / rate
    r = speed / rate
    # the other boat far to the east on our new heading's line through the arc's end: closest at its passing
    t, d, px, py, qx, qy = turned_approach(0.0, 0.0, speed, 0.0, 90.0 * DEG, 1000.0, r, 0.0, 0.0, 600.0, rate)
    assert t > tau
    assert math.isclose(py, r, rel_tol=1e-9) and d < 1e-9 and math.isclose(px, 1000.0)
    assert math.isclose(px - speed * (t - tau), r, rel_tol=1e-9)  # the arc's end, then east at her speed


def test_a_big_bear_away_judged_at_the_turn_rate_needs_more_turn_than_one_made_at_once():
    """A boat 20 m ahead and 10 m to the right crossing right to left: bearing off behind her needs 54
    degrees when the boat sails on toward her while turning; judged as a turn made at once, 30 looked clear."""
    x, y, speed, hdg = 0.0, 0.0, 4.0, 0.0
    ox, oy, ovx, ovy = 10.0, 20.0, -4.0, 0.0
    margin = 12.0

    def at_once(direction):
        for i in range(0, 46):
            h = hdg + direction * i * 2.0 * DEG
            _, d = closest_approach(ox - x, oy - y, ovx - speed * math.sin(h), ovy - speed * math.cos(h), 60.0)
            if d >= margin:
                return i * 2.0 * DEG
        return math.nan

    def rated(rate):
        return turn_to_clear(x, y, speed, hdg, ox, oy, ovx, ovy, -0.5 * math.pi, margin, 60.0, 1.0, 90.0 * DEG, False,
                             rate)

    assert math.isclose(at_once(1.0), 30.0 * DEG) and math.isclose(rated(TURN_RATE), 54.0 * DEG)
    # a helmsman who turns the boat in an instant (600 deg/s) is the turn made at once
    assert math.isclose(rated(600.0 * DEG), at_once(1.0))
    # the best turn when none clears is one of the turns considered, within the range
    b = best_turn(x, y, speed, hdg, np.array([[ox, oy, ovx, ovy]]), 1, 60.0, 60.0 * DEG, TURN_RATE)
    assert abs(b) <= 60.0 * DEG + 1e-12 and np.isclose(b / (2.0 * DEG), round(b / (2.0 * DEG)))


def test_squeezed_between_two_boats_the_best_turn_keeps_furthest_from_the_nearer():
    """Two boats converge on ours from each bow, one a little nearer: judged against each alone, the best turn
    is away from it (towards the other); against both, it keeps the larger of the two distances."""
    x, y, speed, hdg = 0.0, 0.0, 4.0, 0.0  # north at 4 m/s
    port = [-30.0, 40.0, 3.0, -1.0]  # from ahead to port, closing
    stbd = [36.0, 40.0, -3.0, -1.0]  # from ahead to starboard
    both = np.array([port, stbd])

    def nearest(turn):
        return min(turned_approach(x, y, speed, hdg, turn, *o, 60.0, TURN_RATE)[1] for o in both)

    alone = [best_turn(x, y, speed, hdg, np.array([o]), 1, 60.0, 60.0 * DEG, TURN_RATE) for o in both]
    b = best_turn(x, y, speed, hdg, both, 2, 60.0, 60.0 * DEG, TURN_RATE)
    assert alone[0] > 0.0 > alone[1]  # away from each, towards the other
    assert nearest(b) >= max(nearest(a) for a in alone) - 1e-9
    assert nearest(b) >= max(nearest(k * 2.0 * DEG) for k in range(-30, 31)) - 1e-9


def test_each_boat_is_judged_at_her_own_helmsman_s_turn_rate():
    """The scenario puts each boat's helmsman's turn rate into her navigator's parameters, which the race
    kernel passes to the judgement of her turns (kernel.encounters)."""
    d = {"name": "rates", "simulation": {"duration_s": 60.0},
         "wind": {"tws_ms": 5.0, "twd_deg": 0.0}, "course": {"kind": "upwind_beat", "leg_nm": 0.3},
         "boats": [{"name": "quick", "yacht": "yd41", "helmsman": {"turn_rate_deg_s": 10.0}},
                   {"name": "default", "yacht": "yd41"}],
         "interaction": {"rules": True}}
    race = scenario.build(scenario.scenario_from_dict(d))
    rates = [b.nav[P_TURN_RATE] for b in race.boats]
    assert math.isclose(rates[0], 10.0 * DEG) and math.isclose(rates[1], TURN_RATE)
    assert [b.helm.turn_rate for b in race.boats] == rates


@settings(max_examples=300, deadline=None)
@given(st.floats(-200.0, 200.0), st.floats(-200.0, 200.0), st.floats(0.0, 12.0), st.floats(-4.0, 4.0),
       st.integers(-90, 90), st.floats(-300.0, 300.0), st.floats(-300.0, 300.0), st.floats(-10.0, 10.0),
       st.floats(-10.0, 10.0), st.floats(1.0, 120.0), st.floats(1.0, 60.0))
def test_the_searches_tabled_turn_is_the_turn_made_by_its_angle(x, y, speed, hdg, k, ox, oy, ovx, ovy, horizon,
                                                                   rate_deg_s):
    """The crews' searches over turns (turn_to_clear, best_turn) take a turn's sines and cosines from tables and
    turn the heading by the angle-sum formulae: the approach is turned_approach's for the same turn, to rounding."""
    rate = rate_deg_s * DEG
    ref = turned_approach(x, y, speed, hdg, k * TURN_STEP, ox, oy, ovx, ovy, horizon, rate)
    tab = turned_step(x, y, speed, math.sin(hdg), math.cos(hdg), k, ox, oy, ovx, ovy, horizon, rate)
    for a, b in zip(ref, tab):
        assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-7)
