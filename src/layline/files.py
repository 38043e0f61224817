"""Output files: paths checked before any work starts; each file written to a temporary file beside it and renamed.

Layer 0. ``check_file`` and ``check_dir`` refuse, with one line, an output path that cannot be
written: a directory where a file is wanted, a file where a directory is, a device or other special
file, a missing or unwritable parent (probed by creating and removing a temporary file there).
``atomic`` yields a temporary path in the target's own folder (the target's suffix kept, so writers
that pick the format by suffix work) and renames it over the target only when the writer returned:
a failed, interrupted or disk-full write leaves the earlier file as it was and no temporary file
behind, and becomes an ``OutputError`` naming what was written, where, why and what was kept.
``write_with`` hands the temporary path to a writer that needs a file name (NetCDF, matplotlib);
``write_text`` writes a text. A Ctrl-C during a writer takes effect when the writer returns, before the
rename (``sigint_deferred``): a library writer stopped halfway can leave its own locks held (xarray's
NetCDF lock did, and the next write waited for it for ever).
"""

from __future__ import annotations

import contextlib
import errno
import os
import signal
import stat
import tempfile
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

from layline.errors import LaylineError, short_repr


class OutputError(LaylineError):
    """An output that cannot be written (the message says what is left as it was)."""


def _probe(directory: Path, field: str, shown: Path) -> None:
    """Create and remove a temporary file in ``directory``: the one reliable test that we may write there."""
    try:
        fd, name = tempfile.mkstemp(prefix=".layline-probe-", dir=directory)
    except OSError as exc:
        raise OutputError(f"{field} = {short_repr(str(shown))}: cannot write in {str(directory)!r} "
                          f"({exc.strerror or exc}): expected a writable place") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(name)


def _existing_ancestor(p: Path, field: str, shown: Path) -> Path:
    """The nearest existing ancestor of ``p``; OutputError if a file stands where a directory must be."""
    for a in [p, *p.parents]:
        try:
            st = a.stat()
        except FileNotFoundError:
            continue
        except NotADirectoryError:
            continue  # a path under a file: the file is found further up
        except OSError as exc:
            raise OutputError(f"{field} = {short_repr(str(shown))}: cannot use {str(a)!r} ({exc.strerror or exc})") \
                from None
        if not stat.S_ISDIR(st.st_mode):
            raise OutputError(f"{field} = {short_repr(str(shown))}: {str(a)!r} is a file: expected a directory there")
        return a
    return Path(".")


def check_file(path: str | Path, field: str = "--output", *, parents: bool = False) -> Path:
    """An output file path that can be written: not a directory, not a device, in a directory that exists
    (or, with ``parents``, can be created) and takes a new file. Returns the path."""
    p = Path(path)
    shown = p
    try:
        st = p.stat()
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except OSError as exc:
        raise OutputError(f"{field} = {short_repr(str(p))}: cannot use it ({exc.strerror or exc})") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise OutputError(f"{field} = {short_repr(str(p))}: is a directory: expected a file name")
        if not stat.S_ISREG(st.st_mode):
            raise OutputError(f"{field} = {short_repr(str(p))}: is not a regular file: expected a file name")
    parent = p.parent if str(p.parent) else Path(".")
    if parents:
        _probe(_existing_ancestor(parent, field, shown), field, shown)
        return p
    try:
        pst = parent.stat()
    except (FileNotFoundError, NotADirectoryError):
        _existing_ancestor(parent, field, shown)  # a file in the way says so
        raise OutputError(f"{field} = {short_repr(str(p))}: the directory {str(parent)!r} does not exist: "
                          "expected an existing directory") from None
    if not stat.S_ISDIR(pst.st_mode):
        raise OutputError(f"{field} = {short_repr(str(p))}: {str(parent)!r} is a file: expected a directory there")
    _probe(parent, field, shown)
    return p


