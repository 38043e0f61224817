"""The messages a page may send to the play server: their validation and the rate they may come at.

Every message is a JSON object with a ``type``; ``parse_message`` turns the text into one validated
message or raises ``ConfigError`` with one line (what was wrong, what was expected), which the server
sends back as an ``error``: a malformed, unknown or out-of-range message never reaches the race.
``Bucket`` is the token bucket that bounds how fast one page may send.
"""

from __future__ import annotations

import json
import math
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

from layline.debrief.session import ORDERS  # the orders without degrees
from layline.errors import ConfigError
from layline.inputs import validation_message

MAX_BYTES = 4096  # the largest message a page may send (larger: the WebSocket is closed, 1009)
RATE = 20.0  # messages a second a page may send on average ...
BURST = 40.0  # ... and at once
FLOOD_CLOSE = 2000  # messages dropped before a flooding page is disconnected (1008)


class _Msg(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Hello(_Msg):
    type: Literal["hello"]
    since: int = Field(default=-1, ge=-1)  # the last record slot the page has
    events: int = Field(default=0, ge=0)  # the events it has
    decisions: int = Field(default=0, ge=0)  # the decisions it has


class Answer(_Msg):
    type: Literal["answer"]
    id: int = Field(ge=1)
    option: str = Field(min_length=1, max_length=32)


class Command(_Msg):
    type: Literal["command"]
    order: Literal["tack", "gybe", "auto", "layline", "round", "twa", "awa", "heading", "up", "down"]
    deg: float | None = Field(default=None, allow_inf_nan=False)

    def to_order(self):
        """The order for ``race.Runner.command``."""
        if self.order in ORDERS:
            if self.deg is not None:
                raise ConfigError(f"command {self.order}: deg = {self.deg!r}: expected none")
            return self.order
        if self.deg is None:
            raise ConfigError(f"command {self.order}: deg: expected degrees")
        return (self.order, float(self.deg))


class Speed(_Msg):
    type: Literal["speed"]
    value: float = Field(ge=1.0, le=16.0, allow_inf_nan=False)


class Pause(_Msg):
    type: Literal["pause"]


class Resume(_Msg):
    type: Literal["resume"]


class Ping(_Msg):
    type: Literal["ping"]


Message = Annotated[Hello | Answer | Command | Speed | Pause | Resume | Ping, Field(discriminator="type")]
_ADAPTER = TypeAdapter(Message)
TYPES = ("hello", "answer", "command", "speed", "pause", "resume", "ping")


def parse_message(text: str):
    """One validated message from a page's text; ConfigError (one line) for anything else."""
    if len(text) > MAX_BYTES:
        raise ConfigError(f"message of {len(text)} characters: expected at most {MAX_BYTES}")
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise ConfigError(f"message {text[:40]!r}: not JSON ({exc.__class__.__name__}): expected a JSON object "
                          "with a type") from None
    if not isinstance(data, dict):
        raise ConfigError(f"message {text[:40]!r}: expected a JSON object with a type")
    kind = data.get("type")
    if kind not in TYPES:
        raise ConfigError(f"message type = {str(kind)[:40]!r}: expected one of {', '.join(TYPES)}")
    try:
        return _ADAPTER.validate_python(data)
    except ValidationError as exc:
        raise ConfigError(validation_message(exc, f"message {kind}")) from None


class Bucket:
    """A token bucket: ``take(now)`` is True while the page keeps within ``rate`` messages a second
    (``burst`` at once)."""

    def __init__(self, rate: float = RATE, burst: float = BURST):
        self.rate = rate
        self.burst = burst
        self.tokens = burst
        self.t = -math.inf

    def take(self, now: float) -> bool:
        if self.t == -math.inf:
            self.t = now
        self.tokens = min(self.burst, self.tokens + (now - self.t) * self.rate)
        self.t = now
        if self.tokens >= 1.0:
            self.tokens -= 1.0
            return True
        return False
