"""The sail trimmer (seed §5.2): trim mode, sheeting angle, depowering, heel PID, crew side, sail set.

Seed §5.2 and Table 2: the trimmer reads the boat's state and outputs a sheeting-angle target (the
sheet itself is a rate-limited state of the physics, DESIGN §3.3), the depowering controls flat and
reef (ORC, physics.md §6.3), the side the crew sits on and, optionally, the sail set.

Modes (``TrimSettings.mode``):

- ``"optimal"`` (seed §5.2, first mode): ``C_MODE = MODE_OPTIMAL``, the physics takes the coefficients
  of an optimally trimmed rig at the AWA — no judgement. The sheet target still follows the optimum
  ``yacht.sails.optimal_sheet`` so the recorded sheet is meaningful.
- ``"sheeting"`` (seed §5.2, second mode): ``C_MODE = MODE_INCIDENCE``, the coefficients come from the
  incidence alpha = awa - gamma (seed eq. 5) and the trimmer sets gamma by the linear rule
  ``|gamma| = slope |awa| + offset - bias + ease`` clipped to the sheet's range (sails eased as the boat
  bears away); with slope 1 and offset -16° it is the optimum of ``optimal_sheet``. ``bias`` is the
  trimmer's skill: + over-trims (sheets too tight, alpha too large: stalled), - under-trims (luffing).
  ``ease`` is the heel-limiting PID, which "takes over in strong breezes ... to keep the yacht heel
  angle within acceptable limits": a PID on ``|heel| - (heel_limit - heel_margin)`` (the limit is the
  crew's judgement; the margin keeps the heel under it through the PID's own overshoot) with a
  derivative on the measurement (needed: without it the sheet and the helmsman's AWA loop beat
  against each other) and an integral kept in [0, ease_max]; it does nothing below the limit.

In both modes:

- Depowering (flat, then reef, over one parameter d in [0, 1] as in the VPP's search: flat from 1 to
  ``flat_min`` for d in [0, 1/2], then reef from 1 to ``reef_min``): d integrates
  ``depower_rate (|heel| - depower_heel)`` and is kept in [0, 1], so the trimmer flattens and reefs
  when the boat heels beyond ``depower_heel`` and powers up again below it.
- The sheet's side (the sign of gamma) follows the AWA's with a delay: after the bow passes head to
  wind (or the stern dead downwind) the old sheet is held ``tack_delay`` seconds — backing the jib —
  before the sail crosses at the sheets' rate. The target is also rate-limited at ``trim_rate``.
- The crew sits to windward (C_CREW = +1 on starboard tack) and moves across in ``shift_time``
  seconds once the wind has crossed the bow.
- Skill: ``lag`` is a first-order lag on what the trimmer perceives (AWA, TWA, heel); ``bias`` above.
- Gybes (sheeting mode, ``gybe_swing``): a gybed main and kite swing across by themselves in a second or
  two, but the physics moves the sheet state at the sheets' rate (6°/s on the acc-v5: ~25 s from +82°
  to -82°) and the incidence model would see the sails backed all that time. After a gybe the trimmer
  therefore asks for the optimal coefficients (C_MODE = MODE_OPTIMAL) until the sheet is within
  ``SWING_BAND`` of its new trim, then hands back to the incidence model.
- Sail set (optional, ``sets`` non-empty): set k is wanted for |TWA| in [lo_k, hi_k] (TWA from the
  heading). The current set is kept while |TWA| is inside its range widened by ``set_hysteresis``;
  otherwise, after ``set_delay`` seconds outside, the first set whose range holds |TWA| is chosen.
  Sets are changed instantly in the physics (no hoist or drop time is modelled).

State (``new_trim_state()``, slots ``TS_*``) and parameters (``TrimParams``) are explicit; ``trim_step``
writes only C_MODE, C_GAMMA, C_FLAT, C_REEF, C_CREW and (with sets) C_SET, and allocates nothing.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, NamedTuple

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from layline.crew.observation import O_AWA, O_GOAL_TWA, O_HEEL, O_SHEET, O_TWA
from layline.errors import ConfigError
from layline.inputs import Between, validation_message
from layline.units import DEG, sign, wrap_pi
from layline.yacht.dynamics import (
    C_CREW,
    C_FLAT,
    C_GAMMA,
    C_MODE,
    C_REEF,
    C_SET,
    MODE_INCIDENCE,
    MODE_OPTIMAL,
)
from layline.yacht.sails import optimal_sheet

# state slots
TS_AWA = 0  # perceived AWA [rad]
TS_TWA = 1  # perceived TWA [rad]
TS_HEEL = 2  # perceived |heel| [rad]
TS_SIDE = 3  # side the sails are set on (+1 starboard tack)
TS_SIDE_TIMER = 4  # time the AWA has been on the other side [s]
TS_CREW = 5  # crew position (+1 starboard rail)
TS_DEPOWER = 6  # depowering parameter d in [0, 1]
TS_HEEL_INT = 7  # heel PID integral [rad of sheet]
TS_EASE = 8  # sheet eased by the heel PID [rad]
TS_GAMMA = 9  # signed sheet target [rad]
TS_SET = 10  # current sail set
TS_SET_TIMER = 11  # time outside the current set's range [s]
TS_INIT = 12  # 0 before the first tick
TS_SWING = 13  # 1 while the sails swing across after a gybe (sheeting mode)
N_TRIM_STATE = 14
TRIM_STATE_NAMES = ("awa", "twa", "heel", "side", "side_timer", "crew", "depower", "heel_integral", "ease",
                    "gamma", "sail_set", "set_timer", "init", "swing")

TRIM_OPTIMAL = 0.0
TRIM_SHEETING = 1.0
SWING_BAND = 5.0 * DEG  # a gybed sail is trimmed again when its sheet is this close to the rule
EASE_DEPOWER = 5.0 * DEG  # sheeting mode: easing beyond this to hold the heel depowers the rig instead
OVER_LIMIT_DEPOWER = 4.0  # the depowering rate per degree of heel past the crew's heel limit, x depower_rate


class TrimParams(NamedTuple):
    """Compiled trimmer parameters, SI and radians (build with ``build_trim``)."""

    mode: float  # TRIM_OPTIMAL or TRIM_SHEETING
    lag: float  # [s]
    bias: float  # over-trim [rad] (+: gamma smaller than the rule)
    slope: float  # d|gamma|/d|awa| [-]
    offset: float  # [rad]
    trim_rate: float  # rate of the sheet target [rad/s]
    tack_delay: float  # [s]
    shift_time: float  # crew crossing time [s]
    heel_limit: float  # the heel the PID holds: the crew's limit less a margin [rad]
    kp_heel: float  # sheet per radian of heel [-]
    ki_heel: float  # [1/s]
    kd_heel: float  # [s]
    ease_max: float  # [rad]
    depower_heel: float  # [rad]
    depower_rate: float  # [1/(rad s)]
    flat_min: float
    reef_min: float
    sheet_min: float  # the yacht's [rad]
    sheet_max: float
    set_hysteresis: float  # [rad]
    set_delay: float  # [s]
    gybe_swing: float  # 1: the sails swing across a gybe by themselves (optimal coefficients meanwhile)
    sets: np.ndarray  # (n_sets, 2): |TWA| range [lo, hi] of each set [rad]; (0, 2): never change


Angle = Annotated[float, Between(0.0, 180.0, "deg")]


class TrimSettings(BaseModel):
    """The trimmer's settings as a user writes them (degrees and seconds at the edge)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    mode: Literal["optimal", "sheeting"] = "optimal"
    lag_s: Annotated[float, Between(0.0, 30.0, "s")] = 1.0
    bias_deg: Annotated[float, Between(-30.0, 30.0, "deg")] = 0.0
    slope: Annotated[float, Between(0.0, 2.0)] = 1.0
    offset_deg: Annotated[float, Between(-60.0, 60.0, "deg")] = -16.0
    trim_rate_deg_s: Annotated[float, Between(0.0, 90.0, "deg/s", lo_open=True)] = 10.0
    tack_delay_s: Annotated[float, Between(0.0, 30.0, "s")] = 1.5
    shift_time_s: Annotated[float, Between(0.0, 60.0, "s", lo_open=True)] = 5.0
    heel_limit_deg: Annotated[float, Between(0.0, 80.0, "deg", lo_open=True)] = 25.0
    heel_margin_deg: Annotated[float, Between(0.0, 20.0, "deg")] = 1.0  # the PID holds heel_limit - margin
    kp_heel: Annotated[float, Between(0.0, 20.0)] = 0.5  # degrees of sheet per degree of heel
    ki_heel_per_s: Annotated[float, Between(0.0, 20.0, "1/s")] = 0.15
    kd_heel_s: Annotated[float, Between(0.0, 20.0, "s")] = 1.0
    ease_max_deg: Annotated[float, Between(0.0, 90.0, "deg")] = 40.0
    depower_heel_deg: Annotated[float, Between(0.0, 90.0, "deg", lo_open=True)] = 22.0
    depower_rate_per_deg_s: Annotated[float, Between(0.0, 1.0, "1/(deg s)")] = 0.004
    flat_min: Annotated[float, Between(0.0, 1.0, lo_open=True)] = 0.62
    reef_min: Annotated[float, Between(0.0, 1.0, lo_open=True)] = 0.6
    set_twa_ranges_deg: list[tuple[Angle, Angle]] = Field(default_factory=list, max_length=100)
    set_hysteresis_deg: Annotated[float, Between(0.0, 45.0, "deg")] = 5.0
    set_delay_s: Annotated[float, Between(0.0, 120.0, "s")] = 3.0
    gybe_swing: bool = True

    @model_validator(mode="after")
    def _ranges(self):
        for k, (lo, hi) in enumerate(self.set_twa_ranges_deg):
            if not 0.0 <= lo < hi <= 180.0:
                raise ValueError(f"set_twa_ranges_deg[{k}] = {(lo, hi)}: expected 0 <= lo < hi <= 180")
        return self


