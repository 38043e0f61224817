"""Hull outlines: a yacht's plan-view outline from LOA and beam, placed in the course frame, and contact tests.

**The outline** (``hull_polygon``) is a convex polygon of 9 points in the boat frame (x forward, y to
starboard, metres, the reference point at mid-length): the bow point, and on each side the shoulder, the
maximum beam, the quarter and the transom corner. Its half-breadths at fractions of LOA aft of the bow
(``STATIONS``) are a layline estimate [E] for a modern fin-keel racing yacht seen from above (the sheer
line): a fine bow, the maximum beam a little aft of mid-length and a wide transom, as the deck plans of
IACC yachts and of cruiser-racers of the YD-41's type are drawn. No source gives these fractions for the
two yachts in ``yacht/data``; they are chosen so that the outline is convex (half-breadth concave along
the length); its area is 0.774 LOA × beam, between the 0.5 of a rhombus and the 1.0 of a rectangle
(docs/rules.md §1). The outline errs on the full side: contact is judged on it, so a fuller bow is the
safer estimate.
Equipment in normal position (spinnaker pole, bowsprit, boom) is not part of the outline.

**The course frame**: x east, y north [m]; heading psi is a compass angle [rad], clockwise from north.
A boat-frame point (bx, by) of a boat at (x, y, psi) is at
``(x + bx sin psi + by cos psi, y + bx cos psi - by sin psi)``.

**Contact** is tested by the separating-axis theorem on the two convex outlines (two convex polygons do
not intersect if and only if their projections on one of their edge normals do not overlap); touching
outlines count as overlapping. ``distance`` is the least distance between two outlines (0 when they
overlap); ``touches_circle`` tests a hull against a mark of radius r. All functions here are compiled
and pure except ``hull_polygon``, which is built once per yacht in Python.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# (fraction of LOA aft of the bow, fraction of the half-beam) of the outline's stations [E], bow to transom
STATIONS = ((0.0, 0.0), (0.25, 0.80), (0.55, 1.00), (0.80, 0.93), (1.0, 0.70))
N_HULL = 2 * len(STATIONS) - 1  # points of an outline


def hull_polygon(loa, beam, ref_aft=0.0):
    """The hull outline in the boat frame, an (N_HULL, 2) float64 array (x forward, y to starboard) [m].

    ``loa``, ``beam``: length overall and maximum beam [m], both > 0. The reference point (the origin) is
    at mid-length on the centreline, moved ``ref_aft`` metres aft when the boat's state is referred to
    another point (e.g. the centre of gravity aft of mid-length: the outline moves forward by that much).
    The points run from the bow down the starboard side to the transom and back up the port side.
    """
    loa = float(loa)
    beam = float(beam)
    if not (loa > 0.0 and beam > 0.0 and math.isfinite(loa) and math.isfinite(beam)):
        raise ValueError(f"hull_polygon: loa={loa!r}, beam={beam!r}; expected finite lengths > 0 m")
    half = 0.5 * beam
    pts = []
    for s, h in STATIONS:  # starboard side, bow to transom
        pts.append((loa * (0.5 - s) + ref_aft, h * half))
    for s, h in reversed(STATIONS[1:]):  # port side, transom to shoulder
        pts.append((loa * (0.5 - s) + ref_aft, -h * half))
    return np.ascontiguousarray(np.array(pts, dtype=np.float64))


@njit(cache=True, error_model="numpy")
def place(poly, x, y, psi, out):
    """Write the boat-frame outline ``poly`` placed at (x, y) [m] with heading psi [rad] into ``out``."""
    s = math.sin(psi)
    c = math.cos(psi)
    for i in range(poly.shape[0]):
        bx = poly[i, 0]
        by = poly[i, 1]
        out[i, 0] = x + bx * s + by * c
        out[i, 1] = y + bx * c - by * s


@njit(cache=True, error_model="numpy")
def _axis_gap(pa, pb, nx, ny):
    """Gap between the projections of ``pa`` and ``pb`` on the unit axis (nx, ny): > 0 when apart."""
    amin, amax = extent(pa, nx, ny)
    bmin, bmax = extent(pb, nx, ny)
    return max(bmin - amax, amin - bmax)


@njit(cache=True, error_model="numpy")
def _edges_gap(pe, pa, pb, best):
    """The largest projected gap of ``pa`` and ``pb`` over the edge normals of ``pe`` (and ``best``)."""
    for i in range(pe.shape[0]):
        nx, ny, ok = sat_axis(pe, pe, i, 1.0, 0.0)
        if not ok:
            continue
        g = _axis_gap(pa, pb, nx, ny)
        if g > best:
            best = g
    return best


@njit(cache=True, error_model="numpy")
def separation(pa, pb):
    """Separating-axis gap of two convex outlines [m]: > 0 apart (a lower bound of their distance), <= 0 overlapping."""
    return _edges_gap(pb, pa, pb, _edges_gap(pa, pa, pb, -math.inf))


@njit(cache=True, error_model="numpy")
def _separated_by_edges(pe, pa, pb):
    """True as soon as one edge normal of ``pe`` separates ``pa`` and ``pb``."""
    for i in range(pe.shape[0]):
        nx, ny, ok = sat_axis(pe, pe, i, 1.0, 0.0)
        if ok and _axis_gap(pa, pb, nx, ny) > 0.0:
            return True
    return False


@njit(cache=True, error_model="numpy")
def overlap(pa, pb):
    """True when the convex outlines ``pa`` and ``pb`` (placed, (N, 2)) overlap or touch (separating-axis test,
    stopping at the first separating axis; the same answer as ``separation(pa, pb) <= 0``)."""
    return not (_separated_by_edges(pa, pa, pb) or _separated_by_edges(pb, pa, pb))


@njit(cache=True, error_model="numpy")
def point_segment_distance(px, py, ax, ay, bx, by):
    """Distance from the point (px, py) to the segment from (ax, ay) to (bx, by) [m]."""
    dx = bx - ax
    dy = by - ay
    ll = dx * dx + dy * dy
    t = 0.0
    if ll > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / ll
        t = min(1.0, max(0.0, t))
    qx = ax + t * dx - px
    qy = ay + t * dy - py
    return math.sqrt(qx * qx + qy * qy)


@njit(cache=True, error_model="numpy")
def _vertex_edge_min(pa, pb):
    """Least distance from a vertex of ``pa`` to an edge of ``pb``."""
    best = math.inf
    n = pb.shape[0]
    for i in range(pa.shape[0]):
        for k in range(n):
            j = (k + 1) % n
            d = point_segment_distance(pa[i, 0], pa[i, 1], pb[k, 0], pb[k, 1], pb[j, 0], pb[j, 1])
            if d < best:
                best = d
    return best


@njit(cache=True, error_model="numpy")
def distance(pa, pb):
    """Least distance between two convex outlines [m]; 0.0 when they overlap or touch.

    Between two disjoint convex polygons the least distance is reached at a vertex of one of them, so it is
    the least vertex-to-edge distance both ways; it is never less than the separating-axis gap (kept as a
    floor so that ``distance > 0`` exactly when ``overlap`` is False).
    """
    gap = separation(pa, pb)
    if gap <= 0.0:
        return 0.0
    d = min(_vertex_edge_min(pa, pb), _vertex_edge_min(pb, pa))
    return max(d, gap)


@njit(cache=True, error_model="numpy")
def contains(p, px, py):
    """True when the point (px, py) is inside or on the convex outline ``p`` (either winding)."""
    n = p.shape[0]
    pos = False
    neg = False
    for i in range(n):
        j = (i + 1) % n
        cr = (p[j, 0] - p[i, 0]) * (py - p[i, 1]) - (p[j, 1] - p[i, 1]) * (px - p[i, 0])
        if cr > 0.0:
            pos = True
        elif cr < 0.0:
            neg = True
        if pos and neg:
            return False
    return True


@njit(cache=True, error_model="numpy")
def point_distance(p, px, py):
    """Distance from the point (px, py) to the outline ``p`` [m]; 0.0 inside it."""
    if contains(p, px, py):
        return 0.0
    best = math.inf
    n = p.shape[0]
    for k in range(n):
        j = (k + 1) % n
        best = min(best, point_segment_distance(px, py, p[k, 0], p[k, 1], p[j, 0], p[j, 1]))
    return best


@njit(cache=True, error_model="numpy")
def touches_circle(p, cx, cy, r):
    """True when the outline ``p`` touches or overlaps the circle of centre (cx, cy) and radius r (a mark) [m]."""
    return point_distance(p, cx, cy) <= r


@njit(cache=True, error_model="numpy")
def extent(p, ux, uy):
    """(min, max) of the projections of the outline's points on the direction (ux, uy) [m]."""
    lo = math.inf
    hi = -math.inf
    for i in range(p.shape[0]):
        d = p[i, 0] * ux + p[i, 1] * uy
        lo = min(lo, d)
        hi = max(hi, d)
    return lo, hi


