"""The race driver step by step (race.Runner): a sailor's commands between steps (DESIGN §12).

A command is applied at a boat's present step; the same commands at the same steps sail the same race bit
for bit (what scripted play and the debrief's forks rely on). The layline call and the rounding order
(issue 18 item 2) are checked on one acc-v5 up a 0.4 nm beat and down to the finish, in a steady 12 kn
northerly: sailed by its navigator it tacks on the port layline at 103.6 s and rounds at 219 s.
"""

import math

import numpy as np
import pytest

from layline import scenario
from layline.course import W_PX, W_PY
from layline.crew.helmsman import FIXED_TWA
from layline.crew.navstate import AUTO_TO_MARK, NS_MANUAL, NS_MODE, NS_TARGET, WHY_ORDER
from layline.errors import ConfigError
from layline.events import EV_GYBE, EV_LAYLINE, EV_ROUNDING, EV_TACK, ST_FINISHED
from layline.kernel.record import index


def _race():
    d = {"name": "cmd", "simulation": {"dt_s": 0.05, "duration_s": 240.0, "record_interval_s": 1.0, "seed": 2},
         "wind": {"tws_ms": 6.0, "twd_deg": 10.0}, "course": {"kind": "upwind_beat", "leg_nm": 3.0, "twd_deg": 0.0},
         "boats": [{"name": "A", "yacht": "yd41", "strategy": {"kind": "layline", "tack_on_headers": False}},
                   {"name": "B", "yacht": "yd41", "strategy": {"kind": "layline", "tack_on_headers": False}}]}
    return scenario.build(scenario.scenario_from_dict(d))


def _sail(race, script):
    r = race.runner()
    for step in sorted(script):
        r.advance(step)
        for b, order in script[step]:
            r.command(b, order)
    return r.sail()


SCRIPT = {1200: [(0, "tack")], 2600: [(1, ("twa", 60.0))], 3000: [(0, "layline")], 3200: [(1, ("down", 10.0))],
          4000: [(1, "auto")]}


def test_a_commanded_tack_turns_the_boat_through_twice_its_beat_angle():
    out = _sail(_race(), SCRIPT)
    tacks = [t for t, k, _ in out.events[0] if k == EV_TACK]
    assert tacks and abs(tacks[0] - 60.0) < 1e-9
    hdg = out.traj[0, index("heading")]
    turn = math.degrees(abs(math.remainder(hdg[100] - hdg[50], 2 * math.pi)))
    twa = abs(math.degrees(out.traj[0, index("twa")][50]))
    assert abs(turn - 2.0 * twa) < 8.0, (turn, twa)


def test_steering_orders_hold_until_the_navigator_is_given_the_boat_back():
    out = _sail(_race(), SCRIPT)
    twa = np.degrees(np.abs(out.traj[1, index("twa")]))
    assert abs(np.mean(twa[150:160]) - 60.0) < 2.0  # steered to TWA 60 from 130 s
    assert abs(np.mean(twa[185:199]) - 70.0) < 2.0  # 10 deg down from 160 s
    assert np.mean(twa[225:240]) < 50.0  # back on the wind with its navigator from 200 s


def test_the_same_commands_at_the_same_steps_sail_the_same_race():
    race = _race()
    a, b = _sail(race, SCRIPT), _sail(race, SCRIPT)
    assert np.array_equal(a.traj, b.traj, equal_nan=True) and a.events == b.events


def test_a_bad_command_names_what_was_expected():
    r = _race().runner()
    r.advance(10)
    with pytest.raises(ValueError, match="expected"):
        r.command(0, ("twa", 400.0))
    with pytest.raises(ValueError, match="expected 'tack'"):
        r.command(0, "jump")


def _beat_and_run(twd_deg=0.0, laps=1):
    d = {"name": "lay", "simulation": {"dt_s": 0.05, "duration_s": 900.0, "record_interval_s": 1.0, "seed": 2},
         "wind": {"tws_kn": 12.0, "twd_deg": twd_deg},
         "course": {"kind": "windward_leeward", "leg_nm": 0.4, "laps": laps, "twd_deg": 0.0},
         "boats": [{"name": "A", "yacht": "acc-v5", "start": {"tack": "port"},
                    "strategy": {"kind": "layline", "tack_on_headers": False}}]}
    return scenario.build(scenario.scenario_from_dict(d))


@pytest.fixture(scope="module")
def beat():
    return _beat_and_run()


def _to(race, script, step):
    """A runner sailed to ``step`` with ``script`` {step: order} given to boat 0 on the way."""
    r = race.runner()
    for at in sorted(script):
        r.advance(at)
        r.command(0, script[at])
    r.advance(step)
    return r


TAKE_HELM = ("up", 0.0)  # the sailor takes the helm as the boat is steered (a step of nothing)
AUTO_LAYLINE_S = 103.6  # its navigator's port layline


def _events(r, kind):
    return [(t, v) for t, k, v in r.output().events[0] if k == kind]