def trim_settings(data: dict | None = None, where: str = "trimmer") -> TrimSettings:
    """Validate a settings table; a bad field raises ``ConfigError`` naming it."""
    try:
        return TrimSettings(**(data or {}))
    except ValidationError as exc:
        raise ConfigError(validation_message(exc, where)) from None


def build_trim(settings: TrimSettings | None = None, sheet_min: float = 3.0 * DEG,
               sheet_max: float = 85.0 * DEG, shift_time: float | None = None) -> TrimParams:
    """Compile the settings into ``TrimParams``; ``sheet_min/max`` [rad] are the yacht's (``model.sheet_*``).

    ``shift_time`` [s] overrides the settings' crew crossing time (e.g. the yacht's ``crew.shift_time_s``).
    """
    s = settings or TrimSettings()
    sets = np.radians(np.array(s.set_twa_ranges_deg, dtype=float).reshape(-1, 2))
    return TrimParams(
        mode=TRIM_OPTIMAL if s.mode == "optimal" else TRIM_SHEETING,
        lag=float(s.lag_s),
        bias=math.radians(s.bias_deg),
        slope=float(s.slope),
        offset=math.radians(s.offset_deg),
        trim_rate=math.radians(s.trim_rate_deg_s),
        tack_delay=float(s.tack_delay_s),
        shift_time=float(s.shift_time_s if shift_time is None else shift_time),
        heel_limit=math.radians(s.heel_limit_deg - s.heel_margin_deg),
        kp_heel=float(s.kp_heel),
        ki_heel=float(s.ki_heel_per_s),
        kd_heel=float(s.kd_heel_s),
        ease_max=math.radians(s.ease_max_deg),
        depower_heel=math.radians(s.depower_heel_deg),
        depower_rate=float(s.depower_rate_per_deg_s) / DEG,
        flat_min=float(s.flat_min),
        reef_min=float(s.reef_min),
        sheet_min=float(sheet_min),
        sheet_max=float(sheet_max),
        set_hysteresis=math.radians(s.set_hysteresis_deg),
        set_delay=float(s.set_delay_s),
        gybe_swing=1.0 if s.gybe_swing else 0.0,
        sets=np.ascontiguousarray(sets),
    )