@njit(cache=True, inline="always", error_model="numpy")
def sat_axis(pa, pb, i, c, s):
    """Candidate separating axis ``i`` of ``pa`` and ``pb`` turned by the angle whose (cos, sin) is (c, s): the
    unit normal of pa's edge i (i < len(pa)) or of pb's edge i - len(pa), turned; ok False for an edge of no
    length."""
    na = pa.shape[0]
    if i < na:
        j = (i + 1) % na
        ex = pa[j, 0] - pa[i, 0]
        ey = pa[j, 1] - pa[i, 1]
    else:
        nb = pb.shape[0]
        k = i - na
        j = (k + 1) % nb
        ex0 = pb[j, 0] - pb[k, 0]
        ey0 = pb[j, 1] - pb[k, 1]
        ex = ex0 * c + ey0 * s
        ey = -ex0 * s + ey0 * c
    norm = math.sqrt(ex * ex + ey * ey)
    if norm == 0.0:
        return 0.0, 0.0, False
    return -ey / norm, ex / norm, True


@njit(cache=True, inline="always", error_model="numpy")
def turned_extent(p, ox, oy, c, s, dx, dy, ux, uy):
    """(min, max) of the projections on (ux, uy) of the outline turned about (ox, oy) by the angle whose
    (cos, sin) is (c, s) (clockwise) and moved by (dx, dy) [m]."""
    lo = math.inf
    hi = -math.inf
    for q in range(p.shape[0]):
        rx = p[q, 0] - ox
        ry = p[q, 1] - oy
        vx = ox + rx * c + ry * s + dx
        vy = oy - rx * s + ry * c + dy
        d = vx * ux + vy * uy
        lo = min(lo, d)
        hi = max(hi, d)
    return lo, hi


