"""The lockstep fleet loop: boats that interact advance the same step together and meet only between steps.

DESIGN rule 11. At a common step S every racing boat has sailed the same time. Every ``shadow_every``
steps (the wakes) and every ``rules_every`` steps (the racing rules), before the boats move, the
interaction is computed from the fleet's state at the start of the
step as a pure function of all boats' states (``interact``): each boat sheds its wake
(``interaction.wake``), the neighbour grid (``interaction.grid``) finds who can reach whom, and each boat
gets the disturbance of its wind (a speed factor and a turn) that its sails and instruments feel until
the next evaluation (in the span's parallel region, just before the boat sails: its disturbance depends on
its own state and the wakes alone). Then every boat takes its step S with the one boat body
(``kernel.boat.advance_boat``), in parallel thread blocks for a large fleet; the results do not depend on the
number of threads. Every parallel region is a meeting point of the threads, and on a shared host a thread
held back holds back the fleet: an evaluation opens none of its own. A boat
that must ask its Python policy stops the fleet at S: the driver answers, and the loop resumes at S with
the boats that have not yet taken it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from layline.events import DEC_NONE, ST_RACING
from layline.interaction.grid import build_grid, cell_of
from layline.interaction.wake import (
    REACH_ZV,
    VX_HX,
    VX_HY,
    VX_T,
    VX_WX,
    VX_WY,
    VX_X,
    VX_Y,
    VX_ZV,
    commit,
    disturbance,
    induced_velocity,
    receiver_point,
    source_point,
)
from layline.kernel.atomic import fetch_add, own_boats, try_boat
from layline.kernel.boat import advance_boat
from layline.kernel.encounters import encounters
from layline.kernel.fleet import new_work
from layline.wind.bank import sample
from layline.yacht import dynamics as dyn

# the disturbance each boat feels (DIST rows)
D_FS, D_DB, D_SRC, D_DV = 0, 1, 2, 3
N_DIST = 4
# the lock: the common step, the step of the last interaction
L_STEP, L_INTER = 0, 1


def _interact(t, Y, C, REC, STATUS, models, model_idx, bank, wind_idx, WAKE, WAKE_N, CUR, DIST, GROUP):
    """The interaction at time t from the fleet's state: wakes shed and the disturbance of every boat's wind."""
    nb = Y.shape[0]
    boxes = np.zeros((nb, 4))
    active = np.zeros(nb, dtype=np.bool_)
    for b in range(nb):
        if STATUS[b] != ST_RACING:
            WAKE_N[b] = 0  # a boat that has finished or failed leaves the race and its wake
            continue
        m = models[model_idx[b]]
        tws, twd = sample(bank, wind_idx[b], t, Y[b, dyn.IX], Y[b, dyn.IY])
        source_point(Y[b], C[b], REC[b], m, tws, twd, t, CUR[b])
        n = commit(WAKE[b], WAKE_N[b], CUR[b], t)
        WAKE_N[b] = n
        reach = REACH_ZV * CUR[b, VX_ZV]
        x0 = CUR[b, VX_X]
        x1 = x0
        y0 = CUR[b, VX_Y]
        y1 = y0
        for i in range(n):
            age = t - WAKE[b, i, VX_T]
            wx = WAKE[b, i, VX_X] + WAKE[b, i, VX_WX] * age
            wy = WAKE[b, i, VX_Y] + WAKE[b, i, VX_WY] * age
            hx = wx + WAKE[b, i, VX_HX]
            hy = wy + WAKE[b, i, VX_HY]
            x0 = min(x0, wx, hx)
            x1 = max(x1, wx, hx)
            y0 = min(y0, wy, hy)
            y1 = max(y1, wy, hy)
        boxes[b, 0] = x0 - reach
        boxes[b, 1] = y0 - reach
        boxes[b, 2] = x1 + reach
        boxes[b, 3] = y1 + reach
        active[b] = math.isfinite(x0 + x1 + y0 + y1)
    cell = 0.0
    for b in range(nb):
        if active[b]:
            cell = max(cell, 2.0 * REACH_ZV * CUR[b, VX_ZV])
    if cell <= 0.0:
        cell = 100.0
    gx0, gy0, gcell, nx, ny, start, items = build_grid(boxes, active, GROUP, cell)
    return gx0, gy0, gcell, nx, ny, start, items, active, boxes


def _feel(r, t, Y, C, STATUS, models, model_idx, bank, wind_idx, WAKE, WAKE_N, CUR, DIST, GROUP, grid, boxes,
          active):
    """Boat r's disturbance from the sources the grid names (in boat order), into DIST[r]."""
    gx0, gy0, gcell, nx, ny, start, items = grid
    DIST[r, D_FS] = 1.0
    DIST[r, D_DB] = 0.0
    DIST[r, D_SRC] = -1.0
    DIST[r, D_DV] = 0.0
    if STATUS[r] != ST_RACING:
        return
    m = models[model_idx[r]]
    px, py, pz = receiver_point(Y[r], C[r], m)
    c = cell_of(px, py, GROUP[r], gx0, gy0, gcell, nx, ny)
    if c < 0:
        return
    du = 0.0
    dv = 0.0
    best = 0.0
    src = -1
    for q in range(start[c], start[c + 1]):
        s = items[q]
        if s == r or not active[s]:
            continue
        if px < boxes[s, 0] or px > boxes[s, 2] or py < boxes[s, 1] or py > boxes[s, 3]:
            continue
        u, v = induced_velocity(px, py, pz, CUR[s], WAKE[s], WAKE_N[s], t)
        du += u
        dv += v
        mag = u * u + v * v
        if mag > best:
            best = mag
            src = s
    if src < 0:
        return
    tws, twd = sample(bank, wind_idx[r], t, Y[r, dyn.IX], Y[r, dyn.IY])
    fs, db = disturbance(tws, twd, pz, m, du, dv)
    DIST[r, D_FS] = fs
    DIST[r, D_DB] = db
    DIST[r, D_SRC] = float(src)
    DIST[r, D_DV] = math.sqrt(du * du + dv * dv)


