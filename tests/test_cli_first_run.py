"""The first run (issue 15 item 9): before it compiles, a command says so in one line and about how long it
takes; with a warm compile cache it says nothing. (The cold cache is simulated here: its detection,
``precompile.cold``, is tested in test_precompile.py; a real cold compile takes a minute.)"""

from pathlib import Path

import pytest
from typer.testing import CliRunner

from layline import cli, cli_guards, cli_race, precompile

DATA = Path(__file__).resolve().parent / "data"


@pytest.mark.parametrize("cold", [True, False])
def test_race_says_it_compiles_only_on_a_cold_cache(tmp_path, monkeypatch, cold):
    monkeypatch.setattr(precompile, "cold", lambda: cold)
    monkeypatch.setattr(precompile, "start", lambda: False)  # no second process in a test
    res = CliRunner().invoke(cli.app, ["race", str(DATA / "small_race.toml"), "-o", str(tmp_path)])
    assert res.exit_code == 0, res.stderr
    notes = [ln for ln in res.stderr.splitlines() if ln.startswith("first run of this layline")]
    if cold:
        assert len(notes) == 1 and "compiling the race kernel" in notes[0] and "about 10-60 s" in notes[0], notes
        assert res.stderr.splitlines()[0] == notes[0]  # before anything else
    else:
        assert notes == [] and res.stderr.strip() == "", res.stderr


@pytest.mark.parametrize("cold", [True, False])
def test_polar_says_it_compiles_the_vpp_only_on_a_cold_cache(monkeypatch, cold):
    monkeypatch.setattr(cli, "cold", lambda product: cold)
    res = CliRunner().invoke(cli.app, ["polar", "yd41", "--tws", "10", "--twa", "90"])
    assert res.exit_code == 0, res.stderr
    notes = [ln for ln in res.stderr.splitlines() if ln.startswith("first run of this layline")]
    assert len(notes) == (1 if cold else 0), res.stderr
    if cold:
        assert "the VPP solver" in notes[0] and "about 20-60 s" in notes[0]


def test_validate_says_it_compiles_the_wind_sampler_only_on_a_cold_cache(monkeypatch):
    for cold in (True, False):
        monkeypatch.setattr(cli_race, "cold", lambda product, c=cold: c)
        res = CliRunner().invoke(cli.app, ["validate", str(DATA / "small_race.toml")])
        assert res.exit_code == 0, res.stderr
        notes = [ln for ln in res.stderr.splitlines() if ln.startswith("first run of this layline")]
        assert len(notes) == (1 if cold else 0), res.stderr


def test_the_cache_probe_finds_a_compiled_function_and_misses_an_absent_one():
    res = CliRunner().invoke(cli.app, ["validate", str(DATA / "small_race.toml")])  # samples the wind: cached
    assert res.exit_code == 0, res.stderr
    assert not cli_guards.cold("bank.sample")
    assert cli_guards.cold("no_such_module.no_such_function")
