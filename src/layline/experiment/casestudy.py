"""The seed's case study (Scarponi et al. §6, Appendix A): its experiment, the seed's tables, payoffs, checks, tracks.

``casestudy`` sails the 48 runs (:func:`case_study_experiment`), decides each factor combination's
payoff matrix under the seed's probabilities, checks the seed's findings on our numbers
(:func:`case_study_checks`) and, with an output directory, writes ``casestudy.json`` and the
Markdown report (:mod:`layline.experiment.casestudy_report`). This is layer 4: the figures (the
seed's Figs 6-7) are drawn by a ``figures`` function the caller passes, e.g.
:func:`layline.viz.casestudy.case_study_figures`, from the tracks :func:`case_study_tracks` sails.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from layline.decision import PayoffMatrix, decide_all
from layline.events import EV_TACK
from layline.experiment.assembly import ExperimentResult, run_experiment
from layline.experiment.batch import sail
from layline.experiment.casestudy_report import case_study_report
from layline.experiment.design import design, n_runs
from layline.experiment.schema import Experiment, experiment_from_dict
from layline.files import write_text
from layline.yacht import dynamics as dyn

#: The seed paper's payoff matrices (Scarponi, Shenoi, Turnock, Conti; §6.2 Table 3 and Appendix A
#: Tables 4–6), keyed by (awa_ref [deg], tws [m/s]); rows A1 tack, A2 do not tack, A3 delay tack;
#: columns S1–S4. Table 6's caption is lost in our copy of the paper: by the order of Appendix A
#: (25/4, 25/6, 30/4, then 30/6) it is awa_ref = 30°, tws = 6 m/s.
SEED_TABLES: dict[tuple[float, float], dict] = {
    (25.0, 4.0): {
        "table": "Table 3",
        "rows": {
            "A1": [62.47, 72.94, 51.77, 58.77],
            "A2": [34.69, 66.67, 47.29, 55.80],
            "A3": [59.88, 69.71, 48.43, 55.45],
        },
    },
    (25.0, 6.0): {
        "table": "Table 4",
        "rows": {
            "A1": [80.84, 88.92, 70.72, 76.56],
            "A2": [55.19, 83.04, 66.98, 74.54],
            "A3": [76.61, 84.79, 66.40, 72.23],
        },
    },
    (30.0, 4.0): {
        "table": "Table 5",
        "rows": {
            "A1": [42.60, 55.16, 28.95, 37.15],
            "A2": [9.67, 47.62, 24.01, 34.25],
            "A3": [38.83, 51.42, 25.16, 33.36],
        },
    },
    (30.0, 6.0): {
        "table": "Table 6",
        "rows": {
            "A1": [69.22, 80.38, 56.28, 63.23],
            "A2": [37.97, 72.83, 52.26, 61.94],
            "A3": [63.70, 74.92, 50.73, 57.67],
        },
    },
}
CASE_STUDY_P = (0.05, 0.12, 0.15, 0.68)  # seed §6.3, a high-dispersion distribution over S1–S4
#: The seed's track figures: (file, factor combination (awa_ref, tws indices), outcome, alternatives, title).
CASE_FIGURES = (
    ("fig6_S2_A1_A2.png", (0, 0), "S2", ("A1", "A2"), "seed Fig. 6"),
    ("fig7_S4_A2_A3.png", (0, 1), "S4", ("A2", "A3"), "seed Fig. 7"),
)
CASE_ALTERNATIVES = {
    "A1": ("tack", "tack immediately"),
    "A2": ("ignore", "do not tack"),
    "A3": ("delay", "delay the tack by 60 s"),
}


def case_study_experiment() -> Experiment:
    """The seed's §6.1 as an experiment: acc-v5 on port in a northerly, +10° header at 200 s, S1–S4, 800 s.

    Navigator: reaction 0 s and no TWD filter (the seed's navigator reacts at once to a step), a
    header threshold of 9.5° so that a step of exactly 10° counts as "10° or more" whatever the
    rounding; the first header at or after 200 s is answered by the alternative. The mark is 10 nm
    upwind, so no layline is reached in 800 s; DMG toward it from 200 s to 800 s, DMG* = u0 x 600 s.
    """
    from layline.wind.spec import case_study_wind

    outcomes = []
    for k in range(1, 5):
        spec = case_study_wind(k, 4.0, 0.0)
        comps = [c.model_dump(mode="json", exclude_defaults=True) | {"kind": c.kind} for c in spec.components]
        outcomes.append({"name": f"S{k}", "wind": {"components": comps}, "probability": CASE_STUDY_P[k - 1]})
    data = {
        "name": "seed-case-study",
        "description": "Scarponi et al. §6: tack, do not tack or delay on a 10 degree header",
        "base": {
            "name": "case-study",
            "simulation": {"dt_s": 0.05, "duration_s": 800.0, "record_interval_s": 1.0, "seed": 1},
            "wind": {"tws_ms": 4.0, "twd_deg": 0.0},
            "course": {"kind": "upwind_beat", "leg_nm": 10.0},
            "boats": [
                {
                    "name": "acc",
                    "yacht": "acc-v5",
                    "start": {"tack": "port"},
                    "strategy": {
                        "kind": "case-study",
                        "header_deg": 9.5,
                        "reaction_s": 0.0,
                        "twd_filter_s": 0.0,
                        "override_after_s": 200.0,
                        "override_delay_s": 60.0,
                    },
                }
            ],
        },
        "factors": [
            {"name": "awa_ref_deg", "field": "boats.*.strategy.awa_up_deg", "levels": [25.0, 30.0]},
            {"name": "tws_ms", "field": "wind.tws_ms", "levels": [4.0, 6.0]},
        ],
        "alternatives": [{"name": a, "overrides": {"strategy.override": v[0]}} for a, v in CASE_ALTERNATIVES.items()],
        "outcomes": outcomes,
        "payoff": {"kind": "dmg_eq6", "t0_s": 200.0, "t_end_s": 800.0, "dmg_ref_s": 600.0},
    }
    return experiment_from_dict(data, where="case study")


def case_study_tack_cost(exp: Experiment | None = None) -> list[dict]:
    """What one tack costs in our simulation, per factor combination of the case study.

    A wind "blip" (+10° at 200 s, back at 200.3 s) makes A1 tack at 200 s and A2 not; afterwards the
    wind is the same steady northerly for both, on mirror-image tacks, so the difference of their
    distances made good upwind (north) over 200–800 s is the tack's cost (positive: the tack loses).
    Also the steady close-hauled state at 199 s and the lowest speed in the tack.
    """
    from layline.kernel.record import TRACK_VARS

    exp = exp or case_study_experiment()
    d = exp.model_dump(mode="json")
    d["base"] = exp.base_scenario
    d["outcomes"] = [
        {
            "name": "blip",
            "wind": {
                "components": [
                    {
                        "kind": "schedule",
                        "changes": [
                            {"time_s": 200.0, "dtwd_deg": 10.0},
                            {"time_s": 200.3, "dtwd_deg": -10.0},
                        ],
                    }
                ]
            },
        }
    ]
    d["alternatives"] = [a for a in d["alternatives"] if a["name"] in ("A1", "A2")]
    e2 = experiment_from_dict(d, where="tack cost")
    _, outputs = sail(e2, range(n_runs(e2)), record_s=1.0)
    v = {n: i for i, n in enumerate(TRACK_VARS)}
    rows: dict[tuple, dict] = {}
    for out, runs in outputs:
        for rs, b in runs:
            tr = out.traj[b]
            key = tuple(f.levels[j] for f, j in zip(e2.factors, rs.combo, strict=True))
            r = rows.setdefault(key, {"awa_ref_deg": float(key[0]), "tws_ms": float(key[1])})
            dy = float(tr[dyn.IY, 800] - tr[dyn.IY, 200])
            if rs.alternative == 0:
                r["dy_tack_m"] = dy
                r["min_speed_in_tack_ms"] = float(np.nanmin(tr[v["u"], 200:260]))
            else:
                r["dy_no_tack_m"] = dy
                r["twa_deg"] = abs(float(np.degrees(tr[v["twa"], 199])))
                r["speed_ms"] = float(tr[v["u"], 199])
                r["vmg_ms"] = float(tr[v["vmg"], 199])
                r["u0_ms"] = float(tr[v["u"], 0])
                r["twa0_deg"] = abs(float(np.degrees(tr[v["twa"], 0])))
                r["awa0_deg"] = abs(float(np.degrees(tr[v["awa_inst"], 0])))  # what the helmsman steers by
    for r in rows.values():
        r["tack_cost_m"] = r["dy_no_tack_m"] - r["dy_tack_m"]
        r["tack_cost_payoff"] = 100.0 * r["tack_cost_m"] / (600.0 * r["u0_ms"])
    return list(rows.values())


def case_study_tracks(exp: Experiment | None = None) -> list[dict]:
    """The tracks of the seed's Figs 6-7 (``CASE_FIGURES``), sailed again with a record every second.

    One dict per figure: ``file``, ``title``, ``outcome``, ``awa_ref_deg``, ``tws_ms``, ``shifts_s``
    (the times of the outcome's wind steps) and ``tracks``: per alternative ``alternative``,
    ``label``, ``t`` [s], ``x``, ``y`` [m] (course frame) and ``tacks_s`` (its tack times).
    """
    exp = exp or case_study_experiment()
    alts = [a.name for a in exp.alternatives]
    outs = [o.name for o in exp.outcomes]
    specs = design(exp)

    def run_of(combo, outcome, alt):
        k, a = outs.index(outcome), alts.index(alt)
        return next(rs.index for rs in specs if rs.combo == combo and rs.alternative == a and rs.outcome == k)

    ids = [run_of(combo, o, a) for _, combo, o, pair, _ in CASE_FIGURES for a in pair]
    _, outputs = sail(exp, ids, record_s=1.0)
    tracks = {}
    for out, runs in outputs:
        for rs, b in runs:
            tacks = [t for t, kind, _ in out.events[b] if kind == EV_TACK]
            tracks[rs.index] = (out.time, out.traj[b, dyn.IX], out.traj[b, dyn.IY], tacks)
    panels = []
    for fname, combo, o, pair, title in CASE_FIGURES:
        wind = exp.outcomes[outs.index(o)].wind
        shifts = [c["time_s"] for comp in wind.get("components", []) for c in comp.get("changes", [])]
        rows = []
        for a in pair:
            t, x, y, tacks = tracks[run_of(combo, o, a)]
            rows.append({"alternative": a, "label": CASE_ALTERNATIVES[a][1], "t": t, "x": x, "y": y, "tacks_s": tacks})
        f = exp.factors
        panels.append(
            {
                "file": fname,
                "title": title,
                "outcome": o,
                "awa_ref_deg": float(f[0].levels[combo[0]]),
                "tws_ms": float(f[1].levels[combo[1]]),
                "shifts_s": sorted(shifts),
                "tracks": rows,
            }
        )
    return panels


def _tack_list(ds: xr.Dataset, sel: dict) -> list[float]:
    tt = ds["tack_time"].sel(sel).values.ravel()
    return [round(float(t), 2) for t in tt if np.isfinite(t)]


def case_study_entry(
    awa_ref_deg: float, tws_ms: float, m: PayoffMatrix, u0_ms: float, dmg_m: dict, tacks: dict
) -> dict:
    """One factor combination of the case study as ``casestudy.json`` holds it: our payoffs (rounded),
    u0, DMG and tacks as given, the seed's table beside ours and the difference, and every criterion
    of :func:`layline.decision.decide_all` under the seed's probabilities ``CASE_STUDY_P``."""
    seed = SEED_TABLES[(float(awa_ref_deg), float(tws_ms))]
    return {
        "awa_ref_deg": float(awa_ref_deg),
        "tws_ms": float(tws_ms),
        "alternatives": list(m.alternatives),
        "outcomes": list(m.outcomes),
        "payoff": {a: [round(float(v), 4) for v in m.values[i]] for i, a in enumerate(m.alternatives)},
        "u0_ms": float(u0_ms),
        "dmg_m": dmg_m,
        "tacks": tacks,
        "seed": {"table": seed["table"], "payoff": seed["rows"]},
        "difference": {
            a: [round(float(v) - s, 2) for v, s in zip(m.values[i], seed["rows"][a], strict=True)]
            for i, a in enumerate(m.alternatives)
        },
        "criteria": decide_all(m, CASE_STUDY_P).to_dict(),
    }


def case_study_summary(entries: Sequence[dict], experiment: str = "seed-case-study") -> dict:
    """What ``casestudy`` returns without its files: the entries, the probabilities, the alternatives'
    labels and the checks."""
    return {
        "experiment": experiment,
        "probabilities": list(CASE_STUDY_P),
        "alternative_labels": {a: label for a, (_, label) in CASE_ALTERNATIVES.items()},
        "combinations": list(entries),
        "checks": case_study_checks(entries),
    }


def casestudy(
    out_dir: str | Path | None = None,
    result: ExperimentResult | None = None,
    figures: Callable[[list[dict], Path], list[str]] | None = None,
) -> dict:
    """The seed's case study (§6): payoffs, criteria, tacks; with ``out_dir`` also the JSON and the report.

    ``result``: the sailed experiment (default: sail :func:`case_study_experiment`). With ``out_dir``
    the tack cost is measured (:func:`case_study_tack_cost`), ``casestudy.json`` and ``casestudy.md``
    are written, and ``figures(case_study_tracks(exp), out_dir)`` (when given) draws the figures and
    returns their file names, which the report shows.
    """
    res = result if result is not None else run_experiment(case_study_experiment())
    exp = res.experiment
    ds = res.dataset
    entries = []
    for (awa, tws), m in res.matrices.items():
        sel = {"awa_ref_deg": awa, "tws_ms": tws}
        tacks = {
            a: {o: _tack_list(ds, {**sel, "alternative": a, "run_outcome": o}) for o in m.outcomes}
            for a in m.alternatives
        }
        dmg = {
            a: [round(float(v), 2) for v in ds["dmg"].sel({**sel, "alternative": a}).values[:, 0]]
            for a in m.alternatives
        }
        entries.append(case_study_entry(awa, tws, m, float(ds["u0"].sel(sel).values[0, 0, 0]), dmg, tacks))
    out = case_study_summary(entries, exp.name)
    if out_dir is not None:
        d = Path(out_dir)
        figs = list(figures(case_study_tracks(exp), d)) if figures is not None else []
        out["tack_cost"] = case_study_tack_cost(exp)
        write_text(d / "casestudy.json", json.dumps(out, indent=1, allow_nan=False), "the case study's JSON")
        write_text(d / "casestudy.md", case_study_report(out, exp, figs), "the case study's report")
        out["files"] = [str(d / "casestudy.json"), str(d / "casestudy.md")] + [str(d / f) for f in figs]
    return out


def case_study_checks(entries: Sequence[dict]) -> dict:
    """The seed's findings (§6.2–6.3) checked on our tables: each True or False, with what was found."""
    chk = {}
    for e in entries:
        tag = f"awa{e['awa_ref_deg']:g}_tws{e['tws_ms']:g}"
        crit = e["criteria"]["criteria"]
        for c in ("maximin", "maximax", "average"):
            rk = [r["alternative"] for r in crit[c]["ranking"]]
            chk[f"{tag}.{c}.A1_first_A3_second"] = rk[:2] == ["A1", "A3"]
        rk = [r["alternative"] for r in crit["expected_value"]["ranking"]]
        chk[f"{tag}.expected_value.ranking"] = "".join(a[1] for a in rk)
        vals = [v for row in e["payoff"].values() for v in row]
        chk[f"{tag}.payoffs_in_0_100"] = all(0.0 <= v <= 100.0 for v in vals)
        t = e["tacks"]
        chk[f"{tag}.A1_S2_one_tack"] = len(t["A1"]["S2"]) == 1
        chk[f"{tag}.A2_S2_tacks_at_320"] = len(t["A2"]["S2"]) == 1 and abs(t["A2"]["S2"][0] - 320.0) < 1.0
        chk[f"{tag}.A3_S4_two_tacks"] = len(t["A3"]["S4"]) == 2
        chk[f"{tag}.A2_S4_no_tack"] = len(t["A2"]["S4"]) == 0
        chk[f"{tag}.S2_best_outcome_each_row"] = all(row.index(max(row)) == 1 for row in e["payoff"].values())
        chk[f"{tag}.A2_above_A3_in_S4"] = e["payoff"]["A2"][3] > e["payoff"]["A3"][3]
    return chk
