"""Benchmark of the interactive race (on one core) and its debrief (on every core), issue 18.

Prints one JSON object as its last line:

* ``play_12boats_realtime_factor``: race seconds per wall second of a 12-boat race (the default race's
  course and wind, two boats per strategy) served by ``play.server`` to a connected page (aiohttp's
  client, answering each prompt at once with "let the crew decide"), with the session written as it
  goes, the clock off (as fast as the server can sail and send); the issue asks >= 30, the page's fastest
  setting is 16;
* ``debrief_fork_s`` (the debrief's figures on every core numba has): one decision of that race sailed
  again from its snapshot, 5 alternatives x 600 s,
  the known wind only, warm (one kernel call of the decider's boat);
* ``debrief_10_decisions_k20_s``: the debrief of 10 decisions x 5 alternatives x 20 wind futures, 600 s
  horizon, warm (the race's decisions, its first ones again when it had fewer than 10; alternatives with
  the same order at a decision are sailed once);
plus the decisions the race had and the race's length. ``--quick``: a shorter race (for CI's smoke run).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import sys
import tempfile
import time
import tomllib
import warnings
from pathlib import Path


def _fleet(duration: float):
    from layline import scenario

    base = tomllib.loads(scenario.default_text())
    boats = []
    for k, b in enumerate(base["boats"] * 2):
        boats.append({**b, "name": f"{b['name']}-{k // len(base['boats']) + 1}", "color": None})
        boats[-1].pop("color")
    base["boats"] = boats
    base["simulation"]["duration_s"] = duration
    import tomli_w

    return scenario.scenario_from_dict(base, where="12 boats of the default race", text=tomli_w.dumps(base))


async def _page(url: str) -> int:
    import aiohttp

    n = 0
    async with aiohttp.ClientSession() as cs, cs.ws_connect(url + "ws", max_msg_size=0) as ws:
        await ws.send_str(json.dumps({"type": "hello"}))
        async for msg in ws:
            m = json.loads(msg.data)
            n += 1
            if m["type"] == "prompt":
                await ws.send_str(json.dumps({"type": "answer", "id": m["id"], "option": "crew"}))
            if m["type"] == "finished":
                return n
    return n


def play_factor(root: Path, duration: float) -> dict:
    from layline.play.live import PlaySettings
    from layline.play.run import open_play
    from layline.play.server import PlayServer

    sc = _fleet(duration)
    live = open_play(sc, sc.boats[0].name, root, PlaySettings(prompt_timeout_s=60.0))

    async def main():
        server = PlayServer(live, live.session, port=0, unthrottled=True)
        url = await server.start()
        t0 = time.perf_counter()
        msgs = await _page(url)
        wall = time.perf_counter() - t0
        await server.stop()
        return wall, msgs

    wall, msgs = asyncio.run(main())
    return {"play_12boats_realtime_factor": round(live.t / wall, 1), "race_s": round(live.t, 1),
            "play_wall_s": round(wall, 2), "messages": msgs, "decisions": len(live.log)}


def debrief_times(root: Path) -> dict:
    from layline import scenario
    from layline.debrief.fork import sail_forks
    from layline.debrief.report import DebriefSettings, debrief_session
    from layline.debrief.session import open_session

    s = open_session(root)
    race = scenario.build(s.scenario())
    b = [bt.name for bt in race.boats].index(s.boat)
    e = next(d for d in s.decisions if d["snapshot"])
    snap = s.snapshot(e)
    t0 = float(snap.STEP[b]) * race.dt
    orders = ["tack", ("delay", 60.0), "ignore", "rule", ("delay", 30.0)]
    field = race.wind[0]
    sail_forks(race, snap, b, orders, [field], t0 + 600.0, kind=e["kind"])  # warm
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        sail_forks(race, snap, b, orders, [field], t0 + 600.0, kind=e["kind"])
        best = min(best, time.perf_counter() - t)
    decs = [d for d in s.decisions if d["snapshot"]]
    # 10 decisions: the race's, and its first ones again (other futures: the seed takes the number) if fewer
    s.decisions = [{**decs[k % len(decs)], "seq": 1000 + k} for k in range(10)]
    settings = DebriefSettings(futures=20, horizon="seconds", horizon_s=600.0)
    s1 = open_session(root)
    s1.decisions = s.decisions[:1]
    debrief_session(s1, DebriefSettings(futures=8, horizon="seconds", horizon_s=60.0))  # warm the futures path
    t = time.perf_counter()
    doc = debrief_session(s, settings)
    k20 = time.perf_counter() - t
    return {"debrief_fork_s": round(best, 3), "debrief_10_decisions_k20_s": round(k20, 2),
            "debriefed": len(doc["decisions"]), "skipped": len(doc["skipped"])}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    import numba

    cores = numba.get_num_threads()
    numba.set_num_threads(1)  # the race with its server on one core
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "session"
        out = play_factor(root, 900.0 if args.quick else 3600.0)
        numba.set_num_threads(cores)  # the debrief's forks on every core (a batch of >= 16 forks in parallel)
        out.update(debrief_times(root))
    out["play_threads"], out["debrief_threads"] = 1, cores
    print(json.dumps(out))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
