"""The FAIR V Masuyama-form force model: a second, independent 4-DOF yacht for the tests' cross-checks.

A helper of tests/yacht/test_fairv.py (not a test module, not part of the package: nothing in layline uses it).

Physics.md §1, §3 and §9.3: the 34-ft research boat FAIR V of Kanazawa Institute of Technology in the
Masuyama spreadsheet form (hull polynomial derivatives and the C_T(Fn) polynomial §3.3, the rudder
§3.4, the whole-rig sail polynomials in the apparent wind angle §3.5, W·GM·sinφ righting, the
particulars §3.1). The numbers were transcribed by T. Nishikawa (2025) from Prof. Y. Masuyama's
spreadsheet "FAIR V-VPP5m…07-11-11.xls" into the repository Tatsuo06/vpp_fair_v (``coeffs.py``,
``main.py``, ``balance.py``) [R-code]; this module is written fresh from the equations of physics.md.
The masses, inertias and added masses and the rate derivatives are not in that source: they are
estimates [E] (see the constants below). ``evaluate_fairv`` has the state and command layout of
``layline.yacht.dynamics`` and is stepped by ``layline.integrate.rk4_step`` through ``rhs_fairv``;
``fairv_equilibrium`` solves X = Y = K = N = 0 with the same forces.

Sign conventions. The state is that of ``dynamics``: Masuyama horizontal body axes (x forward, y to
starboard, z down), heel phi + starboard down, rudder delta + turns the bow to starboard, true and
apparent wind angles from the heading, + from starboard. The FAIR V spreadsheet uses the same axes
and covers only wind from starboard (its sail side force -C_Y q_a is to port). The mapping is:

* leeway: FAIR V's V = -U tan(beta), i.e. beta = atan2(-V, U), + when drifting to port (to leeward
  with the wind from starboard); identical to ours.
* heel: FAIR V's phi is + starboard down (its plot: "anti heel: plus"); identical to ours, so the
  equilibrium heel with the wind from starboard is negative in both (physics.md quotes |phi|).
* rudder: FAIR V's delta is "+ = luff up"; with C_ND > 0 a positive delta gives N > 0, bow to
  starboard, which is luffing when the wind is from starboard; identical to our delta on that tack.
  With the wind from port (our mirror extension) luff up is delta < 0: delta_FAIRV = s delta, s the
  sign of the wind side.
* the wind from port is the mirror image [E]: the polynomials are evaluated at |gamma_A| and the
  side force, roll and yaw coefficients C_Y, C_K, C_N are multiplied by s = sign(gamma_A); hull and
  rudder terms are odd/even in (v', phi, delta) already.
* gamma_A is atan2 of the apparent wind from the heading; FAIR V's asin form
  gamma_A = asin(U_T sin(gamma_T + beta)/U_A) - beta is the same while the apparent wind is forward of
  the beam of the track (at 5 m/s up to gamma_T of about 129 deg) and takes the wrong branch aft
  of it.

Commands: only ``C_DELTA`` (the rudder target) is used. The sail polynomials are the optimally
trimmed whole-rig envelope vs apparent wind angle, so the sheet state is held (d gamma/dt = 0) and
``C_GAMMA``, ``C_FLAT``, ``C_REEF``, ``C_MODE``, ``C_SET`` and ``C_CREW`` are ignored; the crew is
inside FAIR V's GM. The wind is used as sampled (no gradient): FAIR V's U_T. The sails see the
apparent wind of the CG's velocity (U, V) only, as in the spreadsheet; roll and yaw rates act
through the rate derivatives. Valid range of the fits (physics.md §3.3, §3.5): |gamma_A| about
20–150 deg, Fn up to about 0.5 (C_T turns negative near Fn 0.8); outside it the polynomials are
evaluated as they are, not clamped.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from scipy.optimize import root

from layline.errors import SimulationError, field_error
from layline.units import DEG, RHO_WATER
from layline.yacht.dynamics import (
    C_DELTA,
    IDELTA,
    IGAMMA,
    IP,
    IPHI,
    IPSI,
    IR,
    IU,
    IV,
    NSTATE,
    actuator_rate,
    body_accelerations,
    kinematics,
)

# --- particulars, physics.md §3.1 (Tatsuo06/vpp_fair_v main.py) [R-code] --------------------------
FV_RHO_AIR = 1.2  # kg/m^3, the spreadsheet's value (layline's RHO_AIR is 1.225)
FV_G = 9.807  # m/s^2, the spreadsheet's value
FV_L = 8.55  # LWL [m]
FV_D = 1.94  # draft including the keel [m]
FV_SA = 56.4  # total sail area [m^2]
FV_ZCE = -6.4  # centre of effort height, z down [m]
FV_MASS = 3775.0  # displacement [kg]
FV_GM = 1.31  # metacentric height [m]
FV_SQRT_SA = math.sqrt(FV_SA)
FV_SQRT_GL = math.sqrt(FV_G * FV_L)

# --- hull (+ keel), physics.md §3.3 (coeffs.py) [R-code] -------------------------------------------
# X' on (v'^2, v' phi, phi^2, v'^4); Y', K', N' on (v', phi, v'^3, v'^2 phi, v' phi^2, phi^3); phi in rad
HX_VV, HX_VP, HX_PP, HX_VVVV = 0.337, 0.0, -0.000983, -1.88
HY = (-0.6040, 0.0161, 3.2500, -0.4680, 0.6610, -0.0403)
HK = (0.30200, -0.00808, -1.33000, 0.13300, -0.33300, 0.02080)
HN = (-0.02270, -0.02360, -0.00341, -0.00092, -0.02780, 0.03070)
# upright resistance coefficient C_T(Fn) on L d, powers Fn^4 .. Fn^0 (the Fn^5 coefficient is 0)
CT4, CT3, CT2, CT1, CT0 = -1.4134, 1.8087, -0.664, 0.0822, 0.0043

# --- rudder, physics.md §3.4 (coeffs.py, balance.py) [R-code] --------------------------------------
R_CXD, R_CYD, R_CKD, R_CND = -0.0621, -0.1780, 0.0932, 0.0910
R_GAMMA_SLOPE = 0.057  # "decreasing ratio of inflow angle" gamma_R = min(0.057 |beta_deg|, 0.8)
R_GAMMA_MAX = 0.8

# --- sails, physics.md §3.5 (coeffs.py): 5th-order polynomials in gamma_A [deg], a5 .. a0 [R-code] -
S_CX = (-2.31541e-10, 1.14686606e-7, -2.0085783699e-5, 1.363154162652e-3, -1.4802361693706e-2, 7.6027185681257e-2)
S_CY = (3.20454e-10, -1.78915282e-7, 3.851218483e-5, -3.91978187515e-3, 0.16974608913402, -1.0708155735484)
S_CK = (2.55502e-10, -1.46204645e-7, 3.2406029684e-5, -3.390725811237e-3, 0.149396429425966, -0.97030432703696)
S_CN = (0.0, 6.943599e-9, -2.90237293e-6, 3.9275520203e-4, -1.78888719516e-2, 0.161684480855558)

# --- rate derivatives: the "Fujin"-derived set, physics.md §3.3 (BeMyselfDoMylife/Sailboat-route-planning
# final_par_sailboat_mathematical_model08.m) [R-code]/[U]; normalised with p' = p d / V_B and
# r' = r L / V_B as physics.md §3.3 recommends for roll [E] ------------------------------------------
RD_XVR = -1.91e-2  # X = X'vr 1/2 rho L^2 d V r
RD_YP = 0.219  # Y = Y'p 1/2 rho L d^2 V_B p
RD_YR = -4.01e-3  # Y = Y'r 1/2 rho L^2 d V_B r
RD_KP = -0.353  # K = K'p 1/2 rho L d^3 V_B p
RD_NR = -5.89e-3  # N = N'r 1/2 rho L^3 d V_B r

# --- masses and inertias [E]: not in the FAIR V source. The ratios of the Fujin-derived 1.5 m model of
# physics.md §3.6 (m = 15.3 kg, LWL 1.311 m; the set that repo runs): mx/m 0.092, my/m 0.289, mz/m 2.60;
# Ixx, Iyy, Izz / (m LWL^2) = 0.0486, 0.0619, 0.0522; Jxx/Ixx 0.125, Jyy/Iyy 1.00, Jzz/Izz 0.242.
# Ixx + Jxx = 1.51e4 kg m^2 agrees with physics.md §3.3's estimate (1.5e4); roll period 3.5 s. ------
_ML2 = FV_MASS * FV_L * FV_L
FV_MX = 0.0919 * FV_MASS
FV_MY = 0.2889 * FV_MASS
FV_MZ = 2.595 * FV_MASS
FV_IXX = 0.04855 * _ML2
FV_IYY = 0.06191 * _ML2
FV_IZZ = 0.05221 * _ML2
FV_JXX = 0.1251 * FV_IXX
FV_JYY = 1.000 * FV_IYY
FV_JZZ = 0.2422 * FV_IZZ

# --- rudder actuator [E]: the defaults of the yacht file's rudder (params.Foil, model.build_model) ----
FV_RUDDER_MAX = 30.0 * DEG
FV_RUDDER_RATE = 10.0 * DEG
FV_RUDDER_TAU = 0.15


@njit(cache=True, error_model="numpy")
def _poly5(c, x):
    """c[0] x^5 + c[1] x^4 + ... + c[5] (Horner)."""
    return ((((c[0] * x + c[1]) * x + c[2]) * x + c[3]) * x + c[4]) * x + c[5]


@njit(cache=True, error_model="numpy")
def fairv_forces(U, V, phi, p, r, delta, gamma_t, tws):
    """Total X, Y, K, N [N, N m] about G in horizontal body axes, and the apparent wind angle [rad].

    ``gamma_t`` [rad] is the true wind angle from the heading (+ from starboard), ``tws`` [m/s].
    Hull, rudder, sails, rate damping and the righting moment -W GM sin(phi) (physics.md §3.3–§3.5).
    """
    vb = math.sqrt(U * U + V * V)
    sphi = math.sin(phi)
    cphi = math.cos(phi)
    X = 0.0
    Y = 0.0
    K = -FV_MASS * FV_G * FV_GM * sphi
    N = 0.0
    if vb > 1e-9:
        # hull (+ keel), physics.md §3.3, q_w = 1/2 rho V_B^2 L d, v' = V / V_B = -sin(beta)
        qw = 0.5 * RHO_WATER * vb * vb * FV_L * FV_D
        v = V / vb
        fn = vb / FV_SQRT_GL
        ct = (((CT4 * fn + CT3) * fn + CT2) * fn + CT1) * fn + CT0
        X += qw * (-ct + HX_VV * v * v + HX_VP * v * phi + HX_PP * phi * phi + HX_VVVV * v * v * v * v)
        b0 = v
        b1 = phi
        b2 = v * v * v
        b3 = v * v * phi
        b4 = v * phi * phi
        b5 = phi * phi * phi
        Y += qw * (HY[0] * b0 + HY[1] * b1 + HY[2] * b2 + HY[3] * b3 + HY[4] * b4 + HY[5] * b5)
        K += qw * FV_D * (HK[0] * b0 + HK[1] * b1 + HK[2] * b2 + HK[3] * b3 + HK[4] * b4 + HK[5] * b5)
        N += qw * FV_L * (HN[0] * b0 + HN[1] * b1 + HN[2] * b2 + HN[3] * b3 + HN[4] * b4 + HN[5] * b5)
        # rate derivatives [E] (see the constants)
        h = 0.5 * RHO_WATER * FV_L * FV_D
        X += RD_XVR * h * FV_L * V * r
        Y += RD_YP * h * FV_D * vb * p + RD_YR * h * FV_L * vb * r
        K += RD_KP * h * FV_D * FV_D * vb * p
        N += RD_NR * h * FV_L * FV_L * vb * r
        # rudder, physics.md §3.4: alpha_R = delta - gamma_R beta, gamma_R from beta in degrees
        beta = math.atan2(-V, U)
        gr = R_GAMMA_SLOPE * abs(beta) / DEG
        if gr > R_GAMMA_MAX:
            gr = R_GAMMA_MAX
        sa = math.sin(delta - gr * beta)
        cd = math.cos(delta)
        X += R_CXD * sa * math.sin(delta) * qw
        Y += R_CYD * sa * cd * cphi * qw
        K += R_CKD * sa * cd * qw * FV_D
        N += R_CND * sa * cd * cphi * qw * FV_L
    # sails, physics.md §3.5; the apparent wind from the heading, + from starboard
    ax = tws * math.cos(gamma_t) + U
    ay = tws * math.sin(gamma_t) + V
    ua2 = ax * ax + ay * ay
    gamma_a = 0.0
    if ua2 > 1e-18:
        gamma_a = math.atan2(ay, ax)
        s = 1.0 if gamma_a >= 0.0 else -1.0
        a = abs(gamma_a) / DEG
        qa = 0.5 * FV_RHO_AIR * ua2 * FV_SA
        cx = _poly5(S_CX, a)
        cy = _poly5(S_CY, a)
        ck = _poly5(S_CK, a)
        cn = _poly5(S_CN, a)
        c2 = cphi * cphi
        X += cx * c2 * qa
        Y -= s * cy * c2 * qa
        K -= s * ck * cphi * qa * FV_SQRT_SA
        N += (s * cn + cx * (FV_ZCE / FV_SQRT_SA) * sphi) * c2 * qa * FV_SQRT_SA
    return X, Y, K, N, gamma_a


@njit(cache=True, error_model="numpy")
def evaluate_fairv(y, cmd, tws, twd, dy):
    """Write dy/dt of the state ``y`` (layout of ``dynamics``) into ``dy`` for FAIR V.

    ``tws`` [m/s] and ``twd`` [rad, where it comes from] as sampled at the boat. Equations of motion
    of physics.md §2.1 (full form) with the masses and inertias above; the rudder follows
    ``cmd[C_DELTA]`` with the rate-limited response of ``dynamics``; the sheet is held.
    """
    psi = y[IPSI]
    phi = y[IPHI]
    U = y[IU]
    V = y[IV]
    p = y[IP]
    r = y[IR]
    kinematics(y, dy)
    X, Y, K, N, _ = fairv_forces(U, V, phi, p, r, y[IDELTA], twd - psi, tws)
    body_accelerations(X, Y, K, N, U, V, p, r, math.sin(phi), math.cos(phi), FV_MASS, FV_MX, FV_MY, FV_MZ,
                       FV_IXX + FV_JXX, FV_IYY + FV_JYY, FV_IZZ + FV_JZZ, dy)
    dy[IDELTA] = actuator_rate(cmd[C_DELTA], y[IDELTA], FV_RUDDER_MAX, FV_RUDDER_TAU, FV_RUDDER_RATE)
    dy[IGAMMA] = 0.0


@njit(cache=True)
def rhs_fairv(t, y, args, dy):
    """Right-hand side for ``integrate.rk4_step`` in a steady, uniform wind: ``args = (cmd, tws, twd)``."""
    cmd, tws, twd = args
    evaluate_fairv(y, cmd, tws, twd, dy)


class FairVEquilibrium(NamedTuple):
    """A FAIR V steady state (SI, radians, layline's signs: heel + starboard down, rudder + bow to starboard)."""

    speed: float  # V_B, speed through the water [m/s]
    u: float  # surge velocity U [m/s] (the spreadsheet's "boat speed X")
    leeway: float  # beta = atan2(-V, U) [rad]
    heel: float  # phi [rad]
    rudder: float  # delta [rad]
    twa: float  # true wind angle from the heading [rad], + from starboard
    residual: float  # largest |X|, |Y|, |K|/d, |N|/L over 1/2 rho tws^2 L d

    @property
    def fn(self) -> float:
        """Froude number of the surge velocity, U / sqrt(g L), as the spreadsheet's plot shows it."""
        return self.u / FV_SQRT_GL

    def fairv_signs(self) -> tuple[float, float, float]:
        """(beta, phi, delta) [rad] in the spreadsheet's signs, the wind taken to starboard.

        beta + to leeward, phi + windward side down ("anti heel: plus": negative when heeled to
        leeward), delta + luff up. Physics.md §3.5 quotes |phi| and this delta.
        """
        s = 1.0 if self.twa >= 0.0 else -1.0
        return s * self.leeway, s * self.heel, s * self.rudder


def _residual(x, tws, twa, scale):
    vb, beta, phi, delta = x
    X, Y, K, N, _ = fairv_forces(vb * math.cos(beta), -vb * math.sin(beta), phi, 0.0, 0.0, delta, twa, tws)
    return np.array([X / scale, Y / scale, K / (scale * FV_D), N / (scale * FV_L)])


def fairv_equilibrium(tws: float, twa: float, guess: FairVEquilibrium | None = None) -> FairVEquilibrium:
    """The 4-DOF steady state X = Y = K = N = 0 of FAIR V in a true wind ``tws`` [m/s] at ``twa`` [rad].

    ``twa`` is measured from the heading, + from starboard (FAIR V's gamma_T; layline's VPP measures
    from the track). The rudder balances the yaw moment; p = r = 0. Unknowns (V_B, beta, phi, delta),
    solved by ``scipy.optimize.root`` (hybrid Powell) from ``guess`` or from a close-reaching start.
    Raises ``ConfigError`` on bad input and ``SimulationError`` when no equilibrium is found.
    """
    if not (math.isfinite(tws) and tws > 0.0):
        raise field_error("tws", tws, "a finite true wind speed > 0 m/s", "fairv_equilibrium")
    if not (math.isfinite(twa) and 0.0 < abs(twa) < math.pi):
        raise field_error("twa", twa, "a true wind angle with 0 < |twa| < pi rad", "fairv_equilibrium")
    s = 1.0 if twa > 0.0 else -1.0
    if guess is not None:
        x0 = np.array([guess.speed, guess.leeway, guess.heel, guess.rudder])
        if guess.twa * twa < 0.0:
            x0[1:] = -x0[1:]
    else:
        x0 = np.array([0.6 * tws, s * 1.0 * DEG, -s * 10.0 * DEG, -s * 3.0 * DEG])
    scale = 0.5 * RHO_WATER * tws * tws * FV_L * FV_D
    sol = root(_residual, x0, args=(tws, twa, scale), method="hybr", options={"xtol": 1e-12})
    res = float(np.max(np.abs(_residual(sol.x, tws, twa, scale))))
    vb, beta, phi, delta = (float(c) for c in sol.x)
    if not sol.success or res > 1e-9 or not vb > 0.0:
        raise SimulationError(
            f"fairv_equilibrium: no steady state at tws {tws} m/s, twa {twa / DEG:.1f} deg "
            f"(residual {res:.3g}, {sol.message})"
        )
    return FairVEquilibrium(vb, vb * math.cos(beta), beta, phi, delta, twa, res)


def new_fairv_state(eq: FairVEquilibrium) -> np.ndarray:
    """A state vector at the equilibrium ``eq`` with heading 0 (so the wind comes from ``eq.twa``)."""
    y = np.zeros(NSTATE)
    y[IU] = eq.u
    y[IV] = -eq.speed * math.sin(eq.leeway)
    y[IPHI] = eq.heel
    y[IDELTA] = eq.rudder
    return y
