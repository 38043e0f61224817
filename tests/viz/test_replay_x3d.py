"""The X3D export (layline.viz.x3d): valid XML whose animation keys and values are the race data.

The oracle is the replay data itself: positions drawn at (x, 0, -y) (X3D is Y-up, as in
formats-and-conventions §2.3) and rotations that convert back to the data's heading and heel.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from helpers.synthetic_race import synthetic_race
from layline.frames import yup_heading_heel
from layline.viz.x3d import write_x3d


def _floats(text):
    return np.array([float(v) for v in text.split()])


def _quaternion(axis_angle):
    ax, ang = axis_angle[:, :3], axis_angle[:, 3:]
    return np.column_stack([ax * np.sin(ang / 2), np.cos(ang / 2)])


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    data = synthetic_race(n_boats=3, duration_s=300.0, rate_hz=1.0)
    path = write_x3d(data, tmp_path_factory.mktemp("x3d") / "race.x3d")
    text = path.read_text(encoding="utf-8")
    return data, text, ET.fromstring(text.split("\n", 2)[2])


def test_is_an_x3d_document(scene):
    _, text, root = scene
    assert text.startswith('<?xml version="1.0" encoding="UTF-8"?>')
    assert "<!DOCTYPE X3D" in text
    ET.fromstring(text.encode("utf-8"))  # the whole file, with its declaration, parses
    assert root.tag == "X3D" and root.get("profile") == "Interchange" and root.get("version") == "4.0"
    assert root.find("Scene") is not None


def test_clock_spans_the_race(scene):
    data, _, root = scene
    clock = root.find(".//TimeSensor[@DEF='Clock']")
    t0 = min(b["t"][0] for b in data["boats"])
    t1 = max(b["t"][-1] for b in data["boats"])
    assert float(clock.get("cycleInterval")) == pytest.approx(t1 - t0)
    assert clock.get("loop") == "true"


def test_boat_interpolators_carry_the_data(scene):
    data, _, root = scene
    t0 = min(b["t"][0] for b in data["boats"])
    span = max(b["t"][-1] for b in data["boats"]) - t0
    for boat in data["boats"]:
        name = "Boat_" + boat["name"].replace(" ", "_")
        assert root.find(f".//Transform[@DEF='{name}']") is not None
        pos = root.find(f".//PositionInterpolator[@DEF='{name}_Pos']")
        ori = root.find(f".//OrientationInterpolator[@DEF='{name}_Ori']")
        t = np.asarray(boat["t"])
        for interp in (pos, ori):
            key = _floats(interp.get("key"))
            np.testing.assert_allclose(key, (t - t0) / span, atol=1e-6)
            assert np.all(np.diff(key) > 0)
        xyz = _floats(pos.get("keyValue")).reshape(-1, 3)
        np.testing.assert_allclose(xyz[:, 0], boat["x"], atol=0.01)
        np.testing.assert_allclose(xyz[:, 1], 0.0)
        np.testing.assert_allclose(xyz[:, 2], -np.asarray(boat["y"]), atol=0.01)
        rot = _floats(ori.get("keyValue")).reshape(-1, 4)
        np.testing.assert_allclose(np.linalg.norm(rot[:, :3], axis=1), 1.0, atol=1e-4)
        heading, heel = yup_heading_heel(_quaternion(rot))
        dh = (np.degrees(heading) - np.asarray(boat["heading_deg"]) + 180) % 360 - 180
        assert np.abs(dh).max() < 0.01
        np.testing.assert_allclose(np.degrees(heel), boat["heel_deg"], atol=0.01)
        rud = _floats(
            root.find(f".//OrientationInterpolator[@DEF='{name}_RudderOri']").get("keyValue")
        ).reshape(-1, 4)
        np.testing.assert_allclose(np.degrees(rud[:, 3]), boat["rudder_deg"], atol=0.01)


def test_routes_connect_clock_interpolators_and_transforms(scene):
    _, _, root = scene
    defs = {e.get("DEF"): e for e in root.iter() if e.get("DEF")}
    routes = root.findall(".//ROUTE")
    assert routes
    for r in routes:
        assert r.get("fromNode") in defs, r.attrib
        assert r.get("toNode") in defs, r.attrib
        src, dst = defs[r.get("fromNode")], defs[r.get("toNode")]
        if src.tag == "TimeSensor":
            assert (r.get("fromField"), r.get("toField")) == ("fraction_changed", "set_fraction")
            assert dst.tag.endswith("Interpolator")
        else:
            assert src.tag.endswith("Interpolator") and dst.tag == "Transform"
            want = "set_translation" if src.tag == "PositionInterpolator" else "set_rotation"
            assert (r.get("fromField"), r.get("toField")) == ("value_changed", want)
    fed = {r.get("toNode") for r in routes if r.get("fromNode") == "Clock"}
    interps = {d for d, e in defs.items() if e.tag.endswith("Interpolator")}
    assert fed == interps  # every interpolator runs on the clock


def test_marks_and_lines_are_in_the_scene(scene):
    data, _, root = scene
    for m in data["course"]["marks"]:
        tr = root.find(f".//Transform[@DEF='Mark_{m['name']}']")
        np.testing.assert_allclose(_floats(tr.get("translation")), [m["x"], 0.0, -m["y"]], atol=0.01)
    for ln in data["course"]["lines"]:
        pts = _floats(root.find(f".//Group[@DEF='Line_{ln['name']}']//Coordinate").get("point"))
        np.testing.assert_allclose(pts, [ln["x1"], 0.5, -ln["y1"], ln["x2"], 0.5, -ln["y2"]], atol=0.01)