def check_dir(path: str | Path, field: str = "--output", files: tuple[str, ...] = (),
              dirs: tuple[str, ...] = ()) -> Path:
    """An output directory that exists or can be created, and takes new files; each of ``files`` inside it
    (``results.nc``) must not be a directory or a special file, each of ``dirs`` (``chunks``) not a file.
    Returns the path (not created)."""
    p = Path(path)
    _probe(_existing_ancestor(p, field, p), field, p)
    for name in dirs:
        if (p / name).exists() and not (p / name).is_dir():
            raise OutputError(f"{field} = {short_repr(str(p))}: {str(p / name)!r} is a file: expected a directory")
    for name in files:
        f = p / name
        try:
            st = f.stat()
        except (FileNotFoundError, NotADirectoryError):
            continue
        if stat.S_ISDIR(st.st_mode):
            raise OutputError(f"{field} = {short_repr(str(p))}: {str(f)!r} is a directory: expected a file there")
        if not stat.S_ISREG(st.st_mode):
            raise OutputError(f"{field} = {short_repr(str(p))}: {str(f)!r} is not a regular file")
    return p


def _kept(p: Path, existed: bool) -> str:
    return f"{p} unchanged" if existed else "nothing written"


@contextlib.contextmanager
def atomic(path: str | Path, what: str = "the file") -> Iterator[Path]:
    """``with atomic(p) as tmp: write(tmp)``: the file appears at ``p`` complete, or not at all.

    The parent folders are created. Any exception, Ctrl-C included, removes the temporary file; an
    ``OSError`` (a full disk, a vanished folder) and the ``RuntimeError`` the NetCDF library raises
    for one become an ``OutputError``: ``cannot write the polar file P: No space left on device; P
    unchanged``."""
    p = Path(path)
    existed = p.exists()
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{p.stem}.", suffix=f".tmp{p.suffix}", dir=p.parent)
    except OSError as exc:
        raise OutputError(f"cannot write {what} {p}: {exc.strerror or exc}; {_kept(p, existed)}") from None
    os.close(fd)
    tmp = Path(name)
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(tmp, 0o666 & ~mask)  # mkstemp makes it 0600; a new file gets the usual mode
    try:
        yield tmp
        os.replace(tmp, p)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        hdf = isinstance(exc, RuntimeError) and "HDF" in str(exc)
        if isinstance(exc, OSError) or hdf:
            code = getattr(exc, "errno", None)
            why = os.strerror(code) if code else str(exc)
            if hdf:
                why += " (is the disk full?)"
            elif code == errno.ENOSPC:
                why = "no space left on the device"
            raise OutputError(f"cannot write {what} {p}: {why}; {_kept(p, existed)}") from None
        raise


@contextlib.contextmanager
def sigint_deferred() -> Iterator[None]:
    """Hold a Ctrl-C (SIGINT) that arrives inside the block and raise it as ``KeyboardInterrupt`` at its end.

    Only in the main thread and only over Python's own SIGINT handler (a handler the caller installed is left
    alone). For short critical sections: a writer's locks and files are released before the interrupt."""
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield
        return
    got = []
    signal.signal(signal.SIGINT, lambda signum, frame: got.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if got:
        raise KeyboardInterrupt


def write_with(path: str | Path, write: Callable[[Path], object], what: str = "the file") -> Path:
    """Call ``write(tmp)`` on a temporary path in the target's folder, then rename it to ``path``
    (``atomic``); returns ``path``. A Ctrl-C during ``write`` stops it when it returns: the temporary file is
    removed and the earlier file kept."""
    p = Path(path)
    with atomic(p, what) as tmp, sigint_deferred():
        write(tmp)
    return p


def write_text(path: str | Path, text: str, what: str = "the file") -> Path:
    """Write ``text`` (UTF-8, line ends as given) to ``path`` through a temporary file; returns the path."""

    def put(tmp: Path) -> None:
        with tmp.open("w", encoding="utf-8", newline="") as fh:
            fh.write(text)

    return write_with(path, put, what)
