"""Output files (layline.files): paths checked before any work; written through a temporary file and renamed, so a
failure leaves the target as it was and no reader (a browser reloading the replay, a sweep resuming) sees half a
file; the disk-full case on a real small filesystem (a size-limited tmpfs) for race, polar and sweep (issue 21)."""

import contextlib
import os
import shutil
import subprocess
import uuid
from pathlib import Path

import pytest

from layline.errors import LaylineError
from layline.files import OutputError, atomic, check_dir, check_file, write_text, write_with

DATA = Path(__file__).resolve().parent / "data"


def test_text_is_written_whole_with_its_line_ends_and_no_temporary_file_left(tmp_path):
    p = write_text(tmp_path / "sub" / "out.nmea", "$GPRMC,1*00\r\n$GPVHW,2*00\r\n", "the NMEA stream")
    assert p == tmp_path / "sub" / "out.nmea"
    assert p.read_bytes() == b"$GPRMC,1*00\r\n$GPVHW,2*00\r\n"  # CR LF kept, the folder made
    assert [f.name for f in p.parent.iterdir()] == ["out.nmea"]


def test_a_failing_writer_leaves_the_old_file_and_no_temporary(tmp_path):
    p = write_text(tmp_path / "race.html", "old page")

    def half(tmp):
        tmp.write_text("half a pa")
        raise ValueError("the writer failed")

    with pytest.raises(ValueError, match="the writer failed"):
        write_with(p, half, "the replay page")
    assert p.read_text() == "old page"
    assert [f.name for f in tmp_path.iterdir()] == ["race.html"]


def test_the_temporary_keeps_the_suffix_for_writers_that_need_it(tmp_path):
    seen = []
    write_with(tmp_path / "fig.png", lambda tmp: (seen.append(tmp.suffix), tmp.write_bytes(b"png")))
    assert seen == [".png"] and (tmp_path / "fig.png").read_bytes() == b"png"


