"""The race engine: a fleet of yachts and crews round a course (issue 4's acceptance, DESIGN §3, §10)."""

import copy
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from layline import results, scenario
from layline.cli import main
from layline.errors import ConfigError
from layline.events import ST_CAPSIZED, ST_DIVERGED, ST_FINISHED, STATUS_NAMES
from layline.race import Policy
from layline.units import DEG, KNOT
from layline.vpp import polar
from layline.yacht import dynamics as dyn
from layline.yacht.params import load_yacht

DATA = Path(__file__).parent / "data"


def small_dict():
    return tomllib.loads((DATA / "small_race.toml").read_text())


def _scenario(data):
    return scenario.scenario_from_dict(data, text="")


def test_small_race_finishes_and_rounds_every_mark(small_race):
    race, out, ds = small_race
    assert [STATUS_NAMES[s] for s in out.status] == ["finished", "finished"]
    # every waypoint passed, in order, each once: start line, windward mark (to port), finish
    pt = ds["passing_time"].values[0]
    assert np.all(np.isfinite(pt)) and np.all(np.diff(pt, axis=1) > 0)
    assert np.allclose(ds["finish_time"].values[0], pt[:, -1])


@pytest.mark.slow
@pytest.mark.parametrize("seed", [None, 3, 6])
def test_default_race_every_boat_finishes_round_every_mark(seed):
    """Issue 4: the default race (six acc-v5, two laps, oscillating and gusty) finishes with every boat;
    with the embedded seed and with two others (3 and 6 once left a boat circling the leeward gate or the
    finish line)."""
    sc = scenario.default()
    if seed is not None:
        sc = sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"seed": seed})})
    race = scenario.build(sc)
    out = race.run()
    assert all(s == ST_FINISHED for s in out.status), [STATUS_NAMES[s] for s in out.status]
    ds = results.to_dataset(out, race)
    pt = ds["passing_time"].values[0]
    assert np.all(np.isfinite(pt)) and np.all(np.diff(pt, axis=1) > 0)
    # the marks are rounded to port: the crossing test only counts the right way (course.advance), and
    # a mark passed the wrong way would leave the boat unable to finish
    assert set(race.course.model.wp[1:-1, 4][race.course.model.kind[1:-1] == 0]) == {-1.0}


def _steady_beat(duration=240.0, tws_kn=6.0 / KNOT, tack="starboard", strategy=None):
    d = small_dict()
    d["wind"] = {"tws_kn": tws_kn, "twd_deg": 0.0}
    d["course"] = {"kind": "upwind_beat", "leg_nm": 5.0}
    d["simulation"]["duration_s"] = duration
    d["boats"] = [{"name": "A", "yacht": "acc-v5", "strategy": strategy or {"kind": "layline",
                                                                              "tack_on_headers": False},
                   "start": {"tack": tack}}]
    return _scenario(d)


def test_beating_in_fixed_awa_mode_matches_the_vpp_polar():
    """Issue 4: speed and VMG within 2 % of the VPP polar at the same TWA (from the track), steady wind."""
    sc = _steady_beat(200.0)
    race = scenario.build(sc)
    ds = results.to_dataset(race.run(), race)
    d = ds.isel(run=0, boat=0).sel(time=slice(120, 200))
    speed = float(np.hypot(d["u"], d["v"]).mean())
    twa = float(np.abs(d["twa_track"]).mean())
    vmg = float(d["vmg"].mean())
    p = polar(load_yacht("acc-v5"), np.array([6.0]), np.array([twa]))
    assert speed == pytest.approx(float(p.speed[0, 0]), rel=0.02)
    assert vmg == pytest.approx(float(p.speed[0, 0]) * math.cos(twa), rel=0.02)
    assert 30 * DEG < twa < 50 * DEG


