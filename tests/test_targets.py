"""The crew's target tables (layline.targets): shipped tables current and equal to the VPP, interpolation."""

import json
import math
import tomllib

import numpy as np
import pytest

from layline import scenario, targets
from layline.units import DEG
from layline.vpp import best_equilibrium
from layline.yacht.params import builtin_names, load_yacht, yacht_from_dict

YACHTS = {name: load_yacht(name) for name in builtin_names()}


@pytest.mark.parametrize("name", sorted(YACHTS))
def test_shipped_table_is_current(name):
    """A built-in race needs no VPP only while its shipped table matches the physics: after a change to
    the force models, the VPP or a built-in yacht, run ``python tools/write_targets.py``."""
    d = json.loads(targets.shipped_path(name).read_text())
    assert d["digest"] == targets.yacht_digest(YACHTS[name]), "stale: run python tools/write_targets.py"
    tws = [r["tws"] for r in d["rows"]]
    assert tws == pytest.approx(list(targets.SHIPPED_TWS))


@pytest.mark.parametrize("name,tws", [("acc-v5", 6.0), ("yd41", 4.5)])
def test_shipped_rows_equal_a_fresh_solve(name, tws):
    y = YACHTS[name]
    table = targets.table_for(y, name)
    k = int(round(tws / targets.TWS_STEP))
    assert k in table.rows  # loaded from the package, not solved
    fresh = targets.solve_row(y, table.model, tws)
    for key, v in fresh.to_json().items():
        np.testing.assert_allclose(np.array(table.rows[k].to_json()[key], dtype=float), np.array(v, dtype=float),
                                   rtol=1e-12, atol=1e-12, equal_nan=True, err_msg=key)


def test_a_built_in_race_needs_no_vpp(monkeypatch):
    """The cold-start saving: the default race builds from the shipped tables alone."""
    def no_vpp(*a, **k):
        raise AssertionError("the VPP was called for a built-in yacht")

    monkeypatch.setattr(targets, "_TABLES", {})  # nothing solved earlier in this process
    monkeypatch.setattr(targets, "solve_row", no_vpp)
    race = scenario.build(scenario.default())
    assert len(race.boats) == 6


