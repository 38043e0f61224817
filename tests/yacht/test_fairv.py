"""FAIR V in Masuyama form (the helper tests/helpers/fairv_model.py): the check values of physics.md §3.5 / §9.3 and
the "same integrator" cross-check of physics.md §1.

Source of the [OUT] values: the plots ``result4d.png`` and ``result4dm.png`` of Tatsuo06/vpp_fair_v (4-DOF
equilibrium of the FAIR V spreadsheet model at U_T = 5 m/s), as physics.md §3.5 reads them, with the heel
re-read by pixel in issue 20. The plots draw Fn·10, leeway [deg], rudder [deg] and heel/10 [deg] on one axis
from −10 to 10 with grid lines every 2.5 units (axes frame 80–576 px by 58–427 px; one pixel is 0.54° of
heel). Tolerances:

* speed (Fn and knots) ±5 %, as physics.md states;
* heel ±5 % of the pixel reading, the mean of the two plots: 19.25° at γT 40° (19.5° and 19.0°), 21.55° at
  55° (21.7° and 21.4°) and 14.5° at 90° (14.6° and 14.4°); the reading is good to about ±0.5° (the 13° of
  physics.md §9.3 at 90° was a misreading);
* leeway ±0.5° and rudder ±1°: these are small angles read directly on that 2.5-unit grid, where a
  reading is good to about a fifth of a grid step (0.5°) and the rudder curve is the one that moves
  most across the plot; 5 % of 0.4° or of 2° would be finer than any plot reading. A sign error
  (β or δ of the wrong sign) fails them by a wide margin.
"""

import math

import numpy as np
import pytest

from helpers.fairv_model import (
    evaluate_fairv,
    fairv_equilibrium,
    new_fairv_state,
    rhs_fairv,
)
from layline.errors import ConfigError
from layline.integrate import new_work, rk4_step
from layline.units import DEG, KNOT
from layline.yacht import dynamics as D

TWS = 5.0

# (gamma_T deg, quantity, target, lower, upper): physics.md §3.5 [OUT]
OUT = [
    (40.0, "fn", 0.31, 0.31 * 0.95, 0.31 * 1.05),
    (40.0, "knots", 5.5, 5.5 * 0.95, 5.5 * 1.05),
    (40.0, "leeway_deg", 2.0, 1.5, 2.5),
    (40.0, "heel_deg", 19.25, 19.25 * 0.95, 19.25 * 1.05),  # result4d 19.5, result4dm 19.0
    (40.0, "rudder_deg", -5.0, -6.0, -4.0),
    (55.0, "heel_deg", 21.55, 21.55 * 0.95, 21.55 * 1.05),  # result4d 21.7, result4dm 21.4
    (90.0, "fn", 0.39, 0.39 * 0.95, 0.39 * 1.05),
    (90.0, "knots", 6.9, 6.9 * 0.95, 6.9 * 1.05),
    (90.0, "leeway_deg", 0.4, -0.1, 0.9),
    (90.0, "heel_deg", 14.5, 14.5 * 0.95, 14.5 * 1.05),  # result4d 14.6, result4dm 14.4
    (90.0, "rudder_deg", -4.5, -5.5, -3.5),
]


def _measured(eq, quantity):
    beta_f, phi_f, delta_f = eq.fairv_signs()
    return {
        "fn": eq.fn,
        "knots": eq.speed / KNOT,
        "leeway_deg": beta_f / DEG,
        "heel_deg": -phi_f / DEG,  # heel to leeward, as physics.md quotes it
        "rudder_deg": delta_f / DEG,  # + luff up (FAIR V)
    }[quantity]


@pytest.mark.parametrize("twa_deg,quantity,target,lo,hi", OUT)
def test_equilibrium_reproduces_the_fairv_plot(twa_deg, quantity, target, lo, hi):
    """FAIR V 4-DOF equilibrium at TWS 5 m/s (physics.md §3.5, Tatsuo06/vpp_fair_v result4d.png)."""
    eq = fairv_equilibrium(TWS, twa_deg * DEG)
    assert eq.residual < 1e-9
    value = _measured(eq, quantity)
    assert lo <= value <= hi, f"{quantity} at {twa_deg}: {value:.4f} (plot {target}, accepted {lo:.3f}..{hi:.3f})"


def test_max_speed_is_about_7_knots_near_a_beam_reach():
    """Max speed over γT 40–150° ≈ 7 kn near γT 90° (physics.md §3.5 [OUT], ±5 %; "near" = 80–100°)."""
    eq = None
    speeds = []
    angles = np.arange(40.0, 151.0, 5.0)
    for a in angles:
        eq = fairv_equilibrium(TWS, a * DEG, eq)
        speeds.append(eq.u / KNOT)  # the polar of result4d/polar4d plots the surge velocity
    i = int(np.argmax(speeds))
    assert 7.0 * 0.95 <= speeds[i] <= 7.0 * 1.05, speeds
    assert 80.0 <= angles[i] <= 100.0, (angles[i], speeds)
    assert speeds[0] < speeds[i] and speeds[-1] < speeds[i]  # a real maximum, not an end point


