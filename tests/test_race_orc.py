"""Yachts from ORC certificates race (issue 19): three fitted boats of different designs sail examples/orc/race.toml.

Each boat's velocity made good while beating steadily (after the start, away from tacks and the mark) must be
within 3 % of its certificate's beat VMG at the race's 10 knots (tests/data/orc). The crews' target tables are
solved on first use and cached on disk by the yacht file's digest: a second build reads them back.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from layline import scenario as scn
from layline import targets
from layline.results import to_dataset
from layline.units import KNOT

ROOT = Path(__file__).resolve().parents[1]
RACE = ROOT / "examples" / "orc" / "race.toml"
CERTS = {"X-41": "x-41_ESP9041.json", "Swan 38": "swan-38_GER2193.json", "Sun Fast 3200": "sun-fast-3200_FRA45674.json"}


def steady_beat_vmg(ds, b: int) -> float:
    """Mean VMG [m/s] on the first (windward) leg from 60 s after the start to 20 s before the rounding,
    leaving out each tack from 5 s before it to 20 s after the boat has recovered."""
    t = ds.time.values
    sel = ds.event_boat.values == b
    kinds, times = ds.event_kind.values[sel], ds.event_time.values[sel]
    start, rounding = times[kinds == "start"][0], times[kinds == "rounding"][0]
    rec = times[kinds == "recovered"]
    mask = (t > start + 60.0) & (t < rounding - 20.0)
    for t0 in times[kinds == "tack"]:
        later = rec[rec >= t0]
        t1 = later[0] if later.size else t0 + 60.0
        mask &= ~((t >= t0 - 5.0) & (t <= t1 + 20.0))
    assert mask.sum() > 200  # minutes of steady beating
    return float(np.mean(ds.vmg.values[0, b][mask]))


@pytest.mark.slow
def test_three_fitted_boats_race_at_their_certificates_beat_vmg(tmp_path, monkeypatch):
    monkeypatch.setenv("LAYLINE_CACHE_DIR", str(tmp_path / "cache"))
    targets._TABLES.clear()
    sc = scn.load(RACE)
    race = scn.build(sc)
    out = race.run()
    ds = to_dataset(out, race)
    assert list(ds["status"].values[0]) == ["finished"] * 3
    for b, name in enumerate(ds.boat.values):
        cert = json.loads((ROOT / "tests" / "data" / "orc" / CERTS[str(name)]).read_text())["vpp"]
        want = cert["beat_vmg"][cert["speeds"].index(10)] * KNOT
        got = steady_beat_vmg(ds, b)
        assert abs(got / want - 1.0) <= 0.03, (str(name), got / KNOT, want / KNOT)
    # the target rows were cached by each yacht file's digest: a fresh process-level table reads them back
    cached = sorted((tmp_path / "cache" / "targets").glob("*.json"))
    assert len(cached) == 3
    targets._TABLES.clear()

    def no_solve(*a, **k):
        raise AssertionError("a cached target row was solved again")

    monkeypatch.setattr(targets, "solve_row", no_solve)
    again = scn.build(sc)
    assert [b.name for b in again.boats] == [b.name for b in race.boats]
