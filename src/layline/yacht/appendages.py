"""Keel and rudder as lifting surfaces with their local inflow, over the full range of incidence.

Sources: physics.md §5 (local inflow with yaw and roll rates, forces and moments about G), §4.5
(Keuning & Verwerft 2009: Whicker–Fehlner lift slope, hull carry-over, heel factor, zero-lift leeway
at heel, keel downwash on the rudder, rudder inflow 0.9 V; induced drag with e = 0.9), §4.1 (ITTC-57
friction with the Hoerner form factor 1 + 2 t/c + 60 (t/c)^4), §5 item 2 (post-stall flat-plate
behaviour with C_Dmax = 1.11 + 0.018 AR, Viterna), and the ORC VPP's loss of appendage span to the free
surface over the keel root and to unsteadiness in a breeze (``span_factor``; physics.md §10, python-vpp).
The attached-flow and post-stall branches are blended with a smooth sigmoid around the stall angle so
the model covers the large drift angles of a tack and a boat stopped in irons.
"""

from __future__ import annotations

import math

from numba import njit

from layline.units import DEG, RHO_WATER

BLEND = 4.0 * DEG  # half-width of the blend between attached flow and the flat plate


def whicker_fehlner_slope(ar_e: float, sweep_rad: float) -> float:
    """Lift-curve slope per radian of a foil of effective aspect ratio ``ar_e`` (physics.md §4.5)."""
    c = math.cos(sweep_rad)
    return 5.7 * ar_e / (1.8 + c * math.sqrt(ar_e * ar_e / c**4 + 4.0))


KNOT_MS = 0.5144  # the knot of the ORC formulas' wind speed, as python-vpp converts it [m/s]


@njit(cache=True, error_model="numpy")
def span_factor(tws, fn, tc, lwl, hdyn_coef, vol_c):
    """Effective-span factor of keel and rudder from the free surface and unsteadiness, ORC VPP 2026 §6.5.1.

    ORC eqs 6.39-6.48 as transcribed in python-vpp 1.0.0 (``HydroMod._span_multiplier``; physics.md §10:
    "funsteady/keel-root factors") [R-code]: the keel root sits at the canoe-body draft Tc, lowered by the
    bow wave's dynamic sinkage h_dyn = hdyn_coef Fn (hdyn_coef = -0.087641 LSM exp(-0.417 LVR)) and moved
    by half an empirical wave height h_w of the true wind (in knots, at 10 m) up and down,

        E_w = tws_kn (1 - 0.8375 * 1.174^(-0.00248 tws_kn^3.5)),   h_w = 0.25 tws_kn sqrt(2 E_w / (rho g))
        t = clip(2 (Tc + h_dyn +- h_w/2) / (0.15 LSM), 0, 0.5),      b_eff = mean of 0.5 + 0.5 sin(pi t)
        f_unsteady = max(0.9, 1 - ((tws_kn - 10) / (vol + 3))^2 / 200)

    and the appendages' effective span is multiplied by b_eff f_unsteady (their induced drag divided by its
    square). LSM is taken as LWL and vol as the canoe-body volume [m^3], as python-vpp does; g = 9.81.
    A keel root deeper than 0.0375 LSM below a wave trough loses nothing.
    """
    tws_kn = tws / KNOT_MS
    ew = tws_kn * (1.0 - 0.8375 * 1.174 ** (-0.00248 * tws_kn**3.5))
    hw = 0.25 * tws_kn * math.sqrt(2.0 * ew / (RHO_WATER * 9.81))
    d0 = tc + hdyn_coef * fn
    lim = 0.15 * lwl
    beff = 0.0
    for k in range(2):
        dist = d0 + (0.5 if k == 0 else -0.5) * hw
        t = 2.0 * dist / lim
        if t < 0.0:
            t = 0.0
        elif t > 0.5:
            t = 0.5
        beff += 0.5 * (0.5 + 0.5 * math.sin(math.pi * t))
    x = (tws_kn - 10.0) / (vol_c + 3.0)
    fu = 1.0 - x * x / 200.0
    if fu < 0.9:
        fu = 0.9
    return beff * fu


