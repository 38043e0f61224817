"""The default race sailed with and without wind shadow (docs/model.md §14.7): who lost in whose lee, and where.

    .venv/bin/python tools/shadow_race_figure.py [-o docs/img/default_race_shadow.png]

Sails the embedded default race twice, alone and with ``[interaction] wind_shadow = true``, prints the
finishing times of both as JSON, and draws the boat that lost most: its two tracks, the stretch where it
sailed in another boat's wake (header over 1°), and the wind it lost over the race.
"""

from __future__ import annotations

import argparse
import json
import math
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from layline import results, scenario  # noqa: E402
from layline.viz.race import draw_course, wind_loss  # noqa: E402
from layline.viz.readout import boat_colors, course_features  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path,
                    default=Path(__file__).resolve().parents[1] / "docs" / "img" / "default_race_shadow.png")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    sc = scenario.default()
    solo_race = scenario.build(sc)
    solo = results.to_dataset(solo_race.run(), solo_race)
    sh = sc.model_copy(update={"interaction": scenario.InteractionSpec(wind_shadow=True)})
    race = scenario.build(sh)
    ds = results.to_dataset(race.run(), race)
    names = [str(n) for n in ds["boat"].values]
    t_solo = solo["finish_time"].values[0]
    t_sh = ds["finish_time"].values[0]
    table = {n: {"alone_s": round(float(a), 1), "wind_shadow_s": round(float(b), 1), "change_s": round(float(b - a), 1),
                 "status": str(ds["status"].values[0, i])} for i, (n, a, b) in enumerate(zip(names, t_solo, t_sh))}
    order_solo = [names[i] for i in np.argsort(t_solo)]
    order_sh = [names[i] for i in np.argsort(t_sh)]
    lost = wind_loss(ds)
    worst = max(names, key=lambda n: table[n]["change_s"])
    b = names.index(worst)
    h = lost[worst]["header"]
    src = lost[worst]["disturber"]
    t = ds["time"].values
    in_wake = np.isfinite(h) & (h > math.radians(1.0))
    culprits = {}
    for k in np.flatnonzero(in_wake):
        if np.isfinite(src[k]) and src[k] >= 0:
            culprits[names[int(src[k])]] = culprits.get(names[int(src[k])], 0) + 1
    fig = Figure(figsize=(13.0, 6.5), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2, width_ratios=[1.0, 1.3])
    d = ds.isel(run=0)
    draw_course(ax1, course_features(ds))
    col = boat_colors(d)
    for i, n in enumerate(names):
        ax1.plot(d["x"].values[i], d["y"].values[i], color=col[i], lw=0.6 if n != worst else 1.6,
                 alpha=0.6 if n != worst else 1.0, label=n)
    s0 = solo.isel(run=0)
    ax1.plot(s0["x"].values[b], s0["y"].values[b], color=col[b], lw=1.0, ls=":", label=f"{worst} alone")
    xw = np.where(in_wake, d["x"].values[b], np.nan)
    yw = np.where(in_wake, d["y"].values[b], np.nan)
    ax1.plot(xw, yw, color="k", lw=4.0, alpha=0.35, label=f"{worst} headed > 1° by a wake")
    ax1.set_aspect("equal")
    ax1.set_xlabel("east [m]")
    ax1.set_ylabel("north [m]")
    ax1.legend(fontsize="x-small", loc="lower right")
    ax1.set_title(f"default race with wind shadow: {worst} finishes {table[worst]['change_s']:+.0f} s later than "
                  "alone", fontsize=9)
    tm = t / 60.0
    ax2.plot(tm, np.degrees(h), color=col[b], lw=0.9, label="header on its tack [°]")
    ax2.plot(tm, 100 * lost[worst]["loss"], color="k", lw=0.7, label="VMG lost, estimate [%]")
    for n, c in sorted(culprits.items(), key=lambda kv: -kv[1]):
        j = names.index(n)
        mask = in_wake & (src == j)
        ax2.fill_between(tm, 0, np.where(mask, np.degrees(h), np.nan), color=col[j], alpha=0.35,
                         label=f"in {n}'s wake ({c} s)")
    ax2.set_xlabel("time since the start signal [min]")
    ax2.grid(True, lw=0.3, alpha=0.5)
    ax2.legend(fontsize="x-small")
    ax2.set_title(f"{worst}: the wind it lost, and whose wake it was", fontsize=9)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.output.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=100)
    tmp.replace(args.output)
    print(json.dumps({"finish": table, "order_alone": order_solo, "order_wind_shadow": order_sh,
                      "worst": worst, "seconds_in_wakes_by_source": culprits,
                      "statuses": sorted({v["status"] for v in table.values()})}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
