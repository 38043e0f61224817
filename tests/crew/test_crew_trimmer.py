"""The sail trimmer against the one physics (seed §5.2): sheeting rule, skill, heel PID, tack re-trim, sails.

Sailed in the test harness (RK4 at 0.05 s, helmsman 10 Hz, trimmer 2 Hz) on the acc-v5 from VPP
equilibria. The incidence model (seed eq. 5) is what makes a sloppy trimmer slow: the sheeting-angle
trimmer with the optimum rule reproduces the optimal mode, a bias does not.
"""

import math

import numpy as np
import pytest

from helpers import crew_harness as H
from layline.crew import helmsman as hm
from layline.crew import trimmer as tr
from layline.crew.observation import (
    NOBS,
    O_ALPHA_SAIL,
    O_AWA,
    O_AWA_INST,
    O_CREW,
    O_HEEL,
    O_SET,
    O_SHEET,
    O_SPEED,
    O_T,
    O_TWA,
)
from layline.errors import ConfigError
from layline.yacht import dynamics as dyn

D = math.pi / 180.0
TWD = 0.0


def reach(trim: tr.TrimSettings, tws=6.0, twa_deg=90.0, t_end=150.0):
    """Reach in fixed-heading mode from the VPP equilibrium; mean speed over the last 50 s and the record."""
    _, model, wh = H.boat("acc-v5", tws)
    hp = hm.build_helm(rudder_max=model.rudder_max, weather_helm=wh)
    tp = tr.build_trim(trim, sheet_min=model.sheet_min, sheet_max=model.sheet_max)
    y0 = H.equilibrium_state(model, tws, TWD, twa_deg * D)
    t, out, _, _ = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(),
                         [[0.0, hm.FIXED_HEADING, y0[dyn.IPSI]]], t_end, tws, TWD)
    return out[t > t_end - 50.0, O_SPEED].mean(), t, out


@pytest.fixture(scope="module")
def reach_speeds():
    modes = {
        "optimal": tr.TrimSettings(),
        "rule": tr.TrimSettings(mode="sheeting"),
        "over10": tr.TrimSettings(mode="sheeting", bias_deg=10.0),
        "under10": tr.TrimSettings(mode="sheeting", bias_deg=-10.0),
        "over3": tr.TrimSettings(mode="sheeting", bias_deg=3.0),
    }
    return {k: reach(v) for k, v in modes.items()}


def test_sheeting_rule_at_the_optimum_equals_the_optimal_mode(reach_speeds):
    v_opt = reach_speeds["optimal"][0]
    v_rule, t, out = reach_speeds["rule"]
    assert v_rule == pytest.approx(v_opt, rel=1e-3)
    # the sails sit at the trimmer's optimum incidence (16 deg, yacht.sails.ALPHA_OPT)
    assert abs(out[-1, O_ALPHA_SAIL] - 16.0 * D) < 0.5 * D


def test_a_sloppy_trimmer_costs_speed(reach_speeds):
    v = {k: s[0] for k, s in reach_speeds.items()}
    assert v["over10"] < 0.97 * v["rule"]  # over-trimmed by 10 deg: stalled
    assert v["under10"] < 0.97 * v["rule"]  # eased 10 deg too far: luffing
    assert v["rule"] > v["over3"] > v["over10"]  # the loss grows with the bias
    # the sails sit 10 deg past the optimum incidence (16 deg) on average; a stalled rig does not settle
    # (the incidence swings by several degrees), so the mean over the last 50 s is the measure
    _, t, out = reach_speeds["over10"]
    assert out[t > 100.0, O_ALPHA_SAIL].mean() == pytest.approx(26.0 * D, abs=1.5 * D)


