"""Sail aerodynamics: apparent wind at the centre of effort, the ORC whole-rig model, trim by incidence, windage.

Sources:
- Apparent wind with boat velocity, heel, roll and yaw rates and the log wind profile: physics.md §6.1
  (exact kinematics; z0 = 0.005 m, 10 m reference height, ORC 7.1 as cited by python-vpp).
- Optimally trimmed sail coefficients vs effective AWA: ORC 2013 tables (physics.md §6.2: main HIGH,
  jib HIGH, asymmetric spinnaker tacked on centreline, symmetric spinnaker), combined by the ORC
  whole-rig model (physics.md §6.3: area-weighted Cl and Cd_p, KPP, effective span with kheff and the
  eff_span_corr of ORC 2013 eq. 38, flat with fcdmult, reef on areas and heights, twist lowering of
  the CE height ORC 2013 eq. 44). CE heights: main 0.39 P + BAD, jib 0.39 I (GVPP/Hp_VPP, physics.md
  §6.3), kites at their given vce, all above the sheer.
- Incidence model (seed eq. 5 and Figs 1–2; physics.md §6.5 [E]): alpha = awa - gamma with awa measured
  from the centreline (the seed's awa - beta with awa from the track). At the trimmer's optimum
  incidence the coefficients equal the optimal-trim envelope; under-trim ramps lift down to luffing
  at alpha = 0, over-trim blends into flat-plate stall, a sail held on the wrong side backs.
- Windage of the hull and the mast: ``dynamics`` (ORC 2013). The ORC sail tables hold the sails alone.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from layline.units import DEG
from layline.wind.profile import log_profile
from layline.yacht.tables import spline_eval, spline_eval_held, spline_rows

# ORC 2013 coefficient tables (physics.md §6.2), AWA in degrees
MAIN_HIGH = (
    [0.0, 7.0, 9.0, 12.0, 28.0, 60.0, 90.0, 120.0, 150.0, 180.0],
    [0.000, 0.948, 1.138, 1.250, 1.427, 1.269, 1.125, 0.838, 0.296, -0.112],
    [0.034, 0.017, 0.015, 0.015, 0.026, 0.113, 0.383, 0.969, 1.316, 1.345],
)
JIB_HIGH = (
    [7.0, 15.0, 20.0, 27.0, 50.0, 60.0, 100.0, 150.0, 180.0],
    [0.000, 1.100, 1.475, 1.500, 1.430, 1.250, 0.400, 0.000, -0.100],
    [0.050, 0.032, 0.031, 0.037, 0.250, 0.350, 0.730, 0.950, 0.900],
)
ASYM_CENTRELINE = (
    [28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 180.0],
    [0.026, 1.018, 1.277, 1.471, 1.513, 1.444, 1.137, 0.829, 0.560, 0.250, -0.120],
    [0.191, 0.280, 0.366, 0.523, 0.448, 0.556, 0.757, 0.790, 0.776, 0.620, 0.400],
)
SYMMETRIC = (
    [28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 180.0],
    [0.000, 0.978, 1.241, 1.454, 1.456, 1.437, 1.190, 0.951, 0.706, 0.425, 0.000],
    [0.213, 0.321, 0.425, 0.587, 0.598, 0.619, 0.850, 0.911, 0.935, 0.935, 0.935],
)
# ORC VPP 2026 tables as transcribed in python-vpp 1.0.0 (physics.md §6.2: main table 5.2 high, jib 5.5 high,
# asymmetric spinnaker tacked on centreline 5.9, symmetric spinnaker 5.8)
MAIN_2026 = (
    [0.0, 7.0, 9.0, 12.0, 28.0, 60.0, 90.0, 120.0, 150.0, 180.0],
    [0.0, 0.94828, 1.13793, 1.25, 1.42681, 1.38319, 1.26724, 0.93103, 0.38793, -0.11207],
    [0.03448, 0.01724, 0.01466, 0.01466, 0.02586, 0.11302, 0.38250, 0.96888, 1.31578, 1.34483],
)
JIB_2026 = (
    [0.0, 7.0, 15.0, 20.0, 27.0, 50.0, 60.0, 100.0, 150.0, 180.0],
    [0.0, 0.0, 1.1, 1.475, 1.5, 1.45, 1.25, 0.4, 0.0, -0.1],
    [0.003, 0.05, 0.032, 0.031, 0.037, 0.25, 0.35, 0.73, 0.95, 0.9],
)
ASYM_2026 = (
    [0.0, 28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 170.0, 180.0],
    [0.0, 0.01738, 0.69825, 0.92, 1.08, 1.125, 1.13, 1.035, 0.885, 0.592, 0.24, 0.039, 0.0],
    [0.0, 0.15405, 0.235, 0.285, 0.335, 0.365, 0.4, 0.515, 0.565, 0.54, 0.42, 0.228, 0.195],
)
SYM_2026 = (
    [0.0, 28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 170.0, 180.0],
    [0.0, -0.0236, 0.65965, 0.86143, 0.9918, 1.013, 1.0, 0.925, 0.827, 0.673, 0.391, 0.115, 0.0],
    [0.0, 0.18194, 0.26744, 0.33721, 0.41724, 0.471, 0.511, 0.58824, 0.632, 0.662, 0.702, 0.655, 0.635],
)
TABLES = {
    "orc2013": {"main": MAIN_HIGH, "jib": JIB_HIGH, "asymmetric": ASYM_CENTRELINE, "symmetric": SYMMETRIC,
                "code0": ASYM_CENTRELINE},
    "orc2026": {"main": MAIN_2026, "jib": JIB_2026, "asymmetric": ASYM_2026, "symmetric": SYM_2026,
                "code0": ASYM_2026},
}
TABLE_SET = "orc2013"
KPP = {"main": 0.01379, "jib": 0.016, "asymmetric": 0.02648, "symmetric": 0.02639, "code0": 0.02648}

# ORC kheff (effective-span factor vs AWA, physics.md §6.3, marinlauber dat/kheff.dat)
KHEFF = np.array(
    [
        [0.0, 1.0058], [2.4413, 1.0458], [4.5316, 1.0853], [6.7198, 1.1246], [9.2673, 1.1625],
        [12.1414, 1.1924], [15.0155, 1.2129], [17.8896, 1.2221], [20.7637, 1.2177], [23.6378, 1.1955],
        [26.5120, 1.1621], [29.3861, 1.1268], [32.2602, 1.0936], [35.1343, 1.0580], [38.0084, 1.0226],
        [40.8825, 0.9897], [43.7566, 0.9549], [46.6307, 0.9251], [49.5048, 0.9029], [52.3789, 0.8853],
        [55.2530, 0.8695], [58.1271, 0.8550], [61.0012, 0.8418], [63.8753, 0.8298], [66.7495, 0.8194],
        [69.6236, 0.8108], [72.4977, 0.8047], [75.3718, 0.8013], [78.2459, 0.8001], [81.1200, 0.8001],
        [83.9941, 0.8001], [86.8682, 0.8006], [90.0000, 0.7997],
    ]
)
FCDMULT = np.array(
    [
        [0.0, 1.06], [0.5, 1.06], [0.55, 1.06], [0.6, 1.055], [0.65, 1.048], [0.7, 1.035], [0.75, 1.020],
        [0.8, 1.008], [0.85, 1.002], [0.9, 1.0], [0.95, 1.004], [1.0, 1.06],
    ]
)

KITE_HEFF = 1.2  # effective-span factor of kite sets [E], chosen against the YD-41 polar of physics.md §9.1
AWA_N = 181  # one-degree grid 0..180 of the precomputed sail-set tables
# quantities of a sail-set table, each stored as spline rows (yacht/tables.py) of the one-degree AWA grid;
# the last row holds the set's scalars (area, heff0, nominal CE height above G)
T_CL, T_CDP, T_KPP, T_FCDJ, T_ZCE, T_KHEFF = range(6)
N_QUANT = 6
T_SCALARS = 4 * N_QUANT
N_ROWS = T_SCALARS + 1
S_AREA, S_HEFF0, S_HNOM = 0, 1, 2

ALPHA_OPT = 16.0 * DEG  # trimmer's optimum incidence [E]
STALL_WIDTH = 15.0 * DEG  # over-trim blend width [E]
CD_FLOG = 0.10  # drag coefficient of a flogging sail [E] (physics.md §6.5: 0.05–0.15)
CDMAX_SAIL = 1.2  # flat-plate drag of a soft sail [E] (physics.md §6.5: 1.1–1.3)
BACK_ALPHA = 25.0 * DEG  # a sail held on the wrong side backs beyond this [E] (physics.md §6.5)
BACK_EFF = 0.7  # efficiency of a backed sail [E]


def _pchip(table, grid_deg):
    x, cl, cd = (np.asarray(v, dtype=float) for v in table)
    from scipy.interpolate import PchipInterpolator  # at build time only: importing the sails stays light

    fcl = PchipInterpolator(x, cl, extrapolate=True)
    fcd = PchipInterpolator(x, cd, extrapolate=True)
    g = np.clip(grid_deg, x[0], x[-1])
    out_cl = fcl(g)
    out_cd = fcd(g)
    below = grid_deg < x[0]
    # below the first tabulated angle the lift ramps linearly to zero at 0 deg and the drag holds its first value
    out_cl[below] = cl[0] * grid_deg[below] / x[0] if x[0] > 0 else cl[0]
    out_cd[below] = cd[0]
    return out_cl, out_cd


def sail_set_table(
    sails: list[tuple[str, float, float]], fractionality: float, kite_heff: float = KITE_HEFF,
    table_set: str = TABLE_SET,
) -> tuple[np.ndarray, float]:
    """Precompute one sail set on the one-degree AWA grid; ``sails`` = [(kind, area, ce_height_above_WL)].

    ``kite_heff`` is the effective-span factor of a set with a kite (default KITE_HEFF); ``table_set`` the
    ORC coefficient tables (a key of TABLES).

    Returns (values[N_QUANT, AWA_N], total_area). Quantities: Cl_max, Cd_p, KPP, jib share of Cd_p, CE
    height (area x sqrt(Cl^2 + Cd^2) weighted), kheff. ``spline_table`` turns them into the model's rows.
    """
    grid = np.arange(AWA_N, dtype=float)
    area = sum(a for _, a, _ in sails)
    tab = np.zeros((N_QUANT, AWA_N))
    num_ce = np.zeros(AWA_N)
    den_ce = np.zeros(AWA_N)
    cl_sum = np.zeros(AWA_N)
    cd_sum = np.zeros(AWA_N)
    kpp_num = np.zeros(AWA_N)
    cd_jib = np.zeros(AWA_N)
    for kind, a, z in sails:
        table = TABLES[table_set][kind]
        cl, cd = _pchip(table, grid)
        b = np.ones(AWA_N)
        if kind == "jib":  # blanketed by the main when running (physics.md §6.3: off above ~135 deg)
            b = np.clip((160.0 - grid) / 25.0, 0.0, 1.0)
        cl_sum += cl * a * b
        cd_sum += cd * a * b
        kpp_num += cl * cl * a * b * KPP[kind]
        if kind == "jib":
            cd_jib += cd * a * b
        w = a * b * np.sqrt(cl * cl + cd * cd)
        num_ce += w * z
        den_ce += w
    tab[T_CL] = cl_sum / area
    tab[T_CDP] = cd_sum / area
    with np.errstate(invalid="ignore", divide="ignore"):
        tab[T_KPP] = np.where(np.abs(cl_sum) > 1e-9, kpp_num / (area * (cl_sum / area) ** 2), KPP["main"])
        tab[T_FCDJ] = np.where(cd_sum > 1e-12, cd_jib / cd_sum, 0.0)
        tab[T_ZCE] = np.where(den_ce > 1e-12, num_ce / np.maximum(den_ce, 1e-12), sails[0][2])
    tab[T_KPP] = np.clip(tab[T_KPP], 0.0, 0.1)
    if any(kind in ("asymmetric", "symmetric", "code0") for kind, _, _ in sails):
        # downwind the ORC effective span is heff_max_spi/b rather than kheff(AWA) (physics.md §6.3);
        # heff_max_spi is not in the reference: a constant factor KITE_HEFF is used instead [E] (or the
        # kite's own, e.g. fitted to a certificate's polar)
        tab[T_KHEFF] = kite_heff
    else:
        tab[T_KHEFF] = np.interp(np.minimum(grid, 90.0), KHEFF[:, 0], KHEFF[:, 1])
    return tab, area


def spline_table(values: np.ndarray) -> np.ndarray:
    """Spline-coefficient rows (N_ROWS, AWA_N) of a sail set's quantities; the scalar row left at zero."""
    out = np.zeros((N_ROWS, AWA_N))
    for q in range(N_QUANT):
        out[4 * q : 4 * q + 4] = spline_rows(values[q])
    return out


