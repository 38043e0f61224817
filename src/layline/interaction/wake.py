"""Rig wakes: the wind a boat's sails disturb, shed as a heeled horseshoe vortex with its image and a viscous wake.

docs/model.md §14 gives the equations with their sources; in short:

- **Lifting line of the rig.** The sails' lift L (the force model's own ``cl`` at that moment, area and
  apparent wind at the centre of effort: ``rec`` of ``yacht.dynamics``) is carried by one bound vortex
  of circulation Γ = L / (ρ V_a z_v) (Kutta–Joukowski) standing in the rig's heeled plane from the water
  to the height z_v = (π/4) h_eff, where an elliptically loaded span rolls its tip vortex up (Anderson,
  *Fundamentals of Aerodynamics*, §5.3: b' = π b / 4); h_eff is ORC's effective span of the rig
  (physics.md §6.3) and the water surface is a plane of symmetry (the image system of Spenkuch et al.,
  "Modelling multiple yacht sailing interactions between upwind sailing yachts", a single heeled
  horseshoe vortex and image). Its sign: Γ > 0 lifts to the right of the apparent flow (starboard tack).
- **Shedding.** The bound vortex leaves a trailing vortex at its head behind it. The boat's path through
  the air is kept as a few straight legs between committed vertices (a vertex is committed when the
  apparent wind has swung ``COMMIT_ANGLE`` since the last one, the circulation has changed by
  ``COMMIT_GAMMA`` or the leg is ``COMMIT_AGE_S`` old: Spenkuch et al. shed each change of strength as a
  pair of vortex elements). A leg carries the circulation of its newer end; at each vertex a standing
  vortex carries the change of circulation there (Helmholtz: vortex lines do not end), so a tack leaves a
  strong standing vortex where the lift reversed. Vertices older than ``HISTORY_S`` are dropped.
- **Convection and decay.** Each vertex drifts with the undisturbed true wind at the vortex height,
  sampled where and when it was shed (the wake moves with the air; in the source boat's frame it streams
  away along its apparent wind). Every vortex segment is regularised with a core that grows as a
  Lamb–Oseen core, r_c² = r_c0² + 4 c_ν ν_t τ (τ its age), with the surface layer's eddy viscosity
  ν_t = κ u* z_v, u* = κ U(z_v) / ln(z_v / z0) (Prandtl's mixing length in the logarithmic layer); the
  induced velocity of a segment is the Biot–Savart law with that core (van Garrel 2003, ECN-C--03-079,
  eq. 4.15). ``C_NU`` is the empirical decay factor Spenkuch et al. also needed (docs/model.md §14.4).
- **Viscous wake.** The sails' drag less their induced drag (ORC's D_i = L² / (q π h_eff²)) leaves a
  momentum deficit along the same path: a Gaussian of width σ² = σ0² + 2 c_ν ν_t τ over the rig's height,
  carrying the momentum flux D_v (u_d = D_v / (ρ V_a √(2π) σ h_eff)), in the direction the boat moved
  through the air.
- **Effect.** At a receiving boat's centre of effort the induced air velocity Δv (horizontal) is added to
  its true wind there: its speed changes by the factor |V + Δv| / |V| and its direction turns. Hull wave
  wakes and hull windage wakes are not modelled.

Everything here is compiled and pure; the fleet's wake arrays are written only by ``commit`` and read by
``induced_velocity``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from layline.units import RHO_AIR, wrap_pi
from layline.wind.profile import log_profile
from layline.yacht import dynamics as dyn
from layline.yacht import sails as _sails

KAPPA = 0.41  # von Karman's constant
Z_V_FRACTION = math.pi / 4.0  # height of the rolled-up tip vortex in units of the effective span (elliptic)
CORE0_FRACTION = 0.1  # initial vortex core radius in units of z_v [E]
SIGMA0_FRACTION = 0.25  # initial half-width of the viscous wake in units of sqrt(sail area) [E]
C_NU = 4.0  # empirical decay factor on the surface layer's eddy viscosity (docs/model.md §14.4)
COMMIT_ANGLE = 10.0 * math.pi / 180.0  # a vertex is committed when the apparent wind has swung this much
COMMIT_GAMMA = 0.2  # ... or the circulation has changed by this fraction
COMMIT_AGE_S = 15.0  # ... or the newest leg is this old
HISTORY_S = 90.0  # vertices older than this are dropped
REACH_ZV = 6.0  # a wake is felt within this many vortex heights of its legs (beyond: < 3 % of near values)
N_VERTICES = 12  # wake vertices kept per boat

# a vertex (or the boat's current point): where and when it was shed, how it drifts, what it carries
(VX_X, VX_Y, VX_T, VX_WX, VX_WY, VX_GAM, VX_HX, VX_HY, VX_HZ, VX_VISC, VX_FX, VX_FY, VX_ZV, VX_NU, VX_SIG0,
 VX_HEFF) = range(16)
N_VX = 16
R_AWS = dyn.REC_NAMES.index("aws")
R_AWA = dyn.REC_NAMES.index("awa")
R_CL = dyn.REC_NAMES.index("cl_sail")
R_CD = dyn.REC_NAMES.index("cd_sail")


@njit(cache=True, inline="always", error_model="numpy")
def _sail_set(cmd, model):
    """The sail set the command carries, within the yacht's sail chart."""
    iset = int(cmd[dyn.C_SET])
    if iset < 0:
        return 0
    if iset >= model.sail_tab.shape[0]:
        return model.sail_tab.shape[0] - 1
    return iset


