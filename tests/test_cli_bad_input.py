"""Issue 21's cases, each a regression test: bad input gives one line naming the field, the value and what was
expected, exit code 2 (never a traceback, never a hang, nothing absurd accepted); the one valid input that
was refused is accepted; an earlier output in the same place survives a refused run.

Run in-process through typer's CliRunner (the same group that makes the errors one line for ``layline``).
"""

import copy
import math
from pathlib import Path

import pytest
import tomli_w
from typer.testing import CliRunner

from layline.cli import app

DATA = Path(__file__).resolve().parent / "data"
SMALL = DATA / "small_race.toml"
YD41 = Path(__file__).resolve().parents[1] / "src" / "layline" / "yacht" / "data" / "yd41.toml"
TINY = {
    "name": "tiny",
    "simulation": {"dt_s": 0.05, "duration_s": 40.0, "record_interval_s": 2.0, "seed": 1},
    "wind": {"tws_kn": 10.0, "twd_deg": 0.0},
    "course": {"kind": "windward_leeward", "leg_nm": 0.2, "laps": 1},
    "boats": [{"name": "A", "yacht": "acc-v5"}],
}


def cli(*args):
    """(exit code, stdout, stderr) of ``layline ARGS``; a traceback fails the test on the spot."""
    res = CliRunner().invoke(app, [str(a) for a in args])
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        raise AssertionError(f"traceback: {type(res.exception).__name__}: {res.exception}") from res.exception
    return res.exit_code, res.stdout, res.stderr


def refused(*args, needle: str = "") -> str:
    """The one error line of a refused command (exit 2), which must contain ``needle``."""
    code, out, err = cli(*args)
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("first run of this layline")]
    assert code == 2, (code, out[-300:], err[-300:])
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    assert needle in lines[0], lines[0]
    return lines[0]


def write_toml(path: Path, doc: dict) -> Path:
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    return path


def edited(base: dict, path: str, value):
    d = copy.deepcopy(base)
    node = d
    keys = [int(k) if k.isdigit() else k for k in path.split(".")]
    for k in keys[:-1]:
        node = node[k]
    node[keys[-1]] = value
    return d


def yacht_file(tmp_path: Path, path: str, value) -> Path:
    import tomllib

    return write_toml(tmp_path / "y.toml", edited(tomllib.loads(YD41.read_text(encoding="utf-8")), path, value))


@pytest.fixture(scope="module")
def results_file(tmp_path_factory):
    """A small results file of a real race (and its dataset)."""
    from layline import results, scenario

    d = tmp_path_factory.mktemp("res")
    race = scenario.build(scenario.scenario_from_dict(copy.deepcopy(TINY)))
    ds = results.to_dataset(race.run(), race)
    return results.save(ds, d / "results.nc"), ds


# --- tracebacks that are one line now ----------------------------------------------------------------


@pytest.mark.parametrize("data", [b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe", "name = 'x'\n".encode("utf-16"),
                                  "# café\nname = 'x'\n".encode("latin-1")], ids=["binary", "utf16", "latin1"])
@pytest.mark.parametrize("command", ["validate", "race", "polar", "sweep"])
def test_a_file_that_is_not_utf8_is_one_line(tmp_path, command, data):
    p = tmp_path / "bad.toml"
    p.write_bytes(data)
    args = {"validate": ["validate", p], "race": ["race", p, "-o", tmp_path / "o"], "polar": ["polar", p],
            "sweep": ["sweep", p, "-o", tmp_path / "s"]}[command]
    refused(*args, needle="not UTF-8 text")


@pytest.mark.parametrize("depth", [50_000, 100_000])
def test_a_file_nested_tens_of_thousands_deep_is_one_line(tmp_path, depth):
    p = tmp_path / "deep.toml"
    p.write_text("x = " + "[" * depth + "]" * depth + "\n")
    refused("validate", p, needle="nested too deep")
    j = tmp_path / "deep.json"
    j.write_text("[" * depth + "]" * depth)
    refused("polar", "yd41", "--compare", j, "--tws", "10", "--twa", "90", needle="nested too deep")


@pytest.mark.parametrize("value", [math.inf, 1e308])
def test_a_record_interval_of_inf_or_1e308_is_one_line(tmp_path, value):
    p = write_toml(tmp_path / "s.toml", edited(TINY, "simulation.record_interval_s", value))
    refused("validate", p, needle="simulation.record_interval_s")


