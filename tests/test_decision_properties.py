"""Properties of the decision criteria that hold for every payoff matrix (hypothesis).

Payoffs are drawn as integers (exact in floating point) where a property compares criteria after
an arithmetic change of the matrix, so a rounding difference cannot pass for a real one; the
inequalities between criteria are also checked on general floats.
"""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from layline.decision import (
    PayoffMatrix,
    average,
    decide_all,
    dominance,
    expected_utility,
    expected_value,
    hurwicz,
    maximax,
    maximin,
    minimax_regret,
)

FAST = settings(max_examples=80, deadline=None)  # per test: the global profile is left alone


@st.composite
def matrices(draw, min_alts=1, max_alts=6, max_outcomes=5, floats=False):
    m = draw(st.integers(min_alts, max_alts))
    n = draw(st.integers(1, max_outcomes))
    if floats:
        cell = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
    else:
        cell = st.integers(-1000, 1000).map(float)
    rows = draw(st.lists(st.lists(cell, min_size=n, max_size=n), min_size=m, max_size=m))
    return PayoffMatrix(tuple(f"A{i}" for i in range(m)), tuple(f"S{j}" for j in range(n)), np.array(rows))


@st.composite
def matrix_and_probabilities(draw, **kw):
    mat = draw(matrices(**kw))
    w = draw(st.lists(st.integers(1, 100), min_size=mat.shape[1], max_size=mat.shape[1]))
    p = [x / sum(w) for x in w]  # strictly positive, sums to 1 within rounding
    return mat, p


def all_results(mat, p, alpha=0.3, a=0.01):
    return {
        "expected_value": expected_value(mat, p),
        "maximin": maximin(mat),
        "maximax": maximax(mat),
        "average": average(mat),
        "hurwicz": hurwicz(mat, alpha),
        "minimax_regret": minimax_regret(mat),
        "expected_utility": expected_utility(mat, p, a),
        "dominance": dominance(mat),
    }


@FAST
@given(matrix_and_probabilities(), st.randoms(use_true_random=False))
def test_permuting_alternatives_permutes_the_ranking(mp, rnd):
    mat, p = mp
    order = list(mat.alternatives)
    rnd.shuffle(order)
    shuffled = mat.reorder(order)
    before, after = all_results(mat, p), all_results(shuffled, p)
    for name in before:
        b, a = before[name], after[name]
        # same score and same rank for every alternative, wherever its row is
        assert {x: b.score_of(x) for x in order} == {x: a.score_of(x) for x in order}, name
        assert {x: b.rank_of(x) for x in order} == {x: a.rank_of(x) for x in order}, name
        assert set(b.chosen) == set(a.chosen), name
        # the rankings are the same up to the order inside groups of tied alternatives
        assert [b.rank_of(x) for x in b.ranking] == [a.rank_of(x) for x in a.ranking], name
        assert {frozenset(t) for t in b.ties} == {frozenset(t) for t in a.ties}, name


@FAST
@given(matrices(min_alts=2), st.data())
def test_ranking_is_complete_and_ordered_by_score(mat, data):
    w = data.draw(st.lists(st.integers(1, 9), min_size=mat.shape[1], max_size=mat.shape[1]))
    p = [x / sum(w) for x in w]
    for name, res in all_results(mat, p).items():
        assert sorted(res.ranking) == sorted(mat.alternatives), name
        scores = [res.score_of(x) for x in res.ranking]
        assert all(s1 >= s2 for s1, s2 in zip(scores, scores[1:], strict=False)), name
        assert res.rank_of(res.ranking[0]) == 1
        assert res.winner in res.chosen


@FAST
@given(matrix_and_probabilities(max_alts=5), st.data())
def test_a_strictly_dominated_alternative_is_never_chosen_by_expected_value(mp, data):
    mat, p = mp
    n = mat.shape[1]
    # add a copy of a random row lowered by at least 1 under every outcome
    base = data.draw(st.integers(0, mat.shape[0] - 1))
    drops = np.array(data.draw(st.lists(st.integers(1, 50), min_size=n, max_size=n)), dtype=float)
    worse = mat.values[base] - drops
    m2 = PayoffMatrix(mat.alternatives + ("worse",), mat.outcomes, np.vstack([mat.values, worse]))
    ev = expected_value(m2, p)
    dom = dominance(m2)
    assert mat.alternatives[base] in dom.strictly_dominated_by["worse"]
    for loser in dom.strictly_dominated:
        assert loser not in ev.chosen
        for winner in dom.strictly_dominated_by[loser]:
            assert ev.rank_of(winner) < ev.rank_of(loser)


