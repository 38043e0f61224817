"""Polar files (layline.io.polars): round trips, the grid grammar's dialects, ORC JSON, errors, comparison.

Sources: ``reference/formats-and-conventions.md`` §1.1 (layouts and parser rules: qtVlm, OpenCPN
weather_routing_pi, hrosailing/polar_pi, ORC-CSV, Expedition, ORC certificate JSON with
``v = 3600 / TA``, jieter/orc-data per-boat JSON). hrosailing (PyPI), when installed, is the
independent reader and writer.
"""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from layline.errors import ConfigError
from layline.io.polars import (
    READ_FORMATS,
    WRITE_FORMATS,
    PolarTable,
    bilinear,
    compare_polars,
    detect_format,
    parse_expedition,
    parse_grid,
    polar_to_text,
    read_polar,
    write_polar,
)

TWS = np.array([4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 20.0, 24.0])
TWA = np.array([38.5, 52.0, 60.0, 75.0, 90.0, 110.0, 120.0, 135.0, 150.0, 165.0, 180.0])


def speeds(tws, twa):
    """A plausible, irrational-valued polar surface [kn] (so precision is really exercised)."""
    tws, twa = np.meshgrid(tws, twa)
    return (
        8.1 * (1 - np.exp(-tws / 7.3)) * (0.55 + 0.45 * np.sin(np.radians(twa) * 0.83 + 0.31))
        + 0.01 * twa / 7
    )


@pytest.fixture
def table():
    return PolarTable(tws_kn=TWS, twa_deg=TWA, bsp_kn=speeds(TWS, TWA), name="Test 40", source="test")


@pytest.fixture
def table_with_blanks():
    bsp = speeds(TWS, TWA)
    bsp[0, :3] = np.nan  # no 38.5° in light air
    bsp[-1, 4] = np.nan
    return PolarTable(tws_kn=TWS, twa_deg=TWA, bsp_kn=bsp, name="Test 40")


# Relative precision each writer keeps (significant digits of its number format).
PRECISION = {"csv": 1e-5, "qtvlm": 1e-5, "orc-csv": 1e-5, "expedition": 1e-5, "opencpn": 1e-4}


# --- round trips ----------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", WRITE_FORMATS)
def test_round_trip_every_format(tmp_path, table, fmt):
    path = write_polar(table, tmp_path / f"polar.{fmt}.txt", fmt)
    back = read_polar(path)  # format detected from the content, not the name
    np.testing.assert_array_equal(back.tws_kn, table.tws_kn)
    np.testing.assert_array_equal(back.twa_deg, table.twa_deg)
    np.testing.assert_allclose(back.bsp_kn, table.bsp_kn, rtol=PRECISION[fmt], atol=0)
    # and not better than the format promises for opencpn's %.5g: the writer really rounds
    if fmt == "opencpn":
        assert not np.array_equal(back.bsp_kn, table.bsp_kn)
    explicit = read_polar(path, "expedition" if fmt == "expedition" else "csv")
    np.testing.assert_array_equal(explicit.bsp_kn, back.bsp_kn)


@pytest.mark.parametrize("fmt", ["csv", "opencpn", "orc-csv", "expedition"])
def test_round_trip_keeps_blank_cells(tmp_path, table_with_blanks, fmt):
    back = read_polar(write_polar(table_with_blanks, tmp_path / "p.txt", fmt))
    np.testing.assert_array_equal(np.isnan(back.bsp_kn), np.isnan(table_with_blanks.bsp_kn))
    np.testing.assert_allclose(back.bsp_kn, table_with_blanks.bsp_kn, rtol=PRECISION[fmt], equal_nan=True)


def test_qtvlm_fills_every_cell_with_zero_for_blanks(table_with_blanks):
    text = polar_to_text(table_with_blanks, "qtvlm")
    rows = [line.split(";") for line in text.splitlines()]
    assert rows[0][0] == "TWA\\TWS"
    assert all(cell != "" for row in rows for cell in row)
    assert rows[1][1:4] == ["0", "0", "0"]  # qtVlm demands a value: 0 where we have none


