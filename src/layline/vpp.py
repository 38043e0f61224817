"""The steady-state VPP: equilibria of the same forces the time-domain model integrates.

For a true wind speed and angle the unknowns are boat speed U, sway V (leeway), heel phi and rudder
angle delta; the equations are those of ``yacht.dynamics.evaluate`` with p = r = 0 — surge, sway and
roll balanced and yaw balanced by the rudder. The crew sits fully to windward and the sails are
optimally trimmed (the first trimming mode of seed §5.2). Over the trim controls (flat, reef, as in
the ORC VPP, physics.md §6.3) and the sail sets (jib or each kite) the fastest feasible equilibrium
is kept: heel within the yacht's limit and rudder within its travel. All points of a polar are solved
together in one compiled, threaded call (Newton with a finite-difference Jacobian, warm-started
along the TWA sweep; golden-section search over a depowering parameter). TWA is measured from the
boat's track through the water, as in ORC-type VPPs: the heading is TWA - leeway off the wind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from layline.errors import ConfigError
from layline.units import DEG, KNOT
from layline.yacht import dynamics as dyn
from layline.yacht.model import YachtModel, build_model, sail_set_names
from layline.yacht.params import Yacht

FLAT_MIN = 0.62  # ORC flat range (physics.md §6.3)
REEF_MIN = 0.6
HEEL_PENALTY = 20.0  # m/s of speed per radian of heel beyond the limit, in the search objective
NEWTON_MAX = 40
N_TRIM_SCAN = 5  # depowering parameter values scanned before the golden section (best_trim)
N_TRIM_GOLDEN = 10  # golden-section steps on the scan's bracket (width 0.5 -> 0.004)
N_VMG_GOLDEN = 12  # golden-section steps on the VMG scan's bracket (2 steps of 3-5 deg -> < 0.02 deg)
# indices of the solution vector
S_U, S_V, S_PHI, S_DELTA = 0, 1, 2, 3


@njit(cache=True)
def _copy(src, dst):
    """dst[:n] = src (n = len(src)) as a loop: slice assignment compiles numba's shape-error formatting."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True)
def _residual(z, tws, twa, iset, flat, reef, m, y, cmd, dy, out):
    y[:] = 0.0
    y[dyn.IPHI] = z[S_PHI]
    y[dyn.IU] = z[S_U]
    y[dyn.IV] = z[S_V]
    y[dyn.IDELTA] = z[S_DELTA]
    s = 1.0 if twa >= 0.0 else -1.0
    cmd[dyn.C_DELTA] = z[S_DELTA]
    cmd[dyn.C_GAMMA] = 0.0
    cmd[dyn.C_FLAT] = flat
    cmd[dyn.C_REEF] = reef
    cmd[dyn.C_MODE] = dyn.MODE_OPTIMAL
    cmd[dyn.C_SET] = iset
    cmd[dyn.C_CREW] = s
    # the polar's TWA is measured from the track through the water (as in the ORC VPP's wind triangle,
    # physics.md §6.1): the heading is the track turned toward the wind by the leeway
    leeway = math.atan2(-z[S_V], z[S_U])
    dyn.evaluate(y, cmd, tws, twa - leeway, m, dy, dy[:0])
    # scale to forces and moments: accelerations times the effective masses at p = r = 0
    c = math.cos(z[S_PHI])
    sn = math.sin(z[S_PHI])
    out[0] = dy[dyn.IU] * (m.m + m.mx) / m.weight
    out[1] = dy[dyn.IV] * (m.m + m.my * c * c + m.mz * sn * sn) / m.weight
    out[2] = dy[dyn.IP] * m.ixx_t / (m.weight * m.lwl)
    out[3] = dy[dyn.IR] * (m.iyy_t * sn * sn + m.izz_t * c * c) / (m.weight * m.lwl)


