"""The navigator: the crew member who decides — legs and points of sail, laylines, shifts, tacks and gybes.

Seed §5.3: it checks the yacht's position each tick, detects laylines and mark roundings, detects wind
shifts against a reference direction and calls a tack on a header that is large and stable enough to
be worth a tack, and knows when the boat has recovered from a tack (surge speed back to a fraction of
its pre-tack value) before the next may start. A strategy is a parameter set of these rules
(``NavParams`` rows built from ``StrategySettings``); an experiment can override the response to the
first header after a given time (tack now, tack after a delay, ignore: the case study's alternatives,
seed §6.1), and a Python policy can be asked at decision events instead (DESIGN §3.9).

The navigator writes the helmsman's mode and target (``NS_MODE``, ``NS_TARGET``) and the observation's
navigator slots; it never moves the boat. Conventions: TWD where the wind comes from, compass radians;
the tack sign s = +1 on starboard (wind over starboard, TWA > 0), -1 on port. A header for the
starboard tack is a shift to the left (TWD decreasing), for port to the right (formats §4.4):
header = -s * wrap(TWD - TWD_ref).
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from layline.course import (
    W_AX,
    W_AY,
    W_BX,
    W_BY,
    W_PX,
    W_PY,
    W_RX,
    W_RY,
    W_SIDE,
    WP_MARK,
    _compass,
    bearing_distance,
    target_point,
)
from layline.crew.helmsman import FIXED_AWA, FIXED_HEADING, FIXED_TWA, HS_MANOEUVRE
from layline.crew.observation import (
    O_AIR_DB,
    O_AIR_FS,
    O_AIR_LOSS,
    O_AIR_SRC,
    O_COG,
    O_GOAL_TWA,
    O_GW_BEST,
    O_GW_DOWN,
    O_GW_OTHER,
    O_GW_RULE,
    O_GW_T,
    O_GW_UP,
    O_HEADING,
    O_LEG_INDEX,
    O_LEG_KIND,
    O_MARK_BRG,
    O_MARK_DIST,
    O_MARK_X,
    O_MARK_Y,
    O_NEAREST,
    O_R14,
    O_R14_TURN,
    O_ROW_BUSY,
    O_SPEED,
    O_T,
    O_TACK_OK,
    O_TWA,
    O_TWA_TRACK,
    O_TWD,
    O_X,
    O_Y,
)
from layline.errors import ConfigError
from layline.events import (
    DEC_CLEAR_AIR,
    DEC_CROSSING,
    DEC_HEADER,
    DEC_LAYLINE,
    DEC_LEG,
    DEC_NONE,
    EV_ABORTED,
    EV_DIRTY_AIR,
    EV_GYBE,
    EV_KEEP_CLEAR,
    EV_LAYLINE,
    EV_PENALTY,
    EV_PENALTY_DONE,
    EV_RECOVERED,
    EV_SHIFT,
    EV_TACK,
)
from layline.inputs import Between, Text, validation_message
from layline.laylines import track_line_intersection
from layline.units import DEG, NAUTICAL_MILE, sign, wrap_pi

# leg kinds
LEG_BEAT, LEG_REACH, LEG_RUN = 0, 1, 2
CLEAR = 0.2  # the clearance a boat wants to pass a mark by, in rounding offsets
PINCH = 5.0 * DEG  # the most a boat pinches (or sails low on a run) to fetch a mark it is short of [rad]
MAX_BEAR_OFF = 30.0 * DEG  # the most a boat bears away (heads up) to pass a mark on its side [rad]
NEAR_MARK = 150.0  # within this distance of the next mark the leg is not re-assessed [m]
HEADER_NEAR_MARK = 2.0 * NEAR_MARK  # within this distance of a mark no header tack onto its rounding tack [m]
QUICK_LAY_MARGIN = 5.0 * DEG  # the extra overstand of a double tack's second tack made before recovery [rad]

# responses to the overridden event and orders from a Python policy
RESP_RULE, RESP_TACK_NOW, RESP_DELAY, RESP_IGNORE, RESP_DUCK, RESP_HOLD, RESP_KEEP_CLEAR = 0, 1, 2, 3, 4, 5, 6

TACK_TIMEOUT = 45.0  # a tack or gybe still turning after this is called off [s]
MIN_MANOEUVRE_S = 5.0  # a tack or gybe is not over before this [s]
RECOVERY_MAX_S = 60.0  # a tack or gybe is over after this, back to speed or not [s]

# parameter slots (NavParams rows, radians and seconds)
(P_AWA_UP, P_AWA_DOWN, P_TWA_UP, P_TWA_DOWN, P_HEADER, P_REACT, P_MIN_TACK, P_RECOVER, P_OVERSTAND,
 P_TACK_ON_HEADERS, P_CORRIDOR, P_SIDE, P_TWD_TAU, P_OVERRIDE, P_OVERRIDE_T0, P_OVERRIDE_DELAY, P_POLICY,
 P_LEG_MARGIN, P_ROUND_OFFSET, P_UP_AWA, P_TWA_UP_HDG, P_CLEAR_AIR, P_CLEAR_LOSS, P_CLEAR_S, P_KEEP_CLEAR,
 P_LOOK, P_LOA) = range(27)
N_NAV_PARAMS = 27

# state slots
(NS_MODE, NS_TARGET, NS_TWD_F, NS_TWD_REF, NS_HEADER_SINCE, NS_LAST_TACK, NS_IN_TACK, NS_PRE_SPEED,
 NS_LEG, NS_LEG_KIND, NS_SCHEDULED, NS_OVERRIDE_DONE, NS_TACKS, NS_GYBES, NS_DECISION, NS_INIT,
 NS_SHIFT_LOGGED, NS_LEG_START_X, NS_LEG_START_Y, NS_TWA_UP_F, NS_TWA_DOWN_F, NS_DIRTY_SINCE, NS_MANUAL,
 NS_PENALTY, NS_PEN_TURNED, NS_PEN_DIR, NS_PEN_HDG, NS_AVOID, NS_AVOID_OTHER, NS_AVOID_MODE,
 NS_AVOID_TARGET, NS_AVOID_UNTIL, NS_AVOID_SIDE) = range(33)
N_NAV_STATE = 33
AVOID_AFTER_S = 3.0  # a crew steering round a boat holds that course this long past the closest approach [s]
# keeping clear (NS_AVOID): not, steering round the other boat, or her crew chose to hold on (a Python policy)
AVOID_NONE, AVOID_STEER, AVOID_HOLD = 0.0, 1.0, 2.0
KEEP_AUTO, KEEP_DUCK, KEEP_TACK = 0.0, 1.0, 2.0
DUCK_EASY = 15.0 * DEG  # keep_clear = "auto": a duck up to this is cheaper than a tack


class StrategySettings(BaseModel):
    """A strategy as a user writes it: the navigator's rules and thresholds (degrees and seconds)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kind: Annotated[str, Text()] = Field(default="tack_on_headers",
                                         description="a label for the strategy (free text)")
    upwind_steering: str = Field(default="twa", pattern="^(twa|awa)$")  # steer the beat by TWA or by AWA
    # target |AWA| beating (the seed's awa_ref)
    awa_up_deg: Annotated[float, Between(5.0, 90.0, "deg", lo_open=True, hi_open=True)] = 25.0
    # target |TWA| from the heading beating
    twa_up_heading_deg: Annotated[float, Between(15.0, 80.0, "deg", lo_open=True, hi_open=True)] = 35.0
    awa_down_deg: Annotated[float, Between(90.0, 180.0, "deg", lo_open=True)] = 140.0  # target |AWA| running
    # expected |TWA| from the track beating
    twa_up_deg: Annotated[float, Between(20.0, 80.0, "deg", lo_open=True, hi_open=True)] = 42.0
    # expected |TWA| from the track running
    twa_down_deg: Annotated[float, Between(100.0, 180.0, "deg", lo_open=True)] = 150.0
    tack_on_headers: bool = True
    header_deg: Annotated[float, Between(0.0, 90.0, "deg", lo_open=True)] = 10.0
    reaction_s: Annotated[float, Between(0.0, 600.0, "s")] = 5.0
    min_tack_interval_s: Annotated[float, Between(0.0, 3600.0, "s")] = 30.0
    recover_fraction: Annotated[float, Between(0.0, 1.0, lo_open=True)] = 0.9
    overstand_deg: Annotated[float, Between(0.0, 30.0, "deg")] = 2.0
    corridor_nm: Annotated[float, Between(0.0, 20.0, "nm")] = 0.0  # 0: no limit on the side of the course
    favour: str = Field(default="none", pattern="^(none|left|right)$")
    twd_filter_s: Annotated[float, Between(0.0, 600.0, "s")] = 8.0
    override: str = Field(default="rule", pattern="^(rule|tack|delay|ignore)$")  # response to the first header
    override_after_s: Annotated[float, Between(0.0, 1.0e6, "s")] = 0.0  # ... detected at or after this time
    override_delay_s: Annotated[float, Between(0.0, 3600.0, "s")] = 60.0
    leg_margin_deg: Annotated[float, Between(0.0, 45.0, "deg")] = 10.0
    # clear air (boats that interact, docs/crew.md): tack (beating) or gybe (running) away from other boats'
    # wakes when the VMG they cost stays above clear_air_loss for clear_air_s; off unless shown to pay
    clear_air: bool = False
    clear_air_loss: Annotated[float, Between(0.0, 0.5, lo_open=True)] = 0.03  # fraction of VMG
    clear_air_s: Annotated[float, Between(0.0, 600.0, "s")] = 20.0
    # keeping clear (boats that interact under the racing rules, docs/crew.md): on a port-starboard
    # crossing on a beat the give-way boat ducks, tacks (lee-bow or safe leeward), or chooses ("auto":
    # ducks when that costs at most 15 deg of bearing away, else tacks when a tack is clear)
    keep_clear: str = Field(default="auto", pattern="^(auto|duck|tack)$")
    # how far ahead the crew looks for a crossing
    look_ahead_s: Annotated[float, Between(3.0, 120.0, "s")] = 30.0


