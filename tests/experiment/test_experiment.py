"""Experiments: field paths, validation (one line naming the field), batched = single runs, common random
numbers, chunking invariance, payoff kinds, classifier. The tiny experiment is tests/data/exp_tiny.toml."""

import copy
from pathlib import Path

import numpy as np
import pytest

from layline import experiment as ex
from layline import scenario as scn
from layline.cli import main
from layline.errors import ConfigError
from layline.wind import build_wind, parse_wind
from layline.yacht import dynamics as dyn

DATA = Path(__file__).parents[1] / "data"


@pytest.fixture(scope="module")
def tiny():
    return ex.load_experiment(DATA / "exp_tiny.toml")


def _data(exp):
    d = exp.model_dump(mode="json")
    d["base"] = copy.deepcopy(exp.base_scenario)
    return d


def test_field_paths_set_every_boat_and_drop_the_other_unit():
    sc = {
        "wind": {"tws_kn": 8.0, "twd_deg": 0.0},
        "boats": [{"name": "a", "strategy": "layline"}, {"name": "b"}],
    }
    ex.set_field(sc, "wind.tws_ms", 4.0)
    assert sc["wind"] == {"twd_deg": 0.0, "tws_ms": 4.0}
    ex.set_field(sc, "boats.*.strategy.awa_up_deg", 30.0)
    assert sc["boats"][0]["strategy"] == {"kind": "layline", "awa_up_deg": 30.0}
    assert sc["boats"][1]["strategy"] == {"awa_up_deg": 30.0}
    ex.set_field(sc, "strategy.override", "tack")  # shorthand for boats.*.strategy
    ex.set_field(sc, "boats.b.start.tack", "port")
    assert [b["strategy"]["override"] for b in sc["boats"]] == ["tack", "tack"]
    assert "start" not in sc["boats"][0] and sc["boats"][1]["start"] == {"tack": "port"}


@pytest.mark.parametrize(
    "mutate, needle",
    [
        (lambda d: d["alternatives"][0]["overrides"].update({"winds.tws": 3.0}), "winds.tws"),
        (lambda d: d["alternatives"][0]["overrides"].update({"strategy.overide": "tack"}), "overide"),
        (lambda d: d["alternatives"][0]["overrides"].update({"strategy.override": "gybe_now"}), "override"),
        (
            lambda d: d["alternatives"][0]["overrides"].update({"boats.nobody.strategy.header_deg": 5.0}),
            "nobody",
        ),
        (
            lambda d: d.update(factors=[{"name": "w", "field": "wind.tws_ms", "levels": [5.0, -1.0]}]),
            "tws_ms",
        ),
        (
            lambda d: (
                d["outcomes"].__setitem__(0, {"name": "a", "probability": 0.5})
                or d["outcomes"].append({"name": "b", "probability": 0.4})
            ),
            "sum to 0.9",
        ),
        (
            lambda d: (
                d["outcomes"].__setitem__(0, {"name": "a", "probability": 1.2})
                or d["outcomes"].append({"name": "b", "probability": -0.2})
            ),
            "outcomes[0].probability = 1.2",
        ),
        (
            lambda d: (
                d["outcomes"].__setitem__(0, {"name": "a", "probability": 0.5})
                or d["outcomes"].append({"name": "b"})
            ),
            "outcomes[1].probability is missing",
        ),
        (lambda d: d.update(payoff={"kind": "gain_over", "reference": "A9"}), "payoff.reference"),
        (lambda d: d.update(payoff={"kind": "dmg_eq6", "t0_s": 10.05}), "payoff.t0_s"),
        (lambda d: d.update(colour="red"), "colour"),
    ],
)
def test_bad_experiment_is_one_line_naming_the_field(tiny, mutate, needle):
    d = _data(tiny)
    mutate(d)
    with pytest.raises(ConfigError) as exc:
        ex.experiment_from_dict(d)
    msg = str(exc.value)
    assert needle in msg and "\n" not in msg


