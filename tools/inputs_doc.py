"""Write docs/inputs.md: the bounds of every input layline reads, taken from the input models themselves.

Each table of a scenario, yacht and experiment file is listed with every field's range as the model
declares it (``layline.inputs.Between`` / ``Text`` / ``IsoTime``), so the page cannot drift from the
code: ``tests/test_inputs.py`` regenerates it and compares. The limits that are not model fields (the
text files themselves, the CLI options, results, weather, polar and matrix files) are stated below
the tables with the constants they come from.

    python tools/inputs_doc.py            # rewrite docs/inputs.md
    python tools/inputs_doc.py --check    # exit 1 if docs/inputs.md is stale
"""

from __future__ import annotations

import argparse
import sys
import types
import typing
from pathlib import Path

DOC = Path(__file__).resolve().parents[1] / "docs" / "inputs.md"


def _leaf_rule(tp, meta) -> str:
    from pydantic import BaseModel

    from layline.inputs import Between, IsoTime, Text

    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        base, *m = typing.get_args(tp)
        return _leaf_rule(base, tuple(meta) + tuple(m))
    if origin in (typing.Union, types.UnionType):
        parts = [_leaf_rule(a, meta) for a in typing.get_args(tp) if a is not type(None)]
        none = type(None) in typing.get_args(tp)
        return " or ".join(parts) + (" (optional)" if none else "")
    if origin is list:
        (a,) = typing.get_args(tp)
        return f"a list of {_leaf_rule(a, ())}"
    if origin is tuple:
        return "a pair: " + ", ".join(_leaf_rule(a, ()) for a in typing.get_args(tp) if a is not Ellipsis)
    if origin is typing.Literal:
        return "one of " + ", ".join(repr(a) for a in typing.get_args(tp))
    if origin is dict or tp is dict:
        return "a table (validated where it is used)"
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return f"a {tp.__name__} table"
    for m in meta:
        if isinstance(m, Between):
            return m.text(whole=tp is int)
        if isinstance(m, Text):
            return m.text()
        if isinstance(m, IsoTime):
            return "an ISO 8601 time with a zone, e.g. 2026-07-01T12:00:00Z"
        if getattr(m, "pattern", None):
            return f"text matching {m.pattern}"
    if tp is bool:
        return "true or false"
    if tp is typing.Any:
        return "any value (validated where it is used)"
    if tp is str:
        return "a name (validated where it is used)"
    return getattr(tp, "__name__", str(tp))


def _model_table(model, title: str) -> list[str]:
    rows = [f"### {title}", "", "| field | expected | default |", "|---|---|---|"]
    for name, f in model.model_fields.items():
        if f.exclude:
            continue
        rule = _leaf_rule(f.annotation, tuple(f.metadata))
        for m in f.metadata:
            if getattr(m, "max_length", None) is not None and "list" in rule:
                rule += f", at most {m.max_length} items"
            if getattr(m, "pattern", None) and "matching" not in rule:
                rule += f", matching {m.pattern}"
        default = "required" if f.is_required() else repr(f.get_default(call_default_factory=True))
        if len(default) > 40:
            default = default[:37] + "..."
        rows.append(f"| `{name}` | {rule.replace('|', '/')} | {default.replace('|', '/')} |")
    return rows + [""]