BUILTIN_STRATEGIES = {
    "tack_on_headers": {},
    "layline": {"tack_on_headers": False},
    "favour_left": {"favour": "left", "corridor_nm": 0.15},
    "favour_right": {"favour": "right", "corridor_nm": 0.15},
    "conservative": {"header_deg": 15.0, "reaction_s": 15.0, "corridor_nm": 0.2},
    "aggressive": {"header_deg": 6.0, "reaction_s": 2.0, "min_tack_interval_s": 20.0},
}


def strategy_settings(data: dict | str | None = None, where: str = "strategy") -> StrategySettings:
    """Validate a strategy table, or expand a built-in name; a bad field raises ConfigError naming it."""
    if isinstance(data, str):
        if data not in BUILTIN_STRATEGIES:
            raise ConfigError(f"{where} = {data!r}: expected a built-in strategy ({', '.join(BUILTIN_STRATEGIES)}) "
                              "or a table")
        data = {"kind": data, **BUILTIN_STRATEGIES[data]}
    data = dict(data or {})
    kind = data.get("kind")
    if kind in BUILTIN_STRATEGIES:
        data = {**BUILTIN_STRATEGIES[kind], **data}
    try:
        return StrategySettings(**data)
    except ValidationError as exc:
        raise ConfigError(validation_message(exc, where)) from None


def build_nav(s: StrategySettings, python_policy: bool = False, loa: float = 12.0) -> np.ndarray:
    """The navigator's parameter row (float64, N_NAV_PARAMS); ``loa`` [m] sets how wide marks are passed."""
    p = np.zeros(N_NAV_PARAMS)
    p[P_AWA_UP] = s.awa_up_deg * DEG
    p[P_AWA_DOWN] = s.awa_down_deg * DEG
    p[P_TWA_UP] = s.twa_up_deg * DEG
    p[P_TWA_DOWN] = s.twa_down_deg * DEG
    p[P_HEADER] = s.header_deg * DEG
    p[P_REACT] = s.reaction_s
    p[P_MIN_TACK] = s.min_tack_interval_s
    p[P_RECOVER] = s.recover_fraction
    p[P_OVERSTAND] = s.overstand_deg * DEG
    p[P_TACK_ON_HEADERS] = 1.0 if s.tack_on_headers else 0.0
    p[P_CORRIDOR] = s.corridor_nm * NAUTICAL_MILE
    p[P_SIDE] = {"none": 0.0, "left": -1.0, "right": 1.0}[s.favour]
    p[P_TWD_TAU] = s.twd_filter_s
    p[P_OVERRIDE] = {"rule": RESP_RULE, "tack": RESP_TACK_NOW, "delay": RESP_DELAY, "ignore": RESP_IGNORE}[s.override]
    p[P_OVERRIDE_T0] = s.override_after_s
    p[P_OVERRIDE_DELAY] = s.override_delay_s
    p[P_POLICY] = 1.0 if python_policy else 0.0
    p[P_LEG_MARGIN] = s.leg_margin_deg * DEG
    p[P_ROUND_OFFSET] = 1.5 * loa
    p[P_UP_AWA] = 1.0 if s.upwind_steering == "awa" else 0.0
    p[P_TWA_UP_HDG] = s.twa_up_heading_deg * DEG
    p[P_CLEAR_AIR] = 1.0 if s.clear_air else 0.0
    p[P_CLEAR_LOSS] = s.clear_air_loss
    p[P_CLEAR_S] = s.clear_air_s
    p[P_KEEP_CLEAR] = {"auto": KEEP_AUTO, "duck": KEEP_DUCK, "tack": KEEP_TACK}[s.keep_clear]
    p[P_LOOK] = s.look_ahead_s
    p[P_LOA] = loa
    return p


def new_nav_state() -> np.ndarray:
    """A fresh navigator state (initialised from the first observation)."""
    ns = np.zeros(N_NAV_STATE)
    ns[NS_HEADER_SINCE] = -1.0
    ns[NS_LAST_TACK] = -1e9
    ns[NS_SCHEDULED] = -1.0
    ns[NS_LEG] = -1.0
    ns[NS_DIRTY_SINCE] = -1.0
    return ns


@njit("int64(float64, float64, float64, float64, int64)", cache=True, error_model="numpy")  # one specialisation
def _leg_kind(rel, tu, td, margin, current):
    """Beat if the mark lies closer to the wind than the beating angle, run if further off than running."""
    a = abs(rel)
    if current == LEG_BEAT:
        if a < tu + margin:
            return LEG_BEAT
    elif current == LEG_RUN:
        if a > td - margin:
            return LEG_RUN
    if a < tu:
        return LEG_BEAT
    if a > td:
        return LEG_RUN
    return LEG_REACH


