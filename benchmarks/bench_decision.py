"""Benchmark of the decision layer: the seed's case study and a Monte-Carlo sweep on dask.distributed.

Prints one JSON object as its LAST line with the keys ``casestudy_s`` (the 48 runs of 800 s of the case
study, builds included, warm: second call in the process), ``casestudy_full_s`` (``casestudy(out_dir)``:
also the 4 recorded runs, the tack-cost runs, figures and report, warm), ``mc_10000_s`` (a sweep of
examples/experiment_montecarlo.toml — 2 alternatives x 5000 replicates of a 900 s upwind leg, summaries
kept, trajectories not — on a LocalCluster of 2 single-threaded workers, worker start-up and compilation
included) and ``mc_10000_peak_rss_mb`` (the peak resident memory of the whole process tree: this process
plus the scheduler-less workers, sampled every 0.2 s). ``--quick`` sweeps 500 runs (keys ``mc_500_*``).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import threading
import time
import warnings
from pathlib import Path

import psutil

from layline import experiment as ex
from layline.viz.casestudy import case_study_figures

ROOT = Path(__file__).resolve().parents[1]


class PeakRSS:
    """Sample the RSS of this process and all its descendants."""

    def __init__(self, every: float = 0.2):
        self.every = every
        self.peak = 0
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._loop, daemon=True)

    def _loop(self):
        me = psutil.Process()
        while not self._stop.is_set():
            total = 0
            for p in [me, *me.children(recursive=True)]:
                try:
                    total += p.memory_info().rss
                except psutil.Error:
                    pass
            self.peak = max(self.peak, total)
            self._stop.wait(self.every)

    def __enter__(self):
        self._t.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._t.join()


def measure(quick: bool) -> dict:
    warnings.simplefilter("ignore")
    out = {}
    exp = ex.case_study_experiment()
    ex.run_experiment(exp)  # warm: compile, caches
    t0 = time.perf_counter()
    ex.run_experiment(exp)
    out["casestudy_s"] = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as d:
        ex.casestudy(d, figures=case_study_figures)
        t0 = time.perf_counter()
        ex.casestudy(d, figures=case_study_figures)
        out["casestudy_full_s"] = time.perf_counter() - t0
    mc = ex.load_experiment(ROOT / "examples" / "experiment_montecarlo.toml")
    n_rep = 250 if quick else 5000
    data = mc.model_dump(mode="json")
    data["base"] = mc.base_scenario
    data["outcomes"][0]["monte_carlo"]["replicates"] = n_rep
    mc = ex.experiment_from_dict(data, where="mc")
    n = ex.n_runs(mc)
    with tempfile.TemporaryDirectory() as d, PeakRSS() as rss:
        t0 = time.perf_counter()
        res = ex.sweep(mc, d, workers=2)
        out[f"mc_{n}_s"] = time.perf_counter() - t0
    out[f"mc_{n}_peak_rss_mb"] = rss.peak / 2**20
    m = res.matrices[()]
    out["mc_payoff"] = {
        a: [float(m.values[i, 0]), float(m.stderr[i, 0])] for i, a in enumerate(m.alternatives)
    }
    out["mc_finished_fraction"] = float((res.dataset["status"].values == 1).mean())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="sweep 500 runs instead of 10,000")
    args = ap.parse_args()
    res = measure(args.quick)
    print(json.dumps({k: (round(v, 3) if isinstance(v, float) else v) for k, v in res.items()}))


if __name__ == "__main__":
    main()