def test_written_dialects_look_like_their_tools(table):
    csv = polar_to_text(table, "csv").splitlines()
    assert csv[0].startswith("TWA\\TWS;4;6;8;")
    assert len(csv) == 1 + TWA.size
    opencpn = polar_to_text(table, "opencpn").splitlines()
    assert opencpn[0].startswith("twa/tws;4;6;")
    assert all(len(c.split(".")[-1]) <= 4 for c in opencpn[1].split(";")[1:])  # %.5g of values < 10
    orc = polar_to_text(table, "orc-csv").splitlines()
    assert orc[0].startswith("twa/tws;") and orc[1] == ";".join(["0"] * (TWS.size + 1))
    expedition = polar_to_text(table, "expedition").splitlines()
    assert expedition[0].startswith("!Expedition polar")
    assert len(expedition[2].split("\t")) == 1 + 2 * TWA.size


def test_expedition_rows_with_different_angle_sets_read_to_the_union_axis(tmp_path):
    path = tmp_path / "exp.txt"
    path.write_text(
        "!Expedition polar - varied angles\n"
        "! comment line\n"
        "6\t42.1\t4.51\t90\t5.80\t150\t4.20\n"
        "10\t39.0\t5.90\t90\t7.10\t165\t6.00\n",
    )
    t = read_polar(path)
    assert detect_format(path) == "expedition"
    np.testing.assert_array_equal(t.tws_kn, [6, 10])
    np.testing.assert_array_equal(t.twa_deg, [39.0, 42.1, 90, 150, 165])
    expect = np.array([[np.nan, 5.9], [4.51, np.nan], [5.8, 7.1], [4.2, np.nan], [np.nan, 6.0]])
    np.testing.assert_array_equal(t.bsp_kn, expect)
    # written back: each row carries only the angles it has, so the file reads to the same table
    again = read_polar(write_polar(t, tmp_path / "again.txt", "expedition"))
    np.testing.assert_array_equal(again.bsp_kn, expect)


@st.composite
def random_tables(draw):
    """Tables with increasing axes, speeds on a 2-decimal grid like real polars, and blank cells."""
    n_tws = draw(st.integers(1, 6))
    n_twa = draw(st.integers(1, 8))
    tws = np.cumsum(draw(st.lists(st.integers(1, 33), min_size=n_tws, max_size=n_tws))) / 2.0  # <= 99 kn
    twa = np.cumsum(draw(st.lists(st.integers(1, 40), min_size=n_twa, max_size=n_twa))) * 180.0 / 320.0
    cells = draw(st.lists(st.integers(-1, 3000), min_size=n_tws * n_twa, max_size=n_tws * n_twa))
    bsp = np.array(cells, float).reshape(n_twa, n_tws) / 100.0
    bsp[bsp < 0] = np.nan
    if np.isnan(bsp).all(axis=1).any():  # Expedition cannot carry an angle with no speed at all
        bsp[np.isnan(bsp).all(axis=1), 0] = 1.0
    return PolarTable(tws_kn=tws, twa_deg=twa, bsp_kn=bsp)


@settings(max_examples=60, deadline=None)
@given(random_tables(), st.sampled_from(["csv", "opencpn", "orc-csv", "expedition"]))
def test_any_table_survives_a_round_trip(fmt_table, fmt):
    text = polar_to_text(fmt_table, fmt)
    back = parse_grid(text) if fmt != "expedition" else parse_expedition(text)
    np.testing.assert_array_equal(back.tws_kn, fmt_table.tws_kn)
    np.testing.assert_allclose(back.twa_deg, fmt_table.twa_deg, rtol=PRECISION[fmt])
    np.testing.assert_allclose(back.bsp_kn, fmt_table.bsp_kn, rtol=PRECISION[fmt], equal_nan=True)


# --- the grid grammar -----------------------------------------------------------------------

EXPECT_TWS = [6.0, 8.0, 10.0]
EXPECT_TWA = [52.0, 90.0, 150.0]
EXPECT_BSP = [[4.5, 5.25, 6.0], [5.5, 6.5, 7.25], [4.0, 5.0, 6.5]]

