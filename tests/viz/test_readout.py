"""The race readout's one colour rule (layline.viz.readout.boat_colors), read alike by the plots and the replay.

The rule: a boat keeps its recorded colour when it is #rrggbb and no boat before it has it; any other
boat gets the first default colour nobody uses. Before issue 15 the plots used any colour starting
with "#" and the replay dropped every recorded colour when one was off, so a 13-boat fleet (the
scenario's 12 colours cycle) had different colours on the track plot and on the page.
"""

import numpy as np
import pytest
import xarray as xr

from layline.viz.race import track_plot
from layline.viz.readout import boat_colors, default_colors
from layline.viz.replay import replay_data_from_dataset


def fleet(colors, n_time=5):
    n = len(colors)
    t = np.arange(n_time, dtype=float)
    track = np.broadcast_to(np.arange(n, dtype=float)[None, :, None] * 10.0 + t, (1, n, n_time))
    zero = np.zeros((1, n, n_time))
    names = [f"B{k}" for k in range(n)]
    return xr.Dataset(
        {v: (("run", "boat", "time"), a) for v, a in (("x", track), ("y", track), ("heading", zero), ("heel", zero))}
        | {"color": (("boat",), np.array(colors, dtype=object))},
        coords={"run": [0], "boat": names, "time": t},
    )


def test_recorded_colours_are_kept_when_they_are_hex_and_distinct():
    assert boat_colors(fleet(["#E6194B", "#3cb44b"])) == ["#e6194b", "#3cb44b"]


def test_repeated_named_or_missing_colours_get_unused_defaults():
    defaults = default_colors(8)
    got = boat_colors(fleet(["#e6194b", "red", defaults[0], "#e6194b"]))
    assert got[0] == "#e6194b" and got[2] == defaults[0]  # kept
    assert got[1] == defaults[1] and got[3] == defaults[2]  # the first defaults nobody uses
    assert len(set(got)) == 4
    no_var = fleet(["#000000", "#111111"]).drop_vars("color")
    assert boat_colors(no_var) == default_colors(2)


@pytest.mark.parametrize("colors", [["#e6194b", "#3cb44b", "#e6194b"], ["#e6194b", "navy", "#4363d8"]])
def test_the_track_plot_and_the_replay_show_the_same_colours(colors):
    ds = fleet(colors)
    want = boat_colors(ds)
    page = [b["color"] for b in replay_data_from_dataset(ds)["boats"]]
    ax = track_plot(ds).axes[0]
    tracks = [line for line in ax.get_lines() if (line.get_gid() or "").startswith("track:")]
    drawn = {line.get_gid()[6:]: line.get_color() for line in tracks}
    assert page == want
    assert [drawn[f"B{k}"] for k in range(len(colors))] == want