@njit(cache=True)
def _solve4(A, b, x):
    """Gaussian elimination with partial pivoting for a 4x4 system; False when singular."""
    M = A.copy()
    v = b.copy()
    n = 4
    for k in range(n):
        piv = k
        best = abs(M[k, k])
        for i in range(k + 1, n):
            if abs(M[i, k]) > best:
                best = abs(M[i, k])
                piv = i
        if best < 1e-14:
            return False
        if piv != k:
            for j in range(n):
                t = M[k, j]
                M[k, j] = M[piv, j]
                M[piv, j] = t
            t = v[k]
            v[k] = v[piv]
            v[piv] = t
        for i in range(k + 1, n):
            f = M[i, k] / M[k, k]
            for j in range(k, n):
                M[i, j] -= f * M[k, j]
            v[i] -= f * v[k]
    for i in range(n - 1, -1, -1):
        s = v[i]
        for j in range(i + 1, n):
            s -= M[i, j] * x[j]
        x[i] = s / M[i, i]
    return True


@njit(cache=True)
def solve_equilibrium(z, tws, twa, iset, flat, reef, m, tol):
    """Newton iteration from ``z`` (updated in place); returns True on convergence to a physical state."""
    y = np.zeros(dyn.NSTATE)
    cmd = np.zeros(dyn.NCMD)
    dy = np.zeros(dyn.NSTATE)
    r0 = np.zeros(4)
    r1 = np.zeros(4)
    J = np.zeros((4, 4))
    dz = np.zeros(4)
    zp = np.zeros(4)
    steps = np.array([1e-5, 1e-5, 1e-6, 1e-6])
    limits = np.array([0.5, 0.15, 4.0 * DEG, 3.0 * DEG])
    for _ in range(NEWTON_MAX):
        _residual(z, tws, twa, iset, flat, reef, m, y, cmd, dy, r0)
        err = abs(r0[0]) + abs(r0[1]) + abs(r0[2]) + abs(r0[3])
        if err < tol:
            return z[S_U] > 0.0 and abs(z[S_PHI]) < 80.0 * DEG
        for j in range(4):
            _copy(z, zp)
            zp[j] += steps[j]
            _residual(zp, tws, twa, iset, flat, reef, m, y, cmd, dy, r1)
            for i in range(4):
                J[i, j] = (r1[i] - r0[i]) / steps[j]
        for i in range(4):
            r1[i] = -r0[i]
        if not _solve4(J, r1, dz):
            return False
        scale = 1.0
        for i in range(4):
            if abs(dz[i]) * scale > limits[i]:
                scale = limits[i] / abs(dz[i])
        for i in range(4):
            z[i] += scale * dz[i]
        if z[S_U] < 0.05:
            z[S_U] = 0.05
    return False


@njit(cache=True)
def _depower(d):
    """One search parameter for both depowering controls: flatten first, then reef."""
    if d <= 0.5:
        return 1.0 - (1.0 - FLAT_MIN) * d / 0.5, 1.0
    return FLAT_MIN, 1.0 - (1.0 - REEF_MIN) * (d - 0.5) / 0.5


@njit(cache=True)
def _objective(z, tws, twa, iset, d, m, heel_max, tol):
    flat, reef = _depower(d)
    ok = solve_equilibrium(z, tws, twa, iset, flat, reef, m, tol)
    if not ok:
        return -1e9
    over = abs(z[S_PHI]) - heel_max
    val = math.hypot(z[S_U], z[S_V])  # boat speed through the water
    if over > 0.0:
        val -= HEEL_PENALTY * over
    if abs(z[S_DELTA]) > m.rudder_max:
        val -= 100.0
    return val


