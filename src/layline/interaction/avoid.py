"""Seeing another boat coming: closest approach at constant velocities and the turn that keeps clear.

What a crew judges by eye before a crossing (docs/crew.md, keeping clear): where the two boats will be
closest if both hold their course and speed, and how far it would have to bear away, or head up, to pass
the other by a margin. Plane kinematics in the course frame (x east, y north, headings compass radians);
pure and compiled, for the race kernel's interaction phase (``kernel.lockstep``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TURN_STEP = 2.0 * math.pi / 180.0  # the turns a crew considers, in steps of this [rad]
# the sines and cosines of the turns k TURN_STEP (k = 0..90, up to half a circle) and of their halves, and the
# chord factor sin(h)/h of the half turn h: the crews' searches over turns (``turn_to_clear``, ``best_turn``)
# take them from here and turn the heading by the angle-sum formulae (a search was most of the rules' time,
# five sines and cosines per turn tried)
N_TABLE = 91
_K = np.arange(N_TABLE) * TURN_STEP
SIN_T = np.sin(_K)
COS_T = np.cos(_K)
SIN_H = np.sin(0.5 * _K)
COS_H = np.cos(0.5 * _K)
SINC_H = np.ones(N_TABLE)
SINC_H[1:] = SIN_H[1:] / (0.5 * _K[1:])


@njit(cache=True, error_model="numpy")
def closest_approach(rx, ry, vx, vy, horizon):
    """Time [s] in [0, horizon] and distance [m] of the closest approach of a point at (rx, ry) relative
    to us moving at (vx, vy) relative to us."""
    vv = vx * vx + vy * vy
    t = -(rx * vx + ry * vy) / vv if vv > 1e-12 else 0.0
    if t < 0.0:
        t = 0.0
    elif t > horizon:
        t = horizon
    dx = rx + vx * t
    dy = ry + vy * t
    return t, math.sqrt(dx * dx + dy * dy)


@njit(cache=True, error_model="numpy")
def astern_of(px, py, ox, oy, ohdg):
    """How far (x, y) is ahead of the point (ox, oy) along the heading ``ohdg`` [m] (< 0: astern)."""
    return (px - ox) * math.sin(ohdg) + (py - oy) * math.cos(ohdg)


@njit(cache=True, error_model="numpy")
def turned_approach(x, y, speed, hdg, turn, ox, oy, ovx, ovy, horizon, rate):
    """The closest approach (time [s], distance [m], and our and the other's positions then) within
    ``horizon`` when we turn by ``turn`` [rad] (+ clockwise) at ``rate`` [rad/s] (her helmsman's turn rate,
    from the navigator's parameters) and then hold the new heading at our speed, the other boat holding its
    course and speed. The turn takes |turn| / rate, along an arc whose chord is taken as one straight leg
    (heading hdg + turn/2, length speed * tau * sinc(turn/2)): a crew that judged a big bear-away as if it
    were made at once found herself closer than she thought, or sailing onto a boat to leeward she meant to
    pass astern of.

    This is the approach for any turn; the crews' searches in the race kernel take ``turned_step``, the same
    for the turns k TURN_STEP from tables (tests hold the two together)."""
    tau = min(abs(turn) / rate, horizon)
    half = 0.5 * turn
    chord = speed * (math.sin(half) / half if abs(half) > 1e-9 else 1.0)
    cx = chord * math.sin(hdg + half)  # the mean velocity over the turn
    cy = chord * math.cos(hdg + half)
    return _two_legs(x, y, cx, cy, speed * math.sin(hdg + turn), speed * math.cos(hdg + turn), tau, ox, oy, ovx, ovy,
                     horizon)


@njit(cache=True, error_model="numpy")
def _two_legs(x, y, cx, cy, vx, vy, tau, ox, oy, ovx, ovy, horizon):
    """``turned_approach`` from its legs: (cx, cy) our mean velocity over the turn, which lasts tau, then
    (vx, vy) on the new heading."""
    t1, d1 = closest_approach(ox - x, oy - y, ovx - cx, ovy - cy, tau)
    # after the turn, from where both boats are then
    x2 = x + cx * tau
    y2 = y + cy * tau
    ox2 = ox + ovx * tau
    oy2 = oy + ovy * tau
    t2, d2 = closest_approach(ox2 - x2, oy2 - y2, ovx - vx, ovy - vy, horizon - tau)
    if tau > 0.0 and d1 < d2:
        return t1, d1, x + cx * t1, y + cy * t1, ox + ovx * t1, oy + ovy * t1
    return tau + t2, d2, x2 + vx * t2, y2 + vy * t2, ox2 + ovx * t2, oy2 + ovy * t2


@njit(cache=True, error_model="numpy")
def turned_step(x, y, speed, sh, ch, k, ox, oy, ovx, ovy, horizon, rate):
    """``turned_approach`` for the turn k TURN_STEP (k an integer, |k| < N_TABLE; + clockwise), the heading given
    by its sine and cosine (sh, ch): the turn's sines and cosines from the tables, the turned heading's by the
    angle-sum formulae (the same approach as ``turned_approach`` to within rounding)."""
    i = abs(k)
    sg = 1.0 if k >= 0 else -1.0
    tau = min(abs(k * TURN_STEP) / rate, horizon)
    chord = speed * SINC_H[i]
    sa = sg * SIN_H[i]
    ca = COS_H[i]
    st = sg * SIN_T[i]
    ct = COS_T[i]
    return _two_legs(x, y, chord * (sh * ca + ch * sa), chord * (ch * ca - sh * sa), speed * (sh * ct + ch * st),
                     speed * (ch * ct - sh * st), tau, ox, oy, ovx, ovy, horizon)


@njit(cache=True, error_model="numpy")
def turn_to_clear(x, y, speed, hdg, ox, oy, ovx, ovy, ohdg, margin, horizon, direction, max_turn, astern, rate):
    """The least turn [rad] (>= 0) toward ``direction`` (+1 clockwise, -1 anticlockwise) after which,
    turning at ``rate`` and then at our speed on the new heading, the other boat holding its course
    and speed, the closest approach within ``horizon`` is at least ``margin`` [m]; with ``astern``, also
    passing astern of the other (its position at our closest approach ahead of ours along its heading).
    NaN if no turn up to ``max_turn`` does. 0 when the present heading already does."""
    n = min(int(max_turn / TURN_STEP + 1e-9) + 1, N_TABLE)  # max_turn itself too (60/2 is 29.99...)
    sh = math.sin(hdg)
    ch = math.cos(hdg)
    sg = 1 if direction > 0.0 else -1
    for i in range(n):
        _, d, px, py, qx, qy = turned_step(x, y, speed, sh, ch, sg * i, ox, oy, ovx, ovy, horizon, rate)
        if d < margin:
            continue
        if astern:
            # at the closest approach: are we behind the other boat, along its heading?
            if astern_of(px, py, qx, qy, ohdg) > 0.0:
                continue
        return i * TURN_STEP
    return math.nan


@njit(cache=True, error_model="numpy")
def best_turn(x, y, speed, hdg, others, n_others, horizon, max_turn, rate):
    """The turn [rad] (+ clockwise) within +-``max_turn`` that keeps us furthest from the nearest of the boats
    ``others[:n_others]`` (rows: x, y, vx, vy [m, m/s]) at the closest approach within ``horizon`` (turning
    at ``rate``), when no turn clears them by the margin (``turn_to_clear`` NaN both ways): the best a crew
    can do. Judged against one of them at a time, a crew squeezed between two boats turned away from each in
    turn, towards the other."""
    n = min(int(max_turn / TURN_STEP + 1e-9), N_TABLE - 1)
    sh = math.sin(hdg)
    ch = math.cos(hdg)
    best = 0.0
    best_d = -1.0
    for i in range(-n, n + 1):
        d = math.inf
        for k in range(n_others):
            _, dk, _, _, _, _ = turned_step(x, y, speed, sh, ch, i, others[k, 0], others[k, 1], others[k, 2],
                                            others[k, 3], horizon, rate)
            d = min(d, dk)
        if d > best_d + 1e-9 or (abs(d - best_d) <= 1e-9 and abs(i * TURN_STEP) < abs(best)):
            best_d = d
            best = i * TURN_STEP
    return best
