"""The seed's case study (Scarponi et al. §6.1–6.3, Tables 3–6) re-sailed: criteria, payoffs, tacks, files.

Findings the seed reports and we test: A1 chosen under MaxiMin, MaxiMax and average with A3 second in all
four factor combinations (§6.3); the tacks of §6.2–6.3 (A1 in S2 tacks once, A2 in S2 tacks on the second
header at 320 s, A3 in S4 twice, A2 in S4 never); every payoff in [0, 100]. One finding our physics does
not reproduce is a strict xfail with the numbers in the reason (see casestudy.md): A2 > A3 in S4.
"""

import json

import numpy as np
import pytest

from layline import experiment as ex
from layline.viz.casestudy import case_study_figures

pytestmark = pytest.mark.slow
COMBOS = [(25.0, 4.0), (25.0, 6.0), (30.0, 4.0), (30.0, 6.0)]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    d = tmp_path_factory.mktemp("casestudy")
    return ex.casestudy(d, figures=case_study_figures), d


def _entry(out, awa, tws):
    return next(e for e in out["combinations"] if (e["awa_ref_deg"], e["tws_ms"]) == (awa, tws))


@pytest.mark.parametrize("awa, tws", COMBOS)
@pytest.mark.parametrize("criterion", ["maximin", "maximax", "average"])
def test_a1_first_a3_second_under_ignorance(study, awa, tws, criterion):
    res = _entry(study[0], awa, tws)["criteria"]["criteria"][criterion]
    assert [r["alternative"] for r in res["ranking"]] == ["A1", "A3", "A2"]


@pytest.mark.parametrize("awa, tws", COMBOS)
def test_tacks_as_the_seed_describes(study, awa, tws):
    t = _entry(study[0], awa, tws)["tacks"]
    assert t["A1"]["S2"] == [200.0]  # tacks once, at the header; the second shift is a lift
    assert t["A2"]["S2"] == [320.0]  # on the second header
    assert t["A3"]["S4"] == [260.0, 320.0]  # the delayed tack, then back on the lift for port
    assert t["A2"]["S4"] == []  # both later shifts are lifts for port
    assert t["A2"]["S1"] == [] and t["A2"]["S3"] == []
    assert t["A1"]["S1"] == [200.0] and t["A1"]["S3"] == [200.0, 320.0] and t["A1"]["S4"] == [200.0, 320.0]
    assert t["A3"]["S1"] == [260.0] and t["A3"]["S2"] == [260.0] and t["A3"]["S3"] == [260.0, 320.0]


@pytest.mark.parametrize("awa, tws", COMBOS)
def test_payoffs_in_range_and_s2_best(study, awa, tws):
    e = _entry(study[0], awa, tws)
    vals = np.array([e["payoff"][a] for a in ("A1", "A2", "A3")])
    assert np.all(vals <= 100.0) and np.all(vals > -5.0)
    assert np.all(np.argmax(vals, axis=1) == 1)  # §6.2: the highest payoff of every alternative is under S2
    # eq. 6 from the stored DMG and u0
    np.testing.assert_allclose(
        vals, 100.0 * np.array([e["dmg_m"][a] for a in ("A1", "A2", "A3")]) / (600.0 * e["u0_ms"]), atol=1e-3
    )


def test_every_payoff_in_0_100(study):
    """Issue 5 / seed §6.2: every payoff lies in [0, 100] (the boat always makes some ground to the mark)."""
    vals = [v for e in study[0]["combinations"] for row in e["payoff"].values() for v in row]
    assert all(0.0 <= v <= 100.0 for v in vals), vals


@pytest.mark.xfail(
    strict=True,
    reason="seed §6.3: A2 > A3 in S4 (two tacks cost more than 60 s on the lifted "
    "tack); ours A3 > A2 by 3.6-6.5 points (awa_ref 25/30 deg, tws 4/6 m/s; re-measured after issue 20): "
    "our tacks gain ground (casestudy.md, tack-cost table)",
)
def test_a2_above_a3_in_s4(study):
    assert all(e["payoff"]["A2"][3] > e["payoff"]["A3"][3] for e in study[0]["combinations"])


def test_files_json_report_figures(study):
    out, d = study
    js = json.loads((d / "casestudy.json").read_text())
    assert len(js["combinations"]) == 4
    e = js["combinations"][0]
    for k in ("awa_ref_deg", "tws_ms", "alternatives", "outcomes", "payoff", "criteria"):
        assert k in e
    assert e["alternatives"] == ["A1", "A2", "A3"] and e["outcomes"] == ["S1", "S2", "S3", "S4"]
    assert set(e["criteria"]["criteria"]) >= {
        "maximin",
        "maximax",
        "average",
        "expected_value",
        "minimax_regret",
    }
    assert e["criteria"]["probabilities"] == {"S1": 0.05, "S2": 0.12, "S3": 0.15, "S4": 0.68}
    md = (d / "casestudy.md").read_text()
    for seed in ex.SEED_TABLES.values():
        assert seed["table"] in md
        for row in seed["rows"].values():
            assert " | ".join(f"{v:.2f}" for v in row) in md  # the seed's numbers beside ours
    assert "Where and why ours differ" in md and "tack" in md
    for f in ("fig6_S2_A1_A2.png", "fig7_S4_A2_A3.png"):
        assert (d / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and (d / f).stat().st_size > 10_000
    # the tack cost: measured, and negative here (a tack gains ground), which is why S4 flips
    assert all(r["tack_cost_m"] < 0 for r in js["tack_cost"])
