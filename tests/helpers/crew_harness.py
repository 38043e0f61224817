"""A test-only harness for the crew: one boat, steady uniform wind, RK4 with the crew ticking between steps.

Not the race kernel (that is ``race.py``): a small compiled loop that exercises the crew against the one
physics. Per step: every ``k_helm`` steps the helmsman ticks, every ``k_trim`` steps the trimmer (both
read the observation of ``crew.observation.observe``), then one RK4 step of ``dynamics.rhs_steady``
with the commands held. A schedule of rows (t_from, mode, target) plays the navigator. Every
``k_rec`` steps the observation vector is recorded into a preallocated array.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit

from layline import vpp
from layline.crew.helmsman import helm_step
from layline.crew.observation import NOBS, observe
from layline.crew.trimmer import trim_step
from layline.integrate import new_work, rk4_step
from layline.yacht import dynamics as dyn
from layline.yacht.model import build_model
from layline.yacht.params import load_yacht

DT = 0.05
K_HELM = 2  # 10 Hz
K_TRIM = 10  # 2 Hz
REC_TARGET = NOBS  # extra recorded columns: the helmsman's current target and the navigator's mode
REC_MODE = NOBS + 1
N_REC_COLS = NOBS + 2


@njit(cache=True)
def sail(y, cmd, model, tws, twd, dt, n_steps, k_helm, k_trim, hp, hs, tp, ts, sched, k_rec, out, rec, obs,
         work):
    """Sail ``n_steps`` steps of ``dt`` from t = 0; ``out[n_steps // k_rec + 1, N_REC_COLS]`` gets records."""
    rec0 = rec[:0]
    args = (cmd, tws, twd, model, rec0)
    row = 0
    j = 0
    for i in range(n_steps + 1):
        t = i * dt
        while row + 1 < sched.shape[0] and sched[row + 1, 0] <= t:
            row += 1
        mode = sched[row, 1]
        target = sched[row, 2]
        do_helm = i % k_helm == 0
        do_trim = i % k_trim == 0
        do_rec = i % k_rec == 0
        if do_helm or do_trim or do_rec:
            observe(t, y, cmd, tws, twd, model, rec, obs)
        if do_rec:
            for c in range(obs.shape[0]):
                out[j, c] = obs[c]
            out[j, obs.shape[0]] = hs[4]
            out[j, obs.shape[0] + 1] = mode
            j += 1
        if i == n_steps:
            break
        if do_helm:
            cmd[dyn.C_DELTA] = helm_step(hs, hp, obs, k_helm * dt, mode, target)
        if do_trim:
            trim_step(ts, tp, obs, k_trim * dt, cmd)
        rk4_step(dyn.rhs_steady, t, y, dt, args, work)
        if not np.isfinite(y[dyn.IU]):
            break
    return j


def equilibrium_state(model, tws: float, twd: float, twa_track: float, flat: float = 1.0, reef: float = 1.0,
                      sail_set: int = 0) -> np.ndarray:
    """The VPP's steady state at a signed TWA from the track as a dynamic state (rudder and sheet set)."""
    z = vpp.equilibrium(model, tws, abs(twa_track), sail_set, flat, reef)
    assert z is not None, (tws, twa_track)
    s = 1.0 if twa_track >= 0.0 else -1.0
    u, v, phi, delta = z
    leeway = math.atan2(-v, u)
    y = np.zeros(dyn.NSTATE)
    y[dyn.IPSI] = twd - s * (abs(twa_track) - leeway)
    y[dyn.IU] = u
    y[dyn.IV] = s * v
    y[dyn.IPHI] = s * phi
    y[dyn.IDELTA] = s * delta
    return y


def run(model, y0, hp, hs, tp, ts, sched, t_end: float, tws: float, twd: float = 0.0, dt: float = DT,
        k_helm: int = K_HELM, k_trim: int = K_TRIM, k_rec: int = 2, cmd=None, sail_set: int = 0):
    """Sail from ``y0`` to ``t_end``; returns (times, records, final state, final command)."""
    y = np.array(y0, dtype=float)
    if cmd is None:
        cmd = dyn.new_command(sail_set=sail_set)
        cmd[dyn.C_DELTA] = y[dyn.IDELTA]
        cmd[dyn.C_CREW] = 1.0 if math.sin(twd - y[dyn.IPSI]) >= 0.0 else -1.0
    n = int(round(t_end / dt))
    out = np.full((n // k_rec + 1, N_REC_COLS), np.nan)
    rec = np.zeros(dyn.NREC)
    obs = np.zeros(NOBS)
    work = new_work(dyn.NSTATE)
    sched = np.ascontiguousarray(sched, dtype=float)
    j = sail(y, cmd, model, float(tws), float(twd), float(dt), n, k_helm, k_trim, hp, hs, tp, ts, sched,
             k_rec, out, rec, obs, work)
    out = out[:j]
    return out[:, 0], out, y, cmd


def weather_helm_table(yacht, tws: float, twa_deg=(35, 40, 50, 60, 75, 90, 110, 130, 150, 170, 180)):
    """The open-loop weather-helm table from the VPP polar's equilibrium rudder angles (seed §5.1).

    The polar's points are the VPP's best trim and sail set at each TWA. Row 0 is |TWA| from the heading
    (the polar's TWA from the track less the leeway), row 1 the balancing rudder on starboard tack. Below
    close-hauled the offset is held at its close-hauled value (the helmsman does not steer there), down
    to 0 at head to wind.
    """
    pol = vpp.polar(yacht, np.array([tws]), np.radians(np.asarray(twa_deg, dtype=float)))
    xs, ds = [0.0], [0.0]
    for j in range(len(twa_deg)):
        if not pol.feasible[0, j]:
            continue
        x = float(pol.twa[j] - pol.leeway[0, j])
        if x > xs[-1]:
            if len(xs) == 1:  # hold the close-hauled value down to 10 deg off head to wind
                xs.append(math.radians(10.0))
                ds.append(float(pol.rudder[0, j]))
            xs.append(x)
            ds.append(float(pol.rudder[0, j]))
    return np.array([xs, ds])


def wrap_deg(a):
    """Wrap degrees into (-180, 180]."""
    return (np.asarray(a) + 180.0) % 360.0 - 180.0


def manoeuvre_metrics(t, out, t0: float, settle: float = 20.0, band_deg: float = 3.0) -> dict:
    """Numbers of a tack or gybe started at ``t0``: turn, duration, speed loss and recovery, heel, overshoot.

    Before = mean over [t0 - 10, t0); after = mean over the last ``settle`` seconds of the record. The
    turn ends when the heading first comes within ``band_deg`` of the settled new heading.
    """
    from layline.crew.observation import O_AWA_INST, O_COG, O_HEADING, O_HEEL, O_RUDDER, O_SPEED

    before = (t >= t0 - 10.0) & (t < t0)
    after = t >= t[-1] - settle
    during = t >= t0
    deg = np.degrees
    h = deg(np.unwrap(out[:, O_HEADING]))
    cog = deg(np.unwrap(out[:, O_COG]))
    h0, h1 = h[before].mean(), h[after].mean()
    c0, c1 = cog[before].mean(), cog[after].mean()
    turn = h1 - h0
    within = during & (np.abs(h - h1) < band_deg)
    t_end = t[within][0] if within.any() else np.inf
    u = out[:, O_SPEED]
    u0 = u[before].mean()
    i_min = np.argmin(np.where(during, u, np.inf))
    rec = during & (t > t[i_min]) & (u >= 0.95 * u0)
    t_rec = t[rec][0] if rec.any() else np.inf
    awa = deg(out[:, O_AWA_INST])
    s_new = np.sign(awa[after].mean())
    awa_new = np.abs(awa[after].mean())
    new_side = during & (np.sign(awa) == s_new)
    overshoot = (np.abs(awa[new_side]).max() - awa_new) if new_side.any() else np.nan
    # heading overshoot beyond the settled new heading, in the direction of the turn
    h_over = (np.sign(turn) * (h[during] - h1)).max()
    return dict(
        turn_deg=turn, cog_turn_deg=c1 - c0, duration_s=t_end - t0, speed_before=u0,
        min_speed_ratio=u[i_min] / u0, t_min_speed_s=t[i_min] - t0, recovery_s=t_rec - t0,
        heel_before_deg=deg(out[before, O_HEEL].mean()), heel_after_deg=deg(out[after, O_HEEL].mean()),
        awa_overshoot_deg=overshoot, heading_overshoot_deg=h_over,
        rudder_max_deg=deg(np.abs(out[during, O_RUDDER]).max()),
    )


@functools.cache
def boat(name: str, tws: float):
    """(yacht, model, weather-helm table) of a built-in yacht at a TWS, built once per session."""
    yacht = load_yacht(name)
    model = build_model(yacht)
    return yacht, model, weather_helm_table(yacht, tws)


def observation_of(model, y, tws: float, twd: float, sail_set: int = 0) -> np.ndarray:
    """The observation of a state with the rudder held and the crew to windward."""
    cmd = dyn.new_command(sail_set=sail_set)
    cmd[dyn.C_DELTA] = y[dyn.IDELTA]
    cmd[dyn.C_CREW] = 1.0 if math.sin(twd - y[dyn.IPSI]) >= 0.0 else -1.0
    obs = np.zeros(NOBS)
    observe(0.0, y, cmd, tws, twd, model, np.zeros(dyn.NREC), obs)
    return obs
