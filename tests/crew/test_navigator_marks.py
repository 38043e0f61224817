"""The navigator at marks: lays that leave a mark on its side, no loops round marks and gates.

A windward mark left to port is rounded by crossing its ray (straight upwind of it) from east to west:
only starboard tack does that, so starboard lays a point P just upwind of the mark, port tack passes
below the mark before it tacks, and a boat that will not fetch double-tacks early or pinches late.
"""

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from layline import results, scenario
from layline.course import build_course
from layline.crew.approach import mark_bear_off, mark_layline, onto_rounding_tack
from layline.units import DEG

DATA = Path(__file__).parents[1] / "data"
OFF = 18.0  # the lays' offset (half the acc-v5's rounding offset of 1.5 LOA) [m]
THETA = 37.0 * DEG  # the beating angle (track) [rad]


def _one_mark_course(rounding="port"):
    # start 0.5 nm south of a mark at the origin, finish back at the start: the mark's ray points north
    return build_course({"kind": "marks", "twd_deg": 0.0,
                         "start": {"a_nm": [-0.05, -0.5], "b_nm": [0.05, -0.5]},
                         "marks": [{"x_nm": 0.0, "y_nm": 0.0, "rounding": rounding}],
                         "finish": {"a_nm": [-0.05, -0.45], "b_nm": [0.05, -0.45]}}).model


def _on_track(px, py, heading, back):
    """A point ``back`` metres behind (px, py) on a track of ``heading`` [rad]."""
    return px - back * math.sin(heading), py - back * math.cos(heading)


def _lay(cm, x, y, s, twd=0.0):
    return mark_layline(cm, 1, x, y, twd, s, THETA, True, OFF, 0.0, twd, THETA)


def test_the_ray_of_a_windward_mark_points_upwind():
    cm = _one_mark_course()
    assert cm.wp[1, 5:7] == pytest.approx([0.0, 1.0])


def test_starboard_on_the_lay_of_p_stands_on_and_port_tacks_onto_it():
    cm = _one_mark_course()
    stbd = -THETA  # starboard tack's track in a northerly
    # a starboard boat 300 m down its lay to P = (0, OFF): it stands on
    x, y = _on_track(0.0, OFF, stbd, 300.0)
    assert not _lay(cm, x, y, +1.0)
    # a port-tack boat (heading 37°) that, a tack later (2 OFF on), is just past the starboard lay of P
    x, y = _on_track(0.0, OFF, stbd, 300.0)
    x, y = _on_track(x, y, THETA, 2.0 * OFF - 2.0)
    assert _lay(cm, x, y, -1.0)
    # the same boat 60 m short of that point: not yet
    x2, y2 = _on_track(x, y, THETA, 60.0)
    assert not _lay(cm, x2, y2, -1.0)


def test_a_starboard_boat_that_will_not_fetch_double_tacks_early_or_pinches_late():
    cm = _one_mark_course()
    stbd = -THETA
    # its track passes 25 m below the mark: well away, it tacks onto port once port lays Q (72 m east of
    # the mark) from where the tack will have carried it
    below = _on_track(0.0, -25.0, stbd, 1.0)
    calls = []
    for back in np.arange(400.0, 0.0, -5.0):
        x, y = _on_track(*below, stbd, back)
        calls.append((back, _lay(cm, x, y, +1.0)))
    first = next(b for b, c in calls if c)
    assert 3.0 * OFF < first < 250.0
    # within 3 OFF of the mark it does not tack but pinches (bears away by a negative angle, at most 5°)
    x, y = _on_track(0.0, -3.0, stbd, 40.0)
    assert not _lay(cm, x, y, +1.0)
    extra = mark_bear_off(cm, 1, x, y, 0.0, +1.0, THETA, True, OFF)
    assert -5.0 * DEG - 1e-12 <= extra < 0.0


def test_port_tack_heading_for_the_wrong_side_bears_away_and_starboard_overstood_bears_away_to_p():
    cm = _one_mark_course()
    # port tack aimed straight at the mark would pass it on its west side: bear away to pass east of it
    x, y = _on_track(0.0, 0.0, THETA, 100.0)
    extra = mark_bear_off(cm, 1, x, y, 0.0, -1.0, THETA, True, OFF)
    assert 0.0 < extra <= 30.0 * DEG
    aim = THETA + extra  # the track after bearing away crosses the mark's latitude OFF east of it
    assert x - y * math.tan(aim) == pytest.approx(OFF, abs=1.0)
    # starboard overstood by 10°: bear away by about that to P
    x, y = _on_track(0.0, OFF, -(THETA + 10.0 * DEG), 120.0)
    extra = mark_bear_off(cm, 1, x, y, 0.0, +1.0, THETA, True, OFF)
    assert extra == pytest.approx(10.0 * DEG, abs=0.5 * DEG)
    # a starboard-rounding mark swaps the tacks: now port lays P and starboard stands off
    cm_s = _one_mark_course("starboard")
    x, y = _on_track(0.0, OFF, THETA, 300.0)
    assert not mark_layline(cm_s, 1, x, y, 0.0, -1.0, THETA, True, OFF, 0.0, 0.0, THETA)


