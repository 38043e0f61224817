"""Ctrl-C: ``layline race`` and ``layline sweep`` stop within 2 s of a SIGINT, exit with code 130 and say in one
line what was kept; an earlier result stays, the chunks written stay and load, no temporary file is left
(issue 21). Each command runs as a real process on a pseudo-terminal (so its progress bar shows, which is how
the test knows it is sailing) and gets SIGINT from the test."""

import copy
import os
import pty
import re
import select
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest
import tomli_w

DATA = Path(__file__).resolve().parent / "data"
STOP_S = 2.0  # the promise: stopped within 2 s
ANSI = re.compile(rb"\x1b\[[0-9;?]*[A-Za-z]|\r")


def _read(fd: int, buf: bytearray, wait: float) -> bool:
    r, _, _ = select.select([fd], [], [], wait)
    if not r:
        return True
    try:
        chunk = os.read(fd, 65536)
    except OSError:  # EIO: the other end closed
        return False
    buf.extend(chunk)
    return bool(chunk)


def interrupt(args, cwd: Path, ready, ready_timeout: float = 600.0):
    """Run ``python -m layline ARGS`` on a pty, send SIGINT once ``ready()`` holds (given the output so far),
    and return (exit code, seconds from SIGINT to exit, the output without escape codes)."""
    master, slave = pty.openpty()
    env = dict(os.environ, COLUMNS="120", TERM="xterm")
    p = subprocess.Popen([sys.executable, "-m", "layline", *[str(a) for a in args]], stdin=subprocess.DEVNULL,
                         stdout=slave, stderr=slave, cwd=cwd, env=env, start_new_session=True)
    os.close(slave)
    buf = bytearray()
    try:
        deadline = time.monotonic() + ready_timeout
        while not ready(ANSI.sub(b"", bytes(buf)).decode(errors="replace")):
            assert p.poll() is None, f"ended before it was interrupted: {ANSI.sub(b'', bytes(buf))[-2000:]!r}"
            assert time.monotonic() < deadline, "never got ready to be interrupted"
            _read(master, buf, 0.2)
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)
        while p.poll() is None and time.monotonic() - t0 < 60.0:
            _read(master, buf, 0.05)
        elapsed = time.monotonic() - t0
        t1 = time.monotonic()  # the rest of the output, until the terminal closes (bounded: a process that
        while time.monotonic() - t1 < 10.0 and _read(master, buf, 0.2):  # did not stop fails below, not here)
            pass
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
        os.close(master)
    return p.returncode, elapsed, ANSI.sub(b"", bytes(buf)).decode(errors="replace")


def _last_line(text: str) -> str:
    return [ln for ln in text.splitlines() if ln.strip()][-1].strip()


@pytest.mark.slow
@pytest.mark.timeout(900)  # a cold compile cache compiles before the race or sweep gets going
def test_ctrl_c_stops_a_race_within_2_s_and_keeps_the_earlier_results(tmp_path):
    sc = tomllib.loads((DATA / "small_race.toml").read_text())
    sc["simulation"]["duration_s"] = 8 * 3600.0
    sc["course"]["laps"] = 100
    sc["boats"] = [copy.deepcopy(sc["boats"][i % 2]) | {"name": f"B{i}"} for i in range(8)]
    (tmp_path / "long.toml").write_text(tomli_w.dumps(sc))
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.nc").write_bytes(b"an earlier result")
    code, elapsed, text = interrupt(["race", "long.toml", "-o", "out"], tmp_path, lambda t: "sailing small-race" in t)
    print(f"stopped {elapsed:.2f} s after SIGINT")
    assert code == 130, text[-1500:]
    assert elapsed < STOP_S, f"took {elapsed:.2f} s to stop"
    assert _last_line(text) == "interrupted; out/results.nc unchanged", text[-800:]
    assert "Traceback" not in text
    assert (out / "results.nc").read_bytes() == b"an earlier result"
    assert sorted(p.name for p in out.iterdir()) == ["results.nc"]


@pytest.mark.slow
@pytest.mark.timeout(900)  # a cold compile cache compiles before the race or sweep gets going
def test_ctrl_c_stops_a_sweep_within_2_s_and_keeps_the_chunks_written(tmp_path):
    import xarray as xr

    exp = tomllib.loads((DATA / "exp_tiny.toml").read_text())
    exp["outcomes"][0]["monte_carlo"]["replicates"] = 40  # 80 runs in 40 chunks: seconds each
    exp["base"]["simulation"]["duration_s"] = 300.0
    exp["payoff"]["t_end_s"] = 300.0
    (tmp_path / "e.toml").write_text(tomli_w.dumps(exp))
    chunks = tmp_path / "s" / "chunks"

    def a_chunk_is_written(_):
        return chunks.is_dir() and any(chunks.glob("chunk-*.nc"))

    code, elapsed, text = interrupt(["sweep", "e.toml", "-o", "s", "--workers", "1"], tmp_path, a_chunk_is_written)
    print(f"stopped {elapsed:.2f} s after SIGINT")
    assert code == 130, text[-1500:]
    assert elapsed < STOP_S, f"took {elapsed:.2f} s to stop"
    last = _last_line(text)
    m = re.fullmatch(r"interrupted; (\d+) of 40 chunks kept in s, resume with --resume", last)
    assert m, text[-1500:]
    assert "Traceback" not in text and "IOLoop is closed" not in text, text[-3000:]
    kept = sorted(chunks.glob("chunk-*.nc"))
    assert len(kept) >= int(m.group(1)) >= 1
    for p in kept:  # every chunk on disk is whole
        assert xr.load_dataset(p)["run"].size == 2
    assert not list((tmp_path / "s").rglob("*.tmp*"))
