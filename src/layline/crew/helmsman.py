"""The helmsman (seed §5.1): PID steering to a fixed AWA, heading or TWA, weather helm, manoeuvres, skill.

Seed §5.1 and Table 2: the helmsman reads the boat's state and the navigator's decision (a steering
mode and a target) and outputs a rudder angle target; the rudder itself is a rate-limited state of the
physics (DESIGN §3.3), so Table 2's rudder rate is the physics' response to this target.

Control law, per tick of period ``dt`` (DESIGN §3.4: between RK4 steps)::

    e      = wrap(m - T_c) / S                m = perceived AWA (FIXED_AWA) or TWA (FIXED_TWA, turns)
    e      = wrap(T_c - heading)              (FIXED_HEADING)
    delta  = g [kp e - kd (r - r_ref) + s I] + wh(twa) + noise[tick]     clipped to +-rudder_max

- ``T_c`` is the target steered to *now*: when the goal changes it moves toward it along the shorter
  arc at a limited rate (``tack_rate`` when the sign of a target AWA/TWA changes — a tack through head
  to wind or a gybe through dead downwind — else ``turn_rate``), decelerating into the goal at
  ``turn_accel``; ``r_ref`` is the yaw rate that ramp asks for (feed-forward of the turn). While the
  target moves (a manoeuvre) the integral is frozen — PD only, as the seed's "PD controller is switched
  off while manoeuvring".
- Manoeuvres in FIXED_AWA mode are triggered by the navigator's order alone. A tack or gybe is, as in
  the seed, a change of the sign of the target AWA ("the PID lets the yacht tack around without
  exhibiting unrealistic overshoots"); an order that changes the AWA by more than ``big_turn`` is a
  mark rounding (or a big bear-away / luff). Through these turns the AWA is a poor guide — at low
  speed and large leeway it swings far from its steady value, and a PID on it stalls the rudder — so
  the helmsman turns by the TWA (phase 1): to the mirrored TWA for a tack or gybe, to the TWA the wind
  triangle gives for the new AWA (``twa_for_awa``) for a rounding. When the TWA is within
  ``exit_band`` of that goal and the yaw rate below ``exit_rate`` he hands over to the AWA, bumplessly:
  the AWA target restarts at the AWA he sees and ramps to the order at ``turn_rate``. Changing mode is
  bumpless the same way.
- ``S`` is the AWA's sensitivity to the heading from the wind triangle (``awa_sensitivity``, >= 1):
  running, the AWA moves up to 2–3 times as much as the heading and the gains tuned upwind would
  oscillate. ``S = 1`` in FIXED_TWA mode and in turns.
- The derivative acts on the measurement (the yaw rate the helmsman feels), not on the error, so a
  step of the target gives no kick.
- ``I`` is an integral of the error (weather helm left over by the open-loop table), kept relative to
  the windward side ``s`` (the sign of the target AWA/TWA, or of the TWA in heading mode), so it
  mirrors through a tack. Conditional integration (anti-windup): only outside manoeuvres, when the
  error is inside ``int_band`` and the output is not saturated; ``|I| <= i_max``.
- ``wh(twa)`` is the open-loop weather-helm offset, "a predetermined function of twa" (seed §5.1): a
  table of the rudder angle that balances the boat on starboard tack vs |TWA| (``weather_helm``, e.g.
  the VPP's equilibrium rudder angles built by the caller — the VPP is layer 3 and not imported here),
  mirrored for port tack: wh(-twa) = -wh(twa).
- Gains are scheduled with speed, ``g = gain_quality * clip((speed_ref / U)^2, 1/2, g_max)``: a
  helmsman applies less rudder when the rudder bites harder (``speed_ref = 0`` turns it off).
- Skill: ``lag`` is a first-order reaction lag on everything the helmsman perceives (AWA, TWA,
  heading, yaw rate); ``gain_quality`` multiplies the gains (1 = the tuned helmsman, < 1 sluggish,
  > 1 nervous); ``noise`` is a rudder noise sequence drawn at build time from a
  ``numpy.random.Generator`` (white noise through two first-order lags of ``noise_tau_s``, scaled to the
  standard deviation ``noise_deg``), indexed by tick — compiled code never draws random numbers
  (DESIGN §3.5).

State (``new_helm_state()``, float64, slots ``HS_*``) and parameters (``HelmParams``) are explicit; the
step function allocates nothing.
"""

