"""Hull outlines and contact (interaction.hull): the outline's dimensions, placement in the course frame, and
the contact geometry's invariants (DESIGN §10: symmetry, translation/rotation invariance, port/starboard
mirror) as hypothesis property tests, plus hand-built cases with the YD-41 and the ACC-V5
(LOA/beam from src/layline/yacht/data/*.toml).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from layline.interaction import hull as H
from layline.yacht.params import load_yacht

DEG = math.pi / 180.0
settings.register_profile("hull", max_examples=200, deadline=None)
settings.load_profile("hull")


def _dims(name):
    y = load_yacht(name)
    return y.hull.loa, y.hull.bmax


YD41 = _dims("yd41")
ACC = _dims("acc-v5")
OUT_YD = H.hull_polygon(*YD41)
OUT_ACC = H.hull_polygon(*ACC)


def placed(poly, x, y, psi):
    out = np.empty_like(poly)
    H.place(poly, x, y, psi, out)
    return out


def test_yacht_dimensions_are_the_files():
    assert YD41 == (12.5, 4.2)
    assert ACC == (24.0, 4.1)


@pytest.mark.parametrize("dims", [YD41, ACC])
def test_outline_has_the_yachts_length_and_beam_and_is_convex(dims):
    loa, beam = dims
    p = H.hull_polygon(loa, beam)
    assert p.shape == (H.N_HULL, 2)
    assert p[:, 0].max() - p[:, 0].min() == pytest.approx(loa)
    assert p[:, 1].max() - p[:, 1].min() == pytest.approx(beam)
    # reference point at mid-length: bow at +L/2, transom at -L/2, symmetric about the centreline
    assert p[:, 0].max() == pytest.approx(loa / 2) and p[:, 0].min() == pytest.approx(-loa / 2)
    assert sorted(p[:, 1]) == pytest.approx(sorted(-p[:, 1]))
    # convex: every turn along the outline has the same sign
    d = np.roll(p, -1, axis=0) - p
    cross = d[:, 0] * np.roll(d, -1, axis=0)[:, 1] - d[:, 1] * np.roll(d, -1, axis=0)[:, 0]
    assert np.all(cross < 0) or np.all(cross > 0)
    area = 0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))
    assert area == pytest.approx(0.77425 * loa * beam)


def test_reference_point_can_be_moved_aft():
    p = H.hull_polygon(12.5, 4.2, ref_aft=0.5)
    assert p[:, 0].max() == pytest.approx(6.75) and p[:, 0].min() == pytest.approx(-5.75)


@pytest.mark.parametrize("loa, beam", [(0.0, 4.0), (12.0, -1.0), (math.nan, 4.0), (12.0, math.inf)])
def test_bad_dimensions_name_the_values(loa, beam):
    with pytest.raises(ValueError, match="loa=.*beam="):
        H.hull_polygon(loa, beam)


@pytest.mark.parametrize("psi_deg, bow", [(0, (0, 1)), (90, (1, 0)), (180, (0, -1)), (270, (-1, 0))])
def test_place_puts_the_bow_along_the_compass_heading(psi_deg, bow):
    p = placed(OUT_YD, 100.0, -50.0, psi_deg * DEG)
    assert p[0] == pytest.approx([100.0 + 6.25 * bow[0], -50.0 + 6.25 * bow[1]], abs=1e-12)
    # starboard is 90 degrees clockwise of the bow: heading north, starboard is east
    if psi_deg == 0:
        assert p[2, 0] > 100.0 and p[7, 0] < 100.0
    assert H.foremost(p, psi_deg * DEG) == pytest.approx(H.aftmost(p, psi_deg * DEG) + 12.5)


def test_side_by_side_yd41_touch_at_one_beam():
    a = placed(OUT_YD, 0.0, 0.0, 0.0)
    assert H.overlap(a, placed(OUT_YD, 4.2, 0.0, 0.0))  # the maximum-beam points touch
    b = placed(OUT_YD, 4.3, 0.0, 0.0)
    assert not H.overlap(a, b)
    assert H.distance(a, b) == pytest.approx(0.1)
    assert H.distance(a, placed(OUT_YD, 3.0, 0.0, 0.0)) == 0.0


def test_bow_to_transom_distance_and_a_t_bone():
    a = placed(OUT_ACC, 0.0, 0.0, 0.0)  # ACC heading north, transom at y = -12
    b = placed(OUT_YD, 0.0, -12.0 - 6.25 - 2.0, 0.0)  # YD-41 right astern, bow 2 m from the transom
    assert H.distance(a, b) == pytest.approx(2.0)
    # a T-bone: the YD-41 heading east, her bow 1 m short of the ACC's side at the maximum beam
    c = placed(OUT_YD, -2.05 - 1.0 - 6.25, -0.05 * 24.0, 90 * DEG)
    assert H.distance(a, c) == pytest.approx(1.0)
    d = placed(OUT_YD, -2.05 + 0.5 - 6.25, -0.05 * 24.0, 90 * DEG)
    assert H.overlap(a, d) and H.overlap(d, a)


def test_touching_a_mark():
    p = placed(OUT_YD, 0.0, 0.0, 0.0)
    assert H.touches_circle(p, 0.0, 6.25 + 0.9, 1.0)  # bow 0.9 m from a mark of radius 1 m
    assert not H.touches_circle(p, 0.0, 6.25 + 1.1, 1.0)
    assert H.touches_circle(p, 0.5, 0.0, 0.1)  # inside the hull
    assert H.point_distance(p, 2.1 + 3.0, -0.05 * 12.5) == pytest.approx(3.0)


boats = st.tuples(
    st.floats(-30, 30), st.floats(-30, 30), st.floats(-2 * math.pi, 2 * math.pi), st.sampled_from([0, 1])
)


def _poly(b):
    x, y, psi, k = b
    return placed((OUT_YD, OUT_ACC)[k], x, y, psi)


@given(boats, boats)
def test_overlap_is_symmetric_and_distance_is_zero_exactly_when_overlapping(ba, bb):
    pa, pb = _poly(ba), _poly(bb)
    ov = H.overlap(pa, pb)
    assert ov == H.overlap(pb, pa)
    assert ov == (H.separation(pa, pb) <= 0.0)
    d = H.distance(pa, pb)
    assert d >= 0.0
    assert (d == 0.0) == ov
    assert d == pytest.approx(H.distance(pb, pa), abs=1e-9)


@given(boats, boats)
def test_distance_is_the_least_distance_between_boundary_points(ba, bb):
    pa, pb = _poly(ba), _poly(bb)
    d = H.distance(pa, pb)

    def dense(p):
        t = np.linspace(0, 1, 41)[:-1, None]
        return np.concatenate([p[i] + t * (p[(i + 1) % len(p)] - p[i]) for i in range(len(p))])

    qa, qb = dense(pa), dense(pb)
    brute = np.sqrt(((qa[:, None, :] - qb[None, :, :]) ** 2).sum(-1)).min()

    def spacing(p):  # the longest gap between two samples of an outline
        return max(float(np.hypot(*(p[(i + 1) % len(p)] - p[i]))) for i in range(len(p))) / 40

    if d > 0:
        assert d <= brute + 1e-9  # never more than any pair of boundary points
        # and the samples get within their spacing: each closest point is within half a gap of a sample
        assert brute <= d + 0.5 * (spacing(pa) + spacing(pb)) + 1e-9


@given(boats, boats, st.floats(-math.pi, math.pi), st.floats(-500, 500), st.floats(-500, 500))
def test_contact_is_invariant_under_rotation_and_translation(ba, bb, th, tx, ty):
    c, s = math.cos(th), math.sin(th)

    def moved(b):  # the whole scene turned clockwise by th about the origin, then shifted
        x, y, psi, k = b
        return (x * c + y * s + tx, -x * s + y * c + ty, psi + th, k)

    pa, pb = _poly(ba), _poly(bb)
    qa, qb = _poly(moved(ba)), _poly(moved(bb))
    d0, d1 = H.distance(pa, pb), H.distance(qa, qb)
    assert d1 == pytest.approx(d0, abs=1e-7)
    if abs(H.separation(pa, pb)) > 1e-7:
        assert H.overlap(pa, pb) == H.overlap(qa, qb)


@given(boats, boats)
def test_port_starboard_mirror_keeps_contact(ba, bb):
    """Mirroring the scene across the north axis (x -> -x, heading -> -heading) mirrors the outlines."""
    pa, pb = _poly(ba), _poly(bb)
    ma = _poly((-ba[0], ba[1], -ba[2], ba[3]))
    mb = _poly((-bb[0], bb[1], -bb[2], bb[3]))
    assert np.allclose(np.sort(ma[:, 0]), np.sort(-pa[:, 0]))
    assert H.distance(ma, mb) == pytest.approx(H.distance(pa, pb), abs=1e-9)


@given(boats, boats, st.floats(-0.5, 0.5), st.floats(-20, 20), st.floats(-20, 20))
def test_moved_separation_is_separation_of_the_moved_outline(ba, bb, turn, dx, dy):
    pa, pb = _poly(ba), _poly(bb)
    ox, oy = bb[0], bb[1]
    c, s = math.cos(turn), math.sin(turn)
    r = pb - [ox, oy]
    moved = np.column_stack([ox + r[:, 0] * c + r[:, 1] * s + dx, oy - r[:, 0] * s + r[:, 1] * c + dy])
    assert H.moved_separation(pa, pb, ox, oy, turn, dx, dy) == pytest.approx(H.separation(pa, moved), abs=1e-9)
    # and turning by `turn` is the same as placing the boat at heading psi + turn
    again = _poly((bb[0] + dx, bb[1] + dy, bb[2] + turn, bb[3]))
    assert np.allclose(again, moved, atol=1e-9)



@given(st.integers(0, H.N_HULL - 1), st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi), st.floats(0.1, 5.0),
       st.floats(0.0, 0.99), st.sampled_from([OUT_YD, OUT_ACC]))
def test_a_mark_that_touches_a_hull_is_within_her_radius_of_her(i, psi, a, r, f, out):
    """The rules look for a mark touching a hull (rule 31) only within the hull's radius of the boat
    (kernel.encounters): a mark that touches her is always within it, one beyond it never touches."""
    from layline.kernel.encounters import _hull_radius, _within
    from layline.yacht import dynamics as dyn

    y = np.zeros(dyn.NSTATE)
    y[dyn.IX], y[dyn.IY] = 3.0, -2.0
    p = placed(out, 3.0, -2.0, psi)
    mx, my = p[i, 0] + f * r * math.cos(a), p[i, 1] + f * r * math.sin(a)  # within r of a point of her outline
    assert H.touches_circle(p, mx, my, r)
    assert _within(y, mx, my, _hull_radius(out) + r + 1.0)
    far = _hull_radius(out) + r + 1e-6
    assert not H.touches_circle(p, 3.0 + far * math.cos(a), -2.0 + far * math.sin(a), r)
