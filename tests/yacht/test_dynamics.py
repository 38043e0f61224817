"""The 4-DOF model integrated by RK4: convergence order, invariants, steady states equal to the VPP's.

DESIGN §10: convergence order of RK4, at rest in calm stays at rest, port/starboard mirror symmetry,
rotating the wind rotates the track, the dynamic model's steady state equals the VPP equilibrium.
"""

import math
import warnings

import numpy as np
import pytest

from layline.integrate import new_work, rk4_run
from layline.units import DEG
from layline.vpp import equilibrium
from layline.yacht import dynamics as D
from layline.yacht.model import build_model
from layline.yacht.params import load_yacht


@pytest.fixture(scope="module")
def yd41():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_model(load_yacht("yd41"))


def _run(model, state, cmd, tws, twd, dt, t_end):
    y = state.copy()
    n = int(round(t_end / dt))
    rk4_run(D.rhs_steady, 0.0, y, dt, n, (cmd, tws, twd, model, np.zeros(0)), new_work(D.NSTATE))
    return y


def _start():
    y = D.new_state()
    y[D.IU] = 2.0
    y[D.IV] = -0.1
    y[D.IPHI] = -5 * DEG
    y[D.IDELTA] = 0.0
    y[D.IGAMMA] = 12 * DEG
    return y


def _cmd(mode=D.MODE_OPTIMAL, delta=-2 * DEG, gamma=12 * DEG):
    c = D.new_command(mode=mode)
    c[D.C_DELTA] = delta
    c[D.C_GAMMA] = gamma
    c[D.C_CREW] = 1.0
    return c


@pytest.mark.parametrize("mode,gamma_deg", [(D.MODE_OPTIMAL, 12.0), (D.MODE_INCIDENCE, 6.0)])
def test_rk4_converges_at_fourth_order_on_the_yacht(yd41, mode, gamma_deg):
    """Step halving over 60 s: the error ratio is about 2^4 = 16 (DESIGN §10, style-anchors §5).

    In incidence mode the sheet is held over-trimmed so the incidence stays on one branch of the trim
    model (its join at the optimum incidence is only C1).
    """
    y0, cmd = _start(), _cmd(mode, gamma=gamma_deg * DEG)
    twd = 45 * DEG
    ref = _run(yd41, y0, cmd, 6.0, twd, 0.0125, 60.0)
    errs = []
    for dt in (0.2, 0.1, 0.05):
        y = _run(yd41, y0, cmd, 6.0, twd, dt, 60.0)
        errs.append(np.max(np.abs(y[:8] - ref[:8])))
    r1, r2 = errs[0] / errs[1], errs[1] / errs[2]
    assert 12.0 < r2 < 20.0, (errs, r1, r2)
    assert 10.0 < r1 < 24.0, (errs, r1, r2)


def test_calm_water_no_wind_stays_at_rest_exactly(yd41):
    y0 = D.new_state()
    cmd = D.new_command()
    cmd[D.C_CREW] = 0.0
    y = _run(yd41, y0, cmd, 0.0, 0.0, 0.05, 50.0)
    assert np.array_equal(y, y0)


def test_mirrored_wind_gives_the_mirrored_trajectory(yd41):
    """Port/starboard symmetry: wind from -40 deg with every lateral quantity negated (1e-10)."""
    y0, cmd = _start(), _cmd(D.MODE_INCIDENCE)
    a = _run(yd41, y0, cmd, 6.0, 40 * DEG, 0.05, 60.0)
    ym = y0.copy()
    for i in (D.IX, D.IPSI, D.IPHI, D.IV, D.IP, D.IR, D.IDELTA, D.IGAMMA):
        ym[i] = -ym[i]
    cm = cmd.copy()
    cm[D.C_DELTA], cm[D.C_GAMMA], cm[D.C_CREW] = -cm[D.C_DELTA], -cm[D.C_GAMMA], -cm[D.C_CREW]
    b = _run(yd41, ym, cm, 6.0, -40 * DEG, 0.05, 60.0)
    sign = np.ones(D.NSTATE)
    sign[[D.IX, D.IPSI, D.IPHI, D.IV, D.IP, D.IR, D.IDELTA, D.IGAMMA]] = -1.0
    assert np.allclose(b, sign * a, rtol=0, atol=1e-10)
    assert abs(a[D.IX]) > 10.0  # the boat did move sideways, the test is not trivial


def test_rotating_the_wind_rotates_the_track(yd41):
    y0, cmd = _start(), _cmd()
    a = _run(yd41, y0, cmd, 6.0, 50 * DEG, 0.05, 40.0)
    th = 70 * DEG
    yr = y0.copy()
    yr[D.IPSI] += th
    b = _run(yd41, yr, cmd, 6.0, 50 * DEG + th, 0.05, 40.0)
    # positions rotate clockwise by th (compass), everything else is the same
    xr = a[D.IX] * math.cos(th) + a[D.IY] * math.sin(th)
    yr_ = -a[D.IX] * math.sin(th) + a[D.IY] * math.cos(th)
    assert b[D.IX] == pytest.approx(xr, abs=1e-8) and b[D.IY] == pytest.approx(yr_, abs=1e-8)
    assert b[D.IPSI] == pytest.approx(a[D.IPSI] + th, abs=1e-10)
    assert np.allclose(b[3:], np.r_[a[3:]], atol=1e-10) or np.allclose(b[3:], a[3:], atol=1e-9)


