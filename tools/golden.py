"""Golden digests: what the default race, the case study and the YD-41 polar produce, bit for bit.

``tests/test_golden.py`` recomputes these digests and compares them with ``tests/data/golden.json``.
A refactoring must leave them unchanged; a change of physics made on purpose regenerates them:

    .venv/bin/python tools/golden.py --write      # rewrite tests/data/golden.json

and the commit that does so says why the numbers moved.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
import warnings
from pathlib import Path

GOLDEN = Path(__file__).resolve().parent.parent / "tests" / "data" / "golden.json"


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:32]


def race_digests(work: Path) -> dict[str, str]:
    """Digest of every data variable of the default race's ``results.nc`` (saved and loaded back)."""
    import numpy as np

    from layline import results, scenario

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        race = scenario.build(scenario.default())
        ds = results.to_dataset(race.run(), race)
    path = work / "results.nc"
    results.save(ds, path)
    back = results.load(path)
    out = {}
    for name in sorted(back.data_vars):
        v = back[name].values
        if v.dtype.kind in "fiub":
            out[name] = _sha(np.ascontiguousarray(v).tobytes())
        else:
            out[name] = _sha(json.dumps([str(x) for x in v.ravel()]).encode())
    return out


def casestudy_digests(work: Path) -> dict[str, str]:
    """Digests of ``layline casestudy``'s JSON payoffs, DMG and tacks per (awa_ref, tws)."""
    from layline.cli import main

    d = work / "casestudy"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rc = main(["casestudy", "-o", str(d)])
    if rc != 0:
        raise SystemExit(f"layline casestudy exited {rc}")
    js = json.loads((d / "casestudy.json").read_text())
    out = {}
    for e in js["combinations"]:
        key = f"awa{e['awa_ref_deg']:g}_tws{e['tws_ms']:g}"
        for part in ("payoff", "dmg_m", "tacks"):
            out[f"{key}.{part}"] = _sha(json.dumps(e[part], sort_keys=True).encode())
    return out


def polar_digest(work: Path) -> dict[str, str]:
    """Digest of the CSV ``layline polar yd41 -o FILE`` writes."""
    from layline.cli import main

    p = work / "yd41.csv"
    rc = main(["polar", "yd41", "-o", str(p)])
    if rc != 0:
        raise SystemExit(f"layline polar exited {rc}")
    return {"yd41.csv": _sha(p.read_bytes())}


def compute() -> dict[str, dict[str, str]]:
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        return {"race": race_digests(work), "casestudy": casestudy_digests(work), "polar": polar_digest(work)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help=f"rewrite {GOLDEN.name}")
    args = ap.parse_args(argv)
    now = compute()
    if args.write:
        tmp = GOLDEN.with_suffix(".tmp")
        tmp.write_text(json.dumps(now, indent=1, sort_keys=True) + "\n")
        tmp.replace(GOLDEN)
        sys.stdout.write(f"wrote {GOLDEN}\n")
        return 0
    old = json.loads(GOLDEN.read_text())
    diff = [f"{g}.{k}" for g in now for k in set(now[g]) | set(old.get(g, {}))
            if now[g].get(k) != old.get(g, {}).get(k)]
    sys.stdout.write(json.dumps({"changed": sorted(diff)}, indent=1) + "\n")
    return 1 if diff else 0


if __name__ == "__main__":
    raise SystemExit(main())
