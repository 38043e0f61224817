"""The race plots (layline.viz.race: track_plot, history_plot, fleet_plot) and the animation's frame
clock (layline.viz.animate.frame_times), drawn from a real results dataset.

What is checked is what is drawn, read back from the matplotlib artists (their gid, data, labels),
never pixels: axes labelled with units, one line per boat with a legend naming it, the marks where
the course puts them, the laylines at the angles the boats sailed and at the wind of the time
asked for, the number of panels, and data equal to the dataset (SI converted to knots, degrees,
kN). The race is sailed once per session (``small_race`` of tests/conftest.py); the
case-study-like single beat (``single_beat_ds`` of tests/viz/conftest.py) is about 1 s more.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from layline.errors import ConfigError
from layline.units import KNOT
from layline.viz.animate import frame_times
from layline.viz.figure import save
from layline.viz.race import fleet_plot, history_plot, track_plot
from layline.viz.readout import manoeuvre_angles, wind_series


@pytest.fixture(scope="session")
def ds(small_race):
    return small_race.ds


@pytest.fixture(scope="session")
def beat(single_beat_ds):
    return single_beat_ds


def _units(label: str) -> bool:
    return "[" in label and "]" in label


def _by_gid(ax, prefix):
    return [a for a in ax.get_children() if (a.get_gid() or "").startswith(prefix)]


def _main(fig: Figure):
    return next(ax for ax in fig.axes if ax.get_xlabel().startswith("x, east"))


def _axes(fig, gid):
    found = [ax for ax in fig.axes if ax.get_gid() == gid]
    assert len(found) == 1, f"{gid}: {len(found)} axes"
    return found[0]


def _bearing(line):
    x, y = line.get_data()
    return math.degrees(math.atan2(x[1] - x[0], y[1] - y[0])) % 360.0


def _angle_diff(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def test_track_plot_draws_course_tracks_laylines_and_wind(ds):
    fig = track_plot(ds)
    assert isinstance(fig, Figure)
    ax = _main(fig)
    assert _units(ax.get_xlabel()) and _units(ax.get_ylabel())
    # one line per boat, in the boat's colour, with the whole track; the legend names the boats
    names = [str(n) for n in ds["boat"].values]
    tracks = _by_gid(ax, "track:")
    assert sorted(t.get_gid() for t in tracks) == sorted(f"track:{n}" for n in names)
    for line in tracks:
        b = names.index(line.get_gid()[6:])
        assert line.get_color() == str(ds["color"].values[b])
        x, _ = line.get_data()
        assert np.sum(np.isfinite(x)) == np.isfinite(ds["x"].values[0, b]).sum()
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert set(names) <= set(legend)
    assert {"tack", "gybe", "rounding", "finish"} <= set(legend)
    # the windward mark and its rounding side, the start/finish line
    (mark,) = _by_gid(ax, "mark:")
    assert mark.get_gid() == "mark:windward 1"
    assert list(mark.get_offsets()[0]) == pytest.approx([0.0, 0.3 * 1852.0], abs=0.1)
    assert len(_by_gid(ax, "rounding-side:port")) == 1
    (start,) = _by_gid(ax, "line:start")
    assert sorted(start.get_xdata()) == pytest.approx([-92.6, 92.6], abs=0.1)
    # tack markers: one per logged tack
    (tacks,) = _by_gid(ax, "events:tack")
    assert len(tacks.get_offsets()) == int((ds["event_kind"].values == "tack").sum())
    # the wind dial and the TWD strip, with units
    (dial,) = [a for a in ax.child_axes if a.get_gid() == "wind"]
    (arrow,) = _by_gid(dial, "wind-arrow")
    wt, twd, _ = wind_series(ds)
    blows_to = math.degrees(math.atan2(float(arrow.U[0]), float(arrow.V[0])))
    assert _angle_diff(blows_to, math.degrees(twd[-1]) + 180.0) < 0.01  # the wind at the end of the race
    strip = _axes(fig, "shift")
    assert _units(strip.get_xlabel()) and _units(strip.get_ylabel())


def test_laylines_at_the_wind_of_the_time_asked_for(ds):
    wt, twd, _ = wind_series(ds)
    tack, _ = manoeuvre_angles(ds)
    for t in (120.0, 300.0):
        fig = track_plot(ds, t=t)
        ax = _main(fig)
        lay = {ln.get_gid(): ln for ln in _by_gid(ax, "layline:")}
        assert set(lay) == {"layline:windward 1:starboard", "layline:windward 1:port"}
        w = math.degrees(float(np.interp(t, wt, np.unwrap(twd))))
        # starboard tack heads TWD - tack/2 and comes up the line from TWD + 180 - tack/2
        assert _angle_diff(_bearing(lay["layline:windward 1:starboard"]), w + 180 - tack / 2) < 0.01
        assert _angle_diff(_bearing(lay["layline:windward 1:port"]), w + 180 + tack / 2) < 0.01
        for ln in lay.values():
            assert (ln.get_xdata()[0], ln.get_ydata()[0]) == pytest.approx((0.0, 555.6), abs=0.1)
        # the tracks stop at t, the events too
        n = int(np.sum(ds["time"].values <= t + 1e-9))
        assert all(len(tr.get_xdata()) == n for tr in _by_gid(ax, "track:"))
        (now,) = [a for a in _axes(fig, "shift").get_lines() if a.get_gid() == "now"]
        assert now.get_xdata()[0] == pytest.approx(t / 60.0)


def test_track_plot_of_some_boats_and_bad_arguments(ds):
    ax = _main(track_plot(ds, boats=["B"]))
    assert [t.get_gid() for t in _by_gid(ax, "track:")] == ["track:B"]
    assert [t.get_text() for t in ax.get_legend().get_texts()][0] == "B"
    assert len(_by_gid(_main(track_plot(ds, boats=1)), "track:")) == 1
    with pytest.raises(ConfigError, match="boat = 'Z'"):
        track_plot(ds, boats="Z")
    with pytest.raises(ConfigError, match="t = 5000"):
        track_plot(ds, t=5000.0)
    with pytest.raises(ConfigError, match="run = 2"):
        track_plot(ds, run=2)


def test_history_plot_has_one_panel_per_quantity_with_units(ds):
    fig = history_plot(ds, boat="B")
    gids = [ax.get_gid() for ax in fig.axes]
    assert gids == [
        "speed",
        "vmg",
        "heel",
        "leeway",
        "rudder",
        "sheet",
        "wind_angles",
        "surge_force",
        "side_force",
    ]
    for ax in fig.axes:
        assert _units(ax.get_ylabel()), ax.get_ylabel()
    assert _units(fig.axes[-1].get_xlabel())
    assert "B" in fig.get_suptitle()
    # the data are the dataset's, in knots, degrees and kN, over the time the boat sails
    b = 1
    ok = np.isfinite(ds["x"].values[0, b])
    (speed,) = _axes(fig, "speed").get_lines()[:1]
    assert np.nanmax(np.abs(speed.get_ydata() - ds["boat_speed"].values[0, b][ok] / KNOT)) < 1e-9
    assert speed.get_xdata() == pytest.approx(ds["time"].values[ok] / 60.0)
    heel = _axes(fig, "heel").get_lines()[0]
    assert np.nanmax(np.abs(heel.get_ydata() - np.degrees(ds["heel"].values[0, b][ok]))) < 1e-9
    names = [ln.get_label() for ln in _axes(fig, "wind_angles").get_lines() if ln.get_gid()]
    assert names == ["AWA", "TWA"]
    forces = [ln for ln in _axes(fig, "surge_force").get_lines() if ln.get_gid()]
    assert [ln.get_label() for ln in forces] == ["hull", "keel", "rudder", "sails", "windage"]
    sails = forces[3].get_ydata()
    assert np.nanmax(np.abs(sails - ds["X_sails"].values[0, b][ok] / 1000.0)) < 1e-9
    assert np.nanmedian(sails) > 0.5  # the sails drive the boat (kN, not N)
    # default: the first boat
    assert "A" in history_plot(ds).get_suptitle()


def test_fleet_plot_ranks_and_gaps(ds):
    fig = fleet_plot(ds)
    assert [ax.get_gid() for ax in fig.axes] == ["rank", "behind"]
    for ax in fig.axes:
        assert _units(ax.get_ylabel())
    assert _units(fig.axes[-1].get_xlabel())
    names = [str(n) for n in ds["boat"].values]
    rank = {ln.get_gid(): ln for ln in fig.axes[0].get_lines() if ln.get_gid()}
    assert set(rank) == {f"rank:{n}" for n in names}
    assert set(names) <= {t.get_text() for t in fig.axes[0].get_legend().get_texts()}
    # at the end the order is the finishing order
    order = np.argsort(ds["finish_time"].values[0])
    assert [rank[f"rank:{names[b]}"].get_ydata()[-1] for b in order] == [1.0, 2.0]
    behind = [ln for ln in fig.axes[1].get_lines() if ln.get_gid()]
    assert len(behind) == 2
    assert all(np.nanmin(ln.get_ydata()) >= 0.0 for ln in behind)
    assert fig.axes[0].get_ylim()[0] > fig.axes[0].get_ylim()[1]  # 1 (leading) at the top


def test_every_plot_kind_saves_for_both_races(ds, beat, tmp_path):
    for name, data in (("small", ds), ("beat", beat)):
        for kind, fig in (
            ("track", track_plot(data)),
            ("history", history_plot(data)),
            ("fleet", fleet_plot(data)),
        ):
            path = save(fig, tmp_path / f"{name}-{kind}.png")
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
            assert path.stat().st_size > 20_000, (name, kind)


def test_single_beat_track_plot(beat):
    ax = _main(track_plot(beat))
    assert [m.get_gid() for m in _by_gid(ax, "mark:")] == ["mark:windward"]
    assert len(_by_gid(ax, "layline:windward:")) == 2
    assert len(_by_gid(ax, "track:")) == 2
    assert len(_by_gid(ax, "line:start")) == 1 and not _by_gid(ax, "line:finish")


def test_frame_times_of_the_animation():
    assert frame_times(0.0, 100.0, fps=2.0, speed=25.0).tolist() == [
        0.0,
        12.5,
        25.0,
        37.5,
        50.0,
        62.5,
        75.0,
        87.5,
        100.0,
    ]
    assert frame_times(0.0, 101.0, fps=1.0, speed=50.0).tolist() == [0.0, 50.0, 100.0, 101.0]
    with pytest.raises(ConfigError, match="fps"):
        frame_times(0.0, 10.0, fps=0.0, speed=1.0)
    with pytest.raises(ConfigError, match="frames"):
        frame_times(0.0, 1e6, fps=30.0, speed=1.0)
