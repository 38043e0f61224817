"""The crew's observation vector: what the helmsman, trimmer and navigator see of the boat and the wind.

``observe(t, y, cmd, tws, twd, model, rec, obs)`` fills ``obs`` (length ``NOBS``, float64) from the
state, the held commands and the wind sampled at the boat. It calls the one physics
(``yacht.dynamics.evaluate``, DESIGN §3.1) with ``rec`` (length ``NREC``) for the apparent wind and
the leeway, and writes the state derivative into ``obs[O_DSTATE:O_DSTATE + NSTATE]`` (accelerations,
rudder and sheet rates: Table 2's outputs). All angles are radians, speeds m/s.

Conventions (DESIGN §4): TWA and AWA are signed, + when the wind comes over starboard. ``O_TWA`` is
measured from the heading (as in ``rec``), ``O_TWA_TRACK`` from the track through the water (the VPP's
convention: heading = TWA - leeway off the wind; ``O_TWA_TRACK = O_TWA + O_LEEWAY``). Upwind VMG is
``speed * cos(TWA from the track)`` (negative when running). There is no current: the course over
ground is the track through the water.

Slots ``O_NAV0 .. O_NAV0 + N_NAV - 1`` are the navigator's (``O_MARK_X``, ``O_MARK_Y``,
``O_MARK_BRG``, ``O_MARK_DIST``, ``O_LEG_KIND``, ``O_LEG_INDEX``, ``O_GOAL_TWA``, one spare) and
``O_INT0 ..`` the interaction's (the disturbance of the wind by other boats, ``O_AIR_*``); ``observe``
leaves them untouched so the navigator and the race kernel fill them after it.
"""

import math

import numpy as np
from numba import njit

from layline.units import wrap_2pi, wrap_pi
from layline.yacht.dynamics import (
    C_CREW,
    C_FLAT,
    C_REEF,
    C_SET,
    IDELTA,
    IGAMMA,
    IP,
    IPHI,
    IPSI,
    IR,
    IU,
    IV,
    IX,
    IY,
    NREC,
    NSTATE,
    evaluate,
)
from layline.yacht.sails import instrument_wind

# rec indices used here (names in dynamics.REC_NAMES)
_R_AWS = 22
_R_AWA = 23
_R_TWS_CE = 24
_R_TWA = 25
_R_LEEWAY = 26
_R_ALPHA = 27

