"""The debrief of a session: each decision against its alternatives, payoff matrices, gains, the sailor's habits.

The seed's closing proposal (§7: "interactive races could be set up and human choices recorded in order
to provide a feedback on gains and losses due to personal decision-making schemata"), DESIGN §12. For
each decision of the session with a snapshot (every prompt, answered or timed out, and every tack,
gybe or layline call the sailor ordered unasked), ``debrief_session``

1. sails the alternatives (``debrief.fork``): the sailor's choice, the automatic crew's, and the kind's
   own (``debrief.kinds``: tack now, tack in 60 s, hold), each as "this order, then the automatic crew",
   to the horizon: the next mark (the time the sailor's boat took to reach it; ``horizon_s`` when it
   never did) or ``horizon_s`` seconds;
2. in the known wind and in K futures of the scenario's stochastic wind drawn from that moment on
   (``wind.future``), the same K futures for every alternative (common random numbers);
3. measures the distance made good toward the mark over the horizon, DMG [m], and the seed's eq. 6
   payoff ``100 DMG / DMG*`` with ``DMG* = u_ref x horizon`` (u_ref: the boat's surge speed at the
   decision, or at the start, the case study's ``u0``, with ``reference = "start"``);
4. builds the payoff matrix alternatives x (known, F1..FK) (``decision.PayoffMatrix``), runs every
   criterion on the futures (equal probabilities; on the known wind alone when the wind has no random
   part) and reports each alternative's metres and seconds against the best (seconds: the metres at the
   best alternative's speed made good) and against the sailor's choice;
5. sums up the sailor's habits against the automatic crew's: agreement, metres per decision lost
   against the best (known wind and expected over the futures), how much later than the crew the
   sailor tacked when the crew would have tacked at once, how long the sailor took to answer.

Alternatives with the same effective order are sailed once and share a row of the matrix.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import asdict, dataclass

import numpy as np

from layline import __version__
from layline.crew.strategy import P_CLEAR_AIR, P_TACK_ON_HEADERS
from layline.debrief.fork import dmg_toward_mark, sail_forks
from layline.debrief.kinds import CREW, kind_of, order_from_json
from layline.debrief.session import Session, command_from_json
from layline.decision import PayoffMatrix, decide_all, payoff_dmg
from layline.errors import ConfigError
from layline.events import DEC_CLEAR_AIR, DEC_HEADER, DEC_NONE, ST_RACING
from layline.wind.future import future_wind, is_stochastic
from layline.yacht import dynamics as dyn

DEBRIEF_FORMAT = "layline-debrief"
MIN_HORIZON_S = 30.0


@dataclass(frozen=True)
class DebriefSettings:
    """How the debrief sails: ``futures`` K wind futures (0: the known wind only), the ``horizon``
    ("mark" or "seconds") and ``horizon_s``, the DMG* speed ``reference`` ("decision" or "start"), the
    seed of the futures (None: the scenario's)."""

    futures: int = 20
    horizon: str = "mark"
    horizon_s: float = 600.0
    reference: str = "decision"
    seed: int | None = None

    def __post_init__(self):
        if not (isinstance(self.futures, int) and 0 <= self.futures <= 1000):
            raise ConfigError(f"futures = {self.futures!r}: expected a whole number from 0 to 1000")
        if self.horizon not in ("mark", "seconds"):
            raise ConfigError(f"horizon = {self.horizon!r}: expected 'mark' or 'seconds'")
        if not (math.isfinite(self.horizon_s) and MIN_HORIZON_S <= self.horizon_s <= 86400.0):
            raise ConfigError(f"horizon_s = {self.horizon_s!r}: expected {MIN_HORIZON_S:g} to 86400 seconds")
        if self.reference not in ("decision", "start"):
            raise ConfigError(f"reference = {self.reference!r}: expected 'decision' or 'start'")


def _effective(order, pending: int, navp: np.ndarray) -> str:
    """What an order does at this decision, to sail equal orders once: "tack", "layline", "ignore" or
    "delay:s"."""
    if isinstance(order, tuple):
        return f"delay:{float(order[1]):g}"
    if order in ("tack", "gybe"):
        return "tack"
    if order == "layline":
        return "layline"  # the tack and no other before the mark: not "tack now" (debrief.fork)
    if order == "rule":
        if pending == DEC_NONE:
            return "ignore"  # unasked: the crew would have done nothing here
        if pending == DEC_HEADER and navp[P_TACK_ON_HEADERS] == 0.0:
            return "ignore"
        if pending == DEC_CLEAR_AIR and navp[P_CLEAR_AIR] == 0.0:
            return "ignore"
        return "tack"
    return "ignore"


def _alternatives(entry: dict, prompted: bool) -> list[tuple[str, str, object]]:
    """(key, label, order) of a decision: the sailor's, the crew's, then the kind's own."""
    kind = kind_of(entry["kind"]) if prompted else kind_of("command")
    if prompted:
        mine = order_from_json(entry["order"], f"decision {entry.get('seq')}: order")
    else:
        mine = command_from_json(entry["order"], f"decision {entry.get('seq')}: order")
    label = entry.get("chosen_label") or str(entry.get("chosen") or mine)
    alts = [("sailor", f"your choice ({label})", mine), ("crew", "the automatic crew's", CREW.order)]
    alts += [(o.key, o.label.lower(), o.order) for o in kind.alternatives]
    return alts


def _horizon(settings: DebriefSettings, ds, b: int, t0: float, tg: int) -> tuple[float, str]:
    """The horizon [s] from t0: to the next mark as the sailor sailed it, or ``horizon_s``."""
    if settings.horizon == "mark" and ds is not None and "passing_time" in ds:
        pt = ds["passing_time"].values[0, b]
        if 0 <= tg < pt.size and np.isfinite(pt[tg]) and pt[tg] > t0:
            return max(float(pt[tg]) - t0, MIN_HORIZON_S), "next mark"
    return settings.horizon_s, f"{settings.horizon_s:g} s"


def _tack_times(ds, b: int) -> np.ndarray:
    if ds is None or "event_kind" not in ds:
        return np.zeros(0)
    kinds = ds["event_kind"].values.astype(str)
    sel = (ds["event_boat"].values == b) & np.isin(kinds, ["tack", "gybe"])
    return np.sort(ds["event_time"].values[sel].astype(float))


def _round(v, d=2):
    return None if v is None or not math.isfinite(v) else round(float(v), d)


def debrief_decision(race, session: Session, entry: dict, b: int, settings: DebriefSettings, ds=None) -> dict:
    """The debrief of one decision (see the module docstring): a JSON-ready dict, with the known-wind
    tracks of the alternatives under ``tracks``."""
    snap = session.snapshot(entry)
    if snap.Y.shape[0] != len(race.boats):
        raise ConfigError(f"{session.root}: decision {entry.get('seq')}: its snapshot has {snap.Y.shape[0]} boats, "
                          f"the scenario {len(race.boats)}")
    pending = int(snap.PENDING[b])
    prompted = pending != DEC_NONE
    t0 = float(snap.STEP[b]) * race.dt
    h, h_what = _horizon(settings, ds, b, t0, int(snap.TG[b]))
    t_end = min(t0 + h, race.duration)
    base = {"seq": entry.get("seq"), "t": _round(t0, 2), "step": int(snap.STEP[b]), "kind": entry["kind"],
            "chosen": entry.get("chosen"), "by": entry.get("by"), "offered": entry.get("offered")}
    if t_end - t0 < 1.0 or snap.STATUS[b] != ST_RACING:
        return {**base, "skipped": "no time left to sail before the race's end"}
    alts = _alternatives(entry, prompted)
    navp = race.boats[b].nav
    eff = [_effective(o, pending, navp) for _, _, o in alts]
    uniq = list(dict.fromkeys(eff))
    orders = [alts[eff.index(u)][2] for u in uniq]
    field = race.wind[race.boats[b].wind_index]
    k_fut = settings.futures if is_stochastic(field) else 0
    seed = settings.seed if settings.seed is not None else int(race.scenario.simulation.seed)
    pts = [(float(snap.Y[r, dyn.IX]), float(snap.Y[r, dyn.IY])) for r in range(snap.Y.shape[0])
           if snap.STATUS[r] == ST_RACING]
    futures = [future_wind(field, t0, np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(
        18, int(entry.get("seq") or 0), k))), points=pts) for k in range(k_fut)]
    snooze = float(session.settings.get("snooze_s", 30.0))
    kind = entry["kind"] if prompted else None
    known = sail_forks(race, snap, b, orders, [field], t_end, record=True, kind=kind, snooze_s=snooze)
    dmg = np.zeros((len(uniq), 1 + k_fut))
    for u in range(len(uniq)):
        dmg[u, 0] = dmg_toward_mark(race, snap, b, *known.position(u, 0))
    if k_fut:
        fut = sail_forks(race, snap, b, orders, futures, t_end, record=False, kind=kind, snooze_s=snooze)
        for u in range(len(uniq)):
            for k in range(k_fut):
                dmg[u, 1 + k] = dmg_toward_mark(race, snap, b, *fut.position(u, k))
    span = t_end - t0
    u0 = float(race.boats[b].state[dyn.IU])
    u_ref = u0 if settings.reference == "start" else float(snap.Y[b, dyn.IU])
    if not (u_ref > 0.2):
        u_ref = max(u0, 0.2)
    dmg_ref = u_ref * span
    pay = payoff_dmg(dmg, dmg_ref)
    labels = []
    for u in uniq:
        names = [label for (key, label, _), e in zip(alts, eff, strict=True) if e == u]
        labels.append(" = ".join(dict.fromkeys(names)))
    outcomes = ["known"] + [f"F{k + 1}" for k in range(k_fut)]
    matrix = PayoffMatrix.from_rows(outcomes, {lab: pay[i] for i, lab in enumerate(labels)},
                                    name=f"decision {entry.get('seq')} at {t0:.0f} s")
    if k_fut:
        crit_m = PayoffMatrix.from_rows(outcomes[1:], {lab: pay[i, 1:] for i, lab in enumerate(labels)},
                                        name=matrix.name + " (futures)")
        crit = decide_all(crit_m, [1.0 / k_fut] * k_fut)
    else:
        crit_m = PayoffMatrix.from_rows(["known"], {lab: pay[i, :1] for i, lab in enumerate(labels)},
                                        name=matrix.name)
        crit = decide_all(crit_m, [1.0])
    best = dmg.max(axis=0)  # per wind
    v_best = np.where(best / span > 0.05, best / span, u_ref)  # the best's speed made good [m/s]
    rows = []
    mine = uniq.index(eff[0])
    for (key, label, order), e in zip(alts, eff, strict=True):
        u = uniq.index(e)
        d = dmg[u]
        r = {"key": key, "label": label, "order": list(order) if isinstance(order, tuple) else order,
             "row": labels[u], "dmg_m": _round(d[0]), "payoff": _round(pay[u, 0], 3),
             "vs_best_m": _round(d[0] - best[0]), "vs_best_s": _round((d[0] - best[0]) / v_best[0], 1),
             "vs_sailor_m": _round(d[0] - dmg[mine, 0])}
        if k_fut:
            diff = d[1:] - best[1:]
            r.update({"futures_dmg_m": [_round(v) for v in d[1:]], "expected_dmg_m": _round(d[1:].mean()),
                      "expected_payoff": _round(pay[u, 1:].mean(), 3), "expected_vs_best_m": _round(diff.mean()),
                      "expected_vs_best_s": _round((diff / v_best[1:]).mean(), 1),
                      "expected_vs_sailor_m": _round((d[1:] - dmg[mine, 1:]).mean())})
        rows.append(r)
    tracks = []
    for u, lab in enumerate(labels):
        t, x, y = known.track(u, 0)
        tracks.append({"row": lab, "t": [round(float(v), 1) for v in t], "x": [round(float(v), 1) for v in x],
                       "y": [round(float(v), 1) for v in y]})
    ev = crit.to_dict()
    return {
        **base,
        "prompted": prompted,
        "horizon": h_what,
        "horizon_s": _round(span, 2),
        "t_end": _round(t_end, 2),
        "u_ref_ms": _round(u_ref, 4),
        "dmg_ref_m": _round(dmg_ref, 3),
        "futures": k_fut,
        "alternatives": rows,
        "best_known": labels[int(np.argmax(dmg[:, 0]))],
        "best_expected": ev["criteria"].get("expected_value", {}).get("chosen", [None])[0],
        "matrix": matrix.to_dict(),
        "criteria": {k: {"chosen": v["chosen"], "ranking": v["ranking"]} for k, v in ev["criteria"].items()},
        "dmg_m": {lab: [float(v) for v in dmg[i]] for i, lab in enumerate(labels)},
        "start": {"x": _round(float(snap.Y[b, dyn.IX]), 1), "y": _round(float(snap.Y[b, dyn.IY]), 1)},
        "tracks": tracks,
    }