def fcdmult_table() -> np.ndarray:
    """fcdmult(flat) on a uniform grid of 101 points over flat 0..1 (physics.md §6.3)."""
    return np.interp(np.linspace(0.0, 1.0, 101), FCDMULT[:, 0], FCDMULT[:, 1])


@njit("float64(float64[:, :, ::1], int64, int64, float64)", cache=True, error_model="numpy")  # one specialisation
def _lookup(tab, iset, q, x):
    """Quantity ``q`` of sail set ``iset`` at AWA ``x`` degrees (spline on the one-degree grid, held at the ends)."""
    return spline_eval_held(tab, iset, 4 * q, AWA_N, x)


@njit(cache=True, error_model="numpy")
def heeled_plane_wind(sphi, cphi, U, V, p, r, tws, gamma_t, h, x_ce):
    """(u_A, v_A): the air's velocity relative to a point h above G and x_ce forward of it on the heeled
    mast, in the plane normal to the mast (physics.md §6.1; rates included). The flow a sail or the
    mast itself feels."""
    ua = -tws * math.cos(gamma_t) - U + r * h * sphi
    va = (-tws * math.sin(gamma_t) - V - r * x_ce) * cphi - p * h
    return ua, va


@njit(cache=True, error_model="numpy")
def apparent_wind(sphi, cphi, U, V, p, r, tws, gamma_t, h, x_ce):
    """Apparent wind at a point h above G on the heeled mast (physics.md §6.1): (AWS, AWA_e, u_A, v_A).

    ``gamma_t`` is the true-wind angle from the heading (positive from starboard), ``tws`` the true wind
    at that point's height; the heel enters as its sine and cosine. AWA_e is positive when the wind
    comes over starboard.
    """
    ua, va = heeled_plane_wind(sphi, cphi, U, V, p, r, tws, gamma_t, h, x_ce)
    aws = math.sqrt(ua * ua + va * va)
    awa = math.atan2(-va, -ua)
    return aws, awa, ua, va


