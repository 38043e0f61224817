"""layline.inputs: every number of every input table bounded, every string printable and bounded, text files
read within limits, pydantic errors as one line naming the field, the value and the range (issue 21)."""

import math
import types
import typing

import pytest
from pydantic import BaseModel

from layline.errors import ConfigError
from layline.inputs import Between, IsoTime, Text, parse_iso_time, parse_toml, read_text, read_toml


def _input_models():
    """Every pydantic model a user's file is validated with (scenario, wind, course, crew, yacht, experiment)."""
    from layline import course, scenario
    from layline.crew import helmsman, navigator, strategy, trimmer
    from layline.experiment import schema
    from layline.wind import spec
    from layline.yacht import estimate, params

    mods = (scenario, spec, course, helmsman, navigator, strategy, trimmer, params, schema, estimate)
    found = []
    for m in mods:
        for obj in vars(m).values():
            if isinstance(obj, type) and issubclass(obj, BaseModel) and obj.__module__ == m.__name__:
                found.append(obj)
    return found


# the tables and free-form values an input model hands on to another validated parser (checked there)
HANDED_ON = {("Scenario", "wind"), ("Scenario", "course"), ("BoatSpec", "strategy"), ("BoatSpec", "helmsman"),
             ("BoatSpec", "trimmer"), ("Factor", "levels"), ("Alternative", "overrides"), ("Outcome", "wind"),
             ("Experiment", "base")}


def _leaves(tp, meta=()):
    """(type, metadata) of every leaf of an annotation, through Optional, Annotated, list and tuple."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        base, *m = typing.get_args(tp)
        yield from _leaves(base, tuple(meta) + tuple(m))
    elif origin in (typing.Union, types.UnionType):
        for a in typing.get_args(tp):
            if a is not type(None):
                yield from _leaves(a, meta)
    elif origin in (list, tuple):
        for a in typing.get_args(tp):
            if a is not Ellipsis:
                yield from _leaves(a, ())
    else:
        yield tp, tuple(meta)


def test_every_number_and_string_of_every_input_table_is_bounded():
    """A float or int field without a Between, or a str field without a Text/IsoTime or pattern, is the
    hole through which NaN, inf, 1e308 or a NUL character got in (issue 21's 33 absurd inputs)."""
    models = _input_models()
    assert len(models) >= 28, [m.__name__ for m in models]
    holes = []
    for model in models:
        for name, f in model.model_fields.items():
            if f.exclude or (model.__name__, name) in HANDED_ON:
                continue
            for tp, meta in _leaves(f.annotation, tuple(f.metadata)):
                if tp in (float, int) and not any(isinstance(m, Between) for m in meta):
                    holes.append(f"{model.__name__}.{name}: {tp.__name__} without a range")
                if tp is str and not any(isinstance(m, Text | IsoTime) or getattr(m, "pattern", None)
                                         for m in meta):
                    holes.append(f"{model.__name__}.{name}: str without a length and character rule")
                if tp in (dict, typing.Any) or typing.get_origin(tp) is dict:
                    holes.append(f"{model.__name__}.{name}: a free-form table")
    assert not holes, holes


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, 1e308, -1e308, True, "3"])
def test_a_range_refuses_nan_inf_huge_bools_and_text(value):
    with pytest.raises(ConfigError, match=r"^--x = .*: expected a number in \(0, 60\] kn$"):
        Between(0.0, 60.0, "kn", lo_open=True).check("--x", value)


def test_a_range_keeps_its_ends_as_documented():
    b = Between(0.0, 60.0, "kn", lo_open=True)
    assert b.check("--x", 60.0) == 60.0 and b.contains(1e-300)
    with pytest.raises(ConfigError):
        b.check("--x", 0.0)
    with pytest.raises(ConfigError, match="a whole number in"):
        Between(1, 100).check("--n", 2.5, whole=True)


@pytest.mark.parametrize(
    "data,why",
    [
        (b"\x00\x01\x02\xff\xfe binary", "not UTF-8 text"),
        ("name = 'x'\n".encode("utf-16"), "not UTF-8 text"),
        ("# café\nname = 'x'\n".encode("latin-1"), "not UTF-8 text"),
        (b"name = 'a'\n\x00\n", "a NUL character on line 2"),
    ],
)
def test_a_text_file_that_is_not_utf8_text_is_one_line(tmp_path, data, why):
    p = tmp_path / "f.toml"
    p.write_bytes(data)
    with pytest.raises(ConfigError, match=why) as info:
        read_text(p, "scenario")
    assert "\n" not in str(info.value) and str(info.value).startswith("scenario = ")