O_T = 0  # time [s]
O_X = 1  # east [m]
O_Y = 2  # north [m]
O_HEADING = 3  # compass heading [rad], [0, 2 pi)
O_HEEL = 4  # [rad], + starboard down
O_U = 5  # surge velocity [m/s]
O_V = 6  # sway velocity [m/s], + to starboard
O_P = 7  # roll rate [rad/s]
O_R = 8  # yaw rate [rad/s], + turning to starboard
O_RUDDER = 9  # rudder angle [rad]
O_SHEET = 10  # sheeting angle [rad], signed (+ set for starboard tack)
O_SPEED = 11  # boat speed through the water [m/s]
O_LEEWAY = 12  # [rad], + when sliding to port (atan2(-V, U))
O_TWS = 13  # true wind speed at 10 m [m/s]
O_TWD = 14  # true wind direction, where it comes from [rad], [0, 2 pi)
O_TWA = 15  # true wind angle from the heading, signed [rad]
O_TWA_TRACK = 16  # true wind angle from the track through the water, signed [rad]
O_AWS = 17  # apparent wind speed at the sails' centre of effort [m/s]
O_AWA = 18  # apparent wind angle at the centre of effort, signed [rad]
O_VMG = 19  # upwind VMG [m/s]: speed * cos(O_TWA_TRACK)
O_COG = 20  # course over ground (track) [rad], [0, 2 pi)
O_SOG = 21  # speed over ground [m/s]
O_TWS_CE = 22  # true wind speed at the centre of effort height [m/s]
O_ALPHA_SAIL = 23  # sail incidence [rad] (seed eq. 5)
O_FLAT = 24  # held commands: flat, reef, sail set, crew side
O_REEF = 25
O_SET = 26
O_CREW = 27
O_AWS_INST = 28  # apparent wind speed at the masthead instruments [m/s]
O_AWA_INST = 29  # apparent wind angle of the masthead instruments, heel-corrected, signed [rad] (the helmsman's)
O_TWS_INST = 30  # true wind speed at the masthead [m/s]
O_DSTATE = 31  # d(state)/dt, NSTATE slots: ..., dU/dt at O_DSTATE + IU, rudder rate at O_DSTATE + IDELTA
O_NAV0 = O_DSTATE + NSTATE  # navigator's slots (left untouched by observe)
O_MARK_X = O_NAV0  # next mark east [m]
O_MARK_Y = O_NAV0 + 1  # next mark north [m]
O_MARK_BRG = O_NAV0 + 2  # compass bearing from the boat to the next mark [rad]
O_MARK_DIST = O_NAV0 + 3  # distance to the next mark [m]
O_LEG_KIND = O_NAV0 + 4  # the navigator's code of the leg (beat, reach, run)
O_LEG_INDEX = O_NAV0 + 5  # index of the next waypoint
O_GOAL_TWA = O_NAV0 + 6  # |TWA from the heading| the navigator has the boat steered for [rad] (0: not known)
N_NAV = 8
O_INT0 = O_NAV0 + N_NAV  # the interaction's slots, written by the race kernel (kernel.lockstep)
O_AIR_FS = O_INT0  # the other boats' wakes: factor on the true wind speed (1: clear air)
O_AIR_DB = O_INT0 + 1  # ... turn of the true wind direction [rad] (+ veer, clockwise)
O_AIR_SRC = O_INT0 + 2  # ... the boat whose wake disturbs most (-1: none)
O_AIR_LOSS = O_INT0 + 3  # the navigator's estimate of the VMG lost to them, a fraction (0: clear air)
# the racing rules (kernel.encounters): the boat this one must keep clear of, and how
O_GW_OTHER = O_INT0 + 4  # ... its index (-1: none within the look-ahead)
O_GW_T = O_INT0 + 5  # ... time to contact (or to the closest approach inside the clearance) [s]
O_GW_RULE = O_INT0 + 6  # ... the rule (10, 11, 12, 13; interaction.rules codes)
O_GW_DOWN = O_INT0 + 7  # ... the least bear-away that passes astern of it by the clearance [rad] (NaN: none)
O_GW_UP = O_INT0 + 8  # ... the least head-up that keeps clear [rad] (NaN: none within what she can sail)
O_TACK_OK = O_INT0 + 9  # 1: a tack now would pass every neighbour by the clearance; 0: not
O_R14 = O_INT0 + 10  # 1: a boat that should keep clear of this one is not, and contact is near (rule 14); 2: her
# track passes the mark she sails to too close (rule 31, ``kernel.encounters._mark_ahead``)
O_R14_TURN = O_INT0 + 11  # ... the least turn that avoids it [rad] (+ clockwise)
O_ROW_BUSY = O_INT0 + 12  # 1: a boat is keeping clear of this one: hold her course (rule 16)
O_NEAREST = O_INT0 + 13  # the gap to the nearest boat, hull ends apart [m] (inf: none near)
O_GW_BEST = O_INT0 + 14  # the turn that keeps furthest from the boat to keep clear of when none clears [rad]
O_R14_DIST = O_INT0 + 15  # O_R14 = 2: how close her track passes the mark, centre to centre [m]
N_INT = 16
NOBS = O_INT0 + N_INT

