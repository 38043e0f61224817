"""The crew's observation vector and the conformance checks of crew members.

``observe`` must report what the one physics computes (DESIGN §3.1: it calls ``evaluate``), in the
conventions of DESIGN §4 (TWA/AWA signed, + from starboard; VPP's TWA from the track). The conformance
helpers must pass the built-in crew and catch a crew member that breaks the rules.
"""

import math

import numpy as np
import pytest

from helpers import crew_harness as H
from layline.crew import conformance as cf
from layline.crew import helmsman as hm
from layline.crew import observation as ob
from layline.crew import trimmer as tr
from layline.units import wrap_pi
from layline.yacht import dynamics as dyn

D = math.pi / 180.0


@pytest.fixture(scope="module")
def beat():
    _, model, _ = H.boat("acc-v5", 6.0)
    y = H.equilibrium_state(model, 6.0, 0.3, 40.0 * D)
    y[dyn.IP] = 0.01
    y[dyn.IR] = -0.02
    cmd = dyn.new_command(flat=0.9)
    cmd[dyn.C_DELTA] = y[dyn.IDELTA]
    cmd[dyn.C_CREW] = 1.0
    return model, y, cmd


def test_observe_reports_the_physics(beat):
    model, y, cmd = beat
    obs = np.full(ob.NOBS, 7.0)  # the navigator's slots must be left alone
    rec = np.zeros(dyn.NREC)
    y0 = y.copy()
    ob.observe(12.5, y, cmd, 6.0, 0.3, model, rec, obs)
    assert np.array_equal(y, y0)
    dy = np.zeros(dyn.NSTATE)
    rec2 = np.zeros(dyn.NREC)
    dyn.evaluate(y, cmd, 6.0, 0.3, model, dy, rec2)
    assert np.array_equal(obs[ob.O_DSTATE:ob.O_DSTATE + dyn.NSTATE], dy)
    assert np.array_equal(rec, rec2)
    names = dyn.REC_NAMES
    assert obs[ob.O_AWA] == rec[names.index("awa")] and obs[ob.O_AWS] == rec[names.index("aws")]
    assert obs[ob.O_TWA] == rec[names.index("twa")]
    assert obs[ob.O_T] == 12.5 and obs[ob.O_TWS] == 6.0 and obs[ob.O_TWD] == pytest.approx(0.3)
    assert np.all(obs[ob.O_NAV0:] == 7.0)
    # conventions: starboard tack, wind over starboard, heel to port, crew to windward
    assert obs[ob.O_TWA] > 0 and obs[ob.O_AWA] > 0 and obs[ob.O_HEEL] < 0
    # TWA from the track from the velocity direction, as the VPP measures it
    vx, vy = dy[dyn.IX], dy[dyn.IY]
    cog = math.atan2(vx, vy)
    assert obs[ob.O_COG] == pytest.approx(cog % (2 * math.pi))
    assert obs[ob.O_SOG] == pytest.approx(math.hypot(vx, vy))
    assert obs[ob.O_TWA_TRACK] == pytest.approx(wrap_pi(0.3 - cog))
    assert obs[ob.O_TWA_TRACK] == pytest.approx(40.0 * D)
    assert obs[ob.O_VMG] == pytest.approx(obs[ob.O_SPEED] * math.cos(40.0 * D))
    assert obs[ob.O_FLAT] == 0.9 and obs[ob.O_CREW] == 1.0
    assert len(ob.OBS_NAMES) == ob.NOBS


