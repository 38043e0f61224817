"""Course geometry: rounding detection, line crossings with interpolated times, laylines, bearings.

Property tests (hypothesis) on synthetic tracks: arcs round a mark, grazing touches of the rounding ray,
passing on the wrong side, several waypoints passed within one step, and the crossing time recovered
from the fraction of the step.
"""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from layline.course import (
    advance,
    bearing_distance,
    build_course,
    course_from_waypoints,
    crossing,
)
from layline.laylines import (
    distance_to_layline,
    gybe_headings,
    layline_headings,
    layline_offset,
    track_line_intersection,
)

DEG = math.pi / 180
settings.register_profile("course", max_examples=150, deadline=None)
settings.load_profile("course")


def sail(course, track, target=0, debt=0):
    """Run ``advance`` along a polyline; returns (target, debt, list of (segment index, frac) passings)."""
    events = []
    for i in range(len(track) - 1):
        (x0, y0), (x1, y1) = track[i], track[i + 1]
        target, debt, passed, frac = advance(course.model, target, debt, x0, y0, x1, y1)
        if passed:
            events.append((i, passed, frac))
    return target, debt, events


def one_mark_course(mx, my, approach, turn, side):
    """start line -> one mark at (mx, my) reached on heading ``approach`` and left on ``approach + turn``
    (radians, compass) -> a finish line 500 m further. Returns the course."""
    a = np.array([math.sin(approach), math.cos(approach)])
    b = np.array([math.sin(approach + turn), math.cos(approach + turn)])
    m = np.array([mx, my])
    s = m - 800.0 * a
    f = m + 500.0 * b
    perp_a = np.array([a[1], -a[0]])
    perp_b = np.array([b[1], -b[0]])
    return course_from_waypoints(
        [
            ("line", s - 50 * perp_a, s + 50 * perp_a, "start"),
            ("mark", m, side, "mark"),
            ("line", f - 50 * perp_b, f + 50 * perp_b, "finish"),
        ]
    )


def arc(mx, my, radius, start_angle, sweep, n):
    """A polyline on a circle round (mx, my); math angles (anticlockwise from east) [rad]."""
    ang = start_angle + sweep * np.linspace(0.0, 1.0, n)
    return list(zip(mx + radius * np.cos(ang), my + radius * np.sin(ang), strict=True))


# --- rounding ---------------------------------------------------------------------------------------------


@given(
    mx=st.floats(-2000, 2000),
    my=st.floats(-2000, 2000),
    approach=st.floats(0, 2 * math.pi),
    turn_deg=st.floats(-150, 150),
    radius=st.floats(5.0, 80.0),
    n=st.integers(3, 60),
    side=st.sampled_from(["port", "starboard"]),
)
def test_arc_round_the_mark_the_right_way_rounds_it_once(mx, my, approach, turn_deg, radius, n, side):
    """A boat circling the mark one full turn in the mark's sense rounds it exactly once (in whatever
    number of steps, however coarse); the same track sailed the other way round does not (it owes a turn)."""
    course = one_mark_course(mx, my, approach, turn_deg * DEG, side)
    sense = 1.0 if side == "port" else -1.0  # port: anticlockwise
    r = course.model.wp[1, 5:7]
    ray_angle = math.atan2(r[1], r[0])
    start = ray_angle - sense * 0.7  # start before the ray, go once round
    track = arc(mx, my, radius, start, sense * 2 * math.pi * 0.999, n)
    target, debt, events = sail(course, track, target=1)
    assert (target, debt) == (2, 0) and len(events) == 1
    back = arc(mx, my, radius, start, -sense * 2 * math.pi * 0.999, n)
    target, debt, events = sail(course, back, target=1)
    assert target == 1 and debt == 1 and not events