@pytest.fixture(scope="module")
def iacc_tack():
    """The acc-v5 beating at TWS 6 m/s with the default crew, tacking once on a corridor call."""
    d = small_dict()
    d["wind"] = {"tws_ms": 6.0, "twd_deg": 0.0}
    d["course"] = {"kind": "upwind_beat", "leg_nm": 5.0}
    d["simulation"]["duration_s"] = 150.0
    d["boats"] = [{"name": "A", "yacht": "acc-v5",
                   "strategy": {"kind": "corridor", "tack_on_headers": False, "corridor_nm": 0.1}}]
    race = scenario.build(_scenario(d))
    ds = results.to_dataset(race.run(), race)
    m = results.manoeuvres(ds)
    tacks = m[(m["kind"] == "tack") & (m["time_s"] > 5.0)]
    assert len(tacks) >= 1
    tk = tacks.iloc[0]
    b = ds.isel(run=0, boat=0)
    i0 = int(np.searchsorted(b["time"].values, tk["time_s"]))
    cog = np.unwrap(b["heading"].values - b["leeway"].values)  # the track through the water
    return race, b, tk, i0, cog


def _settled_track_turn(cog, i0):
    """The turn of the track from the tack's start to 40 s later, when the boat is back on its target [deg]."""
    return float(np.degrees(cog[i0 + 40] - cog[i0]))


def test_a_tack_looks_like_an_iacc_tack(iacc_tack):
    """Issue 4: acc-v5 at TWS 6 m/s: turns in 6-15 s; speed falls to 55-85 % of its pre-tack value and
    is back to 95 % within 10-40 s; heel reverses; the rudder stays within its limits. The turn's size
    (75-95 deg) is the strict xfail below; here the track settles on the polar's beating angle."""
    race, b, tk, i0, cog = iacc_tack
    t = b["time"].values
    final = cog[i0 + 40]
    turn = _settled_track_turn(cog, i0)
    # the tack ends where it began, mirrored: on the VPP polar's best-VMG beat on the other tack
    beat = float(polar(load_yacht("acc-v5"), np.array([6.0]), np.radians([40.0])).beat_twa[0])
    assert abs(turn) == pytest.approx(2.0 * math.degrees(beat), abs=2.0), (turn, math.degrees(beat))
    within = np.nonzero(np.abs(np.degrees(cog[i0:] - final)) < 3.0)[0]
    turn_s = t[i0 + within[0]] - t[i0]
    assert 6.0 <= turn_s <= 15.0, turn_s
    spd = np.hypot(b["u"].values, b["v"].values)
    frac = spd[i0:i0 + 40].min() / spd[i0]
    assert 0.55 <= frac <= 0.85, frac
    imin = i0 + int(np.argmin(spd[i0:i0 + 40]))
    back = np.nonzero(spd[imin:] >= 0.95 * spd[i0])[0]
    assert back.size and 10.0 <= t[imin + back[0]] - t[i0] <= 40.0
    assert np.sign(b["heel"].values[i0]) == -np.sign(b["heel"].values[i0 + 40])
    assert np.nanmax(np.abs(b["rudder"].values)) <= race.boats[0].model.rudder_max + 1e-9
    # the manoeuvre table: the track turns more than the heading by the leeway on both tacks
    lee = np.degrees(abs(b["leeway"].values[i0]))
    extra = abs(tk["track_change_deg"]) - abs(tk["heading_change_deg"])
    assert np.sign(tk["track_change_deg"]) == np.sign(tk["heading_change_deg"])
    assert 1.5 * lee < extra < 2.5 * lee, (extra, lee)