@njit(cache=True, error_model="numpy")
def source_point(y, cmd, rec, model, tws, twd, t, out):
    """The boat's current point of its wake (``VX_*`` slots) from its state, commands and last forces.

    ``tws`` [m/s at 10 m], ``twd`` [rad]: the undisturbed wind at the boat (it sets the drift and the
    eddy viscosity). Writes nothing but ``out``; a boat without lift writes Γ = 0.
    """
    psi = y[dyn.IPSI]
    phi = y[dyn.IPHI]
    iset = _sail_set(cmd, model)
    reef = cmd[dyn.C_REEF]
    area = model.sail_tab[iset, _sails.T_SCALARS, _sails.S_AREA] * reef * reef
    h_eff = model.sail_tab[iset, _sails.T_SCALARS, _sails.S_HEFF0] * reef
    aws = rec[R_AWS]
    awa = rec[R_AWA]
    q = 0.5 * RHO_AIR * aws * aws
    lift = q * area * rec[R_CL]
    drag = q * area * rec[R_CD]
    z_v = Z_V_FRACTION * h_eff
    s = 1.0 if awa >= 0.0 else -1.0
    gam = s * lift / (RHO_AIR * aws * z_v) if aws > 1e-6 else 0.0
    d_i = lift * lift / (q * math.pi * h_eff * h_eff) if q > 1e-9 else 0.0  # ORC induced drag
    d_v = drag - d_i
    if d_v < 0.0:
        d_v = 0.0
    # the apparent flow at the rig, downstream (the wind comes from psi + awa)
    fx = -math.sin(psi + awa)
    fy = -math.cos(psi + awa)
    # the rig's foot (the centre of effort's station) and its heeled head, to starboard for phi > 0
    out[VX_X] = y[dyn.IX] + model.x_ce * math.sin(psi)
    out[VX_Y] = y[dyn.IY] + model.x_ce * math.cos(psi)
    out[VX_T] = t
    u_v = tws * log_profile(z_v, model.z0, model.inv_log_zref)  # the wind at the vortex height
    out[VX_WX] = -u_v * math.sin(twd)
    out[VX_WY] = -u_v * math.cos(twd)
    out[VX_GAM] = gam
    sp = math.sin(phi)
    out[VX_HX] = z_v * sp * math.cos(psi)
    out[VX_HY] = -z_v * sp * math.sin(psi)
    out[VX_HZ] = z_v * math.cos(phi)
    out[VX_VISC] = d_v / (RHO_AIR * aws) if aws > 1e-6 else 0.0
    out[VX_FX] = fx
    out[VX_FY] = fy
    out[VX_ZV] = z_v
    ustar = KAPPA * u_v / math.log(z_v / model.z0) if z_v > model.z0 else 0.0
    out[VX_NU] = C_NU * KAPPA * ustar * z_v
    out[VX_SIG0] = SIGMA0_FRACTION * math.sqrt(area)
    out[VX_HEFF] = h_eff


