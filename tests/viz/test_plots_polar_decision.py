"""What the polar diagram, payoff heat map and criteria bars draw (artists, labels, marks), not
their pixels; and that figures are written headless without touching pyplot's registry."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from layline.decision import PayoffMatrix, decide_all
from layline.errors import ConfigError
from layline.viz.decision import criteria_bars, payoff_heatmap
from layline.viz.figure import save
from layline.viz.polar import best_vmg_angles, polar_diagram

DATA = Path(__file__).parents[1] / "data"

# A synthetic polar with a known optimum: bsp(twa) = s * (5 + 2 sin twa). Up- and downwind,
# d/dtwa [bsp cos twa] = 0 gives 4 sin^2 + 5 sin - 2 = 0, sin = (sqrt(57) - 5) / 8, so the best
# VMG angles are asin(0.31873) = 18.585 deg and 180 - 18.585 deg for every scale s.
TWA = np.arange(0.0, 181.0, 1.0)
TWS = np.array([6.0, 10.0, 16.0])
SCALE = np.array([0.8, 1.0, 1.2])
BSP = (5.0 + 2.0 * np.sin(np.deg2rad(TWA)))[:, None] * SCALE[None, :]
BEST_UP = math.degrees(math.asin((math.sqrt(57.0) - 5.0) / 8.0))


def lines(ax, gid):
    return [ln for ln in ax.get_lines() if ln.get_gid() == gid]


def marks(ax, gid):
    found = [c for c in ax.collections if c.get_gid() == gid]
    assert len(found) == 1, gid
    return found[0].get_offsets()


# --- polar diagram ------------------------------------------------------------------------------


def test_polar_has_one_curve_per_tws_with_wind_at_the_top_clockwise():
    fig = polar_diagram(TWS, TWA, BSP)
    assert isinstance(fig, Figure)
    (ax,) = fig.axes
    assert ax.name == "polar"
    assert len(ax.get_lines()) == len(TWS)  # one curve per TWS and nothing else drawn as a line
    assert [ln.get_label() for ln in lines(ax, "bsp")] == ["TWS 6 kn", "TWS 10 kn", "TWS 16 kn"]
    assert ax.get_theta_offset() == pytest.approx(math.pi / 2)  # 0 deg at the top
    assert ax.get_theta_direction() == -1  # clockwise
    assert ax.get_thetamin() == pytest.approx(0.0)  # matplotlib reports these in degrees
    assert ax.get_thetamax() == pytest.approx(180.0)
    assert "[kn]" in ax.get_ylabel() and "speed" in ax.get_ylabel()
    assert "TWA" in ax.get_xlabel() and "[°]" in ax.get_xlabel()
    # the curves are the table, in radians of TWA and knots
    th, r = lines(ax, "bsp")[2].get_data()
    np.testing.assert_allclose(th, np.deg2rad(TWA))
    np.testing.assert_allclose(r, BSP[:, 2])
    assert {t.get_text() for t in ax.get_legend().get_texts()} >= {"TWS 6 kn", "best VMG upwind (beat)"}


def test_polar_marks_the_best_vmg_angles_found_on_the_curves():
    (ax,) = polar_diagram(TWS, TWA, BSP).axes
    beat, run = marks(ax, "beat"), marks(ax, "run")
    assert beat.shape == (len(TWS), 2) and run.shape == (len(TWS), 2)
    np.testing.assert_allclose(np.degrees(beat[:, 0]), BEST_UP, atol=0.3)
    np.testing.assert_allclose(np.degrees(run[:, 0]), 180.0 - BEST_UP, atol=0.3)
    expected_bsp = (5.0 + 2.0 * math.sin(math.radians(BEST_UP))) * SCALE
    np.testing.assert_allclose(beat[:, 1], expected_bsp, rtol=1e-3)
    np.testing.assert_allclose(run[:, 1], expected_bsp, rtol=1e-3)


def test_polar_marks_given_targets_where_given():
    beat = ([42.0, 40.0, 38.0], [5.5, 6.4, 7.0])
    run = ([150.0, float("nan"), 170.0], [6.0, 0.0, 8.0])  # NaN: no run target at 10 kn
    (ax,) = polar_diagram(TWS, TWA, BSP, beat=beat, run=run).axes
    b = marks(ax, "beat")
    np.testing.assert_allclose(np.degrees(b[:, 0]), beat[0])
    np.testing.assert_allclose(b[:, 1], beat[1])
    r = marks(ax, "run")
    np.testing.assert_allclose(np.degrees(r[:, 0]), [150.0, 170.0])


def test_polar_vmg_curves_are_extra_dashed_lines():
    (ax,) = polar_diagram(TWS, TWA, BSP, vmg=True).axes
    assert len(lines(ax, "bsp")) == len(TWS) and len(lines(ax, "vmg")) == len(TWS)
    th, r = lines(ax, "vmg")[0].get_data()
    np.testing.assert_allclose(r, np.abs(BSP[:, 0] * np.cos(np.deg2rad(TWA))))
    assert all(ln.get_linestyle() == "--" for ln in lines(ax, "vmg"))


def test_polar_without_marks_or_into_a_given_axes():
    fig = Figure()
    ax = fig.add_subplot(projection="polar")
    assert polar_diagram(TWS, TWA, BSP, ax=ax, mark_best=False) is fig
    assert not [c for c in ax.collections if c.get_gid() in ("beat", "run")]
    with pytest.raises(ConfigError, match="projection='polar'"):
        polar_diagram(TWS, TWA, BSP, ax=Figure().add_subplot())


def test_polar_rejects_a_table_of_the_wrong_shape_or_angles():
    with pytest.raises(ConfigError, match=r"bsp_kn shape = \(3, 181\)"):
        polar_diagram(TWS, TWA, BSP.T)
    with pytest.raises(ConfigError, match="twa_deg"):
        polar_diagram(TWS, TWA[::-1], BSP)
    with pytest.raises(ConfigError, match="beat"):
        polar_diagram(TWS, TWA, BSP, beat=([40.0], [6.0]))


def test_best_vmg_on_a_beat_only_table():
    up, down = best_vmg_angles([30.0, 45.0, 60.0], [4.0, 6.0, 6.5])
    assert down is None
    # the piecewise-linear curve between table points: best bsp*cos(twa) on a 0.25 deg grid
    grid = np.arange(30.0, 60.01, 0.25)
    v = np.interp(grid, [30.0, 45.0, 60.0], [4.0, 6.0, 6.5]) * np.cos(np.deg2rad(grid))
    assert up[0] == pytest.approx(grid[np.argmax(v)])


# --- decisions ----------------------------------------------------------------------------------


def test_payoff_heatmap_annotates_every_cell():
    m = PayoffMatrix.from_csv(DATA / "decision_seed_table3.csv")
    fig = payoff_heatmap(m, value_label="payoff, eq. 6 [%]")
    ax = fig.axes[0]
    texts = [t for t in ax.texts if t.get_gid() == "payoff"]
    assert len(texts) == 12
    assert {t.get_text() for t in texts} >= {"62.47", "34.69", "55.80", "55.45"}
    at = {(round(t.get_position()[1]), round(t.get_position()[0])): t.get_text() for t in texts}
    assert at[(1, 0)] == "34.69"  # row A2, column S1
    assert [t.get_text() for t in ax.get_xticklabels()] == ["S1", "S2", "S3", "S4"]
    assert [t.get_text() for t in ax.get_yticklabels()] == list(m.alternatives)
    assert ax.get_xlabel() == "outcome" and ax.get_ylabel() == "alternative"
    assert fig.axes[1].get_ylabel() == "payoff, eq. 6 [%]"  # the colour bar
    np.testing.assert_array_equal(ax.images[0].get_array(), m.values)


def test_payoff_heatmap_shows_standard_errors():
    m = PayoffMatrix(("a", "b"), ("s",), np.array([[1.0], [2.0]]), stderr=np.array([[0.25], [0.5]]))
    texts = [t.get_text() for t in payoff_heatmap(m, decimals=1).axes[0].texts]
    assert texts == ["1.0\n± 0.2", "2.0\n± 0.5"]


def test_criteria_bars_one_panel_per_criterion_with_the_winner_hatched():
    m = PayoffMatrix.from_csv(DATA / "decision_seed_table4.csv")
    rep = decide_all(m, [0.05, 0.12, 0.15, 0.68])
    for source in (rep, json.loads(json.dumps(rep.to_dict()))):  # the result or its JSON
        fig = criteria_bars(source)
        panels = [ax for ax in fig.axes if ax.get_visible()]
        assert len(panels) == len(rep.results)
        assert [ax.get_title() for ax in panels] == [r.title for r in rep.results.values()]
        ev = panels[0]
        assert [t.get_text() for t in ev.get_yticklabels()] == ["A1-tack", "A2-do not tack", "A3-delay tack"]
        bars = ev.patches
        assert len(bars) == 3
        assert bars[0].get_hatch() == "//" and not bars[1].get_hatch()
        assert [b.get_width() for b in bars] == pytest.approx([77.3812, 73.4585, 73.0817])
        assert ev.get_xlabel() == "expected payoff"
        assert any("(#1)" in t.get_text() for t in ev.texts)
        # an alternative keeps its colour in every panel
        colours = {}
        for ax in panels:
            for label, bar in zip(ax.get_yticklabels(), ax.patches, strict=True):
                colours.setdefault(label.get_text(), set()).add(bar.get_facecolor())
        assert all(len(c) == 1 for c in colours.values())


def test_criteria_bars_subset_and_bad_input():
    rep = decide_all(PayoffMatrix.from_csv(DATA / "decision_seed_table3.csv"))
    fig = criteria_bars(rep, criteria=["maximin", "minimax_regret"])
    titles = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    assert titles == ["MaxiMin (eq. 2)", "Minimax regret (Savage)"]
    with pytest.raises(ConfigError, match="expected_value"):
        criteria_bars(rep, criteria=["expected_value"])  # skipped: no probabilities
    with pytest.raises(ConfigError, match="decide_all"):
        criteria_bars({"not": "a result"})


# --- files --------------------------------------------------------------------------------------


def test_save_creates_directories_and_leaves_pyplot_alone(tmp_path):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    fig = polar_diagram(TWS, TWA, BSP)
    path = save(fig, tmp_path / "a" / "b" / "polar.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert save(fig, tmp_path / "polar.svg").read_text().lstrip().startswith("<?xml")
    assert plt.get_fignums() == before  # figures are not registered with pyplot (no leaks, no GUI)
    with pytest.raises(ConfigError, match="figure file"):
        save(fig, tmp_path / "polar.docx")
