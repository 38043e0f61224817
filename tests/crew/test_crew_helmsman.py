"""The helmsman against the one physics (seed §5.1; issue 4): tacks, gybes, bearing away, mark roundings.

Each test sails the acc-v5 (the seed's IACC yacht) or the yd41 in the test harness (RK4 at dt = 0.05 s,
helmsman at 10 Hz, trimmer at 2 Hz, steady wind from the north) from a VPP equilibrium, with the
optimal trimmer, and measures what a sailor would: the turn, its duration, the speed lost and
regained, the heel, the rudder. The numbers are the issue's (a tack of the acc-v5 at TWS 6 m/s
turns 75–95° in 6–15 s, speed falls to 55–85 % and is back to 95 % within 10–40 s, heel reverses,
rudder within its limits, no overshoot of more than a few degrees of AWA), here for the helmsman alone:
the boat beats at a TWA the test chooses (42°), held as a fixed AWA. The tack of the default crew, which
beats at the VPP's best-VMG angle (36.5° at 6 m/s) and so turns less, is tests/test_race.py's.
"""

import math

import numpy as np
import pytest

from helpers import crew_harness as H
from layline import vpp
from layline.crew import helmsman as hm
from layline.crew import trimmer as tr
from layline.crew.observation import (
    O_AWA_INST,
    O_COG,
    O_HEADING,
    O_HEEL,
    O_RUDDER,
    O_SET,
    O_SPEED,
    O_TWA_TRACK,
    O_U,
    O_V,
    O_VMG,
)
from layline.errors import ConfigError

D = math.pi / 180.0
TWS = 6.0
TWD = 0.0


def crew(model, wh, helm=None, trim=None, rng=None):
    hp = hm.build_helm(helm, rudder_max=model.rudder_max, rng=rng, weather_helm=wh)
    tp = tr.build_trim(trim, sheet_min=model.sheet_min, sheet_max=model.sheet_max)
    return hp, tp


def tack_run(name, twa_track_deg=42.0, t_tack=60.0, t_end=150.0, helm=None, rng=None):
    """Beat on starboard tack from the VPP equilibrium, tack at ``t_tack``: the target AWA changes sign."""
    _, model, wh = H.boat(name, TWS)
    hp, tp = crew(model, wh, helm=helm, rng=rng)
    y0 = H.equilibrium_state(model, TWS, TWD, twa_track_deg * D, flat=0.85)
    awa0 = H.observation_of(model, y0, TWS, TWD)[O_AWA_INST]
    sched = [[0.0, hm.FIXED_AWA, awa0], [t_tack, hm.FIXED_AWA, -awa0]]
    cmd = H.dyn.new_command(flat=0.85)
    cmd[H.dyn.C_DELTA] = y0[H.dyn.IDELTA]
    cmd[H.dyn.C_CREW] = 1.0
    t, out, _, _ = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(), sched, t_end, TWS, TWD,
                         cmd=cmd)
    return model, t, out, awa0


@pytest.fixture(scope="module")
def acc_tack():
    return tack_run("acc-v5")


def test_tack_acc_v5_from_a_42_degree_beat(acc_tack):
    """The helmsman's tack from a beat at TWA 42° (track turn about 83°, heading about 69°)."""
    model, t, out, awa0 = acc_tack
    m = H.manoeuvre_metrics(t, out, 60.0)
    # the course over ground turns through 75-95 deg (the heading turns 2 x leeway less, see report)
    assert 75.0 <= m["cog_turn_deg"] <= 95.0, m
    assert 50.0 <= m["turn_deg"] <= 75.0, m
    assert 6.0 <= m["duration_s"] <= 15.0, m
    assert 0.55 <= m["min_speed_ratio"] <= 0.85, m
    assert 10.0 <= m["recovery_s"] <= 40.0, m
    # heel reverses to the mirror of its value before the tack
    assert m["heel_before_deg"] < -15.0 and abs(m["heel_after_deg"] + m["heel_before_deg"]) < 1.0, m
    assert m["rudder_max_deg"] <= math.degrees(model.rudder_max) + 1e-9
    assert m["awa_overshoot_deg"] < 5.0, m
    # settled on the new tack at the mirrored AWA
    assert abs(out[-1, O_AWA_INST] + awa0) < 0.5 * D