def _mean(v):
    v = [x for x in v if x is not None]
    return _round(float(np.mean(v)), 2) if v else None


def _lost(v) -> str:
    """A loss (a non-positive difference to the best) as a positive number of one decimal."""
    return f"{abs(min(v or 0.0, 0.0)):.1f}"


def habits(decisions: list[dict], tacks: np.ndarray) -> dict:
    """The sailor's decision habits against the automatic crew's, from the debriefed decisions and the
    times the sailor's boat tacked or gybed in the race."""
    done = [d for d in decisions if "alternatives" in d]
    by = Counter(d.get("by") or "sailor" for d in done)
    chosen = Counter(str(d.get("chosen")) for d in done)

    def alt(d, key):
        return next(a for a in d["alternatives"] if a["key"] == key)

    agree = [alt(d, "sailor")["row"] == alt(d, "crew")["row"] for d in done]
    out = {
        "decisions": len(done),
        "by": dict(by),
        "chosen": dict(chosen),
        "agreement_with_crew": _round(float(np.mean(agree)), 3) if agree else None,
        "sailor_vs_best_m": _mean([alt(d, "sailor")["vs_best_m"] for d in done]),
        "sailor_vs_best_s": _mean([alt(d, "sailor")["vs_best_s"] for d in done]),
        "crew_vs_best_m": _mean([alt(d, "crew")["vs_best_m"] for d in done]),
        "crew_vs_best_s": _mean([alt(d, "crew")["vs_best_s"] for d in done]),
        "sailor_expected_vs_best_m": _mean([alt(d, "sailor").get("expected_vs_best_m") for d in done]),
        "crew_expected_vs_best_m": _mean([alt(d, "crew").get("expected_vs_best_m") for d in done]),
        "sailor_vs_crew_m": _mean([None if alt(d, "crew")["vs_sailor_m"] is None else -alt(d, "crew")["vs_sailor_m"]
                                   for d in done]),
        "total_vs_best_m": _round(sum(alt(d, "sailor")["vs_best_m"] or 0.0 for d in done), 1),
        "answer_wall_s": _mean([d.get("wall_s") for d in done if d.get("by") == "sailor"]),
    }
    lags = {}
    for d in done:  # when the crew would have tacked at once: how much later the sailor's boat tacked
        if not d.get("prompted") or alt(d, "crew")["row"] != alt(d, "tack")["row"]:
            continue
        after = tacks[tacks >= d["t"] - 1e-6]
        if after.size:
            lags.setdefault(d["kind"], []).append(float(after[0]) - d["t"])
    out["tack_lag_s"] = {k: {"mean": _round(float(np.mean(v)), 1), "n": len(v)} for k, v in lags.items()}
    lines = []
    if done:
        lines.append(f"{len(done)} decisions debriefed: {by.get('sailor', 0)} answered, {by.get('timeout', 0)} timed "
                     f"out (held){', ' + str(by['script']) + ' scripted' if by.get('script') else ''}.")
        if out["agreement_with_crew"] is not None:
            lines.append(f"You chose as the automatic crew would have in {100 * out['agreement_with_crew']:.0f} % of "
                         "them.")
        if out["sailor_vs_best_m"] is not None:
            lines.append("Against the best alternative in the wind that came you lost "
                         f"{_lost(out['sailor_vs_best_m'])} m "
                         f"({_lost(out['sailor_vs_best_s'])} s) per decision; the automatic crew would have lost "
                         f"{_lost(out['crew_vs_best_m'])} m.")
        if out["sailor_expected_vs_best_m"] is not None:
            lines.append("Over the wind futures you could not know, you lost "
                         f"{_lost(out['sailor_expected_vs_best_m'])} m "
                         f"per decision on average; the crew {_lost(out['crew_expected_vs_best_m'])} m.")
        for k, v in out["tack_lag_s"].items():
            lines.append(f"On {k} decisions (n = {v['n']}) you tacked {v['mean']:.0f} s later than the automatic crew "
                         "on average.")
    out["lines"] = lines
    return out


