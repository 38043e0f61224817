"""Fixtures of the replay and plot tests: the case-study-like single beat, sailed once per session.

(The small race is the session's ``small_race`` of tests/conftest.py.)
"""

import tomllib

import pytest

# a race like the seed's case study (§6): two boats, one beat to a windward mark, a wind shift
SINGLE_BEAT = """
name = "single-beat"
description = "two boats, one beat to a windward mark in an oscillating wind"
[simulation]
dt_s = 0.05
duration_s = 240.0
record_interval_s = 1.0
seed = 3
[wind]
tws_kn = 12.0
twd_deg = 0.0
[[wind.components]]
kind = "oscillating"
amplitude_deg = 6.0
period_s = 200.0
[course]
kind = "upwind_beat"
leg_nm = 0.2
finish = "mark"
[[boats]]
name = "tack"
yacht = "acc-v5"
strategy = "tack_on_headers"
[[boats]]
name = "hold"
yacht = "acc-v5"
strategy = "layline"
start = { tack = "port" }
"""


@pytest.fixture(scope="session")
def single_beat_ds():
    """The case-study-like single beat (SINGLE_BEAT) sailed once (~1 s) as a results dataset."""
    from layline import results, scenario

    sc = scenario.scenario_from_dict(tomllib.loads(SINGLE_BEAT), where="single beat", text=SINGLE_BEAT)
    built = scenario.build(sc)
    return results.to_dataset(built.run(), built)


# boats that meet (issues 16, 17): eight YD-41s on a short windward-leeward, wind shadow and the racing rules
# on; in 6 minutes they log incidents (contact with the start mark among them) and take penalty turns
MEETING = """
name = "meeting"
[simulation]
dt_s = 0.05
duration_s = 360.0
record_interval_s = 0.5
seed = 5
[wind]
tws_ms = 5.0
twd_deg = 0.0
[course]
kind = "windward_leeward"
leg_nm = 0.3
laps = 1
start_line_nm = 0.12
rounding = "port"
[interaction]
wind_shadow = true
rules = true
""" + "".join(
    f'[[boats]]\nname = "B{i}"\nyacht = "yd41"\nstrategy = "{("tack_on_headers", "layline", "favour_left")[i % 3]}"\n'
    f"start = {{ behind_line_m = {30.0 + 20.0 * (i % 2)} }}\n" for i in range(8))


@pytest.fixture(scope="session")
def meeting_ds():
    """MEETING sailed once (~6 s after the kernel is compiled) as a results dataset."""
    from layline import results, scenario

    sc = scenario.scenario_from_dict(tomllib.loads(MEETING), where="meeting", text=MEETING)
    built = scenario.build(sc)
    return results.to_dataset(built.run(), built)
