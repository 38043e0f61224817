"""The session directory of an interactive race: its files, written as the race goes and read back.

DESIGN §12. A session holds everything needed to sail its race again and to fork it at each decision::

    SESSION/
      session.json     what was played: format, the sailor's boat, the settings, status
                       ("running", "paused", "finished", "stopped"), the race time reached
      scenario.toml    the scenario's text
      decisions.json   the decision log, rewritten whole (through a temporary file) at each decision:
                       {"format": "layline-decisions", "version": 1, "boat": ..., "settings": {...},
                        "decisions": [{"seq", "step", "t", "kind", "offered", "chosen", "order", "by",
                                       "wall_s", "snapshot", ...}, ...]}
      snapshots/       dNNNN_sSSSSSSS.npz: the race state (kernel.state.FleetState, no pickle) at the
                       step of decision NNNN, before it was answered
      results.nc       the race so far (NaN where not yet sailed): at the start, at checkpoints, at the end
      debrief.json, debrief.html   the debrief (``layline debrief SESSION``)

Every file is written to a temporary name and renamed (``layline.files``), so a server killed at any
moment leaves files that are whole: the last decision log and snapshots, the last checkpoint of the
results. ``kind`` is a decision kind (``debrief.kinds``) for a prompt, or "command" for an order the
sailor gave without being asked (``order``: "tack", "gybe", "auto", "layline", "round", [mode,
degrees]); ``by`` says who chose: "sailor", "timeout" (the kind's default), "script" or "default"
(scripted play without an entry).
"""

from __future__ import annotations

import json
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from layline import __version__
from layline.errors import ConfigError, LaylineError
from layline.files import write_text, write_with
from layline.kernel.state import FleetState

SESSION_FORMAT = "layline-session"
DECISIONS_FORMAT = "layline-decisions"
VERSION = 1
STEERING = ("twa", "awa", "heading", "up", "down")
ORDERS = ("tack", "gybe", "auto", "layline", "round")


def _utc() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def command_json(order) -> object:
    """A sailor's command as JSON: "tack", "gybe", "auto", "layline", "round" or [mode, degrees]."""
    return list(order) if isinstance(order, tuple) else order


def command_from_json(value, where: str = "order") -> object:
    """The inverse of ``command_json``; ConfigError naming a value that is not a command."""
    if isinstance(value, str) and value in ORDERS:
        return value
    if isinstance(value, list) and len(value) == 2 and value[0] in STEERING and isinstance(value[1], int | float) \
            and not isinstance(value[1], bool):
        return (value[0], float(value[1]))
    raise ConfigError(f"{where} = {value!r}: expected 'tack', 'gybe', 'auto', 'layline', 'round' or [mode, degrees] "
                      f"with mode one of {', '.join(STEERING)}")


def save_state(state: FleetState, path: Path) -> Path:
    """Write a race state as a compressed ``.npz`` (through a temporary file)."""
    def put(tmp: Path) -> None:
        with tmp.open("wb") as fh:
            np.savez_compressed(fh, **state.arrays())  # the records not yet sailed are NaN: they pack to nothing

    return write_with(path, put, "the race snapshot")


