"""The fuzz test of issue 21, quick size: seeded malformed variants of every input kind (scenario, yacht,
experiment, decision matrix, polar and certificate files, results files, weather files, CLI options) run
through the CLI in-process; each ends in exit 0 with a result or exit 2 with one line, never a traceback,
never a hang, never an absurd value accepted. The generator and the large run (>= 2,000 cases, counts as
JSON) are ``tools/fuzz_inputs.py``."""

import importlib.util
import sys
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parents[1] / "tools" / "fuzz_inputs.py"


@pytest.fixture(scope="module")
def fuzz():
    spec = importlib.util.spec_from_file_location("fuzz_inputs", TOOL)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # its dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def test_the_generator_is_seeded(fuzz, tmp_path):
    a = [(c.kind, c.what, c.args) for c in fuzz.cases(24, 7, fuzz.Bases(tmp_path))]
    b = [(c.kind, c.what, c.args) for c in fuzz.cases(24, 7, fuzz.Bases(tmp_path))]
    assert a == b and len({k for k, _, _ in a}) == len(fuzz.GENERATORS)


def test_the_judge_tells_the_outcomes_apart(fuzz):
    case = fuzz.Case("scenario", "x = nan", ["validate", "s.toml"], must_refuse=True)
    assert fuzz.judge(2, "error: s.toml: x = nan: expected a number\n", None, 0.1, case) == "refused"
    assert fuzz.judge(0, "", None, 0.1, case) == "absurd"
    assert fuzz.judge(2, "Usage: layline\nTry\nError: x\n", None, 0.1, case) == "lines"
    assert fuzz.judge(1, "", ValueError("boom"), 0.1, case) == "traceback"
    assert fuzz.judge(0, "", None, fuzz.LIMIT_S + 1, case) == "hang"


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_quick_fuzz_every_case_is_a_result_or_one_line(fuzz):
    out = fuzz.run(64, seed=21)
    bad = {v: out[v] for v in ("traceback", "hang", "absurd", "lines", "code")}
    assert not any(bad.values()), (bad, out["failures"])
    assert out["counts"].get("refused", 0) > 0 and out["counts"].get("ok", 0) > 0, out["counts"]
    assert sum(out["counts"].values()) == 64