@njit(cache=True, error_model="numpy")
def commit(wake, n, cur, t):
    """Update one boat's wake vertices ``wake[:n]`` (newest first) with its current point ``cur`` at t.

    Drops vertices older than HISTORY_S; commits ``cur`` as a new vertex when the apparent wind has
    swung COMMIT_ANGLE since the newest vertex, its circulation changed by COMMIT_GAMMA (or changed
    sign), or the newest vertex is COMMIT_AGE_S old. Returns the new count.
    """
    while n > 0 and t - wake[n - 1, VX_T] > HISTORY_S:
        n -= 1
    do = n == 0
    if not do:
        g0 = wake[0, VX_GAM]
        g1 = cur[VX_GAM]
        cosang = wake[0, VX_FX] * cur[VX_FX] + wake[0, VX_FY] * cur[VX_FY]
        big = max(abs(g0), abs(g1))
        do = (cosang < math.cos(COMMIT_ANGLE) or (big > 0.0 and abs(g1 - g0) > COMMIT_GAMMA * big)
              or g0 * g1 < 0.0 or t - wake[0, VX_T] >= COMMIT_AGE_S)
    if do:
        if n == wake.shape[0]:
            n -= 1
        for i in range(n, 0, -1):
            for f in range(N_VX):
                wake[i, f] = wake[i - 1, f]
        for f in range(N_VX):
            wake[0, f] = cur[f]
        n += 1
    return n


@njit(cache=True, inline="always", error_model="numpy")
def _segment(px, py, pz, ax, ay, az, bx, by, bz, gam, rc2):
    """Horizontal velocity induced at P by a straight vortex segment A -> B of circulation ``gam`` with a
    core of radius² ``rc2`` (Biot–Savart, van Garrel 2003 eq. 4.15)."""
    r1x = px - ax
    r1y = py - ay
    r1z = pz - az
    r2x = px - bx
    r2y = py - by
    r2z = pz - bz
    r1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    r2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
    if r1 < 1e-9 or r2 < 1e-9:
        return 0.0, 0.0
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    r0x = bx - ax
    r0y = by - ay
    r0z = bz - az
    r0sq = r0x * r0x + r0y * r0y + r0z * r0z
    den = cx * cx + cy * cy + cz * cz + rc2 * r0sq
    if den < 1e-18:
        return 0.0, 0.0
    k = gam / (4.0 * math.pi) * (r0x * (r1x / r1 - r2x / r2) + r0y * (r1y / r1 - r2y / r2)
                                 + r0z * (r1z / r1 - r2z / r2)) / den
    return k * cx, k * cy


@njit(cache=True, inline="always", error_model="numpy")
def _standing(px, py, pz, fx, fy, hx, hy, hz, gam, rc2):
    """A standing vortex at a vertex: from its image head up through the foot to the head (heeled)."""
    u1, v1 = _segment(px, py, pz, fx + hx, fy + hy, -hz, fx, fy, 0.0, gam, rc2)
    u2, v2 = _segment(px, py, pz, fx, fy, 0.0, fx + hx, fy + hy, hz, gam, rc2)
    return u1 + u2, v1 + v2


@njit(cache=True, inline="always", error_model="numpy")
def _trailing(px, py, pz, ax, ay, az, bx, by, bz, gam, rc2):
    """A trailing vortex A -> B at the heads and its image B' -> A' below the water."""
    u1, v1 = _segment(px, py, pz, ax, ay, az, bx, by, bz, gam, rc2)
    u2, v2 = _segment(px, py, pz, bx, by, -bz, ax, ay, -az, gam, rc2)
    return u1 + u2, v1 + v2


@njit(cache=True, inline="always", error_model="numpy")
def _core2(vx, age):
    """Core radius² of a vortex shed by vertex ``vx`` ``age`` seconds ago (Lamb–Oseen growth)."""
    r0 = CORE0_FRACTION * vx[VX_ZV]
    return r0 * r0 + 4.0 * vx[VX_NU] * age


