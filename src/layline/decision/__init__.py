"""Payoff matrices of alternatives x outcomes and the criteria that rank the alternatives.

A decision problem (seed paper §4.3, Table 1) is a matrix ``C[i, j]``: the payoff to the decider
when alternative ``A_i`` is chosen and outcome ``S_j`` happens. Higher payoffs are better
everywhere in this module; the payoff functions below turn "lower is better" measures (elapsed
time, finish rank) into payoffs by negation.

Criteria are pure functions of a :class:`PayoffMatrix` (and, under risk, of outcome
probabilities). Each returns a :class:`CriterionResult` holding the score of every alternative
(higher is better) and the full ranking, best first:

============================  =====================================================  ==========
criterion                     score of alternative ``i``                             source
============================  =====================================================  ==========
``expected_value``            ``sum_j P_j C_ij``                                     seed eq. 1
``maximin``                   ``min_j C_ij`` (pessimist, Wald)                       seed eq. 2
``maximax``                   ``max_j C_ij`` (optimist)                              seed eq. 3
``average``                   ``mean_j C_ij`` (neutral, Laplace)                     seed eq. 4
``hurwicz``                   ``alpha max_j C_ij + (1 - alpha) min_j C_ij``          Hurwicz
``minimax_regret``            ``-max_j (max_k C_kj - C_ij)`` (Savage)                Savage
``expected_utility``          certainty equivalent of ``u(x) = (1 - e^(-a x)) / a``  CARA
``dominance``                 ``-(number of alternatives that weakly dominate i)``   --
============================  =====================================================  ==========

Ties are decided deterministically: scores equal within a relative tolerance of ``1e-12`` of the
largest payoff magnitude share a rank (competition ranking, "1, 2, 2, 4"), keep the order of the
matrix inside the ranking, and are listed in ``CriterionResult.ties``.

Payoff functions: :func:`payoff_dmg` (seed eq. 6), :func:`payoff_elapsed_time`,
:func:`payoff_finish_rank` with :func:`finish_ranks`, and :func:`gain_over_reference`.

The package: the matrix and its file forms (``decision/matrix.py``), a criterion's result and ranking
(``decision/ranking.py``), the criteria and running them by name (``decision/criteria.py``), the payoff
functions (``decision/payoffs.py``). Every public name is importable from ``layline.decision``.
"""

from layline.decision.criteria import (
    CRITERIA,
    DecisionReport,
    average,
    criterion_names,
    decide,
    decide_all,
    default_risk_aversion,
    dominance,
    expected_utility,
    expected_value,
    hurwicz,
    maximax,
    maximin,
    minimax_regret,
    validate_probabilities,
)
from layline.decision.criteria import PROBABILITY_SUM_TOL as PROBABILITY_SUM_TOL
from layline.decision.matrix import MAX_CELLS as MAX_CELLS
from layline.decision.matrix import PAYOFF_MAX as PAYOFF_MAX
from layline.decision.matrix import PayoffMatrix
from layline.decision.payoffs import (
    finish_ranks,
    gain_over_reference,
    payoff_dmg,
    payoff_elapsed_time,
    payoff_finish_rank,
    reference_dmg,
)
from layline.decision.ranking import TIE_RTOL as TIE_RTOL
from layline.decision.ranking import CriterionResult, DominanceResult, RegretResult

__all__ = [
    "CRITERIA",
    "CriterionResult",
    "DecisionReport",
    "DominanceResult",
    "PayoffMatrix",
    "RegretResult",
    "average",
    "criterion_names",
    "decide",
    "decide_all",
    "default_risk_aversion",
    "dominance",
    "expected_utility",
    "expected_value",
    "finish_ranks",
    "gain_over_reference",
    "hurwicz",
    "maximax",
    "maximin",
    "minimax_regret",
    "payoff_dmg",
    "payoff_elapsed_time",
    "payoff_finish_rank",
    "reference_dmg",
    "validate_probabilities",
]
