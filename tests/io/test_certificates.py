"""ORC certificates as files (io/certificates.py): both JSON forms give the same particulars and polar, and a
bad certificate is one line naming the field (issue 19).

The stored certificates are jieter/orc-data per-boat JSON (tests/data/orc, sources.json). The ORC data
service's own form is made from one of them here by the inverse of orc-data's conversion (speed [kn] =
3600 / allowance [s/NM], jieter/orc-data parser/util.py; formats-and-conventions §1.1), with that form's
field names (LOA, MB, Draft, Dspl_Measurement, CrewWT, WSS, Area_Main, Area_Jib, Area_Sym, Area_Asym).
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from layline.errors import ConfigError
from layline.io.certificates import certificate_polar, read_certificate
from layline.io.yachtfile import write_yacht, yacht_to_toml
from layline.units import KNOT
from layline.yacht.estimate import estimate_yacht
from layline.yacht.params import load_yacht, yacht_from_dict

DATA = Path(__file__).resolve().parents[1] / "data" / "orc"
X41 = DATA / "x-41_ESP9041.json"


def orc_json_from_orc_data(d: dict) -> dict:
    """The ORC data service form of a jieter/orc-data certificate (allowances in s/NM)."""
    s, v = d["boat"]["sizes"], d["vpp"]
    al = {"WindSpeeds": v["speeds"], "WindAngles": v["angles"]}
    for a in v["angles"]:
        al[f"R{a}"] = [round(3600.0 / x, 1) for x in v[str(a)]]  # the service gives 0.1 s/NM
    al["BeatAngle"] = v["beat_angle"]
    al["Beat"] = [round(3600.0 / x, 1) for x in v["beat_vmg"]]
    al["GybeAngle"] = v["run_angle"]
    al["Run"] = [round(3600.0 / x, 1) for x in v["run_vmg"]]
    return {
        "SailNo": d["sailnumber"], "YachtName": d["name"], "Class": d["boat"]["type"],
        "Designer": d["boat"]["designer"], "Age_Year": d["boat"]["year"], "LOA": s["loa"], "MB": s["beam"],
        "Draft": s["draft"], "Dspl_Measurement": s["displacement"], "CrewWT": s["crew"], "WSS": s["wetted_surface"],
        "Area_Main": s["main"], "Area_Jib": s["genoa"], "Area_Sym": s["spinnaker"] or None,
        "Area_Asym": s["spinnaker_asym"], "Allowances": al,
    }


def test_both_forms_give_the_same_particulars_and_polar(tmp_path):
    data = json.loads(X41.read_text())
    p = tmp_path / "cert.json"
    p.write_text(json.dumps({"rms": [orc_json_from_orc_data(data)]}))
    c1, t1 = read_certificate(X41)
    c2, t2 = read_certificate(p)
    for k in ("loa", "beam", "draft", "displacement", "crew_mass", "wetted_surface", "main_area", "jib_area",
              "sym_spinnaker_area", "asym_spinnaker_area", "yacht_class", "designer", "year"):
        assert getattr(c1, k) == getattr(c2, k), k
    assert c1.loa == 12.35 and c1.asym_spinnaker_area == 149.44 and c1.sym_spinnaker_area == 0.0
    assert np.allclose(t1.bsp_kn, t2.bsp_kn, rtol=2e-4)  # 3600/(3600/v) to half the allowance's 0.1 s/NM
    p1, p2 = certificate_polar(t1, X41), certificate_polar(t2, p)
    assert np.allclose(p1.beat_vmg, p2.beat_vmg, rtol=2e-4) and np.allclose(p1.beat_twa, p2.beat_twa)
    # SI at the edge: knots and degrees become m/s and radians
    assert math.isclose(p1.speed[0, 0], 5.93 * KNOT) and math.isclose(p1.beat_twa[0], math.radians(42.4))


def test_the_data_service_form_adds_sailing_length_and_sailing_displacement(tmp_path):
    rec = orc_json_from_orc_data(json.loads(X41.read_text()))
    rec.update(IMSL=10.9, Dspl_Sailing=7600)
    p = tmp_path / "c.json"
    p.write_text(json.dumps(rec))
    c, _ = read_certificate(p)
    assert c.imsl == 10.9 and c.sailing_displacement == 7600.0
    y = estimate_yacht(c)
    assert y["hull"]["lwl"] == 10.9 and y["mass_total"] == 7600.0  # measured values used as they are
    rules = {e["field"]: e["rule"] for e in y["estimated"]}
    assert "mass_total" not in rules  # measured (sailing trim)
    assert "IMSL" in rules["hull.lwl"]  # a sailing length is not the waterline: still an estimate, and fitted


def _broken(tmp_path, mutate, orc_json=False):
    data = json.loads(X41.read_text())
    if orc_json:
        data = orc_json_from_orc_data(data)
    mutate(data)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(data))
    return p


@pytest.mark.parametrize(
    "mutate, orc_json, message",
    [
        (lambda d: d["boat"]["sizes"].pop("loa"), False, r"boat\.sizes\.loa is missing"),
        (lambda d: d["boat"]["sizes"].__setitem__("displacement", 6.85), False,
         r"boat\.sizes\.displacement = 6\.85: expected a displacement in kilograms \(not tonnes\)"),
        (lambda d: d["boat"]["sizes"].__setitem__("loa", 40.5), False, r"boat\.sizes\.loa = 40\.5: .*not feet"),
        (lambda d: d["boat"]["sizes"].__setitem__("main", "big"), False,
         r"boat\.sizes\.main = 'big': expected a number"),
        (lambda d: d["vpp"]["90"].__setitem__(2, None), False, r"hole at TWA 90 deg, TWS 10 kn"),
        (lambda d: d["vpp"]["beat_vmg"].__setitem__(0, float("nan")), False, r"vpp\.beat_vmg\[0\] = nan"),
        (lambda d: d["vpp"].pop("run_angle"), False, r"no run \(gybe\) angle"),
        (lambda d: d["vpp"].__setitem__("52", [3600.0 / x for x in d["vpp"]["52"]]), False,
         r"boat speeds up to .* kn: expected knots"),
        (lambda d: d.pop("Dspl_Measurement"), True, r"Dspl_Measurement is missing"),
        (lambda d: d["Allowances"]["R110"].__setitem__(3, 0), True, r"hole at TWA 110 deg, TWS 12 kn"),
        (lambda d: d["Allowances"].pop("Run"), True, r"no run VMG"),
    ],
)
def test_a_bad_certificate_is_one_line_naming_the_field(tmp_path, mutate, orc_json, message):
    p = _broken(tmp_path, mutate, orc_json)
    with pytest.raises(ConfigError, match=message) as exc:
        cert, table = read_certificate(p)
        certificate_polar(table, p)
    assert "\n" not in str(exc.value) and str(p) in str(exc.value)


def test_a_missing_file_says_no_such_file_and_names_both_forms(tmp_path):
    with pytest.raises(ConfigError, match="no such file") as exc:
        read_certificate(tmp_path / "nope.json")
    assert "ORC certificate JSON" in str(exc.value) and "orc-data" in str(exc.value)
    p = tmp_path / "other.json"
    p.write_text('{"hello": 1}')
    with pytest.raises(ConfigError, match="ORC certificate JSON .* or a jieter/orc-data JSON"):
        read_certificate(p)


def test_the_yacht_file_written_from_an_estimate_reads_back_the_same(tmp_path):
    c, _ = read_certificate(X41)
    data = estimate_yacht(c)
    path = write_yacht(data, tmp_path / "x41.toml", header="a header\nsecond line")
    text = path.read_text()
    assert text.startswith("# a header\n# second line\n")
    y = load_yacht(path)
    assert y == yacht_from_dict(data)  # every value round-trips (floats by repr)
    assert [e.field for e in y.estimated][:3] == ["mass_total", "hull.lwl", "hull.bwl"]
    assert [p.name for p in tmp_path.iterdir()] == ["x41.toml"]  # the temporary file was renamed onto the target
    assert yacht_to_toml(data) == text.split("\n", 2)[2]