def test_a_layline_call_past_the_layline_tacks_fetches_rounds_and_gives_the_helm_back(beat):
    r = _to(beat, {200: TAKE_HELM, 2380: "layline"}, 6000)  # called at 119 s, 15 s past the layline
    assert _events(r, EV_LAYLINE)[0] == (119.0, -1.0)  # logged as a layline (on port), then the tack
    tacks = _events(r, EV_TACK)
    rounding = _events(r, EV_ROUNDING)
    assert tacks[0] == (119.0, WHY_ORDER) and rounding and rounding[0][0] > 200.0
    assert [t for t, _ in tacks if t < rounding[0][0]] == [119.0]  # laid: no other tack on the leg
    out = r.output()
    hdg, twa = out.traj[0, index("heading")], out.traj[0, index("twa")]
    turn = math.degrees(abs(math.remainder(hdg[139] - hdg[114], 2 * math.pi)))
    assert abs(turn - 2.0 * math.degrees(abs(twa[114]))) < 8.0, (turn, twa[114])
    # after the rounding the sailor has the helm, at the run's mode and angle the navigator set
    ns = r.state.NS[0]
    assert ns[NS_MANUAL] == 1.0 and ns[NS_MODE] == FIXED_TWA and math.degrees(abs(ns[NS_TARGET])) > 130.0
    assert not _events(r, EV_GYBE)  # and no gybe of the navigator's on the run
    # without the call the boat she steers sails on on port, past the mark's layline: no rounding
    assert not _events(_to(beat, {200: TAKE_HELM}, 6000), EV_ROUNDING)


def test_a_layline_call_while_the_navigator_sails_leaves_the_boat_to_it_after_the_rounding(beat):
    r = _to(beat, {1600: "layline"}, 3000)  # 24 s before its own layline: short of the mark
    assert _events(r, EV_LAYLINE)[0] == (80.0, -1.0) and _events(r, EV_TACK)[0] == (80.0, WHY_ORDER)
    assert r.state.NS[0, NS_MANUAL] == AUTO_TO_MARK
    out = r.sail()
    assert out.status[0] == ST_FINISHED and r.state.NS[0, NS_MANUAL] == 0.0
    t_round = _events(r, EV_ROUNDING)[0][0]
    assert _events(r, EV_GYBE) and _events(r, EV_GYBE)[0][0] > t_round  # its own gybe for the finish


def test_round_is_given_within_the_zone_of_the_mark_only(beat):
    # the sailor steers, tacks on the layline herself and sails to the mark
    script = {200: TAKE_HELM, 2150: "tack"}  # 4 s past the layline: it passes the mark 42 m off
    r = _to(beat, script, 3000)
    mx, my = beat.course.model.wp[1, W_PX], beat.course.model.wp[1, W_PY]
    x, y = r.state.Y[0, 0], r.state.Y[0, 1]
    d = math.hypot(x - mx, y - my)
    zone = 3.0 * beat.boats[0].model.loa
    with pytest.raises(ConfigError, match=rf"boat 'A' round: {d:.0f} m from mark 1: expected within the zone "
                                          rf"\(3 hull lengths, {zone:.0f} m\)"):
        r.command(0, "round")
    plain = _to(beat, script, 6000)
    out = plain.output()
    near = np.hypot(out.traj[0, index("x")] - mx, out.traj[0, index("y")] - my)
    step_in = int(np.flatnonzero(near < 0.8 * zone)[0]) * 20  # a record a second: 20 steps
    rounded = _to(beat, {**script, step_in: "round"}, 6000)
    assert _events(plain, EV_ROUNDING) and _events(rounded, EV_ROUNDING)
    ns, ns_plain = rounded.state.NS[0], plain.state.NS[0]
    assert ns[NS_MANUAL] == 1.0 and math.degrees(abs(ns[NS_TARGET])) > 130.0  # the sailor's again, on the run
    assert ns_plain[NS_MANUAL] == 1.0 and math.degrees(abs(ns_plain[NS_TARGET])) < 60.0  # still beating


def test_a_layline_call_or_a_rounding_that_cannot_be_given_is_refused_with_one_line(beat):
    r = _to(beat, {}, 20)
    with pytest.raises(ConfigError, match="boat 'A' round: waypoint 0 is a line: expected a mark or a gate next"):
        r.command(0, "round")  # before the start: the start line is next
    r = _to(beat, {}, 1200)
    r.command(0, "tack")
    with pytest.raises(ConfigError, match=r"boat 'A' layline: mid-tack \(0 s into it\): expected the boat settled"):
        r.command(0, "layline")
    r = _to(_beat_and_run(twd_deg=90.0), {}, 1200)  # the wind across the course: a reach to the mark
    with pytest.raises(ConfigError, match="boat 'A' layline: on a reach the mark is laid already: expected a beat "
                                          "or a run"):
        r.command(0, "layline")
