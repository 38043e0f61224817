"""The default race through every product: plots of each kind, the replay page, its size (issue 6)."""

import json
import re
import warnings

import pytest

from layline import results, scenario
from layline.viz.figure import save
from layline.viz.race import fleet_plot, history_plot, track_plot
from layline.viz.replay import replay_data_from_dataset, write_replay


@pytest.fixture(scope="module")
def default_ds():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        race = scenario.build(scenario.default())
        return results.to_dataset(race.run(), race)


@pytest.mark.slow
def test_every_plot_kind_renders_for_the_default_race(default_ds, tmp_path):
    ds = default_ds
    n = ds.sizes["boat"]
    fig = track_plot(ds)
    tracks = [ln for ax in fig.axes for ln in ax.get_lines() if str(ln.get_gid()).startswith("track:")]
    assert len(tracks) == n
    ax = fig.axes[0]
    assert "[m]" in ax.get_xlabel() or "[nm]" in ax.get_xlabel()
    hist = history_plot(ds, boat=str(ds["boat"].values[0]))
    assert len([a for a in hist.axes if a.get_ylabel()]) >= 8
    assert all("[" in a.get_ylabel() for a in hist.axes if a.get_ylabel())
    fleet = fleet_plot(ds)
    assert all(len(a.get_lines()) >= n for a in fleet.axes if a.get_lines())
    for name, f in (("track", fig), ("history", hist), ("fleet", fleet)):
        p = save(f, tmp_path / f"{name}.png")
        assert p.stat().st_size > 20_000


@pytest.mark.slow
def test_default_race_replay_fits_in_five_megabytes(default_ds, tmp_path):
    """Issue 6: a six-boat, 30-minute race fits in <= 5 MB (the default race lasts about 36 minutes)."""
    page = write_replay(default_ds, tmp_path / "race.html")
    assert page.stat().st_size <= 5_000_000
    data = replay_data_from_dataset(default_ds)
    assert len(data["boats"]) == 6
    html = page.read_text()
    blob = re.search(r'<script id="race-data" type="application/json">(.*?)</script>', html, re.S)
    assert blob and json.loads(blob.group(1).replace("<\\/", "</"))["boats"][0]["name"] == data["boats"][0]["name"]
