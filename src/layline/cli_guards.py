"""The command line's guards: one-line errors and exit codes, bounded options and paths, long- and first-run notices.

Every failure a user can cause is one line on stderr, through ``OneLineGroup`` (the typer group of
``layline``, so ``typer.testing.CliRunner`` sees the same): a ``LaylineError`` (bad input, an
unwritable output) and a usage error (an unknown option or command, a missing argument, a value that
is not a number) exit with code 2, ``Interrupted`` (Ctrl-C) with 130 and its line saying what was
kept. Never a traceback. ``check_number`` and ``parse_numbers`` bound the CLI's numbers as
``layline.inputs.Between`` bounds a file's; ``figure_path`` checks a figure's name and place before
any work. ``cost_notice`` says what a long race or sweep costs before it starts and refuses one
beyond ``HARD_LIMIT_S`` without ``--force``; ``first_run`` says, before a compile on a cold cache,
what is compiled and about how long it takes (a spinner on a terminal), and nothing when warm.
"""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

import typer
from rich.console import Console
from typer.core import TyperGroup

from layline.errors import Interrupted, LaylineError

# the cost of a race, from benchmarks/bench_race.py: one acc-v5 with its crew sails a 900 s leg (18,000
# steps) in 27 ms, 1.5 us a boat-step, recording included; 2 us leaves room for a loaded machine
STEP_COST_S = 2.0e-6
NOTICE_S = 120.0  # a race or sweep estimated to take longer says so before it starts
HARD_LIMIT_S = 4 * 3600.0  # beyond this (or RECORD_LIMIT_BYTES of records) it needs --force
RECORD_LIMIT_BYTES = 4.0e9
POLAR_POINT_COST_S = 4.0e-3  # one (TWS, TWA) point of the VPP, all sail sets (the 7 x 32 YD-41 polar: 0.8 s)
MAX_LIST = 200  # numbers in a comma-separated option
MAX_WORKERS = 4 * (os.cpu_count() or 1)  # local worker processes of a sweep (more only slow it down)
FIRST_RUN = "first run of this layline"  # how the first-run notice begins

# rich sizes its tables to the terminal, and to 80 columns when writing to a pipe or a log, where the
# results table (about 105 columns) would be cut to "31:…"; COLUMNS, when set, still rules
console = Console(width=None if sys.stdout.isatty() or "COLUMNS" in os.environ else 132)
err_console = Console(stderr=True)


def say(text: str) -> None:
    """One line on stderr, as it is (no markup, no wrapping)."""
    err_console.print(text, markup=False, highlight=False, soft_wrap=True)


def run(call) -> int:
    """Run the click command; every failure the user can cause becomes one line on stderr and an exit code."""
    try:
        rv = call()
    except Interrupted as exc:
        say(str(exc))
        return 130
    except LaylineError as exc:
        say(f"error: {exc}")
        return 2
    except KeyboardInterrupt:
        say("interrupted; nothing written")
        return 130
    except Exception as exc:
        # click's exceptions (typer's vendored copy of click, or click itself): matched by their names
        kinds = {c.__name__ for c in type(exc).__mro__}
        ctx = getattr(exc, "ctx", None)
        if "NoArgsIsHelpError" in kinds:
            typer.echo(ctx.get_help() if ctx is not None else exc.format_message())
            return 0
        if "Abort" in kinds:
            say("interrupted; nothing written")
            return 130
        if "ClickException" not in kinds:
            raise
        msg = " ".join(exc.format_message().split())
        if "UsageError" in kinds:
            cmd = ctx.command_path if ctx is not None else "layline"
            say(f"error: {cmd}: {msg} (see '{cmd} --help')")
        else:
            say(f"error: {msg}")
        return 2
    return rv if isinstance(rv, int) else 0