@given(d=st.floats(0.5, 300), a=st.floats(0.5, 300), b=st.floats(-300, 300), c=st.floats(0.5, 300))
def test_grazing_the_rounding_ray(d, a, b, c):
    """Windward mark to port, wind from north: the rounding ray points north exactly. A track that touches
    the ray (a vertex exactly on it) and goes back has not rounded; touching and going on rounds once;
    touching from the wrong side and going back leaves no debt."""
    course = build_course({"kind": "windward_leeward", "leg_nm": 1.0, "laps": 1})
    m = course.model.wp[1]
    mx, my = m[7], m[8]
    assert tuple(course.model.wp[1, 5:7]) == (0.0, 1.0)
    touch = (mx, my + d)
    t, debt, ev = sail(course, [(mx + a, my + b), touch, (mx + c, my + b)], target=1)
    assert (t, debt, ev) == (1, 0, [])
    t, debt, ev = sail(course, [(mx + a, my + b), touch, (mx - c, my + b)], target=1)
    assert (t, debt) == (2, 0) and [e[0] for e in ev] == [1]
    t, debt, ev = sail(course, [(mx - a, my + b), touch, (mx - c, my + b)], target=1)
    assert (t, debt, ev) == (1, 0, [])


def test_passing_the_windward_mark_on_the_wrong_side_is_not_rounding():
    """Coming up west of a port-rounding windward mark and bearing away round it clockwise leaves it to
    starboard: not rounded, one turn owed; going back round it anticlockwise twice makes it good."""
    course = build_course({"kind": "windward_leeward", "leg_nm": 1.0, "laps": 1})
    mx, my = course.model.wp[1, 7:9]
    wrong = [(mx - 30, my - 200), (mx - 30, my + 20), (mx + 30, my + 20), (mx + 30, my - 300)]
    t, debt, ev = sail(course, wrong, target=1)
    assert (t, debt, ev) == (1, 1, [])
    loops = arc(mx, my, 40.0, -math.pi / 2, 4 * math.pi * 0.99, 40)  # twice round anticlockwise
    t, debt, ev = sail(course, [wrong[-1]] + loops, target=t, debt=debt)
    assert (t, debt) == (2, 0)


@given(x=st.floats(1.0, 45.0), y0=st.floats(-60, -1), y1=st.floats(301, 600))
def test_several_waypoints_in_one_step(x, y0, y1):
    """Start line at y = 0, two port marks passed straight at y = 100 and 200, finish at y = 300: one long
    step up the right side passes all four in order; the finish fraction is where y = 300."""
    course = course_from_waypoints(
        [
            ("line", (-50.0, 0.0), (50.0, 0.0), "start"),
            ("mark", (0.0, 100.0), "port", "m1"),
            ("mark", (0.0, 200.0), "port", "m2"),
            ("line", (-50.0, 300.0), (50.0, 300.0), "finish"),
        ]
    )
    target, debt, passed, frac = advance(course.model, 0, 0, x, y0, x, y1)
    assert (target, debt, passed) == (4, 0, 4)
    assert frac == pytest.approx((300.0 - y0) / (y1 - y0), rel=1e-12)
    # up the wrong (left) side: the start, then the first port mark is not passed
    target, debt, passed, frac = advance(course.model, 0, 0, -x, y0, -x, y1)
    assert (target, passed) == (1, 1)
    assert frac == pytest.approx(-y0 / (y1 - y0), rel=1e-12)


def test_windward_leeward_lap_and_its_mirror_image():
    """Invariant: a track round a port-rounding course, mirrored east-west, rounds the mirrored
    (starboard-rounding) course in the same steps."""
    spec = {"kind": "windward_leeward", "leg_nm": 0.5, "laps": 2, "leeward": "mark", "leeward_offset_nm": 0.1}
    port = build_course(spec)
    stbd = build_course({**spec, "rounding": "starboard"})
    wx, wy = port.model.wp[1, 7:9]
    lx, ly = port.model.wp[2, 7:9]
    track = [(0.0, -50.0), (10.0, 50.0), (300.0, 400.0), (-200.0, 700.0)]  # start, beat
    track += [(20.0, wy - 30), (20.0, wy + 20), (-20.0, wy + 20), (-20.0, wy - 100)]  # windward to port
    track += [
        (-20.0, ly + 20),
        (-20.0, ly - 20),
        (20.0, ly - 20),
        (20.0, ly + 60),
    ]  # leeward to port (left turn)
    track += [
        (20.0, wy - 30),
        (20.0, wy + 20),
        (-20.0, wy + 20),
        (-20.0, 0.0),
        (-20.0, -30.0),
    ]  # 2nd lap, finish
    t, debt, ev = sail(port, track)
    assert (t, debt) == (port.n_waypoints, 0) and sum(e[1] for e in ev) == 5
    mirror = [(-x, y) for x, y in track]
    t2, debt2, ev2 = sail(stbd, mirror)
    assert (t2, debt2, ev2) == (t, debt, ev)
    t3, _, _ = sail(port, mirror)
    assert t3 < port.n_waypoints  # the mirrored track does not get round the port course


