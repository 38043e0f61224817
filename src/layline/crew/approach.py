"""The navigator's geometry of the next mark: the kind of leg, laylines to a mark, gate or line, and bearing
away (heading up) to pass a mark on its side.

Pure compiled functions of the compiled course (``layline.course``), the boat's position and the wind
(docs/crew.md, "Laylines to a mark" and "Gates and lines"); ``layline.crew.navigator`` calls them each
tick. Conventions as there: TWD where the wind comes from, compass radians; the tack sign s = +1 on
starboard, -1 on port.
"""

from __future__ import annotations

import math

from numba import njit

from layline.course import (
    W_AX,
    W_AY,
    W_BX,
    W_BY,
    W_PX,
    W_PY,
    W_RX,
    W_RY,
    W_SIDE,
    WP_MARK,
    _compass,
    line_end_margin,
    target_point,
)
from layline.crew.navstate import LEG_BEAT, LEG_REACH, LEG_RUN
from layline.laylines import track_line_intersection
from layline.units import DEG, wrap_pi

CLEAR = 0.2  # the clearance a boat wants to pass a mark by, in rounding offsets
PINCH = 5.0 * DEG  # the most a boat pinches (or sails low on a run) to fetch a mark it is short of [rad]
MAX_BEAR_OFF = 30.0 * DEG  # the most a boat bears away (heads up) to pass a mark on its side [rad]
# how far along her track a boat near a gate or line (the navigator's NEAR_MARK, 150 m) looks for it to cross
# it: a track at 35° to the gate's normal meets it 1.2 x 150 m on [m]
LINE_CROSS_REACH_M = 300.0


@njit("int64(float64, float64, float64, float64, int64)", cache=True, error_model="numpy")  # one specialisation
def leg_kind(rel, tu, td, margin, current):
    """Beat if the mark lies closer to the wind than the beating angle, run if further off than running."""
    a = abs(rel)
    if current == LEG_BEAT:
        if a < tu + margin:
            return LEG_BEAT
    elif current == LEG_RUN:
        if a > td - margin:
            return LEG_RUN
    if a < tu:
        return LEG_BEAT
    if a > td:
        return LEG_RUN
    return LEG_REACH


@njit(cache=True, error_model="numpy")
def fetches(rel, tack, theta, beat, margin):
    """Does a point at ``rel`` [rad] from the wind lie on the lay of ``tack`` (+1 starboard)? Beating, at
    least ``theta + margin`` off the wind on that tack's side (bear away to it); running, on that side
    and no further off than ``theta + margin`` (head up to it)."""
    a = -tack * rel
    if beat:
        return a >= theta + margin
    return 0.0 < a <= theta + margin


@njit(cache=True, error_model="numpy")
def crosses_line_ahead(course, j, x, y, cog, reach, margin):
    """Does the track ``cog`` [rad] from (x, y) cross line or gate j between its ends (at least ``margin``
    metres inside each), in the course's direction, within ``reach`` metres?"""
    w = course.wp
    if math.sin(cog) * w[j, W_RX] + math.cos(cog) * w[j, W_RY] <= 0.0:  # not toward the course side
        return False
    ex, ey = w[j, W_BX] - w[j, W_AX], w[j, W_BY] - w[j, W_AY]
    length = math.hypot(ex, ey)
    sa, lam, _, _ = track_line_intersection(w[j, W_AX], w[j, W_AY], math.atan2(ex, ey), x, y, cog)
    return 0.0 <= sa <= reach and margin <= lam <= length - margin


@njit(cache=True, error_model="numpy")
def _mark_frame(course, j):
    """Mark j's position M, its rounding ray r and the direction d = -side n (n: r turned 90°
    anticlockwise) along which the tack that rounds it moves: (mx, my, rx, ry, dx, dy)."""
    w = course.wp
    rx = w[j, W_RX]
    ry = w[j, W_RY]
    side = w[j, W_SIDE]
    return w[j, W_PX], w[j, W_PY], rx, ry, side * ry, -side * rx


@njit(cache=True, error_model="numpy")
def mark_layline(course, j, x, y, twd, s, theta, beat, off, margin, twd_now, a_track):
    """Tack (beating) or gybe (running) now for mark j, to leave it on its side? (docs/crew.md)

    Only one tack crosses the mark's rounding ray the right way (course.py): the one whose heading
    moves along d = -side n (n the ray turned 90° anticlockwise), starboard to a windward mark left to
    port. That tack lays P = M + off r, a point on the ray; the other tack tacks onto that lay. A boat on
    the rounding tack that will not fetch (its track at ``theta`` in the wind of the moment ``twd_now``
    crosses the ray less than CLEAR off beyond the mark) double-tacks while it is more than 3 off away:
    onto the other tack once that tack lays Q = M - 4 off d (beside the mark, on the side the rounding
    tack comes from) and, from there, clears the ray and the mark; closer, it pinches
    (``mark_bear_off``). Lays are judged from where the manoeuvre will have carried the boat: 2 off on
    along its track (``a_track`` off the wind). Aimed at the mark itself, a lay passes it on the wrong
    side as often as on the right one, and the boat has to come back round it.
    """
    mx, my, rx, ry, dx, dy = _mark_frame(course, j)
    o = -s  # the tack after the manoeuvre
    ho = twd - o * theta  # its heading
    # where the manoeuvre will have carried the boat: on along its track by about a length and a half
    hc = twd_now - s * a_track
    xa = x + 2.0 * off * math.sin(hc)
    ya = y + 2.0 * off * math.cos(hc)
    px = mx + off * rx
    py = my + off * ry
    rel_p = wrap_pi(_compass(px - xa, py - ya) - twd)
    if math.sin(ho) * dx + math.cos(ho) * dy > 0.0:
        return fetches(rel_p, o, theta, beat, margin)
    # does it fetch, at its sailing angle in the wind of the moment: does its track cross the ray at
    # least CLEAR off beyond the mark?
    sa, lam, _, _ = track_line_intersection(mx, my, math.atan2(rx, ry), x, y, twd_now - s * theta)
    if sa > 0.0 and lam >= CLEAR * off:
        return False
    if (x - mx) * (x - mx) + (y - my) * (y - my) < 9.0 * off * off:
        return False  # too close for a double tack: it pinches and shoots the mark
    rel_q = wrap_pi(_compass(mx - 4.0 * off * dx - xa, my - 4.0 * off * dy - ya) - twd)
    if not fetches(rel_q, o, theta, beat, margin):
        return False
    # and only if the other tack, from there, does not run into the ray or the mark (late, it would)
    sa, lam, _, _ = track_line_intersection(mx, my, math.atan2(rx, ry), xa, ya, ho)
    return not (sa > 0.0 and lam > -off)


