"""The ``[wind]`` table: bad input gives one-line ConfigErrors naming the field, value and expectation."""

import numpy as np
import pytest

from layline.errors import ConfigError
from layline.wind import build_wind, parse_wind


@pytest.mark.parametrize(
    "table,message",
    [
        ({"kind": "hurricane", "tws_kn": 5, "twd_deg": 0}, r"^wind\.kind = 'hurricane': expected "),
        (
            {"tws_kn": 5, "twd_deg": 0, "components": [{"kind": "tornado"}]},
            r"^wind\.components\[0\]\.kind = 'tornado': expected one of 'schedule', 'oscillating'",
        ),
        ({"tws_kn": -3.0, "twd_deg": 0}, r"^wind\.tws_kn = -3\.0: expected a number in \[0, 60\] kn$"),
        (
            {"tws_kn": 5, "tws_ms": 2.5, "twd_deg": 0},
            r"^wind\.tws_ms = 2\.5: expected either tws_kn or tws_ms",
        ),
        ({"twd_deg": 0}, r"^wind\.tws_kn = None: expected a speed"),
        ({"tws_kn": 5}, r"^wind\.twd_deg = None: expected the wind direction"),
        ({"tws_kn": 5, "twd_deg": 0, "gust": 1},
         r"^unknown key 'wind\.gust' \(value 1\): expected one of the documented fields"),
        (
            {
                "tws_kn": 5,
                "twd_deg": 0,
                "components": [
                    {
                        "kind": "schedule",
                        "changes": [{"time_s": 200, "dtwd_deg": 10}, {"time_s": 100, "dtwd_deg": 5}],
                    }
                ],
            },
            r"^wind\.components\[0\]\.changes\[1\]\.time_s = 100\.0: "
            r"expected a time after changes\[0\]\.time_s",
        ),
        (
            {"tws_kn": 5, "twd_deg": 0, "components": [{"kind": "schedule", "changes": [{"time_s": 200}]}]},
            r"^wind\.components\[0\]\.changes\[0\]\.dtwd_deg = None: expected a direction change",
        ),
        (
            {
                "tws_kn": 5,
                "twd_deg": 0,
                "kind": "gusts",
                "mean_interval_s": -5,
                "duration_s": 30,
                "strength_kn": 2,
            },
            r"^wind\.components\[0\]\.mean_interval_s = -5: expected a number in \[1, 10000000\] s",
        ),
        (
            {"tws_kn": 5, "twd_deg": 0, "kind": "gusts", "mean_interval_s": 60, "duration_s": 30},
            r"^wind\.components\[0\]\.strength_kn = None: expected a speed",
        ),
        (
            {"tws_kn": 5, "twd_deg": 0, "kind": "oscillating", "amplitude_deg": 5, "period_s": 0},
            r"^wind\.components\[0\]\.period_s = 0: expected a number in \[1, 10000000\] s",
        ),
        (
            {
                "tws_kn": 5,
                "twd_deg": 0,
                "kind": "persistent",
                "rate_deg_per_min": 1,
                "start_s": 100,
                "end_s": 50,
            },
            r"^wind\.components\[0\]\.end_s = 50\.0: expected a time after start_s",
        ),
        ({"kind": "gridded"}, r"^wind\.file = None: expected the NetCDF file"),
        (
            {"tws_kn": 5, "twd_deg": 0, "z0_m": 0.5, "zref_m": 0.3},
            r"^wind\.zref_m = 0\.3: expected a reference height above",
        ),
        ({"tws_kn": "fast", "twd_deg": 0}, r"^wind\.tws_kn = 'fast': expected a number in \[0, 60\] kn"),
    ],
)
def test_bad_wind_table_names_the_field(table, message):
    with pytest.raises(ConfigError, match=message) as info:
        parse_wind(table)
    assert "\n" not in str(info.value)


def test_shorthand_kind_is_base_plus_one_component():
    spec = parse_wind(
        {"tws_kn": 8, "twd_deg": 10, "kind": "oscillating", "amplitude_deg": 5, "period_s": 300}
    )
    assert spec.kind == "steady" and len(spec.components) == 1 and spec.components[0].kind == "oscillating"
    assert spec.tws_si() == pytest.approx(8 * 1852 / 3600)


def test_spec_is_frozen():
    spec = parse_wind({"tws_kn": 8, "twd_deg": 10})
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen-instance error
        spec.tws_kn = 9


def test_random_wind_needs_the_runs_generator():
    table = {
        "tws_kn": 8,
        "twd_deg": 0,
        "kind": "stochastic_shifts",
        "mean_interval_s": 100,
        "magnitude_sd_deg": 5,
    }
    with pytest.raises(ConfigError, match=r"^rng = None: expected a numpy.random.Generator"):
        build_wind(table)
    build_wind(table, np.random.default_rng(0))


def test_a_time_range_that_would_draw_millions_of_random_events_is_refused():
    """The number of gusts or shifts drawn is the time range over the mean interval: bounded (issue 21)."""
    table = {"tws_kn": 8.0, "twd_deg": 0.0, "time_range_s": [0.0, 9.0e6],
             "components": [{"kind": "gusts", "mean_interval_s": 1.0, "duration_s": 5.0, "strength_kn": 2.0}]}
    with pytest.raises(ConfigError, match=r"components\[0\]\.mean_interval_s = 1\.0: expected at least 9 s: at most "
                                          r"1000000 events"):
        parse_wind(table)
    table["components"][0]["mean_interval_s"] = 9.0
    assert parse_wind(table).components[0].mean_interval_s == 9.0