def test_tack_rudder_looks_like_a_helmsman(acc_tack):
    """Rudder held at a degree or less on a steady beat, one smooth sweep of 15-30 deg through the tack."""
    model, t, out, _ = acc_tack
    rud = np.degrees(out[:, O_RUDDER])
    steady = (t > 40.0) & (t < 60.0)
    assert np.abs(rud[steady]).max() < 1.5
    assert 10.0 < np.abs(rud).max() <= 25.0  # the helmsman's own limit (rudder_use_max_deg)
    # no chatter: the rudder, moving faster than 1 deg/s, reverses only a few times in the manoeuvre
    sel = (t >= 60.0) & (t < 100.0)
    rate = np.diff(rud[sel]) / np.diff(t[sel])
    big = rate[np.abs(rate) > 1.0]
    reversals = np.count_nonzero(np.diff(np.sign(big)) != 0)
    assert reversals <= 6, reversals


def test_tack_yd41():
    model, t, out, awa0 = tack_run("yd41")
    m = H.manoeuvre_metrics(t, out, 60.0)
    assert 70.0 <= m["cog_turn_deg"] <= 95.0, m
    assert 6.0 <= m["duration_s"] <= 15.0, m
    assert 0.55 <= m["min_speed_ratio"] <= 0.9, m
    assert m["recovery_s"] <= 40.0, m
    assert np.sign(m["heel_before_deg"]) == -np.sign(m["heel_after_deg"]), m
    assert m["rudder_max_deg"] <= math.degrees(model.rudder_max) + 1e-9
    assert abs(out[-1, O_AWA_INST] + awa0) < 0.5 * D


def test_beat_in_fixed_awa_matches_the_vpp_polar():
    """Steady beating with the optimal trimmer: speed and VMG within 2 % of the VPP polar at the same TWA.

    The TWA is the settled boat's, measured from its velocity direction (the VPP's TWA from the track).
    """
    yacht, model, wh = H.boat("acc-v5", TWS)
    hp, tp = crew(model, wh)
    pol = vpp.polar(yacht, np.array([TWS]), np.radians([40.0]))
    twa0 = float(pol.beat_twa[0])
    y0 = H.equilibrium_state(model, TWS, TWD, twa0, flat=0.85)
    awa0 = H.observation_of(model, y0, TWS, TWD)[O_AWA_INST]
    t, out, y, cmd = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(),
                           [[0.0, hm.FIXED_AWA, awa0]], 300.0, TWS, TWD)
    last = t > 240.0
    speed = out[last, O_SPEED].mean()
    vmg = out[last, O_VMG].mean()
    # TWA from the velocity direction: course over ground vs the wind
    cog = math.atan2(np.mean(np.sin(out[last, O_COG])), np.mean(np.cos(out[last, O_COG])))
    twa = abs(math.remainder(TWD - cog, 2 * math.pi))
    assert abs(twa - abs(out[last, O_TWA_TRACK].mean())) < 1e-3
    assert np.ptp(out[last, O_SPEED]) < 0.01  # settled
    ref = vpp.polar(yacht, np.array([TWS]), np.array([twa]))
    v_ref = float(ref.speed[0, 0])
    assert abs(speed / v_ref - 1.0) < 0.02, (speed, v_ref, math.degrees(twa))
    assert abs(vmg / (v_ref * math.cos(twa)) - 1.0) < 0.02
    # and at the trim the trimmer chose, the dynamic boat sits on the VPP's equilibrium
    z = vpp.equilibrium(model, TWS, twa, 0, cmd[H.dyn.C_FLAT], cmd[H.dyn.C_REEF])
    assert abs(speed / math.hypot(z[0], z[1]) - 1.0) < 0.003
    assert abs(abs(y[H.dyn.IPHI]) - abs(z[2])) < 0.3 * D


def test_gybe_downwind():
    """A gybe with the kite: the target AWA changes sign through dead downwind; it turns to the mirror."""
    _, model, wh = H.boat("acc-v5", TWS)
    hp, tp = crew(model, wh)
    y0 = H.equilibrium_state(model, TWS, TWD, 150.0 * D, sail_set=1)
    awa0 = H.observation_of(model, y0, TWS, TWD, sail_set=1)[O_AWA_INST]
    sched = [[0.0, hm.FIXED_AWA, awa0], [40.0, hm.FIXED_AWA, -awa0]]
    t, out, _, _ = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(), sched, 120.0, TWS, TWD,
                         sail_set=1)
    m = H.manoeuvre_metrics(t, out, 40.0)
    assert -70.0 < m["turn_deg"] < -50.0, m  # to port, through the wind from astern
    assert m["duration_s"] < 20.0, m
    assert m["min_speed_ratio"] > 0.8 and m["recovery_s"] < 30.0, m
    assert m["heading_overshoot_deg"] < 6.0, m
    assert m["rudder_max_deg"] < 15.0, m
    assert abs(out[-1, O_AWA_INST] + awa0) < 1.0 * D
    assert out[-1, O_SET] == 1.0