# --- line crossings and times -------------------------------------------------------------------------


@given(
    cx=st.floats(-3000, 3000),
    cy=st.floats(-3000, 3000),
    line_dir=st.floats(0, 2 * math.pi),
    length=st.floats(20, 500),
    u=st.floats(0.01, 0.99),
    speed=st.floats(0.5, 12.0),
    cross_deg=st.floats(-80, 80),
    t_star=st.floats(0.0, 900.0),
    dt=st.floats(0.01, 2.0),
    t0=st.floats(-50.0, -0.1),
)
def test_interpolated_finish_time(cx, cy, line_dir, length, u, speed, cross_deg, t_star, dt, t0):
    """A boat at constant velocity crosses the finish at t*; stepping with dt and interpolating with the
    step fraction recovers t* (DESIGN §3.6: the finish time is interpolated inside the step)."""
    e = np.array([math.sin(line_dir), math.cos(line_dir)])
    a = np.array([cx, cy])
    b = a + length * e
    n_dir = np.array([-e[1], e[0]])
    start = a - 400.0 * n_dir  # start line well before, same orientation
    course = course_from_waypoints([("line", start, start + length * e, "start"), ("line", a, b, "finish")])
    n_course = course.model.wp[1, 5:7]
    c = a + u * (b - a)
    h = cross_deg * DEG
    v = speed * (math.cos(h) * n_course + math.sin(h) * e)
    steps = int(math.ceil((t_star - t0) / dt)) + 3
    t_found = None
    for k in range(steps):
        ta, tb = t0 + k * dt, t0 + (k + 1) * dt
        pa, pb = c + v * (ta - t_star), c + v * (tb - t_star)
        target, debt, passed, frac = advance(course.model, 1, 0, pa[0], pa[1], pb[0], pb[1])
        if passed:
            t_found = ta + frac * dt
            break
    assert t_found is not None
    assert t_found == pytest.approx(t_star, abs=1e-6 * max(1.0, dt))


def test_crossing_the_finish_backwards_or_outside_the_line_does_not_finish():
    course = course_from_waypoints(
        [("line", (-50.0, 0.0), (50.0, 0.0), "start"), ("line", (-50, 500), (50, 500), "f")]
    )
    assert crossing(course.model, 1, 0.0, 510.0, 0.0, 490.0)[0] == -1  # backwards
    assert crossing(course.model, 1, 60.0, 490.0, 60.0, 510.0)[0] == 0  # outside the ends
    assert crossing(course.model, 1, 50.0, 490.0, 50.0, 510.0) == (1, 0.5)  # at an end: counts


# --- laylines and bearings ---------------------------------------------------------------------------------


def test_layline_reference_geometry():
    """North wind, 90° tacking angle, mark at the origin: a port-tack boat (heading 45°) 1000 m straight
    downwind of the mark meets the starboard layline at (500, -500) after 707.1 m."""
    ps, pp = layline_headings(0.0, 90 * DEG)
    assert (ps / DEG, pp / DEG) == pytest.approx((315.0, 45.0))
    s, ix, iy = distance_to_layline(0.0, 0.0, 0.0, 90 * DEG, 1, 0.0, -1000.0, pp)
    assert (s, ix, iy) == pytest.approx((1000 / math.sqrt(2), 500.0, -500.0))
    gs, gp = gybe_headings(0.0, 90 * DEG)
    assert (gs / DEG, gp / DEG) == pytest.approx((225.0, 135.0))  # starboard gybe heads SW in a northerly