def test_an_os_error_is_one_line_naming_what_and_where(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(LaylineError, match=r"^cannot write the X3D scene .*file/scene\.x3d: ") as info:
        write_text(blocker / "scene.x3d", "<X3D/>", "the X3D scene")
    assert "\n" not in str(info.value)



def test_an_output_file_path_that_cannot_be_written_is_refused(tmp_path):
    (tmp_path / "afile").write_text("x")
    cases = {
        tmp_path: "is a directory",
        tmp_path / "afile" / "sub.csv": "is a file: expected a directory there",
        tmp_path / "missing" / "p.csv": "does not exist",
        Path("/dev/null"): "not a regular file",
        Path("/dev/null/x"): "is a file: expected a directory there",
    }
    for path, why in cases.items():
        with pytest.raises(OutputError, match=why) as info:
            check_file(path, "--output")
        assert str(info.value).startswith("--output = "), info.value
    assert check_file(tmp_path / "new.csv") == tmp_path / "new.csv"
    assert not (tmp_path / "new.csv").exists()  # checking writes nothing (the probe is removed)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_an_unwritable_place_is_found_by_trying(tmp_path):
    with pytest.raises(OutputError, match="cannot write in"):
        check_file("/proc/layline-test.csv", "--output")  # /proc takes no new file, even for root
    with pytest.raises(OutputError, match="cannot write in"):
        check_dir("/proc/layline-test", "--output")


def test_an_output_directory_is_checked_with_the_files_it_will_hold(tmp_path):
    (tmp_path / "afile").write_text("x")
    with pytest.raises(OutputError, match="is a file: expected a directory"):
        check_dir(tmp_path / "afile", "--output")
    with pytest.raises(OutputError, match="is a file: expected a directory"):
        check_dir(tmp_path / "afile" / "sub", "--output")
    (tmp_path / "d" / "results.nc").mkdir(parents=True)
    with pytest.raises(OutputError, match="results.nc' is a directory"):
        check_dir(tmp_path / "d", "--output", files=("results.nc",))
    assert check_dir(tmp_path / "new" / "deeper", "--output") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("boom", [RuntimeError("writer failed"), KeyboardInterrupt()])
def test_a_failed_or_interrupted_write_leaves_the_earlier_file_and_no_temporary(tmp_path, boom):
    p = tmp_path / "out.csv"
    p.write_text("good\n")
    with pytest.raises(type(boom)), atomic(p) as tmp:
        tmp.write_text("half a fi")
        raise boom
    assert p.read_text() == "good\n"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["out.csv"]


def test_a_ctrl_c_inside_a_writer_lets_it_finish_then_stops_before_the_rename(tmp_path):
    """A writer holding a lock when Ctrl-C arrives must get to release it (xarray's NetCDF lock, left held by
    an interrupted write, made the sweep's next write wait for ever); the interrupt then stops the write
    before the rename, so the earlier file is kept."""
    import signal
    import threading

    p = tmp_path / "out.csv"
    p.write_text("good\n")
    lock = threading.Lock()
    done = []

    def writer(tmp):
        with lock:
            os.kill(os.getpid(), signal.SIGINT)  # delivered at the next bytecode: inside the lock
            tmp.write_text("whole\n")
            done.append(True)

    with pytest.raises(KeyboardInterrupt):
        write_with(p, writer, "the table")
    assert done and not lock.locked()
    assert p.read_text() == "good\n"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["out.csv"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    write_with(p, lambda tmp: tmp.write_text("new\n"))  # and the next write goes through
    assert p.read_text() == "new\n"


def test_a_written_file_has_the_usual_mode_and_the_whole_text(tmp_path):
    p = write_text(tmp_path / "sub" / "a.txt", "line\r\nend", "the text")
    assert p.read_bytes() == b"line\r\nend"
    mask = os.umask(0)
    os.umask(mask)
    assert (p.stat().st_mode & 0o777) == (0o666 & ~mask)


def test_an_os_error_while_writing_is_one_line_naming_what_was_kept(tmp_path):
    p = tmp_path / "r.nc"
    p.write_text("earlier")

    def fail(tmp):
        raise OSError(28, "No space left on device")

    with pytest.raises(OutputError) as info:
        write_with(p, fail, "the results file")
    assert str(info.value) == f"cannot write the results file {p}: no space left on the device; {p} unchanged"
    assert p.read_text() == "earlier"


# --- a full disk, for real ---------------------------------------------------------------------------


@contextlib.contextmanager
def small_filesystem(tmp_path: Path, size: str):
    """A size-limited tmpfs mounted at tmp_path/fs (root only; the test skips where it cannot mount)."""
    where = tmp_path / f"fs-{uuid.uuid4().hex[:6]}"
    where.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a size-limited tmpfs needs root and mount(8): the disk-full case is not run here")
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({r.stderr.strip()}): the disk-full case is not run")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], capture_output=True)


def fill(directory: Path) -> None:
    """Fill the filesystem of ``directory`` to the last byte."""
    fd = os.open(directory / "filler", os.O_WRONLY | os.O_CREAT)
    try:
        for block in (65536, 1):
            with contextlib.suppress(OSError):
                while os.write(fd, b"\0" * block):
                    pass
    finally:
        os.close(fd)


def cli(*args):
    from typer.testing import CliRunner

    from layline.cli import app

    res = CliRunner().invoke(app, [str(a) for a in args])
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exception
    return res.exit_code, res.stdout, res.stderr


def one_error_line(err: str, *needles: str) -> None:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    for n in needles:
        assert n in lines[0], lines[0]


def test_race_on_a_full_disk_keeps_the_earlier_results(tmp_path):
    from layline import results

    with small_filesystem(tmp_path, "3m") as fs:
        out = fs / "out"
        code, _, err = cli("race", DATA / "small_race.toml", "-o", out)
        assert code == 0, err
        good = (out / "results.nc").read_bytes()
        fill(fs)
        code, _, err = cli("race", DATA / "small_race.toml", "-o", out)
        assert code == 2
        one_error_line(err, "cannot write the results file", f"{out / 'results.nc'} unchanged")
        assert (out / "results.nc").read_bytes() == good
        assert results.load(out / "results.nc")["x"].size > 0  # still a readable results file
        assert sorted(p.name for p in out.iterdir()) == ["results.nc"]  # no temporary file left


def test_polar_on_a_full_disk_keeps_the_earlier_file(tmp_path):
    with small_filesystem(tmp_path, "64k") as fs:
        p = fs / "yd41.csv"
        code, _, err = cli("polar", "yd41", "--tws", "8,12", "--twa", "60,120", "-o", p)
        assert code == 0, err
        good = p.read_bytes()
        fill(fs)
        code, _, err = cli("polar", "yd41", "--tws", "8,12,16", "--twa", "60,90,120", "-o", p)
        assert code == 2
        one_error_line(err, f"{p} unchanged")
        assert p.read_bytes() == good
        assert sorted(x.name for x in fs.iterdir()) == ["filler", "yd41.csv"]


def test_sweep_on_a_full_disk_keeps_the_earlier_results(tmp_path):
    """The sweep's chunks are all there (resume runs no worker); rewriting results.nc on a full disk fails
    in one line and leaves the earlier results.nc and the chunks as they were."""
    import xarray as xr

    from layline import experiment as ex
    from layline.experiment.sweep import _chunk_path, _write_chunk

    exp = ex.load_experiment(DATA / "exp_tiny.toml")
    parts = ex.sail(exp, range(ex.n_runs(exp)))[0]  # in this process: the summaries of every run
    with small_filesystem(tmp_path, "2m") as fs:
        d = fs / "sweep"
        digest = ex.experiment_hash(exp)
        size = exp.chunk_runs
        (d / "chunks").mkdir(parents=True)
        for i, a in enumerate(range(0, ex.n_runs(exp), size)):
            sel = {k: v[a:a + size] for k, v in parts.items()}
            _write_chunk(_chunk_path(d, i), sel, digest, i)
        code, _, err = cli("sweep", DATA / "exp_tiny.toml", "-o", d, "--resume")
        assert code == 0, err
        good = (d / "results.nc").read_bytes()
        chunks = {p.name: p.read_bytes() for p in (d / "chunks").iterdir()}
        fill(fs)
        code, _, err = cli("sweep", DATA / "exp_tiny.toml", "-o", d, "--resume")
        assert code == 2
        one_error_line(err, "cannot write")
        assert (d / "results.nc").read_bytes() == good
        assert xr.load_dataset(d / "results.nc")["run_payoff"].size > 0
        assert {p.name: p.read_bytes() for p in (d / "chunks").iterdir()} == chunks
        assert not [p for p in d.rglob("*.tmp*")]