def test_bear_away_to_a_reach_in_fixed_heading_settles_without_oscillation():
    _, model, wh = H.boat("acc-v5", TWS)
    hp, tp = crew(model, wh)
    y0 = H.equilibrium_state(model, TWS, TWD, 42.0 * D, flat=0.85)
    awa0 = H.observation_of(model, y0, TWS, TWD)[O_AWA_INST]
    h1 = y0[H.dyn.IPSI] - 50.0 * D  # starboard tack: bearing away is turning to port
    sched = [[0.0, hm.FIXED_AWA, awa0], [40.0, hm.FIXED_HEADING, h1]]
    t, out, _, _ = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(), sched, 120.0, TWS, TWD)
    err = np.degrees(np.array([math.remainder(h - h1, 2 * math.pi) for h in out[:, O_HEADING]]))
    after = t > 40.0
    assert err[after].min() > -2.0  # overshoot past the new heading under 2 deg
    settled = t > 60.0
    assert np.abs(err[settled]).max() < 1.0
    # no oscillation: the error crosses zero (beyond a 0.2 deg band) at most twice once there
    e = err[settled]
    e = e[np.abs(e) > 0.2]
    assert np.count_nonzero(np.diff(np.sign(e)) != 0) <= 2
    assert out[-1, O_SPEED] > out[0, O_SPEED]  # a reach is faster than a beat
    assert np.abs(out[:, O_RUDDER]).max() < 20.0 * D


@pytest.mark.parametrize("case", ["leeward", "windward"])
def test_mark_roundings(case):
    """A rounding: the target AWA changes by 100-140 deg on one tack; the trimmer changes sails by the TWA."""
    _, model, wh = H.boat("acc-v5", TWS)
    trim = tr.TrimSettings(set_twa_ranges_deg=[(0.0, 110.0), (100.0, 180.0)])
    hp, tp = crew(model, wh, trim=trim)
    if case == "leeward":  # run with the kite -> beat with the jib
        y0 = H.equilibrium_state(model, TWS, TWD, 150.0 * D, sail_set=1)
        a0, a1, s0, s1 = H.observation_of(model, y0, TWS, TWD, 1)[O_AWA_INST], 13.0 * D, 1, 0
    else:  # beat -> run
        y0 = H.equilibrium_state(model, TWS, TWD, 42.0 * D)
        a0, a1, s0, s1 = H.observation_of(model, y0, TWS, TWD)[O_AWA_INST], 150.0 * D, 0, 1
    sched = [[0.0, hm.FIXED_AWA, a0], [40.0, hm.FIXED_AWA, a1]]
    t, out, _, _ = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(), sched, 140.0, TWS, TWD,
                         sail_set=s0)
    m = H.manoeuvre_metrics(t, out, 40.0)
    assert 100.0 < abs(m["turn_deg"]) < 160.0, m
    assert m["duration_s"] < 35.0, m
    assert m["rudder_max_deg"] <= 25.0 + 1e-9, m  # within the helmsman's own limit
    assert np.all(np.sign(out[:, O_AWA_INST]) > 0)  # never tacked or gybed by mistake
    last = t > 110.0
    assert np.abs(out[last, O_AWA_INST] - a1).max() < 2.0 * D
    assert out[-1, O_SET] == s1
    assert out[-1, O_SPEED] > 0.85 * out[0, O_SPEED] if case == "leeward" else out[-1, O_SPEED] > 3.5


def test_steering_noise_gives_a_few_degrees_of_smooth_rudder():
    _, model, wh = H.boat("acc-v5", TWS)
    y0 = H.equilibrium_state(model, TWS, TWD, 42.0 * D, flat=0.85)
    awa0 = H.observation_of(model, y0, TWS, TWD)[O_AWA_INST]
    rud = {}
    for sd in (0.0, 1.5):
        helm = hm.HelmSettings(noise_deg=sd)
        hp, tp = crew(model, wh, helm=helm, rng=np.random.default_rng(7))
        t, out, _, _ = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(),
                             [[0.0, hm.FIXED_AWA, awa0]], 120.0, TWS, TWD)
        rud[sd] = (t, np.degrees(out[:, O_RUDDER]), out)
    t, r0, _ = rud[0.0]
    _, r1, out = rud[1.5]
    late = t > 30.0
    assert r0[late].std() < 0.05
    assert 0.5 < r1[late].std() < 3.0
    # smooth: the rudder moves at most a few degrees per second
    rate = np.diff(r1[late]) / (t[1] - t[0])
    assert np.abs(rate).max() < 6.0
    # and the boat still sails its AWA
    assert abs(np.degrees(out[late, O_AWA_INST].mean() - awa0)) < 0.5