def render() -> str:
    from layline import cli_guards as cli
    from layline import course, inputs, scenario
    from layline.crew import helmsman, strategy, trimmer
    from layline.decision import MAX_CELLS, PAYOFF_MAX
    from layline.errors import VALUE_CHARS
    from layline.experiment import schema
    from layline.io import polars
    from layline.wind import gridded, spec
    from layline.yacht import params

    out = [
        "# Inputs and their bounds",
        "",
        "Every number layline reads has a range; NaN and inf are refused everywhere; every name and text is",
        "printable (no NUL or other control character) and of bounded length; times are ISO 8601 with a",
        "zone. A value outside its range is one line on stderr naming the field, the value and the range,",
        "exit code 2 (README, *Bad input*). The tables below are written from the input models by",
        "`tools/inputs_doc.py` (a test checks that this page is current).",
        "",
        "## Text files",
        "",
        f"- A scenario, yacht, experiment, payoff-matrix or polar file is a regular file of at most "
        f"{inputs.MAX_TEXT_BYTES:,} bytes, UTF-8 (a polar file that is not is read as cp1252, as old Windows "
        "tools write it), without a NUL character.",
        f"- TOML and JSON tables and arrays nest at most {inputs.MAX_DEPTH} deep.",
        f"- Names (boats, yachts, sails, scenarios, factors, alternatives, outcomes) are single printable lines "
        f"of at most {inputs.NAME_CHARS} characters; descriptions at most {inputs.TEXT_CHARS:,} characters; "
        f"file paths inside a file at most {inputs.PATH_CHARS}. A message quotes a value up to {VALUE_CHARS} "
        "characters, cut in the middle.",
        "",
        "## Scenario file",
        "",
        "Besides each field's range: `record_interval_s`, `helm_period_s` and `trim_period_s` are whole "
        "multiples of `dt_s`; the wind every boat starts in (at t = 0) is above 0.2 m/s and at most "
        f"{scenario.START_WIND_MAX:.2f} m/s (60 kn).",
        "",
    ]
    out += _model_table(scenario.Scenario, "top level")
    out += _model_table(scenario.Simulation, "[simulation]")
    out += _model_table(scenario.BoatSpec, "[[boats]]")
    out += _model_table(scenario.Start, "[boats.start]")
    out += _model_table(helmsman.HelmSettings, "[boats.helmsman]")
    out += _model_table(trimmer.TrimSettings, "[boats.trimmer]")
    out += _model_table(strategy.StrategySettings, "[boats.strategy]")
    out += _model_table(spec.WindSpec, "[wind]")
    for m in (spec.ScheduleChange, spec.Schedule, spec.Oscillating, spec.Persistent, spec.Gusts, spec.StochasticShifts):
        out += _model_table(m, f"[[wind.components]]: {m.__name__}")
    for m in (course.WindwardLeeward, course.Triangle, course.UpwindBeat, course.Marks, course.LineSpec,
              course.MarkSpec, course.GateSpec):
        out += _model_table(m, f"[course]: {m.__name__}")
    out += ["## Yacht file", "",
            "Besides each field's range: `hull.lwl` at most `hull.loa`, `hull.bwl` at most `hull.bmax`, the rudder aft "
            "of the CG, keel, rudder and sail-plan positions within `hull.loa` of the CG, `mass_total` within a "
            "factor of 3 of the canoe body's displacement (`hull.canoe_volume` of sea water), a GZ table starting "
            "at 0, 0 with the heel increasing. Hull ratios outside the DSYHS validity ranges are a warning, not "
            "an error (the resistance is extrapolated).", ""]
    for m, t in ((params.Yacht, "top level"), (params.Hull, "[hull]"), (params.Foil, "[keel] and [rudder]"),
                 (params.Rig, "[rig]"), (params.Kite, "[[kites]]"), (params.Stability, "[stability]"),
                 (params.Mass, "[mass]"), (params.Crew, "[crew]")):
        out += _model_table(m, t)
    out += ["## Experiment file", "",
            f"Besides each field's range: the design has at most {schema.MAX_RUNS:,} runs; every factor level, "
            "alternative and outcome makes a scenario that is validated as a scenario file is (and, by "
            "`layline validate` and `layline sweep`, checked as `race` would: the course laid, a gridded wind's "
            "file read, a wind at every start); probabilities are given for all outcomes or none and sum to 1.",
            ""]
    for m, t in ((schema.Experiment, "top level"), (schema.Factor, "[[factors]]"),
                 (schema.Alternative, "[[alternatives]]"), (schema.Outcome, "[[outcomes]]"),
                 (schema.MonteCarlo, "monte_carlo"), (schema.Classifier, "[classifier]"),
                 (schema.WindClass, "[[classifier.classes]]"), (schema.Payoff, "[payoff]")):
        out += _model_table(m, t)
    out += [
        "## Other files",
        "",
        f"- **Payoff matrix** (CSV): at most {MAX_CELLS:,} rows and cells a row; payoffs and standard errors "
        f"finite within +-{PAYOFF_MAX:g}, standard errors >= 0; names as above.",
        f"- **Polar and certificate files**: finite numbers; TWS within 0-{polars.SPEED_MAX_KN:g} kn and TWA within "
        f"0-180 deg, both increasing; boat speeds within 0-{polars.SPEED_MAX_KN:g} kn (a blank is a missing point).",
        f"- **Weather files** (NetCDF, GRIB): finite values; wind speeds of at most {gridded.GRID_SPEED_MAX:g} m/s "
        "at every node; known units; at least 2 x 2 nodes; the grid covers the course (2 km round it).",
        "- **Results files** (`results.nc`): written by layline (attribute `format`); every variable on its "
        "dimensions in layline's order (`run`, `boat`, `time`; `waypoint`; `event`); at least one run, boat "
        "and time sample; finite, increasing times; printable, unique boat names; events of existing runs "
        "and boats.",
        "",
        "## Command-line options",
        "",
        "| option | expected |",
        "|---|---|",
        f"| `polar --tws` | numbers in (0, 60] kn, at most {cli.MAX_LIST} |",
        f"| `polar --twa` | numbers in [0, 180] deg (0: head to wind, no speed), at most {cli.MAX_LIST} |",
        "| `polar --heel-max` | a number in [1, 60] deg |",
        "| `decide --alpha` | a number in [0, 1] |",
        "| `decide --risk-aversion` | a number in [-1000000, 1000000] 1/payoff |",
        "| `sweep --workers` | a whole number in [1, 4 per core] |",
        "| `sweep --chunk-runs` | a whole number in [1, 1000000] |",
        "| `sweep --scheduler` | a dask scheduler address, e.g. tcp://127.0.0.1:8786, that answers within 3 s |",
        "| `replay --rate-hz` | a number in (0, 50] Hz |",
        "| `animate --fps`, `--speed`, `--dpi` | [1, 60]; (0, 10000]; [10, 600] |",
        "| `export --interval`, `--magvar` | (0, 86400] s; [-180, 180] deg |",
        "| `plot --time` | a number in [0, 1000000] s |",
        "| `--run` | a whole number >= 0 (and a run of the file) |",
        "| `-o`, `--plot`, `--x3d` | a path that can be written: checked before any work (a directory where a "
        "file is wanted, a file where a directory is, a device, a missing or unwritable place are refused); "
        "figures end in a suffix matplotlib writes |",
        "",
        f"A race estimated (at {cli.STEP_COST_S * 1e6:g} us a boat-step, from `benchmarks/bench_race.py`) to take "
        f"more than {cli.NOTICE_S / 60:.0f} min says so before it starts; beyond {cli.HARD_LIMIT_S / 3600:g} h, or "
        f"{cli.RECORD_LIMIT_BYTES / 1e9:g} GB of records, `race` and `sweep` need `--force`.",
        "",
    ]
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args(argv)
    text = render()
    if a.check:
        same = DOC.is_file() and DOC.read_text(encoding="utf-8") == text
        print("docs/inputs.md is current" if same else "docs/inputs.md is stale: run python tools/inputs_doc.py")
        return 0 if same else 1
    DOC.write_text(text, encoding="utf-8")
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