def test_heel_pid_keeps_heel_below_its_threshold_in_9_ms():
    """Sheeting mode without flattening or reefing: the PID eases the sheets to hold heel under 25 deg."""
    tws = 9.0
    _, model, wh = H.boat("acc-v5", tws)
    hp = hm.build_helm(rudder_max=model.rudder_max, weather_helm=wh)
    y0 = H.equilibrium_state(model, tws, TWD, 40.0 * D, flat=1.0)  # full power: 40 deg of heel
    awa0 = H.observation_of(model, y0, tws, TWD)[O_AWA_INST]
    res = {}
    for name, extra in (("pid", {}), ("none", dict(kp_heel=0.0, ki_heel_per_s=0.0, kd_heel_s=0.0))):
        trim = tr.TrimSettings(mode="sheeting", heel_limit_deg=25.0, depower_heel_deg=89.0,
                               depower_rate_per_deg_s=0.0, **extra)
        tp = tr.build_trim(trim, sheet_min=model.sheet_min, sheet_max=model.sheet_max)
        cmd = dyn.new_command()
        cmd[dyn.C_DELTA] = y0[dyn.IDELTA]
        cmd[dyn.C_CREW] = 1.0
        t, out, _, _ = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(),
                             [[0.0, hm.FIXED_AWA, awa0]], 160.0, tws, TWD, cmd=cmd)
        res[name] = (t, out)
    t, out = res["pid"]
    settled = t > 60.0
    heel = np.degrees(np.abs(out[settled, O_HEEL]))
    assert heel.max() < 25.0
    assert heel.min() > 20.0  # eased only as much as needed
    assert np.degrees(np.abs(out[-1, O_SHEET])) > 5.0  # the sheet is eased beyond the rule's 3 deg
    assert out[settled, O_SPEED].min() > 3.5  # still sailing, not luffing head to wind
    t, out = res["none"]
    assert np.degrees(np.abs(out[t > 60.0, O_HEEL])).min() > 35.0


def test_a_low_heel_limit_in_a_breeze_depowers_rather_than_luffs():
    """Sheeting mode, a 14 deg heel limit in 11.9 m/s (found by a random check): the PID alone eased
    the yd41's sheets 20 deg, full and flat, to hold it; the boat sailed at 2.4 m/s with the rudder
    pinned and never tacked. Easing beyond EASE_DEPOWER now flattens and reefs the rig instead: the
    boat holds its limit, keeps its sheets near their trim and beats up the leg."""
    from layline import results, scenario

    d = {"name": "low-heel-limit", "simulation": {"dt_s": 0.05, "duration_s": 600.0, "seed": 912},
         "wind": {"tws_ms": 11.9, "twd_deg": 0.0}, "course": {"kind": "upwind_beat", "leg_nm": 0.3},
         "boats": [{"name": "B", "yacht": "yd41", "trimmer": {"mode": "sheeting", "heel_limit_deg": 14.0}}]}
    race = scenario.build(scenario.scenario_from_dict(d, text=""))
    ds = results.to_dataset(race.run(), race)
    assert ds["status"].values[0][0] == "finished"
    b = ds.isel(run=0, boat=0).sel(time=slice(60.0, 120.0))
    assert np.degrees(np.abs(b["heel"].values)).max() < 16.0
    assert float(b["reef"].values.mean()) < 0.95 and float(b["flat"].values.mean()) < 0.7
    assert float(np.hypot(b["u"], b["v"]).mean()) > 3.5


def test_the_spinnaker_is_down_before_the_boat_heads_up_across_the_wind():
    """Rounding a leeward mark onto a beat, the crew takes the spinnaker down for the angle the boat is
    being steered for, not 3 s after the TWA has left the kite's range: a yd41 in 8.7 m/s used to reach
    across the wind with it set, heeled 47° (found by a random check). Past its heel limit the trimmer
    now flattens and reefs OVER_LIMIT_DEPOWER times faster."""
    from layline import results, scenario

    d = {"name": "leeward-mark", "simulation": {"dt_s": 0.05, "duration_s": 900.0, "seed": 0},
         "wind": {"tws_ms": 8.733, "twd_deg": 0.0},
         "course": {"kind": "windward_leeward", "leg_nm": 0.76, "laps": 2, "rounding": "port", "leeward": "mark"},
         "boats": [{"name": "B0", "yacht": "yd41"}]}
    race = scenario.build(scenario.scenario_from_dict(d, text=""))
    ds = results.to_dataset(race.run(), race)
    b = ds.isel(run=0, boat=0)
    t2 = float(ds["event_time"].values[ds["event_kind"].values == "rounding"][1])  # the leeward mark
    near = (b["time"].values > t2 - 60.0) & (b["time"].values < t2 + 30.0)
    twa = np.degrees(np.abs(b["twa"].values[near]))
    kite = b["sail_set"].values[near] != 0
    assert kite.any() and not kite[twa < 100.0].any()
    # and past the crew's heel limit it depowers fast: heading up onto the beat it heeled 47°
    assert np.degrees(np.abs(b["heel"].values[near])).max() < 40.0