def _run_from(eq, y, n_steps=1200, dt=0.05):
    """RK4 (integrate.rk4_step) with the equilibrium rudder held; the largest deviations seen."""
    cmd = D.new_command()
    cmd[D.C_DELTA] = eq.rudder
    args = (cmd, TWS, eq.twa)  # heading 0: the wind comes from the equilibrium's gamma_T
    work = new_work(D.NSTATE)
    t = 0.0
    dv = 0.0
    dphi = 0.0
    for _ in range(n_steps):
        rk4_step(rhs_fairv, t, y, dt, args, work)
        t += dt
        dv = max(dv, abs(math.hypot(y[D.IU], y[D.IV]) / eq.speed - 1.0))
        dphi = max(dphi, abs(y[D.IPHI] - eq.heel))
    return dv, dphi


@pytest.mark.parametrize("twa_deg", [40.0, 60.0, -40.0])
def test_released_at_the_equilibrium_it_stays_there(twa_deg):
    """Same integrator cross-check (physics.md §1): RK4 at dt 0.05 s for 60 s, rudder held.

    Speed within 0.5 % and heel within 0.5° at every step. (From γT ≈ 63–64° on, FAIR V with its rudder
    held is directionally unstable, one real eigenvalue of about +0.44 1/s at 90°: docs/model.md §13;
    a release there stays only as long as round-off takes to grow.)
    """
    eq = fairv_equilibrium(TWS, twa_deg * DEG)
    y = new_fairv_state(eq)
    dy = np.zeros(D.NSTATE)
    cmd = D.new_command()
    cmd[D.C_DELTA] = eq.rudder
    evaluate_fairv(y, cmd, TWS, eq.twa, dy)
    assert np.max(np.abs(dy[D.IU : D.IR + 1])) < 1e-9  # the static solution is a rest point of the ODE
    dv, dphi = _run_from(eq, y)
    assert dv < 0.005 and dphi < 0.5 * DEG, (dv, dphi / DEG)


@pytest.mark.parametrize("twa_deg", [40.0, 60.0])
def test_perturbed_release_returns_to_the_equilibrium(twa_deg):
    """Kicked by 2° of heading and 0.05 rad/s of roll rate, the boat returns within 0.5 % / 0.5° in 60 s."""
    eq = fairv_equilibrium(TWS, twa_deg * DEG)
    y = new_fairv_state(eq)
    y[D.IPSI] += 2.0 * DEG
    y[D.IP] += 0.05
    dv, dphi = _run_from(eq, y)
    assert dphi > 0.2 * DEG  # the kick did move the boat
    assert abs(math.hypot(y[D.IU], y[D.IV]) / eq.speed - 1.0) < 0.005
    assert abs(y[D.IPHI] - eq.heel) < 0.5 * DEG
    assert abs(y[D.IPSI]) < 0.5 * DEG


MIRROR = (D.IX, D.IPSI, D.IPHI, D.IV, D.IP, D.IR, D.IDELTA, D.IGAMMA)


@pytest.mark.parametrize("twd_deg", [35.0, 75.0, 120.0, 160.0])
def test_mirrored_wind_gives_the_mirrored_derivative(twd_deg):
    """Wind from the other side with every lateral quantity negated gives the mirrored dy (1e-10)."""
    y = D.new_state()
    y[D.IX], y[D.IY], y[D.IPSI], y[D.IPHI] = 12.0, -40.0, 0.3, -0.25
    y[D.IU], y[D.IV], y[D.IP], y[D.IR] = 3.1, -0.2, 0.04, -0.03
    y[D.IDELTA], y[D.IGAMMA] = -0.05, 0.2
    cmd = D.new_command()
    cmd[D.C_DELTA] = -0.08
    a = np.zeros(D.NSTATE)
    evaluate_fairv(y, cmd, TWS, twd_deg * DEG, a)
    ym = y.copy()
    ym[list(MIRROR)] *= -1.0
    cm = cmd.copy()
    cm[D.C_DELTA] = -cm[D.C_DELTA]
    b = np.zeros(D.NSTATE)
    evaluate_fairv(ym, cm, TWS, -twd_deg * DEG, b)
    sign = np.ones(D.NSTATE)
    sign[list(MIRROR)] = -1.0
    assert np.allclose(b, sign * a, rtol=0.0, atol=1e-10), (a, b)
    assert abs(a[D.IV]) > 1e-3 and abs(a[D.IR]) > 1e-4  # lateral terms are not trivially zero


def test_bad_input_is_rejected():
    with pytest.raises(ConfigError, match="tws"):
        fairv_equilibrium(0.0, 40.0 * DEG)
    with pytest.raises(ConfigError, match="twa"):
        fairv_equilibrium(5.0, 0.0)
    with pytest.raises(ConfigError, match="twa"):
        fairv_equilibrium(5.0, float("nan"))