@njit(cache=True)
def best_trim(z, tws, twa, iset, m, heel_max, tol, out):
    """Fastest equilibrium over the depowering parameter for one sail set; fills ``out`` and ``z``.

    out = [U, V, phi, delta, flat, reef, feasible]. ``z`` holds the warm start and returns the optimum.
    Speed is not unimodal in the depowering parameter everywhere (near the heel limit a flatter, fully
    reefed trim and a fuller, heeled one can both be local optima), so a coarse scan of
    N_TRIM_SCAN points picks the bracket a golden-section search then refines. The equations also have
    a slow root (the boat pinched, the sails barely drawing) that a start can fall into and a chain
    of warm starts then follows: at full power in a breeze from the guess, when depowered in light
    air. So the scan runs both ways, from full power to the most depowered trim and back, each chain
    warm-started from the guess and then along itself; the fastest point of either wins.
    """
    gr = 0.5 * (math.sqrt(5.0) - 1.0)
    z0 = z.copy()
    zbest = z.copy()
    best_f = -1e18
    best_i = 0
    zk = z.copy()
    for k in range(2 * N_TRIM_SCAN):
        i = k if k < N_TRIM_SCAN else 2 * N_TRIM_SCAN - 1 - k
        if k == N_TRIM_SCAN:
            _copy(z0, zk)  # the second chain starts afresh from the most depowered end
        d = i / (N_TRIM_SCAN - 1.0)
        f = _objective(zk, tws, twa, iset, d, m, heel_max, tol)  # warm-started along the chain
        if f > best_f:
            best_f = f
            best_i = i
            _copy(zk, zbest)
        if f <= -1e8:
            _copy(z0, zk)  # a failed solve leaves no warm start: go on afresh
    best_d = best_i / (N_TRIM_SCAN - 1.0)
    a = max(best_d - 1.0 / (N_TRIM_SCAN - 1.0), 0.0)
    b = min(best_d + 1.0 / (N_TRIM_SCAN - 1.0), 1.0)
    c = b - gr * (b - a)
    dd = a + gr * (b - a)
    zc = zbest.copy()
    fc = _objective(zc, tws, twa, iset, c, m, heel_max, tol)
    zd = zbest.copy()
    fd = _objective(zd, tws, twa, iset, dd, m, heel_max, tol)
    for _ in range(N_TRIM_GOLDEN):
        if fc >= fd:
            b = dd
            dd = c
            fd = fc
            _copy(zc, zd)
            c = b - gr * (b - a)
            fc = _objective(zc, tws, twa, iset, c, m, heel_max, tol)
        else:
            a = c
            c = dd
            fc = fd
            _copy(zd, zc)
            dd = a + gr * (b - a)
            fd = _objective(zd, tws, twa, iset, dd, m, heel_max, tol)
    if fc > best_f or fd > best_f:
        if fc >= fd:
            best_d, best_f = c, fc
            _copy(zc, zbest)
        else:
            best_d, best_f = dd, fd
            _copy(zd, zbest)
    flat, reef = _depower(best_d)
    _copy(zbest, z)
    out[0] = z[S_U]
    out[1] = z[S_V]
    out[2] = z[S_PHI]
    out[3] = z[S_DELTA]
    out[4] = flat
    out[5] = reef
    feasible = best_f > -1e8 and abs(z[S_PHI]) <= heel_max + 0.5 * DEG and abs(z[S_DELTA]) <= m.rudder_max
    out[6] = 1.0 if feasible else 0.0
    return best_f


@njit(cache=True)
def _guess(z, tws, twa):
    s = 1.0 if twa >= 0.0 else -1.0
    z[S_U] = max(0.3, min(0.6 * tws, 4.0))
    z[S_V] = -s * 0.04 * z[S_U]
    z[S_PHI] = -s * 8.0 * DEG
    z[S_DELTA] = 0.0