@njit(cache=True, error_model="numpy")
def _fetches(rel, tack, theta, beat, margin):
    """Does a point at ``rel`` [rad] from the wind lie on the lay of ``tack`` (+1 starboard)? Beating, at
    least ``theta + margin`` off the wind on that tack's side (bear away to it); running, on that side
    and no further off than ``theta + margin`` (head up to it)."""
    a = -tack * rel
    if beat:
        return a >= theta + margin
    return 0.0 < a <= theta + margin


@njit(cache=True, error_model="numpy")
def crosses_line_ahead(course, j, x, y, cog, reach):
    """Does the track ``cog`` [rad] from (x, y) cross line or gate j between its ends, in the course's
    direction, within ``reach`` metres?"""
    w = course.wp
    if math.sin(cog) * w[j, W_RX] + math.cos(cog) * w[j, W_RY] <= 0.0:  # not toward the course side
        return False
    ex, ey = w[j, W_BX] - w[j, W_AX], w[j, W_BY] - w[j, W_AY]
    length = math.hypot(ex, ey)
    sa, lam, _, _ = track_line_intersection(w[j, W_AX], w[j, W_AY], math.atan2(ex, ey), x, y, cog)
    return 0.0 <= sa <= reach and 0.0 <= lam <= length


@njit(cache=True, error_model="numpy")
def _mark_frame(course, j):
    """Mark j's position M, its rounding ray r and the direction d = -side n (n: r turned 90°
    anticlockwise) along which the tack that rounds it moves: (mx, my, rx, ry, dx, dy)."""
    w = course.wp
    rx = w[j, W_RX]
    ry = w[j, W_RY]
    side = w[j, W_SIDE]
    return w[j, W_PX], w[j, W_PY], rx, ry, side * ry, -side * rx


@njit(cache=True, error_model="numpy")
def mark_layline(course, j, x, y, twd, s, theta, beat, off, margin, twd_now, a_track):
    """Tack (beating) or gybe (running) now for mark j, to leave it on its side? (docs/crew.md)

    Only one tack crosses the mark's rounding ray the right way (course.py): the one whose heading
    moves along d = -side n (n the ray turned 90° anticlockwise), starboard to a windward mark left to
    port. That tack lays P = M + off r, a point on the ray; the other tack tacks onto that lay. A boat on
    the rounding tack that will not fetch (its track at ``theta`` in the wind of the moment ``twd_now``
    crosses the ray less than CLEAR off beyond the mark) double-tacks while it is more than 3 off away:
    onto the other tack once that tack lays Q = M - 4 off d (beside the mark, on the side the rounding
    tack comes from) and, from there, clears the ray and the mark; closer, it pinches
    (``mark_bear_off``). Lays are judged from where the manoeuvre will have carried the boat: 2 off on
    along its track (``a_track`` off the wind). Aimed at the mark itself, a lay passes it on the wrong
    side as often as on the right one, and the boat has to come back round it.
    """
    mx, my, rx, ry, dx, dy = _mark_frame(course, j)
    o = -s  # the tack after the manoeuvre
    ho = twd - o * theta  # its heading
    # where the manoeuvre will have carried the boat: on along its track by about a length and a half
    hc = twd_now - s * a_track
    xa = x + 2.0 * off * math.sin(hc)
    ya = y + 2.0 * off * math.cos(hc)
    px = mx + off * rx
    py = my + off * ry
    rel_p = wrap_pi(_compass(px - xa, py - ya) - twd)
    if math.sin(ho) * dx + math.cos(ho) * dy > 0.0:
        return _fetches(rel_p, o, theta, beat, margin)
    # does it fetch, at its sailing angle in the wind of the moment: does its track cross the ray at
    # least CLEAR off beyond the mark?
    sa, lam, _, _ = track_line_intersection(mx, my, math.atan2(rx, ry), x, y, twd_now - s * theta)
    if sa > 0.0 and lam >= CLEAR * off:
        return False
    if (x - mx) * (x - mx) + (y - my) * (y - my) < 9.0 * off * off:
        return False  # too close for a double tack: it pinches and shoots the mark
    rel_q = wrap_pi(_compass(mx - 4.0 * off * dx - xa, my - 4.0 * off * dy - ya) - twd)
    if not _fetches(rel_q, o, theta, beat, margin):
        return False
    # and only if the other tack, from there, does not run into the ray or the mark (late, it would)
    sa, lam, _, _ = track_line_intersection(mx, my, math.atan2(rx, ry), xa, ya, ho)
    return not (sa > 0.0 and lam > -off)


@njit(cache=True, error_model="numpy")
def mark_bear_off(course, j, x, y, twd, s, a_track, beat, off):
    """The angle [rad] to bear away (> 0 beating) or head up (< 0 running) near waypoint j. A gate or a
    line: to steer for its aim point once overstood. A mark (``mark_layline``): on the tack that rounds
    it, to steer for P once overstood, or to pinch by up to PINCH to clear the mark when short; on the
    other tack, short of the mark, to pass it on its side through E = M - off d instead of crossing the
    ray the wrong way (it tacks round the mark as soon as the rounding tack lays P). 0 when the track
    already does. ``twd``: the wind of the moment; ``a_track``: the track's angle off it."""
    if course.kind[j] != WP_MARK:  # a gate or a line: steer for its aim point
        ax, ay = target_point(course, j, x, y)
        a_aim = -s * wrap_pi(_compass(ax - x, ay - y) - twd)  # its angle off the wind on this tack's side
        if a_aim < 0.0:
            # on the other tack's side: beating, the tack rule takes it; running, sail as deep as dead
            # downwind until the gybe rule does
            return 0.0 if beat else min(math.pi - a_track, MAX_BEAR_OFF)
        extra = a_aim - a_track
        if beat:  # overstood: bear away for it; short: pinch a little
            return min(max(extra, -PINCH), MAX_BEAR_OFF)
        return min(max(extra, -MAX_BEAR_OFF), MAX_BEAR_OFF)  # running: head up or sail deeper for it
    mx, my, rx, ry, dx, dy = _mark_frame(course, j)
    h = twd - s * a_track  # the track's direction
    if math.sin(h) * dx + math.cos(h) * dy > 0.0:  # the tack that rounds it
        extra = -s * wrap_pi(_compass(mx + off * rx - x, my + off * ry - y) - twd) - a_track
        if (beat and extra < 0.0) or (not beat and extra > 0.0):
            # short of P: pinch by up to PINCH (running: sail deeper, by up to MAX_BEAR_OFF) to clear the
            # mark by CLEAR off
            cx = mx + CLEAR * off * rx
            cy = my + CLEAR * off * ry
            extra = -s * wrap_pi(_compass(cx - x, cy - y) - twd) - a_track
            if beat:
                return max(min(extra, 0.0), -PINCH)
            return min(max(extra, 0.0), MAX_BEAR_OFF, math.pi - a_track)
        return min(max(extra, -MAX_BEAR_OFF), MAX_BEAR_OFF)
    up = (x - mx) * math.sin(twd) + (y - my) * math.cos(twd)
    if (beat and up >= 0.0) or (not beat and up <= 0.0):
        return 0.0  # past the mark
    extra = -s * wrap_pi(_compass(mx - off * dx - x, my - off * dy - y) - twd) - a_track
    if (beat and extra <= 0.0) or (not beat and extra >= 0.0):
        return 0.0
    return min(max(extra, -MAX_BEAR_OFF), MAX_BEAR_OFF)


