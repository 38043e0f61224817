"""The case study's Markdown report: the tables, the criteria, the checks and findings computed from the numbers.

Every sentence of the findings is generated from ``casestudy``'s output (payoffs, tacks, criteria,
the seed's tables and the measured tack cost), so it changes when the results do: which
alternative each criterion ranks first and second, whether A2 is above A3 in S4 (seed §6.3),
how often each alternative tacks, where ours and the seed's tables differ and by how much. The
setup paragraph is read from the experiment. Nothing here sails or draws.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from layline.experiment.design import n_runs
from layline.experiment.schema import Experiment

__all__ = ["case_study_findings", "case_study_report"]

_CRITERIA_SHOWN = ("maximin", "maximax", "average", "expected_value", "hurwicz", "minimax_regret", "dominance")


def _fmt_row(vals) -> str:
    return " | ".join(f"{v:.2f}" for v in vals)


def _tag(e: dict) -> str:
    return f"awa_ref {e['awa_ref_deg']:g}°/tws {e['tws_ms']:g}"


def _across(pairs: Sequence[tuple[str, str]], n: int) -> str:
    """``what`` for each combination (tag, what), said once when they all agree."""
    whats = [w for _, w in pairs]
    if len(set(whats)) == 1:
        return f"{whats[0]} in {'all ' if n > 1 else ''}{n} combination{'s' if n != 1 else ''}"
    return "; ".join(f"{w} ({t})" for t, w in pairs)


def _range(values, fmt: str = ".0f", unit: str = "") -> str:
    v = [float(x) for x in values]
    lo, hi = min(v), max(v)
    return f"{lo:{fmt}}{unit}" if f"{lo:{fmt}}" == f"{hi:{fmt}}" else f"{lo:{fmt}}–{hi:{fmt}}{unit}"


def _setup(out: dict, exp: Experiment | None) -> list[str]:
    if exp is None:
        return ["# The seed's case study (§6) in layline", "", f"{len(out['combinations'])} factor combinations.", ""]
    boat = exp.base_scenario["boats"][0]
    st = boat.get("strategy", {}) if isinstance(boat.get("strategy"), dict) else {}
    wind = exp.base_scenario.get("wind", {})
    course = exp.base_scenario.get("course", {})
    p = exp.payoff
    first = exp.outcomes[0].wind.get("components", [{}])[0].get("changes", [{}])[0]
    alts = ", ".join(f"{a} {lab}" for a, lab in out.get("alternative_labels", {}).items())
    return [
        "# The seed's case study (§6) in layline",
        "",
        f"Scarponi, Shenoi, Turnock, Conti, §6 and Appendix A, re-sailed with our {boat['yacht']} model and "
        f"automatic crew: {boat.get('start', {}).get('tack', 'port')} tack at the VPP equilibrium in a wind from "
        f"{wind.get('twd_deg', 0.0):g}°, a {first.get('dtwd_deg', 0.0):+g}° shift at t0 = "
        f"{first.get('time_s', p.t0_s):g} s, outcomes {', '.join(o.name for o in exp.outcomes)}, alternatives "
        f"{alts}, stop at {p.t_end_s:g} s; payoff by eq. 6 from the distance made good toward the mark "
        f"({course.get('leg_nm', 0.0):g} nm upwind) over {p.t0_s:g}–{p.t_end_s:g} s, DMG* = u0 × "
        f"{p.dmg_ref_s:g} s with u0 the surge speed at t = 0. The navigator tacks on any later header of "
        f"{st.get('header_deg', 0.0):g}° or more, reaction {st.get('reaction_s', 0.0):g} s, direction filter "
        f"{st.get('twd_filter_s', 0.0):g} s. {n_runs(exp)} runs in one batch; `casestudy.json` has every "
        "number, the tack times and all criteria.",
        "",
    ]


def _seed_ev(rows: dict, probabilities: Sequence[float]) -> list[tuple[str, float]]:
    ev = {a: sum(p * v for p, v in zip(probabilities, r, strict=True)) for a, r in rows.items()}
    return sorted(ev.items(), key=lambda kv: -kv[1])


def case_study_report(out: dict, exp: Experiment | None = None, figs: Sequence[str] = ()) -> str:
    """The Markdown report of ``casestudy``'s output ``out``; ``figs``: figure files to show."""
    labels = out.get("alternative_labels", {})
    L = _setup(out, exp)
    for e in out["combinations"]:
        ref_s = exp.payoff.dmg_ref_s if exp is not None and exp.payoff.dmg_ref_s else 600.0
        L += [
            f"## awa_ref = {e['awa_ref_deg']:g}°, tws = {e['tws_ms']:g} m/s (seed {e['seed']['table']})",
            "",
            f"u0 = {e['u0_ms']:.3f} m/s, DMG* = {ref_s * e['u0_ms']:.0f} m.",
            "",
            "| | ours " + " | ".join(e["outcomes"]) + " | seed " + " | ".join(e["outcomes"])
            + " | ours − seed " + " | ".join(e["outcomes"]) + " |",
            "|---|" + "---:|" * (3 * len(e["outcomes"])),
        ]
        for a in e["alternatives"]:
            L.append(
                f"| {a} {labels.get(a, '')} | {_fmt_row(e['payoff'][a])} | {_fmt_row(e['seed']['payoff'][a])} | "
                + " | ".join(f"{v:+.2f}" for v in e["difference"][a])
                + " |"
            )
        L += [
            "",
            "Tacks (time s): "
            + "; ".join(
                f"{a} {o}: {', '.join(f'{t:g}' for t in e['tacks'][a][o]) or 'none'}"
                for a in e["alternatives"]
                for o in e["outcomes"]
            ),
            "",
            "| criterion | ranking (score) |",
            "|---|---|",
        ]
        cr = e["criteria"]["criteria"]
        for c in _CRITERIA_SHOWN:
            if c in cr:
                ranking = " > ".join(f"{r['alternative']} ({r['score']:.2f})" for r in cr[c]["ranking"])
                L.append(f"| {cr[c]['title']} | {ranking} |")
        seed_ev = _seed_ev(e["seed"]["payoff"], out["probabilities"])
        L += [
            "",
            f"Seed's table under P = {tuple(out['probabilities'])}: "
            + " > ".join(f"{a} ({v:.2f})" for a, v in seed_ev),
            "",
        ]
    chk = out["checks"]
    bad = [k for k, v in chk.items() if v is False]
    L += ["## The seed's findings, checked", "", "| check | result |", "|---|---|"]
    L += [f"| {k} | {v} |" for k, v in chk.items()]
    L += ["", "Failed: " + (", ".join(bad) if bad else "none"), ""]
    L += case_study_findings(out)
    if figs:
        L += ["## Tracks", ""]
        for f in figs:
            L += [f"![{f}]({f})", ""]
    return "\n".join(L) + "\n"