@njit(cache=True)
def solve_point(tws, twa, m, heel_max, n_sets, set_mask, zs, out):
    """Best sail set and trim at one (TWS, TWA); ``zs[n_sets, 4]`` are per-set warm starts.

    out = [U, V, phi, delta, flat, reef, feasible, set].
    """
    tol = 1e-9
    tmp = np.zeros(7)
    best = -1e18
    zf = np.zeros(4)
    tmp2 = np.zeros(7)
    for k in range(n_sets):
        if not set_mask[k]:
            continue
        z = zs[k]
        if z[S_U] <= 0.0:
            _guess(z, tws, twa)
        f = best_trim(z, tws, twa, k, m, heel_max, tol, tmp)
        # a warm start can sit on another branch: also solve from a fresh guess, keep the better
        _guess(zf, tws, twa)
        f2 = best_trim(zf, tws, twa, k, m, heel_max, tol, tmp2)
        if f2 > f + 1e-9 and tmp2[6] > 0.5 or tmp[6] < 0.5 <= tmp2[6]:
            f = f2
            _copy(tmp2, tmp)
            _copy(zf, z)
        if tmp[6] > 0.5 and f > best:
            best = f
            _copy(tmp, out)
            out[7] = k
        elif best <= -1e18 + 1.0 and f > -1e8:
            _copy(tmp, out)
            out[7] = k
    if best <= -1e18 + 1.0:
        out[6] = 0.0
    return best


@njit(cache=True)
def _solve_row(tws, twa_arr, m, heel_max, set_mask, row):
    """One TWS of a polar, warm-started along TWA."""
    n_sets = set_mask.shape[0]
    zs = np.zeros((n_sets, 4))
    for j in range(twa_arr.shape[0]):
        solve_point(tws, twa_arr[j], m, heel_max, n_sets, set_mask, zs, row[j])


@njit(cache=True, parallel=True)
def solve_grid(tws_arr, twa_arr, m, heel_max, set_mask, result):
    """All points of a polar, threaded over TWS, warm-started along TWA; result[n_tws, n_twa, 8]."""
    for i in prange(tws_arr.shape[0]):
        _solve_row(tws_arr[i], twa_arr, m, heel_max, set_mask, result[i])


@njit(cache=True)
def _vmg_value(tmp, twa, sign):
    return sign * math.hypot(tmp[0], tmp[1]) * math.cos(twa) if tmp[6] > 0.5 else -1e9


@njit(cache=True)
def _vmg_search(tws, lo, hi, step, sign, m, heel_max, set_mask, out):
    """The best VMG (sign +1 upwind, -1 downwind) over TWA in [lo, hi]: a scan every ``step`` (warm
    started along it) picks the bracket, a golden-section search refines it. A golden section over the
    whole range alone can be led off by one infeasible or badly converged point (it once returned the
    first interior point, 52.8°, as an IACC's beat)."""
    n_sets = set_mask.shape[0]
    zs = np.zeros((n_sets, 4))
    tmp = np.zeros(8)
    n = int(round((hi - lo) / step)) + 1
    best = -1e18
    best_twa = lo
    for i in range(n):
        twa = lo + (hi - lo) * i / (n - 1.0)
        solve_point(tws, twa, m, heel_max, n_sets, set_mask, zs, tmp)
        f = _vmg_value(tmp, twa, sign)
        if f > best:
            best = f
            best_twa = twa
    h = (hi - lo) / (n - 1.0)
    a = max(best_twa - h, lo)
    b = min(best_twa + h, hi)
    gr = 0.5 * (math.sqrt(5.0) - 1.0)
    zs[:, :] = 0.0
    c = b - gr * (b - a)
    d = a + gr * (b - a)
    solve_point(tws, c, m, heel_max, n_sets, set_mask, zs, tmp)
    fc = _vmg_value(tmp, c, sign)
    solve_point(tws, d, m, heel_max, n_sets, set_mask, zs, tmp)
    fd = _vmg_value(tmp, d, sign)
    for _ in range(N_VMG_GOLDEN):
        if fc >= fd:
            b = d
            d = c
            fd = fc
            c = b - gr * (b - a)
            solve_point(tws, c, m, heel_max, n_sets, set_mask, zs, tmp)
            fc = _vmg_value(tmp, c, sign)
        else:
            a = c
            c = d
            fc = fd
            d = a + gr * (b - a)
            solve_point(tws, d, m, heel_max, n_sets, set_mask, zs, tmp)
            fd = _vmg_value(tmp, d, sign)
    twa = 0.5 * (a + b)
    solve_point(tws, twa, m, heel_max, n_sets, set_mask, zs, out)
    if _vmg_value(out, twa, sign) < best - 1e-9:  # the refinement lost the scan's best: keep that
        twa = best_twa
        zs[:, :] = 0.0
        solve_point(tws, twa, m, heel_max, n_sets, set_mask, zs, out)
    out[8] = twa