def test_observe_is_mirror_symmetric(beat):
    model, y, cmd = beat
    m = y.copy()
    m[dyn.IPSI] = 2 * 0.3 - y[dyn.IPSI]
    for i in (dyn.IPHI, dyn.IV, dyn.IP, dyn.IR, dyn.IDELTA, dyn.IGAMMA, dyn.IX):
        m[i] = -y[i]
    cm = cmd.copy()
    cm[dyn.C_DELTA] = -cmd[dyn.C_DELTA]
    cm[dyn.C_CREW] = -1.0
    a = np.zeros(ob.NOBS)
    b = np.zeros(ob.NOBS)
    ob.observe(0.0, y, cmd, 6.0, 0.3, model, np.zeros(dyn.NREC), a)
    ob.observe(0.0, m, cm, 6.0, 0.3, model, np.zeros(dyn.NREC), b)
    for k in (ob.O_TWA, ob.O_AWA, ob.O_TWA_TRACK, ob.O_HEEL, ob.O_LEEWAY):
        assert b[k] == pytest.approx(-a[k], abs=1e-12)
    for k in (ob.O_SPEED, ob.O_AWS, ob.O_VMG):
        assert b[k] == pytest.approx(a[k], rel=1e-12)


def _observations(model, y, cmd, n=30):
    out = []
    for k in range(n):
        yy = y.copy()
        yy[dyn.IPSI] += 0.02 * math.sin(0.3 * k)
        yy[dyn.IPHI] *= 1.0 + 0.05 * math.cos(0.2 * k)
        o = np.zeros(ob.NOBS)
        ob.observe(0.1 * k, yy, cmd, 6.0, 0.3, model, np.zeros(dyn.NREC), o)
        out.append(o)
    return out


def test_builtin_crew_conforms(beat):
    model, y, cmd = beat
    obs = _observations(model, y, cmd)
    awa = obs[0][ob.O_AWA]
    hp = hm.build_helm(hm.HelmSettings(noise_deg=1.0), rudder_max=model.rudder_max,
                       rng=np.random.default_rng(0))
    orders = [(hm.FIXED_AWA, awa)] * 10 + [(hm.FIXED_AWA, -awa)] * 10 + [(hm.FIXED_HEADING, 1.0)] * 10
    cf.check_helmsman(hp, obs, 0.1, orders)
    for mode in ("optimal", "sheeting"):
        tp = tr.build_trim(tr.TrimSettings(mode=mode, set_twa_ranges_deg=[(0, 110), (100, 180)]),
                           sheet_min=model.sheet_min, sheet_max=model.sheet_max)
        cf.check_trimmer(tp, obs, 0.5, cmd)


def test_conformance_catches_broken_crew(beat):
    model, y, cmd = beat
    obs = _observations(model, y, cmd, n=5)
    hp = hm.build_helm(rudder_max=model.rudder_max)
    orders = [(hm.FIXED_AWA, 0.2)] * 5

    def peeking(hs, hp, o, dt, mode, target):
        o[ob.O_AWA] += 0.0 if hs[0] else 1e-9  # writes into the observation
        hs[0] = 1.0
        return 0.0

    with pytest.raises(cf.CrewCheckError, match="observation"):
        cf.check_helmsman(hp, obs, 0.1, orders, step=peeking)

    calls = {"n": 0}

    def moody(hs, hp, o, dt, mode, target):
        calls["n"] += 1
        return 0.01 * calls["n"]  # depends on hidden state outside the state array

    with pytest.raises(cf.CrewCheckError, match="deterministic"):
        cf.check_helmsman(hp, obs, 0.1, orders, step=moody)
    with pytest.raises(cf.CrewCheckError, match="rudder_max"):
        cf.check_helmsman(hp, obs, 0.1, orders, step=lambda hs, hp, o, dt, m, t: 1.0)
    with pytest.raises(cf.CrewCheckError, match="shape"):
        cf.check_helmsman(hp, obs, 0.1, orders, new_state=lambda: np.zeros(3))

    tp = tr.build_trim(sheet_min=model.sheet_min, sheet_max=model.sheet_max)

    def steering_trimmer(ts, tp, o, dt, c):
        c[dyn.C_DELTA] = 0.0  # not the trimmer's slot

    with pytest.raises(cf.CrewCheckError, match="slots"):
        cf.check_trimmer(tp, obs, 0.5, cmd, step=steering_trimmer)

    def reef_zero(ts, tp, o, dt, c):
        c[dyn.C_REEF] = 0.0

    with pytest.raises(cf.CrewCheckError, match="reef"):
        cf.check_trimmer(tp, obs, 0.5, cmd, step=reef_zero)
