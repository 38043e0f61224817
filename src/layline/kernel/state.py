"""The race state: every array of a fleet that changes as it is sailed, as one value that can be copied.

DESIGN rule 12. A ``FleetState`` holds each boat's yacht state, commands and actuators, observation and
forces, helmsman, trimmer and navigator state, course progress, status, step, pending decision, the
records written so far and the event log. The kernel (``kernel.fleet``) reads and writes these arrays in
place; ``copy()`` is a snapshot from which a race resumes bit-identically (the wind bank and everything
else the kernel reads are built once and never written).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from layline.crew.helmsman import new_helm_state
from layline.crew.navstate import NS_TARGET, new_nav_state
from layline.crew.observation import new_observation
from layline.crew.trimmer import new_trim_state
from layline.errors import ConfigError
from layline.interaction.wake import new_wake
from layline.kernel.boat import MAX_EVENTS
from layline.kernel.encounters import new_encounters
from layline.kernel.lockstep import D_FS, D_SRC, N_DIST
from layline.kernel.record import N_TRACK_VARS
from layline.yacht import dynamics as dyn

FLEET_WIDE = ("LOCK", "INC", "INC_N")  # the arrays of a state that are not one row per boat


def _row_widths() -> dict[str, int]:
    """The width of each boat's row of the arrays that have one of a fixed width."""
    return {"Y": dyn.NSTATE, "C": dyn.NCMD, "OBS": len(new_observation()), "REC": dyn.NREC,
            "HS": len(new_helm_state()), "TS": len(new_trim_state()), "NS": len(new_nav_state())}