@njit(cache=True)
def _vmg_pair(k, tws_arr, m, heel_max, beat_mask, run_mask, up, down):
    i = k // 2
    if k % 2 == 0:
        _vmg_search(tws_arr[i], 25.0 * DEG, 70.0 * DEG, 3.0 * DEG, 1.0, m, heel_max, beat_mask, up[i])
    else:
        _vmg_search(tws_arr[i], 110.0 * DEG, 180.0 * DEG, 5.0 * DEG, -1.0, m, heel_max, run_mask, down[i])


@njit(cache=True, parallel=True)
def solve_vmg(tws_arr, m, heel_max, beat_mask, run_mask, up, down):
    """Best upwind and downwind VMG points per TWS: up/down[n_tws, 9] (solution, set, TWA)."""
    for k in prange(2 * tws_arr.shape[0]):
        _vmg_pair(k, tws_arr, m, heel_max, beat_mask, run_mask, up, down)


def beat_sets(mask: np.ndarray) -> np.ndarray:
    """The sail sets the beat is searched with: the upwind set (0, main + jib) when it is allowed, else
    the allowed ones. A boat beats with its upwind sails, not a spinnaker, gennaker or code zero: the ORC
    rig model has an upwind configuration (main + headsail, physics.md §6.3) apart from the downwind one,
    and the spinnaker tables (§6.2) start at 28° of AWA with no lift. A kite solved close-hauled finds no
    equilibrium within the trim search and its Newton solves use their whole iteration budget: on the
    YD-41's 7-wind polar the kites made the beat search 13 times as long and never won a point (the
    polars, golden digests and shipped target tables are the same to the bit without them)."""
    beat = np.zeros_like(mask)
    if mask[0]:
        beat[0] = True
        return beat
    return mask.copy()


@dataclass(frozen=True)
class Polar:
    """A solved polar: SI arrays over (TWS, TWA) plus the best VMG points per TWS."""

    yacht: str
    tws: np.ndarray  # [m/s] at 10 m
    twa: np.ndarray  # [rad], 0..pi
    speed: np.ndarray  # boat speed [m/s], (n_tws, n_twa)
    heel: np.ndarray  # [rad] (negative: starboard-tack points heel to port)
    leeway: np.ndarray  # [rad]
    rudder: np.ndarray  # [rad]
    flat: np.ndarray
    reef: np.ndarray
    sail_set: np.ndarray  # index into sail_sets
    feasible: np.ndarray  # bool
    sail_sets: list[str]
    beat_twa: np.ndarray  # (n_tws,)
    beat_speed: np.ndarray
    beat_vmg: np.ndarray
    run_twa: np.ndarray
    run_speed: np.ndarray
    run_vmg: np.ndarray
    solution: np.ndarray = field(repr=False)  # raw (n_tws, n_twa, 8) for warm starts and tests

    def speed_kn(self) -> np.ndarray:
        """Boat speed in knots, (n_tws, n_twa)."""
        return self.speed / KNOT


def _unpack(res: np.ndarray):
    u, v = res[..., 0], res[..., 1]
    speed = np.hypot(u, v)
    leeway = np.arctan2(-v, u)
    return speed, leeway


