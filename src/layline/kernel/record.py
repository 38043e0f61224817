"""The race record: the one table of recorded variables (index, name, unit, description) the kernel writes.

The race kernel records ``N_TRACK_VARS`` variables per boat every ``record_every`` steps into a
preallocated (boat, variable, time) array (DESIGN rule 8); ``results.to_dataset`` names them and gives
them their units from this table, and nothing else hard-codes where a variable lives. Units are
CF-style strings ("m s-1", "rad"); the order below is the order of the kernel's array.
"""

from __future__ import annotations

from typing import NamedTuple

from layline.yacht import dynamics as dyn


class RecordedVar(NamedTuple):
    """One recorded variable: its name in the results, unit and meaning."""

    name: str
    unit: str
    description: str


def _forces() -> list[RecordedVar]:
    """The forces and moments by component and the aerodynamic and hydrodynamic quantities of ``dynamics``."""
    what = {"X": ("N", "surge force"), "Y": ("N", "sway force"), "K": ("N m", "heel moment"),
            "N": ("N m", "yaw moment")}
    fixed = {
        "K_hydrostatic": ("N m", "hydrostatic righting moment"),
        "K_crew": ("N m", "crew righting moment"),
        "aws": ("m s-1", "apparent wind speed at the sails' centre of effort"),
        "awa": ("rad", "apparent wind angle at the centre of effort, signed (+ starboard tack)"),
        "tws_ce": ("m s-1", "true wind speed at the centre of effort height"),
        "twa": ("rad", "true wind angle from the heading, signed"),
        "leeway": ("rad", "leeway angle, + sliding to port"),
        "alpha_sail": ("rad", "sail incidence (seed eq. 5)"),
        "alpha_keel": ("rad", "keel angle of attack"),
        "alpha_rudder": ("rad", "rudder angle of attack"),
        "cl_sail": ("1", "sail lift coefficient"),
        "cd_sail": ("1", "sail drag coefficient"),
        "resistance": ("N", "hull resistance"),
        "boat_speed": ("m s-1", "boat speed through the water"),
    }
    out = []
    for name in dyn.REC_NAMES:
        if name in fixed:
            unit, desc = fixed[name]
        else:
            comp, part = name.split("_", 1)
            unit, what_ = what[comp]
            desc = f"{what_} of the {part}"
        out.append(RecordedVar(name, unit, desc))
    return out


RECORD: tuple[RecordedVar, ...] = tuple(
    [
        RecordedVar("x", "m", "east position in the course frame"),
        RecordedVar("y", "m", "north position in the course frame"),
        RecordedVar("heading", "rad", "compass heading (clockwise from north; unwrapped)"),
        RecordedVar("heel", "rad", "heel angle, + to starboard"),
        RecordedVar("u", "m s-1", "surge velocity"),
        RecordedVar("v", "m s-1", "sway velocity, + to starboard"),
        RecordedVar("p", "rad s-1", "roll rate"),
        RecordedVar("r", "rad s-1", "yaw rate, + turning to starboard"),
        RecordedVar("rudder", "rad", "rudder angle, + turns the bow to starboard"),
        RecordedVar("sheet", "rad", "sheeting angle, signed"),
        RecordedVar("tws", "m s-1", "true wind speed at 10 m at the boat"),
        RecordedVar("twd", "rad", "true wind direction at the boat (where it comes from)"),
        RecordedVar("twa_track", "rad", "true wind angle from the track through the water, signed"),
        RecordedVar("vmg", "m s-1", "upwind velocity made good (negative running)"),
        RecordedVar("mark_distance", "m", "distance to the next waypoint"),
        RecordedVar("leg_kind", "1", "the navigator's leg code (0 beat, 1 reach, 2 run)"),
        RecordedVar("target_waypoint", "1", "index of the next waypoint"),
        RecordedVar("du", "m s-2", "surge acceleration"),
        RecordedVar("dv", "m s-2", "sway acceleration"),
        RecordedVar("dp", "rad s-2", "roll acceleration"),
        RecordedVar("dr", "rad s-2", "yaw acceleration"),
        RecordedVar("rudder_rate", "rad s-1", "rudder rate"),
        RecordedVar("sheet_rate", "rad s-1", "sheeting rate"),
    ]
    + _forces()
    + [
        RecordedVar("flat", "1", "the trimmer's flattening command (1 full power)"),
        RecordedVar("reef", "1", "the trimmer's reefing command (1 full sail)"),
        RecordedVar("sail_set", "1", "index of the sail set carried"),
        RecordedVar("crew_side", "1", "crew position command (+1 to windward)"),
        RecordedVar("awa_inst", "rad", "masthead instruments' apparent wind angle, heel-corrected"),
    ]
)

TRACK_VARS: tuple[str, ...] = tuple(v.name for v in RECORD)
N_TRACK_VARS = len(RECORD)
UNITS: dict[str, str] = {v.name: v.unit for v in RECORD}
assert TRACK_VARS[: dyn.NSTATE] == dyn.STATE_NAMES  # the state is recorded first, in its own order


def index(name: str) -> int:
    """The row of a recorded variable in the kernel's array."""
    return TRACK_VARS.index(name)


V_TWS = index("tws")
V_TWD = index("twd")
V_TWA_TRACK = index("twa_track")
V_VMG = index("vmg")
V_MARK_DIST = index("mark_distance")
V_LEG = index("leg_kind")
V_TARGET = index("target_waypoint")
V_DU = index("du")
V_DV = index("dv")
V_DP = index("dp")
V_DR = index("dr")
V_DRUDDER = index("rudder_rate")
V_DSHEET = index("sheet_rate")
V_REC0 = index(dyn.REC_NAMES[0])  # the forces by component, in dynamics.REC_NAMES order
V_FLAT = index("flat")
V_REEF = index("reef")
V_SET = index("sail_set")
V_CREW = index("crew_side")
V_AWA_INST = index("awa_inst")
assert TRACK_VARS[V_REC0:V_REC0 + dyn.NREC] == dyn.REC_NAMES
