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
"""

from __future__ import annotations

import csv
import io
import logging
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from layline.errors import ConfigError, field_error, short_repr
from layline.files import atomic

log = logging.getLogger(__name__)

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

PROBABILITY_SUM_TOL = 1e-9  # |sum(P) - 1| allowed
TIE_RTOL = 1e-12  # scores within TIE_RTOL * max(1, max |C|) are tied
PAYOFF_MAX = 1e12  # the largest |payoff| or standard error read from a file
MAX_CELLS = 10_000  # rows, and cells in a row, of a payoff matrix file
_SE_PREFIX = "se("
_SE_SUFFIX = ")"


# --- the matrix ------------------------------------------------------------------------------


def _check_labels(labels: Sequence[object], what: str, where: str) -> tuple[str, ...]:
    out = []
    seen: dict[str, int] = {}
    for k, lab in enumerate(labels):
        if not isinstance(lab, str):
            raise field_error(f"{what}[{k}]", lab, "a text label", where)
        name = lab.strip()
        if not name:
            raise field_error(f"{what}[{k}]", lab, "a non-empty label", where)
        if name in seen:
            raise field_error(
                f"{what}[{k}]", name, f"a unique label (already used at position {seen[name]})", where
            )
        seen[name] = k
        out.append(name)
    if not out:
        raise field_error(what, list(labels), "at least one label", where)
    return tuple(out)


def _as_finite_array(values: object, name: str, shape: tuple[int, int], where: str) -> np.ndarray:
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise field_error(name, values, "a table of numbers", where) from None
    if arr.shape != shape:
        raise field_error(
            f"{name} shape", arr.shape, f"{shape} (alternatives x outcomes)", where
        )
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        i, j = (int(v) for v in bad[0])
        raise field_error(f"{name}[{i}, {j}]", float(arr[i, j]), "a finite number", where)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class PayoffMatrix:
    """Payoffs of alternatives (rows) under outcomes (columns); higher is better.

    Parameters
    ----------
    alternatives : labels of the rows (the choices of the decider), unique.
    outcomes : labels of the columns (states of the weather, replicates, ...), unique.
    values : payoffs ``C[i, j]``, shape ``(len(alternatives), len(outcomes))``, finite.
    stderr : optional Monte-Carlo standard errors of the same shape, finite and non-negative.
    name : optional title (e.g. the factor combination).
    """

    alternatives: tuple[str, ...]
    outcomes: tuple[str, ...]
    values: np.ndarray
    stderr: np.ndarray | None = None
    name: str = ""

    def __post_init__(self) -> None:
        where = self.name or "payoff matrix"
        alts = _check_labels(list(self.alternatives), "alternatives", where)
        outs = _check_labels(list(self.outcomes), "outcomes", where)
        shape = (len(alts), len(outs))
        vals = _as_finite_array(self.values, "payoff", shape, where)
        se = None
        if self.stderr is not None:
            se = _as_finite_array(self.stderr, "stderr", shape, where)
            neg = np.argwhere(se < 0)
            if neg.size:
                i, j = (int(v) for v in neg[0])
                raise field_error(f"stderr[{i}, {j}]", float(se[i, j]), "a non-negative number", where)
        object.__setattr__(self, "alternatives", alts)
        object.__setattr__(self, "outcomes", outs)
        object.__setattr__(self, "values", vals)
        object.__setattr__(self, "stderr", se)

    # construction -----------------------------------------------------------------------------

    @classmethod
    def from_rows(
        cls,
        outcomes: Sequence[str],
        rows: Mapping[str, Sequence[float]] | Iterable[tuple[str, Sequence[float]]],
        stderr: Mapping[str, Sequence[float]] | Iterable[tuple[str, Sequence[float]]] | None = None,
        name: str = "",
    ) -> PayoffMatrix:
        """Build from ``{alternative: [payoff per outcome]}`` (or ``(alternative, row)`` pairs).

        ``stderr``, if given, has the same alternatives in any order and rows of the same length.
        """
        where = name or "payoff rows"
        pairs = list(rows.items()) if isinstance(rows, Mapping) else [tuple(r) for r in rows]
        alts = [p[0] for p in pairs]
        n = len(outcomes)
        vals = []
        for alt, row in pairs:
            row = list(row)
            if len(row) != n:
                raise field_error(f"row {alt!r}", row, f"{n} payoffs, one per outcome", where)
            vals.append(row)
        se_arr = None
        if stderr is not None:
            se_pairs = dict(stderr.items() if isinstance(stderr, Mapping) else stderr)
            if set(se_pairs) != set(alts):
                raise field_error("stderr alternatives", sorted(se_pairs), f"the same as {alts}", where)
            se_arr = [list(se_pairs[a]) for a in alts]
            for a, row in zip(alts, se_arr, strict=True):
                if len(row) != n:
                    raise field_error(f"stderr row {a!r}", row, f"{n} numbers, one per outcome", where)
        return cls(tuple(alts), tuple(outcomes), np.array(vals, dtype=float) if vals else np.zeros((0, n)),
                   None if se_arr is None else np.array(se_arr, dtype=float), name)

    @classmethod
    def from_csv(cls, path: str | Path, name: str | None = None) -> PayoffMatrix:
        """Read a CSV payoff table.

        The first row holds the outcome names (its first cell labels the alternatives column and
        is ignored); every other row is an alternative name followed by one payoff per outcome.
        Optional standard-error columns are headed ``se(OUTCOME)``, one for every outcome, after
        the payoff columns. The delimiter is ``,``, ``;`` or TAB (sniffed). Blank lines and lines
        starting with ``#`` are skipped. Any defect is a ``ConfigError`` naming the file, the row
        and column (1-based, as a spreadsheet shows them) and the offending value.
        """
        from layline.inputs import read_text

        p = Path(path)
        if not p.exists():
            raise ConfigError(f"{p}: payoff matrix file not found")
        text = read_text(p, "payoff matrix")
        return cls._from_text(text, str(p), name if name is not None else p.stem)

    @classmethod
    def _from_text(cls, text: str, where: str, name: str) -> PayoffMatrix:
        lines = [(k + 1, ln) for k, ln in enumerate(text.splitlines())]
        lines = [(k, ln) for k, ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
        if not lines:
            raise ConfigError(f"{where}: empty payoff matrix: expected a header row of outcome names")
        try:
            delim = csv.Sniffer().sniff(lines[0][1], delimiters=",;\t").delimiter
        except csv.Error:
            delim = ","
        records = []
        for lineno, ln in lines:
            try:
                cells = next(csv.reader(io.StringIO(ln), delimiter=delim))
            except csv.Error as exc:
                if "field larger than field limit" in str(exc):
                    raise ConfigError(f"{where}: row {lineno}: a cell of more than {csv.field_size_limit()} "
                                      "characters: expected a name of at most 120 characters or a number") from None
                raise ConfigError(f"{where}: row {lineno}: not a CSV row ({exc})") from None
            records.append((lineno, [c.strip() for c in cells]))
        from layline.inputs import Text

        if len(records) > MAX_CELLS:
            raise ConfigError(f"{where}: {len(records)} rows: expected at most {MAX_CELLS}")
        name_rule = Text(min_chars=1)  # names are printable single lines of at most 120 characters
        for k, (lineno, cells) in enumerate(records):
            if len(cells) > MAX_CELLS:
                raise ConfigError(f"{where}: row {lineno}: {len(cells)} cells: expected at most {MAX_CELLS}")
            names, first = (cells[1:], 2) if k == 0 else (cells[:1], 1)
            for c, cell in enumerate(names, start=first):
                why = name_rule.problem(cell) if cell else None
                if why is not None:
                    raise ConfigError(f"{where}: row {lineno}, column {c}: name {short_repr(cell)}: expected {why}")
        head_line, header = records[0]
        labels = header[1:]
        if not labels:
            raise ConfigError(f"{where}: row {head_line}: header has no outcome names after the first cell")
        n_se = sum(1 for lab in labels if lab.lower().startswith(_SE_PREFIX) and lab.endswith(_SE_SUFFIX))
        outcomes = labels[: len(labels) - n_se]
        se_labels = labels[len(labels) - n_se:]
        for k, lab in enumerate(outcomes):
            if not lab:
                raise ConfigError(f"{where}: row {head_line}, column {k + 2}: empty outcome name")
            if lab.lower().startswith(_SE_PREFIX) and lab.endswith(_SE_SUFFIX):
                raise ConfigError(
                    f"{where}: row {head_line}, column {k + 2}: {lab!r}: standard-error columns "
                    "must come after all payoff columns"
                )
            if lab in outcomes[:k]:
                raise ConfigError(
                    f"{where}: row {head_line}, column {k + 2}: duplicate outcome name {lab!r}"
                )
        if n_se:
            expected = [f"se({o})" for o in outcomes]
            got = [lab[len(_SE_PREFIX):-len(_SE_SUFFIX)].strip() for lab in se_labels]
            if got != list(outcomes):
                raise ConfigError(
                    f"{where}: row {head_line}: standard-error columns {se_labels}: expected "
                    f"{expected}, one per outcome in the same order"
                )
        width = 1 + len(labels)
        alts: list[str] = []
        vals: list[list[float]] = []
        ses: list[list[float]] = []
        for lineno, cells in records[1:]:
            if len(cells) != width:
                raise ConfigError(
                    f"{where}: row {lineno}: {len(cells)} cells: expected {width} "
                    f"(alternative name + {len(outcomes)} payoffs"
                    + (f" + {n_se} standard errors" if n_se else "")
                    + ")"
                )
            alt = cells[0]
            if not alt:
                raise ConfigError(f"{where}: row {lineno}, column 1: empty alternative name")
            if alt in alts:
                raise ConfigError(
                    f"{where}: row {lineno}, column 1: duplicate alternative name {alt!r}"
                )
            nums = []
            for c, cell in enumerate(cells[1:], start=2):
                head = labels[c - 2]
                what = "standard error" if c - 2 >= len(outcomes) else "payoff"
                try:
                    v = float(cell)
                except ValueError:
                    raise ConfigError(
                        f"{where}: row {lineno}, column {c} ({head!r}): {what} = {cell!r}: "
                        "expected a number"
                    ) from None
                if not (math.isfinite(v) and abs(v) <= PAYOFF_MAX):
                    raise ConfigError(
                        f"{where}: row {lineno}, column {c} ({head!r}): {what} = {cell!r}: "
                        f"expected a finite number within +-{PAYOFF_MAX:g}"
                    )
                if what == "standard error" and v < 0:
                    raise ConfigError(
                        f"{where}: row {lineno}, column {c} ({head!r}): {what} = {cell!r}: "
                        "expected a non-negative number"
                    )
                nums.append(v)
            alts.append(alt)
            vals.append(nums[: len(outcomes)])
            ses.append(nums[len(outcomes):])
        if not alts:
            raise ConfigError(f"{where}: no alternatives: expected rows 'name, payoff, ...' after the header")
        return cls(
            tuple(alts),
            tuple(outcomes),
            np.array(vals, dtype=float),
            np.array(ses, dtype=float) if n_se else None,
            name,
        )

    @classmethod
    def from_replicates(
        cls,
        alternatives: Sequence[str],
        outcomes: Sequence[str],
        samples: np.ndarray | Sequence,
        name: str = "",
    ) -> PayoffMatrix:
        """Mean payoffs and their Monte-Carlo standard errors from replicates.

        ``samples`` has shape ``(alternatives, outcomes, replicates)``. The payoff is the mean
        over replicates and the standard error ``std(ddof=1) / sqrt(replicates)``; with a single
        replicate there is no standard error (``stderr`` is ``None``).
        """
        where = name or "payoff replicates"
        try:
            x = np.asarray(samples, dtype=float)
        except (TypeError, ValueError):
            raise field_error("samples", samples, "an array of payoffs", where) from None
        shape = (len(alternatives), len(outcomes))
        if x.ndim != 3 or x.shape[:2] != shape or x.shape[2] < 1:
            raise field_error(
                "samples shape", x.shape, f"{shape + ('replicates',)} with at least one replicate", where
            )
        if not np.all(np.isfinite(x)):
            raise field_error("samples", "non-finite values", "finite payoffs in every replicate", where)
        r = x.shape[2]
        se = x.std(axis=2, ddof=1) / math.sqrt(r) if r > 1 else None
        return cls(tuple(alternatives), tuple(outcomes), x.mean(axis=2), se, name)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str = "payoff matrix") -> PayoffMatrix:
        """The inverse of :meth:`to_dict` (e.g. a matrix read back from JSON)."""
        try:
            outcomes = list(data["outcomes"])
            alternatives = list(data["alternatives"])
            payoff = data["payoff"]
            stderr = data.get("stderr")
            rows = [payoff[a] for a in alternatives]
            se = None if stderr is None else [stderr[a] for a in alternatives]
        except (KeyError, TypeError) as exc:
            expected = "keys alternatives, outcomes, payoff (rows by alternative)"
            raise field_error("payoff matrix", f"missing {exc}", expected, where) from None
        for a, row in zip(alternatives, rows, strict=True):
            if not isinstance(row, Sequence) or len(row) != len(outcomes):
                n = len(outcomes)
                raise field_error(f"payoff row {a!r}", row, f"{n} payoffs, one per outcome", where)
        return cls(tuple(alternatives), tuple(outcomes), np.array(rows, dtype=float),
                   None if se is None else np.array(se, dtype=float), str(data.get("name", "") or ""))

    def to_csv(self, path: str | Path, label: str = "alternative") -> Path:
        """Write the matrix as CSV (readable by :meth:`from_csv`); creates parent directories."""
        p = Path(path)
        header = [label, *self.outcomes]
        if self.stderr is not None:
            header += [f"se({o})" for o in self.outcomes]
        with atomic(p, "the payoff matrix") as tmp, tmp.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            for i, alt in enumerate(self.alternatives):
                row = [alt, *(repr(float(v)) for v in self.values[i])]
                if self.stderr is not None:
                    row += [repr(float(v)) for v in self.stderr[i]]
                w.writerow(row)
        return p

    # access -----------------------------------------------------------------------------------

    @property
    def shape(self) -> tuple[int, int]:
        """``(number of alternatives, number of outcomes)``."""
        return self.values.shape  # type: ignore[return-value]

    def row(self, alternative: str) -> np.ndarray:
        """The payoffs of one alternative under every outcome."""
        return self.values[self._index(self.alternatives, alternative, "alternative")]

    def column(self, outcome: str) -> np.ndarray:
        """The payoffs of every alternative under one outcome."""
        return self.values[:, self._index(self.outcomes, outcome, "outcome")]

    def value(self, alternative: str, outcome: str) -> float:
        """One payoff ``C[alternative, outcome]``."""
        return float(self.row(alternative)[self._index(self.outcomes, outcome, "outcome")])

    def reorder(self, alternatives: Sequence[str]) -> PayoffMatrix:
        """The same matrix with its rows in the given order (a permutation of the alternatives)."""
        if sorted(alternatives) != sorted(self.alternatives):
            raise field_error(
                "alternatives", list(alternatives), f"a permutation of {list(self.alternatives)}"
            )
        idx = [self.alternatives.index(a) for a in alternatives]
        se = None if self.stderr is None else self.stderr[idx]
        return PayoffMatrix(tuple(alternatives), self.outcomes, self.values[idx], se, self.name)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: names, rows of payoffs by alternative, standard errors or ``None``."""
        return {
            "name": self.name,
            "alternatives": list(self.alternatives),
            "outcomes": list(self.outcomes),
            "payoff": {a: [float(v) for v in self.values[i]] for i, a in enumerate(self.alternatives)},
            "stderr": None
            if self.stderr is None
            else {a: [float(v) for v in self.stderr[i]] for i, a in enumerate(self.alternatives)},
        }

    @staticmethod
    def _index(labels: tuple[str, ...], label: str, what: str) -> int:
        try:
            return labels.index(label)
        except ValueError:
            raise field_error(what, label, f"one of {list(labels)}") from None