@njit(cache=True, error_model="numpy")
def onto_rounding_tack(course, j, s, theta, twd_now):
    """Would a tack now put the boat on the tack that rounds mark j (docs/crew.md)? Close to the mark a
    navigator leaves that tack to the layline call, which makes it where it lays the mark with its
    overstand margin: tacked onto on a header short of the layline, the rounding tack does not fetch,
    and two more tacks to round cost more than the shift gains so close to the mark."""
    _, _, _, _, dx, dy = _mark_frame(course, j)
    ho = twd_now + s * theta  # the track of the other tack
    return math.sin(ho) * dx + math.cos(ho) * dy > 0.0


@njit(cache=True, error_model="numpy")
def air_loss(fs, db, s, kind, theta):
    """The fraction of VMG a disturbance of the wind costs a boat (the navigator's estimate, docs/crew.md).

    ``fs``: factor on the wind speed, ``db``: its turn [rad], ``s``: the tack, ``theta``: the beating TWA.
    Boat speed scales about as TWS^0.5 sailing upwind and reaching and TWS^0.8 running (the YD-41 and
    acc-v5 polars between 6 and 12 kn); beating at a fixed angle to the felt wind, a header h turns the
    track h further from the true wind: VMG x (1 - h tan theta).
    """
    f = max(fs, 0.0)
    if kind == LEG_BEAT:
        h = -s * db
        return 1.0 - math.sqrt(f) * (1.0 - h * math.tan(theta))
    if kind == LEG_RUN:
        return 1.0 - f ** 0.8
    return 1.0 - math.sqrt(f)


# why a tack or gybe was called (the value logged with it)
WHY_LEG, WHY_HEADER, WHY_LAYLINE, WHY_CORRIDOR, WHY_ORDER, WHY_CLEAR_AIR, WHY_KEEP_CLEAR = (
    0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)


@njit("int64(float64[::1], float64[::1], float64[::1], int64, float64[::1], float64)", cache=True,
      error_model="numpy")  # one specialisation, not one per event kind
def begin_manoeuvre(ns, np_, obs, kind, ev, why):
    """Start a tack or gybe now: flip the target's sign and log it in ev[2:4]; returns the event kind.

    One begun before the boat recovered from the last (a double tack's second) is over when the boat is
    back to the speed it had before the first."""
    t = obs[O_T]
    ns[NS_TARGET] = -ns[NS_TARGET]
    if ns[NS_IN_TACK] == 0.0:
        ns[NS_PRE_SPEED] = obs[O_SPEED]
    ns[NS_IN_TACK] = 1.0
    ns[NS_LAST_TACK] = t
    ns[NS_HEADER_SINCE] = -1.0
    ns[NS_SCHEDULED] = -1.0
    ns[NS_SHIFT_LOGGED] = 0.0
    ns[NS_TWD_REF] = ns[NS_TWD_F]
    if kind == EV_TACK:
        ns[NS_TACKS] += 1.0
    else:
        ns[NS_GYBES] += 1.0
    ev[2] = kind
    ev[3] = why
    return kind