def _vpp_start(model, tws, twa):
    z = equilibrium(model, tws, twa, 0, 1.0, 1.0)
    assert z is not None
    U, V, phi, delta = z
    lee = math.atan2(-V, U)
    cmd = D.new_command()
    cmd[D.C_CREW] = 1.0
    cmd[D.C_DELTA] = delta
    return z, cmd, twa - lee  # wind direction for heading 0: TWA is from the track


@pytest.mark.parametrize("twa_deg", [45.0, 60.0, 90.0, 135.0])
def test_boat_released_at_vpp_equilibrium_stays_there(yd41, twa_deg):
    """Steady state of the dynamic model = the VPP equilibrium: 120 s, speed within 0.5 %, heel 0.5 deg."""
    (U, V, phi, delta), cmd, twd = _vpp_start(yd41, 6.0, twa_deg * DEG)
    y0 = D.new_state()
    y0[D.IU], y0[D.IV], y0[D.IPHI], y0[D.IDELTA] = U, V, phi, delta
    y = y0.copy()
    w = new_work(D.NSTATE)
    args = (cmd, 6.0, twd, yd41, np.zeros(0))
    for _ in range(12):
        rk4_run(D.rhs_steady, 0.0, y, 0.05, 200, args, w)
        assert math.hypot(y[D.IU], y[D.IV]) == pytest.approx(math.hypot(U, V), rel=0.005)
        assert abs(y[D.IPHI] - phi) < 0.5 * DEG


def test_boat_released_from_rest_converges_to_the_vpp_equilibrium(yd41):
    """Close-hauled (TWA 52 deg, 6 m/s) with the VPP's rudder and trim, from 0.3 m/s upright."""
    (U, V, phi, delta), cmd, twd = _vpp_start(yd41, 6.0, 52 * DEG)
    y0 = D.new_state()
    y0[D.IU] = 0.3
    y0[D.IDELTA] = delta
    y = _run(yd41, y0, cmd, 6.0, twd, 0.05, 240.0)
    assert math.hypot(y[D.IU], y[D.IV]) == pytest.approx(math.hypot(U, V), rel=0.005)
    assert abs(y[D.IPHI] - phi) < 0.5 * DEG
    assert abs(y[D.IPSI]) < 0.5 * DEG


def test_forces_by_component_sum_to_the_accelerations(yd41):
    """The recorded components are the ones the equations of motion use (surge at p = r = 0)."""
    y = _start()
    cmd = _cmd()
    rec = np.zeros(D.NREC)
    dy = np.zeros(D.NSTATE)
    D.evaluate(y, cmd, 6.0, 45 * DEG, yd41, dy, rec)
    names = D.REC_NAMES
    X = sum(rec[names.index(f"X_{c}")] for c in ("hull", "keel", "rudder", "sails", "windage"))
    assert dy[D.IU] == pytest.approx(X / (yd41.m + yd41.mx), rel=1e-12)
    K = sum(rec[names.index(k)] for k in ("K_hull", "K_keel", "K_rudder", "K_sails", "K_windage", "K_hydrostatic",
                                          "K_crew"))
    assert dy[D.IP] == pytest.approx(K / yd41.ixx_t, rel=1e-12)
    assert rec[names.index("K_sails")] < 0 < rec[names.index("K_hydrostatic")]  # heels to port on starboard tack


def test_roll_and_yaw_are_damped_by_the_appendages(yd41):
    """Roll and yaw rates produce opposing moments (from the foils' local inflow, physics.md §5)."""
    y = _start()
    cmd = _cmd()
    base = np.zeros(D.NREC)
    D.evaluate(y, cmd, 6.0, 45 * DEG, yd41, np.zeros(D.NSTATE), base)
    for idx, comp in ((D.IP, "K_keel"), (D.IR, "N_rudder")):
        yy = y.copy()
        yy[idx] = 0.2
        rec = np.zeros(D.NREC)
        D.evaluate(yy, cmd, 6.0, 45 * DEG, yd41, np.zeros(D.NSTATE), rec)
        k = D.REC_NAMES.index(comp)
        assert rec[k] - base[k] < 0.0


def test_inlined_steady_step_is_the_generic_rk4_step(yd41):
    """rk4_steady_step (forces inlined in a stage loop) must be the same arithmetic as rk4_step(rhs_steady)."""
    from layline.integrate import rk4_step

    cmd = D.new_command()
    cmd[D.C_CREW] = 1.0
    cmd[D.C_DELTA] = 3 * DEG
    a = _start()
    b = a.copy()
    wa = new_work(D.NSTATE)
    wb = new_work(D.NSTATE)
    args = (cmd, 6.0, 40 * DEG, yd41, np.zeros(0))
    for i in range(200):
        rk4_step(D.rhs_steady, 0.05 * i, a, 0.05, args, wa)
        D.rk4_steady_step(b, cmd, 6.0, 40 * DEG, yd41, wb, 0.05)
    assert np.abs(a - b).max() <= 1e-12 * (1.0 + np.abs(a).max())
    assert abs(a[D.IPSI]) > 1e-3  # the rudder turned the boat: the comparison is not of two resting states