@pytest.mark.xfail(
    strict=True,
    reason="issue 4's 75-95 deg: the acc-v5's track settles 73.6 deg from the old one (heading 57.3 deg, "
    "leeway 7.9 deg before and 8.3 after), twice its VPP beat TWA of 36.5 deg at 6 m/s (masthead AWA 14.5 deg); "
    "the beat is that narrow because of the estimated IACC aero and appendages (physics.md §8.2, §11 gap 4); "
    "re-measured after issue 20, whose changes leave the acc-v5's beat as it was (docs/model.md §9.2)",
)
def test_a_tack_of_the_acc_v5_turns_75_to_95_degrees(iacc_tack):
    """Issue 4: a tack of the acc-v5 at TWS 6 m/s turns 75-95 deg (the track through the water, settled)."""
    _, _, _, i0, cog = iacc_tack
    assert 75.0 <= abs(_settled_track_turn(cog, i0)) <= 95.0


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_better_crew_wins_a_one_design_race(seed):
    """Seed §3.2: boats of one design win "thanks to better technical skills (driving style, sail trim)".
    Same yacht, start and strategy, steady breeze: a crew that steers with noise, lag and weak gains and
    over-trims late finishes behind, by the percent or so crews differ by, whatever its noise sequence."""
    d = small_dict()
    d["simulation"]["seed"] = seed
    d["wind"] = {"tws_kn": 12.0, "twd_deg": 0.0}
    st = {"kind": "layline", "tack_on_headers": False}
    start = {"x_m": 0.0, "y_m": -30.0, "tack": "starboard"}
    d["boats"] = [
        {"name": "pro", "yacht": "acc-v5", "strategy": st, "start": start, "trimmer": {"mode": "sheeting"}},
        {"name": "club", "yacht": "acc-v5", "strategy": st, "start": start,
         "helmsman": {"noise_deg": 2.0, "lag_s": 1.0, "gain_quality": 0.6},
         "trimmer": {"mode": "sheeting", "bias_deg": 5.0, "lag_s": 4.0}},
    ]
    out = scenario.build(_scenario(d)).run()
    assert all(s == ST_FINISHED for s in out.status)
    lost = out.finish_time[1] / out.finish_time[0] - 1.0
    assert 0.001 < lost < 0.05, lost


def test_a_boat_over_the_line_dips_back_and_starts_and_boats_start_behind_a_reaching_line():
    """RRS Definitions, Start: a boat starts when, from the pre-start side, she crosses the line toward
    the first mark. A boat placed 20 m over the line dips back and starts (a wrong-way crossing of the
    start line used to leave a debt every return across it renewed: it never started). Boats placed by
    default behind a line laid across the wind for a reaching first leg are on its pre-start side
    (along the line's normal, not downwind of it) and start at once."""
    d = small_dict()
    d["wind"] = {"tws_ms": 6.0, "twd_deg": 0.0}
    d["course"] = {"kind": "upwind_beat", "leg_nm": 0.3}
    d["simulation"]["duration_s"] = 1200.0
    d["boats"] = [{"name": "over", "yacht": "yd41", "strategy": "layline", "start": {"x_m": 0.0, "y_m": 20.0}}]
    out = scenario.build(_scenario(d)).run()
    assert out.status[0] == ST_FINISHED
    starts = [t for t, k, _ in out.events[0] if k == 0]
    assert len(starts) == 1 and starts[0] > 10.0  # after dipping back
    d["wind"] = {"tws_ms": 6.0, "twd_deg": 190.0}
    d["course"] = {"kind": "marks", "twd_deg": 190.0, "start": {"a_nm": [0.0, 0.05], "b_nm": [0.0, -0.05]},
                   "marks": [{"x_nm": 0.4, "y_nm": 0.0, "rounding": "port"}],
                   "finish": {"a_nm": [0.4, 0.35], "b_nm": [0.5, 0.35]}}
    d["boats"] = [{"name": "A", "yacht": "yd41"}, {"name": "B", "yacht": "acc-v5"}]
    race = scenario.build(_scenario(d))
    assert all(b.state[dyn.IX] < 0.0 for b in race.boats)  # west of the north-south line, the mark east
    out = race.run()
    assert all(s == ST_FINISHED for s in out.status)
    for b in range(2):
        assert [t for t, k, _ in out.events[b] if k == 0][0] < 30.0


