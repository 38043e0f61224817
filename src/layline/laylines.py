"""Layline geometry: close-hauled and downwind headings, where a track meets a line, the distance to a layline.

Laylines: for wind direction twd and tacking angle theta (the angle turned through in a tack), the
close-hauled headings are twd - theta/2 on starboard (wind over starboard, TWA = +theta/2) and
twd + theta/2 on port. The layline of a tack is the line through the mark along which a boat on that
tack fetches it.

Pure compiled functions of positions [m] and angles [rad] (compass: 0 north, clockwise), split out of
``layline.course`` (the waypoints and their passings); the navigator's mark approaches use them
(``layline.crew.approach``).
"""

import math

from numba import njit

_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def layline_headings(twd, tack_angle):
    """Close-hauled headings [rad] (starboard, port) for wind from twd [rad] and a tacking angle [rad]."""
    s = twd - 0.5 * tack_angle
    p = twd + 0.5 * tack_angle
    return s - _TWO_PI * math.floor(s / _TWO_PI), p - _TWO_PI * math.floor(p / _TWO_PI)


@njit(cache=True)
def gybe_headings(twd, gybe_angle):
    """Downwind headings [rad] (starboard, port) for a gybing angle [rad] (the angle turned in a gybe)."""
    return layline_headings(twd + math.pi, -gybe_angle)


@njit(cache=True)
def track_line_intersection(mx, my, psi_line, x, y, heading):
    """Where a boat at (x, y) on ``heading`` meets the line through (mx, my) with direction psi_line.

    Returns (s, lam, ix, iy): s [m] along the track (negative: behind the boat; inf: parallel), lam [m]
    along the line from the mark (negative: before the mark, where boats approach it on that line).
    """
    e1x = math.sin(heading)
    e1y = math.cos(heading)
    e2x = math.sin(psi_line)
    e2y = math.cos(psi_line)
    den = e1x * e2y - e1y * e2x
    if abs(den) < 1e-12:
        return math.inf, math.inf, math.nan, math.nan
    dx = mx - x
    dy = my - y
    s = (dx * e2y - dy * e2x) / den
    lam = (dx * e1y - dy * e1x) / den
    return s, lam, x + s * e1x, y + s * e1y


@njit(cache=True)
def distance_to_layline(mx, my, twd, tack_angle, tack, x, y, heading):
    """Distance [m] a boat at (x, y) sails on ``heading`` to the layline of ``tack`` (+1 starboard, -1 port).

    A boat on port reaches the starboard layline where it would tack to fetch the mark. Returns (s, ix, iy);
    s < 0: the layline is behind (the boat has overstood it); inf: parallel.
    """
    ps, pp = layline_headings(twd, tack_angle)
    s, lam, ix, iy = track_line_intersection(mx, my, ps if tack > 0 else pp, x, y, heading)
    return s, ix, iy


@njit(cache=True)
def layline_offset(mx, my, twd, tack_angle, tack, x, y):
    """Signed perpendicular distance [m] from (x, y) to the layline of ``tack``: > 0 inside (not reached),
    < 0 beyond it (overstood). Inside is the side of the wind axis through the mark, downwind of it."""
    ps, pp = layline_headings(twd, tack_angle)
    psi = ps if tack > 0 else pp
    ex = math.sin(psi)
    ey = math.cos(psi)
    # a reference point inside both laylines: straight downwind of the mark
    rx = mx - math.sin(twd)
    ry = my - math.cos(twd)
    side_ref = (rx - mx) * ey - (ry - my) * ex
    d = (x - mx) * ey - (y - my) * ex
    return d if side_ref > 0.0 else -d