@given(
    mx=st.floats(-2000, 2000),
    my=st.floats(-2000, 2000),
    twd=st.floats(0, 2 * math.pi),
    tack_deg=st.floats(60, 120),
    dist=st.floats(100, 3000),
    off=st.floats(-0.9, 0.9),
)
def test_layline_intersection_properties(mx, my, twd, tack_deg, dist, off):
    """From a point inside the laylines, a boat on port meets the starboard layline at a point from which
    the starboard close-hauled heading fetches the mark; the offset is positive inside, 0 on the line,
    negative once overstood. Same with the tacks swapped."""
    th = tack_deg * DEG
    ps, pp = layline_headings(twd, th)
    down = np.array([-math.sin(twd), -math.cos(twd)])
    right = np.array([math.cos(twd), -math.sin(twd)])
    half = dist * math.tan(th / 2)  # half-width of the layline cone at that distance
    p = np.array([mx, my]) + dist * down + off * half * right
    for tack, heading, other in ((1, pp, ps), (-1, ps, pp)):
        s, ix, iy = distance_to_layline(mx, my, twd, th, tack, p[0], p[1], heading)
        assert s > 0
        assert (ix, iy) == pytest.approx(
            (p[0] + s * math.sin(heading), p[1] + s * math.cos(heading)), abs=1e-6
        )
        bearing, _ = bearing_distance_point(ix, iy, mx, my)
        assume(math.hypot(ix - mx, iy - my) > 1e-3)
        assert math.remainder(bearing - other, 2 * math.pi) == pytest.approx(0.0, abs=1e-7)
        assert layline_offset(mx, my, twd, th, tack, p[0], p[1]) > 0
        assert layline_offset(mx, my, twd, th, tack, ix, iy) == pytest.approx(0.0, abs=1e-6)
        beyond = (ix + 50 * math.sin(heading), iy + 50 * math.cos(heading))
        assert layline_offset(mx, my, twd, th, tack, *beyond) < 0


def bearing_distance_point(x, y, tx, ty):
    b = math.atan2(tx - x, ty - y) % (2 * math.pi)
    return b, math.hypot(tx - x, ty - y)


def test_track_parallel_to_the_layline_never_meets_it():
    s, lam, ix, iy = track_line_intersection(0.0, 0.0, 0.3, 10.0, -50.0, 0.3)
    assert math.isinf(s) and math.isnan(ix)


def test_bearing_and_distance_to_marks_and_lines():
    course = build_course({"kind": "windward_leeward", "leg_nm": 1.0, "twd_deg": 90.0, "laps": 2})
    b, d = bearing_distance(course.model, 1, 0.0, 0.0)  # windward mark straight upwind (east)
    assert (b / DEG, d) == pytest.approx((90.0, 1852.0))
    gx, gy = course.model.wp[2, 7:9]
    # an easterly: the gate runs north-south, 0.05 nm wide; a gate's target is its nearest point, but
    # at least 25 m (at most a quarter of its width) inside its ends, so that a boat passes through it
    b, d = bearing_distance(course.model, 2, gx + 500.0, gy + 20.0)
    assert (b / DEG, d) == pytest.approx((270.0, 500.0))
    half = 0.025 * 1852.0
    inner = half - min(25.0, 0.5 * half)  # the aim point's distance from the middle
    b, d = bearing_distance(course.model, 2, gx + 30.0, gy + half + 40.0)  # beyond its north end
    far = half + 40.0 - inner
    assert d == pytest.approx(math.hypot(30.0, far))
    assert b / DEG == pytest.approx(180.0 + math.degrees(math.atan2(30.0, far)))


def test_a_finish_crossed_backwards_first_finishes_at_the_next_crossing_from_the_course_side():
    """RRS Definitions, Finish: a boat finishes when it crosses the finishing line from the course side;
    having crossed it the other way before (round one end, back through it) owes nothing. A gate or a
    mark still keeps the debt (the string rule)."""
    course = course_from_waypoints(
        [("line", (-50.0, 0.0), (50.0, 0.0), "start"), ("line", (-50.0, 300.0), (50.0, 300.0), "finish")]
    )
    # round the finish line's east end to its far side, back through it (the wrong way), then through it
    track = [(0.0, 250.0), (80.0, 290.0), (80.0, 320.0), (0.0, 320.0), (0.0, 280.0), (10.0, 310.0)]
    t, debt, ev = sail(course, track, target=1)
    assert (t, debt) == (2, 0) and [e[0] for e in ev] == [4]
    gate = course_from_waypoints(
        [("line", (-50.0, 0.0), (50.0, 0.0), "start"), ("gate", (-50.0, 300.0), (50.0, 300.0), "gate"),
         ("line", (-50.0, 600.0), (50.0, 600.0), "finish")]
    )
    t, debt, ev = sail(gate, track, target=1)
    assert (t, debt, ev) == (1, 0, [])  # through the gate the wrong way, then back: paid off, not passed
