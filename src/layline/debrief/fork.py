"""Forks of a race at a decision: its alternatives sailed again from the snapshot, in one kernel call.

DESIGN §12, rule 12. A decision's snapshot (``kernel.state.FleetState`` at the step the sailor was
asked, before the answer) is copied once per (alternative, wind) pair; each copy gets the alternative's
order at that step and is sailed by the automatic crew (the navigator's compiled rules) to the horizon.
Boats that do not interact (no ``[interaction]``) do not change each other's race, so only the
decider's boat is forked: a fork is one row. Boats that interact are forked as the whole fleet, each
fork its own group of the lockstep kernel (boats meet within their fork only). All forks of a decision
go into one ``race.Runner`` over a wind bank of the known wind and the futures
(``wind.future.future_wind``): one kernel call sails them all.

An order is one of the prompt answers (``debrief.kinds``): "tack", ("delay", s), "ignore", "rule". At a
prompt it is the answer to the pending decision (``Runner.answer``). For an order the sailor gave
unasked (no decision pending), "tack" tacks now (gybes on a run), "layline" is the sailor's layline
call again (the tack now, then the navigator lays and rounds the mark without a tack of its own choice:
``race.Runner.command``), ("delay", s) schedules the tack, "ignore" and "rule" leave the navigator to
it. A boat the sailor was steering by hand is handed back to its navigator at the fork, so every
alternative is "this order, then the automatic crew" (after a layline call's rounding too). The crew
keeps to the order as the live race does (``play.live``): after "ignore" a decision of the same kind
is held for ``snooze_s``, after ("delay", s) until the delayed tack; every other decision is the
compiled rule's (the decider's rows keep asking Python, the others do not).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from layline.course import target_point
from layline.crew.navstate import LEG_RUN, NS_MANUAL, NS_SCHEDULED
from layline.crew.observation import O_LEG_KIND, O_T
from layline.crew.strategy import P_POLICY
from layline.events import DEC_NONE
from layline.kernel.encounters import REL_OTHER
from layline.kernel.state import FLEET_WIDE, FleetState
from layline.race import RaceOutput, Runner
from layline.wind import build_bank
from layline.yacht import dynamics as dyn

__all__ = ["Forks", "sail_forks", "dmg_toward_mark"]


@dataclass
class Forks:
    """Sailed forks: ``out`` (one kernel call's output), ``row[a][k]`` the decider's row in ``out`` for
    alternative a in wind k (0 the known wind), and the span sailed."""

    out: RaceOutput
    row: list[list[int]]
    t0: float
    t_end: float

    def position(self, a: int, k: int) -> tuple[float, float]:
        """Where the decider's boat is at the horizon (or where it stopped, finished, before it)."""
        y = self.out.final_state[self.row[a][k]]
        return float(y[dyn.IX]), float(y[dyn.IY])

    def track(self, a: int, k: int = 0, every_s: float = 5.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, x, y) of the decider's boat from the fork to the horizon (records every ``every_s``)."""
        i = self.row[a][k]
        t = self.out.time
        tr = self.out.traj[i]
        sel = (t >= self.t0 - 1e-9) & (t <= self.t_end + 1e-9) & np.isfinite(tr[dyn.IX])
        idx = np.flatnonzero(sel)
        if idx.size > 2 and t.size > 1:
            step = max(1, int(round(every_s / max(t[1] - t[0], 1e-9))))
            keep = np.unique(np.concatenate([idx[::step], idx[-1:]]))
        else:
            keep = idx
        x, y = tr[dyn.IX, keep], tr[dyn.IY, keep]
        if keep.size == 0 or t[keep[-1]] < self.t_end - 1e-9:  # stopped early: end where it stopped
            fx, fy = self.position(a, k)
            return np.append(t[keep], min(self.out.end_time[i], self.t_end)), np.append(x, fx), np.append(y, fy)
        return t[keep], x, y


def _rows(state: FleetState, rows: list[int], n_rec: int, record: bool, fleet: int) -> FleetState:
    """A state of the given rows (repeated as listed, ``fleet`` rows per fork); records cut to ``n_rec``
    slots (NaN without records). The racing rules' pair table names the other boat by its row: shifted to
    the fork's rows. The incident log starts empty in each fork (its incidents are the race's history)."""
    out = {}
    for name, a in state.arrays().items():
        if name == "traj":
            out[name] = a[rows, :, :n_rec].copy() if record else np.full((len(rows), a.shape[1], 1), np.nan)
        elif name in FLEET_WIDE or (a.ndim and a.shape[0] == 0):  # (the interaction's arrays when boats
            out[name] = a.copy()                                    # sail alone are empty)
        else:
            out[name] = np.ascontiguousarray(a[rows])
    if out["REL"].shape[0]:
        other = out["REL"][:, :, REL_OTHER]
        shift = (np.arange(len(rows)) // fleet * fleet)[:, None]
        out["REL"][:, :, REL_OTHER] = np.where(other >= 0.0, other + shift, other)
    if out["INC_N"].size:
        out["INC_N"][:] = 0
    return FleetState(**out)


def _unasked(runner: Runner, i: int, order) -> None:
    """An alternative to an order the sailor gave unasked, applied to row i at its step."""
    ns = runner.state.NS[i]
    obs = runner.state.OBS[i]
    if order in ("tack", "gybe"):
        runner.command(i, "gybe" if obs[O_LEG_KIND] == LEG_RUN else "tack")
    elif order == "layline":  # the tack (gybe) now, then the navigator to the mark without a tack of its own
        runner.command(i, "layline")
    elif isinstance(order, tuple) and order[0] == "delay":
        ns[NS_SCHEDULED] = obs[O_T] + float(order[1])


def _keeps_to(order, kind: str | None, t0: float, snooze_s: float):
    """The crew's answer after ``order`` at a decision of ``kind`` at t0: the order's hold kept (see the
    module docstring), else the compiled rule."""
    until = -math.inf
    if order == "ignore":
        until = t0 + snooze_s
    elif isinstance(order, tuple):
        until = t0 + float(order[1])

    def answer(k: str, t: float):
        return "ignore" if k == kind and t < until else "rule"

    return answer


def sail_forks(race, snapshot: FleetState, b: int, orders: list, winds: list, t_end: float,
               record: bool = True, parallel: bool | None = None, kind: str | None = None,
               snooze_s: float = 30.0) -> Forks:
    """Sail boat b's alternatives ``orders`` from ``snapshot`` in each of ``winds`` (built ``WindField``s;
    the first is usually the race's own) up to ``t_end`` [s], in one ``Runner``.

    ``race``: the built race (``scenario.Race``) the snapshot was taken in. ``record``: keep the records
    (the tracks of the forks; memory grows with the race time, so sail many futures without). ``kind``:
    the decision's kind (None for an order given unasked), ``snooze_s``: how long a held kind stays held.
    """
    boats = race.boats
    nb = len(boats)
    inter = race.interaction
    rows = list(range(nb)) if inter.on else [b]
    me = rows.index(b)
    na, nk = len(orders), len(winds)
    entries, src = [], []
    row = [[0] * nk for _ in range(na)]
    for k in range(nk):
        for a in range(na):
            f = k * na + a
            row[a][k] = len(entries) + me
            for r in rows:
                nav = boats[r].nav.copy()
                nav[P_POLICY] = 1.0 if r == b else 0.0  # the decider's crew keeps to the order, then the rule
                entries.append(dataclasses.replace(boats[r], wind_index=k, run=f, nav=nav, policy=None))
                src.append(r)
    t0 = float(snapshot.STEP[b]) * race.dt
    duration = min(float(t_end), race.duration)
    runner = Runner(entries, build_bank(winds), race.course.model, race.dt, duration, race.record_every,
                    helm_every=race.helm_every, trim_every=race.trim_every, record=record, parallel=parallel,
                    interaction=inter)
    runner.state = _rows(snapshot, src, runner.n_rec, record, len(rows))
    prompted = snapshot.PENDING[b] != DEC_NONE
    manual = snapshot.NS[b, NS_MANUAL] > 0.0
    after = {}
    for a, order in enumerate(orders):
        for k in range(nk):
            i = row[a][k]
            after[i] = _keeps_to(order, kind if prompted else None, t0, snooze_s)
            if prompted:
                runner.answer(i, order)
            else:
                if manual:
                    runner.command(i, "auto")
                _unasked(runner, i, order)
    while True:
        runner.advance(runner.n_steps + 1)
        if not runner.pending():
            break
        for i in runner.pending():
            k_name, obs = runner.decision(i)
            runner.answer(i, after[i](k_name, obs["t"]))
    return Forks(runner.output(), row, t0, duration)


def dmg_toward_mark(race, snapshot: FleetState, b: int, x1: float, y1: float) -> float:
    """Distance made good [m] from boat b's position in the snapshot to (x1, y1), toward the point of its
    next waypoint it aimed at from there (the seed's DMG toward the mark, as the case study measures it)."""
    cm = race.course.model
    x0, y0 = float(snapshot.Y[b, dyn.IX]), float(snapshot.Y[b, dyn.IY])
    j = int(min(max(int(snapshot.TG[b]), 0), cm.kind.shape[0] - 1))
    px, py = target_point(cm, j, x0, y0)
    dist = math.hypot(px - x0, py - y0)
    if dist <= 0.0:
        return 0.0
    ux, uy = (px - x0) / dist, (py - y0) / dist
    return (x1 - x0) * ux + (y1 - y0) * uy