@pytest.mark.parametrize(
    "path,value",
    [("hull.loa", 1e308), ("keel.x", 1e308), ("hull.tc", math.inf), ("rig.p", math.inf), ("kites.0.area", math.inf),
     ("stability.gz.2", math.nan), ("stability.gz.3", math.inf)],
)
def test_an_absurd_yacht_dimension_is_one_line_for_polar_and_for_a_race(tmp_path, path, value):
    y = yacht_file(tmp_path, path, value)
    field = path.replace(".0.", "[0].").replace(".2", "[2]").replace(".3", "[3]")
    refused("polar", y, "--tws", "10", "--twa", "90", needle=field)
    sc = write_toml(tmp_path / "s.toml", edited(TINY, "boats.0.yacht", str(y)))
    refused("validate", sc, needle=field)
    refused("race", sc, "-o", tmp_path / "o", needle=field)


def test_output_paths_that_cannot_be_written_are_one_line_before_any_work(tmp_path):
    f = tmp_path / "afile"
    f.write_text("keep me")
    d = tmp_path / "d"
    (d / "results.nc").mkdir(parents=True)
    for out, why in ((f, "is a file"), (f / "sub", "is a file"), ("/dev/null/x", "is a file"),
                     ("/proc/x", "cannot write in"), (d, "results.nc' is a directory")):
        refused("race", SMALL, "-o", out, needle=why)
    refused("sweep", DATA / "exp_tiny.toml", "-o", f, needle="is a file")
    refused("polar", "yd41", "-o", ".", needle="is a directory")
    refused("polar", "yd41", "-o", tmp_path / "missing" / "p.csv", needle="does not exist")
    refused("casestudy", "-o", "/dev/null/x", needle="is a file")
    assert f.read_text() == "keep me"


def test_a_scheduler_that_is_not_an_address_is_one_line(tmp_path):
    refused("sweep", DATA / "exp_tiny.toml", "-o", tmp_path / "s", "--scheduler", "not an address",
            needle="expected a dask scheduler address")


def test_a_sweep_whose_base_names_a_missing_wind_file_is_refused_before_any_worker(tmp_path):
    import tomllib

    exp = tomllib.loads((DATA / "exp_tiny.toml").read_text())
    exp["base"]["wind"] = {"kind": "gridded", "file": "no-such-wind.nc"}
    p = write_toml(tmp_path / "e.toml", exp)
    refused("validate", p, needle="no-such-wind.nc")
    refused("sweep", p, "-o", tmp_path / "s", needle="no-such-wind.nc")
    assert not (tmp_path / "s").exists()


def test_a_matrix_of_1e308_cells_or_a_200000_character_name_is_one_line(tmp_path):
    m = tmp_path / "m.csv"
    m.write_text("alternative,S1,S2\nA,1e308,1\nB,-1e308,2\n")
    refused("decide", m, "--json", needle="expected a finite number within +-1e+12")
    m.write_text("alternative,S1,S2\n" + "x" * 200_000 + ",1,2\nB,3,4\n")
    line = refused("decide", m, "--json", needle="expected a name of at most 120 characters")
    assert len(line) < 400


def test_replay_of_a_results_file_with_an_empty_or_transposed_axis_is_one_line(tmp_path, results_file):
    _, ds = results_file
    for v in list(ds.variables):
        if ds[v].dtype == object:
            ds[v] = ds[v].astype(str)
    t = ds.transpose("time", "boat", "run", ...)
    t.to_netcdf(tmp_path / "t.nc", engine="netcdf4")
    refused("replay", tmp_path / "t.nc", "-o", tmp_path / "t.html", needle="expected ('run', 'boat', 'time')")
    empty = ds.isel(time=slice(0, 0))
    for v in empty.variables:
        empty[v].encoding = {}
    empty.to_netcdf(tmp_path / "e.nc", engine="netcdf4")
    refused("replay", tmp_path / "e.nc", "-o", tmp_path / "e.html", needle="dimension time has length 0")


def test_animate_at_a_million_dpi_is_one_line(tmp_path, results_file):
    refused("animate", results_file[0], "-o", tmp_path / "a.gif", "--dpi", "1e6", needle="--dpi = 1000000.0")


