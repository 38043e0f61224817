"""Helpers shared by test modules (not tests themselves): the crew's test harness, synthetic races and the
FAIR V cross-check model (``fairv_model``, a second 4-DOF yacht of its own, docs/model.md §13).

A test module imports from here (``from helpers import crew_harness``), never from another test module;
fixtures shared by several modules live in the conftest.py files instead. ``tests/`` is on the import
path through ``pythonpath`` in pyproject's pytest settings.
"""