@FAST
@given(matrices(), st.data())
def test_adding_a_constant_to_one_outcome_leaves_minimax_regret_unchanged(mat, data):
    j = data.draw(st.integers(0, mat.shape[1] - 1))
    c = float(data.draw(st.integers(-10_000, 10_000)))
    shifted = mat.values.copy()
    shifted[:, j] += c
    before = minimax_regret(mat)
    after = minimax_regret(PayoffMatrix(mat.alternatives, mat.outcomes, shifted))
    assert after.chosen == before.chosen
    assert after.ranking == before.ranking
    np.testing.assert_array_equal(after.regrets, before.regrets)


@FAST
@given(matrices(floats=True), st.floats(0.0, 1.0))
def test_maximin_le_hurwicz_average_le_maximax(mat, alpha):
    lo, mean, hi = maximin(mat).scores, average(mat).scores, maximax(mat).scores
    hz = hurwicz(mat, alpha).scores
    tol = 1e-9 * max(1.0, float(np.abs(mat.values).max()))
    for i in range(mat.shape[0]):
        assert lo[i] <= mean[i] + tol and mean[i] <= hi[i] + tol
        assert lo[i] <= hz[i] + tol and hz[i] <= hi[i] + tol


@FAST
@given(matrices(floats=True))
def test_hurwicz_one_is_maximax_and_zero_is_maximin(mat):
    assert hurwicz(mat, 1.0).scores == maximax(mat).scores
    assert hurwicz(mat, 1.0).ranking == maximax(mat).ranking
    assert hurwicz(mat, 0.0).scores == maximin(mat).scores
    assert hurwicz(mat, 0.0).ranking == maximin(mat).ranking


@FAST
@given(matrix_and_probabilities(floats=True), st.floats(-5.0, 5.0))
def test_certainty_equivalent_lies_between_the_worst_and_best_payoff(mp, a):
    mat, p = mp
    res = expected_utility(mat, p, a)
    tol = 1e-9 * max(1.0, float(np.abs(mat.values).max()))
    for i, x in enumerate(mat.alternatives):
        assert math.isfinite(res.score_of(x))
        assert mat.values[i].min() - tol <= res.score_of(x) <= mat.values[i].max() + tol
    ev = expected_value(mat, p).scores
    # risk aversion never values a gamble above its expected value, risk seeking never below
    for i in range(mat.shape[0]):
        if a > 0:
            assert res.scores[i] <= ev[i] + tol
        elif a < 0:
            assert res.scores[i] >= ev[i] - tol


@FAST
@given(matrix_and_probabilities(floats=True))
def test_decide_all_is_json_serialisable(mp):
    mat, p = mp
    text = json.dumps(decide_all(mat, p).to_dict(), allow_nan=False)
    assert json.loads(text)["matrix"]["alternatives"] == list(mat.alternatives)


def test_certainty_equivalent_at_a_vanishing_risk_aversion_is_the_expected_value():
    """A subnormal or tiny risk aversion (found by hypothesis: a = 5e-324 once gave 2.2 for payoffs
    0, 0, 2) is the risk-neutral limit, and the series branch joins the exact one smoothly."""
    from layline.decision import PayoffMatrix, expected_utility

    m = PayoffMatrix(alternatives=("A0",), outcomes=("S0", "S1", "S2"), values=np.array([[0.0, 0.0, 2.0]]))
    p = [0.2, 0.2, 0.6]
    for a in (5e-324, -5e-324, 1e-300, 1e-12):
        assert expected_utility(m, p, a).scores[0] == pytest.approx(1.2, abs=1e-9)
    # just inside the series branch (|a d| < 1e-4) it agrees with the direct formula
    x, w = np.array([0.0, 0.0, 2.0]), np.array(p)
    for a in (0.99e-4 / 1.2, 1.01e-4 / 1.2, -0.99e-4 / 1.2):
        direct = -math.log1p(math.fsum(w * np.expm1(-a * x))) / a
        assert expected_utility(m, p, a).scores[0] == pytest.approx(direct, abs=1e-10)


def test_default_risk_aversion_of_a_subnormal_spread_is_risk_neutral():
    """hypothesis found payoffs 0 and 2.2e-309: 1 / spread overflowed to inf and decide_all refused it."""
    from layline.decision import PayoffMatrix, decide_all, default_risk_aversion

    m = PayoffMatrix(alternatives=("A0", "A1"), outcomes=("S0",), values=np.array([[0.0], [2.22507386e-309]]))
    assert default_risk_aversion(m) == 0.0
    text = json.dumps(decide_all(m, [1.0]).to_dict(), allow_nan=False)
    assert json.loads(text)["matrix"]["alternatives"] == ["A0", "A1"]
