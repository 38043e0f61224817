"""The case study's report states findings computed from the results: change a number, the sentence changes.

Fed the seed's own Tables 3-6 (Scarponi et al. §6.2, Appendix A) as "our" payoffs, the report must say
what those tables say (A2 above A3 in S4 in every combination, §6.3; A1 first under MaxiMin); then one
payoff, one tack list or one tack cost is changed and the sentence about it must change with it. No
sailing: the entries are built with ``case_study_entry`` from synthetic matrices.
"""

import copy

import numpy as np
import pytest

from layline.decision import PayoffMatrix
from layline.experiment import SEED_TABLES, case_study_entry, case_study_report, case_study_summary

ALTS, OUTS = ("A1", "A2", "A3"), ("S1", "S2", "S3", "S4")
TACKS = {"A1": [200.0], "A2": [], "A3": [260.0]}


def out_from(tables: dict, tacks=None, tack_cost_m=-5.0) -> dict:
    entries = []
    for (awa, tws), rows in tables.items():
        m = PayoffMatrix(ALTS, OUTS, np.array([rows[a] for a in ALTS]), name=f"{awa}/{tws}")
        t = tacks or {a: {o: list(TACKS[a]) for o in OUTS} for a in ALTS}
        dmg = {a: [6.0 * v for v in rows[a]] for a in ALTS}
        entries.append(case_study_entry(awa, tws, m, 1.0, dmg, copy.deepcopy(t)))
    out = case_study_summary(entries)
    out["tack_cost"] = [
        {"awa_ref_deg": awa, "tws_ms": tws, "u0_ms": 1.0, "twa0_deg": 40.0, "awa0_deg": 15.0, "twa_deg": 55.0,
         "speed_ms": 4.4, "vmg_ms": 2.5, "min_speed_in_tack_ms": 2.2, "tack_cost_m": tack_cost_m,
         "tack_cost_payoff": tack_cost_m / 6.0}
        for awa, tws in tables
    ]
    return out


def seed_rows():
    return {k: copy.deepcopy(v["rows"]) for k, v in SEED_TABLES.items()}


def line(report: str, start: str) -> str:
    found = [s.strip() for s in report.splitlines() if s.strip().startswith(start)]
    assert len(found) == 1, (start, found)
    return found[0]


def test_the_seeds_tables_give_the_seeds_findings():
    md = case_study_report(out_from(seed_rows()))
    s4 = line(md, "3. **A2 against A3 in S4")
    assert "in S4 in 4 of 4 combinations, ours in 4 of 4" in s4 and "reproduced in every combination" in s4
    assert "ours vs seed: awa_ref 25°/tws 4: +0.35 vs +0.35" in s4  # Table 3: 55.80 - 55.45
    assert "MaxiMin (eq. 2) ranks A1 > A3 > A2 in all 4 combinations" in md
    assert line(md, "A1 in S2:") == "A1 in S2: one tack at 200 s in all 4 combinations."
    assert line(md, "A2 in S4:") == "A2 in S4: no tack in all 4 combinations."
    assert "ours − seed is +0.00 payoff points on average" in md
    assert "Payoffs in [0, 100]** in every cell" in md


def test_a2_below_a3_in_one_combination_changes_the_s4_finding():
    rows = seed_rows()
    rows[(25.0, 6.0)]["A3"][3] = rows[(25.0, 6.0)]["A2"][3] + 1.0
    s4 = line(case_study_report(out_from(rows)), "3. **A2 against A3 in S4")
    assert "ours in 3 of 4" in s4 and "awa_ref 25°/tws 6: -1.00 vs +2.31" in s4
    assert "reproduced at awa_ref 25°/tws 4, awa_ref 30°/tws 4, awa_ref 30°/tws 6 only" in s4
    assert "largest is +3.31, A3 in S4 at awa_ref 25°/tws 6" in case_study_report(out_from(rows))


def test_a_changed_matrix_changes_the_rankings_sentence():
    rows = seed_rows()
    for r in rows.values():
        r["A1"], r["A2"] = r["A2"], r["A1"]  # the tack and no-tack rows swapped
    md = case_study_report(out_from(rows))
    assert "MaxiMin (eq. 2) ranks A2 > A3 > A1 in all 4 combinations" in md
    assert "A1 > A3 > A2" not in line(md, "MaxiMin (eq. 2) ranks")


def test_tacks_and_tack_cost_sentences_follow_the_numbers():
    tacks = {a: {o: list(TACKS[a]) for o in OUTS} for a in ALTS}
    tacks["A1"]["S2"] = [200.0, 320.0]
    md = case_study_report(out_from(seed_rows(), tacks=tacks, tack_cost_m=12.0))
    assert line(md, "A1 in S2:") == "A1 in S2: two tacks at 200, 320 s in all 4 combinations."
    cost = line(md, "A tack gains ground")
    assert cost.startswith("A tack gains ground in 0 of 4 combinations and costs ground in 4")
    assert "loses 50 % of its speed" in cost
    gains = line(case_study_report(out_from(seed_rows(), tack_cost_m=-3.0)), "A tack gains ground")
    assert "gains ground in 4 of 4" in gains and "A3 is above A2 in S4 in 0 of 4" in gains


@pytest.mark.parametrize("value", [-2.5, 101.0])
def test_a_payoff_outside_0_100_is_named(value):
    rows = seed_rows()
    rows[(30.0, 4.0)]["A2"][0] = value
    finding = line(case_study_report(out_from(rows)), "2. **Payoffs")
    assert f"A2 in S1 at awa_ref 30°/tws 4: {value:.2f}" in finding and "in 1 cells" in finding


def test_tacks_that_differ_between_combinations_are_listed_per_combination():
    out = out_from(seed_rows())
    out["combinations"][1]["tacks"]["A2"]["S2"] = [320.0]
    said = line(case_study_report(out), "A2 in S2:")
    assert said == (
        "A2 in S2: no tack (awa_ref 25°/tws 4); one tack at 320 s (awa_ref 25°/tws 6); "
        "no tack (awa_ref 30°/tws 4); no tack (awa_ref 30°/tws 6)."
    )
