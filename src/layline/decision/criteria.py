"""The decision criteria: outcome probabilities checked, each criterion as a pure function of a payoff
matrix, and every criterion run by name (``decide``, ``decide_all``, ``DecisionReport``).

The table of criteria and their sources is in ``layline.decision``.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from layline.decision.matrix import PayoffMatrix
from layline.decision.ranking import CriterionResult, DominanceResult, RegretResult, _result
from layline.errors import ConfigError, field_error

log = logging.getLogger(__name__)

PROBABILITY_SUM_TOL = 1e-9  # |sum(P) - 1| allowed


# --- probabilities ---------------------------------------------------------------------------


def validate_probabilities(
    probabilities: Sequence[float] | Mapping[str, float] | np.ndarray, matrix: PayoffMatrix
) -> np.ndarray:
    """Check outcome probabilities against a matrix and return them as an array in outcome order.

    One probability per outcome (a sequence in column order, or a mapping by outcome name),
    each finite and non-negative, summing to 1 within ``1e-9``. Nothing is renormalised.
    """
    outs = matrix.outcomes
    if isinstance(probabilities, Mapping):
        unknown = [k for k in probabilities if k not in outs]
        if unknown:
            raise field_error("probabilities", unknown, f"outcome names among {list(outs)}")
        missing = [o for o in outs if o not in probabilities]
        if missing:
            raise field_error(
                "probabilities", dict(probabilities), f"a probability for every outcome; missing {missing}"
            )
        raw = [probabilities[o] for o in outs]
    else:
        raw = list(np.ravel(np.asarray(probabilities, dtype=object)))
    if len(raw) != len(outs):
        raise ConfigError(
            f"probabilities: {len(raw)} given for {len(outs)} outcomes ({', '.join(outs)}): "
            "expected one per outcome"
        )
    p = np.empty(len(raw))
    for j, v in enumerate(raw):
        try:
            p[j] = float(v)
        except (TypeError, ValueError):
            raise field_error(f"probability of {outs[j]!r}", v, "a number") from None
        if not math.isfinite(p[j]):
            raise field_error(f"probability of {outs[j]!r}", v, "a finite number")
        if p[j] < 0:
            raise field_error(f"probability of {outs[j]!r}", float(p[j]), "a non-negative number")
    total = math.fsum(p)
    if abs(total - 1.0) > PROBABILITY_SUM_TOL:
        raise ConfigError(
            f"probabilities {[float(v) for v in p]} sum to {total:.12g}: expected 1 within "
            f"{PROBABILITY_SUM_TOL:g}"
        )
    return p


# --- criteria --------------------------------------------------------------------------------


def _linear_stderr(matrix: PayoffMatrix, w: np.ndarray) -> tuple[float, ...] | None:
    """Standard error of ``sum_j w_j C_ij``, the cells being independent estimates."""
    if matrix.stderr is None:
        return None
    return tuple(float(math.sqrt(math.fsum((w * se) ** 2))) for se in matrix.stderr)


def expected_value(matrix: PayoffMatrix, probabilities) -> CriterionResult:
    """Expected payoff under outcome probabilities, seed eq. (1): ``E_i = sum_j P_j C_ij``.

    With Monte-Carlo standard errors in the matrix, ``score_stderr`` is
    ``sqrt(sum_j P_j^2 se_ij^2)`` (the outcomes of one alternative are independent runs).
    """
    p = validate_probabilities(probabilities, matrix)
    scores = np.array([math.fsum(row * p) for row in matrix.values])
    return _result(
        CriterionResult, matrix, "expected_value", "Expected value (eq. 1)", scores,
        {"probabilities": dict(zip(matrix.outcomes, p.tolist(), strict=True))},
        score_stderr=_linear_stderr(matrix, p),
    )


def maximin(matrix: PayoffMatrix) -> CriterionResult:
    """Pessimist (Wald), seed eq. (2): the worst payoff of each alternative, largest wins."""
    return _result(CriterionResult, matrix, "maximin", "MaxiMin (eq. 2)", matrix.values.min(axis=1), {})


def maximax(matrix: PayoffMatrix) -> CriterionResult:
    """Optimist, seed eq. (3): the best payoff of each alternative, largest wins."""
    return _result(CriterionResult, matrix, "maximax", "MaxiMax (eq. 3)", matrix.values.max(axis=1), {})


def average(matrix: PayoffMatrix) -> CriterionResult:
    """Neutral (Laplace), seed eq. (4): the mean payoff over equally likely outcomes."""
    n = matrix.shape[1]
    scores = np.array([math.fsum(row) / n for row in matrix.values])
    return _result(
        CriterionResult, matrix, "average", "Average / Laplace (eq. 4)", scores, {},
        score_stderr=_linear_stderr(matrix, np.full(n, 1.0 / n)),
    )


def hurwicz(matrix: PayoffMatrix, alpha: float = 0.5) -> CriterionResult:
    """Hurwicz: ``alpha * max_j C_ij + (1 - alpha) * min_j C_ij``; alpha in [0, 1] is optimism.

    ``alpha = 1`` is MaxiMax, ``alpha = 0`` is MaxiMin.
    """
    try:
        a = float(alpha)
    except (TypeError, ValueError):
        raise field_error("alpha", alpha, "a number in [0, 1]") from None
    if not (0.0 <= a <= 1.0):
        raise field_error("alpha", alpha, "a number in [0, 1] (0 = MaxiMin, 1 = MaxiMax)")
    lo, hi = matrix.values.min(axis=1), matrix.values.max(axis=1)
    if a == 1.0:
        scores = hi.copy()
    elif a == 0.0:
        scores = lo.copy()
    else:
        scores = a * hi + (1.0 - a) * lo
    return _result(CriterionResult, matrix, "hurwicz", f"Hurwicz (alpha = {a:g})", scores, {"alpha": a})


def minimax_regret(matrix: PayoffMatrix) -> RegretResult:
    """Savage's minimax regret: minimise the largest regret ``max_k C_kj - C_ij`` over outcomes.

    The score is ``-max regret`` so that, as everywhere here, higher is better; the regret table
    and the maximum regrets are in the result.
    """
    regrets = matrix.values.max(axis=0)[None, :] - matrix.values
    worst = regrets.max(axis=1)
    return _result(
        RegretResult, matrix, "minimax_regret", "Minimax regret (Savage)", -worst, {},
        outcomes=matrix.outcomes, regrets=regrets, max_regret=tuple(float(v) for v in worst),
    )


def _certainty_equivalent(row: np.ndarray, p: np.ndarray, a: float) -> float:
    """``u^-1(E[u(X)])`` for ``u(x) = (1 - exp(-a x)) / a``; stable for small and large ``|a x|``."""
    mask = p > 0
    x, w = row[mask], p[mask]
    mean = math.fsum(x * w)
    if a == 0.0:
        return mean
    d = x - mean
    z = -a * d
    if np.max(np.abs(z)) < 1e-4:
        # cumulant series ln E[e^(-a d)] = a^2 k2 / 2 - a^3 k3 / 6 + O(a^4 k4): exact to ~1e-13 of the
        # payoff range here, and free of the division by a tiny (even subnormal) a
        k2 = math.fsum(w * d * d)
        k3 = math.fsum(w * d * d * d)
        return mean - 0.5 * a * k2 + a * a * k3 / 6.0
    if np.max(np.abs(z)) < 1.0:
        # ln E[e^z] with E[e^z] = 1 + E[expm1(z)]: keeps the O(a) accuracy as a -> 0
        return mean - math.log1p(math.fsum(w * np.expm1(z))) / a
    zmax = float(np.max(z))
    lse = zmax + math.log(math.fsum(w * np.exp(z - zmax)))
    return mean - lse / a


def expected_utility(matrix: PayoffMatrix, probabilities, risk_aversion: float) -> CriterionResult:
    """Expected utility with constant absolute risk aversion ``a`` (CARA, exponential utility).

    ``u(x) = (1 - exp(-a x)) / a`` (``a > 0`` risk-averse, ``a < 0`` risk-seeking, ``a = 0`` is
    ``u(x) = x``, i.e. expected value). Alternatives are ranked by ``E[u]``; the score reported is
    its certainty equivalent ``CE = u^-1(E[u])``, the sure payoff worth the same, in payoff units
    (the same ranking, and finite where ``E[u]`` overflows). ``params`` holds ``E[u]`` too.
    ``a`` has the inverse units of the payoff.
    """
    p = validate_probabilities(probabilities, matrix)
    try:
        a = float(risk_aversion)
    except (TypeError, ValueError):
        raise field_error("risk_aversion", risk_aversion, "a finite number (1/payoff units)") from None
    if not math.isfinite(a):
        raise field_error("risk_aversion", risk_aversion, "a finite number (1/payoff units)")
    ce = np.array([_certainty_equivalent(row, p, a) for row in matrix.values])
    with np.errstate(over="ignore", invalid="ignore"):
        eu = ce.copy() if a == 0.0 else -np.expm1(-a * ce) / a
    return _result(
        CriterionResult, matrix, "expected_utility", f"Expected utility (CARA, a = {a:g})", ce,
        {
            "risk_aversion": a,
            "probabilities": dict(zip(matrix.outcomes, p.tolist(), strict=True)),
            "expected_utility": dict(zip(matrix.alternatives, eu.tolist(), strict=True)),
        },
    )


def dominance(matrix: PayoffMatrix) -> DominanceResult:
    """Strict and weak dominance between every pair of alternatives (see :class:`DominanceResult`)."""
    v = matrix.values
    m = len(matrix.alternatives)
    strict: dict[str, tuple[str, ...]] = {}
    weak: dict[str, tuple[str, ...]] = {}
    for b in range(m):
        s, w = [], []
        for a in range(m):
            if a == b:
                continue
            ge = bool(np.all(v[a] >= v[b]))
            if ge and bool(np.any(v[a] > v[b])):
                w.append(matrix.alternatives[a])
                if bool(np.all(v[a] > v[b])):
                    s.append(matrix.alternatives[a])
        strict[matrix.alternatives[b]] = tuple(s)
        weak[matrix.alternatives[b]] = tuple(w)
    scores = -np.array([len(weak[a]) for a in matrix.alternatives], dtype=float)
    return _result(
        DominanceResult, matrix, "dominance", "Dominance (score = -number of dominators)", scores, {},
        strictly_dominated_by=strict, weakly_dominated_by=weak,
    )


# --- all criteria ----------------------------------------------------------------------------

#: criterion name -> (function, needs probabilities)
CRITERIA: Mapping[str, tuple[Any, bool]] = {
    "expected_value": (expected_value, True),
    "maximin": (maximin, False),
    "maximax": (maximax, False),
    "average": (average, False),
    "hurwicz": (hurwicz, False),
    "minimax_regret": (minimax_regret, False),
    "expected_utility": (expected_utility, True),
    "dominance": (dominance, False),
}
_ALIASES = {"laplace": "average", "savage": "minimax_regret", "regret": "minimax_regret",
            "ev": "expected_value", "cara": "expected_utility", "wald": "maximin"}


def criterion_names() -> tuple[str, ...]:
    """The canonical criterion names, in the order :func:`decide_all` runs them."""
    return tuple(CRITERIA)


def _canonical(name: str) -> str:
    key = name.strip().lower().replace("-", "_").replace(" ", "_")
    key = _ALIASES.get(key, key)
    if key not in CRITERIA:
        raise field_error("criterion", name, f"one of {', '.join(CRITERIA)} (or all)")
    return key


def default_risk_aversion(matrix: PayoffMatrix) -> float:
    """``1 / (max C - min C)``: a risk tolerance equal to the spread of the payoffs (0 if none, or if
    the spread is too small to invert: the payoffs are then equal for every purpose)."""
    spread = float(matrix.values.max() - matrix.values.min())
    a = 1.0 / spread if spread > 0 else 0.0
    return a if math.isfinite(a) else 0.0


def decide(
    matrix: PayoffMatrix,
    criterion: str,
    probabilities=None,
    *,
    alpha: float = 0.5,
    risk_aversion: float | None = None,
) -> CriterionResult:
    """Run one criterion by name (aliases: laplace, savage, wald, ev, cara)."""
    key = _canonical(criterion)
    fn, needs_p = CRITERIA[key]
    if needs_p and probabilities is None:
        raise ConfigError(f"criterion {key}: needs outcome probabilities, one per outcome "
                          f"({', '.join(matrix.outcomes)})")
    if key == "expected_value":
        return fn(matrix, probabilities)
    if key == "expected_utility":
        a = default_risk_aversion(matrix) if risk_aversion is None else risk_aversion
        return fn(matrix, probabilities, a)
    if key == "hurwicz":
        return fn(matrix, alpha)
    return fn(matrix)


@dataclass(frozen=True)
class DecisionReport:
    """All criteria run on one matrix: the matrix, the probabilities (or ``None``), the results
    by criterion name, and the criteria skipped with the reason (e.g. no probabilities)."""

    matrix: PayoffMatrix
    probabilities: tuple[float, ...] | None
    results: Mapping[str, CriterionResult]
    skipped: Mapping[str, str]

    def __getitem__(self, name: str) -> CriterionResult:
        return self.results[_canonical(name)]

    def chosen(self) -> dict[str, tuple[str, ...]]:
        """The alternatives ranked first, by criterion."""
        return {k: r.chosen for k, r in self.results.items()}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (``json.dumps`` works on it; non-finite numbers become ``null``)."""
        return {
            "matrix": self.matrix.to_dict(),
            "probabilities": None
            if self.probabilities is None
            else dict(zip(self.matrix.outcomes, self.probabilities, strict=True)),
            "criteria": {k: r.to_dict() for k, r in self.results.items()},
            "skipped": dict(self.skipped),
        }