def test_a_full_event_log_still_takes_the_roundings_and_the_finish():
    """A boat that tacks on every small header in a long race logs hundreds of events: past the log's
    capacity less kernel.boat.EVENTS_KEPT, manoeuvres, laylines and shifts are dropped, but the start, the
    roundings, the finish and a status change still go in (before, the later roundings and the finish
    were dropped, and the results lost those boats' passing and leg times)."""
    from layline.events import EV_FINISH, EV_ROUNDING, EV_TACK
    from layline.kernel.boat import EVENTS_KEPT, MAX_EVENTS
    from layline.kernel.boat import log_event as _log

    ev_t = np.zeros((1, MAX_EVENTS))
    ev_kind = np.zeros((1, MAX_EVENTS), dtype=np.int64)
    ev_val = np.zeros((1, MAX_EVENTS))
    ev_n = np.zeros(1, dtype=np.int64)
    for i in range(2 * MAX_EVENTS):
        _log(ev_t, ev_kind, ev_val, ev_n, 0, float(i), EV_TACK, 2.0)
    assert ev_n[0] == MAX_EVENTS - EVENTS_KEPT
    for j in range(EVENTS_KEPT - 1):
        _log(ev_t, ev_kind, ev_val, ev_n, 0, 1000.0 + j, EV_ROUNDING, float(j + 1))
    _log(ev_t, ev_kind, ev_val, ev_n, 0, 2000.0, EV_FINISH, 1.0)
    assert ev_n[0] == MAX_EVENTS and ev_kind[0, -1] == EV_FINISH and ev_t[0, -1] == 2000.0
    assert np.all(ev_kind[0, MAX_EVENTS - EVENTS_KEPT:-1] == EV_ROUNDING)


def test_no_phantom_tack_for_the_start_lines_aim_point():
    """Found by a random check: a yd41 heading for the start line called a layline tack for the line's
    aim point 0.8 s before it crossed the line, a tack the new leg then cancelled (a 5° 'tack' in the
    manoeuvre table and the tack count). A boat whose track crosses the start line does not tack for it."""
    d = small_dict()
    d["simulation"].update(seed=3, duration_s=60.0)
    d["wind"] = {"tws_ms": 3.771, "twd_deg": 85.3}
    d["course"] = {"kind": "marks", "twd_deg": 85.3,
                   "start": {"a_nm": [-0.0041, 0.0498], "b_nm": [0.0041, -0.0498]},
                   "marks": [{"x_nm": 0.6463, "y_nm": 0.048, "rounding": "port"}]}
    d["boats"] = [{"name": f"B{i}", "yacht": "yd41"} for i in range(3)]
    out = scenario.build(_scenario(d)).run()
    for ev in out.events:
        start = [t for t, k, _ in ev if k == 0]
        assert start and not [t for t, k, _ in ev if k == 2 and 1.0 < t < start[0] + 1.0], ev[:6]


def test_fleet_equals_boats_run_one_by_one_and_repeats_bit_identical(small_race):
    race, out, _ = small_race
    again = race.run()
    assert np.array_equal(out.traj, again.traj, equal_nan=True)
    assert np.array_equal(out.finish_time, again.finish_time, equal_nan=True)
    sc = race.scenario
    for k, b in enumerate(sc.boats):
        single = sc.model_copy(update={"boats": [b]})
        r1 = scenario.build(single)
        # the same boat built alone starts where it started in the fleet only if its start is explicit
        r1.boats[0].state = race.boats[k].state.copy()
        o1 = r1.run()
        assert np.allclose(o1.traj[0], out.traj[k], rtol=1e-12, atol=0.0, equal_nan=True)
        assert o1.finish_time[0] == pytest.approx(out.finish_time[k], rel=1e-12)