@njit(cache=True, error_model="numpy")
def instrument_wind(cphi, U, V, tws, gamma_t, zg, h_mast, z0, inv_log_ref):
    """The apparent wind the masthead instruments report: (AWS, AWA, TWS at the masthead).

    The wind at the masthead's height (h_mast above G on the heeled mast; log profile, physics.md §6.1)
    relative to the boat's velocity (U, V), in the horizontal plane: a race boat's instrument system
    corrects the vane for heel and, with its motion sensor, for the mast's swing with roll and yaw rate
    (the sails' own apparent wind, ``apparent_wind``, is the heeled-plane one at the centre of effort,
    rates included). The helmsman steers by it in fixed-AWA mode, as a helmsman steers by the
    instruments' AWA [E].
    """
    tws_m = tws * log_profile(zg + h_mast * cphi, z0, inv_log_ref)
    ua = -tws_m * math.cos(gamma_t) - U
    va = -tws_m * math.sin(gamma_t) - V
    return math.sqrt(ua * ua + va * va), math.atan2(-va, -ua), tws_m


@njit(cache=True, error_model="numpy")
def optimal_coefficients(tab, iset, awa_abs, flat, reef, fcd_tab, fcd_row, fractionality):
    """Whole-rig Cl, Cd and CE height above the WL of an optimally trimmed sail set (ORC, physics.md §6.3).

    ``tab`` is the model's sail-set array, ``fcd_tab[fcd_row]`` the fcdmult(flat) table on 0..1 step 0.01.
    """
    a_deg = awa_abs / DEG
    cl_max = _lookup(tab, iset, T_CL, a_deg)
    cd_p = _lookup(tab, iset, T_CDP, a_deg)
    kpp = _lookup(tab, iset, T_KPP, a_deg)
    f_cdj = _lookup(tab, iset, T_FCDJ, a_deg)
    z_ce = _lookup(tab, iset, T_ZCE, a_deg)
    kheff = _lookup(tab, iset, T_KHEFF, a_deg)
    fcd = spline_eval(fcd_tab, fcd_row, 101, flat * 100.0)
    area = tab[iset, T_SCALARS, S_AREA]
    a_eff = area * reef * reef
    h_eff = tab[iset, T_SCALARS, S_HEFF0] * kheff * reef
    ce = kpp + a_eff / (math.pi * h_eff * h_eff)
    cd = cd_p * (flat * fcd * f_cdj + (1.0 - f_cdj)) + ce * cl_max * cl_max * flat * flat * fcd
    cl = flat * cl_max
    twist = 1.0 - 0.203 * (1.0 - flat) - 0.451 * (1.0 - flat) * (1.0 - fractionality)
    return cl, cd, z_ce * reef * twist