def polar(
    yacht: Yacht | YachtModel,
    tws: np.ndarray,
    twa: np.ndarray,
    heel_max: float | None = None,
    sail_sets: list[str] | None = None,
    names: list[str] | None = None,
) -> Polar:
    """Solve the polar of a yacht on a grid of TWS [m/s] × TWA [rad] (starboard tack, 0 < TWA <= pi)."""
    if isinstance(yacht, Yacht):
        model = build_model(yacht)
        names = sail_set_names(yacht)
        name = yacht.name
        hmax = math.radians(yacht.max_heel_deg) if heel_max is None else heel_max
    else:
        model = yacht
        names = names or [f"set{k}" for k in range(model.sail_tab.shape[0])]
        name = "yacht"
        hmax = math.radians(30.0) if heel_max is None else heel_max
    tws = np.asarray(tws, dtype=float)
    twa = np.asarray(twa, dtype=float)
    if tws.ndim != 1 or tws.size == 0 or np.any(~np.isfinite(tws)) or np.any(tws <= 0.0):
        raise ConfigError(f"tws = {tws.tolist()}: expected positive wind speeds")
    if twa.ndim != 1 or twa.size == 0 or np.any(twa <= 0.0) or np.any(twa > math.pi + 1e-12):
        raise ConfigError(f"twa = {np.degrees(twa).round(3).tolist()} deg: expected angles in (0, 180]")
    mask = np.ones(len(names), dtype=np.bool_)
    if sail_sets is not None:
        unknown = [s for s in sail_sets if s not in names]
        if unknown:
            raise ConfigError(f"sail_sets = {unknown}: expected names among {names}")
        mask[:] = [n in sail_sets for n in names]
    beat_mask = beat_sets(mask)
    res = np.zeros((tws.size, twa.size, 8))
    up = np.zeros((tws.size, 9))
    down = np.zeros((tws.size, 9))
    if tws.size > 1:  # threads over TWS; a single TWS (the race builder's case) skips the threaded compile
        solve_grid(tws, twa, model, hmax, mask, res)
        solve_vmg(tws, model, hmax, beat_mask, mask, up, down)
    else:
        _solve_row(tws[0], twa, model, hmax, mask, res[0])
        _vmg_pair(0, tws, model, hmax, beat_mask, mask, up, down)
        _vmg_pair(1, tws, model, hmax, beat_mask, mask, up, down)
    speed, leeway = _unpack(res)
    us, _ = _unpack(up)
    ds, _ = _unpack(down)
    return Polar(
        yacht=name,
        tws=tws,
        twa=twa,
        speed=speed,
        heel=res[..., 2].copy(),
        leeway=leeway,
        rudder=res[..., 3].copy(),
        flat=res[..., 4].copy(),
        reef=res[..., 5].copy(),
        sail_set=res[..., 7].astype(int),
        feasible=res[..., 6] > 0.5,
        sail_sets=list(names),
        beat_twa=up[:, 8].copy(),
        beat_speed=us,
        beat_vmg=us * np.cos(up[:, 8]),
        run_twa=down[:, 8].copy(),
        run_speed=ds,
        run_vmg=-ds * np.cos(down[:, 8]),
        solution=res,
    )


def best_equilibrium(model: YachtModel, tws: float, twa: float, sail_set: int, heel_max: float) -> np.ndarray:
    """The fastest equilibrium of one sail set over the depowering controls at a track TWA [rad], as the
    polar's: [U, V, phi, delta, flat, reef, feasible]."""
    z = np.zeros(4)
    _guess(z, float(tws), float(twa))
    out = np.zeros(7)
    best_trim(z, float(tws), float(twa), int(sail_set), model, float(heel_max), 1e-10, out)
    return out


def equilibrium(
    model: YachtModel, tws: float, twa: float, sail_set: int = 0, flat: float = 1.0, reef: float = 1.0
) -> np.ndarray | None:
    """The equilibrium (U, V, phi, delta) at fixed trim, or None when none is found."""
    z = np.zeros(4)
    _guess(z, tws, twa)
    ok = solve_equilibrium(z, float(tws), float(twa), int(sail_set), float(flat), float(reef), model, 1e-10)
    return z if ok else None
