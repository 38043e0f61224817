"""The X3D export of the replay scene: course, fleet and its animation, for X3D viewers.

X3D (ISO/IEC 19775/19776) is the successor of the VRML97 worlds the seed paper animated its
races in. The scene is built from the same replay data as the HTML page (the schema in
:mod:`layline.viz.replay`) and uses the same frames: X3D is Y-up like three.js, so a course
point (x east, y north, z up) is at ``(x, z, -y)`` and a boat's attitude is
:func:`~layline.frames.yup_attitude_quaternion` written as an axis-angle rotation.

Animation: one ``TimeSensor`` ("Clock") spans the race (``cycleInterval`` = its duration in
seconds, looping); each boat has a ``PositionInterpolator`` and an ``OrientationInterpolator``
(keys = sample times as fractions of the race) routed to its ``Transform``, plus
``OrientationInterpolator``\\ s for its rudder and its mainsail. Only nodes of the Interchange
profile are used, so any conforming viewer plays it.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from layline import __version__
from layline.files import write_text
from layline.frames import quaternion_axis_angle, yup_attitude_quaternion
from layline.viz.replay import validate_replay_data

DOCTYPE = (
    '<!DOCTYPE X3D PUBLIC "ISO//Web3D//DTD X3D 4.0//EN" "https://www.web3d.org/specifications/x3d-4.0.dtd">'
)

# the boat drawn for X3D, unit length (bow -Z, starboard +X, up +Y; waterline amidships)
_HULL_POINTS = [
    (0.0, 0.1, -0.5),
    (0.0, -0.04, -0.47),  # stem: deck, forefoot
    (0.16, 0.09, -0.05),
    (0.15, 0.0, -0.05),
    (0.0, -0.065, -0.05),  # midship, starboard + keel
    (-0.16, 0.09, -0.05),
    (-0.15, 0.0, -0.05),  # midship, port
    (0.12, 0.07, 0.5),
    (0.0, 0.0, 0.5),
    (-0.12, 0.07, 0.5),  # transom: starboard, bottom, port
]
_HULL_FACES = [
    (0, 2, 3, 1),
    (1, 3, 4),
    (0, 1, 6, 5),
    (1, 4, 6),  # forebody
    (2, 7, 8, 3),
    (3, 8, 4),
    (5, 6, 8, 9),
    (6, 4, 8),  # afterbody
    (0, 5, 9, 7, 2),  # deck
    (7, 9, 8),  # transom
]
_MAST_Z = -0.08
_RUDDER_Z = 0.4


def _fmt(values, decimals: int) -> str:
    out = []
    for v in np.ravel(values):
        s = f"{float(v):.{decimals}f}".rstrip("0").rstrip(".")
        out.append("0" if s in ("-0", "") else s)
    return " ".join(out)


def _def(prefix: str, name: str, used: set) -> str:
    base = prefix + "_" + (re.sub(r"[^A-Za-z0-9_]", "_", name) or "x")
    d, k = base, 2
    while d in used:
        d, k = f"{base}_{k}", k + 1
    used.add(d)
    return d


def _shape(parent, color, geometry: str, solid=True, emissive=False, **attrs):
    shape = ET.SubElement(parent, "Shape")
    app = ET.SubElement(shape, "Appearance")
    mat = {"diffuseColor": _fmt(color, 3)}
    if emissive:
        mat["emissiveColor"] = _fmt(color, 3)
    ET.SubElement(app, "Material", mat)
    if not solid:
        attrs["solid"] = "false"
    return ET.SubElement(shape, geometry, {k: str(v) for k, v in attrs.items()})


def _hex_rgb(color: str) -> tuple[float, float, float]:
    m = re.fullmatch(r"#?([0-9a-fA-F]{6})", str(color).strip())
    if not m:
        return (0.8, 0.2, 0.2)
    v = int(m.group(1), 16)
    return ((v >> 16) / 255.0, ((v >> 8) & 255) / 255.0, (v & 255) / 255.0)


def _turn_about_y(scene, node: str, key: str, angle_rad) -> list[tuple[str, str, str, str]]:
    """An ``OrientationInterpolator`` ``NODEOri`` turning ``node`` about its own +Y (up) by ``angle_rad``
    at the clock's keys; returns its routes (the clock drives it, it drives the node's rotation)."""
    a = np.asarray(angle_rad, float)
    ET.SubElement(
        scene,
        "OrientationInterpolator",
        {"DEF": f"{node}Ori", "key": key, "keyValue": _fmt(np.column_stack([0 * a, 1 + 0 * a, 0 * a, a]), 4)},
    )
    return [
        ("Clock", "fraction_changed", f"{node}Ori", "set_fraction"),
        (f"{node}Ori", "value_changed", node, "set_rotation"),
    ]


def x3d_scene(data: Mapping) -> str:
    """The X3D (XML encoding) text of the replay scene of ``data``."""
    validate_replay_data(data)
    meta = data["meta"]
    boats = data["boats"]
    t0 = min(b["t"][0] for b in boats)
    t1 = max(b["t"][-1] for b in boats)
    span = max(t1 - t0, 1e-3)
    pts = [(x, y) for b in boats for x, y in zip(b["x"], b["y"], strict=True)]
    pts += [(m["x"], m["y"]) for m in data["course"]["marks"]]
    xy = np.array(pts, float)
    lo, hi = xy.min(0), xy.max(0)
    cx, cy = (lo + hi) / 2
    extent = float(max(hi[0] - lo[0], hi[1] - lo[1], 200.0))
    loa_default = float(meta.get("hull_length_m", 10.0) or 10.0)

    root = ET.Element(
        "X3D",
        {
            "profile": "Interchange",
            "version": "4.0",
            "xmlns:xsd": "http://www.w3.org/2001/XMLSchema-instance",
            "xsd:noNamespaceSchemaLocation": "https://www.web3d.org/specifications/x3d-4.0.xsd",
        },
    )
    head = ET.SubElement(root, "head")
    title = str(meta.get("title", "layline race replay"))
    for name, content in (
        ("title", title),
        ("generator", f"layline {__version__}"),
        (
            "description",
            "Race replay: course frame x east, y north (metres) drawn as X3D (x, z, -y); "
            "Clock cycleInterval = race duration in seconds from the first sample",
        ),
    ):
        ET.SubElement(head, "meta", {"name": name, "content": content})
    scene = ET.SubElement(root, "Scene")
    ET.SubElement(scene, "WorldInfo", {"title": title, "info": f'"layline {__version__}"'})
    ET.SubElement(scene, "NavigationInfo", {"type": '"EXAMINE" "ANY"', "speed": _fmt(extent / 20, 1)})
    ET.SubElement(scene, "Background", {"skyColor": "0.75 0.84 0.92", "groundColor": "0.12 0.36 0.52"})
    ET.SubElement(scene, "DirectionalLight", {"direction": "-0.4 -1 -0.3", "intensity": "0.9"})
    # overview from the south, 35 degrees down; top-down with north up
    a = math.radians(35)
    ET.SubElement(
        scene,
        "Viewpoint",
        {
            "DEF": "Overview",
            "description": "Overview",
            "position": _fmt([cx, extent * 0.9 * math.sin(a), -cy + extent * 0.9 * math.cos(a)], 1),
            "orientation": _fmt([1, 0, 0, -a], 5),
            "centerOfRotation": _fmt([cx, 0, -cy], 1),
        },
    )
    ET.SubElement(
        scene,
        "Viewpoint",
        {
            "DEF": "TopDown",
            "description": "Top down, north up",
            "position": _fmt([cx, extent * 1.3, -cy], 1),
            "orientation": _fmt([1, 0, 0, -math.pi / 2], 5),
        },
    )
    sea = ET.SubElement(scene, "Transform", {"DEF": "Sea", "translation": _fmt([cx, -0.05, -cy], 1)})
    s = extent * 6
    face = _shape(sea, (0.12, 0.36, 0.52), "IndexedFaceSet", solid=False, coordIndex="0 1 2 3 -1")
    ET.SubElement(face, "Coordinate", {"point": _fmt([-s, 0, -s, -s, 0, s, s, 0, s, s, 0, -s], 1)})

    used: set = set()
    for m in data["course"]["marks"]:
        tr = ET.SubElement(
            scene,
            "Transform",
            {"DEF": _def("Mark", m["name"], used), "translation": _fmt([m["x"], 0.0, -m["y"]], 2)},
        )
        buoy = ET.SubElement(tr, "Transform", {"translation": "0 1.5 0"})
        _shape(buoy, (1.0, 0.55, 0.1), "Cylinder", radius="1", height="3")
        side = (0.84, 0.15, 0.24) if m["side"] == "port" else (0.11, 0.62, 0.29)
        _shape(tr, side, "Cylinder", radius="8", height="0.1")
    for ln in data["course"]["lines"]:
        color = {"start": (1.0, 0.82, 0.25), "finish": (1.0, 1.0, 1.0)}.get(ln["kind"], (1.0, 0.55, 0.1))
        grp = ET.SubElement(scene, "Group", {"DEF": _def("Line", ln["name"], used)})
        lines = _shape(grp, color, "IndexedLineSet", emissive=True, coordIndex="0 1 -1")
        ET.SubElement(
            lines, "Coordinate", {"point": _fmt([ln["x1"], 0.5, -ln["y1"], ln["x2"], 0.5, -ln["y2"]], 2)}
        )

    ET.SubElement(scene, "TimeSensor", {"DEF": "Clock", "cycleInterval": _fmt([span], 3), "loop": "true"})
    routes = []
    hull_index = " ".join(" ".join(map(str, f)) + " -1" for f in _HULL_FACES)
    for b in boats:
        name = _def("Boat", b["name"], used)
        t = np.asarray(b["t"], float)
        x, y = np.asarray(b["x"], float), np.asarray(b["y"], float)
        heading = np.radians(b["heading_deg"])
        heel = np.radians(b["heel_deg"])
        key = _fmt((t - t0) / span, 6)
        rot = quaternion_axis_angle(yup_attitude_quaternion(heading, heel))
        loa = float(b.get("loa_m", loa_default) or loa_default)
        boat = ET.SubElement(
            scene,
            "Transform",
            {"DEF": name, "translation": _fmt([x[0], 0, -y[0]], 2), "rotation": _fmt(rot[0], 5)},
        )
        body = ET.SubElement(boat, "Transform", {"scale": _fmt([loa, loa, loa], 3)})
        hull = _shape(
            body, _hex_rgb(b.get("color", "")), "IndexedFaceSet", solid=False, coordIndex=hull_index
        )
        ET.SubElement(hull, "Coordinate", {"point": _fmt(_HULL_POINTS, 3)})
        mast = ET.SubElement(body, "Transform", {"translation": _fmt([0, 0.77, _MAST_Z], 3)})
        _shape(mast, (0.85, 0.86, 0.88), "Box", size="0.012 1.36 0.018")
        keel = ET.SubElement(body, "Transform", {"translation": "0 -0.13 0"})
        _shape(keel, (0.2, 0.22, 0.25), "Box", size="0.02 0.15 0.11")
        main = ET.SubElement(
            body, "Transform", {"DEF": f"{name}_Main", "translation": _fmt([0, 0, _MAST_Z], 3)}
        )
        sail = _shape(main, (0.97, 0.97, 0.95), "IndexedFaceSet", solid=False, coordIndex="0 1 2 -1")
        ET.SubElement(sail, "Coordinate", {"point": "0 0.21 0.01 0 1.41 0.01 0 0.21 0.42"})
        rudder = ET.SubElement(
            body, "Transform", {"DEF": f"{name}_Rudder", "translation": _fmt([0, -0.02, _RUDDER_Z], 3)}
        )
        blade = ET.SubElement(rudder, "Transform", {"translation": "0 -0.075 0.03"})
        _shape(blade, (0.62, 0.74, 0.84), "Box", size="0.012 0.15 0.06")

        ET.SubElement(
            scene,
            "PositionInterpolator",
            {"DEF": f"{name}_Pos", "key": key, "keyValue": _fmt(np.column_stack([x, 0 * x, -y]), 2)},
        )
        ET.SubElement(
            scene, "OrientationInterpolator", {"DEF": f"{name}_Ori", "key": key, "keyValue": _fmt(rot, 5)}
        )
        routes += [
            ("Clock", "fraction_changed", f"{name}_Pos", "set_fraction"),
            ("Clock", "fraction_changed", f"{name}_Ori", "set_fraction"),
            (f"{name}_Pos", "value_changed", name, "set_translation"),
            (f"{name}_Ori", "value_changed", name, "set_rotation"),
        ]
        if "rudder_deg" in b:
            r = np.radians(np.nan_to_num(np.asarray(b["rudder_deg"], float)))
            routes += _turn_about_y(scene, f"{name}_Rudder", key, r)
        if "sheet_deg" in b:
            sheet = np.abs(np.nan_to_num(np.asarray(b["sheet_deg"], float)))
            wind = b.get("awa_deg", b.get("twa_deg"))
            w = np.nan_to_num(np.asarray(wind, float)) if wind is not None else np.zeros_like(sheet)
            boom = np.radians(np.where(w < 0, 1.0, -1.0) * sheet)  # to leeward, + = starboard
            routes += _turn_about_y(scene, f"{name}_Main", key, boom)
    for fn, ff, tn, tf in routes:
        ET.SubElement(scene, "ROUTE", {"fromNode": fn, "fromField": ff, "toNode": tn, "toField": tf})
    ET.indent(root, space=" ")
    body_text = ET.tostring(root, encoding="unicode")
    return f'<?xml version="1.0" encoding="UTF-8"?>\n{DOCTYPE}\n{body_text}\n'


def write_x3d(data: Mapping, path) -> Path:
    """Write the X3D scene of ``data`` to ``path`` (``.x3d``, XML encoding; through a temporary file,
    creating the folder); returns the path."""
    return write_text(path, x3d_scene(data), "the X3D scene")