def _race(rounding, leeward, seed, twd, amp, course=None):
    d = tomllib.loads((DATA / "small_race.toml").read_text())
    d["simulation"].update(seed=seed, duration_s=2400.0)
    d["wind"] = {"tws_kn": 12.0, "twd_deg": twd,
                 "components": [{"kind": "oscillating", "amplitude_deg": amp, "period_s": 300.0}]}
    d["course"] = course or {"kind": "windward_leeward", "leg_nm": 0.3, "laps": 2, "rounding": rounding,
                             "leeward": leeward}
    d["boats"] = [{"name": "A", "yacht": "acc-v5", "strategy": "tack_on_headers"},
                  {"name": "B", "yacht": "acc-v5", "strategy": "layline", "start": {"tack": "port"}},
                  {"name": "C", "yacht": "acc-v5", "strategy": {"kind": "corridor", "corridor_nm": 0.05}}]
    race = scenario.build(scenario.scenario_from_dict(d, text=""))
    return results.to_dataset(race.run(), race)


def test_near_a_mark_no_header_tack_onto_the_rounding_tack():
    """The tack after a header tack is told apart: to a mark left to port, a tack from port onto
    starboard (the rounding tack) is left to the layline call near the mark; from starboard onto port
    it is not. A shift of the wind keeps the answer as long as the tacks keep their sides."""
    cm = _one_mark_course()
    for twd in (0.0, 10 * DEG, -10 * DEG):
        assert onto_rounding_tack(cm, 1, -1.0, THETA, twd)  # on port: the tack would be onto starboard
        assert not onto_rounding_tack(cm, 1, +1.0, THETA, twd)
    cm_s = _one_mark_course("starboard")
    assert onto_rounding_tack(cm_s, 1, +1.0, THETA, 0.0) and not onto_rounding_tack(cm_s, 1, -1.0, THETA, 0.0)


def test_a_header_on_the_lay_makes_a_quick_double_tack_not_an_overstand():
    """Port tack to the starboard layline of a windward mark left to port, then an 8° header at 130 s
    (the wind backs): starboard no longer fetches, so the boat tacks onto a short port hitch and back
    onto starboard where it lays the mark, as soon as the first turn is over (docs/crew.md, step 3),
    not 30 s later when it is back to speed, which carried it 120 m past the mark."""
    d = tomllib.loads((DATA / "small_race.toml").read_text())
    d["wind"] = {"tws_kn": 12.0, "twd_deg": 0.0,
                 "components": [{"kind": "schedule", "changes": [{"time_s": 130.0, "dtwd_deg": -8.0}]}]}
    d["boats"] = [{"name": "A", "yacht": "acc-v5", "strategy": {"kind": "layline", "tack_on_headers": False},
                   "start": {"tack": "port"}}]
    race = scenario.build(scenario.scenario_from_dict(d, text=""))
    out = race.run()
    ds = results.to_dataset(out, race)
    assert ds["status"].values[0][0] == "finished"
    ev = ds["event_kind"].values
    tacks = ds["event_time"].values[ev == "tack"]
    rounding = ds["event_time"].values[ev == "rounding"][0]
    first = tacks[(tacks > 130.0) & (tacks < rounding)]
    assert len(first) == 2, tacks  # the double tack
    assert 5.0 <= first[1] - first[0] <= 15.0, first
    b = ds.isel(run=0, boat=0)
    assert np.nanmax(b["y"].values) - ds["course_py"].values[1] < 60.0