@njit(cache=True, error_model="numpy")
def optimal_sheet(awa_abs, gmin, gmax):
    """The trimmer's optimum sheeting angle for an AWA: eased to keep the optimum incidence [E]."""
    g = awa_abs - ALPHA_OPT
    if g < gmin:
        g = gmin
    if g > gmax:
        g = gmax
    return g


@njit(cache=True, error_model="numpy")
def incidence_coefficients(alpha, cl_o, cd_o, alpha_o):
    """Cl, Cd at sail incidence ``alpha`` (relative to the side the sail is set on) given the optimum.

    ``cl_o, cd_o`` are the optimal-trim coefficients at the current AWA and ``alpha_o`` the incidence
    at which they are reached. Seed §3.1 Figs 1–2; shape of each branch physics.md §6.5 [E].
    """
    if alpha >= alpha_o:
        d = (alpha - alpha_o) / STALL_WIDTH
        b = 1.0 - math.exp(-d * d)
        s2 = math.sin(2.0 * alpha)
        sa = math.sin(alpha)
        cl = (1.0 - b) * cl_o + b * 0.5 * CDMAX_SAIL * s2
        cd = (1.0 - b) * cd_o + b * (CD_FLOG + CDMAX_SAIL * sa * sa)
        return cl, cd
    if alpha >= 0.0:
        x = alpha / alpha_o
        s = math.sin(0.5 * math.pi * x)
        return cl_o * s, CD_FLOG + (cd_o - CD_FLOG) * s * s
    if alpha >= -BACK_ALPHA:
        return 0.0, CD_FLOG
    # a sail held on the wrong side backs: an inverted flat plate, ramped in over 10 degrees
    ab = -alpha
    w = (ab - BACK_ALPHA) / (10.0 * DEG)
    if w > 1.0:
        w = 1.0
    sa = math.sin(ab)
    cl = -w * BACK_EFF * 0.5 * CDMAX_SAIL * math.sin(2.0 * ab)
    cd = CD_FLOG + w * BACK_EFF * CDMAX_SAIL * sa * sa
    return cl, cd

