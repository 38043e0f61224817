"""Wind fields after they are built: conventions, each kind, purity, Taylor advection, long-run statistics."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from layline.units import KNOT, NAUTICAL_MILE
from layline.wind import (
    air_velocity,
    build_bank,
    build_wind,
    case_study_wind,
    height_factor,
    sample,
    sample_at_height,
)
from layline.wind.bank import F_Z0, F_ZREF

DEG = math.pi / 180


def deg(a):
    return np.degrees(a)


def ang_diff(a, b):
    """Signed difference of angles [rad] in (-pi, pi]."""
    return (np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi


# --- conventions -------------------------------------------------------------------------------------


def test_from_direction_and_air_velocity_convention():
    """formats-and-conventions.md §1.3 check value: u = v = -5 m/s is TWD 45°, TWS 13.7 kn."""
    f = build_wind({"tws_ms": 5 * math.sqrt(2), "twd_deg": 45.0})
    tws, twd = f.sample(0.0, 0.0, 0.0)
    assert tws / KNOT == pytest.approx(13.74, abs=0.01)
    assert deg(twd) == pytest.approx(45.0)
    u, v = air_velocity(f.bank, 0, 0.0, 0.0, 0.0)
    assert (u, v) == pytest.approx((-5.0, -5.0))


def test_knots_and_degrees_converted_once_at_the_edge():
    f = build_wind({"tws_kn": 10.0, "twd_deg": -90.0})
    tws, twd = f.sample(123.0, 456.0, -789.0)
    assert tws == pytest.approx(10 * 1852 / 3600)
    assert deg(twd) == pytest.approx(270.0)  # compass, in [0, 360)


def test_log_profile_physics_section_6_1():
    """physics.md §6.1: V(z) = V10 ln(z/z0)/ln(10/z0), z0 = 0.005 m."""
    assert height_factor(10.0, 0.005, 10.0) == pytest.approx(1.0)
    assert height_factor(20.0, 0.005, 10.0) == pytest.approx(math.log(4000) / math.log(2000))  # 1.0912
    assert height_factor(0.005, 0.005, 10.0) == 0.0
    assert height_factor(2.0, 0.005, 10.0) < height_factor(5.0, 0.005, 10.0) < 1.0
    f = build_wind({"tws_ms": 6.0, "twd_deg": 0.0})
    assert f.bank.field[0, F_Z0] == 0.005 and f.bank.field[0, F_ZREF] == 10.0
    tws, _ = sample_at_height(f.bank, 0, 0.0, 0.0, 0.0, 15.0)
    assert tws == pytest.approx(6.0 * math.log(3000) / math.log(2000))


# --- kinds ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "outcome,expected",
    [
        (1, [0, 0, 10, 10, 10, 10, 10, 10]),
        (2, [0, 0, 10, 10, 20, 20, 20, 20]),
        (3, [0, 0, 10, 10, 0, 0, 0, 0]),
        (4, [0, 0, 10, 10, 0, 0, 350, 350]),
    ],
)
def test_case_study_schedules(outcome, expected):
    """Seed §6.1: +10° header at t0 = 200 s; then S1 nothing, S2 +10° at 320 s, S3 -10° at 320 s,
    S4 -10° at 320 s and -10° more at 440 s; TWS constant."""
    f = build_wind(case_study_wind(outcome, tws_ms=4.0))
    t = np.array([0.0, 199.999, 200.0, 319.999, 320.0, 439.999, 440.0, 800.0])
    tws, twd = f.sample(t, 300.0, -700.0)
    assert np.allclose(deg(twd), expected, atol=1e-9)
    assert np.all(tws == 4.0)


def test_ramped_and_absolute_schedule_changes():
    spec = {
        "tws_kn": 10.0,
        "twd_deg": 350.0,
        "components": [
            {
                "kind": "schedule",
                "changes": [
                    {"time_s": 100.0, "ramp_s": 60.0, "twd_deg": 10.0},  # +20°, the short way round north
                    {"time_s": 300.0, "tws_kn": 14.0, "ramp_s": 100.0},
                ],
            }
        ],
    }
    f = build_wind(spec)
    tws, twd = f.sample(np.array([100.0, 130.0, 160.0, 200.0, 350.0, 400.0, 1000.0]))
    assert np.allclose(ang_diff(twd, np.radians([350, 0, 10, 10, 10, 10, 10])), 0, atol=1e-12)
    assert np.allclose(tws / KNOT, [10, 10, 10, 10, 12, 14, 14])


def test_oscillation_amplitude_and_period():
    f = build_wind(
        {
            "tws_kn": 12.0,
            "twd_deg": 180.0,
            "kind": "oscillating",
            "amplitude_deg": 7.0,
            "period_s": 420.0,
            "speed_amplitude_kn": 1.5,
            "speed_phase_deg": 90.0,
        }
    )
    t = np.arange(0.0, 420.0 * 20, 0.5)
    tws, twd = f.sample(t)
    d = deg(ang_diff(twd, math.pi))
    assert (d.max() - d.min()) / 2 == pytest.approx(7.0, rel=1e-4)
    up = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
    assert np.mean(np.diff(t[up])) == pytest.approx(420.0, rel=1e-3)
    assert (tws.max() - tws.min()) / 2 / KNOT == pytest.approx(1.5, rel=1e-4)
    # speed a quarter period ahead: the speed peaks where the direction crosses its median upward
    assert tws[up[3]] / KNOT == pytest.approx(13.5, abs=0.01)


def test_persistent_shift_rate():
    f = build_wind(
        {"tws_kn": 8.0, "twd_deg": 0.0, "kind": "persistent", "rate_deg_per_min": 0.5, "end_s": 1200}
    )
    _, twd = f.sample(np.array([-60.0, 0.0, 600.0, 1200.0, 3000.0]))
    assert np.allclose(deg(ang_diff(twd, 0.0)), [0, 0, 5, 10, 10])


def test_gradient_right_side_of_the_course_stronger_and_veered():
    """Cross-wind coordinate: positive to the right looking upwind (north wind -> east)."""
    f = build_wind(
        {"tws_kn": 10.0, "twd_deg": 0.0, "tws_gradient_kn_per_nm": 2.0, "twd_gradient_deg_per_nm": 5.0}
    )
    tws, twd = f.sample(0.0, np.array([-NAUTICAL_MILE, 0.0, NAUTICAL_MILE]), 500.0)
    assert np.allclose(tws / KNOT, [8, 10, 12])
    assert np.allclose(deg(ang_diff(twd, 0.0)), [-5, 0, 5])


def test_lull_deeper_than_the_wind_is_calm_not_negative():
    f = build_wind(
        {
            "tws_kn": 2.0,
            "twd_deg": 0.0,
            "kind": "schedule",
            "changes": [{"time_s": 10.0, "dtws_kn": -5.0}],
        }
    )
    tws, _ = f.sample(np.array([0.0, 20.0]))
    assert tws[0] == pytest.approx(2 * KNOT) and tws[1] == 0.0


def test_gust_patch_is_local_across_the_wind():
    """A gust patch of width w covers |c - c_g| < w/2 only; outside it the wind is the base wind."""
    f = build_wind(
        {
            "tws_kn": 10.0,
            "twd_deg": 0.0,
            "kind": "gusts",
            "mean_interval_s": 30.0,
            "duration_s": 60.0,
            "strength_kn": 4.0,
            "width_nm": 0.2,
            "across_nm": 1.0,
            "advect": False,
        },
        np.random.default_rng(3),
    )
    t = np.linspace(0, 3000, 3001)
    far, _ = f.sample(t, 2 * NAUTICAL_MILE, 0.0)  # beyond every patch centre + half-width
    near, _ = f.sample(t, 0.0, 0.0)
    assert np.all(far == 10 * KNOT)
    assert near.max() > 10 * KNOT + 1.0


# --- purity, determinism, batches ---------------------------------------------------------------------

RANDOM_SPEC = {
    "tws_kn": 11.0,
    "twd_deg": 200.0,
    "tws_gradient_kn_per_nm": 0.8,
    "twd_gradient_deg_per_nm": -3.0,
    "components": [
        {"kind": "schedule", "changes": [{"time_s": 300.0, "dtwd_deg": 8.0, "ramp_s": 40.0}], "advect": True},
        {
            "kind": "oscillating",
            "amplitude_deg": 5.0,
            "period_s": 360.0,
            "random_phase": True,
            "speed_amplitude_ms": 0.4,
        },
        {"kind": "persistent", "rate_deg_per_min": 0.2, "advect": True},
        {
            "kind": "gusts",
            "mean_interval_s": 45.0,
            "duration_s": 50.0,
            "strength_kn": 3.0,
            "veer_deg_per_ms": 4.0,
            "lull_fraction": 0.3,
            "width_nm": 0.25,
        },
        {"kind": "stochastic_shifts", "mean_interval_s": 200.0, "magnitude_sd_deg": 8.0, "onset_s": 20.0},
    ],
}


def _points(n, seed=0):
    r = np.random.default_rng(seed)
    return r.uniform(-100, 3600, n), r.uniform(-2000, 2000, n), r.uniform(-2000, 4000, n)


def test_same_seed_same_bits_other_seed_other_wind():
    a = build_wind(RANDOM_SPEC, np.random.default_rng(42))
    b = build_wind(RANDOM_SPEC, np.random.default_rng(42))
    c = build_wind(RANDOM_SPEC, np.random.default_rng(43))
    t, x, y = _points(2000)
    sa, sb, sc = a.sample(t, x, y), b.sample(t, x, y), c.sample(t, x, y)
    assert np.array_equal(sa[0], sb[0]) and np.array_equal(sa[1], sb[1])
    for arr_a, arr_b in zip(a.bank, b.bank, strict=True):
        assert np.array_equal(arr_a, arr_b)
    assert not np.array_equal(sa[0], sc[0])


def test_sampling_order_and_repetition_do_not_matter():
    """DESIGN §3.5: RK4 may sample any (t, x, y) any number of times, in any order."""
    f = build_wind(RANDOM_SPEC, np.random.default_rng(7))
    t, x, y = _points(3000, seed=1)
    ref = f.sample(t, x, y)
    perm = np.random.default_rng(2).permutation(t.size)
    shuffled = f.sample(t[perm], x[perm], y[perm])
    assert np.array_equal(ref[0][perm], shuffled[0]) and np.array_equal(ref[1][perm], shuffled[1])
    backwards = [sample(f.bank, 0, t[i], x[i], y[i]) for i in range(t.size - 1, -1, -1)]
    again = np.array(backwards[::-1])
    assert np.array_equal(again[:, 0], ref[0]) and np.array_equal(again[:, 1], ref[1])


def test_bank_of_many_equals_each_field_alone():
    fields = [build_wind(RANDOM_SPEC, np.random.default_rng(s)) for s in (1, 2)] + [
        build_wind(case_study_wind(4)),
        build_wind({"tws_kn": 5.0, "twd_deg": 90.0}),
    ]
    bank = build_bank(fields)
    t, x, y = _points(300, seed=5)
    for k, f in enumerate(fields):
        alone = f.sample(t, x, y)
        batched = np.array([sample(bank, k, t[i], x[i], y[i]) for i in range(t.size)])
        assert np.array_equal(batched[:, 0], alone[0]) and np.array_equal(batched[:, 1], alone[1])


# --- Taylor's frozen turbulence ------------------------------------------------------------------------

TAYLOR_SPEC = {
    "tws_kn": 9.0,
    "twd_deg": 225.0,
    "tws_gradient_kn_per_nm": 1.0,
    "twd_gradient_deg_per_nm": 4.0,
    "components": [
        {
            "kind": "schedule",
            "changes": [{"time_s": 120.0, "dtwd_deg": 10.0, "ramp_s": 30.0}],
            "advect": True,
        },
        {"kind": "oscillating", "amplitude_deg": 6.0, "period_s": 300.0, "speed_amplitude_kn": 0.8},
        {"kind": "persistent", "rate_deg_per_min": 0.3, "advect": True},
        {
            "kind": "gusts",
            "mean_interval_s": 20.0,
            "duration_s": 60.0,
            "strength_kn": 4.0,
            "width_nm": 0.3,
            "across_nm": 1.0,
            "veer_deg_per_ms": 3.0,
        },
        {"kind": "stochastic_shifts", "mean_interval_s": 60.0, "magnitude_sd_deg": 10.0, "onset_s": 15.0},
    ],
}


@settings(max_examples=200, deadline=None)
@given(
    t=st.floats(0.0, 3000.0),
    x=st.floats(-1500.0, 1500.0),
    y=st.floats(-1500.0, 1500.0),
    d=st.floats(1.0, 2000.0),
)
def test_taylor_downwind_later_equals_upwind_now(t, x, y, d):
    """Seed §4.1 (Taylor's hypothesis): the wind d metres downwind at t + d/U equals the wind at t."""
    f = _taylor_field()
    U = f.advection_speed
    down = np.array([-math.sin(f.twd_mean), -math.cos(f.twd_mean)])
    up_now = sample(f.bank, 0, t, x, y)
    down_later = sample(f.bank, 0, t + d / U, x + d * down[0], y + d * down[1])
    assert down_later[0] == pytest.approx(up_now[0], abs=1e-9)
    assert ang_diff(down_later[1], up_now[1]) == pytest.approx(0.0, abs=1e-9)


_TAYLOR = {}


def _taylor_field():
    if "f" not in _TAYLOR:
        _TAYLOR["f"] = build_wind(TAYLOR_SPEC, np.random.default_rng(11))
    return _TAYLOR["f"]


def test_taylor_field_is_not_trivially_uniform():
    """Guard for the Taylor test: at the same time, the downwind point sees a different wind."""
    f = _taylor_field()
    t, x, y = _points(200, seed=9)
    down = np.array([-math.sin(f.twd_mean), -math.cos(f.twd_mean)])
    a = f.sample(t, x, y)
    b = f.sample(t, x + 500 * down[0], y + 500 * down[1])
    assert np.mean(np.abs(a[0] - b[0]) > 1e-3) > 0.5
    assert f.advection_speed == pytest.approx(9 * KNOT)  # the mean wind speed by default


# --- long-run statistics (5 % over a long sample) -------------------------------------------------------


def _long_signal(f, t_end, dt, chunk=500_000):
    out_s, out_d = [], []
    for t0 in np.arange(0.0, t_end, chunk * dt):
        t = np.arange(t0, min(t0 + chunk * dt, t_end), dt)
        s, d = f.sample(t)
        out_s.append(s)
        out_d.append(d)
    return np.concatenate(out_s), np.concatenate(out_d)


def test_stochastic_shifts_long_run_statistics():
    """Philpott & Mason-type shifts (seed §4.1) as parametrised: Poisson rate 1/300 s, N(0, 8°) magnitudes,
    exponential persistence of mean 300 s. Over 10^7 s (~33 000 shifts): the shift rate seen in the
    sampled direction, the magnitude distribution of its jumps, the drawn persistence, and (Campbell's
    theorem for rectangular pulses) the direction variance lambda * sigma^2 * E[D] match within 5 %."""
    T, lam, sigma, pers = 1.0e7, 1 / 300.0, 8.0, 300.0
    f = build_wind(
        {
            "tws_kn": 10.0,
            "twd_deg": 0.0,
            "time_range_s": [0.0, T],
            "kind": "stochastic_shifts",
            "mean_interval_s": 1 / lam,
            "magnitude_sd_deg": sigma,
            "persistence_s": pers,
            "onset_s": 0.0,
        },
        np.random.default_rng(2024),
    )
    _, twd = _long_signal(f, T, 2.0)
    d = deg(ang_diff(twd, 0.0))
    jumps = np.diff(d)
    jumps = jumps[np.abs(jumps) > 1e-9]
    assert jumps.size / 2 / T == pytest.approx(lam, rel=0.05)
    assert np.std(jumps) == pytest.approx(sigma, rel=0.05)
    assert np.mean(np.abs(jumps) < sigma) == pytest.approx(0.6827, rel=0.05)
    shifts = f.events[0]["shifts"]
    assert np.mean(shifts["hold"]) == pytest.approx(pers, rel=0.05)
    assert np.var(d) == pytest.approx(lam * sigma**2 * pers, rel=0.05)


def test_gusts_long_run_statistics():
    """Gusts as parametrised: Poisson starts of mean interval 120 s, gamma strengths of mean 2 m/s, 30 %
    lulls, veer 3°/(m/s). Over 4·10^6 s: the mean interval, the lull fraction and (Campbell's theorem)
    the mean speed excess lambda * E[A] * E[L] * (1 - rise_fraction) match within 5 %; direction and
    speed move together at exactly the given veer per m/s."""
    T, mean_int, dur, A, p, veer = 4.0e6, 120.0, 40.0, 2.0, 0.3, 3.0
    f = build_wind(
        {
            "tws_ms": 10.0,
            "twd_deg": 90.0,
            "time_range_s": [0.0, T],
            "kind": "gusts",
            "mean_interval_s": mean_int,
            "duration_s": dur,
            "strength_ms": A,
            "lull_fraction": p,
            "veer_deg_per_ms": veer,
            "rise_fraction": 0.25,
        },
        np.random.default_rng(99),
    )
    g = f.events[0]["gusts"]
    assert np.mean(np.diff(g["t0"])) == pytest.approx(mean_int, rel=0.05)
    assert np.mean(g["dspd"] < 0) == pytest.approx(p, rel=0.05)
    assert np.mean(np.abs(g["dspd"])) == pytest.approx(A, rel=0.05)
    tws, twd = _long_signal(f, T, 2.0)
    excess = tws - 10.0
    assert np.mean(excess) == pytest.approx((1 / mean_int) * A * (1 - 2 * p) * dur * 0.75, rel=0.05)
    moving = np.abs(excess) > 1e-6
    assert moving.mean() > 0.2
    ratio = deg(ang_diff(twd[moving], 90 * DEG)) / excess[moving]
    assert np.allclose(ratio, veer, rtol=1e-9)


def test_random_phase_oscillation_is_uniform_over_seeds():
    """random_phase draws the phase uniformly from the run's generator: over 2000 seeds the direction at a
    fixed time has the variance A^2/2 of a uniform-phase sinusoid (within 5 %) and no mean offset."""
    spec = {
        "tws_kn": 10.0,
        "twd_deg": 0.0,
        "kind": "oscillating",
        "amplitude_deg": 6.0,
        "period_s": 500.0,
        "random_phase": True,
    }
    d = np.array(
        [deg(ang_diff(build_wind(spec, np.random.default_rng(s)).sample(123.0)[1], 0.0)) for s in range(2000)]
    )
    assert np.var(d) == pytest.approx(36.0 / 2, rel=0.05)
    assert abs(np.mean(d)) < 0.05 * 6.0


def test_shifts_without_persistence_walk_and_never_go_back():
    """persistence_s = None: each shift stays, the direction is the running sum of the drawn magnitudes."""
    spec = {
        "tws_kn": 10.0,
        "twd_deg": 0.0,
        "time_range_s": [0.0, 36000.0],
        "kind": "stochastic_shifts",
        "mean_interval_s": 600.0,
        "magnitude_sd_deg": 5.0,
        "persistence_s": None,
        "onset_s": 0.0,
    }
    f = build_wind(spec, np.random.default_rng(5))
    sh = f.events[0]["shifts"]
    t = sh["start"][5:9] + 1.0
    _, twd = f.sample(t)
    want = np.cumsum(sh["ddir"])[5:9]
    assert np.allclose(ang_diff(twd, want), 0.0, atol=1e-12)
    assert np.all(np.isinf(sh["hold"]))


@pytest.mark.parametrize("theta_deg", [37.0, 180.0, 301.5])
def test_rotating_the_wind_and_the_point_together(theta_deg):
    """Invariant (DESIGN §10): the same field laid at twd0 + theta, sampled at the point rotated by theta
    (clockwise about the origin), has the same speed and a direction theta further round."""
    th = theta_deg * DEG
    a = build_wind(TAYLOR_SPEC, np.random.default_rng(4))
    b = build_wind({**TAYLOR_SPEC, "twd_deg": TAYLOR_SPEC["twd_deg"] + theta_deg}, np.random.default_rng(4))
    t, x, y = _points(500, seed=3)
    xr_, yr_ = x * math.cos(th) + y * math.sin(th), -x * math.sin(th) + y * math.cos(th)
    sa, sb = a.sample(t, x, y), b.sample(t, xr_, yr_)
    assert np.allclose(sb[0], sa[0], atol=1e-9)
    assert np.allclose(ang_diff(sb[1], sa[1] + th), 0.0, atol=1e-9)


def test_is_steady_only_without_any_variation():
    """wind.bank.is_steady: true for a constant field only (the kernel then samples it once)."""
    from layline.wind import parse_wind
    from layline.wind.bank import is_steady

    base = {"tws_ms": 6.0, "twd_deg": 10.0}
    assert is_steady(build_bank([build_wind(parse_wind(base), np.random.default_rng(0))]), 0)
    variants = [
        base | {"components": [{"kind": "oscillating", "period_s": 300.0, "amplitude_deg": 5.0}]},
        base | {"components": [{"kind": "persistent", "rate_deg_per_min": 1.0}]},
        base | {"components": [{"kind": "schedule", "changes": [{"time_s": 100.0, "dtwd_deg": 10.0}]}]},
        base | {"tws_gradient_kn_per_nm": 1.0},
        base | {"twd_gradient_deg_per_nm": 2.0},
    ]
    for v in variants:
        f = build_wind(parse_wind(v), np.random.default_rng(0))
        assert not is_steady(build_bank([f]), 0), v