@njit(cache=True, error_model="numpy")
def nav_step(ns, np_, hs, obs, course, target_wp, dt, ev):
    """One navigator tick. Updates ``ns`` (mode, target, references) and the observation's navigator slots.

    ``target_wp`` is the index of the next waypoint (from the course progress the kernel keeps);
    ``hs`` the helmsman's state (read: is it still turning?). ``ev`` (length 4) receives up to two events
    to log: ev[0:2] = (kind, value) of a shift, layline or recovery, ev[2:4] = (EV_TACK or EV_GYBE, why)
    of a manoeuvre begun (-1 when none). Returns the decision code a Python policy must answer
    (DEC_NONE when the compiled rules decided).
    """
    ev[0] = -1.0
    ev[1] = 0.0
    ev[2] = -1.0
    ev[3] = 0.0
    t = obs[O_T]
    twd = obs[O_TWD]
    # the angle the boat is steered for, for the trimmer's sail chart (the last tick's order; unknown in
    # fixed-AWA mode)
    if ns[NS_MODE] == FIXED_TWA:
        obs[O_GOAL_TWA] = abs(ns[NS_TARGET])
    elif ns[NS_MODE] == FIXED_HEADING:
        obs[O_GOAL_TWA] = abs(wrap_pi(twd - ns[NS_TARGET]))
    else:
        obs[O_GOAL_TWA] = 0.0
    if ns[NS_INIT] == 0.0:
        ns[NS_INIT] = 1.0
        ns[NS_TWD_F] = twd
        ns[NS_TWD_REF] = twd
        ns[NS_TWA_UP_F] = np_[P_TWA_UP]
        ns[NS_TWA_DOWN_F] = np_[P_TWA_DOWN]
        ns[NS_LEG_START_X] = obs[O_X]
        ns[NS_LEG_START_Y] = obs[O_Y]
    # the navigator's estimate of the wind direction: a first-order filter of what it sees
    a = 1.0 if np_[P_TWD_TAU] <= 0.0 else 1.0 - math.exp(-dt / np_[P_TWD_TAU])
    ns[NS_TWD_F] = ns[NS_TWD_F] + a * wrap_pi(twd - ns[NS_TWD_F])
    twd_f = ns[NS_TWD_F]
    # next mark
    j = target_wp
    n = course.kind.shape[0]
    if j >= n:
        j = n - 1
    px, py = target_point(course, j, obs[O_X], obs[O_Y])
    brg, dist = bearing_distance(course, j, obs[O_X], obs[O_Y])
    obs[O_MARK_X] = px
    obs[O_MARK_Y] = py
    obs[O_MARK_BRG] = brg
    obs[O_MARK_DIST] = dist
    obs[O_LEG_INDEX] = j
    rel = wrap_pi(brg - twd_f)  # where the mark lies relative to the wind
    s = sign(obs[O_TWA])  # current tack
    manoeuvring = ns[NS_IN_TACK] > 0.0
    # the angles the boat really sails, learned while settled on a beat or a run
    if not manoeuvring and hs[HS_MANOEUVRE] == 0.0:
        if ns[NS_LEG_KIND] == LEG_BEAT and ns[NS_MODE] != FIXED_HEADING:
            ns[NS_TWA_UP_F] += 0.02 * (abs(obs[O_TWA_TRACK]) - ns[NS_TWA_UP_F])
    tu = ns[NS_TWA_UP_F]
    td = ns[NS_TWA_DOWN_F]
    new_leg = j != int(ns[NS_LEG])
    if new_leg:
        if ns[NS_LEG] >= 0.0:
            ns[NS_LEG_START_X] = obs[O_X]
            ns[NS_LEG_START_Y] = obs[O_Y]
            # a rounding is a manoeuvre: sail out of it and build speed before the next tack
            ns[NS_LAST_TACK] = t - 0.5 * np_[P_MIN_TACK]
        ns[NS_LEG] = j
        kind = _leg_kind(rel, tu, td, 0.0, -1)
        ns[NS_TWD_REF] = twd_f
        ns[NS_HEADER_SINCE] = -1.0
    elif dist < NEAR_MARK:
        # approaching the mark the bearing swings: keep the leg as it is, but a reach to a mark that has
        # come to lie within PINCH of the beating angle is a beat, rounded as a beat's mark is (steering
        # for a point beside it, a boat that only just fetches it tacked as that point's bearing swung
        # through the wind, and looped the mark)
        kind = int(ns[NS_LEG_KIND])
        if kind == LEG_REACH and abs(rel) < tu + PINCH:
            kind = LEG_BEAT
    else:
        kind = _leg_kind(rel, tu, td, np_[P_LEG_MARGIN], int(ns[NS_LEG_KIND]))
    changed = new_leg or kind != int(ns[NS_LEG_KIND])
    ns[NS_LEG_KIND] = kind
    obs[O_LEG_KIND] = kind
    obs[O_AIR_LOSS] = air_loss(obs[O_AIR_FS], obs[O_AIR_DB], s, kind, tu)
    # a tack that has not come through in TACK_TIMEOUT s is called off (the boat is stuck head to wind)
    if manoeuvring and hs[HS_MANOEUVRE] > 0.0 and t - ns[NS_LAST_TACK] > TACK_TIMEOUT:
        ns[NS_TARGET] = -ns[NS_TARGET]
        ns[NS_IN_TACK] = 0.0
        ns[NS_LAST_TACK] = t
        ev[0] = EV_ABORTED
        manoeuvring = False
    # recovery from a tack: the helmsman has finished turning and the speed is back
    # (or, at the latest, RECOVERY_MAX_S after it began: a gybe that ends on a beat, say, never gets back
    # to its running speed)
    if (manoeuvring and hs[HS_MANOEUVRE] == 0.0 and t - ns[NS_LAST_TACK] >= MIN_MANOEUVRE_S
            and (obs[O_SPEED] >= np_[P_RECOVER] * ns[NS_PRE_SPEED] or t - ns[NS_LAST_TACK] >= RECOVERY_MAX_S)):
        ns[NS_IN_TACK] = 0.0
        ev[0] = EV_RECOVERED
        manoeuvring = False
    can_tack = (not manoeuvring) and (t - ns[NS_LAST_TACK] >= np_[P_MIN_TACK])
    # the racing rules, when boats meet under them: penalty turns, rule 14, keeping clear (docs/crew.md)
    handled, dec = rules_step(ns, np_, obs, kind, can_tack, manoeuvring, ev)
    if dec != DEC_NONE:
        return dec
    if handled:
        return DEC_NONE
    if obs[O_ROW_BUSY] > 0.0 or obs[O_TACK_OK] == 0.0:
        # a boat is keeping clear of this one (rule 16: hold your course), or a tack now would not pass a
        # neighbour clear (rule 13): no tack or gybe this tick
        can_tack = False
    if ns[NS_MANUAL] > 0.0:
        # a sailor steers (race.Runner.command): the navigator keeps its estimates and the instruments'
        # slots but leaves the mode and the target to her until she hands back ("auto")
        return DEC_NONE

    if kind == LEG_REACH:
        # steer for a point beside the mark, on the side it is to be left, and never closer to the wind
        # than the beating angle nor further off than the running angle
        ax = px
        ay = py
        if course.kind[j] == WP_MARK and dist > 1e-6:
            side = course.wp[j, W_SIDE]  # -1: leave to port, so pass to its right
            ux = (px - obs[O_X]) / dist
            uy = (py - obs[O_Y]) / dist
            off = -side * np_[P_ROUND_OFFSET]
            ax = px + off * uy
            ay = py - off * ux
        brg_a = _compass(ax - obs[O_X], ay - obs[O_Y])
        rel_a = wrap_pi(brg_a - twd_f)
        sg = sign(rel_a) if rel_a != 0.0 else -s
        if abs(rel_a) < tu:
            rel_a = sg * tu
        elif abs(rel_a) > td:
            rel_a = sg * td
        heading_t = wrap_pi(twd_f + rel_a) % (2.0 * math.pi)
        if manoeuvring and ns[NS_MODE] != FIXED_HEADING:
            return DEC_NONE  # let the tack or gybe finish
        if sign(wrap_pi(twd_f - heading_t)) != s and not manoeuvring:
            # the heading to the mark is on the other tack: tack (upwind) or gybe (downwind) properly
            ns[NS_MODE] = FIXED_TWA
            # through the wind or through dead downwind, whichever turns less: from a run onto a reach
            # on the other gybe a boat gybes (tacking would turn it 230° or more, back round a mark)
            a_now = abs(obs[O_TWA])
            if a_now + abs(rel_a) < 2.0 * math.pi - a_now - abs(rel_a):
                ns[NS_TARGET] = s * np_[P_TWA_UP_HDG]
                begin_manoeuvre(ns, np_, obs, EV_TACK, ev, WHY_LEG)
            else:
                ns[NS_TARGET] = s * td
                begin_manoeuvre(ns, np_, obs, EV_GYBE, ev, WHY_LEG)
            return DEC_NONE
        ns[NS_MODE] = FIXED_HEADING
        ns[NS_TARGET] = heading_t
        return DEC_NONE
    # upwind the helmsman steers to the apparent wind (seed §5.1, upwind_steering = "awa") or to the true
    # wind angle of the best VMG ("twa", the default: it does not pinch when the boat is slow after a
    # tack); downwind to the true wind angle, which stays well defined when the apparent wind swings aft
    # (a deviation from the seed's fixed-awa downwind mode, made for robustness)
    if kind == LEG_BEAT:
        theta = tu
        if np_[P_UP_AWA] > 0.0:
            awa_t = np_[P_AWA_UP]
            mode = FIXED_AWA
        else:
            awa_t = np_[P_TWA_UP_HDG]
            mode = FIXED_TWA
    else:
        awa_t = td
        theta = td
        mode = FIXED_TWA
    if changed or ns[NS_MODE] != mode:
        # start of a beat or run: sail the tack that points closer to the mark (the lifted one)
        if kind == LEG_BEAT:
            s_best = 1.0 if abs(wrap_pi(rel + theta)) < abs(wrap_pi(rel - theta)) else -1.0
        else:
            s_best = 1.0 if abs(wrap_pi(rel + theta)) < abs(wrap_pi(rel - theta)) else -1.0
        if np_[P_SIDE] != 0.0 and kind == LEG_BEAT and abs(rel) < 0.5 * theta:
            # favour a side: starboard tack heads left of the wind, port tack right
            s_best = 1.0 if np_[P_SIDE] < 0.0 else -1.0
        ns[NS_MODE] = mode
        ns[NS_TARGET] = s * awa_t
        if s_best != s and can_tack:
            if np_[P_POLICY] > 0.0:
                ns[NS_DECISION] = DEC_LEG
                return DEC_LEG
            begin_manoeuvre(ns, np_, obs, EV_TACK if kind == LEG_BEAT else EV_GYBE, ev, WHY_LEG)
        return DEC_NONE
    # keep the target on the current tack (e.g. after the helmsman finished a manoeuvre); close to a mark
    # on the tack that cannot round it, bear away (head up) to pass it on its side
    if not manoeuvring or (hs[HS_MANOEUVRE] == 0.0 and sign(ns[NS_TARGET]) == s):  # settled on its tack
        extra = 0.0
        if dist < NEAR_MARK:
            extra = mark_bear_off(course, j, obs[O_X], obs[O_Y], twd, s, abs(obs[O_TWA_TRACK]), kind == LEG_BEAT,
                                  0.5 * np_[P_ROUND_OFFSET])
        ns[NS_TARGET] = s * (awa_t + extra)
    # a scheduled (delayed) tack
    if ns[NS_SCHEDULED] >= 0.0 and t >= ns[NS_SCHEDULED] and not manoeuvring:
        return _manoeuvre(ns, np_, obs, kind, ev, WHY_ORDER)
    # the second tack of a double tack near a windward mark (its rounding ray within 45° of the wind),
    # onto the tack that rounds it, is made where it lays the mark (with QUICK_LAY_MARGIN more overstand)
    # as soon as the turn onto the short hitch is over: waiting for full speed and the least interval
    # between tacks would carry the boat far past the layline (docs/crew.md). (The same for the second
    # gybe of a double gybe near a leeward mark was tried: as often too early as it saved an overstand.)
    quick_lay = (not can_tack and kind == LEG_BEAT and course.kind[j] == WP_MARK and dist < HEADER_NEAR_MARK
                 and hs[HS_MANOEUVRE] == 0.0 and t - ns[NS_LAST_TACK] >= MIN_MANOEUVRE_S
                 and sign(ns[NS_TARGET]) == s and onto_rounding_tack(course, j, s, tu, twd)
                 and not onto_rounding_tack(course, j, -s, tu, twd)  # the tack it is on cannot round it
                 and course.wp[j, W_RX] * math.sin(twd) + course.wp[j, W_RY] * math.cos(twd) > 0.7)  # upwind
    if not (can_tack or quick_lay):
        return DEC_NONE
    # laylines (with the overstand margin); to a mark, the lays that leave it on its side
    if course.kind[j] == WP_MARK:
        margin = np_[P_OVERSTAND] + (QUICK_LAY_MARGIN if quick_lay else 0.0)
        lay = mark_layline(course, j, obs[O_X], obs[O_Y], twd_f, s, theta, kind == LEG_BEAT,
                           0.5 * np_[P_ROUND_OFFSET], margin, twd, abs(obs[O_TWA_TRACK]))
        if quick_lay and not lay:
            return DEC_NONE
    else:
        lay = _fetches(rel, -s, theta, kind == LEG_BEAT, np_[P_OVERSTAND])
        if kind == LEG_RUN and dist < NEAR_MARK and s * rel > 0.0:
            lay = True  # close to a gate or line that lies across dead downwind: gybe for it
        if lay and j == 0 and crosses_line_ahead(course, 0, obs[O_X], obs[O_Y], obs[O_COG], NEAR_MARK):
            lay = False  # about to start on this tack: no tack for the start line's aim point
    if lay:
        ev[0] = EV_LAYLINE
        ev[1] = s
        if np_[P_POLICY] > 0.0:
            ns[NS_DECISION] = DEC_LAYLINE
            return DEC_LAYLINE
        return _manoeuvre(ns, np_, obs, kind, ev, WHY_LAYLINE)
    # corridor: do not sail further from the rhumb line than the corridor allows
    if np_[P_CORRIDOR] > 0.0 and kind == LEG_BEAT and dist >= NEAR_MARK:  # near the mark its lays rule
        dx = px - ns[NS_LEG_START_X]
        dy = py - ns[NS_LEG_START_Y]
        ln = math.sqrt(dx * dx + dy * dy)
        if ln > 1.0:
            # signed distance from the rhumb line, + to the right looking at the mark; starboard tack
            # sails to the left of the wind, port to the right; the favoured side's limit is doubled
            off = ((obs[O_X] - ns[NS_LEG_START_X]) * dy - (obs[O_Y] - ns[NS_LEG_START_Y]) * dx) / ln
            going = -s
            limit = np_[P_CORRIDOR] * (2.0 if going == np_[P_SIDE] else 1.0)
            if going * off > limit:
                return _manoeuvre(ns, np_, obs, kind, ev, WHY_CORRIDOR)
    # clear air: other boats' wakes cost VMG past the threshold for long enough (docs/crew.md)
    if obs[O_AIR_SRC] >= 0.0 and (kind == LEG_BEAT or kind == LEG_RUN) and dist >= NEAR_MARK:
        if obs[O_AIR_LOSS] >= np_[P_CLEAR_LOSS]:
            if ns[NS_DIRTY_SINCE] < 0.0:
                ns[NS_DIRTY_SINCE] = t
            if t - ns[NS_DIRTY_SINCE] >= np_[P_CLEAR_S] and ns[NS_SCHEDULED] < 0.0 and (
                    np_[P_POLICY] > 0.0 or np_[P_CLEAR_AIR] > 0.0):
                ns[NS_DIRTY_SINCE] = -1.0
                ev[0] = EV_DIRTY_AIR
                ev[1] = obs[O_AIR_LOSS]
                if np_[P_POLICY] > 0.0:
                    ns[NS_DECISION] = DEC_CLEAR_AIR
                    return DEC_CLEAR_AIR
                return _manoeuvre(ns, np_, obs, kind, ev, WHY_CLEAR_AIR)
        else:
            ns[NS_DIRTY_SINCE] = -1.0
    else:
        ns[NS_DIRTY_SINCE] = -1.0
    # wind shifts against the reference direction
    if kind == LEG_BEAT or kind == LEG_RUN:
        shift = wrap_pi(twd_f - ns[NS_TWD_REF])
        header = -s * shift if kind == LEG_BEAT else s * shift
        if header >= np_[P_HEADER]:
            if ns[NS_HEADER_SINCE] < 0.0:
                ns[NS_HEADER_SINCE] = t
            if ns[NS_SHIFT_LOGGED] == 0.0:
                ns[NS_SHIFT_LOGGED] = 1.0
                ev[0] = EV_SHIFT
                ev[1] = shift
            first = ns[NS_OVERRIDE_DONE] == 0.0 and t >= np_[P_OVERRIDE_T0]
            if first and np_[P_OVERRIDE] != RESP_RULE and np_[P_POLICY] == 0.0:
                ns[NS_OVERRIDE_DONE] = 1.0
                return apply_order(ns, np_, obs, kind, np_[P_OVERRIDE], np_[P_OVERRIDE_DELAY], ev)
            if first:
                ns[NS_OVERRIDE_DONE] = 1.0
            # within NEAR_MARK of the next mark, gate or line the lays rule: no tack or gybe on a shift
            # there (a crew sets up for the rounding); within HEADER_NEAR_MARK of a windward mark none
            # onto the tack that rounds it
            near = dist < NEAR_MARK or (kind == LEG_BEAT and course.kind[j] == WP_MARK and dist < HEADER_NEAR_MARK
                                        and onto_rounding_tack(course, j, s, tu, twd))
            if t - ns[NS_HEADER_SINCE] >= np_[P_REACT] and ns[NS_SCHEDULED] < 0.0 and not near:
                if np_[P_POLICY] > 0.0:
                    ns[NS_DECISION] = DEC_HEADER
                    return DEC_HEADER
                if np_[P_TACK_ON_HEADERS] > 0.0:
                    return _manoeuvre(ns, np_, obs, kind, ev, WHY_HEADER)
        else:
            ns[NS_HEADER_SINCE] = -1.0
            if header < 0.5 * np_[P_HEADER]:
                ns[NS_SHIFT_LOGGED] = 0.0
            if header < 0.0 and not manoeuvring:
                # a lift: the new direction is the reference to measure the next header from
                ns[NS_TWD_REF] = twd_f
    return DEC_NONE