def _grid_scenario(tmp_path, speed_at_node: float) -> Path:
    import numpy as np

    from layline.io.weather import write_wind_netcdf

    t = np.array([0.0, 3600.0])
    x = np.linspace(-6000.0, 6000.0, 7)
    y = np.linspace(-6000.0, 6000.0, 7)
    u = np.zeros((2, 7, 7))
    v = np.full((2, 7, 7), -5.0)
    v[1, 3, 3] = -speed_at_node
    write_wind_netcdf({"t": t, "x": x, "y": y, "u": u, "v": v}, tmp_path / "w.nc")
    d = copy.deepcopy(TINY)
    d["wind"] = {"kind": "gridded", "file": "w.nc"}
    return write_toml(tmp_path / "s.toml", d)


def test_a_gridded_wind_of_1e30_at_one_node_is_refused_by_validate(tmp_path):
    sc = _grid_scenario(tmp_path, 1e30)
    refused("validate", sc, needle="a wind of 1e+30 m/s")
    refused("race", sc, "-o", tmp_path / "o", needle="a wind of 1e+30 m/s")


# --- hangs ---------------------------------------------------------------------------------------------


def test_a_huge_number_of_laps_or_a_tiny_step_is_refused_at_once(tmp_path):
    refused("validate", write_toml(tmp_path / "a.toml", edited(TINY, "course.laps", 9223372036854775807)),
            needle="course.laps = 9223372036854775807: expected a whole number in [1, 100]")
    refused("validate", write_toml(tmp_path / "b.toml", edited(TINY, "simulation.dt_s", 1e-9)),
            needle="simulation.dt_s = 1e-09: expected a number in [0.001, 0.2] s")


# --- absurd inputs that were accepted -------------------------------------------------------------------


@pytest.mark.parametrize(
    "path,value,needle",
    [
        ("wind.tws_kn", 1e308, "wind.tws_kn = 1e+308: expected a number in [0, 60] kn"),
        ("wind.tws_kn", 150.0, "wind.tws_kn = 150.0"),
        ("wind.tws_kn", 1e6, "wind.tws_kn = 1000000.0"),
        ("course.leg_nm", 1e308, "course.leg_nm = 1e+308: expected a number in (0, 100] nm"),
        ("boats.0.start", {"x_m": 1e308}, "boats[0].start.x_m = 1e+308"),
        ("simulation.start_utc", "yesterday at noon", "simulation.start_utc = 'yesterday at noon': expected an ISO"),
        ("boats.0.name", "X\x00Y", "boats[0].name = 'X\\x00Y': expected a printable single line"),
        ("boats.0.start", {"behind_line_m": math.inf}, "boats[0].start.behind_line_m = inf"),
        ("boats.0.helmsman", {"weather_helm_twa_deg": [0.0, math.nan], "weather_helm_rudder_deg": [0.0, 1.0]},
         "weather_helm_twa_deg[1] = nan"),
    ],
)
def test_an_absurd_scenario_value_is_refused(tmp_path, path, value, needle):
    refused("validate", write_toml(tmp_path / "s.toml", edited(TINY, path, value)), needle=needle)


def test_a_mark_1e300_nm_away_and_a_gust_of_1e308_are_refused(tmp_path):
    marks = {"kind": "marks", "start": {"a_nm": [-0.05, 0.0], "b_nm": [0.05, 0.0]},
             "marks": [{"x_nm": 0.0, "y_nm": 1e300}]}
    refused("validate", write_toml(tmp_path / "m.toml", edited(TINY, "course", marks)),
            needle="course.marks[0].y_nm = 1e+300: expected a number in [-200, 200] nm")
    gust = {"tws_kn": 10.0, "twd_deg": 0.0, "components": [
        {"kind": "gusts", "mean_interval_s": 60.0, "duration_s": 30.0, "strength_kn": 1e308}]}
    refused("validate", write_toml(tmp_path / "g.toml", edited(TINY, "wind", gust)),
            needle="wind.components[0].strength_kn = 1e+308")


@pytest.mark.parametrize(
    "path,value",
    [("hull.loa", math.inf), ("mass_total", math.inf), ("mass_total", 1e308), ("keel.x", math.nan),
     ("rudder.x", -math.inf), ("crew.mass", math.inf), ("mass.ballast", 1e308), ("rudder.max_rate_deg_s", math.inf)],
)
def test_an_absurd_yacht_value_is_refused_by_polar(tmp_path, path, value):
    refused("polar", yacht_file(tmp_path, path, value), "--tws", "10", "--twa", "90", needle=path)


