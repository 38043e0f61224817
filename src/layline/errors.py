"""The error classes of layline: every user-facing failure is one of these, and the one-line message form."""

from pathlib import Path

VALUE_CHARS = 160  # a value is quoted in a message up to this many characters


class LaylineError(Exception):
    """Base class of every error layline raises on purpose."""


class ConfigError(LaylineError, ValueError):
    """Bad input: a file, a table or an argument that names a field, its value and what was expected."""


class SimulationError(LaylineError):
    """A simulation that cannot proceed (not a single boat failing: that is a status)."""


class Interrupted(LaylineError):
    """The user stopped a command (Ctrl-C); the message says what was kept."""


def short_repr(value: object, limit: int = VALUE_CHARS) -> str:
    """``repr(value)``, its middle cut to keep ``limit`` characters (a 200,000-character name stays one line;
    a long path keeps its file name)."""
    r = repr(str(value)) if isinstance(value, Path) else repr(value)
    if len(r) <= limit:
        return r
    half = (limit - 1) // 2
    return r[:half] + "…" + r[len(r) - half:]


def field_error(field: str, value: object, expected: str, where: str = "") -> ConfigError:
    """Build the standard message: ``[where: ]field = value: expected ...``."""
    prefix = f"{where}: " if where else ""
    return ConfigError(f"{prefix}{field} = {short_repr(value)}: expected {expected}")