def test_a_directory_a_device_and_a_huge_file_are_refused_before_reading(tmp_path):
    with pytest.raises(ConfigError, match="is a directory: expected a file"):
        read_text(tmp_path, "scenario")
    with pytest.raises(ConfigError, match="not a regular file"):
        read_text("/dev/zero", "scenario")  # reading it would never end
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * 100)
    with pytest.raises(ConfigError, match="100 bytes: expected a text file of at most 10 bytes"):
        read_text(big, "scenario", max_bytes=10)
    with pytest.raises(ConfigError, match="no such file"):
        read_text(tmp_path / "absent.toml", "scenario")


def test_a_latin1_polar_file_still_reads_through_its_fallback(tmp_path):
    p = tmp_path / "p.csv"
    p.write_bytes("TWA\\TWS;6\n45°;5.0\n".encode("cp1252"))
    assert "45°" in read_text(p, "polar file", fallback="cp1252")


@pytest.mark.parametrize("depth", [50_000, 100_000])
def test_toml_nested_tens_of_thousands_deep_is_one_line(depth):
    """tomllib recursed into a RecursionError on these (issue 21)."""
    with pytest.raises(ConfigError, match="nested too deep"):
        parse_toml("x = " + "[" * depth + "]" * depth, "f.toml")


def test_toml_nested_past_the_limit_but_parseable_is_refused_too():
    with pytest.raises(ConfigError, match="nested more than 32 deep"):
        parse_toml("x = " + "[" * 40 + "]" * 40, "f.toml")
    assert parse_toml("x = [[1, 2], [3]]", "f.toml") == {"x": [[1, 2], [3]]}


def test_read_toml_returns_the_data_and_the_text(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text("name = 'x'\n[simulation]\ndt_s = 0.05\n", encoding="utf-8")
    data, text = read_toml(p, "scenario")
    assert data == {"name": "x", "simulation": {"dt_s": 0.05}} and text.startswith("name")


@pytest.mark.parametrize(
    "value,ok",
    [("2026-07-01T12:00:00Z", True), ("2026-07-01T12:00:00+02:00", True), ("2026-07-01T12:00:00", False),
     ("yesterday at noon", False), ("2026-13-01T00:00:00Z", False), ("1066-10-14T09:00:00Z", False)],
)
def test_times_are_iso_8601_with_a_zone(value, ok):
    if ok:
        assert parse_iso_time(value).utcoffset() is not None
    else:
        with pytest.raises(ValueError, match="ISO 8601"):
            parse_iso_time(value)


@pytest.mark.parametrize(
    "value,bad",
    [("Headers", False), ("Ærø 7 ⛵", False), ("", True), ("A\x00B", True), ("a\nb", True), ("x" * 121, True),
     ("\u2028", True)],
)
def test_names_are_printable_single_lines_of_bounded_length(value, bad):
    why = Text(min_chars=1).problem(value)
    assert (why is not None) == bad, why


def test_the_scenario_message_names_the_field_the_value_and_the_range(tmp_path):
    from layline import scenario

    p = tmp_path / "s.toml"
    p.write_text((
        "[simulation]\ndt_s = 1e-9\n[wind]\ntws_kn = 8.0\ntwd_deg = 0.0\n"
        "[course]\nkind = 'upwind_beat'\nleg_nm = 0.5\n[[boats]]\nname = 'A'\nyacht = 'acc-v5'\n"
    ), encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        scenario.load(p)
    assert str(info.value) == f"{p}: simulation.dt_s = 1e-09: expected a number in [0.001, 0.2] s"


def test_a_200000_character_value_is_quoted_in_part():
    from layline import scenario

    d = {"wind": {"tws_kn": 8.0, "twd_deg": 0.0}, "course": {"kind": "upwind_beat", "leg_nm": 0.5},
         "boats": [{"name": "x" * 200_000, "yacht": "acc-v5"}]}
    with pytest.raises(ConfigError) as info:
        scenario.scenario_from_dict(d)
    msg = str(info.value)
    assert len(msg) < 400 and "boats[0].name" in msg and "it has 200000" in msg


def test_docs_inputs_md_lists_the_bounds_the_code_has():
    """docs/inputs.md is written from the models by tools/inputs_doc.py; a bound changed without the page is
    caught here (run ``python tools/inputs_doc.py``)."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("inputs_doc", root / "tools" / "inputs_doc.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert (root / "docs" / "inputs.md").read_text(encoding="utf-8") == mod.render()