def test_a_nan_vcg_is_refused_not_sailed_into_an_all_zero_polar(tmp_path):
    import tomllib

    y = tomllib.loads(YD41.read_text(encoding="utf-8"))
    y["stability"]["vcg"] = math.nan
    refused("polar", write_toml(tmp_path / "y.toml", y), "--tws", "10", "--twa", "90", needle="stability.vcg = nan")


@pytest.mark.parametrize("value", ["-10", "0", "95", "nan", "inf", "1e308"])
def test_a_heel_limit_outside_1_to_60_degrees_is_refused(value):
    refused("polar", "yd41", "--tws", "10", "--twa", "90", "--heel-max", value,
            needle=f"--heel-max = {float(value)!r}: expected a number in [1, 60] deg")


def test_a_risk_aversion_of_1e308_is_refused_not_printed_as_nan():
    refused("decide", DATA / "decision_seed_table3.csv", "--risk-aversion", "1e308",
            needle="--risk-aversion = 1e+308: expected a number in [-1000000, 1000000]")


# --- the valid input that was refused --------------------------------------------------------------------


def test_a_true_wind_angle_of_zero_is_accepted_as_the_help_says(tmp_path):
    code, out, err = cli("polar", "yd41", "--tws", "10", "--twa", "0,90", "-o", tmp_path / "p.csv")
    assert code == 0, err
    rows = (tmp_path / "p.csv").read_text().splitlines()
    assert rows[1].split(";")[0] == "0" and float(rows[1].split(";")[1]) == 0.0  # head to wind: no speed


# --- errors over several lines ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args,needle",
    [(["race", "--no-such-option"], "No such option: --no-such-option"), (["no-such-command"], "No such command"),
     (["polar"], "Missing argument 'yacht'"), (["sweep", "x.toml", "--workers", "abc"], "'--workers'"),
     (["decide"], "Missing argument")],
)
def test_usage_errors_are_one_line(args, needle):
    line = refused(*args, needle=needle)
    assert "--help" in line  # it says where the usage is


# --- what holds ----------------------------------------------------------------------------------------------


def test_an_earlier_output_survives_a_refused_scenario_and_a_bad_option(tmp_path):
    out = tmp_path / "out"
    code, _, err = cli("race", write_toml(tmp_path / "ok.toml", TINY), "-o", out)
    assert code == 0, err
    good = (out / "results.nc").read_bytes()
    refused("race", write_toml(tmp_path / "bad.toml", edited(TINY, "wind.tws_kn", math.nan)), "-o", out)
    refused("race", write_toml(tmp_path / "bad2.toml", edited(TINY, "boats.0.yacht", "no-such-yacht")), "-o", out)
    refused("race", tmp_path / "ok.toml", "-o", out, "--no-such-option")
    assert (out / "results.nc").read_bytes() == good
    assert sorted(p.name for p in out.iterdir()) == ["results.nc"]


def test_script_in_names_shows_literally_in_the_replay_page(tmp_path):
    evil = "</script><script>alert(1)</script>"
    d = edited(edited(TINY, "boats.0.name", evil), "name", evil)
    code, _, err = cli("race", write_toml(tmp_path / "s.toml", d), "-o", tmp_path / "o", "--replay")
    assert code == 0, err
    page = (tmp_path / "o" / "race.html").read_text(encoding="utf-8")
    assert evil not in page and "alert(1)" in page  # present, but never as markup


@pytest.mark.parametrize(
    "path,value,needle",
    [("payoff.t_end_s", math.inf, "payoff.t_end_s = inf: expected a number in (0, 604800] s"),
     ("payoff.dmg_ref_s", math.inf, "payoff.dmg_ref_s = inf"),
     ("alternatives.0.name", "x" * 200_000, "alternatives[0].name"),
     ("outcomes.0.monte_carlo.replicates", 10**12, "replicates = 1000000000000"),
     ("outcomes.0.probability", math.nan, "outcomes[0].probability = nan")],
)
def test_an_absurd_experiment_value_is_refused_before_anything_sails(tmp_path, path, value, needle):
    """An experiment payoff t_end_s = inf was an OverflowError; a sweep with dmg_ref_s = inf sailed every
    chunk and then failed naming ``duration``."""
    import tomllib

    exp = tomllib.loads((DATA / "exp_tiny.toml").read_text())
    p = write_toml(tmp_path / "e.toml", edited(exp, path, value))
    refused("validate", p, needle=needle)
    refused("sweep", p, "-o", tmp_path / "s", needle=needle)
    assert not (tmp_path / "s").exists()