@njit(cache=True, error_model="numpy")
def induced_velocity(px, py, pz, cur, wake, n, t):
    """Horizontal air velocity (east, north) [m/s] that one boat's wake induces at P = (px, py, pz) at t.

    ``cur``: the boat's current point (``source_point``), ``wake[:n]`` its vertices, newest first. The
    bound vortex at ``cur``, the legs cur -> v0 -> v1 ..., the standing vortices at the vertices and the
    viscous wake along the legs; a leg further than REACH_ZV vortex heights from P is skipped.
    """
    u = 0.0
    v = 0.0
    reach2 = (REACH_ZV * cur[VX_ZV]) ** 2
    # the leg ends: A (newer) and B (older), positions drifted to t
    ax = cur[VX_X]
    ay = cur[VX_Y]
    a_age = 0.0
    a = cur
    g_leg = cur[VX_GAM]
    # the bound vortex
    if (px - ax) ** 2 + (py - ay) ** 2 < reach2:
        du, dv = _standing(px, py, pz, ax, ay, a[VX_HX], a[VX_HY], a[VX_HZ], g_leg, _core2(a, 0.0))
        u += du
        v += dv
    for i in range(n):
        bvx = wake[i]
        b_age = t - bvx[VX_T]
        bx = bvx[VX_X] + bvx[VX_WX] * b_age
        by = bvx[VX_Y] + bvx[VX_WY] * b_age
        # distance from P to the leg A-B (horizontal) and where along it
        ex = bx - ax
        ey = by - ay
        le2 = ex * ex + ey * ey
        lam = ((px - ax) * ex + (py - ay) * ey) / le2 if le2 > 1e-12 else 0.0
        lc = min(max(lam, 0.0), 1.0)
        qx = ax + lc * ex - px
        qy = ay + lc * ey - py
        d2 = qx * qx + qy * qy
        age_m = a_age + lc * (b_age - a_age)
        if d2 < reach2:
            rc2 = _core2(a, age_m)
            du, dv = _trailing(px, py, pz, ax + a[VX_HX], ay + a[VX_HY], a[VX_HZ], bx + bvx[VX_HX],
                               by + bvx[VX_HY], bvx[VX_HZ], g_leg, rc2)
            u += du
            v += dv
            # the viscous wake of the leg, felt between its ends
            if 0.0 <= lam < 1.0 and a[VX_VISC] > 0.0 and pz < a[VX_HEFF]:
                sig2 = a[VX_SIG0] * a[VX_SIG0] + 2.0 * a[VX_NU] * age_m
                ud = a[VX_VISC] / (math.sqrt(2.0 * math.pi * sig2) * a[VX_HEFF]) * math.exp(-0.5 * d2 / sig2)
                u -= ud * a[VX_FX]
                v -= ud * a[VX_FY]
        # the standing vortex at B: the change of circulation from the leg before to the leg after it
        g_next = bvx[VX_GAM] if i < n - 1 else 0.0
        dg = g_next - g_leg
        if dg != 0.0 and (px - bx) ** 2 + (py - by) ** 2 < reach2:
            du, dv = _standing(px, py, pz, bx, by, bvx[VX_HX], bvx[VX_HY], bvx[VX_HZ], dg, _core2(bvx, b_age))
            u += du
            v += dv
        ax = bx
        ay = by
        a_age = b_age
        a = bvx
        g_leg = g_next
    return u, v


@njit(cache=True, error_model="numpy")
def receiver_point(y, cmd, model):
    """Where a boat's sails feel the wind: its centre of effort, heeled (east, north, height) [m]."""
    psi = y[dyn.IPSI]
    phi = y[dyn.IPHI]
    iset = _sail_set(cmd, model)
    z = model.sail_tab[iset, _sails.T_SCALARS, _sails.S_HNOM]  # the CE above G
    x = y[dyn.IX] + model.x_ce * math.sin(psi) + z * math.sin(phi) * math.cos(psi)
    yy = y[dyn.IY] + model.x_ce * math.cos(psi) - z * math.sin(phi) * math.sin(psi)
    return x, yy, model.zg + z * math.cos(phi)


@njit(cache=True, error_model="numpy")
def disturbance(tws, twd, z, model, du, dv):
    """The speed factor and direction change [rad] of the true wind (``tws`` at 10 m, from ``twd``) at
    height z when the other boats add the air velocity (du, dv) (east, north) there."""
    u_ce = tws * log_profile(z, model.z0, model.inv_log_zref)
    if u_ce < 1e-6:
        return 1.0, 0.0
    wx = -u_ce * math.sin(twd) + du
    wy = -u_ce * math.cos(twd) + dv
    w = math.sqrt(wx * wx + wy * wy)
    twd_new = math.atan2(-wx, -wy)
    return w / u_ce, wrap_pi(twd_new - twd)


def new_wake(n_boats: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Empty wake arrays for a fleet: vertices (nb, N_VERTICES, N_VX), their counts, current points."""
    return np.zeros((n_boats, N_VERTICES, N_VX)), np.zeros(n_boats, dtype=np.int64), np.zeros((n_boats, N_VX))
