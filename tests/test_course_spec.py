"""The ``[course]`` table and its builders: the shapes sailors lay, and bad tables named by field."""

import math

import numpy as np
import pytest

from layline.course import WP_GATE, WP_LINE, WP_MARK, build_course, parse_course
from layline.errors import ConfigError
from layline.units import NAUTICAL_MILE

DEG = math.pi / 180


def test_windward_leeward_laid_to_the_wind():
    """Windward mark leg_nm straight upwind of the start centre; laps x (windward, gate); finish at start."""
    c = build_course({"kind": "windward_leeward", "leg_nm": 1.2, "laps": 3, "twd_deg": 30.0})
    assert c.labels == [
        "start",
        "windward 1",
        "leeward gate 1",
        "windward 2",
        "leeward gate 2",
        "windward 3",
        "finish",
    ]
    assert list(c.model.kind) == [WP_LINE, WP_MARK, WP_GATE, WP_MARK, WP_GATE, WP_MARK, WP_LINE]
    w = c.model.wp[1, 7:9]
    assert math.degrees(math.atan2(w[0], w[1])) == pytest.approx(30.0)
    assert np.hypot(*w) == pytest.approx(1.2 * NAUTICAL_MILE)
    assert np.allclose(c.model.wp[0, 5:7], [math.sin(30 * DEG), math.cos(30 * DEG)])  # start crossed upwind
    assert np.allclose(c.model.wp[-1, 5:7], [-math.sin(30 * DEG), -math.cos(30 * DEG)])  # finish downwind
    assert c.model.twd == pytest.approx(30 * DEG)


def test_triangle_has_reaching_legs():
    """Seed Fig. 4: reaching legs either side of the wing mark; with 60° the triangle is equilateral
    and both reaches are at 120° off the wind (a broad reach)."""
    c = build_course({"kind": "triangle", "leg_nm": 1.0, "twd_deg": 0.0})
    assert c.labels == ["start", "windward 1", "wing 1", "finish"]
    w, g = c.model.wp[1, 7:9], c.model.wp[2, 7:9]
    lee = c.model.wp[3, 7:9]
    assert np.hypot(*(g - w)) == pytest.approx(NAUTICAL_MILE)
    assert np.hypot(*(lee - g)) == pytest.approx(NAUTICAL_MILE)
    for a, b in ((w, g), (g, lee)):
        heading = math.atan2(*(b - a))
        twa = math.remainder(0.0 - heading, 2 * math.pi)
        assert abs(twa) == pytest.approx(120 * DEG)
    assert g[0] < 0  # port roundings go anticlockwise: the wing mark on the left looking upwind


def test_upwind_beat_of_the_case_study():
    c = build_course({"kind": "upwind_beat", "leg_nm": 0.75})
    assert c.labels == ["start", "finish"] and c.model.wp[1, 8] == pytest.approx(0.75 * NAUTICAL_MILE)
    m = build_course({"kind": "upwind_beat", "leg_nm": 0.75, "finish": "mark"})
    assert m.model.kind[1] == WP_MARK


def test_list_of_marks_and_box():
    c = build_course(
        {
            "kind": "marks",
            "start": {"a_nm": [-0.05, 0.0], "b_nm": [0.05, 0.0]},
            "marks": [{"x_nm": 0.2, "y_nm": 1.0}, {"gate_nm": [[-0.03, 0.2], [0.03, 0.2]]}],
            "finish": {"a_nm": [-0.05, 0.5], "b_nm": [0.05, 0.5]},
        }
    )
    assert list(c.model.kind) == [WP_LINE, WP_MARK, WP_GATE, WP_LINE]
    xmin, xmax, ymin, ymax = c.box(margin=100.0)
    assert (xmin, ymax) == pytest.approx((-0.05 * NAUTICAL_MILE - 100, NAUTICAL_MILE + 100))