def test_a_boat_that_capsizes_or_diverges_is_frozen_and_the_rest_finish(small_race):
    race, out, _ = small_race
    r = copy.copy(race)
    r.boats = [copy.copy(b) for b in race.boats] + [copy.copy(race.boats[0]), copy.copy(race.boats[0])]
    r.boats[2].name, r.boats[3].name = "capsized", "diverged"
    r.boats[2].state = race.boats[0].state.copy()
    r.boats[2].state[dyn.IPHI] = 85 * DEG
    r.boats[3].state = race.boats[0].state.copy()
    r.boats[3].state[dyn.IU] = np.nan
    o = r.run()
    assert o.status[2] == ST_CAPSIZED and o.status[3] == ST_DIVERGED
    assert o.status[0] == ST_FINISHED and o.status[1] == ST_FINISHED
    assert np.array_equal(o.traj[:2], out.traj, equal_nan=True)  # the failures did not disturb the fleet
    # frozen: nothing recorded after the failure
    assert np.all(np.isnan(o.traj[2, 0, 2:])) and np.all(np.isnan(o.traj[3, 0, 2:]))


class HeaderRule(Policy):
    """The compiled tack-on-header rule written as a Python policy."""

    def __init__(self):
        self.asked = []

    def decide(self, event, observation):
        self.asked.append((event, observation["t"]))
        return "tack"


def test_a_python_policy_equal_to_the_rule_gives_the_same_race():
    d = small_dict()
    d["boats"] = [d["boats"][0]]
    sc = _scenario(d)
    compiled = scenario.build(sc).run()
    pol = HeaderRule()
    python = scenario.build(sc, policies={"A": pol}).run()
    assert pol.asked, "the policy was never asked"
    assert np.array_equal(compiled.traj, python.traj, equal_nan=True)
    assert compiled.finish_time[0] == python.finish_time[0]
    # the same events at the same times (the reason logged with a tack says "ordered" for the policy)
    assert [e[:2] for e in compiled.events[0] if e[1] != 10] == [e[:2] for e in python.events[0] if e[1] != 10]


@pytest.mark.parametrize(
    "edit,needle",
    [
        (lambda d: d["boats"][0].update(yacht="no-such-yacht"), "boats[0] (A).yacht"),
        (lambda d: d["simulation"].update(dt_s=0.0), "simulation.dt_s = 0.0"),
        (lambda d: d["simulation"].update(dt_s=0.5), "simulation.dt_s = 0.5: expected a number in [0.001, 0.2] s"),
        (lambda d: d["simulation"].update(record_interval_s=0.33), "record_interval_s = 0.33"),
        (lambda d: d.pop("course"), "course is missing"),
        (lambda d: d["simulation"].update(seeed=3), "unknown key 'simulation.seeed'"),
        (lambda d: d["boats"][0].update(strategy=5), "boats[0].strategy = 5: expected a strategy name or a table"),
        (lambda d: d.update(boats=["A"]), "boats[0] = 'A': expected a table (a [[boats]] entry"),
        (lambda d: d["boats"][0].update(helmsman={"noise_deg": -1.0}),
         "boats[0] (A).helmsman.noise_deg = -1.0: expected a number in [0, 10] deg"),
    ],
)
def test_bad_scenarios_give_one_line_naming_the_field(tmp_path, capsys, edit, needle):
    rc, err, _ = _validate_edited(tmp_path, capsys, edit)
    assert rc == 2 and len(err) == 1 and needle in err[0], err


def _validate_edited(tmp_path, capsys, edit):
    """``layline validate`` on the small race edited by ``edit``: (exit code, stderr lines, the file)."""
    import tomli_w

    d = small_dict()
    edit(d)
    p = tmp_path / "bad.toml"
    p.write_text(tomli_w.dumps(d))
    rc = main(["validate", str(p)])
    return rc, capsys.readouterr().err.strip().splitlines(), p


def _marks(marks, finish=None):
    course = {"kind": "marks", "start": {"a_nm": [-0.05, 0.0], "b_nm": [0.05, 0.0]}, "marks": marks}
    return course if finish is None else {**course, "finish": finish}