@njit(cache=True, error_model="numpy")
def foil_coefficients(alpha, cl_alpha, stall, cd0, cdmax, k_ind, lift_factor):
    """Lift and drag coefficients over the whole circle of incidence ``alpha`` [rad].

    Attached flow: C_L = f C_La sin(a) cos(a) (= f C_La a for small a), C_D = cd0 + k_ind C_L^2, where f is the
    hull carry-over and heel factor of Keuning & Verwerft (physics.md §4.5); the induced drag is that of
    the whole side force the foil and its carry-over produce. Post-stall up to 90 deg: Viterna's model
    (physics.md §5 item 2), C_L = C_Dmax/2 sin 2a + K_L cos^2 a / sin a, C_D = C_Dmax sin^2 a + K_D cos a,
    with K_L, K_D matching the attached values at the stall angle; beyond 90 deg (reversed flow) the flat
    plate. A C2 smootherstep in |alpha| over stall +- BLEND joins attached and post-stall flow.
    """
    s = math.sin(alpha)
    c = math.cos(alpha)
    a = abs(alpha)
    sg = 1.0 if alpha >= 0.0 else -1.0
    cl_att = lift_factor * cl_alpha * s * c
    cd_att = cd0 + k_ind * cl_att * cl_att
    if a <= stall - BLEND:
        return cl_att, cd_att
    # post-stall (Viterna), continuous with attached flow at the stall angle
    ss = math.sin(stall)
    cs = math.cos(stall)
    cl_s = lift_factor * cl_alpha * ss * cs
    cd_s = cd0 + k_ind * cl_s * cl_s
    if a < 0.5 * math.pi:
        kl = (cl_s - cdmax * ss * cs) * ss / (cs * cs)
        kd = (cd_s - cdmax * ss * ss) / cs
        sa = abs(s)
        cl_ps = sg * (cdmax * sa * abs(c) + kl * c * c / sa)
        cd_ps = cdmax * s * s + kd * abs(c)
        if cd_ps < cd0:
            cd_ps = cd0
    else:  # reversed flow: the flat plate
        cl_ps = cdmax * s * c
        cd_ps = cd0 + cdmax * s * s
    if a >= stall + BLEND:
        return cl_ps, cd_ps
    x = (a - stall + BLEND) / (2.0 * BLEND)
    sigma = x * x * x * (10.0 + x * (6.0 * x - 15.0))  # C2 smootherstep
    return (1.0 - sigma) * cl_att + sigma * cl_ps, (1.0 - sigma) * cd_att + sigma * cd_ps


@njit(cache=True, error_model="numpy")
def foil_forces(U, V, phi, sphi, cphi, p, r, x_ce, z_ce, area, log10_c_nu, cl_alpha, stall, ff, cdmax, k_ind,
                lift_factor, inflow, extra_alpha, log10_v):
    """Force and moments of one foil about G in horizontal body axes.

    The foil hangs below G on the heeled centre plane; its centre of effort is ``x_ce`` forward of G and
    ``z_ce`` below G. The water velocity relative to the foil includes the yaw and roll rates
    (physics.md §5 item 1); ``extra_alpha`` adds the rudder angle and subtracts the zero-lift leeway and
    the downwash. The Reynolds number of the friction line uses the boat speed (``log10_v``) and the
    mean chord (``log10_c_nu`` = log10(chord / nu)). Returns (X, Y, K, N, alpha, C_L).
    """
    u = (U + r * z_ce * sphi) * inflow
    vn = ((V + r * x_ce) * cphi - p * z_ce) * inflow
    vloc2 = u * u + vn * vn
    vloc = math.sqrt(vloc2)
    alpha_g = math.atan2(-vn, u)  # geometric incidence of the local inflow (same sign as leeway)
    alpha = alpha_g + extra_alpha
    # friction of the foil, ITTC-57 at the chord Reynolds number, Hoerner form factor included in ff
    lg = log10_v + log10_c_nu
    lg = (lg if lg > 4.0 else 4.0) - 2.0
    cd0 = 2.0 * 0.075 / (lg * lg) * ff  # wetted area = 2 x planform
    cl, cd = foil_coefficients(alpha, cl_alpha, stall, cd0, cdmax, k_ind, lift_factor)
    # the relative water flow runs along (-cos a_g, sin a_g) in the heeled foil frame; drag along it,
    # lift perpendicular to it (toward +y for positive incidence)
    if vloc > 1e-12:
        ca = u / vloc
        sa = -vn / vloc
    else:
        ca = 1.0
        sa = 0.0
    q = 0.5 * RHO_WATER * area * vloc2
    fx = q * (cl * sa - cd * ca)
    fy = q * (cl * ca + cd * sa)
    X = fx
    Y = fy * cphi
    K = -z_ce * fy
    N = x_ce * fy * cphi + z_ce * sphi * fx
    return X, Y, K, N, alpha, cl