from __future__ import annotations

import math
from typing import Annotated, NamedTuple

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from layline.crew.observation import O_AWA_INST, O_HEADING, O_R, O_SPEED, O_TWA, O_TWS_INST
from layline.errors import ConfigError
from layline.inputs import Between, validation_message
from layline.units import DEG, sign, wrap_pi

# steering modes (the navigator's decision, seed §5.1)
FIXED_AWA = 0  # target = signed AWA [rad]: upwind and dead-downwind legs
FIXED_HEADING = 1  # target = compass heading [rad]: reaching legs
FIXED_TWA = 2  # target = signed TWA from the heading [rad]

# state slots
HS_AWA = 0  # perceived AWA [rad]
HS_TWA = 1  # perceived TWA [rad]
HS_HEADING = 2  # perceived heading [rad]
HS_R = 3  # perceived yaw rate [rad/s]
HS_TARGET = 4  # the target steered to now (rate-limited toward the navigator's) [rad]
HS_MODE = 5  # mode of the previous tick (-1 before the first)
HS_INT = 6  # integral term, windward-relative [rad of rudder]
HS_TICK = 7  # ticks done (indexes the noise sequence)
HS_MANOEUVRE = 8  # 1 while the target is moving
HS_RUDDER = 9  # last rudder target [rad]
HS_ERROR = 10  # last error [rad]
HS_SPEED = 11  # perceived boat speed [m/s]
HS_PHASE = 12  # 0 steering normally, 1 turning through a tack or gybe by the TWA (FIXED_AWA mode)
HS_TWA_GOAL = 13  # the TWA a tack, gybe or rounding turns to [rad]
HS_NAV = 14  # the navigator's target of the previous tick [rad]
N_HELM_STATE = 15
HELM_STATE_NAMES = ("awa", "twa", "heading", "r", "target", "mode", "integral", "tick", "manoeuvre",
                    "rudder", "error", "speed", "phase", "twa_goal", "nav_target")


class HelmParams(NamedTuple):
    """Compiled helmsman parameters, SI and radians (build with ``build_helm``)."""

    kp: float  # rudder per radian of error [-]
    ki: float  # [1/s]
    kd: float  # rudder per yaw rate [s]
    i_max: float  # integral limit [rad]
    int_band: float  # integrate only when |error| < int_band [rad]
    lag: float  # reaction lag time constant [s]
    tack_rate: float  # rate of the target through a tack or gybe [rad/s]
    turn_rate: float  # rate of the target in other changes [rad/s]
    exit_band: float  # a tack or gybe is through when the TWA is this close to its goal [rad]
    exit_rate: float  # ... and the yaw rate below this [rad/s]
    turn_accel: float  # the moving target decelerates into the new one at most this [rad/s^2]
    big_turn: float  # an AWA order changing more than this is sailed as a turn by the TWA [rad]
    speed_ref: float  # speed of the gain schedule [m/s] (0: no schedule)
    gain_max: float  # largest speed-schedule factor
    gain_quality: float  # skill multiplier of the gains
    rudder_max: float  # the most rudder the helmsman applies: his own limit within the yacht's [rad]
    weather_helm: np.ndarray  # (2, n): |TWA| grid [rad] increasing, rudder on starboard tack [rad]
    noise: np.ndarray  # (n,) rudder noise per tick [rad]