@njit(cache=True, error_model="numpy")
def aftmost(p, psi):
    """Position of the outline's aftmost point along the heading psi (its projection on (sin psi, cos psi)) [m]."""
    return extent(p, math.sin(psi), math.cos(psi))[0]


@njit(cache=True, error_model="numpy")
def foremost(p, psi):
    """Position of the outline's foremost point along the heading psi [m]."""
    return extent(p, math.sin(psi), math.cos(psi))[1]


@njit(cache=True, error_model="numpy")
def centroid(p):
    """Mean of the outline's points (x, y) [m] (the side tests of the rules measure from it)."""
    sx = 0.0
    sy = 0.0
    n = p.shape[0]
    for i in range(n):
        sx += p[i, 0]
        sy += p[i, 1]
    return sx / n, sy / n


@njit(cache=True, error_model="numpy")
def moved_separation(pa, pb, ox, oy, turn, dx, dy):
    """Separating-axis gap of ``pa`` and ``pb`` after ``pb`` is turned by ``turn`` [rad, + clockwise, i.e. to
    starboard] about (ox, oy) and then moved by (dx, dy) [m]; nothing is written (no scratch array).

    This is what the keep-clear tests need: where two outlines will be after a short prediction.
    """
    c = math.cos(turn)
    s = math.sin(turn)
    best = -math.inf
    for i in range(pa.shape[0] + pb.shape[0]):
        nx, ny, ok = sat_axis(pa, pb, i, c, s)
        if not ok:
            continue
        amin, amax = extent(pa, nx, ny)
        bmin, bmax = turned_extent(pb, ox, oy, c, s, dx, dy, nx, ny)
        g = max(bmin - amax, amin - bmax)
        if g > best:
            best = g
    return best