_interact_c = njit(cache=True, error_model="numpy")(_interact)
_feel_c = njit(cache=True, inline="always", error_model="numpy")(_feel)


def _advance_lockstep(fleet, crews, models_t, model_idx, banks_t, wind_idx, courses_t, prog, inter, clock, traj,
                      log):
    """Advance every racing boat in lockstep from the common step ``LOCK[L_STEP]`` up to ``step_end``.

    ``fleet = (Y, C, OBS, REC, HS, TS, NS)``, ``crews = (helms, trims, navp)``, ``prog = (TG, DEBT,
    STATUS, T_FINISH, STEP, PENDING, NAV_SKIP)``, ``inter = (WAKE, WAKE_N, CUR, DIST, GROUP, LOCK, (wind
    shadow, rules, penalty degrees), HULL, POLY, RB, REL, INC, INC_N)`` (``kernel.encounters``),
    ``clock = (dt, step_end, n_steps, helm_every, trim_every, record_every, rules_every, shadow_every)``. Thread block j
    sails boats j, j + n, ..., then any boat of the span the other threads have not taken yet
    (``atomic.try_boat``), with its own copies of the yachts, wind and course (as ``fleet.advance_fleet``).
    Stops at a step where a boat waits for its Python policy (``PENDING``), with that step's boats that
    have not yet taken it still at it.
    """
    Y, C, OBS, REC, HS, TS, NS = fleet
    helms, trims, navp = crews
    TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP = prog
    WAKE, WAKE_N, CUR, DIST, GROUP, LOCK, how, HULL, POLY, RB, REL, INC, INC_N = inter
    shadow, rules, penalty_deg = how
    dt, step_end, n_steps, helm_every, trim_every, record_every, rules_every, shadow_every = clock
    nt = len(models_t)
    nb = Y.shape[0]
    S = LOCK[L_STEP]
    boxes = np.zeros((nb, 4))
    active = np.zeros(nb, dtype=np.bool_)
    grid = build_grid(boxes, active, GROUP, 100.0)  # (typed; replaced at each evaluation of the wakes)
    taken = np.zeros(nb, dtype=np.int64)  # the boats taken by a thread in the span (``atomic.fetch_add``)
    while S < step_end:
        felt = False
        t = S * dt
        if LOCK[L_INTER] != S:
            if shadow and S % shadow_every == 0:
                gx0, gy0, gcell, nx, ny, start, items, active, boxes = _interact_c(
                    t, Y, C, REC, STATUS, models_t[0], model_idx, banks_t[0], wind_idx, WAKE, WAKE_N, CUR, DIST,
                    GROUP)
                grid = (gx0, gy0, gcell, nx, ny, start, items)
                felt = True  # each boat feels the wakes in the span's parallel region, before it sails
            if rules and S % rules_every == 0:
                twd = np.zeros(nb)
                for b in range(nb):
                    if STATUS[b] == ST_RACING:
                        twd[b] = sample(banks_t[0], wind_idx[b], t, Y[b, dyn.IX], Y[b, dyn.IY])[1]
                encounters(t, Y, OBS, NS, STATUS, navp, models_t[0], model_idx, twd, GROUP, HULL, POLY, RB, REL, INC,
                           INC_N, courses_t[0], TG, penalty_deg, rules_every * dt, log)
            LOCK[L_INTER] = S
        # between two evaluations the boats do not meet: each sails its own span to the next one (one
        # parallel region per span, not per step), the disturbance held
        s_next = step_end
        if shadow:
            s_next = min(s_next, (S // shadow_every + 1) * shadow_every)
        if rules:
            s_next = min(s_next, (S // rules_every + 1) * rules_every)
        span = (dt, s_next, n_steps, helm_every, trim_every, record_every)
        for b in range(nb):
            taken[b] = 0
        for jj in prange(nt):
            j = np.int64(jj)
            models = models_t[j]
            bank = banks_t[j]
            course = courses_t[j]
            work = new_work(Y, C, OBS, REC, HS, TS, NS, navp)
            own = own_boats(j, nt, nb)
            for q in range(own + nb):
                b = try_boat(q, own, j, nt, nb)  # its own boats, then any boat no thread has taken yet
                if fetch_add(taken, b, 1) != 0:
                    continue
                if felt:
                    # its disturbance from the wakes shed at S: a function of its own state and the wakes only,
                    # neither of which another boat's sailing changes (one parallel region less per evaluation)
                    _feel_c(b, t, Y, C, STATUS, models, model_idx, bank, wind_idx, WAKE, WAKE_N, CUR, DIST, GROUP,
                            grid, boxes, active)
                if STATUS[b] != ST_RACING or PENDING[b] != DEC_NONE or STEP[b] >= s_next:
                    continue
                dist = (DIST[b, D_FS], DIST[b, D_DB], DIST[b, D_SRC], True)  # True: the rules' part of the crew
                advance_boat(b, Y, C, OBS, REC, HS, TS, NS, helms, trims, navp, models, model_idx, bank,
                             wind_idx, course, TG, DEBT, STATUS, T_FINISH, STEP, PENDING, NAV_SKIP, span, dist,
                             traj, log, work)
        waiting = False
        racing = False
        for b in range(nb):
            if PENDING[b] != DEC_NONE:
                waiting = True
            if STATUS[b] == ST_RACING:
                racing = True
        if waiting:
            break  # the span is finished once the waiting boats have their answers
        S = s_next
        LOCK[L_STEP] = S
        if not racing:
            break


advance_lockstep = njit(cache=True, parallel=True, error_model="numpy")(_advance_lockstep)
advance_lockstep_serial = njit(cache=True, error_model="numpy")(_advance_lockstep)
