"""The cold-start helper process (layline.precompile) compiles exactly what the race kernel calls.

A wrong argument type there costs no correctness, only the speed-up: the kernel would compile its own
copy. So the test runs the child into an empty cache, then a race whose kernel must find every one of
the child's functions in the cache and must reuse the parent's own early compilations (one overload
each).
"""

import json
import os
import subprocess
import sys

import pytest

SCRIPT = r"""
import json, subprocess, sys, warnings
warnings.simplefilter("ignore")
from layline import precompile, scenario
from layline.course import advance
from layline.crew.helmsman import helm_step
from layline.crew.navigator import nav_step
from layline.crew.observation import observe
from layline.crew.trimmer import trim_step
from layline.kernel.boat import record_boat, rk4_boat
sc = scenario.default()
sc = sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"duration_s": 120.0})})
built = scenario.build(sc)
if sys.argv[1] == "parent":
    # take the parent's branch of race.run with a child that has already finished
    precompile._child = subprocess.Popen([sys.executable, "-c", "pass"])
built.run()
stats = {d.__name__: [len(d.stats.cache_hits), len(d.stats.cache_misses), len(d.overloads)]
         for d in (nav_step, helm_step, trim_step, rk4_boat, observe, advance, record_boat)}
print(json.dumps({"stats": stats, "cold": precompile.cold()}))
"""


def _run(args, env):
    r = subprocess.run([sys.executable, *args], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout


@pytest.mark.slow
def test_the_child_compiles_what_the_kernel_calls(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    env.pop("LAYLINE_PRECOMPILE", None)
    probe = "from layline import precompile; print(precompile.cold())"
    assert _run(["-c", probe], env).strip() == "True"  # an empty cache is cold
    _run(["-m", "layline.precompile"], env)
    assert _run(["-c", probe], env).strip() == "False"
    res = json.loads(_run(["-c", SCRIPT, "parent"], env).strip().splitlines()[-1])
    for name in ("nav_step", "helm_step", "trim_step", "rk4_boat"):
        hits, misses, _ = res["stats"][name]
        assert hits == 1 and misses == 0, (name, res["stats"][name])
    for name in ("observe", "advance", "record_boat"):  # compiled early by the parent, for the kernel's types
        assert res["stats"][name][2] == 1, (name, res["stats"][name])
    assert res["cold"] is False