def test_a_mark_fetched_on_a_reach_is_rounded_as_a_beats_without_a_loop():
    """Found by a random check: in a 15° oscillation the windward mark came to lie just beyond the
    yd41's beating angle, so the leg was a reach; steering for the point beside the mark, the boat
    tacked when that point's bearing swung through the wind 20 m out, gybed and looped the mark
    (386° from 150 m out). Within 150 m a mark within PINCH of the beating angle is now a beat's."""
    d = tomllib.loads((DATA / "small_race.toml").read_text())
    d["simulation"].update(seed=338, duration_s=2400.0)
    d["wind"] = {"tws_kn": 15.46, "twd_deg": 68.8,
                 "components": [{"kind": "oscillating", "amplitude_deg": 14.88, "period_s": 582.13}]}
    d["course"] = {"kind": "windward_leeward", "leg_nm": 0.3, "laps": 2, "rounding": "port", "leeward": "mark"}
    club = {"noise_deg": 0.88, "lag_s": 0.7, "gain_quality": 0.68}
    d["boats"] = [{"name": "A", "yacht": "acc-v5", "strategy": "tack_on_headers"},
                  {"name": "B", "yacht": "acc-v5", "strategy": "layline", "start": {"tack": "port"}, "helmsman": club},
                  {"name": "C", "yacht": "acc-v5", "strategy": {"kind": "corridor", "corridor_nm": 0.05}},
                  {"name": "D", "yacht": "yd41", "strategy": "layline", "helmsman": club}]
    race = scenario.build(scenario.scenario_from_dict(d, text=""))
    ds = results.to_dataset(race.run(), race)
    assert list(ds["status"].values[0]) == ["finished"] * 4
    d0 = ds.isel(run=0)
    t = d0["time"].values
    sel = (ds["event_boat"].values == 3) & (ds["event_kind"].values == "rounding")
    h = np.unwrap(d0["heading"].values[3])
    x, y = d0["x"].values[3], d0["y"].values[3]
    for tr, j in zip(ds["event_time"].values[sel], ds["event_value"].values[sel].astype(int)):
        mx, my = ds["course_px"].values[j], ds["course_py"].values[j]
        i1 = int(np.searchsorted(t, tr))
        i0 = int(np.nonzero(np.hypot(x[:i1] - mx, y[:i1] - my) > 150.0)[0][-1])
        assert np.degrees(np.sum(np.abs(np.diff(h[i0:i1 + 1])))) < 300.0, j


def test_from_a_run_onto_a_reach_on_the_other_gybe_the_boat_gybes():
    """Found by a random check: a starboard mark at the bottom of a run, then a beam reach on the
    other gybe to the finish. Told to change tack because the reach lies less than 90° off the wind, the
    boat tacked: 230° to the left through head to wind, back round the mark. It now changes tack
    through the wind or dead downwind, whichever turns less: a gybe of about 110°."""
    d = tomllib.loads((DATA / "small_race.toml").read_text())
    d["simulation"].update(seed=43, duration_s=1500.0)
    d["wind"] = {"tws_ms": 8.871, "twd_deg": 15.8}
    d["course"] = {"kind": "marks", "twd_deg": 15.8,
                   "start": {"a_nm": [-0.0481, 0.0136], "b_nm": [0.0481, -0.0136]},
                   "marks": [{"x_nm": 0.6813, "y_nm": 0.2302, "rounding": "starboard"},
                             {"x_nm": 0.5496, "y_nm": -0.3219, "rounding": "starboard"}],
                   "finish": {"a_nm": [0.0214, -0.1871], "b_nm": [0.055, -0.0929]}}
    d["boats"] = [{"name": "B0", "yacht": "acc-v5", "strategy": {"kind": "custom", "twd_filter_s": 17.6}}]
    race = scenario.build(scenario.scenario_from_dict(d, text=""))
    ds = results.to_dataset(race.run(), race)
    assert ds["status"].values[0][0] == "finished"
    m = results.manoeuvres(ds)
    t2 = float(ds["event_time"].values[ds["event_kind"].values == "rounding"][-1])
    after = m[(m["time_s"] >= t2 - 1.0) & (m["time_s"] < t2 + 30.0)]
    assert list(after["kind"]) == ["gybe"] and abs(after["heading_change_deg"].iloc[0]) < 150.0


@pytest.mark.parametrize("rounding,leeward,seed,twd,amp", [
    ("port", "gate", 7, 0.0, 5.0), ("port", "mark", 11, -20.0, 3.0), ("port", "mark", 9, 180.0, 6.0),
    ("starboard", "gate", 3, 40.0, 8.0), ("starboard", "mark", 5, 90.0, 10.0), ("starboard", "mark", 3, 40.0, 8.0),
])
def test_every_boat_rounds_every_mark_without_a_loop(rounding, leeward, seed, twd, amp):
    """Two laps of a short windward-leeward in an oscillating breeze, three strategies: every boat
    finishes, and from entering 150 m of a mark or gate to rounding it no boat takes more than 120 s or
    turns through more than 270° in all (a tack and the rounding; a loop round the mark is 360° more)."""
    _assert_clean_roundings(_race(rounding, leeward, seed, twd, amp), n_marks=3, max_turn=270.0)


