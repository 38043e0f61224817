"""Test-suite settings and the fixtures shared across folders.

Hypothesis runs derandomized under CI (the same examples on every run, so a landing is reproducible);
locally it explores new random examples each run, which is how it found the subnormal risk-aversion
edge cases in tests/test_decision_properties.py.

``small_race``: tests/data/small_race.toml (two boats, one lap, ~10 min of race) sailed ONCE per test
session, shared by tests/test_race.py, tests/test_cli_viz.py, tests/io/test_io_export.py and the replay
and plot tests in tests/viz/. ``small_race_file`` is that race saved once with layline.results.save, as
``layline race`` writes it. Tests read them and never change them.
"""

import os
from pathlib import Path
from typing import NamedTuple

import pytest
from hypothesis import settings

DATA = Path(__file__).parent / "data"

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


class SmallRace(NamedTuple):
    race: object  # the built scenario (layline.scenario.build)
    out: object  # what race.run() returned
    ds: object  # layline.results.to_dataset(out, race)


@pytest.fixture(scope="session")
def small_race():
    """tests/data/small_race.toml sailed once per session: (race, out, ds)."""
    from layline import results, scenario

    race = scenario.build(scenario.load(DATA / "small_race.toml"))
    out = race.run()
    return SmallRace(race, out, results.to_dataset(out, race))


@pytest.fixture(scope="session")
def small_race_file(small_race, tmp_path_factory):
    """The small race's results dataset saved once per session as a results file (results.nc)."""
    from layline.results import save

    return save(small_race.ds, tmp_path_factory.mktemp("small-race") / "results.nc")