GRID_DIALECTS = {
    "qtvlm csv": "TWA\\TWS;6;8;10\n52;4.5;5.25;6\n90;5.5;6.5;7.25\n150;4;5;6.5\n",
    "qtvlm pol (TAB, lower case)": (
        "twa\\tws\t6\t8\t10\n52\t4.5\t5.25\t6\n90\t5.5\t6.5\t7.25\n150\t4\t5\t6.5\n"
    ),
    "polar_pi (BOM, comma, degree signs)": (
        "\ufeffTWA/TWS,6,8,10\n52°,4.5,5.25,6\n90°,5.5,6.5,7.25\n150°,4,5,6.5\n"
    ),
    "opencpn (description line, spaces)": (
        "My boat, 2026 sails\ntwa/tws 6 8 10\n52 4.5 5.25 6\n90  5.5 6.5 7.25\n150 4 5 6.5\n"
    ),
    "orc-csv (row of zeros)": "twa/tws;6;8;10\n0;0;0;0\n52;4.5;5.25;6\n90;5.5;6.5;7.25\n150;4;5;6.5\n",
    "comments and blank lines": (
        "# from a tool\n! another\n\nTWA;6;8;10\n\n52;4.5;5.25;6\n# mid\n90;5.5;6.5;7.25\n150;4;5;6.5\n\n"
    ),
    "trailing empty field, CRLF": (
        "TWA\\TWS;6;8;10;\r\n52;4.5;5.25;6;\r\n90;5.5;6.5;7.25;\r\n150;4;5;6.5;\r\n"
    ),
    "decimal commas": "TWA\\TWS;6;8;10\n52;4,5;5,25;6\n90;5,5;6,5;7,25\n150;4;5;6,5\n",
    "hrosailing opencpn header": (
        "TWA \\ TWS,6.0,8.0,10.0\n52.0,4.5,5.25,6.0\n90.0,5.5,6.5,7.25\n150.0,4.0,5.0,6.5\n"
    ),
}


@pytest.mark.parametrize("text", GRID_DIALECTS.values(), ids=GRID_DIALECTS.keys())
def test_every_grid_dialect_reads_to_the_same_table(tmp_path, text):
    path = tmp_path / "polar.pol"
    path.write_bytes(text.encode("utf-8"))
    t = read_polar(path)
    np.testing.assert_array_equal(t.tws_kn, EXPECT_TWS)
    np.testing.assert_array_equal(t.twa_deg, EXPECT_TWA)
    np.testing.assert_array_equal(t.bsp_kn, EXPECT_BSP)


def test_description_line_becomes_the_name_and_latin1_degree_signs_read(tmp_path):
    path = tmp_path / "old.pol"
    path.write_bytes("Old boat\ntwa/tws;6\n52\xb0;4.5\n".encode("cp1252"))
    t = read_polar(path)
    assert t.name == "Old boat"
    assert t.twa_deg.tolist() == [52.0] and t.bsp_kn.tolist() == [[4.5]]


def test_zero_row_kept_on_request_and_blank_cells_are_nan():
    text = "twa/tws;6;8\n0;0;0\n52;;5\n"
    assert parse_grid(text).twa_deg.tolist() == [52.0]
    kept = parse_grid(text, keep_zero_row=True)
    assert kept.twa_deg.tolist() == [0.0, 52.0]
    assert math.isnan(kept.bsp_kn[1, 0]) and kept.bsp_kn[1, 1] == 5.0


# --- malformed files ------------------------------------------------------------------------

