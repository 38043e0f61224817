"""The fleet loops of the race kernel: every racing boat of a fleet advanced over a span of steps.

DESIGN §2–3. With no interaction between boats each boat is sailed over its span on its own
(``advance_boat``: crew ticks between steps, RK4, failures, course events), so a fleet runs its boats in
parallel blocks (``advance_fleet``) or one after another (``advance_serial``); the results are the same
bit for bit. A boat stops early when it finishes, fails, runs out of time or meets a decision its Python
policy must answer (DESIGN rule 9): the driver (``layline.race``) answers and calls the loop again.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from layline.course import advance
from layline.crew.observation import O_DSTATE
from layline.events import (
    DEC_NONE,
    EV_CAPSIZE,
    EV_DIVERGED,
    EV_FINISH,
    EV_OUT_OF_TIME,
    EV_ROUNDING,
    EV_START,
    ST_CAPSIZED,
    ST_DIVERGED,
    ST_FINISHED,
    ST_OUT_OF_TIME,
    ST_RACING,
)
from layline.kernel.boat import (
    CAPSIZE_HEEL,
    FORCE_CMDS,
    MAX_SPEED,
    N_FORCE_CMDS,
    crew_tick,
    log_event,
    put_row,
    record_boat,
    rk4_boat,
)
from layline.wind.bank import is_steady, sample
from layline.yacht import dynamics as dyn


@njit(cache=True, inline="always", error_model="numpy")
def advance_boat(b, Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models, model_idx, bank, wind_idx, course,
                  TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, clock, traj, log):
    """Boat b from its step STEP[b] up to step_end (the body of ``advance_fleet``).

    The boat's rows are copied into arrays of its own for the span and written back at the end: views
    of the fleet's shared arrays would cost an atomic reference count on the shared array at every use,
    and on several threads those counts fight over one cache line (the fleet ran slower on two threads
    than on one). ``clock`` is (dt, step_end, n_steps, helm_every, trim_every, record_every) and ``log``
    the event log (ev_t, ev_kind, ev_val, ev_n): a call of more than 30 arguments is compiled by CPython
    as a call with *args, which numba cannot inline.
    """
    dt, step_end, n_steps, helm_every, trim_every, record_every = clock
    ev_t, ev_kind, ev_val, ev_n = log
    model = models[model_idx[b]]
    helm = helms[b]
    trim = trims[b]
    k = wind_idx[b]
    y = Y[b].copy()
    c = C[b].copy()
    obs = OBS[b].copy()
    rec = REC[b].copy()
    hs = HS[b].copy()
    ts = TS[b].copy()
    ns = NS[b].copy()
    np_ = navp[b].copy()
    work = np.zeros((5, dyn.NSTATE))
    evbuf = np.zeros(4)
    cmd0 = np.zeros(N_FORCE_CMDS)
    rec0 = rec[:0]
    tg = TG[b]
    debt = DEBT[b]
    status = ST_RACING
    nav_skip = NAV_SKIP[b]
    s = STEP[b]
    steady = is_steady(bank, k)  # a steady, uniform wind is sampled once (the same value bit for bit)
    tws0, twd0 = sample(bank, k, 0.0, 0.0, 0.0)
    # phases of the crew's and the records' periods, counted (an integer modulo per step costs more)
    ph = s % helm_every
    pt = s % trim_every
    pr = s % record_every
    while s < step_end:
        t = s * dt
        tws = 0.0
        twd = 0.0
        have_k1 = False
        if ph == 0 or pt == 0 or pr == 0:
            for i in range(N_FORCE_CMDS):
                cmd0[i] = c[FORCE_CMDS[i]]
            dec, tws, twd = crew_tick(b, s, dt, helm_every, trim_every, ph == 0, pt == 0, y, c, obs, rec, hs,
                                       ts, ns, np_, helm, trim, model, bank, k, course, tg, ev_t, ev_kind, ev_val,
                                       ev_n, evbuf, nav_skip)
            if dec != DEC_NONE:
                PENDING[b] = dec
                break
            # the observation's derivative is the first RK4 stage's, unless the trimmer changed a command
            # the forces depend on; the actuator rates follow the crew's new targets
            have_k1 = True
            for i in range(N_FORCE_CMDS):
                if c[FORCE_CMDS[i]] != cmd0[i]:
                    have_k1 = False
            if have_k1:
                for i in range(dyn.NSTATE):
                    work[0, i] = obs[O_DSTATE + i]
                dyn.actuator_rates(y, c, model, work[0])
        if pr == 0:
            record_boat(traj, b, s // record_every, y, obs, c, tws, twd, rec)
        if s >= n_steps:
            status = ST_OUT_OF_TIME
            log_event(ev_t, ev_kind, ev_val, ev_n, b, t, EV_OUT_OF_TIME, 0.0)
            break
        x0 = y[dyn.IX]
        y0 = y[dyn.IY]
        rk4_boat(y, c, work, bank, k, model, rec0, t, dt, have_k1, steady, tws0, twd0)
        s += 1
        ph += 1
        if ph == helm_every:
            ph = 0
        pt += 1
        if pt == trim_every:
            pt = 0
        pr += 1
        if pr == record_every:
            pr = 0
        # failures
        tot = 0.0  # a NaN or an infinity in any state makes the sum non-finite
        for i in range(dyn.NSTATE):
            tot += y[i]
        if not math.isfinite(tot) or y[dyn.IU] * y[dyn.IU] + y[dyn.IV] * y[dyn.IV] > MAX_SPEED * MAX_SPEED:
            status = ST_DIVERGED
            log_event(ev_t, ev_kind, ev_val, ev_n, b, s * dt, EV_DIVERGED, 0.0)
            break
        if abs(y[dyn.IPHI]) > CAPSIZE_HEEL:
            status = ST_CAPSIZED
            log_event(ev_t, ev_kind, ev_val, ev_n, b, s * dt, EV_CAPSIZE, y[dyn.IPHI])
            break
        # course events: segment tests on the step just taken
        tg0 = tg
        tg1, debt, passed, frac = advance(course, tg0, debt, x0, y0, y[dyn.IX], y[dyn.IY])
        tg = tg1
        if passed > 0:
            tc = t + frac * dt
            for w in range(tg0, tg1):
                if w == 0:
                    log_event(ev_t, ev_kind, ev_val, ev_n, b, tc, EV_START, float(w))
                elif w < course.kind.shape[0] - 1:
                    log_event(ev_t, ev_kind, ev_val, ev_n, b, tc, EV_ROUNDING, float(w))
            if tg1 >= course.kind.shape[0]:
                status = ST_FINISHED
                T_FINISH[b] = tc
                log_event(ev_t, ev_kind, ev_val, ev_n, b, tc, EV_FINISH, float(tg1 - 1))
                break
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
    for jj in prange(nt):
        j = np.int64(jj)  # prange's index is unsigned; the typed lists take a signed one
        models = models_t[j]
        bank = banks_t[j]
        course = courses_t[j]
        for b in range(j, nb, nt):
            if STATUS[b] != ST_RACING or PENDING[b] != DEC_NONE:
                continue
            advance_boat(b, Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models, model_idx, bank,
                          wind_idx, course, TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, clock, traj, log)


@njit(cache=True, error_model="numpy")
def advance_serial(Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models, model_idx, bank, wind_idx, course,
                   TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, dt, step_end, n_steps, helm_every,
                   trim_every, record_every, traj, ev_t, ev_kind, ev_val, ev_n):
    """``advance_fleet`` on one thread (small fleets: no thread start-up, a cheaper first compile)."""
    clock = (dt, step_end, n_steps, helm_every, trim_every, record_every)
    log = (ev_t, ev_kind, ev_val, ev_n)
    for b in range(Y.shape[0]):
        if STATUS[b] != ST_RACING or PENDING[b] != DEC_NONE:
            continue
        advance_boat(b, Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models, model_idx, bank, wind_idx,
                      course, TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, clock, traj, log)
