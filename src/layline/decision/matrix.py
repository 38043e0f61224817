"""The payoff matrix: alternatives x outcomes, with optional standard errors, its checks and its CSV,
replicate and dict forms.

Seed §4.3, Table 1: ``C[i, j]`` is the payoff when alternative ``A_i`` is chosen and outcome ``S_j``
happens (higher is better). A matrix file is the CSV ``layline decide`` reads: a header of outcome
names (and ``se(outcome)`` columns of standard errors), one row per alternative.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from layline.errors import ConfigError, field_error, short_repr
from layline.files import atomic

PAYOFF_MAX = 1e12  # the largest |payoff| or standard error read from a file
MAX_CELLS = 10_000  # rows, and cells in a row, of a payoff matrix file
_SE_PREFIX = "se("
_SE_SUFFIX = ")"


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