def test_depowering_in_optimal_mode_holds_heel_near_its_target():
    tws = 9.0
    _, model, wh = H.boat("acc-v5", tws)
    hp = hm.build_helm(rudder_max=model.rudder_max, weather_helm=wh)
    tp = tr.build_trim(tr.TrimSettings(depower_heel_deg=22.0), sheet_min=model.sheet_min,
                       sheet_max=model.sheet_max)
    y0 = H.equilibrium_state(model, tws, TWD, 40.0 * D, flat=1.0)
    awa0 = H.observation_of(model, y0, tws, TWD)[O_AWA_INST]
    t, out, _, cmd = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(),
                           [[0.0, hm.FIXED_AWA, awa0]], 300.0, tws, TWD)
    last = t > 250.0
    assert abs(np.degrees(np.abs(out[last, O_HEEL])).mean() - 22.0) < 0.5
    # flattened first: reefed only with the sails fully flat, and then only a little (area > 85 %)
    assert cmd[dyn.C_FLAT] < 0.9
    assert cmd[dyn.C_REEF] == 1.0 or cmd[dyn.C_FLAT] == pytest.approx(tr.TrimSettings().flat_min)
    assert cmd[dyn.C_REEF] > 0.92
    assert np.ptp(out[last, O_SPEED]) < 0.02  # a steady depowered beat, no hunting


@pytest.fixture(scope="module")
def tack_record():
    _, model, wh = H.boat("acc-v5", 6.0)
    hp = hm.build_helm(rudder_max=model.rudder_max, weather_helm=wh)
    trim = tr.TrimSettings(mode="sheeting", tack_delay_s=1.5, shift_time_s=5.0)
    tp = tr.build_trim(trim, sheet_min=model.sheet_min, sheet_max=model.sheet_max)
    y0 = H.equilibrium_state(model, 6.0, TWD, 42.0 * D, flat=0.85)
    awa0 = H.observation_of(model, y0, 6.0, TWD)[O_AWA_INST]
    sched = [[0.0, hm.FIXED_AWA, awa0], [30.0, hm.FIXED_AWA, -awa0]]
    t, out, _, _ = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(), sched, 120.0, 6.0, TWD)
    return t, out, awa0


def test_sails_are_retrimmed_through_a_tack_with_a_delay(tack_record):
    t, out, awa0 = tack_record
    t_awa = t[np.argmax(out[:, O_AWA] < 0.0)]  # the bow passes the apparent wind
    t_sheet = t[np.argmax(out[:, O_SHEET] < 0.0)]  # the sail crosses the centreline
    # held 1.5 s (tack delay) + the 1 s perception lag, then across at the sheets' rate
    assert 1.5 < t_sheet - t_awa < 5.0, (t_awa, t_sheet)
    assert out[-1, O_SHEET] < 0.0 and abs(out[-1, O_AWA_INST] + awa0) < 1.0 * D
    # in sheeting mode the tack still works: settled at the mirrored AWA with speed back
    assert out[-1, O_SPEED] > 0.95 * out[0, O_SPEED]


def test_crew_moves_across_in_shift_time(tack_record):
    t, out, _ = tack_record
    c = out[:, O_CREW]
    start = t[np.argmax(c < 1.0)]
    end = t[np.argmax(c <= -1.0)]
    assert end - start == pytest.approx(5.0, abs=0.6)
    # the crew leaves the old rail once the wind has crossed the bow (seen with the trimmer's 1 s lag)
    t_bow = t[np.argmax(out[:, O_TWA] < 0.0)]
    assert t_bow < start < t_bow + 2.0


def _obs(twa, awa=None, heel=0.0):
    o = np.zeros(NOBS)
    o[O_T] = 0.0
    o[O_TWA] = twa
    o[O_AWA] = twa * 0.6 if awa is None else awa
    o[O_HEEL] = heel
    return o


def test_sail_set_choice_by_twa_with_hysteresis_and_delay():
    trim = tr.TrimSettings(lag_s=0.0, set_twa_ranges_deg=[(0.0, 110.0), (100.0, 180.0)],
                           set_hysteresis_deg=5.0, set_delay_s=2.0)
    tp = tr.build_trim(trim)
    ts = tr.new_trim_state()
    cmd = dyn.new_command()
    sets = []
    for twa_deg in [90.0] * 4 + [112.0] * 10 + [120.0] * 10 + [104.0] * 10 + [92.0] * 10:
        tr.trim_step(ts, tp, _obs(twa_deg * D), 0.5, cmd)
        sets.append(cmd[dyn.C_SET])
    sets = np.array(sets)
    assert np.all(sets[:4] == 0)
    assert np.all(sets[4:14] == 0)  # 112 is inside jib's range widened by 5 deg
    assert sets[14 + 2] == 0 and sets[14 + 3] == 1  # 120: after the 2 s delay (4 ticks of 0.5 s), the kite
    assert np.all(sets[24:34] == 1)  # 104: kite kept (still in its range)
    assert sets[-1] == 0  # 92 < 100 - 5: back to the jib
    # without ranges the trimmer leaves the sail set alone
    tp0 = tr.build_trim(tr.TrimSettings())
    cmd = dyn.new_command(sail_set=1)
    tr.trim_step(tr.new_trim_state(), tp0, _obs(40.0 * D), 0.5, cmd)
    assert cmd[dyn.C_SET] == 1