def new_trim_state() -> np.ndarray:
    """A fresh trimmer state: the first ``trim_step`` initialises it from the observation."""
    return np.zeros(N_TRIM_STATE)


@njit(cache=True, error_model="numpy")
def depower_controls(d, flat_min, reef_min):
    """(flat, reef) of the depowering parameter d in [0, 1]: flatten first, then reef."""
    if d <= 0.5:
        return 1.0 - (1.0 - flat_min) * d / 0.5, 1.0
    return flat_min, 1.0 - (1.0 - reef_min) * (d - 0.5) / 0.5


@njit(cache=True, error_model="numpy")
def trim_step(ts, tp, obs, dt, cmd):
    """One trimmer tick of period ``dt`` [s]: update ``ts`` and write the trimmer's slots of ``cmd``."""
    if ts[TS_INIT] == 0.0:  # first tick: perceive the boat as it is, sails on the wind's side
        ts[TS_AWA] = obs[O_AWA]
        ts[TS_TWA] = obs[O_TWA]
        ts[TS_HEEL] = abs(obs[O_HEEL])
        ts[TS_SIDE] = sign(obs[O_AWA])
        ts[TS_CREW] = sign(obs[O_TWA])
        ts[TS_GAMMA] = ts[TS_SIDE] * optimal_sheet(abs(obs[O_AWA]), tp.sheet_min, tp.sheet_max)
        ts[TS_SET] = cmd[C_SET]
        # depowering as the sails are set now (flat and reef of the command vector)
        if cmd[C_REEF] < 1.0 and tp.reef_min < 1.0:
            d0 = 0.5 + 0.5 * (1.0 - cmd[C_REEF]) / (1.0 - tp.reef_min)
        elif tp.flat_min < 1.0:
            d0 = 0.5 * (1.0 - cmd[C_FLAT]) / (1.0 - tp.flat_min)
        else:
            d0 = 0.0
        ts[TS_DEPOWER] = min(max(d0, 0.0), 1.0)
        ts[TS_INIT] = 1.0
    a = 1.0 if tp.lag <= 0.0 else 1.0 - math.exp(-dt / tp.lag)
    ts[TS_AWA] = wrap_pi(ts[TS_AWA] + a * wrap_pi(obs[O_AWA] - ts[TS_AWA]))
    ts[TS_TWA] = wrap_pi(ts[TS_TWA] + a * wrap_pi(obs[O_TWA] - ts[TS_TWA]))
    heel_prev = ts[TS_HEEL]
    ts[TS_HEEL] += a * (abs(obs[O_HEEL]) - ts[TS_HEEL])
    heel = ts[TS_HEEL]
    awa = ts[TS_AWA]
    a_abs = abs(awa)

    # sheet side: held tack_delay after the AWA changes sign, then across
    if sign(awa) != ts[TS_SIDE]:
        ts[TS_SIDE_TIMER] += dt
        if ts[TS_SIDE_TIMER] >= tp.tack_delay:
            ts[TS_SIDE] = sign(awa)
            if a_abs > 0.5 * math.pi:  # a gybe: the boom swings across (not sheeted)
                ts[TS_SWING] = tp.gybe_swing
            ts[TS_SIDE_TIMER] = 0.0
    else:
        ts[TS_SIDE_TIMER] = 0.0
    side = ts[TS_SIDE]

    # depowering by flat then reef, integrating the heel beyond depower_heel; in sheeting mode also the
    # heel PID's ease beyond EASE_DEPOWER, whichever asks more: a trimmer who must ease the sheets well
    # past their trim to hold the heel flattens and reefs instead (with a low heel limit in a breeze the
    # sails were eased to luffing, full and flat, and the boat slow and unsteerable)
    rate = tp.depower_rate * (heel - tp.depower_heel)
    if heel > tp.heel_limit:  # past the crew's limit (a puff, heading up onto a beat) it depowers fast
        rate += OVER_LIMIT_DEPOWER * tp.depower_rate * (heel - tp.heel_limit)
    if tp.mode != TRIM_OPTIMAL:
        rate = max(rate, tp.depower_rate * (ts[TS_EASE] - EASE_DEPOWER))
    d = ts[TS_DEPOWER] + dt * rate
    if d < 0.0:
        d = 0.0
    elif d > 1.0:
        d = 1.0
    ts[TS_DEPOWER] = d
    flat, reef = depower_controls(d, tp.flat_min, tp.reef_min)

    if tp.mode == TRIM_OPTIMAL:
        g_abs = optimal_sheet(a_abs, tp.sheet_min, tp.sheet_max)
        cmd[C_MODE] = MODE_OPTIMAL
        ts[TS_EASE] = 0.0
        ts[TS_HEEL_INT] = 0.0
    else:
        # heel-limiting PID (seed §5.2): eases the sheets above the heel limit
        e = heel - tp.heel_limit
        dheel = (heel - heel_prev) / dt if dt > 0.0 else 0.0
        pd = tp.kp_heel * e + tp.kd_heel * dheel
        i = ts[TS_HEEL_INT]
        ease = pd + i
        # anti-windup: integrate unless saturated in the direction of the error
        if not (ease >= tp.ease_max and e > 0.0):
            i += tp.ki_heel * e * dt
        if i < 0.0:
            i = 0.0
        elif i > tp.ease_max:
            i = tp.ease_max
        ts[TS_HEEL_INT] = i
        ease = pd + i
        if ease < 0.0:
            ease = 0.0
        elif ease > tp.ease_max:
            ease = tp.ease_max
        ts[TS_EASE] = ease
        g_abs = tp.slope * a_abs + tp.offset - tp.bias + ease
        if g_abs < tp.sheet_min:
            g_abs = tp.sheet_min
        elif g_abs > tp.sheet_max:
            g_abs = tp.sheet_max
        cmd[C_MODE] = MODE_INCIDENCE
        if ts[TS_SWING] == 1.0:
            # the sheet state crosses at the sheets' rate, the real sail in a second or two: until the
            # sheet is within SWING_BAND of its new trim the rig is taken as trimmed (optimal mode)
            if abs(obs[O_SHEET] - side * g_abs) < SWING_BAND:
                ts[TS_SWING] = 0.0
            else:
                cmd[C_MODE] = MODE_OPTIMAL
    goal = side * g_abs
    step = tp.trim_rate * dt
    gap = goal - ts[TS_GAMMA]
    if gap > step:
        gap = step
    elif gap < -step:
        gap = -step
    ts[TS_GAMMA] += gap
    cmd[C_GAMMA] = ts[TS_GAMMA]
    cmd[C_FLAT] = flat
    cmd[C_REEF] = reef

    # crew to windward, crossing in shift_time once the wind has crossed the bow
    want = sign(ts[TS_TWA])
    c = ts[TS_CREW]
    cstep = 2.0 * dt / tp.shift_time
    if want > c:
        c = c + cstep if c + cstep < want else want
    elif want < c:
        c = c - cstep if c - cstep > want else want
    ts[TS_CREW] = c
    cmd[C_CREW] = c

    # sail set by |TWA| ranges with hysteresis and a delay; heading up, for the angle the boat is being
    # steered for (O_GOAL_TWA, the navigator's), so that the spinnaker is down before the boat reaches
    # across the wind with it (it was taken down 3 s after the TWA left its range: rounding a leeward
    # mark a yd41 heeled 47° on a beam reach with its kite set); bearing away, for the TWA it sails
    n = tp.sets.shape[0]
    if n > 0:
        t_abs = abs(ts[TS_TWA])
        goal = obs[O_GOAL_TWA]
        if 0.0 < goal < t_abs:
            t_abs = goal
        k = int(ts[TS_SET])
        inside = False
        if 0 <= k < n:
            inside = tp.sets[k, 0] - tp.set_hysteresis <= t_abs <= tp.sets[k, 1] + tp.set_hysteresis
        if inside:
            ts[TS_SET_TIMER] = 0.0
        else:
            ts[TS_SET_TIMER] += dt
            if ts[TS_SET_TIMER] >= tp.set_delay:
                for j in range(n):
                    if tp.sets[j, 0] <= t_abs <= tp.sets[j, 1]:
                        ts[TS_SET] = j
                        ts[TS_SET_TIMER] = 0.0
                        break
        cmd[C_SET] = ts[TS_SET]


__all__ = [
    "TRIM_OPTIMAL", "TRIM_SHEETING", "TrimParams", "TrimSettings", "build_trim", "depower_controls",
    "new_trim_state", "trim_settings", "trim_step", "N_TRIM_STATE",
]