@pytest.mark.parametrize("rounding,seed,twd,amp,angle", [
    ("port", 22, 250.0, 7.0, 60.0), ("starboard", 24, -60.0, 9.0, 60.0), ("starboard", 22, 250.0, 7.0, 45.0),
])
def test_every_boat_rounds_a_triangle_without_a_loop(rounding, seed, twd, amp, angle):
    """A short triangle (windward and wing marks, reaches either side of the wing mark, finish at the
    leeward mark, seed Fig. 4):
    every boat finishes; a rounding turns through at most 300° from 150 m out (the wing mark's turn is
    larger than a windward-leeward's, and a gybe may precede it)."""
    course = {"kind": "triangle", "leg_nm": 0.3, "laps": 1, "rounding": rounding, "reach_angle_deg": angle}
    _assert_clean_roundings(_race(rounding, "mark", seed, twd, amp, course), n_marks=2, max_turn=300.0)


def _assert_clean_roundings(ds, n_marks, max_turn):
    assert list(ds["status"].values[0]) == ["finished"] * 3
    d = ds.isel(run=0)
    t = d["time"].values
    for b in range(3):
        sel = (ds["event_boat"].values == b) & (ds["event_kind"].values == "rounding")
        assert sel.sum() == n_marks
        h = np.unwrap(d["heading"].values[b])
        x, y = d["x"].values[b], d["y"].values[b]
        for tr, j in zip(ds["event_time"].values[sel], ds["event_value"].values[sel].astype(int)):
            mx, my = ds["course_px"].values[j], ds["course_py"].values[j]
            i1 = int(np.searchsorted(t, tr))
            far = np.nonzero(np.hypot(x[:i1] - mx, y[:i1] - my) > 150.0)[0]
            i0 = int(far[-1])
            turned = np.degrees(np.sum(np.abs(np.diff(h[i0:i1 + 1]))))
            assert t[i1] - t[i0] <= 120.0, (b, j, t[i1] - t[i0])
            assert turned <= max_turn, (b, j, turned)



def _run_at_gate(x0):
    """One yd41 running on port gybe (TWA -150) in 5 m/s from the north, from (x0, 330 m) toward a 0.1 nm
    gate whose middle is at the origin, turned 10° (its east end lower): her events until 150 s."""
    import dataclasses

    from layline.race import Runner
    from layline.wind.field import build_bank

    c, s = 0.05 * math.cos(10.0 * DEG), 0.05 * math.sin(10.0 * DEG)
    d = {"name": "gate", "simulation": {"dt_s": 0.05, "duration_s": 150.0, "record_interval_s": 1.0, "seed": 1},
         "wind": {"tws_ms": 5.0, "twd_deg": 0.0},
         "course": {"kind": "marks", "twd_deg": 0.0, "start": {"a_nm": [-0.05, 0.5], "b_nm": [0.05, 0.5]},
                    "marks": [{"gate_nm": [[-c, s], [c, -s]]}],
                    "finish": {"a_nm": [-0.05, -0.3], "b_nm": [0.05, -0.3]}},
         "boats": [{"name": "R", "yacht": "yd41", "strategy": {"kind": "layline", "tack_on_headers": False}}]}
    race = scenario.build(scenario.scenario_from_dict(d))
    info = scenario.yacht_targets(race.yachts["yd41"], 5.0, "yd41")
    st, cmd = scenario.initial_state(info, 5.0, 0.0, -1.0, x0, 330.0, False, 150.0 * DEG)
    e = dataclasses.replace(race.boats[0], state=st, command=cmd, start_target=1)
    out = Runner([e], build_bank(race.wind), race.course.model, race.dt, race.duration, race.record_every,
                 helm_every=race.helm_every, trim_every=race.trim_every).sail()
    return [k for _, k, _ in out.events[0]]


def test_a_boat_whose_track_crosses_a_gate_runs_through_it_without_a_gybe():
    """The gate's nearest point lies about dead downwind of a boat running at it, here a little on her
    starboard gybe's side. Within 150 m of the gate the navigator used to gybe for that point though her
    track crossed the gate well inside its ends, and steering for it swung her target 30° each side of dead
    downwind: in the three-boat gate of tests/interaction the middle boat gybed among the others 14 m from
    the gate, and here a gybe made that way did not end for 45 s and was called off. Now a track that
    crosses the gate (25 m inside its ends) is sailed through; one that would miss it gybes, and the gybe
    ends."""
    from layline.events import EV_ABORTED, EV_GYBE, EV_RECOVERED, EV_ROUNDING

    kinds = _run_at_gate(-200.0)  # heading 150° from there, her track meets the gate 10 m west of its middle
    assert EV_ROUNDING in kinds and EV_GYBE not in kinds[:kinds.index(EV_ROUNDING)]
    kinds = _run_at_gate(-120.0)  # this one 13 m inside the east end, within the 25 m margin
    before = kinds[:kinds.index(EV_ROUNDING)]
    assert EV_GYBE in before and EV_RECOVERED in before[before.index(EV_GYBE):]
    assert EV_ABORTED not in kinds