def test_building_the_default_race_loads_no_vpp_function():
    """In a fresh process, building the default race neither compiles nor loads any of the VPP's compiled
    functions (each would cost seconds on a cold numba cache)."""
    import subprocess
    import sys

    code = ("import warnings; warnings.simplefilter('ignore')\n"
            "from layline import scenario, vpp\n"
            "scenario.build(scenario.default())\n"
            "from numba.core.registry import CPUDispatcher\n"
            "used = [n for n, f in vars(vpp).items() if isinstance(f, CPUDispatcher) and f.signatures]\n"
            "print(used)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=600)
    assert out.stdout.strip() == "[]", out.stdout


def test_interpolated_targets_are_close_to_the_vpp_between_rows():
    """Between two rows the interpolated start equilibrium (sail set 0, trimmed as the VPP trims it) is
    within 1 % of speed, 0.3 deg of heel and 0.03 of flat and reef of the VPP's own at that wind and
    angle, and the angles lie between the rows' angles."""
    y = YACHTS["acc-v5"]
    table = targets.table_for(y, "acc-v5")
    hmax = math.radians(y.max_heel_deg)
    for tws in (5.13, 6.37, 8.8):
        t = table.at(tws)
        a, b = table.row(int(tws // targets.TWS_STEP)), table.row(int(tws // targets.TWS_STEP) + 1)
        assert min(a.beat_twa, b.beat_twa) <= t.beat_twa <= max(a.beat_twa, b.beat_twa)
        z = best_equilibrium(t.model, tws, t.beat_twa, 0, hmax)
        assert z[6] > 0.5 and t.beat_eq is not None
        assert math.hypot(t.beat_eq[0], t.beat_eq[1]) == pytest.approx(math.hypot(z[0], z[1]), rel=0.01)
        assert abs(t.beat_eq[2] - z[2]) < 0.3 * DEG
        assert np.allclose(t.beat_eq[4:6], z[4:6], atol=0.03)
        zr = best_equilibrium(t.model, tws, 100.0 * DEG, 0, hmax)
        ze = t.equilibrium_at(100.0 * DEG)
        assert math.hypot(ze[0], ze[1]) == pytest.approx(math.hypot(zr[0], zr[1]), rel=0.01)
    # at a row's own wind the targets are the row's
    r = table.row(12)
    t = table.at(6.0)
    assert t.beat_twa == r.beat_twa and np.array_equal(t.polar_rudder, r.polar_rudder)


def test_a_changed_yacht_gets_its_own_solved_table():
    """A yacht other than the shipped one (here the YD-41 with a mainsail hoist 5 % taller) never reads
    the shipped rows: its rows are solved by the VPP on first use, and they differ."""
    from importlib import resources

    d = tomllib.loads(resources.files("layline").joinpath("yacht", "data", "yd41.toml").read_text())
    d["rig"]["p"] *= 1.05
    y = yacht_from_dict(d)
    table = targets.table_for(y, "yd41")
    assert table.digest != targets.yacht_digest(YACHTS["yd41"])
    assert not table.rows
    t = table.at(6.2)
    assert set(table.rows) == {12, 13}
    shipped = targets.table_for(YACHTS["yd41"], "yd41").at(6.2)
    assert t.beat_awa != shipped.beat_awa
    assert not np.array_equal(t.polar_rudder, shipped.polar_rudder)


def test_a_yacht_files_rows_are_cached_on_disk_by_its_digest(tmp_path, monkeypatch):
    """A non-built-in yacht's rows are written to <cache>/targets/<digest>.json as they are solved and read
    back, equal, by a fresh table; a cache file of another digest (an edited yacht, changed physics) is
    not used (issue 19: a fitted yacht file races without re-solving its targets)."""
    from importlib import resources

    monkeypatch.setenv("LAYLINE_CACHE_DIR", str(tmp_path))
    d = tomllib.loads(resources.files("layline").joinpath("yacht", "data", "yd41.toml").read_text())
    d["name"] = "YD-41 copy"
    y = yacht_from_dict(d)
    targets._TABLES.clear()
    first = targets.table_for(y).at(6.2)
    path = tmp_path / "targets" / f"{targets.yacht_digest(y)}.json"
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # written through a renamed temporary file
    targets._TABLES.clear()
    monkeypatch.setattr(targets, "solve_row", lambda *a: (_ for _ in ()).throw(AssertionError("solved again")))
    again = targets.table_for(y).at(6.2)
    assert again.beat_twa == first.beat_twa and np.array_equal(again.eq, first.eq, equal_nan=True)
    # the same file under another yacht's digest is stale: that yacht's rows are solved
    d["rig"]["p"] *= 1.01
    other = yacht_from_dict(d)
    (path.parent / f"{targets.yacht_digest(other)}.json").write_text(path.read_text())
    targets._TABLES.clear()
    with pytest.raises(AssertionError, match="solved again"):
        targets.table_for(other).at(6.2)


def test_bad_wind_speed_is_refused():
    table = targets.table_for(YACHTS["yd41"], "yd41")
    with pytest.raises(ValueError, match="tws = -1.0"):
        table.at(-1.0)


@pytest.mark.parametrize("name", sorted(YACHTS))
def test_shipped_targets_are_smooth_and_within_the_limits_in_every_wind(name):
    """Every shipped row from 3 to 18 m/s: the best beating angle moves by less than 3.5° from one row
    to the next (a VMG search once returned its first interior point, 52.8°, at the acc-v5's 12 m/s and
    the yd41's 14.5-16.5 m/s); the AWA to steer is that of an equilibrium, not the no-speed wind
    triangle (10° or more inside the TWA); the start state heels no more than the yacht's limit (the
    VPP's, within 0.5°) and the weather helm and leeway of the polar are those of feasible points."""
    y = YACHTS[name]
    table = targets.table_for(y, name)
    rows = [table.row(k) for k in range(6, 37)]
    beat = np.degrees([r.beat_twa for r in rows])
    assert np.abs(np.diff(beat)).max() < 3.5, beat.round(1)
    for r in rows:
        assert np.all(np.isfinite(r.beat_eq)), r.tws
        assert math.degrees(r.beat_twa - r.beat_awa) > 10.0, r.tws
        assert abs(r.beat_eq[2]) <= math.radians(y.max_heel_deg + 0.5), r.tws
        heel = r.eq[np.isfinite(r.eq[:, 2]), 2]
        assert np.all(np.abs(heel) <= math.radians(y.max_heel_deg + 0.5)), r.tws
        assert np.abs(r.polar_rudder).max() < math.radians(20.0)
        assert np.abs(r.polar_leeway).max() < math.radians(15.0)