@njit(cache=True, error_model="numpy")
def mark_bear_off(course, j, x, y, twd, s, a_track, beat, off):
    """The angle [rad] to bear away (> 0 beating) or head up (< 0 running) near waypoint j. A gate or a
    line: to steer for its aim point once overstood. A mark (``mark_layline``): on the tack that rounds
    it, to steer for P once overstood, or to pinch by up to PINCH to clear the mark when short; on the
    other tack, short of the mark, to pass it on its side through E = M - off d instead of crossing the
    ray the wrong way (it tacks round the mark as soon as the rounding tack lays P). 0 when the track
    already does. ``twd``: the wind of the moment; ``a_track``: the track's angle off it."""
    if course.kind[j] != WP_MARK:  # a gate or a line: steer for its aim point
        if j > 0 and crosses_line_ahead(course, j, x, y, twd - s * a_track, LINE_CROSS_REACH_M,
                                        line_end_margin(course, j)):
            # the track crosses it where she would aim already (the start line keeps its aim points,
            # docs/crew.md "Gates and lines"). Steering for the nearest point, dead
            # downwind of a boat running at a gate, swung her target to and fro by 30° each side of it, and
            # a gybe made there did not end for 45 s (the helmsman's turn never settled; it was called off)
            return 0.0
        ax, ay = target_point(course, j, x, y)
        a_aim = -s * wrap_pi(_compass(ax - x, ay - y) - twd)  # its angle off the wind on this tack's side
        if a_aim < 0.0:
            # on the other tack's side: beating, the tack rule takes it; running, sail as deep as dead
            # downwind until the gybe rule does
            return 0.0 if beat else min(math.pi - a_track, MAX_BEAR_OFF)
        extra = a_aim - a_track
        if beat:  # overstood: bear away for it; short: pinch a little
            return min(max(extra, -PINCH), MAX_BEAR_OFF)
        return min(max(extra, -MAX_BEAR_OFF), MAX_BEAR_OFF)  # running: head up or sail deeper for it
    mx, my, rx, ry, dx, dy = _mark_frame(course, j)
    h = twd - s * a_track  # the track's direction
    if math.sin(h) * dx + math.cos(h) * dy > 0.0:  # the tack that rounds it
        extra = -s * wrap_pi(_compass(mx + off * rx - x, my + off * ry - y) - twd) - a_track
        if (beat and extra < 0.0) or (not beat and extra > 0.0):
            # short of P: pinch by up to PINCH (running: sail deeper, by up to MAX_BEAR_OFF) to clear the
            # mark by CLEAR off
            cx = mx + CLEAR * off * rx
            cy = my + CLEAR * off * ry
            extra = -s * wrap_pi(_compass(cx - x, cy - y) - twd) - a_track
            if beat:
                return max(min(extra, 0.0), -PINCH)
            return min(max(extra, 0.0), MAX_BEAR_OFF, math.pi - a_track)
        return min(max(extra, -MAX_BEAR_OFF), MAX_BEAR_OFF)
    up = (x - mx) * math.sin(twd) + (y - my) * math.cos(twd)
    if (beat and up >= 0.0) or (not beat and up <= 0.0):
        return 0.0  # past the mark
    extra = -s * wrap_pi(_compass(mx - off * dx - x, my - off * dy - y) - twd) - a_track
    if (beat and extra <= 0.0) or (not beat and extra >= 0.0):
        return 0.0
    return min(max(extra, -MAX_BEAR_OFF), MAX_BEAR_OFF)


@njit(cache=True, error_model="numpy")
def onto_rounding_tack(course, j, s, theta, twd_now):
    """Would a tack now put the boat on the tack that rounds mark j (docs/crew.md)? Close to the mark a
    navigator leaves that tack to the layline call, which makes it where it lays the mark with its
    overstand margin: tacked onto on a header short of the layline, the rounding tack does not fetch,
    and two more tacks to round cost more than the shift gains so close to the mark."""
    _, _, _, _, dx, dy = _mark_frame(course, j)
    ho = twd_now + s * theta  # the track of the other tack
    return math.sin(ho) * dx + math.cos(ho) * dy > 0.0