MALFORMED = {
    "ragged row": ("TWA\\TWS;6;8;10\n52;4.5;5.2;6\n90;5.5;6.5\n", r"line 3: 3 cells: expected 4 .*ragged"),
    "non-numeric cell": (
        "TWA\\TWS;6;8\n52;4.5;fast\n",
        r"line 2, column 3: BSP at TWS 8 kn = 'fast' is not a number",
    ),
    "TWA above 180": (
        "TWA\\TWS;6;8\n52;4.5;5\n190;4;5\n",
        r"line 3, column 1: TWA = 190°: expected within 0-180°",
    ),
    "negative TWA": ("TWA\\TWS;6;8\n-10;4.5;5\n", r"line 2, column 1: TWA = -10°: expected within 0-180°"),
    "TWA not increasing": (
        "TWA\\TWS;6;8\n90;4.5;5\n52;4;5\n",
        r"line 3, column 1: TWA = 52° after 90°: expected increasing",
    ),
    "no header": ("52;4.5;5\n90;4;5\n", r"line 1: no header line"),
    "bad TWS in header": ("TWA\\TWS;6;eight\n52;4.5;5\n", r"line 1, column 3: TWS = 'eight' is not a number"),
    "TWS not increasing": (
        "TWA\\TWS;8;6\n52;4.5;5\n",
        r"line 1, column 3: TWS = 6 kn after 8: expected increasing",
    ),
    "negative speed": ("TWA\\TWS;6;8\n52;4.5;-5\n", r"line 2, column 3: BSP at TWS 8 kn = -5: expected >= 0"),
    "blank TWA": ("TWA\\TWS;6;8\n;4.5;5\n", r"line 2, column 1: TWA is blank"),
    "header only": ("TWA\\TWS;6;8\n# nothing\n", r"line 1: no TWA rows after the header"),
    "expedition odd pairs": (
        "!Expedition polar\n6\t52\t4.5\t90\n",
        r"line 2: 3 values after TWS: expected TWA/BSP pairs",
    ),
    "expedition TWA out of range": (
        "!Expedition polar\n6\t52\t4.5\t200\t3\n",
        r"line 2, column 4: TWA = 200°",
    ),
    "expedition non-numeric": (
        "!Expedition polar\n6\t52\tx\n",
        r"line 2, column 3: BSP = 'x' is not a number",
    ),
    "expedition TWS not increasing": (
        "!Expedition polar\n8\t52\t4\n6\t52\t3\n",
        r"line 3, column 1: TWS = 6 kn",
    ),
    "unknown format": ("hello world\n", r"unknown polar format"),
}


@pytest.mark.parametrize("text,message", MALFORMED.values(), ids=MALFORMED.keys())
def test_malformed_file_gives_one_line_naming_file_place_and_problem(tmp_path, text, message):
    path = tmp_path / "bad_polar.csv"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message) as info:
        read_polar(path)
    msg = str(info.value)
    assert msg.startswith(str(path) + ": ")
    assert "\n" not in msg


def test_unknown_format_name_and_missing_file_are_config_errors(tmp_path, table):
    with pytest.raises(ConfigError, match="expected one of csv, opencpn"):
        write_polar(table, tmp_path / "x", "xls")
    with pytest.raises(ConfigError, match="expected one of " + ", ".join(READ_FORMATS)):
        read_polar(write_polar(table, tmp_path / "x.csv"), "xls")
    with pytest.raises(ConfigError, match="no such file"):
        read_polar(tmp_path / "missing.csv")


def test_table_validates_its_arrays():
    with pytest.raises(ConfigError, match="shape"):
        PolarTable(tws_kn=[6, 8], twa_deg=[52], bsp_kn=[[1, 2, 3]])
    with pytest.raises(ConfigError, match="increasing"):
        PolarTable(tws_kn=[8, 6], twa_deg=[52], bsp_kn=[[1, 2]])
    with pytest.raises(ConfigError, match="0-180"):
        PolarTable(tws_kn=[6], twa_deg=[200], bsp_kn=[[1]])
    with pytest.raises(ConfigError, match="one per TWS"):
        PolarTable(tws_kn=[6, 8], twa_deg=[52], bsp_kn=[[1, 2]], beat_vmg_kn=[1])
    t = PolarTable(tws_kn=[6], twa_deg=[52], bsp_kn=[[1]])
    with pytest.raises(ValueError):
        t.bsp_kn[0, 0] = 3  # read-only: a table cannot change under a model built from it


# --- ORC JSON -------------------------------------------------------------------------------

ORC_TWA = [52, 60, 75, 90, 110, 120, 135, 150]


def orc_certificate(tws, sail_no="NED 1234", name="Test Boat", scale=1.0):
    """A certificate in the ORC data service layout: Allowances with WindSpeeds and R<angle> [s/NM]."""
    bsp = speeds(np.array(tws, float), np.array(ORC_TWA, float)) * scale
    allowances = {"WindSpeeds": list(tws), "WindAngles": ORC_TWA}
    for i, a in enumerate(ORC_TWA):
        allowances[f"R{a}"] = [round(3600.0 / v, 1) for v in bsp[i]]
    allowances["BeatAngle"] = [round(44.0 - 0.4 * s, 1) for s in tws]
    allowances["Beat"] = [round(3600.0 / (0.6 * b), 1) for b in bsp[0]]
    allowances["GybeAngle"] = [round(140.0 + 1.5 * s, 1) for s in tws]
    allowances["Run"] = [round(3600.0 / (0.8 * b), 1) for b in bsp[-1]]
    allowances["WL"] = [600.0] * len(tws)  # other courses are ignored
    return {"SailNo": sail_no, "YachtName": name, "GPH": 600.0, "Allowances": allowances}