@dataclass
class FleetState:
    """The mutable arrays of a race, one row per boat (names as the kernel's arguments)."""

    Y: np.ndarray  # (nb, NSTATE) yacht state (dynamics layout)
    C: np.ndarray  # (nb, NCMD) held commands
    OBS: np.ndarray  # (nb, NOBS) the crew's last observation
    REC: np.ndarray  # (nb, NREC) forces by component at the last observation
    HS: np.ndarray  # helmsman state
    TS: np.ndarray  # trimmer state
    NS: np.ndarray  # navigator state
    TG: np.ndarray  # (nb,) next waypoint index
    DEBT: np.ndarray  # (nb,) course debt (an unrounded mark to come back to)
    STATUS: np.ndarray  # (nb,) events.ST_*
    T_FINISH: np.ndarray  # (nb,) finish time [s], NaN until finished
    STEP: np.ndarray  # (nb,) the step each boat has reached
    PENDING: np.ndarray  # (nb,) a decision code waiting for a Python answer (events.DEC_NONE: none)
    NAV_SKIP: np.ndarray  # (nb,) the step at which the navigator is skipped (its decision was answered)
    traj: np.ndarray  # (nb, N_TRACK_VARS, n_rec) records, NaN where not (yet) sailed
    ev_t: np.ndarray  # (nb, MAX_EVENTS) event log: times [s]
    ev_kind: np.ndarray  # kinds (events.EV_*)
    ev_val: np.ndarray  # values
    ev_n: np.ndarray  # (nb,) events logged
    # the interaction of a lockstep fleet (kernel.lockstep; empty arrays when the boats sail alone)
    WAKE: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))  # (nb, N_VERTICES, N_VX) wake vertices
    WAKE_N: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))  # (nb,) vertices kept
    CUR: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (nb, N_VX) each boat's current wake point
    DIST: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (nb, N_DIST) the disturbance felt
    LOCK: np.ndarray = field(default_factory=lambda: np.zeros(2, dtype=np.int64))  # common step, last interaction
    # the racing rules' state (kernel.encounters): per boat, per pair, the incidents and their count
    RB: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    REL: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))
    INC: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    INC_N: np.ndarray = field(default_factory=lambda: np.zeros(1, dtype=np.int64))

    def copy(self) -> FleetState:
        """A snapshot: every array copied."""
        return FleetState(**{f.name: getattr(self, f.name).copy() for f in fields(self)})

    def arrays(self) -> dict[str, np.ndarray]:
        """The state as named arrays (the field names), e.g. for ``numpy.savez``; ``from_arrays`` inverts it."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_arrays(cls, arrays, where: str = "race state") -> FleetState:
        """A state from named arrays (``arrays()``, or an ``.npz`` opened with ``allow_pickle=False``): every
        field present, nothing else, one row per boat; ConfigError naming what does not fit."""
        names = [f.name for f in fields(cls)]
        missing = [n for n in names if n not in arrays]
        extra = sorted(set(arrays) - set(names))
        if missing or extra:
            raise ConfigError(f"{where}: arrays {missing or extra} are {'missing' if missing else 'unknown'}: "
                              f"expected the arrays of a race state ({', '.join(names)})")
        out = cls(**{n: np.array(arrays[n]) for n in names})
        nb = out.Y.shape[0]
        for n in names:
            a = getattr(out, n)
            if n not in FLEET_WIDE and a.ndim and a.shape[0] not in (nb, 0):
                raise ConfigError(f"{where}: {n} has {a.shape[0]} rows: expected one per boat ({nb})")
        # the rows' widths are this layline's (a snapshot of another version's navigator state, one slot
        # shorter, would be read past its rows by the compiled kernel)
        for n, width in _row_widths().items():
            a = getattr(out, n)
            if a.ndim != 2 or a.shape[1] != width:
                raise ConfigError(f"{where}: {n} has shape {a.shape}: expected ({nb}, {width}) (a snapshot written "
                                  "by another version of layline?)")
        return out

    def equals(self, other: FleetState) -> bool:
        """Bit-identical to another state (NaN where the other has NaN)."""
        for f in fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if a.shape != b.shape or a.dtype != b.dtype or a.tobytes() != b.tobytes():
                return False
        return True


def new_fleet_state(states: list[np.ndarray], commands: list[np.ndarray], start_targets: list[int],
                    n_rec: int, interacting: bool = False) -> FleetState:
    """The state at the start signal: boats at their initial states, crews fresh, nothing recorded; with
    ``interacting``, no wakes yet and no disturbance."""
    nb = len(states)
    if interacting:
        WAKE, WAKE_N, CUR = new_wake(nb)
        DIST = np.zeros((nb, N_DIST))
        DIST[:, D_FS] = 1.0
        DIST[:, D_SRC] = -1.0
        RB, REL, INC, INC_N = new_encounters(nb)
        inter = dict(WAKE=WAKE, WAKE_N=WAKE_N, CUR=CUR, DIST=DIST, LOCK=np.array([0, -1], dtype=np.int64), RB=RB,
                     REL=REL, INC=INC, INC_N=INC_N)
    else:
        inter = {}
    NS = np.stack([new_nav_state() for _ in range(nb)])
    NS[:, NS_TARGET] = 0.0
    return FleetState(
        Y=np.ascontiguousarray(np.stack(states).astype(float)),
        C=np.ascontiguousarray(np.stack(commands).astype(float)),
        OBS=np.stack([new_observation() for _ in range(nb)]),
        REC=np.zeros((nb, dyn.NREC)),
        HS=np.stack([new_helm_state() for _ in range(nb)]),
        TS=np.stack([new_trim_state() for _ in range(nb)]),
        NS=NS,
        TG=np.array(start_targets, dtype=np.int64),
        DEBT=np.zeros(nb, dtype=np.int64),
        STATUS=np.zeros(nb, dtype=np.int64),
        T_FINISH=np.full(nb, np.nan),
        STEP=np.zeros(nb, dtype=np.int64),
        PENDING=np.zeros(nb, dtype=np.int64),
        NAV_SKIP=np.full(nb, -1, dtype=np.int64),
        traj=np.full((nb, N_TRACK_VARS, n_rec), np.nan),
        ev_t=np.zeros((nb, MAX_EVENTS)),
        ev_kind=np.zeros((nb, MAX_EVENTS), dtype=np.int64),
        ev_val=np.zeros((nb, MAX_EVENTS)),
        ev_n=np.zeros(nb, dtype=np.int64),
        **inter,
    )
