"""The random check of benchmarks/random_races.py (issue 15 item 8): what it draws, how it measures, and
that a run is reproducible from its seed. No threshold on its findings: those are the README's figures."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from layline import scenario
from layline.events import STATUS_NAMES

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "random_races.py"


@pytest.fixture(scope="module")
def rr():
    spec = importlib.util.spec_from_file_location("random_races", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_turn_is_the_range_of_the_unwrapped_heading_in_the_window(rr):
    t = np.arange(0.0, 201.0)
    # steady on 350 deg, then a loop to starboard through north (450 deg in 100 s), then steady again
    hdg = np.radians(350.0 + np.clip(t - 50.0, 0.0, 100.0) * 4.5) % (2 * math.pi)
    assert rr.turn_deg(t, hdg, 0.0, 200.0) == pytest.approx(450.0)
    assert rr.turn_deg(t, hdg, 0.0, 100.0) == pytest.approx(225.0)  # only half of it in the window
    assert rr.turn_deg(t, hdg, 160.0, 200.0) == 0.0
    # a tack back (turning the other way) does not add to the range; NaN (after a boat stopped) is left out
    back = np.radians(np.concatenate([np.linspace(0.0, 180.0, 50), np.linspace(180.0, 90.0, 50)])) % (2 * math.pi)
    back[-5:] = np.nan
    assert rr.turn_deg(np.arange(100.0), back, 0.0, 100.0) == pytest.approx(180.0)


def test_draws_cover_every_kind_and_validate(rr, tmp_path):
    courses, comps, bases, yachts, strategies, tws = set(), set(), set(), set(), set(), []
    for i in range(150):
        d = rr.draw_scenario(11, i, tmp_path)
        table = {k: v for k, v in d.items() if k != "_meta"}
        sc = scenario.scenario_from_dict(table, where=d["name"])  # crews within their valid ranges
        courses.add(sc.course["kind"])
        comps |= {c["kind"] for c in sc.wind["components"]}
        bases.add(sc.wind.get("kind", "steady"))
        yachts |= {b.yacht for b in sc.boats}
        strategies |= {b.strategy if isinstance(b.strategy, str) else "table" for b in sc.boats}
        assert 1 <= len(sc.boats) <= 4
        tws.append(d["_meta"]["tws_ms"])
        assert rr.draw_scenario(11, i, tmp_path) == d  # the same race from the same (seed, index)
    assert courses == set(rr.COURSE_KINDS)
    assert comps == set(rr.COMPONENT_KINDS)
    assert bases == {"steady", "gridded"}
    assert yachts == set(rr.YACHTS)
    assert strategies == set(rr.STRATEGIES) | {"table"}
    assert 3.0 <= min(tws) < 4.0 and 11.0 < max(tws) <= 12.0


def test_a_small_run_is_reproducible_and_every_boat_has_a_status(rr, capsys):
    res, races = rr.run(seed=3, n=3)
    again, races2 = rr.run(seed=3, n=3)
    assert again == res and races2 == races
    n_boats = sum(len(r["boats"]) for r in races)
    assert res["races"] + res["races_rejected"] == 3 and res["boats"] == n_boats > 0
    assert sum(res["boats_by_status"].values()) == n_boats
    for r in races:
        for b in r["boats"]:
            assert b["status"] in STATUS_NAMES and b["status"] != "racing"
            assert (b["finish_time_s"] is not None) == (b["status"] == "finished")
            assert b["max_rounding_turn_deg"] >= 0.0 and math.isfinite(b["max_heel_deg"])
    for key in ("races_rounding_turn_over_270", "races_rounding_turn_over_300", "races_heel_over_limit_by_15",
                "races_finish_turn_over_270", "worst", "definitions"):
        assert key in res
    # a worst case re-runs alone from its seed and index, to the same numbers
    case = res["worst"]["rounding_turn"][0]
    alone = rr.main(["--seed", str(case["seed"]), "--race", str(case["race"])])
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert printed["race_rows"] == alone["race_rows"] == [r for r in races if r["race"] == case["race"]]
