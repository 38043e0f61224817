"""The race kernel's rooms (issue 15): the record table, the one RK4 stage loop, the race state as a value.

Sources: DESIGN rule 1 (one physics: the kernel's boat step is the RK4 of the same derivative the tests
integrate), rule 8 (records), rule 12 (a race can be copied and resumed bit-identically).
"""

from pathlib import Path

import numpy as np
import pytest

from layline import results, scenario
from layline.integrate import new_work, rk4_step
from layline.kernel import record
from layline.kernel.boat import rk4_boat
from layline.race import Runner
from layline.wind.field import build_bank, build_wind
from layline.yacht import dynamics as dyn
from layline.yacht.model import build_model
from layline.yacht.params import load_yacht

DATA = Path(__file__).resolve().parents[1] / "data"


def test_record_table_gives_every_variable_a_unit_and_its_kernel_row():
    names = [v.name for v in record.RECORD]
    assert len(set(names)) == len(names) == record.N_TRACK_VARS
    assert tuple(names[: dyn.NSTATE]) == dyn.STATE_NAMES
    u = record.UNITS
    assert u["x"] == "m" and u["heading"] == "rad" and u["u"] == "m s-1" and u["r"] == "rad s-1"
    assert u["du"] == "m s-2" and u["dp"] == "rad s-2"
    assert all(u[n] == "N" for n in names if n.startswith(("X_", "Y_")))
    assert all(u[n] == "N m" for n in names if n.startswith(("K_", "N_")))
    assert names[record.V_TARGET] == "target_waypoint" and names[record.V_AWA_INST] == "awa_inst"
    assert all(v.description for v in record.RECORD)


def test_rk4_boat_is_rk4_step_of_the_one_derivative_in_a_steady_wind():
    """The kernel's boat step (forces inlined, one stage loop) is the same arithmetic, bit for bit, as
    the generic ``integrate.rk4_step`` of ``dynamics.rhs_steady``."""
    m = build_model(load_yacht("yd41"))
    bank = build_bank([build_wind({"kind": "steady", "tws_ms": 6.0, "twd_deg": 10.0})])
    y0 = dyn.new_state()
    y0[dyn.IU], y0[dyn.IPSI], y0[dyn.IPHI], y0[dyn.IGAMMA] = 3.0, 0.8, 0.2, 0.15
    cmd = dyn.new_command()
    cmd[dyn.C_DELTA] = 0.05
    a, b = y0.copy(), y0.copy()
    wa, wb = new_work(dyn.NSTATE), new_work(dyn.NSTATE)
    tws, twd = 6.0, np.radians(10.0)
    for i in range(200):
        rk4_step(dyn.rhs_steady, 0.05 * i, a, 0.05, (cmd, tws, twd, m, np.zeros(0)), wa)
        rk4_boat(b, cmd, wb, bank, np.int64(0), m, wb[4][:0], 0.05 * i, 0.05, False, True, tws, twd)
    assert a.tobytes() == b.tobytes()
    c = y0.copy()
    wc = new_work(dyn.NSTATE)
    for i in range(200):  # the wind sampled at every stage of a uniform field: the same numbers again
        rk4_boat(c, cmd, wc, bank, np.int64(0), m, wc[4][:0], 0.05 * i, 0.05, False, False, 0.0, 0.0)
    assert c.tobytes() == a.tobytes()


@pytest.fixture(scope="module")
def small_race():
    sc = scenario.load(DATA / "small_race.toml")
    sc = sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"duration_s": 400.0})})
    return scenario.build(sc)


def _runner(race, parallel=False):
    return Runner(race.boats, build_bank(race.wind), race.course.model, race.dt, race.duration, race.record_every,
                  helm_every=race.helm_every, trim_every=race.trim_every, parallel=parallel)


@pytest.mark.parametrize("parallel", [False, True])
def test_a_snapshot_resumes_bit_identically(small_race, parallel):
    """Rule 12: the race copied at a step and sailed on from the copy is the uninterrupted race."""
    whole = _runner(small_race, parallel).sail()
    r = _runner(small_race, parallel)
    r.advance(2345)  # mid-beat, not on a crew tick or a record step
    snap = r.snapshot()
    r.advance(4000)  # the original moves on; the snapshot must not
    r2 = _runner(small_race, parallel)
    r2.restore(snap)
    assert r2.state.equals(snap) and not r.state.equals(snap)
    resumed = r2.sail()
    assert np.array_equal(whole.traj, resumed.traj, equal_nan=True)
    assert whole.events == resumed.events
    assert np.array_equal(whole.finish_time, resumed.finish_time, equal_nan=True)


def test_results_take_names_and_units_from_the_record_table(small_race):
    ds = results.to_dataset(_runner(small_race).sail(), small_race)
    for v in record.RECORD:
        assert ds[v.name].attrs["units"] == v.unit
        assert ds[v.name].attrs["long_name"] == v.description
