"""Test-suite settings: hypothesis runs derandomized under CI (the same examples on every run, so a
landing is reproducible); locally it explores new random examples each run, which is how it found
the subnormal risk-aversion edge cases in test_decision_properties.py."""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