# --- results ---------------------------------------------------------------------------------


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


# --- payoff functions ------------------------------------------------------------------------


def reference_dmg(u0: float, duration: float = 600.0) -> float:
    """The seed's ``DMG*`` [m]: the distance sailed at the initial surge speed ``u0`` [m/s] in
    ``duration`` [s] (10 minutes in §6.1)."""
    if not (math.isfinite(u0) and u0 > 0):
        raise field_error("u0", u0, "a positive initial surge speed [m/s]")
    if not (math.isfinite(duration) and duration > 0):
        raise field_error("duration", duration, "a positive duration [s]")
    return float(u0) * float(duration)


def payoff_dmg(dmg, dmg_ref: float):
    """The seed's eq. (6): ``C = (1 - (DMG* - DMG) / DMG*) * 100`` (= ``100 DMG / DMG*``).

    ``dmg`` [m] is the distance made good toward the mark (scalar or array), ``dmg_ref`` [m] is
    ``DMG* > 0``. 100 means "as far as DMG*"; the value is not clipped (a boat that loses ground
    scores below 0).
    """
    if not (math.isfinite(dmg_ref) and dmg_ref > 0):
        raise field_error("dmg_ref", dmg_ref, "a positive reference distance DMG* [m]")
    d = np.asarray(dmg, dtype=float)
    if not np.all(np.isfinite(d)):
        raise field_error("dmg", dmg, "finite distances made good [m]")
    c = (1.0 - (dmg_ref - d) / dmg_ref) * 100.0
    return float(c) if c.ndim == 0 else c