def test_linear_sheeting_rule_and_bias_sign():
    tp = tr.build_trim(tr.TrimSettings(mode="sheeting", lag_s=0.0, trim_rate_deg_s=90.0, bias_deg=4.0))
    for awa_deg in (30.0, 60.0, -60.0, 100.0):
        ts = tr.new_trim_state()
        cmd = dyn.new_command()
        for _ in range(5):
            tr.trim_step(ts, tp, _obs(awa_deg * 1.5 * D, awa=awa_deg * D, heel=-0.1), 0.5, cmd)
        want = math.copysign(abs(awa_deg) - 16.0 - 4.0, awa_deg) * D
        assert cmd[dyn.C_GAMMA] == pytest.approx(want)
        assert cmd[dyn.C_MODE] == dyn.MODE_INCIDENCE
        assert cmd[dyn.C_CREW] == math.copysign(1.0, awa_deg)


def test_depower_controls_cover_flat_then_reef():
    assert tr.depower_controls(0.0, 0.62, 0.6) == (1.0, 1.0)
    assert tr.depower_controls(0.5, 0.62, 0.6) == pytest.approx((0.62, 1.0))
    assert tr.depower_controls(1.0, 0.62, 0.6) == pytest.approx((0.62, 0.6))


def test_trim_settings_are_validated_at_the_edge():
    with pytest.raises(ConfigError, match="mode"):
        tr.trim_settings({"mode": "perfect"})
    with pytest.raises(ConfigError, match="bias"):
        tr.trim_settings({"bias": 3.0})
    with pytest.raises(ConfigError, match="set_twa_ranges_deg"):
        tr.trim_settings({"set_twa_ranges_deg": [[120.0, 100.0]]})
    tp = tr.build_trim(tr.trim_settings({"heel_limit_deg": 20.0, "heel_margin_deg": 0.0}), shift_time=4.0)
    assert tp.heel_limit == pytest.approx(20.0 * D) and tp.shift_time == 4.0
    assert tp.sets.shape == (0, 2)


def test_sail_set_of_the_record_is_the_command(reach_speeds):
    _, _, out = reach_speeds["optimal"]
    assert np.all(out[:, O_SET] == 0.0)


def test_gybe_in_sheeting_mode_swings_the_sails_across():
    """The sheet state crosses at the sheets' rate (tens of seconds); the real boom swings in a second or two.

    With ``gybe_swing`` the sheeting trimmer loses no more than the optimal one; without it the sails are
    backed while the sheet crosses and the boat slows and yaws (the limitation the option works around).
    """
    _, model, wh = H.boat("acc-v5", 6.0)
    hp = hm.build_helm(rudder_max=model.rudder_max, weather_helm=wh)
    y0 = H.equilibrium_state(model, 6.0, TWD, 150.0 * D, sail_set=1)
    awa0 = H.observation_of(model, y0, 6.0, TWD, 1)[O_AWA_INST]
    sched = [[0.0, hm.FIXED_AWA, awa0], [40.0, hm.FIXED_AWA, -awa0]]
    res = {}
    for name, trim in (("optimal", tr.TrimSettings()), ("swing", tr.TrimSettings(mode="sheeting")),
                       ("sheeted", tr.TrimSettings(mode="sheeting", gybe_swing=False))):
        tp = tr.build_trim(trim, sheet_min=model.sheet_min, sheet_max=model.sheet_max)
        t, out, _, cmd = H.run(model, y0, hp, hm.new_helm_state(), tp, tr.new_trim_state(), sched, 140.0, 6.0,
                               TWD, sail_set=1)
        res[name] = (H.manoeuvre_metrics(t, out, 40.0), out, cmd)
    m_opt, m_swing, m_sheeted = (res[k][0] for k in ("optimal", "swing", "sheeted"))
    assert m_swing["min_speed_ratio"] > m_opt["min_speed_ratio"] - 0.02
    assert m_swing["heading_overshoot_deg"] < 5.0
    assert m_sheeted["min_speed_ratio"] < m_swing["min_speed_ratio"] - 0.1
    out, cmd = res["swing"][1], res["swing"][2]
    assert cmd[dyn.C_MODE] == dyn.MODE_INCIDENCE  # back to the incidence model once across
    assert out[-1, O_SHEET] < -60.0 * D  # eased out on the new side
