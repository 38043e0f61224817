"""The fleet loops of the race kernel: every racing boat of a fleet advanced over a span of steps.

DESIGN §2–3. With no interaction between boats each boat is sailed over its span on its own
(``advance_boat``: crew ticks between steps, RK4, failures, course events), so a fleet runs its boats in
parallel blocks (``advance_fleet``) or one after another (``advance_serial``); the results are the same
bit for bit. A boat stops early when it finishes, fails, runs out of time or meets a decision its Python
policy must answer (DESIGN rule 9): the driver (``layline.race``) answers and calls the loop again.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from layline.events import (
    DEC_NONE,
    ST_RACING,
)
from layline.kernel.atomic import fetch_add, own_boats, try_boat
from layline.kernel.boat import N_FORCE_CMDS, advance_boat
from layline.yacht import dynamics as dyn


@njit(cache=True, error_model="numpy")
def new_work(Y, C, OBS, REC, HS, TS, NS, navp):
    """A boat's working arrays for ``advance_boat``, made once per thread block and used for boat after boat
    (made per boat and per span they cost a dozen allocations each time: in a lockstep race, whose spans are
    a few steps long, a third of the time of a step)."""
    return (np.empty(Y.shape[1]), np.empty(C.shape[1]), np.empty(OBS.shape[1]), np.empty(REC.shape[1]),
            np.empty(HS.shape[1]), np.empty(TS.shape[1]), np.empty(NS.shape[1]), np.empty(navp.shape[1]),
            np.zeros((5, dyn.NSTATE)), np.zeros(6), np.zeros(N_FORCE_CMDS))


@njit(cache=True, parallel=True, error_model="numpy")
def advance_fleet(Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models_t, model_idx, banks_t, wind_idx,
                  courses_t, TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, dt, step_end, n_steps, helm_every,
                  trim_every, record_every, traj, ev_t, ev_kind, ev_val, ev_n):
    """Advance every racing boat from its own step ``STEP[b]`` up to ``step_end`` (DESIGN §3.4–3.8).

    A boat stops early when it finishes, fails, runs out of time (step ``n_steps``) or meets a decision
    its Python policy must answer (``PENDING[b]`` = the decision code; when it resumes, the navigator
    is skipped at that step because the driver has applied the order). Boats run in parallel: thread
    block j sails boats j, j + n, j + 2n, ... (n = ``len(models_t)``), then any boat the other blocks have not
    taken yet (``atomic.try_boat``: a block whose boats finish early does not wait for the others), with its
    own copies of the yachts,
    the wind bank and the course (``models_t[j]``, ``banks_t[j]``, ``courses_t[j]``): read-only arrays
    shared by the threads cost an atomic reference count per use on one cache line, and with one shared
    yacht the fleet ran 2.8 times slower on two threads than with a copy per thread.
    """
    nt = len(models_t)
    nb = Y.shape[0]
    clock = (dt, step_end, n_steps, helm_every, trim_every, record_every)
    log = (ev_t, ev_kind, ev_val, ev_n)
    alone = (1.0, 0.0, -1.0, None)  # no other boat disturbs its wind, none it meets under the rules
    taken = np.zeros(nb, dtype=np.int64)  # the boats a thread has taken (``atomic.fetch_add``)
    for jj in prange(nt):
        j = np.int64(jj)  # prange's index is unsigned; the typed lists take a signed one
        models = models_t[j]
        bank = banks_t[j]
        course = courses_t[j]
        work = new_work(Y, C, OBS, REC, HS, TS, NS, navp)
        own = own_boats(j, nt, nb)
        for q in range(own + nb):
            b = try_boat(q, own, j, nt, nb)  # its own boats, then any boat no thread has taken yet
            if fetch_add(taken, b, 1) != 0:
                continue
            if STATUS[b] != ST_RACING or PENDING[b] != DEC_NONE:
                continue
            advance_boat(b, Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models, model_idx, bank,
                          wind_idx, course, TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, clock, alone, traj,
                          log, work)


@njit(cache=True, error_model="numpy")
def advance_serial(Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models, model_idx, bank, wind_idx, course,
                   TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, dt, step_end, n_steps, helm_every,
                   trim_every, record_every, traj, ev_t, ev_kind, ev_val, ev_n):
    """``advance_fleet`` on one thread (small fleets: no thread start-up, a cheaper first compile)."""
    clock = (dt, step_end, n_steps, helm_every, trim_every, record_every)
    log = (ev_t, ev_kind, ev_val, ev_n)
    alone = (1.0, 0.0, -1.0, None)
    work = new_work(Y, C, OBS, REC, HS, TS, NS, navp)
    for b in range(Y.shape[0]):
        if STATUS[b] != ST_RACING or PENDING[b] != DEC_NONE:
            continue
        advance_boat(b, Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models, model_idx, bank, wind_idx,
                      course, TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, clock, alone, traj, log, work)