@pytest.mark.parametrize(
    "edit,needle",
    [
        (lambda d: d.update(course=_marks([{"x_nm": 0.0, "y_nm": 0.3}, {"x_nm": 0.0, "y_nm": 0.3}])),
         "course.marks[1] = [0.0, 0.3]: expected a position apart from marks[0] (marks on top of each other)"),
        (lambda d: d.update(course=_marks([{"gate_nm": [[0.0, 0.3], [0.0, 0.3]]}])),
         "course.marks[0] = [[0.0, 0.3], [0.0, 0.3]]: expected two ends apart (a line of zero length)"),
        (lambda d: d.update(course=_marks([{"x_nm": 0.0, "y_nm": 0.3}], {"a_nm": [0.0, 0.35], "b_nm": [0.0, 0.45]})),
         "course.finish = 'parallel to its leg': expected a line across the course"),
        (lambda d: d["wind"].update(tws_kn=0.0),
         "boats[0] (A).start: the wind at (-31, -30) m is 0 m/s: expected a wind to sail in, above 0.2 and at most "
         "30.87 m/s (60 kn)"),
    ],
)
def test_validate_rejects_what_the_race_build_rejects(tmp_path, capsys, edit, needle):
    """``layline validate`` lays the course, builds the wind and samples it at each boat's start as
    ``scenario.build`` does (it accepted these four and ``layline race`` then rejected them): the same
    line from both, led by the file's name, exit code 2."""
    rc, err, p = _validate_edited(tmp_path, capsys, edit)
    assert rc == 2 and err == [f"error: {p}: {needle}"], err
    with pytest.raises(ConfigError) as info:
        scenario.build(scenario.load(p))
    assert str(info.value) == needle


def test_validate_builds_no_targets_crew_or_race(capsys, monkeypatch):
    """validate stays cheap: no target table (a VPP solve for a yacht without shipped rows), no crew, no
    race kernel."""
    def boom(*args, **kw):
        raise AssertionError("validate built the race")

    import layline.race

    for name in ("yacht_targets", "build_helm", "build_nav"):
        monkeypatch.setattr(scenario, name, boom)
    monkeypatch.setattr(layline.race, "run", boom)
    assert main(["validate", str(DATA / "small_race.toml")]) == 0
    assert "valid scenario 'small-race' with 2 boats" in capsys.readouterr().out


def test_results_round_trip_and_foreign_files(small_race, tmp_path, capsys):
    race, out, ds = small_race
    p = results.save(ds, tmp_path / "r.nc")
    back = results.load(p)
    assert back["x"].equals(ds["x"]) and list(back["event_kind"].values) == list(ds["event_kind"].values)
    assert back.attrs["scenario"] == ds.attrs["scenario"]
    table = results.summary_table(back)
    assert list(table["position"]) == [1, 2]
    (tmp_path / "junk.nc").write_bytes(b"not a netcdf file")
    with pytest.raises(Exception, match="not a readable NetCDF"):
        results.load(tmp_path / "junk.nc")


def test_race_cli_writes_results_and_prints_the_table(tmp_path, capsys):
    rc = main(["race", str(DATA / "small_race.toml"), "-o", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0 and (tmp_path / "results.nc").is_file()
    assert "finished" in out and "A" in out and "B" in out


def test_default_race_table_is_whole_when_printed_to_a_pipe(tmp_path, capsys, monkeypatch):
    """The default race's table (six boats, four legs: about 105 columns) written to a pipe or a log
    is not cut to rich's 80 columns (it was: "31:…" for every finish time)."""
    monkeypatch.delenv("COLUMNS", raising=False)
    assert main(["race", "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "…" not in out
    assert len(re.findall(r"\b\d+:\d\d\.\d\b", out)) == 6 * 5  # finish and four legs per boat
