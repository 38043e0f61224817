"""One boat in the race kernel: its RK4 step in the sampled wind, its crew's tick, its records and its log.

DESIGN §2–3. A boat is the 10-state 4-DOF model (``yacht.dynamics``) stepped by the one RK4 stage loop
(``integrate.rk4_stages``) with the wind sampled at each stage at the boat's position
(``wind.bank.sample``); between steps its crew ticks at their own rates (rule 4): the observation
(``crew.observation.observe``), the navigator, the helmsman and the trimmer set targets, never
positions. The fleet loops (``kernel.fleet``) call these per boat; every function here is compiled
and works on one boat's rows.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from layline.crew.helmsman import helm_step
from layline.crew.navigator import NS_MODE, NS_TARGET, nav_step
from layline.crew.observation import (
    O_AWA_INST,
    O_DSTATE,
    O_LEG_INDEX,
    O_LEG_KIND,
    O_MARK_DIST,
    O_TWA_TRACK,
    O_VMG,
    observe,
)
from layline.crew.trimmer import trim_step
from layline.events import (
    DEC_NONE,
    EV_CAPSIZE,
    EV_DECISION,
    EV_DIVERGED,
    EV_FINISH,
    EV_OUT_OF_TIME,
    EV_ROUNDING,
    EV_START,
)
from layline.integrate import rk4_stages
from layline.kernel.record import (
    V_AWA_INST,
    V_CREW,
    V_DP,
    V_DR,
    V_DRUDDER,
    V_DSHEET,
    V_DU,
    V_DV,
    V_FLAT,
    V_LEG,
    V_MARK_DIST,
    V_REC0,
    V_REEF,
    V_SET,
    V_TARGET,
    V_TWA_TRACK,
    V_TWD,
    V_TWS,
    V_VMG,
)
from layline.wind.bank import sample
from layline.yacht import dynamics as dyn

CAPSIZE_HEEL = 80.0 * math.pi / 180.0  # |heel| beyond which the boat is capsized [rad]
MAX_SPEED = 40.0  # a boat faster than this through the water has diverged [m/s]
MAX_EVENTS = 256  # event log slots per boat
EVENTS_KEPT = 64  # of them, the slots only the start, roundings, finish and status changes may fill
R_ALPHA_RUDDER = dyn.REC_NAMES.index("alpha_rudder")
# the commands the forces depend on (the others, the rudder and sheet targets, only drive the actuators)
FORCE_CMDS = np.array([dyn.C_FLAT, dyn.C_REEF, dyn.C_MODE, dyn.C_SET, dyn.C_CREW], dtype=np.int64)
N_FORCE_CMDS = len(FORCE_CMDS)


@njit(cache=True, inline="always", error_model="numpy")
def boat_rhs(t, y, args, dy):
    """The boat's derivative at a stage: the wind sampled at (t, x, y), then the one physics.

    ``args = (cmd, bank, k, model, rec0, steady, tws0, twd0)``; ``steady``: the field is the same
    everywhere at all times (``wind.bank.is_steady``), its value (tws0, twd0).
    """
    cmd, bank, k, model, rec0, steady, tws0, twd0 = args
    if steady:
        tws, twd = tws0, twd0
    else:
        tws, twd = sample(bank, k, t, y[dyn.IX], y[dyn.IY])
    dyn.evaluate_inline(y, cmd, tws, twd, model, dy, rec0)


@njit(cache=True, error_model="numpy")
def rk4_boat(y, cmd, work, bank, k, model, rec0, t, dt, have_k1, steady, tws0, twd0):
    """One RK4 step of one boat (``integrate.rk4_stages`` of ``boat_rhs``). ``have_k1``: ``work[0]``
    already holds the first stage's derivative (the crew's observation computed it at this state with
    these commands)."""
    rk4_stages(boat_rhs, t, y, dt, (cmd, bank, k, model, rec0, steady, tws0, twd0), work, have_k1)


@njit("void(float64[:, ::1], int64[:, ::1], float64[:, ::1], int64[::1], int64, float64, int64, float64)", cache=True,
      error_model="numpy")  # one specialisation, not one per event kind
def log_event(ev_t, ev_kind, ev_val, ev_n, b, t, kind, val):
    """Append (t, kind, val) to boat b's log; the last EVENTS_KEPT slots are kept for the start, the
    roundings, the finish and a status change, so that a boat that logs hundreds of manoeuvres still
    gets its passing times and leg times."""
    i = ev_n[b]
    key = kind == EV_START or kind == EV_ROUNDING or kind == EV_FINISH or kind == EV_CAPSIZE \
        or kind == EV_DIVERGED or kind == EV_OUT_OF_TIME
    if i < ev_t.shape[1] - (0 if key else EVENTS_KEPT):
        ev_t[b, i] = t
        ev_kind[b, i] = kind
        ev_val[b, i] = val
        ev_n[b] = i + 1


@njit(cache=True, error_model="numpy")
def record_boat(traj, b, slot, y, obs, cmd, tws, twd, rec):
    """Write boat b's recorded variables (``kernel.record.RECORD``) into time slot ``slot``."""
    for i in range(dyn.NSTATE):
        traj[b, i, slot] = y[i]
    traj[b, V_TWS, slot] = tws
    traj[b, V_TWD, slot] = twd
    traj[b, V_TWA_TRACK, slot] = obs[O_TWA_TRACK]
    traj[b, V_VMG, slot] = obs[O_VMG]
    traj[b, V_MARK_DIST, slot] = obs[O_MARK_DIST]
    traj[b, V_LEG, slot] = obs[O_LEG_KIND]
    traj[b, V_TARGET, slot] = obs[O_LEG_INDEX]
    base = O_DSTATE  # the derivative written by observe
    traj[b, V_DU, slot] = obs[base + dyn.IU]
    traj[b, V_DV, slot] = obs[base + dyn.IV]
    traj[b, V_DP, slot] = obs[base + dyn.IP]
    traj[b, V_DR, slot] = obs[base + dyn.IR]
    traj[b, V_DRUDDER, slot] = obs[base + dyn.IDELTA]
    traj[b, V_DSHEET, slot] = obs[base + dyn.IGAMMA]
    for i in range(dyn.NREC):
        traj[b, V_REC0 + i, slot] = rec[i]
    traj[b, V_FLAT, slot] = cmd[dyn.C_FLAT]
    traj[b, V_REEF, slot] = cmd[dyn.C_REEF]
    traj[b, V_SET, slot] = cmd[dyn.C_SET]
    traj[b, V_CREW, slot] = cmd[dyn.C_CREW]
    traj[b, V_AWA_INST, slot] = obs[O_AWA_INST]