@pytest.mark.parametrize(
    "tws", [[4, 6, 8, 10, 12, 14, 16, 20, 24], [6, 8, 10, 12, 14, 16, 20]], ids=["2026", "old"]
)
def test_orc_certificate_reads_speeds_as_3600_over_time_allowance(tmp_path, tws):
    cert = orc_certificate(tws)
    path = tmp_path / "cert.json"
    path.write_text(json.dumps({"rms": [cert]}))
    t = read_polar(path)
    assert detect_format(path) == "orc-json"
    np.testing.assert_array_equal(t.tws_kn, tws)  # the axis comes from the file
    np.testing.assert_array_equal(t.twa_deg, ORC_TWA)
    al = cert["Allowances"]
    for i, a in enumerate(ORC_TWA):
        np.testing.assert_allclose(t.bsp_kn[i], [3600.0 / ta for ta in al[f"R{a}"]], rtol=1e-15)
    np.testing.assert_allclose(t.beat_vmg_kn, [3600.0 / ta for ta in al["Beat"]], rtol=1e-15)
    np.testing.assert_allclose(t.run_vmg_kn, [3600.0 / ta for ta in al["Run"]], rtol=1e-15)
    np.testing.assert_array_equal(t.beat_angle_deg, al["BeatAngle"])
    np.testing.assert_array_equal(t.run_angle_deg, al["GybeAngle"])
    # a hand check of one cell: 450 s/NM is 8 knots
    assert 3600.0 / 450.0 == 8.0
    assert t.name == "NED 1234 Test Boat"


def test_orc_certificate_file_with_several_boats_needs_a_choice(tmp_path):
    path = tmp_path / "all.json"
    path.write_text(
        json.dumps({"rms": [orc_certificate([6, 8]), orc_certificate([6, 8], "GBR 7", "Other", 1.1)]})
    )
    with pytest.raises(ConfigError, match="2 certificates .*choose one"):
        read_polar(path)
    a = read_polar(path, boat="NED1234")
    b = read_polar(path, boat="other")
    np.testing.assert_allclose(b.bsp_kn / a.bsp_kn, 1.1, rtol=1e-3)
    with pytest.raises(ConfigError, match="boat = 'USA 1'"):
        read_polar(path, boat="USA 1")


@pytest.mark.parametrize(
    "mutate,message",
    [
        (lambda al: al.pop("WindSpeeds"), r"no wind speed axis: expected WindSpeeds"),
        (lambda al: al["R90"].pop(), r"Allowances.R90 has 1 values: expected 2"),
        (lambda al: al["R60"].__setitem__(0, "slow"), r"Allowances.R60\[0\] = 'slow': expected a number"),
        (lambda al: al["R60"].__setitem__(0, -5), r"Allowances.R60\[0\] = -5 s/NM"),
        (lambda al: [al.pop(k) for k in list(al) if k.startswith("R")], r"no R<angle> arrays"),
    ],
    ids=["no axis", "short array", "non-numeric", "negative allowance", "no angles"],
)
def test_malformed_orc_certificate(tmp_path, mutate, message):
    cert = orc_certificate([6, 8])
    mutate(cert["Allowances"])
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(cert))
    with pytest.raises(ConfigError, match=message) as info:
        read_polar(path)
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)