@njit(cache=True, error_model="numpy")
def _manoeuvre(ns, np_, obs, kind, ev, why):
    begin_manoeuvre(ns, np_, obs, EV_TACK if kind == LEG_BEAT else EV_GYBE, ev, why)
    return DEC_NONE


@njit(cache=True, error_model="numpy")
def apply_order(ns, np_, obs, kind, order, delay, ev):
    """Carry out an order: RESP_TACK_NOW, RESP_DELAY (tack after ``delay`` s), RESP_IGNORE, RESP_RULE."""
    ns[NS_DECISION] = DEC_NONE
    if order == RESP_TACK_NOW:
        begin_manoeuvre(ns, np_, obs, EV_TACK if kind != LEG_RUN else EV_GYBE, ev, WHY_ORDER)
    elif order == RESP_DELAY:
        ns[NS_SCHEDULED] = obs[O_T] + delay
    elif order == RESP_IGNORE:
        # the header becomes the new normal: later shifts are measured from here
        ns[NS_TWD_REF] = ns[NS_TWD_F]
        ns[NS_HEADER_SINCE] = -1.0
    elif order == RESP_DUCK:
        _steer_clear(ns, obs, -1.0)
    elif order == RESP_HOLD:
        ns[NS_AVOID] = AVOID_HOLD
        ns[NS_AVOID_OTHER] = obs[O_GW_OTHER]
    elif order == RESP_KEEP_CLEAR:
        keep_clear_choice(ns, np_, obs, kind, obs[O_TACK_OK] > 0.0, ev)
    return DEC_NONE