def test_skill_reaction_lag_and_gain_quality_change_the_tack():
    """Skill as parameters (seed §3.2): late: overshoot and speed loss; timid: a slow turn."""

    def metrics(**kw):
        return H.manoeuvre_metrics(*tack_run("acc-v5", t_end=130.0, helm=hm.HelmSettings(**kw))[1:3], 60.0)

    base = metrics()
    late = metrics(lag_s=1.5)
    timid = metrics(gain_quality=0.6)
    nervous = metrics(gain_quality=1.5)
    # a 1.5 s lag makes the boat turn past its new heading (0.3 -> 6.4 deg) and the instruments' AWA
    # overshoot grow (4.5 -> 8.3 deg; most of the base value is the AWA widening as the boat slows)
    assert late["heading_overshoot_deg"] > base["heading_overshoot_deg"] + 3.0
    assert late["heading_overshoot_deg"] > 5.0 * base["heading_overshoot_deg"]
    assert late["awa_overshoot_deg"] > base["awa_overshoot_deg"] + 2.5
    assert late["min_speed_ratio"] < base["min_speed_ratio"] - 0.005  # and loses more speed
    assert timid["duration_s"] > base["duration_s"] + 1.0
    assert timid["rudder_max_deg"] < base["rudder_max_deg"]
    assert nervous["rudder_max_deg"] > base["rudder_max_deg"] + 1.0  # more rudder for the same tack


def test_determinism_same_inputs_same_bits():
    noisy = hm.HelmSettings(noise_deg=1.0)
    runs = [tack_run("acc-v5", t_end=90.0, helm=noisy, rng=np.random.default_rng(s))[2] for s in (3, 3, 4)]
    assert np.array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])


def test_weather_helm_offset_mirrors_and_interpolates():
    wh = np.array([[0.0, 30.0 * D, 90.0 * D], [0.0, -3.0 * D, -6.0 * D]])
    assert hm.weather_helm_offset(wh, 60.0 * D) == pytest.approx(-4.5 * D)
    assert hm.weather_helm_offset(wh, -60.0 * D) == pytest.approx(4.5 * D)
    assert hm.weather_helm_offset(wh, 170.0 * D) == pytest.approx(-6.0 * D)


def test_wind_triangle_helpers():
    # a boat at rest sees the true wind; at speed the apparent wind comes forward
    assert hm.twa_for_awa(0.7, 0.0, 6.0) == pytest.approx(0.7)
    twa = hm.twa_for_awa(-0.3, 4.0, 6.0)
    awa = math.atan2(6.0 * math.sin(abs(twa)), 6.0 * math.cos(twa) + 4.0)
    assert twa < -0.3 and awa == pytest.approx(0.3)
    assert hm.awa_sensitivity(170.0 * D, 4.0, 6.0) > 2.0  # running: the AWA swings more than the heading
    assert hm.awa_sensitivity(40.0 * D, 4.0, 6.0) == 1.0


def test_settings_are_validated_at_the_edge():
    with pytest.raises(ConfigError, match="kp_gain"):
        hm.helm_settings({"kp_gain": 1.0})
    with pytest.raises(ConfigError, match="lag_s"):
        hm.helm_settings({"lag_s": -1.0})
    with pytest.raises(ConfigError, match="weather_helm"):
        hm.helm_settings({"weather_helm_twa_deg": [0.0, 90.0], "weather_helm_rudder_deg": [0.0]})
    hp = hm.build_helm(hm.helm_settings({"kp": 2.0, "tack_rate_deg_s": 9.0}))
    assert hp.kp == 2.0 and hp.tack_rate == pytest.approx(9.0 * D)
    assert all(isinstance(v, float) for v in hp if not isinstance(v, np.ndarray))
    assert hp.noise.shape == (1,) and not hp.noise.any()  # no rng: no noise drawn


def test_noise_sequence_statistics():
    x = hm.noise_sequence(1.0 * D, 1.5, 0.1, 200_000, np.random.default_rng(1))
    assert x.std() == pytest.approx(1.0 * D, rel=1e-9)
    assert abs(x.mean()) < 0.05 * D
    # second-order low-pass: autocorrelation (1 + k/tau) exp(-k/tau) at lag k [s]
    for k in (1, 15):
        rho = np.corrcoef(x[:-k], x[k:])[0, 1]
        a = k * 0.1 / 1.5
        assert rho == pytest.approx((1.0 + a) * math.exp(-a), abs=0.02)
    # reproducible from the generator's seed
    again = hm.noise_sequence(1.0 * D, 1.5, 0.1, 200_000, np.random.default_rng(1))
    assert np.array_equal(x, again)


def test_sway_and_surge_reach_the_observation(acc_tack):
    _, t, out, _ = acc_tack
    assert np.allclose(np.hypot(out[:, O_U], out[:, O_V]), out[:, O_SPEED])
    assert np.all(np.isfinite(out[:, O_HEEL]))