class OneLineGroup(TyperGroup):
    """Typer's group with every error the user can cause as one line (also under ``typer.testing.CliRunner``)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        code = run(lambda: super(OneLineGroup, self).main(
            args=args, prog_name="layline", complete_var=complete_var, standalone_mode=False, **extra))
        if standalone_mode:
            sys.exit(code)
        return code


# --- numbers and paths at the edge ------------------------------------------------------------


def check_number(field: str, value, lo: float, hi: float, unit: str = "", *, lo_open: bool = False,
                 whole: bool = False):
    """A CLI number within its range (finite), else a ConfigError naming the option, the value and the range."""
    from layline.inputs import Between

    return Between(lo, hi, unit, lo_open=lo_open).check(field, value, whole=whole)


def parse_numbers(text: str | None, field: str, lo: float = -1e300, hi: float = 1e300, unit: str = "",
                  *, lo_open: bool = False) -> list[float] | None:
    """Parse ``"4,6,8"`` into floats, each finite and in range, at most ``MAX_LIST`` of them; a bad item is
    a ConfigError naming the option."""
    from layline.errors import field_error

    if text is None:
        return None
    items = [s.strip() for s in text.split(",") if s.strip()]
    if not items:
        raise field_error(field, text, "a comma-separated list of numbers")
    if len(items) > MAX_LIST:
        raise field_error(field, f"{len(items)} numbers", f"at most {MAX_LIST}")
    out = []
    for s in items:
        try:
            v = float(s)
        except ValueError:
            raise field_error(field, s, "a number in a comma-separated list") from None
        out.append(check_number(field, v, lo, hi, unit, lo_open=lo_open))
    return out


def figure_path(path: Path, field: str) -> Path:
    """A figure's output path: a suffix matplotlib writes, a place that can be written."""
    from layline.errors import field_error
    from layline.files import check_file

    formats = (".png", ".pdf", ".svg", ".svgz", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff", ".webp")
    if path.suffix.lower() not in formats:
        raise field_error(field, str(path), f"a name ending in one of {', '.join(formats)}")
    return check_file(path, field)


def kept(path: Path, existed: bool) -> str:
    """What an interrupted or failed command leaves of its output."""
    return f"{path} unchanged" if existed else "nothing written"


# --- notices before a long or a first run ------------------------------------------------------


def cold(product: str) -> bool:
    """Whether a compiled function (``module.name``, as numba names its cache index) is missing from layline's
    compile cache (``NUMBA_CACHE_DIR``, a directory named by a digest of the sources)."""
    cache = os.environ.get("NUMBA_CACHE_DIR")
    if not cache:  # numba's default cache places: do not guess
        return False
    tag = f"py{sys.version_info.major}{sys.version_info.minor}"
    return next(Path(cache).glob(f"*/{product}-*.{tag}.nbi"), None) is None


@contextlib.contextmanager
def first_run(is_cold: bool, what: str, seconds: str):
    """Before a compile on a cold cache: one line saying so and about how long (a spinner on a terminal);
    nothing when the cache is warm. Yields a function that stops the spinner."""
    if not is_cold:
        yield lambda: None
        return
    from layline import _cache_root, source_digest

    where = _cache_root(source_digest())
    say(f"{FIRST_RUN}: compiling {what} into {where}, about {seconds} (once; later runs start at once)")
    status = err_console.status(f"compiling {what}…", spinner="dots") if err_console.is_terminal else None
    if status is not None:
        status.start()
    stopped = []

    def stop():
        if status is not None and not stopped:
            stopped.append(True)
            status.stop()

    try:
        yield stop
    finally:
        stop()


def cost_notice(what: str, seconds: float, record_bytes: float, force: bool, detail: str) -> None:
    """Say what a long job costs before it starts; beyond the hard limits refuse it unless ``force``."""
    from layline.errors import ConfigError

    def hm(s):
        return f"{s / 3600.0:.1f} h" if s >= 3600.0 else f"{s / 60.0:.0f} min" if s >= 60.0 else f"{s:.0f} s"

    big = seconds > HARD_LIMIT_S or record_bytes > RECORD_LIMIT_BYTES
    if big and not force:
        raise ConfigError(
            f"{what}: {detail}: about {hm(seconds)} and {record_bytes / 1e9:.1f} GB of records on this machine's "
            f"benchmark figures: expected at most {hm(HARD_LIMIT_S)} and {RECORD_LIMIT_BYTES / 1e9:.0f} GB, or "
            "--force to run it anyway")
    if seconds > NOTICE_S or big:
        say(f"{what}: {detail}: about {hm(seconds)} on this machine's benchmark figures")
