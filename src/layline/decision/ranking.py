"""The result of a criterion: every alternative's score, its competition rank and the ties
(``CriterionResult``, with ``RegretResult`` and ``DominanceResult``).

Ties are decided deterministically: scores equal within ``TIE_RTOL`` (relative to the largest payoff
magnitude) share a rank ("1, 2, 2, 4") and keep the order of the matrix inside the ranking.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from layline.decision.matrix import PayoffMatrix


TIE_RTOL = 1e-12  # scores within TIE_RTOL * max(1, max |C|) are tied


@dataclass(frozen=True, kw_only=True)
class CriterionResult:
    """The outcome of one criterion: every alternative's score (higher is better) and its rank.

    ``alternatives`` and ``scores`` are in matrix order; ``ranking`` lists the alternatives best
    first; ``ranks`` is the competition rank (1 = best, tied alternatives share a rank) of each
    alternative in matrix order; ``ties`` lists the groups of alternatives with equal scores;
    ``chosen`` is every alternative of rank 1 (more than one on a tie for first place).
    """

    criterion: str
    title: str
    alternatives: tuple[str, ...]
    scores: tuple[float, ...]
    ranks: tuple[int, ...]
    ranking: tuple[str, ...]
    ties: tuple[tuple[str, ...], ...]
    params: Mapping[str, Any] = field(default_factory=dict)
    score_stderr: tuple[float, ...] | None = None

    @property
    def chosen(self) -> tuple[str, ...]:
        """All alternatives ranked first."""
        return tuple(a for a in self.ranking if self.rank_of(a) == 1)

    @property
    def winner(self) -> str:
        """The first alternative of the ranking (ties broken by matrix order; see ``chosen``)."""
        return self.ranking[0]

    def score_of(self, alternative: str) -> float:
        """The score of one alternative."""
        return self.scores[self.alternatives.index(alternative)]

    def rank_of(self, alternative: str) -> int:
        """The competition rank of one alternative (1 = best)."""
        return self.ranks[self.alternatives.index(alternative)]

    def _entry(self, a: str) -> dict[str, Any]:
        e = {"alternative": a, "rank": self.rank_of(a), "score": _num(self.score_of(a))}
        if self.score_stderr is not None:
            e["stderr"] = _num(self.score_stderr[self.alternatives.index(a)])
        return e

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: ranking best first with scores and ranks, ties, parameters."""
        return {
            "criterion": self.criterion,
            "title": self.title,
            "params": _jsonable(dict(self.params)),
            "chosen": list(self.chosen),
            "ranking": [self._entry(a) for a in self.ranking],
            "ties": [list(t) for t in self.ties],
        }


@dataclass(frozen=True, kw_only=True)
class RegretResult(CriterionResult):
    """Minimax regret (Savage): the regret table, and the maximum regret of each alternative."""

    outcomes: tuple[str, ...]
    regrets: np.ndarray  # (alternatives, outcomes): max_k C_kj - C_ij >= 0
    max_regret: tuple[float, ...]  # per alternative, matrix order; score = -max_regret

    def to_dict(self) -> dict[str, Any]:
        d = super().to_dict()
        d["outcomes"] = list(self.outcomes)
        d["regrets"] = {a: [float(v) for v in self.regrets[i]] for i, a in enumerate(self.alternatives)}
        d["max_regret"] = {a: float(v) for a, v in zip(self.alternatives, self.max_regret, strict=True)}
        return d


@dataclass(frozen=True, kw_only=True)
class DominanceResult(CriterionResult):
    """Dominance between alternatives (no probabilities needed).

    ``A`` strictly dominates ``B`` when ``C[A, j] > C[B, j]`` under every outcome ``j``; weakly
    when ``C[A, j] >= C[B, j]`` under every outcome and ``>`` under at least one. Equal rows do not
    dominate each other. ``strictly_dominated_by[B]`` / ``weakly_dominated_by[B]`` list the
    dominators of ``B`` in matrix order (empty when none); ``undominated`` is the admissible set
    (alternatives nobody weakly dominates). The score is minus the number of weak dominators.
    """

    strictly_dominated_by: Mapping[str, tuple[str, ...]]
    weakly_dominated_by: Mapping[str, tuple[str, ...]]

    @property
    def undominated(self) -> tuple[str, ...]:
        """Alternatives that no other alternative weakly dominates, in matrix order."""
        return tuple(a for a in self.alternatives if not self.weakly_dominated_by[a])

    @property
    def strictly_dominated(self) -> tuple[str, ...]:
        """Alternatives that some other alternative strictly dominates, in matrix order."""
        return tuple(a for a in self.alternatives if self.strictly_dominated_by[a])

    @property
    def weakly_dominated(self) -> tuple[str, ...]:
        """Alternatives that some other alternative weakly dominates, in matrix order."""
        return tuple(a for a in self.alternatives if self.weakly_dominated_by[a])

    def to_dict(self) -> dict[str, Any]:
        d = super().to_dict()
        d["undominated"] = list(self.undominated)
        d["strictly_dominated_by"] = {a: list(v) for a, v in self.strictly_dominated_by.items() if v}
        d["weakly_dominated_by"] = {a: list(v) for a, v in self.weakly_dominated_by.items() if v}
        return d


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple | np.ndarray):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, float | np.floating):
        return _num(float(obj))
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def _rank(matrix: PayoffMatrix, scores: np.ndarray) -> tuple[tuple[int, ...], tuple[str, ...], tuple]:
    """Competition ranks, ranking (best first, ties in matrix order) and tie groups."""
    scale = max(1.0, float(np.max(np.abs(matrix.values))), float(np.max(np.abs(scores))))
    tol = TIE_RTOL * scale
    order = sorted(range(len(scores)), key=lambda i: -scores[i])  # stable: ties keep matrix order
    groups: list[list[int]] = []
    for i in order:
        if groups and scores[groups[-1][0]] - scores[i] <= tol:
            groups[-1].append(i)
        else:
            groups.append([i])
    ranks = [0] * len(scores)
    ranking: list[str] = []
    ties = []
    position = 1
    for g in groups:
        g.sort()  # matrix order inside a tie
        for i in g:
            ranks[i] = position
            ranking.append(matrix.alternatives[i])
        if len(g) > 1:
            ties.append(tuple(matrix.alternatives[i] for i in g))
        position += len(g)
    return tuple(ranks), tuple(ranking), tuple(ties)


def _result(cls, matrix: PayoffMatrix, criterion: str, title: str, scores: np.ndarray, params, **extra):
    scores = np.asarray(scores, dtype=float) + 0.0  # -0.0 -> 0.0
    ranks, ranking, ties = _rank(matrix, scores)
    return cls(
        criterion=criterion,
        title=title,
        alternatives=matrix.alternatives,
        scores=tuple(float(s) for s in scores),
        ranks=ranks,
        ranking=ranking,
        ties=ties,
        params=params,
        **extra,
    )
