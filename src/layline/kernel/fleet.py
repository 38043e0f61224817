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
    ST_FINISHED,
    ST_RACING,
)
from layline.kernel.boat import DECIDING, N_FORCE_CMDS, STOPPED, boat_step, put_row
from layline.wind.bank import is_steady, sample
from layline.yacht import dynamics as dyn


@njit(cache=True, error_model="numpy")
def new_work(Y, C, OBS, REC, HS, TS, NS, navp):
    """A boat's working arrays for ``advance_boat``, made once per thread block and used for boat after boat
    (made per boat and per span they cost a dozen allocations each time: in a lockstep race, whose spans are
    a few steps long, a third of the time of a step)."""
    return (np.empty(Y.shape[1]), np.empty(C.shape[1]), np.empty(OBS.shape[1]), np.empty(REC.shape[1]),
            np.empty(HS.shape[1]), np.empty(TS.shape[1]), np.empty(NS.shape[1]), np.empty(navp.shape[1]),
            np.zeros((5, dyn.NSTATE)), np.zeros(6), np.zeros(N_FORCE_CMDS))


@njit(cache=True, inline="always", error_model="numpy")
def get_row(row, A, b):
    """row = A[b] as a loop (no view of the shared array: see ``advance_boat``)."""
    for i in range(row.shape[0]):
        row[i] = A[b, i]


@njit(cache=True, inline="always", error_model="numpy")
def advance_boat(b, Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models, model_idx, bank, wind_idx, course,
                  TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, clock, dist, traj, log, work):
    """Boat b from its step STEP[b] up to step_end (the body of ``advance_fleet`` and of the lockstep's spans).

    The boat's rows are copied into arrays of its own for the span and written back at the end: views
    of the fleet's shared arrays would cost an atomic reference count on the shared array at every use,
    and on several threads those counts fight over one cache line (the fleet ran slower on two threads
    than on one). ``clock`` is (dt, step_end, n_steps, helm_every, trim_every, record_every) and ``log``
    the event log (ev_t, ev_kind, ev_val, ev_n); ``dist`` = (speed factor, direction shift, source boat or
    -1, rules) is the disturbance of the boat's wind held over the span (``interaction.field``) and whether
    the boats meet under the racing rules (True; None for boats alone: ``crew.navigator.nav_step``); ``work`` the
    arrays the rows are copied into (``new_work``). A call of more than 30 arguments is compiled by CPython
    as a call with *args, which numba cannot inline.
    """
    dt, step_end, n_steps, helm_every, trim_every, record_every = clock
    model = models[model_idx[b]]
    k = wind_idx[b]
    y, c, obs, rec, hs, ts, ns, np_, w_stages, w_ev, w_cmd = work
    get_row(y, Y, b)
    get_row(c, C, b)
    get_row(obs, OBS, b)
    get_row(rec, REC, b)
    get_row(hs, HS, b)
    get_row(ts, TS, b)
    get_row(ns, NS, b)
    get_row(np_, navp, b)
    w_stages.fill(0.0)
    w_ev.fill(0.0)
    w_cmd.fill(0.0)
    bufs = (w_stages, w_ev, w_cmd, rec[:0])
    crew = (hs, ts, ns, np_, helms[b], trims[b], model)
    steady = is_steady(bank, k)  # a steady, uniform wind is sampled once (the same value bit for bit)
    tws0, twd0 = sample(bank, k, 0.0, 0.0, 0.0)
    wind = (bank, k, steady, tws0, twd0, dist[0], dist[1], dist[2], dist[3])
    clock1 = (dt, n_steps, helm_every, trim_every, record_every)
    tg = TG[b]
    debt = DEBT[b]
    status = ST_RACING
    nav_skip = NAV_SKIP[b]
    s = STEP[b]
    # phases of the crew's and the records' periods, counted (an integer modulo per step costs more)
    ph = s % helm_every
    pt = s % trim_every
    pr = s % record_every
    while s < step_end:
        outcome, code, s, tg, debt, tc = boat_step(b, s, ph == 0, pt == 0, pr == 0, y, c, obs, rec, crew, wind,
                                                   bufs, course, tg, debt, nav_skip, clock1, traj, log)
        if outcome == DECIDING:
            PENDING[b] = code
            break
        if outcome == STOPPED:
            status = code
            if code == ST_FINISHED:
                T_FINISH[b] = tc
            break
        ph += 1
        if ph == helm_every:
            ph = 0
        pt += 1
        if pt == trim_every:
            pt = 0
        pr += 1
        if pr == record_every:
            pr = 0
    put_row(Y, b, y)
    put_row(C, b, c)
    put_row(OBS, b, obs)
    put_row(REC, b, rec)
    put_row(HS, b, hs)
    put_row(TS, b, ts)
    put_row(NS, b, ns)
    TG[b] = tg
    DEBT[b] = debt
    STATUS[b] = status
    STEP[b] = s


@njit(cache=True, parallel=True, error_model="numpy")
def advance_fleet(Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models_t, model_idx, banks_t, wind_idx,
                  courses_t, TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, dt, step_end, n_steps, helm_every,
                  trim_every, record_every, traj, ev_t, ev_kind, ev_val, ev_n):
    """Advance every racing boat from its own step ``STEP[b]`` up to ``step_end`` (DESIGN §3.4–3.8).

    A boat stops early when it finishes, fails, runs out of time (step ``n_steps``) or meets a decision
    its Python policy must answer (``PENDING[b]`` = the decision code; when it resumes, the navigator
    is skipped at that step because the driver has applied the order). Boats run in parallel: thread
    block j sails boats j, j + n, j + 2n, ... (n = ``len(models_t)``) with its own copies of the yachts,
    the wind bank and the course (``models_t[j]``, ``banks_t[j]``, ``courses_t[j]``): read-only arrays
    shared by the threads cost an atomic reference count per use on one cache line, and with one shared
    yacht the fleet ran 2.8 times slower on two threads than with a copy per thread.
    """
    nt = len(models_t)
    nb = Y.shape[0]
    clock = (dt, step_end, n_steps, helm_every, trim_every, record_every)
    log = (ev_t, ev_kind, ev_val, ev_n)
    alone = (1.0, 0.0, -1.0, None)  # no other boat disturbs its wind, none it meets under the rules
    for jj in prange(nt):
        j = np.int64(jj)  # prange's index is unsigned; the typed lists take a signed one
        models = models_t[j]
        bank = banks_t[j]
        course = courses_t[j]
        work = new_work(Y, C, OBS, REC, HS, TS, NS, navp)
        for b in range(j, nb, nt):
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