@njit(cache=True, inline="always", error_model="numpy")
def crew_tick(b, s, dt, helm_every, trim_every, at_helm, at_trim, y, c, obs, rec, hs, ts, ns, np_, helm, trim,
              model, bank, k, course, tg, ev_t, ev_kind, ev_val, ev_n, evbuf, nav_skip):
    """Observation, navigator, helmsman and trimmer of boat b before step s; returns a pending decision
    and the wind sampled at the boat."""
    t = s * dt
    tws, twd = sample(bank, k, t, y[dyn.IX], y[dyn.IY])
    observe(t, y, c, tws, twd, model, rec, obs)
    dec = DEC_NONE
    if at_helm:
        if s != nav_skip:  # at a resumed step the decision was just answered
            dec = nav_step(ns, np_, hs, obs, course, tg, helm_every * dt, evbuf)
            if evbuf[0] >= 0.0:
                log_event(ev_t, ev_kind, ev_val, ev_n, b, t, int(evbuf[0]), evbuf[1])
            if evbuf[2] >= 0.0:
                log_event(ev_t, ev_kind, ev_val, ev_n, b, t, int(evbuf[2]), evbuf[3])
            if dec != DEC_NONE:
                log_event(ev_t, ev_kind, ev_val, ev_n, b, t, EV_DECISION, float(dec))
                return dec, tws, twd
        d = helm_step(hs, helm, obs, helm_every * dt, ns[NS_MODE], ns[NS_TARGET])
        # the helmsman feels a rudder about to stall and keeps its incidence within the stall angle:
        # alpha_rudder = a_inflow - delta, so delta stays within a_inflow -+ stall
        a_in = rec[R_ALPHA_RUDDER] + y[dyn.IDELTA]
        lim = model.r_stall
        if d > a_in + lim:
            d = a_in + lim
        elif d < a_in - lim:
            d = a_in - lim
        c[dyn.C_DELTA] = d
    if at_trim:
        trim_step(ts, trim, obs, trim_every * dt, c)
    return dec, tws, twd


@njit(cache=True, error_model="numpy")
def put_row(A, b, row):
    """A[b] = row as a loop (slice assignment compiles numba's shape-error formatting, seconds on a cold cache)."""
    for i in range(row.shape[0]):
        A[b, i] = row[i]
