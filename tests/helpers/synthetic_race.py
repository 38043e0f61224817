"""Synthetic races for the replay tests: boats sailing clockwise arcs (headings cross north) with heel,
rudder and trim changing sign, written through ``layline.viz.replay.replay_data_from_arrays``, and the
value the page must draw at a time (``expected_at``). Used by tests/viz/test_replay.py,
test_replay_browser.py and test_replay_x3d.py."""

from __future__ import annotations

import numpy as np

from layline.viz.replay import replay_data_from_arrays


def synthetic_race(n_boats=3, duration_s=600.0, rate_hz=1.0, seed=1, **kw):
    """Boats sailing clockwise arcs (headings cross north) with changing heel, rudder and trim."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration_s + 1e-9, 1.0 / rate_hz)
    k = np.arange(n_boats)[:, None]
    radius = 150.0 + 25.0 * k
    speed = 3.0 + 0.15 * k  # m/s
    theta0 = rng.uniform(0, 2 * np.pi, (n_boats, 1))
    theta = theta0 + speed / radius * t[None, :]  # bearing from the centre, clockwise from north
    cx = 400.0 * (k % 7) - 1200.0
    cy = 350.0 * (k // 7) - 1000.0
    x = cx + radius * np.sin(theta)
    y = cy + radius * np.cos(theta)
    heading = np.degrees(theta) + 90.0  # clockwise motion: the tangent is 90 deg right of the radius
    heel = 18.0 * np.sin(2 * np.pi * t[None, :] / 90.0 + k)
    rudder = 8.0 * np.sin(2 * np.pi * t[None, :] / 40.0 + 0.5 * k)
    sheet = 25.0 + 12.0 * np.sin(2 * np.pi * t[None, :] / 150.0 + k)
    twd = 225.0 + 8.0 * np.sin(2 * np.pi * t / 400.0)
    tws = 12.0 + 2.0 * np.sin(2 * np.pi * t / 170.0)
    twa = (twd[None, :] - heading + 180.0) % 360.0 - 180.0
    awa = 0.7 * twa
    bsp = speed / 0.514444 * np.ones_like(t)[None, :]
    vmg = bsp * np.cos(np.radians(twa))
    mark = np.array([0.0, 1500.0])
    dtm = np.hypot(x - mark[0], y - mark[1])
    rank = np.argsort(np.argsort(dtm, axis=0), axis=0) + 1.0
    events = []
    for i in range(n_boats):
        flips = np.flatnonzero(np.diff(np.sign(twa[i])) != 0)
        events += [{"t": float(t[j + 1]), "boat": f"boat {i + 1}", "kind": "tack"} for j in flips[:20]]
        events.append({"t": float(duration_s / 2), "boat": f"boat {i + 1}", "kind": "rounding", "mark": "W"})
    args = dict(
        names=[f"boat {i + 1}" for i in range(n_boats)],
        rudder_deg=rudder,
        sheet_deg=np.broadcast_to(sheet, x.shape),
        bsp_kn=np.broadcast_to(bsp, x.shape),
        vmg_kn=vmg,
        twa_deg=twa,
        awa_deg=awa,
        dtm_m=dtm,
        rank=rank,
        marks=[
            {"name": "W", "x": 0.0, "y": 1500.0, "side": "port", "laylines": "upwind"},
            {"name": "L", "x": 0.0, "y": -1400.0, "side": "starboard", "laylines": "downwind"},
        ],
        lines=[
            {"name": "start", "kind": "start", "x1": -200.0, "y1": -1300.0, "x2": 200.0, "y2": -1300.0},
            {"name": "finish", "kind": "finish", "x1": -100.0, "y1": 1300.0, "x2": 100.0, "y2": 1300.0},
        ],
        wind_t=t,
        twd_deg=twd,
        tws_kn=tws,
        events=events,
        meta={"title": f"synthetic race, {n_boats} boats", "tack_angle_deg": 84.0, "gybe_angle_deg": 60.0},
    )
    args["meta"] = {**args["meta"], **kw.pop("meta", {})}
    args.update(kw)
    return replay_data_from_arrays(t, x, y, heading, heel, **args)


def expected_at(boat: dict, t: float) -> dict:
    """The data's value at t as the page must draw it: linear, headings the short way round."""
    ts = np.asarray(boat["t"])
    out = {k: float(np.interp(t, ts, boat[k])) for k in ("x", "y", "heel_deg", "rudder_deg")}
    out["heading_deg"] = (
        float(np.interp(t, ts, np.degrees(np.unwrap(np.radians(boat["heading_deg"]))))) % 360.0
    )
    return out
