"""A quick command is quick (issue 15 item 11): ``layline --help`` and ``layline yachts`` import neither numba
nor the race kernel, xarray, pandas, scipy or matplotlib; ``layline validate`` no race kernel, target tables,
VPP, xarray, pandas, matplotlib, dask or scipy's interpolate/optimize (numba, which validate needs for the
wind it samples at every start, imports ``scipy`` and ``scipy.linalg`` itself). Each runs in a fresh
interpreter, so what it loaded is what the command needs."""

import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data"
PROBE = "import sys; from layline.cli import main; rc = main({args!r}); print(rc); print(' '.join(sorted(sys.modules)))"
ALWAYS_OUT = ("layline.race", "layline.targets", "layline.vpp", "xarray", "pandas", "matplotlib", "dask",
              "distributed", "scipy.interpolate", "scipy.optimize")


def loaded(args: list[str]) -> tuple[int, set[str]]:
    r = subprocess.run([sys.executable, "-c", PROBE.format(args=args)], capture_output=True, text=True, timeout=300)
    lines = r.stdout.strip().splitlines()
    return int(lines[-2]), set(lines[-1].split())


@pytest.mark.parametrize("args", [["--help"], ["yachts"]], ids=["help", "yachts"])
def test_help_and_yachts_load_no_numerics_beyond_numpy(args):
    rc, mods = loaded(args)
    assert rc == 0
    heavy = sorted(m for m in mods if m.split(".")[0] in ("numba", "scipy", "llvmlite") or m in ALWAYS_OUT
                   or m.startswith(("layline.yacht.model", "layline.wind", "layline.crew", "layline.course")))
    assert not heavy, heavy


def test_validate_loads_no_race_kernel_xarray_pandas_or_scipy_interpolation():
    rc, mods = loaded(["validate", str(DATA / "small_race.toml")])
    assert rc == 0
    heavy = sorted(m for m in mods if m in ALWAYS_OUT or m.startswith(("layline.race", "layline.io", "layline.viz")))
    assert not heavy, heavy