def decide_all(
    matrix: PayoffMatrix,
    probabilities=None,
    *,
    alpha: float = 0.5,
    risk_aversion: float | None = None,
    criteria: Sequence[str] | None = None,
) -> DecisionReport:
    """Run every criterion (or the named ones) on a matrix.

    Without probabilities the criteria under risk (expected value, expected utility) are skipped
    and listed in ``skipped``; if they were named explicitly that is an error. ``risk_aversion``
    defaults to :func:`default_risk_aversion` of the matrix and is reported in the result.
    """
    names = list(CRITERIA) if criteria is None else list(dict.fromkeys(_canonical(c) for c in criteria))
    p = None if probabilities is None else validate_probabilities(probabilities, matrix)
    results: dict[str, CriterionResult] = {}
    skipped: dict[str, str] = {}
    for name in names:
        if CRITERIA[name][1] and p is None:
            if criteria is not None:
                raise ConfigError(f"criterion {name}: needs outcome probabilities, one per outcome "
                                  f"({', '.join(matrix.outcomes)})")
            skipped[name] = "needs outcome probabilities"
            continue
        results[name] = decide(matrix, name, p, alpha=alpha, risk_aversion=risk_aversion)
    log.debug("decided %s: %s", matrix.name, {k: r.chosen for k, r in results.items()})
    return DecisionReport(matrix, None if p is None else tuple(float(v) for v in p), results, skipped)