class HelmSettings(BaseModel):
    """The helmsman's settings as a user writes them (degrees and seconds at the edge)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kp: Annotated[float, Between(0.0, 20.0)] = 1.2  # degrees of rudder per degree of error
    ki_per_s: Annotated[float, Between(0.0, 10.0, "1/s")] = 0.08
    kd_s: Annotated[float, Between(0.0, 50.0, "s")] = 2.5  # degrees of rudder per degree/s of yaw rate
    i_max_deg: Annotated[float, Between(0.0, 45.0, "deg")] = 8.0
    int_band_deg: Annotated[float, Between(0.0, 180.0, "deg", lo_open=True)] = 6.0
    lag_s: Annotated[float, Between(0.0, 10.0, "s")] = 0.3
    tack_rate_deg_s: Annotated[float, Between(0.0, 90.0, "deg/s", lo_open=True)] = 5.0
    turn_rate_deg_s: Annotated[float, Between(0.0, 90.0, "deg/s", lo_open=True)] = 6.0
    exit_band_deg: Annotated[float, Between(0.0, 30.0, "deg", lo_open=True)] = 3.0
    exit_rate_deg_s: Annotated[float, Between(0.0, 30.0, "deg/s", lo_open=True)] = 1.0
    turn_accel_deg_s2: Annotated[float, Between(0.0, 100.0, "deg/s^2", lo_open=True)] = 3.0
    big_turn_deg: Annotated[float, Between(0.0, 180.0, "deg", lo_open=True)] = 25.0
    speed_ref: Annotated[float, Between(0.0, 30.0, "m/s")] = 4.5  # [m/s]; 0 turns the gain schedule off
    gain_max: Annotated[float, Between(1.0, 10.0)] = 2.0
    gain_quality: Annotated[float, Between(0.0, 5.0, lo_open=True)] = 1.0
    # beyond it the blade stalls and brakes
    rudder_use_max_deg: Annotated[float, Between(0.0, 45.0, "deg", lo_open=True)] = 25.0
    noise_deg: Annotated[float, Between(0.0, 10.0, "deg")] = 0.0  # standard deviation of the rudder noise
    noise_tau_s: Annotated[float, Between(0.0, 60.0, "s", lo_open=True)] = 1.5  # its correlation time
    period_s: Annotated[float, Between(0.0, 5.0, "s", lo_open=True)] = 0.1  # the helmsman's tick (noise sampled at it)
    noise_length: Annotated[int, Between(1, 10_000_000)] = 4096  # ticks before the noise repeats
    weather_helm_twa_deg: list[Annotated[float, Between(0.0, 180.0, "deg")]] = Field(
        default_factory=lambda: [0.0, 180.0], max_length=1000)
    weather_helm_rudder_deg: list[Annotated[float, Between(-45.0, 45.0, "deg")]] = Field(
        default_factory=lambda: [0.0, 0.0], max_length=1000)

    @model_validator(mode="after")
    def _table(self):
        a, d = self.weather_helm_twa_deg, self.weather_helm_rudder_deg
        if len(a) != len(d) or len(a) < 1:
            raise ValueError(
                f"weather_helm_twa_deg has {len(a)} values and weather_helm_rudder_deg {len(d)}: "
                "expected the same number, at least one"
            )
        if any(b <= c for c, b in zip(a, a[1:], strict=False)) or a[0] < 0.0 or a[-1] > 180.0:
            raise ValueError(f"weather_helm_twa_deg = {a}: expected increasing angles in [0, 180]")
        if any(abs(x) > 45.0 for x in d):
            raise ValueError(f"weather_helm_rudder_deg = {d}: expected angles within +-45")
        return self


def helm_settings(data: dict | None = None, where: str = "helmsman") -> HelmSettings:
    """Validate a settings table; a bad field raises ``ConfigError`` naming it."""
    try:
        return HelmSettings(**(data or {}))
    except ValidationError as exc:
        raise ConfigError(validation_message(exc, where)) from None


def noise_sequence(sd: float, tau: float, period: float, n: int,
                   rng: np.random.Generator | None) -> np.ndarray:
    """Smooth rudder noise: white noise through two first-order lags of time constant ``tau``, per ``period``.

    Scaled to the standard deviation ``sd`` over the sequence; started from a warmed-up filter so the
    sequence is stationary. Without ``rng`` (or with ``sd`` = 0) it is a single zero.
    """
    if rng is None or sd <= 0.0:
        return np.zeros(1)
    a = math.exp(-period / tau)
    warm = int(10.0 * tau / period) + 1
    w = rng.standard_normal(n + warm)
    x1 = 0.0
    x2 = 0.0
    out = np.empty(n + warm)
    for i in range(n + warm):
        x1 = a * x1 + (1.0 - a) * w[i]
        x2 = a * x2 + (1.0 - a) * x1
        out[i] = x2
    out = out[warm:]
    s = out.std()
    return out * (sd / s) if s > 0.0 else np.zeros(1)


def build_helm(
    settings: HelmSettings | None = None,
    rudder_max: float = 30.0 * DEG,
    rng: np.random.Generator | None = None,
    weather_helm: np.ndarray | None = None,
) -> HelmParams:
    """Compile the settings into ``HelmParams``.

    ``rudder_max`` [rad] is the yacht's (``model.rudder_max``); the helmsman's own limit
    ``rudder_use_max_deg`` applies within it. ``rng`` draws the steering noise (none
    without it). ``weather_helm`` (2, n) in radians overrides the settings' table: row 0 the |TWA| grid
    (from the heading), row 1 the balancing rudder angle on starboard tack.
    """
    s = settings or HelmSettings()
    if weather_helm is None:
        wh = np.radians(np.array([s.weather_helm_twa_deg, s.weather_helm_rudder_deg], dtype=float))
    else:
        wh = np.ascontiguousarray(weather_helm, dtype=float)
        if wh.ndim != 2 or wh.shape[0] != 2 or wh.shape[1] < 1 or np.any(np.diff(wh[0]) <= 0.0):
            raise ConfigError(f"weather_helm shape {wh.shape}: expected (2, n) with an increasing |TWA| row")
    return HelmParams(
        kp=float(s.kp),
        ki=float(s.ki_per_s),
        kd=float(s.kd_s),
        i_max=math.radians(s.i_max_deg),
        int_band=math.radians(s.int_band_deg),
        lag=float(s.lag_s),
        tack_rate=math.radians(s.tack_rate_deg_s),
        turn_rate=math.radians(s.turn_rate_deg_s),
        exit_band=math.radians(s.exit_band_deg),
        exit_rate=math.radians(s.exit_rate_deg_s),
        turn_accel=math.radians(s.turn_accel_deg_s2),
        big_turn=math.radians(s.big_turn_deg),
        speed_ref=float(s.speed_ref),
        gain_max=float(s.gain_max),
        gain_quality=float(s.gain_quality),
        rudder_max=min(float(rudder_max), math.radians(s.rudder_use_max_deg)),
        weather_helm=wh,
        noise=noise_sequence(math.radians(s.noise_deg), s.noise_tau_s, s.period_s, s.noise_length, rng),
    )


def new_helm_state() -> np.ndarray:
    """A fresh helmsman state: the first ``helm_step`` initialises it from the observation."""
    hs = np.zeros(N_HELM_STATE)
    hs[HS_MODE] = -1.0
    return hs


@njit(cache=True, error_model="numpy")
def weather_helm_offset(wh, twa):
    """Open-loop rudder offset [rad] at a signed TWA [rad]: the starboard-tack table, mirrored for port."""
    a = abs(twa)
    n = wh.shape[1]
    if a <= wh[0, 0]:
        v = wh[1, 0]
    elif a >= wh[0, n - 1]:
        v = wh[1, n - 1]
    else:
        v = wh[1, n - 1]
        for i in range(n - 1):
            if a < wh[0, i + 1]:
                f = (a - wh[0, i]) / (wh[0, i + 1] - wh[0, i])
                v = wh[1, i] + f * (wh[1, i + 1] - wh[1, i])
                break
    return v if twa >= 0.0 else -v


@njit(cache=True, error_model="numpy")
def twa_for_awa(awa, speed, tws):
    """The TWA [rad] at which a boat at ``speed`` in a true wind ``tws`` sees the signed AWA ``awa``.

    Wind triangle without leeway: sin(twa - awa) = (speed / tws) sin(awa).
    """
    b = abs(awa)
    x = speed / tws * math.sin(b) if tws > 1e-6 else 0.0
    if x > 1.0:
        x = 1.0
    t = b + math.asin(x)
    if t > math.pi:
        t = math.pi
    return t if awa >= 0.0 else -t


@njit(cache=True, error_model="numpy")
def awa_sensitivity(twa, speed, tws):
    """d|AWA|/d|TWA| of the wind triangle at a TWA [rad], clipped to [1, 4].

    Below 1 (upwind, where the AWA moves less than the heading) the AWA error is taken as it is: the
    gains are tuned on it, and amplifying it out of a tack, when leeway spoils the AWA, stalls the rudder.
    """
    c = math.cos(twa)
    a2 = tws * tws + speed * speed + 2.0 * tws * speed * c
    s = tws * (tws + speed * c) / a2 if a2 > 1e-9 else 1.0
    if s < 1.0:
        s = 1.0
    elif s > 4.0:
        s = 4.0
    return s


@njit(cache=True, error_model="numpy")
def helm_step(hs, hp, obs, dt, mode, target):
    """One helmsman tick of period ``dt`` [s]: update ``hs`` and return the rudder target [rad].

    ``mode`` is FIXED_AWA, FIXED_HEADING or FIXED_TWA; ``target`` the navigator's target in that mode
    [rad] (a signed AWA or TWA, or a compass heading). ``obs`` is read only.
    """
    mode = int(mode)
    if hs[HS_MODE] < 0.0:  # first tick: perceive the boat as it is
        hs[HS_AWA] = obs[O_AWA_INST]
        hs[HS_TWA] = obs[O_TWA]
        hs[HS_HEADING] = obs[O_HEADING]
        hs[HS_R] = obs[O_R]
        hs[HS_SPEED] = obs[O_SPEED]
        hs[HS_TARGET] = target
        hs[HS_NAV] = target
        hs[HS_INT] = 0.0
        hs[HS_MODE] = mode
    # reaction lag: first-order filter of what the helmsman perceives
    a = 1.0 if hp.lag <= 0.0 else 1.0 - math.exp(-dt / hp.lag)
    hs[HS_AWA] = wrap_pi(hs[HS_AWA] + a * wrap_pi(obs[O_AWA_INST] - hs[HS_AWA]))
    hs[HS_TWA] = wrap_pi(hs[HS_TWA] + a * wrap_pi(obs[O_TWA] - hs[HS_TWA]))
    hs[HS_HEADING] = wrap_pi(hs[HS_HEADING] + a * wrap_pi(obs[O_HEADING] - hs[HS_HEADING]))
    hs[HS_R] += a * (obs[O_R] - hs[HS_R])
    hs[HS_SPEED] += a * (obs[O_SPEED] - hs[HS_SPEED])

    if mode == FIXED_HEADING:
        meas = hs[HS_HEADING]
    elif mode == FIXED_TWA:
        meas = hs[HS_TWA]
    else:
        meas = hs[HS_AWA]
    nav_changed = target != hs[HS_NAV]
    if int(hs[HS_MODE]) != mode:  # bumpless switch: the ramp starts where the boat is
        hs[HS_TARGET] = meas
        hs[HS_MODE] = mode
        hs[HS_PHASE] = 0.0
        nav_changed = False
    if mode == FIXED_AWA and nav_changed:
        if hs[HS_PHASE] == 0.0 and sign(target) != sign(hs[HS_NAV]):
            # a tack or gybe is ordered: turn to the mirrored TWA, steering by the TWA through the turn
            hs[HS_PHASE] = 1.0
            hs[HS_TWA_GOAL] = -hs[HS_TWA]
            hs[HS_TARGET] = hs[HS_TWA]
        elif hs[HS_PHASE] == 1.0 or abs(wrap_pi(target - hs[HS_NAV])) > hp.big_turn:
            # a large change (a mark rounding) or a new order in a turn: turn by the TWA to the one
            # the wind triangle gives for the target AWA, then settle on the AWA
            if hs[HS_PHASE] == 0.0:
                hs[HS_TARGET] = hs[HS_TWA]
            hs[HS_PHASE] = 1.0
            hs[HS_TWA_GOAL] = twa_for_awa(target, hs[HS_SPEED], obs[O_TWS_INST])
    hs[HS_NAV] = target
    turning = mode == FIXED_AWA and hs[HS_PHASE] == 1.0
    if turning:
        meas = hs[HS_TWA]
        goal = hs[HS_TWA_GOAL]
    else:
        goal = target

    # the target steered to now moves toward the goal along the shorter arc, rate-limited
    cur = hs[HS_TARGET]
    gap = wrap_pi(goal - cur)
    if mode != FIXED_HEADING and sign(goal) != sign(cur):
        rate = hp.tack_rate
    else:
        rate = hp.turn_rate
    slow = math.sqrt(2.0 * hp.turn_accel * abs(gap))  # decelerate into the goal
    if slow < rate:
        rate = slow
    step = rate * dt
    if abs(gap) <= step:
        cur = goal
        moving = False
        rate_ref = 0.0
    else:
        cur = wrap_pi(cur + (step if gap > 0.0 else -step))
        moving = True
        rate_ref = rate if gap > 0.0 else -rate
    hs[HS_TARGET] = cur
    if turning:
        moving = True
        if cur == goal and abs(wrap_pi(meas - cur)) < hp.exit_band and abs(hs[HS_R]) < hp.exit_rate:
            # through: back to the AWA, whose target the ramp reaches at turn_rate from where it is now
            hs[HS_PHASE] = 0.0
            hs[HS_TARGET] = hs[HS_AWA]
    hs[HS_MANOEUVRE] = 1.0 if moving else 0.0

    # error in the heading sense (+: turn to starboard) and the yaw rate the moving target asks for
    if mode == FIXED_HEADING:
        e = wrap_pi(cur - meas)
        r_ref = rate_ref
        side = sign(hs[HS_TWA])
    else:
        # an AWA error is turned into a heading error by the AWA's sensitivity to the heading
        if turning or mode == FIXED_TWA:
            sens = 1.0
        else:
            sens = awa_sensitivity(hs[HS_TWA], hs[HS_SPEED], obs[O_TWS_INST])
        e = wrap_pi(meas - cur) / sens
        # a growing target TWA means turning to port; small AWA re-targets get no feed-forward (it would
        # kick the rudder when a turn by the TWA hands over to the AWA)
        r_ref = 0.0 if mode == FIXED_AWA and not turning else -rate_ref
        side = sign(cur)  # through a tack or gybe the windward-relative integral mirrors with the boat
    # gain schedule with speed and skill
    g = hp.gain_quality
    if hp.speed_ref > 0.0:
        u = hs[HS_SPEED]
        lo = hp.speed_ref / math.sqrt(hp.gain_max)
        if u < lo:
            u = lo
        f = (hp.speed_ref / u) ** 2
        if f < 0.5:
            f = 0.5
        g *= f
    pd = g * (hp.kp * e - hp.kd * (hs[HS_R] - r_ref))
    ff = weather_helm_offset(hp.weather_helm, hs[HS_TWA])
    noise = hp.noise[int(hs[HS_TICK]) % hp.noise.shape[0]]
    out = pd + g * side * hs[HS_INT] + ff + noise
    sat = abs(out) >= hp.rudder_max
    # conditional integration (anti-windup): not manoeuvring, near the target, not saturated
    if not moving and abs(e) < hp.int_band and not sat:
        hs[HS_INT] += side * hp.ki * e * dt
        if hs[HS_INT] > hp.i_max:
            hs[HS_INT] = hp.i_max
        elif hs[HS_INT] < -hp.i_max:
            hs[HS_INT] = -hp.i_max
    if out > hp.rudder_max:
        out = hp.rudder_max
    elif out < -hp.rudder_max:
        out = -hp.rudder_max
    hs[HS_TICK] += 1.0
    hs[HS_RUDDER] = out
    hs[HS_ERROR] = e
    return out


__all__ = [
    "FIXED_AWA", "FIXED_HEADING", "FIXED_TWA", "HelmParams", "HelmSettings", "build_helm", "helm_settings",
    "helm_step", "new_helm_state", "noise_sequence", "weather_helm_offset", "N_HELM_STATE",
]