def test_negative_probability_is_named():
    d = {
        "base": {},
        "alternatives": [{"name": "a"}],
        "outcomes": [{"name": "x", "probability": -0.1}, {"name": "y", "probability": 1.1}],
    }
    with pytest.raises(ConfigError, match=r"outcomes\[0\]\.probability = -0.1"):
        ex.experiment_from_dict(d)


def test_bad_experiment_through_the_cli_exit_2_one_line(tmp_path, capsys):
    text = (
        (DATA / "exp_tiny.toml")
        .read_text()
        .replace('"strategy.tack_on_headers" = false', '"strategy.tack_on_header" = false')
    )
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    assert main(["sweep", str(bad), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "tack_on_header" in err and "alternatives[1] (hold)" in err
    prob = tmp_path / "prob.toml"
    prob.write_text(
        text.replace('"strategy.tack_on_header" = false', '"strategy.tack_on_headers" = false').replace(
            "monte_carlo = {replicates = 4, seed = 11}", "probability = 0.7"
        )
    )
    assert main(["sweep", str(prob), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "sum to 0.7" in err


def test_design_order_and_run_spec(tiny):
    d = ex.design(tiny)
    assert len(d) == ex.n_runs(tiny) == 8
    assert all(ex.run_spec(tiny, rs.index) == rs for rs in d)
    assert [(rs.alternative, rs.replicate) for rs in d[:5]] == [(0, 0), (0, 1), (0, 2), (0, 3), (1, 0)]


def test_common_random_numbers_and_seeds(tiny):
    """Replicate r has the same wind in every alternative; replicates differ (DESIGN §3.10)."""
    d = ex.design(tiny)
    winds = {}
    for rs in d:
        sc = ex.variant(tiny, rs)
        f = build_wind(parse_wind(sc["wind"]), np.random.default_rng(ex.wind_seed(tiny, rs, 3)))
        winds[(rs.alternative, rs.replicate)] = f.sample(np.arange(0.0, 150.0, 5.0))[1]
    for r in range(4):
        np.testing.assert_array_equal(winds[(0, r)], winds[(1, r)])
    assert not np.array_equal(winds[(0, 0)], winds[(0, 1)])
    assert np.ptp(winds[(0, 0)]) > 0.0  # the wind does shift


def test_replicate_seed_is_the_spawned_child(tiny):
    """Replicate r's wind seed is child r of SeedSequence(seed).spawn(replicates) (numpy's independent streams)."""
    mc = tiny.outcomes[0].monte_carlo
    kids = np.random.SeedSequence(mc.seed).spawn(mc.replicates)
    for rs in ex.design(tiny)[: mc.replicates]:
        got = ex.wind_seed(tiny, rs, 3)
        np.testing.assert_array_equal(got.generate_state(8), kids[rs.replicate].generate_state(8))


def test_batched_equals_single_runs(tiny):
    """All 8 runs in one kernel call give the same final state as each run built and sailed on its own."""
    s, _ = ex.sail(tiny, range(8))
    for rs in ex.design(tiny)[::3]:
        sc = scn.scenario_from_dict(ex.variant(tiny, rs))
        race0 = scn.build(sc)
        fld = build_wind(
            parse_wind(sc.wind),
            np.random.default_rng(ex.wind_seed(tiny, rs, sc.simulation.seed)),
            box=race0.course.box(2000.0),
        )
        out = scn.build(sc, wind_fields=[fld]).run(record=False)
        fs = out.final_state[0]
        k = rs.index
        assert s["x1"][k] == fs[dyn.IX] and s["y1"][k] == fs[dyn.IY]
        assert s["tacks"][k] == out.tacks[0]
        assert s["u0"][k] == race0.boats[0].state[dyn.IU]


def test_chunking_does_not_change_results(tiny):
    a = ex.run_experiment(tiny)
    b = ex.run_experiment(tiny, chunks=3)
    np.testing.assert_array_equal(a.dataset["run_payoff"].values, b.dataset["run_payoff"].values)
    m = a.matrices[()]
    assert m.stderr is not None and np.all(m.stderr > 0)
    rp = a.dataset["run_payoff"].values[:, 0, :]
    np.testing.assert_allclose(m.values[:, 0], rp.mean(axis=1))
    np.testing.assert_allclose(m.stderr[:, 0], rp.std(axis=1, ddof=1) / 2.0)


def test_payoff_kinds(tiny):
    d = _data(tiny)
    d["base"]["course"]["leg_nm"] = 0.15  # short enough to finish in 150 s
    d["base"]["simulation"]["duration_s"] = 400.0
    d["payoff"] = {"kind": "gain_over", "reference": "hold", "measure": "elapsed"}
    g = ex.run_experiment(ex.experiment_from_dict(d))
    assert np.all(g.matrices[()].values[1] == 0.0)
    ft = g.dataset["finish_time"].values[:, 0, :]
    assert np.isfinite(ft).sum() >= 6  # most finish; a non-finisher is charged the duration, 400 s
    el = np.where(np.isfinite(ft), ft, 400.0)
    np.testing.assert_allclose(g.dataset["run_payoff"].values[0, 0], el[1] - el[0])
    d["payoff"] = {"kind": "rank"}
    r = ex.run_experiment(ex.experiment_from_dict(d))
    rp = r.dataset["run_payoff"].values[:, 0, :]
    for k in range(4):
        assert sorted(rp[:, k]) in ([-2.0, -1.0], [-1.0, -1.0])
        assert (rp[0, k] > rp[1, k]) == (el[0, k] < el[1, k])
    d["payoff"] = {"kind": "elapsed"}
    e = ex.run_experiment(ex.experiment_from_dict(d))
    np.testing.assert_array_equal(e.dataset["run_payoff"].values[:, 0, :], -el)


def test_classifier_estimates_probabilities(tiny):
    d = _data(tiny)
    d["outcomes"][0]["monte_carlo"]["replicates"] = 12
    d["classifier"] = {
        "reference_s": 0.0,
        "times_s": [140.0],
        "classes": [
            {"name": "veer", "min_deg": [3.0], "max_deg": [180.0]},
            {"name": "back", "min_deg": [-180.0], "max_deg": [-3.0]},
        ],
    }
    exp = ex.experiment_from_dict(d)
    res = ex.run_experiment(exp)
    cls = list(res.dataset["replicate_class"].values)
    names = list(res.matrices[()].outcomes)
    assert abs(sum(res.probabilities) - 1.0) < 1e-12
    assert [cls.count(n) / 12 for n in names] == list(res.probabilities)
    # the classes come from the wind itself: recompute the 140 s change for every replicate
    for rs in ex.design(exp)[:12]:
        sc = ex.variant(exp, rs)
        f = build_wind(
            parse_wind(sc["wind"]),
            np.random.default_rng(ex.wind_seed(exp, rs, 3)),
            box=scn.build(scn.scenario_from_dict(sc)).course.box(2000.0),
        )
        _, twd = f.sample(np.array([0.0, 140.0]), 0.0, -30.0)
        ch = (np.degrees(twd[1] - twd[0]) + 180.0) % 360.0 - 180.0
        want = "veer" if ch >= 3.0 else "back" if ch < -3.0 else "other"
        assert cls[rs.replicate] == want
    rep = res.decide()
    assert rep.probabilities == res.probabilities


def test_example_files_load_and_the_case_study_file_is_the_builtin():
    root = Path(__file__).parents[2] / "examples"
    cs = ex.load_experiment(root / "experiment_casestudy.toml")
    builtin = ex.case_study_experiment()
    assert ex.n_runs(cs) == ex.n_runs(builtin) == 48
    for rs in ex.design(builtin):
        a, b = ex.variant(cs, rs), ex.variant(builtin, rs)
        assert scn.scenario_from_dict(a) == scn.scenario_from_dict(b)
    mc = ex.load_experiment(root / "experiment_montecarlo.toml")
    assert ex.n_runs(mc) == 10_000
