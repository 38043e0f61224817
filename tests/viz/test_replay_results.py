"""The replay of a real race: the results dataset of tests/data/small_race.toml mapped into the
replay schema (layline.viz.replay) and written as a page.

Sources of the expected values: the dataset itself (layline.results, SI units and radians, the
conventions of DESIGN §4 and race.TRACK_VARS) and the replay schema of layline.viz.replay
(degrees, knots, sheet_deg the size of the angle, rudder + turning to starboard). Every check
compares the page's JSON with the dataset at the sampled times, not with the code that made it.

The race is sailed ONCE per test session (the ``small_race`` fixture of tests/conftest.py, also used
by tests/viz/test_plots_race.py, tests/test_cli_viz.py and tests/viz/test_replay_browser.py); the
single beat is ``single_beat_ds`` of tests/viz/conftest.py.
"""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from layline.errors import ConfigError
from layline.units import KNOT
from layline.viz.readout import course_features, fleet_progress, manoeuvre_angles, race_events, wind_series
from layline.viz.replay import replay_data_from_dataset, validate_replay_data, write_replay
from layline.viz.x3d import write_x3d


@pytest.fixture(scope="session")
def ds(small_race):
    return small_race.ds


def _angle_diff(a, b):
    return np.abs((np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0)


def _page_data(path: Path) -> dict:
    text = path.read_text(encoding="utf-8")
    m = re.search(r'<script id="race-data" type="application/json">(.*?)</script>', text, re.S)
    assert m, "no race-data block in the page"
    return json.loads(m.group(1))


def test_the_race_is_a_real_two_boat_race(ds):
    # the premises of the other tests: both boats finish, after a beat and a run
    assert list(ds["boat"].values) == ["A", "B"]
    assert list(ds["status"].values[0]) == ["finished", "finished"]
    assert set(np.unique(ds["leg_kind"].values[np.isfinite(ds["leg_kind"].values)])) >= {0.0, 2.0}


def test_page_data_equals_the_dataset_at_the_sampled_times(ds):
    data = replay_data_from_dataset(ds, rate_hz=0.5)  # records every 1 s: every 2nd sample is kept
    validate_replay_data(data)
    t = ds["time"].values
    d = ds.isel(run=0)
    for b, boat in enumerate(data["boats"]):
        name = str(ds["boat"].values[b])
        assert boat["name"] == name
        assert boat["color"] == str(ds["color"].values[b])
        bt = np.asarray(boat["t"])
        idx = np.searchsorted(t, bt)
        assert np.allclose(t[idx], bt)  # recorded samples, not interpolated ones
        # thinned to 0.5 Hz (every 2nd of the 1 s records), plus the ends of the boats' tracks;
        # samples after the boat finished (NaN, frozen) are left out; the last is at its finish
        sailing = np.flatnonzero(np.isfinite(d["x"].values[b]))
        ends = {int(np.flatnonzero(np.isfinite(d["x"].values[k]))[-1]) for k in range(d.sizes["boat"])}
        assert set(idx) >= {i for i in sailing if i % 2 == 0} | {sailing[0], sailing[-1]}
        assert set(idx) <= {i for i in sailing if i % 2 == 0} | ends | {sailing[0]}
        assert idx[-1] == sailing[-1]
        assert float(d["finish_time"].values[b]) - 1.0 <= bt[-1] <= float(d["finish_time"].values[b])

        def pick(v, b=b, idx=idx):
            return d[v].values[b][idx]

        assert np.hypot(np.asarray(boat["x"]) - pick("x"), np.asarray(boat["y"]) - pick("y")).max() < 1.0
        assert _angle_diff(boat["heading_deg"], np.degrees(pick("heading"))).max() < 1.0
        assert np.abs(np.asarray(boat["heel_deg"]) - np.degrees(pick("heel"))).max() < 1.0
        assert min(boat["heading_deg"]) >= 0.0 and max(boat["heading_deg"]) < 360.0
        # rudder: + turns the bow to starboard in both; sheet: the size of the signed angle
        assert np.abs(np.asarray(boat["rudder_deg"]) - np.degrees(pick("rudder"))).max() < 0.1
        assert min(boat["sheet_deg"]) >= 0.0
        assert np.abs(np.asarray(boat["sheet_deg"]) - np.abs(np.degrees(pick("sheet")))).max() < 0.1
        assert np.abs(np.asarray(boat["bsp_kn"]) - pick("boat_speed") / KNOT).max() < 0.01
        assert np.abs(np.asarray(boat["vmg_kn"]) - pick("vmg") / KNOT).max() < 0.01
        assert _angle_diff(boat["twa_deg"], np.degrees(pick("twa"))).max() < 0.1
        assert _angle_diff(boat["awa_deg"], np.degrees(pick("awa"))).max() < 0.1
        assert max(np.abs(boat["awa_deg"])) <= 180.0
        # signs: wind over starboard (TWA > 0) heels the boat to port (heel < 0) when sailing upwind
        twa, heel = np.asarray(boat["twa_deg"]), np.asarray(boat["heel_deg"])
        upwind = (np.abs(twa) > 25) & (np.abs(twa) < 70)
        assert np.mean(np.sign(twa[upwind]) == -np.sign(heel[upwind])) > 0.95
        assert np.abs(np.asarray(boat["dtm_m"]) - pick("mark_distance")).max() <= 0.5
        assert set(boat["rank"]) <= {1, 2}


def test_all_samples_at_a_high_rate_and_bad_arguments(ds):
    data = replay_data_from_dataset(ds, rate_hz=None)
    n_sailing = np.isfinite(ds["x"].values[0]).sum(axis=1)
    assert [len(b["t"]) for b in data["boats"]] == n_sailing.tolist()
    assert replay_data_from_dataset(ds, rate_hz=5.0)["boats"][0]["t"] == data["boats"][0]["t"]
    with pytest.raises(ConfigError, match="run = 1"):
        replay_data_from_dataset(ds, run=1)
    with pytest.raises(ConfigError, match="rate_hz"):
        replay_data_from_dataset(ds, rate_hz=0.0)
    with pytest.raises(ConfigError, match="no trajectories"):
        replay_data_from_dataset(ds.drop_dims("time"))


def test_course_marks_lines_and_laylines(ds):
    data = replay_data_from_dataset(ds)
    course = data["course"]
    # one windward mark 0.3 nm upwind of the start, left to port, with upwind laylines
    assert course["marks"] == [
        {
            "name": "windward 1",
            "x": 0.0,
            "y": pytest.approx(0.3 * 1852.0, abs=0.1),
            "side": "port",
            "laylines": "upwind",
        }
    ]
    # the finish is the start line: drawn once
    assert len(course["lines"]) == 1
    line = course["lines"][0]
    assert line["kind"] == "start" and line["name"] == "start / finish"
    assert sorted([line["x1"], line["x2"]]) == pytest.approx([-92.6, 92.6], abs=0.1)
    # tack angle from the boats' mean |TWA over the track| on the beat (after their start, no tacks)
    d = ds.isel(run=0)
    twa = np.abs(np.degrees(d["twa_track"].values))
    after = d["time"].values[None, :] >= d["passing_time"].values[:, :1]
    beat = (d["leg_kind"].values == 0) & after & (twa > 15) & (twa < 90)
    run = (d["leg_kind"].values == 2) & after & (twa > 90)
    assert data["meta"]["tack_angle_deg"] == pytest.approx(2 * twa[beat].mean(), abs=0.05)
    assert data["meta"]["gybe_angle_deg"] == pytest.approx(2 * (180 - twa[run].mean()), abs=0.05)
    assert 70.0 < data["meta"]["tack_angle_deg"] < 110.0  # an ACC close-hauled at 35-55° TWA
    assert manoeuvre_angles(ds) == pytest.approx(
        (data["meta"]["tack_angle_deg"], data["meta"]["gybe_angle_deg"]), abs=0.05
    )


def test_meta_names_the_race(ds):
    meta = replay_data_from_dataset(ds)["meta"]
    assert meta["schema"] == 1
    assert meta["start_utc"] == ds.attrs["start_utc"]
    assert meta["scenario"] == "small-race" and "small-race" in meta["title"]
    assert meta["origin_lat_deg"] == pytest.approx(50.8) and meta["origin_lon_deg"] == pytest.approx(-1.3)
    assert meta["dt_s"] == pytest.approx(1.0)  # the spacing of the kept samples
    assert meta["hull_length_m"] == pytest.approx(24.0, abs=2.0)  # an ACC (IACC V5) is about 24-25 m


def test_wind_is_the_mean_over_the_boats(ds):
    data = replay_data_from_dataset(ds)
    wind = data["wind"]
    d = ds.isel(run=0)
    t = d["time"].values
    first_finish = float(np.nanmin(d["finish_time"].values))
    for tw in (0.0, 100.0, 300.0, float(np.ceil(first_finish)) + 4.0):  # both boats, then one
        k = wind["t"].index(tw)
        i = int(np.searchsorted(t, tw))
        sailing = np.isfinite(d["x"].values[:, i])
        assert sailing.sum() == (2 if tw < first_finish else 1)
        twd = d["twd"].values[sailing, i]
        mean = math.degrees(math.atan2(np.sin(twd).mean(), np.cos(twd).mean())) % 360.0
        assert _angle_diff(wind["twd_deg"][k], mean) < 0.1
        assert wind["tws_kn"][k] == pytest.approx(d["tws"].values[sailing, i].mean() / KNOT, abs=0.01)
    # the oscillating component of small_race.toml: +-5° round 0°
    assert _angle_diff(np.asarray(wind["twd_deg"]), 0.0).max() == pytest.approx(5.0, abs=1.5)
    # after both boats finished there is no wind sample (no boat is sailing)
    assert wind["t"][-1] <= float(np.nanmax(d["finish_time"].values)) + 1.0
    wt, _, _ = wind_series(ds)
    assert wind["t"] == pytest.approx(list(wt), abs=0.005)


def test_events_come_from_the_event_log(ds):
    events = replay_data_from_dataset(ds)["events"]
    kinds = {e["kind"] for e in events}
    assert kinds <= {"start", "tack", "gybe", "layline", "rounding", "finish"}
    assert {"start", "tack", "gybe", "rounding", "finish"} <= kinds
    log = list(zip(ds["event_boat"].values, ds["event_kind"].values, ds["event_time"].values, strict=True))
    for b, name in enumerate(ds["boat"].values):
        for kind in ("tack", "gybe", "rounding", "layline"):
            ours = [e["t"] for e in events if e["boat"] == name and e["kind"] == kind]
            theirs = [round(float(tt), 2) for bb, k, tt in log if bb == b and k == kind]
            assert ours == theirs, (name, kind)
        rounding = [e for e in events if e["boat"] == name and e["kind"] == "rounding"]
        assert [e["mark"] for e in rounding] == ["windward 1"]
        (finish,) = [e for e in events if e["boat"] == name and e["kind"] == "finish"]
        assert finish["t"] == pytest.approx(float(ds["finish_time"].values[0, b]), abs=0.01)
        assert finish["mark"] == "finish"
    assert [e["t"] for e in events] == sorted(e["t"] for e in events)
    # positions of the events (for the plots) lie on the boat's track
    for e in race_events(ds)[:6]:
        b = e["boat_index"]
        i = int(np.argmin(np.abs(ds["time"].values - e["t"])))
        assert math.hypot(e["x"] - ds["x"].values[0, b, i], e["y"] - ds["y"].values[0, b, i]) < 10.0


def test_rank_follows_the_race(ds):
    data = replay_data_from_dataset(ds)
    d = ds.isel(run=0)
    names = list(d["boat"].values)
    rounded = d["passing_time"].values[:, 1]
    first, second = np.argsort(rounded)
    # between the two roundings the boat that rounded first leads
    tmid = float(rounded.mean())
    for b, boat in enumerate(data["boats"]):
        k = int(np.searchsorted(boat["t"], tmid))
        assert boat["rank"][k] == (1 if b == first else 2), names[b]
    # at the end the order is the finishing order
    order = np.argsort(d["finish_time"].values)
    prog = fleet_progress(ds)
    assert prog.rank[order, -1].tolist() == [1.0, 2.0]
    assert [data["boats"][b]["rank"][-1] for b in order] == [1, 2]
    # the distance behind the leader is zero for the leader and never negative
    assert np.nanmin(prog.behind_m) >= 0.0
    leader = prog.rank == 1
    # rank by the next waypoint, gap along the course: they agree but for overstanding round a mark
    assert np.nanmax(np.where(leader, prog.behind_m, 0.0)) < 100.0
    assert second != first


def test_write_replay_holds_the_data_and_the_x3d_scene(ds, tmp_path):
    page = write_replay(ds, tmp_path / "web" / "race.html")
    assert page == tmp_path / "web" / "race.html"  # folders are made
    assert _page_data(page) == json.loads(json.dumps(replay_data_from_dataset(ds)))
    assert page.stat().st_size < 5e6
    assert not list((tmp_path / "web").glob(".*"))  # written through a temporary file, renamed
    write_x3d(replay_data_from_dataset(ds), tmp_path / "x3d" / "race.x3d")
    root = ET.parse(tmp_path / "x3d" / "race.x3d").getroot()
    assert root.tag == "X3D"
    assert len([n for n in root.iter("PositionInterpolator")]) == 2  # one per boat


def test_write_replay_from_a_results_file(ds, tmp_path):
    from layline.results import save

    nc = save(ds, tmp_path / "results.nc")
    page = write_replay(nc, tmp_path / "race.html")
    data = _page_data(page)
    direct = replay_data_from_dataset(ds)
    assert [b["x"] for b in data["boats"]] == [b["x"] for b in direct["boats"]]
    with pytest.raises(ConfigError, match="no such file"):
        write_replay(tmp_path / "missing.nc", tmp_path / "x.html")


def test_single_beat_like_the_case_study(single_beat_ds):
    ds = single_beat_ds
    data = replay_data_from_dataset(ds)
    assert [m["name"] for m in data["course"]["marks"]] == ["windward"]
    assert data["course"]["marks"][0]["laylines"] == "upwind"
    assert [ln["kind"] for ln in data["course"]["lines"]] == ["start"]
    assert "tack_angle_deg" in data["meta"] and "gybe_angle_deg" not in data["meta"]  # nobody ran
    feats = course_features(ds)
    assert feats.marks[0].y == pytest.approx(0.2 * 1852.0, abs=0.1)
    # a boat that is still sailing at the end keeps every sample to the end
    status = list(ds["status"].values[0])
    for b, boat in enumerate(data["boats"]):
        if status[b] != "finished":
            assert boat["t"][-1] == pytest.approx(float(ds["time"].values[-1]))