OBS_NAMES = (
    "t", "x", "y", "heading", "heel", "u", "v", "p", "r", "rudder", "sheet", "speed", "leeway",
    "tws", "twd", "twa", "twa_track", "aws", "awa", "vmg", "cog", "sog", "tws_ce", "alpha_sail",
    "flat", "reef", "sail_set", "crew", "aws_inst", "awa_inst", "tws_inst",
    "dx", "dy", "dheading", "dheel", "du", "dv", "dp", "dr", "drudder", "dsheet",
    "mark_x", "mark_y", "mark_bearing", "mark_distance", "leg_kind", "leg_index", "goal_twa", "nav7",
    "air_speed_factor", "air_turn", "air_source", "air_loss", "give_way_to", "give_way_time", "give_way_rule",
    "give_way_bear_away", "give_way_head_up", "tack_clear", "rule14_act", "rule14_turn", "holding_course",
    "nearest_gap", "give_way_best_turn", "mark_miss",
)
assert len(OBS_NAMES) == NOBS


def new_observation() -> np.ndarray:
    """An observation vector (length NOBS) before the first look: zeros, the interaction's slots saying
    clear air and no other boat near."""
    o = np.zeros(NOBS)
    o[O_AIR_FS] = 1.0
    o[O_AIR_SRC] = -1.0
    o[O_GW_OTHER] = -1.0
    o[O_GW_T] = np.inf
    o[O_GW_DOWN] = np.nan
    o[O_GW_UP] = np.nan
    o[O_TACK_OK] = 1.0
    o[O_NEAREST] = np.inf
    return o


@njit(cache=True, error_model="numpy")
def observe(t, y, cmd, tws, twd, model, rec, obs):
    """Fill ``obs`` from the state ``y``, the commands ``cmd``, the wind at the boat (tws [m/s], twd [rad]).

    ``rec`` must have length >= NREC (it is overwritten with the forces by component). Allocates nothing.
    """
    evaluate(y, cmd, tws, twd, model, obs[O_DSTATE:O_DSTATE + NSTATE], rec)
    obs[O_T] = t
    obs[O_X] = y[IX]
    obs[O_Y] = y[IY]
    obs[O_HEADING] = wrap_2pi(y[IPSI])
    obs[O_HEEL] = y[IPHI]
    obs[O_U] = y[IU]
    obs[O_V] = y[IV]
    obs[O_P] = y[IP]
    obs[O_R] = y[IR]
    obs[O_RUDDER] = y[IDELTA]
    obs[O_SHEET] = y[IGAMMA]
    u = y[IU]
    v = y[IV]
    speed = math.sqrt(u * u + v * v)
    leeway = rec[_R_LEEWAY]
    obs[O_SPEED] = speed
    obs[O_LEEWAY] = leeway
    obs[O_TWS] = tws
    obs[O_TWD] = wrap_2pi(twd)
    twa = rec[_R_TWA]
    obs[O_TWA] = twa
    twa_track = wrap_pi(twa + leeway)
    obs[O_TWA_TRACK] = twa_track
    obs[O_AWS] = rec[_R_AWS]
    obs[O_AWA] = rec[_R_AWA]
    obs[O_VMG] = speed * math.cos(twa_track)
    obs[O_COG] = wrap_2pi(y[IPSI] - leeway)
    obs[O_SOG] = speed
    obs[O_TWS_CE] = rec[_R_TWS_CE]
    obs[O_ALPHA_SAIL] = rec[_R_ALPHA]
    obs[O_FLAT] = cmd[C_FLAT]
    obs[O_REEF] = cmd[C_REEF]
    obs[O_SET] = cmd[C_SET]
    obs[O_CREW] = cmd[C_CREW]
    aws_i, awa_i, tws_i = instrument_wind(math.cos(y[IPHI]), u, v, tws, twa, model.zg, model.h_mast, model.z0,
                                          model.inv_log_zref)
    obs[O_AWS_INST] = aws_i
    obs[O_AWA_INST] = awa_i
    obs[O_TWS_INST] = tws_i


__all__ = ["observe", "new_observation", "NOBS", "OBS_NAMES", "NREC"]
