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