@pytest.mark.parametrize(
    "table,message",
    [
        ({"kind": "sausage", "leg_nm": 1}, r"^course\.kind = 'sausage': expected one of 'windward_leeward'"),
        ({"leg_nm": 1}, r"^course\.kind is missing: expected a kind"),
        ({"kind": "windward_leeward", "leg_nm": 0}, r"^course\.leg_nm = 0: expected a number in \(0, 100\] nm"),
        (
            {"kind": "windward_leeward", "leg_nm": 1, "laps": 0},
            r"^course\.laps = 0: expected a whole number in \[1, 100\]",
        ),
        (
            {"kind": "windward_leeward", "leg_nm": 1, "rounding": "left"},
            r"^course\.rounding = 'left': expected 'port' or 'starboard'",
        ),
        (
            {"kind": "triangle", "leg_nm": 1, "reach_angle_deg": 95},
            r"^course\.reach_angle_deg = 95: expected a number in \(0, 80\] deg",
        ),
        ({"kind": "upwind_beat", "leg_nm": 1, "mark": 3},
         r"^unknown key 'course\.mark' \(value 3\): expected one of the documented fields"),
        (
            {
                "kind": "marks",
                "start": {"a_nm": [0, 0], "b_nm": [0.1, 0]},
                "marks": [{"x_nm": 0, "y_nm": 1, "rounding": "sideways"}],
            },
            r"^course\.marks\[0\]\.rounding = 'sideways': expected 'port' or 'starboard'",
        ),
        (
            {"kind": "marks", "start": {"a_nm": [0, 0], "b_nm": [0.1, 0]}, "marks": []},
            r"^course\.marks = \[\]: expected at least 1 item$",
        ),
    ],
)
def test_bad_course_table_names_the_field(table, message):
    with pytest.raises(ConfigError, match=message) as info:
        parse_course(table)
    assert "\n" not in str(info.value)


def test_marks_on_top_of_each_other_and_zero_length_lines():
    base = {"kind": "marks", "start": {"a_nm": [-0.05, 0.0], "b_nm": [0.05, 0.0]}}
    with pytest.raises(
        ConfigError, match=r"^course\.marks\[1\] = \[0\.5, 1\.0\]: expected a position apart from marks\[0\]"
    ):
        build_course({**base, "marks": [{"x_nm": 0.5, "y_nm": 1.0}, {"x_nm": 0.5, "y_nm": 1.0}]})
    with pytest.raises(ConfigError, match=r"^course\.marks\[0\] = .*expected a position apart from start"):
        build_course({**base, "marks": [{"x_nm": 0.05, "y_nm": 0.0}]})
    with pytest.raises(
        ConfigError, match=r"^course\.marks\[0\] = \[0\.0, 0\.0\]: expected a waypoint apart from start"
    ):
        build_course({**base, "marks": [{"x_nm": 0.0, "y_nm": 0.0}]})  # a leg of zero length
    with pytest.raises(
        ConfigError, match=r"^course\.finish = \[\[0\.0, 0\.5\], \[0\.0, 0\.5\]\]: expected two ends apart"
    ):
        build_course(
            {**base, "marks": [{"x_nm": 0, "y_nm": 1}], "finish": {"a_nm": [0, 0.5], "b_nm": [0, 0.5]}}
        )
    with pytest.raises(ConfigError, match=r"^course\.finish = 'parallel to its leg': expected a line across"):
        build_course(
            {**base, "marks": [{"x_nm": 0, "y_nm": 1}], "finish": {"a_nm": [0, 0.5], "b_nm": [0, 0.7]}}
        )


@pytest.mark.parametrize("kind", ["windward_leeward", "triangle", "upwind_beat"])
def test_rotating_the_wind_rotates_the_course(kind):
    """Invariant (DESIGN §10): a course laid for twd + theta is the course for twd rotated by theta
    (clockwise about the start), rays and normals included."""
    th = 70.0 * DEG
    a = build_course({"kind": kind, "leg_nm": 1.0, "twd_deg": 10.0})
    b = build_course({"kind": kind, "leg_nm": 1.0, "twd_deg": 80.0})
    rot = np.array([[math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]])
    for cols in ((0, 1), (2, 3), (5, 6), (7, 8)):
        assert np.allclose(a.model.wp[:, cols] @ rot.T, b.model.wp[:, cols], atol=1e-9)
    assert np.array_equal(a.model.kind, b.model.kind) and np.array_equal(a.model.wp[:, 4], b.model.wp[:, 4])