# --- the findings, each computed --------------------------------------------------------------------


def _ranked(e: dict, criterion: str) -> list[str]:
    return [r["alternative"] for r in e["criteria"]["criteria"][criterion]["ranking"]]


def _differences(es: list[dict]) -> list[str]:
    cells = [(e, a, o, v) for e in es for a, row in e["difference"].items() for o, v in zip(e["outcomes"], row)]
    d = np.array([v for *_, v in cells])
    e, a, o, v = cells[int(np.argmax(np.abs(d)))]
    return [
        "## Where and why ours differ",
        "",
        f"Over the {d.size} cells ours − seed is {d.mean():+.2f} payoff points on average (mean |difference| "
        f"{np.abs(d).mean():.2f}); the largest is {v:+.2f}, {a} in {o} at {_tag(e)}. Ours are above the "
        f"seed's in {int(np.sum(d > 0))} cells and below in {int(np.sum(d < 0))}. Eq. 6 is DMG / (u0 × the "
        "reference time): a payoff measures the ground made toward the mark relative to the speed at t = 0, "
        "so it follows how high the boat sails at a given awa_ref and what a tack costs. Ours, measured:",
        "",
    ]


def _tack_cost_table(es: list[dict], tc: dict) -> list[str]:
    L = [
        "| awa_ref | tws m/s | u0 m/s | TWA / AWA at t = 0 (VPP best VMG) | steady TWA at awa_ref | "
        "speed m/s (÷ tws) | VMG m/s | lowest speed in a tack m/s | cost of one tack m (payoff points) |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for e in es:
        r = tc.get((e["awa_ref_deg"], e["tws_ms"]))
        if r is None:
            continue
        L.append(
            f"| {r['awa_ref_deg']:g}° | {r['tws_ms']:g} | {r['u0_ms']:.2f} | "
            f"{r['twa0_deg']:.1f}° / {r['awa0_deg']:.1f}° | {r['twa_deg']:.1f}° | "
            f"{r['speed_ms']:.2f} ({r['speed_ms'] / r['tws_ms']:.2f}) | {r['vmg_ms']:.2f} | "
            f"{r['min_speed_in_tack_ms']:.2f} | {r['tack_cost_m']:+.1f} ({r['tack_cost_payoff']:+.2f}) |"
        )
    return L + [
        "",
        "(Tack cost: a wind blip makes A1 tack at the shift in an otherwise steady wind; the difference of "
        "the distance made good upwind between not tacking and tacking. Negative = the tack gains ground.)",
        "",
    ]


def _pointing(es: list[dict], rows: list[dict]) -> list[str]:
    L = []
    if rows:
        off = [r["twa_deg"] - r["twa0_deg"] for r in rows]
        side = "below" if min(off) > 0 else "above" if max(off) < 0 else "from below to above"
        ratio = [r["speed_ms"] / r["tws_ms"] for r in rows]
        twa0, awa0 = _range(r["twa0_deg"] for r in rows), _range(r["awa0_deg"] for r in rows)
        vmg = _range((r["vmg_ms"] for r in rows), ".2f")
        L.append(
            f"1. **Pointing.** At t = 0 the boat sails the VPP's best-VMG beat: TWA {twa0}°, AWA {awa0}° as the "
            f"masthead instruments read it. Steered to awa_ref on the instruments it sails TWA "
            f"{_range(r['twa_deg'] for r in rows)}°, {_range(np.abs(off))}° {side} its best-VMG angle, at "
            f"{_range(ratio, '.2f')} × the true wind speed (VMG {vmg} m/s)."
        )
    low = []
    for e in es:
        vals = [(v, a, o) for a, row in e["payoff"].items() for o, v in zip(e["outcomes"], row)]
        v, a, o = min(vals)
        low.append((_tag(e), f"{a} in {o}"))
    lead = "   " if L else "1. "
    L.append(f"{lead}The lowest payoff of a combination is {_across(low, len(es))}.")
    return L + [""]


def _out_of_range(es: list[dict]) -> list[str]:
    bad = []
    for e in es:
        for a, row in e["payoff"].items():
            for k, (o, v) in enumerate(zip(e["outcomes"], row)):
                if not 0.0 <= v <= 100.0:
                    bad.append(f"{a} in {o} at {_tag(e)}: {v:.2f} (DMG {e['dmg_m'][a][k]:+.1f} m)")
    if not bad:
        return ["2. **Payoffs in [0, 100]** in every cell: the boat always makes some ground toward the mark.", ""]
    return [
        f"2. **Payoffs outside [0, 100]** in {len(bad)} cells: " + "; ".join(bad) + ". A negative DMG is a boat that "
        "sailed away from the mark over the payoff interval; eq. 6 says so and we do not clip it.",
        "",
    ]


def _a2_a3_in_s4(es: list[dict], out: dict, rows: list[dict]) -> list[str]:
    k = es[0]["outcomes"].index("S4") if "S4" in es[0]["outcomes"] else -1
    ours = [
        (e, e["payoff"]["A2"][k] - e["payoff"]["A3"][k], e["seed"]["payoff"]["A2"][k] - e["seed"]["payoff"]["A3"][k])
        for e in es
    ]
    n = len(es)
    n_ours = sum(d > 0 for _, d, _ in ours)
    n_seed = sum(sd > 0 for _, _, sd in ours)
    held = [_tag(e) for e, d, sd in ours if (d > 0) == (sd > 0)]
    verdict = (
        "reproduced in every combination" if len(held) == n
        else "not reproduced in any combination" if not held
        else f"reproduced at {', '.join(held)} only"
    )
    L = [
        f"3. **A2 against A3 in S4 (§6.3).** The seed has A2 (no tack) above A3 (the delayed tack) in S4 in {n_seed} "
        f"of {n} combinations, ours in {n_ours} of {n}: the seed's ordering is {verdict}. A2 − A3 in S4, ours vs seed: "
        + "; ".join(f"{_tag(e)}: {d:+.2f} vs {sd:+.2f}" for e, d, sd in ours) + "."
    ]
    if rows:
        tc = {(r["awa_ref_deg"], r["tws_ms"]): r for r in rows}
        gains = [(e, d) for e, d, _ in ours if tc.get((e["awa_ref_deg"], e["tws_ms"]), {}).get("tack_cost_m", 0.0) < 0]
        loss = [100.0 * (1.0 - r["min_speed_in_tack_ms"] / r["speed_ms"]) for r in rows]
        L.append(
            f"   A tack gains ground in {len(gains)} of {len(rows)} combinations and costs ground in "
            f"{sum(r['tack_cost_m'] > 0 for r in rows)} (the table above); the boat loses "
            f"{_range(loss)} % of its speed in the turn"
            + (f"; where it gains, A3 is above A2 in S4 in {sum(d < 0 for _, d in gains)} of {len(gains)}."
               if gains else ".")
        )
    ev2 = [(_tag(e), _ranked(e, "expected_value")[1]) for e in es]
    seed2 = [(_tag(e), _seed_ev(e["seed"]["payoff"], out["probabilities"])[1][0]) for e in es]
    L.append(
        f"   Second under expected value: ours {_across(ev2, n)}; the seed's tables {_across(seed2, n)}."
    )
    return L + [""]


def _what_holds(es: list[dict]) -> list[str]:
    n = len(es)
    L = ["4. **The rankings and the tacks.**"]
    for c in ("maximin", "maximax", "average", "expected_value"):
        if all(c in e["criteria"]["criteria"] for e in es):
            title = es[0]["criteria"]["criteria"][c]["title"]
            L.append(f"   {title} ranks {_across([(_tag(e), ' > '.join(_ranked(e, c))) for e in es], n)}.")
    best = [(_tag(e), ", ".join(sorted({e["outcomes"][int(np.argmax(row))] for row in e["payoff"].values()})))
            for e in es]
    L.append(f"   The outcome that gives each alternative its highest payoff: {_across(best, n)}.")
    words = {0: "no tack", 1: "one tack", 2: "two tacks"}
    for a in es[0]["alternatives"]:
        for o in es[0]["outcomes"]:
            said = []
            for e in es:
                t = e["tacks"][a][o]
                said.append((_tag(e), words.get(len(t), f"{len(t)} tacks") + (f" at {', '.join(f'{v:g}' for v in t)} s"
                                                                               if t else "")))
            L.append(f"   {a} in {o}: {_across(said, n)}.")
    return L + [""]


def case_study_findings(out: dict) -> list[str]:
    """The findings section of the report (Markdown lines), every sentence computed from ``out``."""
    es = out["combinations"]
    rows = list(out.get("tack_cost", []))
    tc = {(r["awa_ref_deg"], r["tws_ms"]): r for r in rows}
    L = _differences(es)
    if rows:
        L += _tack_cost_table(es, tc)
    return L + _pointing(es, rows) + _out_of_range(es) + _a2_a3_in_s4(es, out, rows) + _what_holds(es)