def payoff_elapsed_time(elapsed, reference: float = 0.0, dnf_elapsed: float | None = None):
    """Elapsed time [s] as a payoff: ``reference - elapsed`` (lower time is better, so negated).

    With ``reference`` = 0 the payoff is ``-elapsed``; with a reference time it is the seconds
    gained on it. A non-finite time (did not finish) is an error unless ``dnf_elapsed`` [s]
    says what time to charge instead.
    """
    t = np.array(elapsed, dtype=float)
    bad = ~np.isfinite(t)
    if np.any(bad):
        if dnf_elapsed is None or not math.isfinite(dnf_elapsed):
            raise field_error("elapsed", elapsed, "finite elapsed times [s] (or give dnf_elapsed)")
        t[bad] = dnf_elapsed
    if np.any(t < 0):
        raise field_error("elapsed", elapsed, "non-negative elapsed times [s]")
    c = float(reference) - t
    return float(c) if c.ndim == 0 else c


def finish_ranks(elapsed) -> np.ndarray:
    """Finishing places 1..n of a fleet from elapsed times [s]; equal times share a place
    ("1, 2, 2, 4") and a non-finite time (did not finish) places after every finisher."""
    t = np.asarray(elapsed, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise field_error("elapsed", elapsed, "a 1-D list of elapsed times [s], one per boat")
    key = np.where(np.isfinite(t), t, np.inf)
    return np.array([1 + int(np.sum(key < k)) for k in key], dtype=int)


def payoff_finish_rank(rank):
    """Finishing place as a payoff: ``-rank`` (the low-point score of RRS Appendix A, negated)."""
    r = np.asarray(rank, dtype=float)
    if not np.all(np.isfinite(r)) or np.any(r < 1) or np.any(r != np.round(r)):
        raise field_error("rank", rank, "finishing places 1, 2, 3, ...")
    c = -r
    return float(c) if c.ndim == 0 else c


def gain_over_reference(matrix: PayoffMatrix, reference: str) -> PayoffMatrix:
    """Payoffs relative to a reference alternative: ``C[i, j] - C[reference, j]``.

    The reference's row becomes 0. Standard errors are dropped: with common random numbers the
    alternatives' errors are correlated, so the error of a difference needs the replicates.
    """
    ref = matrix.row(reference)
    return PayoffMatrix(
        matrix.alternatives, matrix.outcomes, matrix.values - ref[None, :], None,
        f"{matrix.name} gain over {reference}".strip(),
    )