@njit(cache=True, error_model="numpy")
def _steer_clear(ns, obs, side):
    """Steer round the boat the crew must keep clear of: bear away (side -1) or head up (+1) by the least turn
    the kernel found (``O_GW_DOWN`` / ``O_GW_UP``), by heading; the mode and target to return to are kept.
    Without a turn that clears (NaN) it bears away as far as the kernel looked (MAX_BEAR_OFF x 2)."""
    if ns[NS_AVOID] != AVOID_STEER:
        ns[NS_AVOID_MODE] = ns[NS_MODE]
        ns[NS_AVOID_TARGET] = ns[NS_TARGET]
    ns[NS_AVOID] = AVOID_STEER
    ns[NS_AVOID_OTHER] = obs[O_GW_OTHER]
    ns[NS_AVOID_UNTIL] = obs[O_T] + min(obs[O_GW_T], 120.0) + AVOID_AFTER_S
    turn = obs[O_GW_DOWN] if side < 0.0 else obs[O_GW_UP]
    if not math.isfinite(turn):
        # no turn clears: the one that keeps furthest away (+ clockwise: heading up on starboard tack)
        best = obs[O_GW_BEST]
        side = 1.0 if best * sign(obs[O_TWA]) > 0.0 else -1.0
        turn = abs(best)
    ns[NS_AVOID_SIDE] = side
    _avoid_target(ns, obs, side, turn)


@njit(cache=True, error_model="numpy")
def _avoid_target(ns, obs, side, turn):
    """Steer ``turn`` [rad] off the present course, bearing away (side -1) or heading up (+1): by the TWA,
    which the helmsman holds best (bearing away opens it, heading up closes it); by the heading when the
    turn would take her through dead downwind or head to wind (a gybe or a tack on the way round)."""
    a = abs(obs[O_TWA]) - side * turn
    if 1.0 * DEG <= a <= 179.0 * DEG:
        ns[NS_MODE] = FIXED_TWA
        ns[NS_TARGET] = _twa_turned(obs[O_TWA], -side * turn)
    else:
        ns[NS_MODE] = FIXED_HEADING
        # bearing away turns a starboard-tack boat anticlockwise (-tack), heading up clockwise (+tack)
        ns[NS_TARGET] = (obs[O_HEADING] + side * sign(obs[O_TWA]) * turn) % (2.0 * math.pi)


@njit(cache=True, error_model="numpy")
def _twa_turned(twa, opening):
    """The signed TWA ``opening`` [rad] further off the wind (closer if negative), on the same tack, within
    1-179 degrees."""
    s = sign(twa)
    return s * min(max(abs(twa) + opening, 1.0 * DEG), 179.0 * DEG)


@njit(cache=True, error_model="numpy")
def _stop_steering_clear(ns):
    ns[NS_MODE] = ns[NS_AVOID_MODE]
    ns[NS_TARGET] = ns[NS_AVOID_TARGET]
    ns[NS_AVOID] = AVOID_NONE
    ns[NS_AVOID_OTHER] = -1.0