def load_state(path: Path) -> FleetState:
    """Read a snapshot written by ``save_state`` (no pickle); ConfigError naming a missing or broken file."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"snapshot {str(p)!r}: no such file")
    try:
        with np.load(p, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{p}: not a readable snapshot ({type(exc).__name__}: {exc})") from None
    return FleetState.from_arrays(arrays, where=str(p))


@dataclass
class SessionWriter:
    """Writes a session directory as the race goes (see the module docstring)."""

    root: Path
    boat: str
    boat_index: int
    settings: dict
    scenario_text: str
    scenario_path: str | None = None
    decisions: list[dict] = field(default_factory=list)
    status: str = "running"
    t: float = 0.0
    pool: object = None  # a one-worker executor: the files are then written there, in order


    def __post_init__(self):
        self.root = Path(self.root)
        (self.root / "snapshots").mkdir(parents=True, exist_ok=True)
        self.started = _utc()
        write_text(self.root / "scenario.toml", self.scenario_text, "the session's scenario")
        self._write_decisions()
        self.write_meta()

    def write_meta(self, status: str | None = None, t: float | None = None) -> None:
        if status is not None:
            self.status = status
        if t is not None:
            self.t = float(t)
        meta = {"format": SESSION_FORMAT, "version": VERSION, "layline_version": __version__,
                "boat": self.boat, "boat_index": self.boat_index, "settings": self.settings,
                "scenario": "scenario.toml", "scenario_path": self.scenario_path, "status": self.status,
                "t": self.t, "decisions": len(self.decisions), "started_utc": self.started, "updated_utc": _utc()}
        write_text(self.root / "session.json", json.dumps(meta, indent=1, allow_nan=False), "the session file")

    def _write_decisions(self, decisions: list[dict] | None = None) -> None:
        doc = {"format": DECISIONS_FORMAT, "version": VERSION, "boat": self.boat, "settings": self.settings,
               "decisions": self.decisions if decisions is None else decisions}
        write_text(self.root / "decisions.json", json.dumps(doc, indent=1, allow_nan=False), "the decision log")

    def snapshot_path(self, seq: int, step: int) -> Path:
        return self.root / "snapshots" / f"d{seq:04d}_s{step:08d}.npz"

    def append(self, entry: dict, snapshot: FleetState | None = None) -> dict:
        """Append a decision (its snapshot written first, so that a logged decision always has its file);
        with a ``pool``, the files are written there and this returns at once."""
        entry = dict(entry)
        entry["seq"] = len(self.decisions) + 1
        path = self.snapshot_path(entry["seq"], int(entry["step"])) if snapshot is not None else None
        entry["snapshot"] = str(path.relative_to(self.root)) if path is not None else None
        self.decisions.append(entry)
        doc = list(self.decisions)

        def write():
            if path is not None:
                save_state(snapshot, path)
            self._write_decisions(doc)

        if self.pool is not None:
            self.pool.submit(write)
        else:
            write()
        return entry

    def write_results(self, ds) -> Path:
        from layline.results import save

        return write_with(self.root / "results.nc", lambda tmp: save(ds, tmp), "the session's results")


@dataclass
class Session:
    """A session read back: its directory, meta, scenario text and decision log."""

    root: Path
    meta: dict
    scenario_text: str
    decisions: list[dict]
    settings: dict

    @property
    def boat(self) -> str:
        return str(self.meta["boat"])

    @property
    def results_path(self) -> Path:
        return self.root / "results.nc"

    def snapshot(self, entry: dict) -> FleetState:
        if not entry.get("snapshot"):
            raise ConfigError(f"{self.root}: decision {entry.get('seq')} has no snapshot")
        return load_state(self.root / entry["snapshot"])

    def scenario(self):
        """The scenario, as played (the file it came from when it is still there and the same, for its
        relative paths; else the text kept in the session)."""
        from layline import scenario as scn

        src = self.meta.get("scenario_path")
        if src and Path(src).is_file() and Path(src).read_text(encoding="utf-8") == self.scenario_text:
            return scn.load(src)
        if self.meta.get("scenario_path") is None and self.scenario_text == scn.default_text():
            return scn.default()
        try:
            data = tomllib.loads(self.scenario_text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{self.root / 'scenario.toml'}: not TOML ({exc})") from None
        return scn.scenario_from_dict(data, where=str(self.root / "scenario.toml"), text=self.scenario_text)


def _read_json(path: Path, what: str) -> dict:
    if not path.is_file():
        raise ConfigError(f"{path.parent}: no {path.name}: expected a session directory written by `layline play`")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: not readable JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise ConfigError(f"{path}: expected a JSON object ({what})")
    return doc


def read_decisions(path: Path) -> tuple[list[dict], dict, str | None]:
    """A decision log: (decisions, settings, boat); ConfigError naming what is wrong."""
    doc = _read_json(Path(path), "a decision log")
    if doc.get("format") != DECISIONS_FORMAT:
        raise ConfigError(f"{path}: format = {doc.get('format')!r}: expected {DECISIONS_FORMAT!r}")
    dec = doc.get("decisions")
    if not isinstance(dec, list) or not all(isinstance(d, dict) for d in dec):
        raise ConfigError(f"{path}: decisions: expected a list of objects")
    for i, d in enumerate(dec):
        if not isinstance(d.get("kind"), str) or "order" not in d:
            raise ConfigError(f"{path}: decisions[{i}]: expected a kind and an order")
        if not isinstance(d.get("step"), int) and not isinstance(d.get("t"), int | float):
            raise ConfigError(f"{path}: decisions[{i}]: expected a step (or a time t in seconds)")
    settings = doc.get("settings") if isinstance(doc.get("settings"), dict) else {}
    boat = doc.get("boat") if isinstance(doc.get("boat"), str) else None
    return dec, settings, boat


def open_session(root: str | Path) -> Session:
    """Read a session directory; ConfigError (one line) for a directory that is not one."""
    r = Path(root)
    if not r.is_dir():
        raise ConfigError(f"session = {str(r)!r}: no such directory")
    meta = _read_json(r / "session.json", "a session file")
    if meta.get("format") != SESSION_FORMAT:
        raise ConfigError(f"{r / 'session.json'}: format = {meta.get('format')!r}: expected {SESSION_FORMAT!r}")
    text_path = r / str(meta.get("scenario", "scenario.toml"))
    if not text_path.is_file():
        raise ConfigError(f"{r}: no {text_path.name}: the session's scenario is missing")
    decisions, settings, _ = read_decisions(r / "decisions.json")
    try:
        text = text_path.read_text(encoding="utf-8")
    except OSError as exc:
        raise LaylineError(f"cannot read {text_path}: {exc}") from None
    return Session(r, meta, text, decisions, settings or dict(meta.get("settings") or {}))
