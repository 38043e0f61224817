"""The replay data, its size and the page writer (layline.viz.replay).

The attitude convention the page mirrors (three.js is Y-up, a course point (x, y, z) is drawn at
(x, z, -y), heading a rotation about +Y by -heading, heel a roll about the boat's own fore-aft axis)
is tested with the other frames in test_frames.py.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from helpers.synthetic_race import synthetic_race
from layline.errors import ConfigError, LaylineError
from layline.viz import replay
from layline.viz.replay import (
    replay_data_from_arrays,
    validate_replay_data,
    write_html,
)

# --- the data ----------------------------------------------------------------------------------


def test_data_has_the_schema_and_is_json():
    data = synthetic_race(n_boats=2, duration_s=60)
    text = json.dumps(data, allow_nan=False)
    back = json.loads(text)
    assert set(back) == {"meta", "course", "wind", "boats", "events"}
    b = back["boats"][0]
    for k in (
        "name",
        "color",
        "t",
        "x",
        "y",
        "heading_deg",
        "heel_deg",
        "rudder_deg",
        "sheet_deg",
        "bsp_kn",
        "vmg_kn",
        "twa_deg",
        "awa_deg",
        "dtm_m",
        "rank",
    ):
        assert k in b, k
    assert all(len(b[k]) == len(b["t"]) for k in b if isinstance(b[k], list))
    assert back["course"]["marks"][0] == {
        "name": "W",
        "x": 0.0,
        "y": 1500.0,
        "side": "port",
        "laylines": "upwind",
    }
    assert {e["kind"] for e in back["events"]} >= {"rounding"}
    assert re.fullmatch(r"#[0-9a-f]{6}", b["color"])
    assert all(0 <= h < 360 for h in b["heading_deg"])
    assert all(isinstance(r, int) for r in b["rank"])


def test_samples_are_thinned_to_the_rate_asked_for_and_keep_the_last():
    t = np.arange(0.0, 100.01, 0.1)
    z = np.zeros((1, t.size))
    data = replay_data_from_arrays(t, z, z, z, z, max_rate_hz=2.0)
    ts = data["boats"][0]["t"]
    assert ts[:3] == [0.0, 0.5, 1.0] and ts[-1] == 100.0
    assert data["meta"]["dt_s"] == 0.5
    assert len(replay_data_from_arrays(t, z, z, z, z, max_rate_hz=None)["boats"][0]["t"]) == t.size


def test_samples_without_a_position_are_left_out_and_optional_gaps_become_null():
    t = np.arange(5.0)
    x = np.array([[0.0, 1.0, np.nan, 3.0, 4.0]])
    bsp = np.array([[1.0, np.nan, 2.0, 2.0, 2.0]])
    data = replay_data_from_arrays(t, x, x * 0, x * 0, x * 0, bsp_kn=bsp, max_rate_hz=None)
    b = data["boats"][0]
    assert b["t"] == [0.0, 1.0, 3.0, 4.0]
    assert b["bsp_kn"] == [1.0, None, 2.0, 2.0]


@pytest.mark.parametrize(
    "change,field",
    [
        (lambda d: d["boats"][0].pop("heel_deg"), "heel_deg"),
        (lambda d: d["boats"][0]["x"].pop(), "x"),
        (lambda d: d["boats"][0]["t"].reverse(), "t"),
        (lambda d: d["course"]["marks"][0].update(side="left"), "side"),
        (lambda d: d["events"].append({"t": 1.0, "boat": "nobody", "kind": "tack"}), "boat"),
        (lambda d: d["boats"][1].update(name="boat 1"), "name"),
        (lambda d: d["boats"][0]["heading_deg"].__setitem__(3, None), "heading_deg[3]"),
        (lambda d: d["boats"][0]["bsp_kn"].__setitem__(2, "fast"), "bsp_kn[2]"),
        (lambda d: d.pop("wind"), "wind"),
        (lambda d: d.update(boats=[]), "boats"),
        (lambda d: d["course"].update(marks=[["W", 0, 0]]), "course.marks"),
        (lambda d: d["course"]["lines"][0].update(kind="gun"), "kind"),
        (lambda d: d["course"]["marks"][0].update(laylines="beat"), "laylines"),
        (lambda d: d["meta"].pop("tack_angle_deg"), "meta.tack_angle_deg"),
        (lambda d: d["meta"].update(gybe_angle_deg=200), "meta.gybe_angle_deg"),
    ],
)
def test_bad_data_is_a_config_error_naming_the_field(change, field):
    data = synthetic_race(n_boats=2, duration_s=30)
    change(data)
    with pytest.raises(ConfigError, match=re.escape(field)):
        validate_replay_data(data)


def test_bad_arrays_are_rejected_at_the_boundary():
    t = np.arange(3.0)
    z = np.zeros((2, 3))
    with pytest.raises(ConfigError, match=r"heading_deg\.shape"):
        replay_data_from_arrays(t, z, z, np.zeros((2, 4)), z)
    with pytest.raises(ConfigError, match="names"):
        replay_data_from_arrays(t, z, z, z, z, names=["a"])
    with pytest.raises(ConfigError, match="strictly increasing"):
        replay_data_from_arrays(t[::-1], z, z, z, z)


def test_six_boats_thirty_minutes_fit_in_five_megabytes(tmp_path):
    # recorded at 10 Hz, written at 2 Hz
    data = synthetic_race(n_boats=6, duration_s=1800.0, rate_hz=10.0, max_rate_hz=2.0)
    assert len(data["boats"][0]["t"]) == 3601
    assert len(json.dumps(data, separators=(",", ":"))) < 3.5e6
    path = write_html(data, tmp_path / "race.html")
    size = path.stat().st_size
    assert size <= 5_000_000, f"{size / 1e6:.2f} MB"


def test_page_is_self_contained_and_carries_the_data(tmp_path):
    data = synthetic_race(n_boats=2, duration_s=60, meta={"title": "A </script> <b>race</b>"})
    page = write_html(data, tmp_path / "race.html").read_text(encoding="utf-8")
    block = re.search(r'<script id="race-data" type="application/json">(.*?)</script>', page, re.S)
    assert block is not None
    assert json.loads(block.group(1)) == json.loads(json.dumps(data))
    assert page.count("</script>") == 2  # the data block and the bundle, nothing escapes
    assert "A &lt;/script&gt; &lt;b&gt;race&lt;/b&gt;" in page  # the title is escaped
    assert not re.search(r"""<(script|link|img)[^>]+(src|href)=["']?(https?:)?//""", page)
    assert "default-src 'none'" in page  # the page may not fetch anything
    assert "MIT" in page


def test_missing_bundle_is_a_layline_error_naming_the_build(monkeypatch, tmp_path):
    monkeypatch.setattr(replay, "BUNDLE_NAME", "no-such.bundle.js")
    data = synthetic_race(n_boats=1, duration_s=10)
    with pytest.raises(LaylineError, match=r"npm --prefix web ci && npm --prefix web run build") as err:
        write_html(data, tmp_path / "race.html")
    assert "make install" in str(err.value)
    assert not (tmp_path / "race.html").exists()


def test_a_heading_that_rounds_to_360_is_written_as_0():
    """Found by the default race's replay: 359.97° rounded to one decimal is 360.0, outside [0, 360)."""
    t = np.arange(4.0)
    d = replay_data_from_arrays(t, np.zeros(4), np.zeros(4), np.array([359.97, 359.94, -0.02, 720.04]),
                                np.zeros(4), max_rate_hz=None)
    assert d["boats"][0]["heading_deg"] == [0.0, 359.9, 0.0, 0.0]