@njit(cache=True, error_model="numpy")
def rules_step(ns, np_, obs, kind, can_tack, manoeuvring, ev):
    """The racing rules in the navigator's tick (docs/crew.md, keeping clear): penalty turns owed, rule 14,
    keeping clear of the boat the kernel names (``O_GW_*``). Returns (handled, decision): ``handled``
    when the rules steer the boat this tick (the leg logic is skipped), ``decision`` a code for a Python
    policy ("crossing")."""
    t = obs[O_T]
    hdg = obs[O_HEADING]
    # penalty turns (rule 44.2): once well clear of other boats, turns in one direction until done. A boat
    # met by another she must keep clear of in the middle of her turns breaks them off to keep clear (the
    # turns are owed still, and made again from the start once she is clear): circling on among other
    # boats, two boats each taking turns next to the other gave each other penalties without end
    if ns[NS_PEN_DIR] != 0.0 and obs[O_GW_OTHER] >= 0.0 and obs[O_GW_T] <= np_[P_LOOK]:
        ns[NS_PEN_DIR] = 0.0
        ns[NS_MODE] = ns[NS_AVOID_MODE]
        ns[NS_TARGET] = ns[NS_AVOID_TARGET] if ns[NS_MODE] == FIXED_HEADING else sign(obs[O_TWA]) * abs(
            ns[NS_AVOID_TARGET])
    if ns[NS_PENALTY] > 0.0 and (ns[NS_PEN_DIR] != 0.0 or (not manoeuvring and obs[O_NEAREST] > 2.0 * np_[P_LOA]
                                                          and obs[O_GW_OTHER] < 0.0)):
        if ns[NS_PEN_DIR] == 0.0:
            if ns[NS_AVOID] == AVOID_STEER:
                _stop_steering_clear(ns)
            ns[NS_PEN_DIR] = sign(obs[O_TWA])  # head up first: a tack, then a gybe, the same way round
            ns[NS_PEN_HDG] = hdg
            ns[NS_PEN_TURNED] = 0.0
            ns[NS_AVOID_MODE] = ns[NS_MODE]
            ns[NS_AVOID_TARGET] = ns[NS_TARGET]
            ev[0] = EV_PENALTY
            ev[1] = ns[NS_PENALTY]
        step = wrap_pi(hdg - ns[NS_PEN_HDG])
        if step * ns[NS_PEN_DIR] > 0.0:
            ns[NS_PEN_TURNED] += abs(step)
        ns[NS_PEN_HDG] = hdg
        if ns[NS_PEN_TURNED] >= ns[NS_PENALTY] * DEG:
            ns[NS_PENALTY] = 0.0
            ns[NS_PEN_DIR] = 0.0
            ns[NS_MODE] = ns[NS_AVOID_MODE]
            ns[NS_TARGET] = ns[NS_AVOID_TARGET] if ns[NS_MODE] == FIXED_HEADING else sign(obs[O_TWA]) * abs(
                ns[NS_AVOID_TARGET])
            ns[NS_LAST_TACK] = t
            ev[0] = EV_PENALTY_DONE
            ev[1] = 0.0
            return False, DEC_NONE
        ns[NS_MODE] = FIXED_HEADING
        ns[NS_TARGET] = (hdg + ns[NS_PEN_DIR] * 60.0 * DEG) % (2.0 * math.pi)
        return True, DEC_NONE
    # rule 14: a boat that should keep clear of this one is not, and contact is near
    if obs[O_R14] > 0.0:
        if ns[NS_AVOID] != AVOID_STEER:
            ns[NS_AVOID_MODE] = ns[NS_MODE]
            ns[NS_AVOID_TARGET] = ns[NS_TARGET]
            ev[0] = EV_KEEP_CLEAR
            ev[1] = 14.0
        ns[NS_AVOID] = AVOID_STEER
        ns[NS_AVOID_OTHER] = -2.0  # acting under rule 14, not keeping clear
        ns[NS_AVOID_UNTIL] = t + AVOID_AFTER_S
        # a turn clockwise by d lowers the signed TWA by d
        ns[NS_AVOID_SIDE] = 1.0 if obs[O_R14_TURN] * sign(obs[O_TWA]) > 0.0 else -1.0
        ns[NS_MODE] = FIXED_TWA
        ns[NS_TARGET] = _twa_turned(obs[O_TWA], -sign(obs[O_TWA]) * obs[O_R14_TURN])
        return True, DEC_NONE
    other = obs[O_GW_OTHER]
    conflict = other >= 0.0 and obs[O_GW_T] <= np_[P_LOOK]
    if ns[NS_AVOID] == AVOID_STEER:
        if conflict and (ns[NS_AVOID_OTHER] == other or ns[NS_AVOID_OTHER] == -2.0):
            ns[NS_AVOID_OTHER] = other
            ns[NS_AVOID_UNTIL] = max(ns[NS_AVOID_UNTIL], t + min(obs[O_GW_T], 120.0) + AVOID_AFTER_S)
            # keep clear: bear away (head up) further if the present heading no longer clears
            side = ns[NS_AVOID_SIDE]
            more = obs[O_GW_DOWN] if side < 0.0 else obs[O_GW_UP]
            if not math.isfinite(more):
                # the way she chose no longer clears: the other way if it does, else a tack if clear, else
                # bear away as far as she can
                other_way = obs[O_GW_UP] if side < 0.0 else obs[O_GW_DOWN]
                if math.isfinite(other_way):
                    side = -side
                    ns[NS_AVOID_SIDE] = side
                    more = other_way
                elif obs[O_TACK_OK] > 0.0 and not manoeuvring and abs(obs[O_TWA]) < 0.5 * math.pi:  # tack away
                    _stop_steering_clear(ns)
                    ev[0] = EV_KEEP_CLEAR
                    ev[1] = 3.0
                    _manoeuvre(ns, np_, obs, LEG_BEAT, ev, WHY_KEEP_CLEAR)
                    return True, DEC_NONE
                else:  # the turn that keeps furthest away
                    best = obs[O_GW_BEST]
                    side = 1.0 if best * sign(obs[O_TWA]) > 0.0 else -1.0
                    ns[NS_AVOID_SIDE] = side
                    _avoid_target(ns, obs, side, abs(best))
                    return True, DEC_NONE
            if more > 0.0:
                # turn further that way, never back while the other boat is still in the way
                if ns[NS_MODE] == FIXED_TWA:
                    a = abs(obs[O_TWA]) - side * more
                    if 1.0 * DEG <= a <= 179.0 * DEG:
                        cand = _twa_turned(obs[O_TWA], -side * more)
                        if (abs(cand) - abs(ns[NS_TARGET])) * -side > 0.0 or sign(ns[NS_TARGET]) != sign(cand):
                            ns[NS_TARGET] = cand
                    else:
                        _avoid_target(ns, obs, side, more)
                else:
                    cand = (hdg + side * sign(obs[O_TWA]) * more) % (2.0 * math.pi)
                    if wrap_pi(cand - ns[NS_TARGET]) * side * sign(obs[O_TWA]) > 0.0:
                        ns[NS_TARGET] = cand
            return True, DEC_NONE
        if not conflict and t < ns[NS_AVOID_UNTIL]:
            return True, DEC_NONE  # clear on this course: hold it until the boats have passed
        _stop_steering_clear(ns)
        if not conflict:
            return False, DEC_NONE
    if ns[NS_AVOID] == AVOID_HOLD:
        if conflict and ns[NS_AVOID_OTHER] == other:
            return False, DEC_NONE  # her crew holds on (the policy's answer)
        ns[NS_AVOID] = AVOID_NONE
    if not conflict or manoeuvring:
        return False, DEC_NONE
    if np_[P_POLICY] > 0.0:
        ns[NS_DECISION] = DEC_CROSSING
        ns[NS_AVOID_OTHER] = other
        return True, DEC_CROSSING
    keep_clear_choice(ns, np_, obs, kind, obs[O_TACK_OK] > 0.0 and can_tack, ev)
    return True, DEC_NONE


@njit(cache=True, error_model="numpy")
def keep_clear_choice(ns, np_, obs, kind, tack_ok, ev):
    """How the crew keeps clear of the boat the kernel names (docs/crew.md): port-starboard on a beat, by the
    strategy's ``keep_clear`` (duck, tack, or "auto": a duck up to DUCK_EASY, else a tack if it is clear);
    otherwise (same tack, rule 13, off the wind) by the smaller of bearing away and heading up that clears.
    Logs a ``keep_clear`` event in ev[0:2] (1 duck, 2 head up, 3 tack)."""
    down = obs[O_GW_DOWN]
    up = obs[O_GW_UP]
    ev[0] = EV_KEEP_CLEAR
    beating = abs(obs[O_TWA]) < np_[P_TWA_UP_HDG] + 15.0 * DEG  # her point of sail, whatever the leg
    if obs[O_GW_RULE] == 10.0 and beating:
        pref = np_[P_KEEP_CLEAR]
        if tack_ok and (pref == KEEP_TACK or (pref == KEEP_AUTO and not (math.isfinite(down) and down <= DUCK_EASY))):
            ev[1] = 3.0
            _manoeuvre(ns, np_, obs, LEG_BEAT, ev, WHY_KEEP_CLEAR)
            return
        ev[1] = 1.0
        _steer_clear(ns, obs, -1.0)
        return
    if math.isfinite(up) and (not math.isfinite(down) or up < down):
        ev[1] = 2.0
        _steer_clear(ns, obs, 1.0)
    else:
        ev[1] = 1.0
        _steer_clear(ns, obs, -1.0)
