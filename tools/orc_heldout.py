"""The seeded draw of the held-out ORC certificates (issue 19): which designs no estimation rule is tuned on.

The draw runs on the design keys of tests/data/orc/sources.json only (not on any certificate's content),
so it can be repeated and checked: ``python tools/orc_heldout.py`` prints the two held-out designs.
"""

import json
from pathlib import Path

import numpy as np

SEED = 2019
N_HELD_OUT = 2


def held_out(designs: list[str]) -> list[str]:
    """The held-out designs: a seeded draw of N_HELD_OUT among the sorted design keys."""
    rng = np.random.default_rng(SEED)
    return sorted(rng.choice(sorted(designs), N_HELD_OUT, replace=False).tolist())


if __name__ == "__main__":
    src = json.loads((Path(__file__).resolve().parents[1] / "tests" / "data" / "orc" / "sources.json").read_text())
    keys = [c["design"] for c in src["certificates"]]
    print(" ".join(held_out(keys)))
