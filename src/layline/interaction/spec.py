"""What a race's boats do to each other, as the race kernel is told it (``race.Runner``, ``scenario.Race``).

A light module (no compiled code): the scenario builds it before any kernel is imported.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Interaction:
    """How the boats of a race meet (DESIGN rule 11): wind shadow from each rig's wake, evaluated every
    ``shadow_every`` steps, and the racing rules, judged every ``every`` steps, each from the fleet's state
    at the start of that step and held until the next."""

    wind_shadow: bool = False
    rules: bool = False  # the racing rules: keeping clear, contact, incidents and penalties (docs/rules.md)
    penalty: str = "two_turns"  # what a breach costs: "two_turns", "one_turn" or "none" (logged only)
    every: int = 4  # the rules: 0.2 s at the default 0.05 s step, the helmsman's rate (docs/rules.md §3)
    shadow_every: int = 10  # the wakes: 0.5 s at 0.05 s (docs/model.md §14.6: converged to 0.01 % of VMG)

    @property
    def on(self) -> bool:
        return self.wind_shadow or self.rules

    @property
    def penalty_deg(self) -> float:
        return {"two_turns": 720.0, "one_turn": 360.0, "none": 0.0}[self.penalty]
