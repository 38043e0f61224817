"""What a test needs from outside Python's core packages: skipped on a developer's machine without it, a
failure under CI (``CI`` set, as ``.ci/run`` sets it), where ``.ci/run`` installs every one of them —
Debian's chromium and ffmpeg, the ``grib`` extra (cfgrib, eccodes) — so that no claimed feature goes
untested behind a skip (issue 15 item 10)."""

from __future__ import annotations

import importlib
import os
import shutil

import pytest


def unavailable(why: str):
    """Skip the test with ``why``; under CI fail it instead."""
    if os.environ.get("CI"):
        pytest.fail(f"{why} (CI is set: .ci/run installs it, so this test must run)")
    pytest.skip(why)


def require_module(name: str, install: str):
    """The module ``name``, or ``unavailable`` with how to ``install`` it."""
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        unavailable(f"{name} is not importable ({exc}): {install}")


def require_executable(name: str, install: str) -> str:
    """The path of the executable ``name`` on the PATH, or ``unavailable`` with how to ``install`` it."""
    path = shutil.which(name)
    if path is None:
        unavailable(f"no `{name}` on the PATH: {install}")
    return path
