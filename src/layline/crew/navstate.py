"""The navigator's state row: its ``NS_*`` slots, the leg kinds, a fresh state, and beginning a tack or gybe.

The row is the navigator's memory between ticks (``layline.crew.navigator``): the helmsman's mode and
target it set, its filtered wind direction and the reference a header is measured from, the leg, the
manoeuvre under way, keeping clear and penalty turns (``layline.crew.keepclear``). ``begin_manoeuvre`` is
the one write every rule that calls a tack or gybe shares.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from layline.crew.observation import O_SPEED, O_T
from layline.events import DEC_NONE, EV_GYBE, EV_TACK

# leg kinds
LEG_BEAT, LEG_REACH, LEG_RUN = 0, 1, 2

# state slots
(NS_MODE, NS_TARGET, NS_TWD_F, NS_TWD_REF, NS_HEADER_SINCE, NS_LAST_TACK, NS_IN_TACK, NS_PRE_SPEED,
 NS_LEG, NS_LEG_KIND, NS_SCHEDULED, NS_OVERRIDE_DONE, NS_TACKS, NS_GYBES, NS_DECISION, NS_INIT,
 NS_SHIFT_LOGGED, NS_LEG_START_X, NS_LEG_START_Y, NS_TWA_UP_F, NS_TWA_DOWN_F, NS_DIRTY_SINCE, NS_MANUAL,
 NS_PENALTY, NS_PEN_TURNED, NS_PEN_DIR, NS_PEN_HDG, NS_AVOID, NS_AVOID_OTHER, NS_AVOID_MODE,
 NS_AVOID_TARGET, NS_AVOID_UNTIL, NS_AVOID_SIDE, NS_AVOID_LEG) = range(34)
N_NAV_STATE = 34

# who steers (NS_MANUAL): the navigator; the sailor (race.Runner.command's steering orders); the
# navigator to the next mark and round it, then the sailor (her "layline" or "round" order); the same,
# then the navigator (the order given while the navigator had the boat)
MANUAL_OFF, MANUAL_SAILOR, MANUAL_TO_MARK, AUTO_TO_MARK = 0.0, 1.0, 2.0, 3.0


def new_nav_state() -> np.ndarray:
    """A fresh navigator state (initialised from the first observation)."""
    ns = np.zeros(N_NAV_STATE)
    ns[NS_HEADER_SINCE] = -1.0
    ns[NS_LAST_TACK] = -1e9
    ns[NS_SCHEDULED] = -1.0
    ns[NS_LEG] = -1.0
    ns[NS_DIRTY_SINCE] = -1.0
    return ns


# why a tack or gybe was called (the value logged with it)
WHY_LEG, WHY_HEADER, WHY_LAYLINE, WHY_CORRIDOR, WHY_ORDER, WHY_CLEAR_AIR, WHY_KEEP_CLEAR = (
    0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)


@njit("int64(float64[::1], float64[::1], float64[::1], int64, float64[::1], float64)", cache=True,
      error_model="numpy")  # one specialisation, not one per event kind
def begin_manoeuvre(ns, np_, obs, kind, ev, why):
    """Start a tack or gybe now: flip the target's sign and log it in ev[2:4]; returns the event kind.

    One begun before the boat recovered from the last (a double tack's second) is over when the boat is
    back to the speed it had before the first."""
    t = obs[O_T]
    ns[NS_TARGET] = -ns[NS_TARGET]
    if ns[NS_IN_TACK] == 0.0:
        ns[NS_PRE_SPEED] = obs[O_SPEED]
    ns[NS_IN_TACK] = 1.0
    ns[NS_LAST_TACK] = t
    ns[NS_HEADER_SINCE] = -1.0
    ns[NS_SCHEDULED] = -1.0
    ns[NS_SHIFT_LOGGED] = 0.0
    ns[NS_TWD_REF] = ns[NS_TWD_F]
    if kind == EV_TACK:
        ns[NS_TACKS] += 1.0
    else:
        ns[NS_GYBES] += 1.0
    ev[2] = kind
    ev[3] = why
    return kind


@njit(cache=True, error_model="numpy")
def leg_manoeuvre(ns, np_, obs, kind, ev, why):
    begin_manoeuvre(ns, np_, obs, EV_TACK if kind == LEG_BEAT else EV_GYBE, ev, why)
    return DEC_NONE