def debrief_session(session: Session, settings: DebriefSettings | None = None, progress=None) -> dict:
    """The debrief of every decision of ``session`` with a snapshot, and the sailor's habits: a JSON-ready
    dict (``format`` "layline-debrief"). ``progress(i, n)`` is called after each decision."""
    from layline import results, scenario

    settings = settings or DebriefSettings()
    sc = session.scenario()
    race = scenario.build(sc)
    names = [bt.name for bt in race.boats]
    if session.boat not in names:
        raise ConfigError(f"{session.root}: boat {session.boat!r} is not in the scenario ({names})")
    b = names.index(session.boat)
    ds = results.load(session.results_path) if session.results_path.is_file() else None
    todo = [e for e in session.decisions if e.get("snapshot")]
    out, skipped = [], []
    for i, e in enumerate(todo):
        d = debrief_decision(race, session, e, b, settings, ds)
        (skipped if "skipped" in d else out).append(d)
        if progress is not None:
            progress(i + 1, len(todo))
    return {
        "format": DEBRIEF_FORMAT,
        "version": 1,
        "layline_version": __version__,
        "session": str(session.root),
        "scenario": sc.name,
        "boat": session.boat,
        "status": session.meta.get("status"),
        "results": ds is not None,
        "settings": asdict(settings),
        "decisions": out,
        "skipped": skipped,
        "summary": habits(out, _tack_times(ds, b)),
    }