def test_invalid_json_names_line_and_column(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{"rms": [\n  {"Allowances": }\n]}')
    with pytest.raises(ConfigError, match=r"broken.json: line 2, column 18: not valid JSON"):
        read_polar(path)


def test_orc_data_per_boat_json(tmp_path):
    data = {
        "sailnumber": "ARG/001",
        "name": "Example",
        "vpp": {
            "angles": [52, 90, 150],
            "speeds": [6, 8, 10],
            "52": [4.5, 5.25, 6.0],
            "90": [5.5, 6.5, 7.25],
            "150": [4.0, 5.0, 6.5],
            "beat_angle": [44.1, 42.0, 40.5],
            "beat_vmg": [3.1, 3.7, 4.1],
            "run_angle": [142.0, 148.0, 155.0],
            "run_vmg": [3.5, 4.3, 5.2],
        },
    }
    path = tmp_path / "ARG001.json"
    path.write_text(json.dumps(data))
    assert detect_format(path) == "orc-data"
    t = read_polar(path)
    np.testing.assert_array_equal(t.bsp_kn, EXPECT_BSP)
    np.testing.assert_array_equal(t.beat_vmg_kn, [3.1, 3.7, 4.1])
    np.testing.assert_array_equal(t.run_angle_deg, [142.0, 148.0, 155.0])
    del data["vpp"]["90"]
    path.write_text(json.dumps(data))
    with pytest.raises(ConfigError, match="vpp has no '90' array"):
        read_polar(path)


# --- xarray form ----------------------------------------------------------------------------


def test_dataarray_round_trip_with_cf_units(tmp_path):
    cert = orc_certificate([6, 8, 10])
    path = tmp_path / "c.json"
    path.write_text(json.dumps(cert))
    t = read_polar(path)
    da = t.to_dataarray()
    assert da.name == "bsp" and da.dims == ("tws", "twa")
    assert da.attrs["units"] == "knot" and da["tws"].attrs["units"] == "knot"
    assert da["twa"].attrs["units"] == "degree"
    assert float(da.sel(tws=8, twa=90)) == t.bsp_kn[3, 1]
    back = PolarTable.from_dataarray(da)
    for key in (
        "tws_kn",
        "twa_deg",
        "bsp_kn",
        "beat_angle_deg",
        "beat_vmg_kn",
        "run_angle_deg",
        "run_vmg_kn",
    ):
        np.testing.assert_array_equal(getattr(back, key), getattr(t, key))
    assert back.name == t.name
    # the same through NetCDF (what results files and POEM-style polars use)
    da.to_netcdf(tmp_path / "polar.nc")
    import xarray as xr

    with xr.open_dataarray(tmp_path / "polar.nc") as loaded:
        np.testing.assert_array_equal(PolarTable.from_dataarray(loaded.load()).bsp_kn, t.bsp_kn)
    # SI coordinates are converted back to knots
    si = da.assign_coords(tws=("tws", da["tws"].values * 1852 / 3600, {"units": "m s-1"}))
    np.testing.assert_allclose(PolarTable.from_dataarray(si).tws_kn, [6, 8, 10])


# --- interpolation and comparison -----------------------------------------------------------


def bilinear_surface(tws, twa):
    """Reproduced exactly by bilinear interpolation: a + b tws + c twa + d tws twa."""
    return 1.0 + 0.3 * tws + 0.02 * twa + 0.001 * tws * twa


def test_bilinear_is_exact_on_a_bilinear_surface_and_nan_outside():
    tws = np.array([6.0, 8.0, 12.0])
    twa = np.array([40.0, 90.0, 180.0])
    t = PolarTable(tws_kn=tws, twa_deg=twa, bsp_kn=bilinear_surface(*np.meshgrid(tws, twa)))
    q_tws, q_twa = np.array([6.5, 11.0, 7.0, 12.0]), np.array([41.0, 170.0, 90.0, 180.0])
    np.testing.assert_allclose(t.bsp_kn_at(q_tws, q_twa), bilinear_surface(q_tws, q_twa), rtol=1e-14)
    np.testing.assert_array_equal(t.bsp_kn_at(q_tws, -q_twa), t.bsp_kn_at(q_tws, q_twa))  # port mirrors
    assert np.isnan(t.bsp_kn_at(5.9, 90.0)) and np.isnan(t.bsp_kn_at(8.0, 39.0))  # no extrapolation
    # a blank cell spoils only the cells around it, not a query on a grid line beside it
    grid = np.array([[1.0, 2.0], [np.nan, 4.0]])
    assert bilinear([0, 1], [0, 1], grid, 0.0, 0.5) == 1.5
    assert np.isnan(bilinear([0, 1], [0, 1], grid, 0.5, 0.5))


def test_compare_polars_percent_differences_on_their_grid():
    our_tws = np.array([4.0, 8.0, 14.0, 20.0])
    our_twa = np.array([40.0, 70.0, 110.0, 150.0, 180.0])
    ours = PolarTable(
        tws_kn=our_tws, twa_deg=our_twa, bsp_kn=bilinear_surface(*np.meshgrid(our_tws, our_twa))
    )
    their_tws = np.array([6.0, 10.0, 24.0])  # 24 kn is beyond our grid
    their_twa = np.array([52.0, 90.0, 150.0])
    theirs_bsp = 1.05 * bilinear_surface(*np.meshgrid(their_tws, their_twa))
    theirs_bsp[1, 0] = np.nan
    theirs = PolarTable(tws_kn=their_tws, twa_deg=their_twa, bsp_kn=theirs_bsp)
    ds = compare_polars(ours, theirs)
    assert ds["diff_pct"].dims == ("tws", "twa")
    np.testing.assert_array_equal(ds["tws"], their_tws)
    pct = ds["diff_pct"].transpose("twa", "tws").values
    expect = 100.0 * (1 / 1.05 - 1)  # ours is 4.76 % slower everywhere inside
    np.testing.assert_allclose(pct[:, :2][~np.isnan(theirs_bsp[:, :2])], expect, rtol=1e-12)
    assert np.all(np.isnan(pct[:, 2]))  # outside our grid
    assert np.isnan(pct[1, 0])  # their blank cell
    np.testing.assert_allclose(ds["theirs_kn"].transpose("twa", "tws").values, theirs_bsp, equal_nan=True)


def test_compare_polars_beat_and_run_where_both_have_them():
    tws = np.array([6.0, 10.0])
    base = dict(tws_kn=tws, twa_deg=[52.0, 150.0], bsp_kn=[[5, 6], [5, 7]])
    ours = PolarTable(**base, beat_vmg_kn=[3.0, 4.0], beat_angle_deg=[44.0, 41.0])
    theirs = PolarTable(**base, beat_vmg_kn=[3.0, 5.0], beat_angle_deg=[45.0, 41.0])
    ds = compare_polars(ours, theirs)
    np.testing.assert_allclose(ds["beat_vmg_diff_pct"], [0.0, -20.0])
    np.testing.assert_allclose(ds["beat_angle_diff_deg"], [-1.0, 0.0])
    assert "run_vmg_diff_pct" not in ds


# --- an independent reader and writer: hrosailing -------------------------------------------


def test_hrosailing_reads_our_orc_csv_to_the_same_values(tmp_path, table):
    hro = pytest.importorskip("hrosailing.polardiagram")
    path = write_polar(table, tmp_path / "ours.csv", "orc-csv")
    pd = hro.from_csv(path, fmt="orc")
    np.testing.assert_array_equal(pd.wind_speeds, table.tws_kn)
    np.testing.assert_array_equal(pd.wind_angles, table.twa_deg)
    np.testing.assert_allclose(pd.boat_speeds, table.bsp_kn, rtol=1e-5)


@pytest.mark.parametrize("fmt", ["orc", "opencpn", "array"])
def test_we_read_hrosailing_files_to_the_same_values(tmp_path, fmt):
    hro = pytest.importorskip("hrosailing.polardiagram")
    bsp = np.round(speeds(TWS, TWA), 2)
    pd = hro.PolarDiagramTable(TWS, TWA, bsp)
    path = tmp_path / f"hro_{fmt}.csv"
    pd.to_csv(path, fmt=fmt)
    t = read_polar(path)
    np.testing.assert_array_equal(t.tws_kn, TWS)
    np.testing.assert_array_equal(t.twa_deg, TWA)
    np.testing.assert_array_equal(t.bsp_kn, bsp)


def test_writers_exact_text():
    t = PolarTable(tws_kn=[6, 8], twa_deg=[52, 90.5], bsp_kn=[[4.123456789, np.nan], [5, 6.25]], name="Tiny")
    assert polar_to_text(t, "csv") == "TWA\\TWS;6;8\n52;4.12346;\n90.5;5;6.25\n"
    assert polar_to_text(t, "opencpn") == "twa/tws;6;8\n52;4.1235;\n90.5;5;6.25\n"
    assert polar_to_text(t, "qtvlm") == "TWA\\TWS;6;8\n52;4.12346;0\n90.5;5;6.25\n"
    assert polar_to_text(t, "orc-csv") == "twa/tws;6;8\n0;0;0\n52;4.12346;\n90.5;5;6.25\n"
    assert polar_to_text(t, "expedition").splitlines()[2:] == ["6\t52\t4.12346\t90.5\t5", "8\t90.5\t6.25"]
