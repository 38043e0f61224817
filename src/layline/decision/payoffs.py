"""Payoff functions: measures of a race turned into payoffs, higher is better (the seed's DMG payoff,
eq. 6; elapsed time and finish rank negated; the gain over a reference alternative).
"""

from __future__ import annotations

import math

import numpy as np

from layline.decision.matrix import PayoffMatrix
from layline.errors import field_error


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
