"""Atomic file writes: a failed or killed save never destroys the old file and leaves
nothing behind.

The text goes to an unnamed temporary file in the destination's folder (Linux
``O_TMPFILE``), which is given a name only once it is complete and then renamed over the
destination; a process killed while writing leaves no file at all. Where the OS or the
file system has no unnamed files, the temporary is a named ``.NAME.PID.XXXXXXXX.tmp``,
and the next save of the same file removes the ones whose process is gone.

Permissions: a new file gets ``0o666`` less the umask, as any other program's write; a
replaced file keeps its mode.
"""

from __future__ import annotations

import errno
import os
import secrets
import stat
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

from ..errors import IkViewerError

_O_TMPFILE = getattr(os, "O_TMPFILE", 0)


def write_atomic(
    path: str | Path, text: str | bytes | Iterable[str | bytes], *, unnamed: bool = True
) -> None:
    """Write ``text`` (a string or bytes, or an iterable of such chunks; strings as UTF-8)
    to ``path`` atomically. ``unnamed=False`` skips the unnamed temporary file (used where it is not
    wanted, and by the tests of the fallback). Raises IkViewerError naming the file."""
    chunks = [text] if isinstance(text, str | bytes) else text
    with open_atomic(path, unnamed=unnamed) as f:
        for chunk in chunks:
            f.write(chunk.encode("utf-8") if isinstance(chunk, str) else chunk)


@contextmanager
def open_atomic(path: str | Path, *, unnamed: bool = True) -> Iterator[BinaryIO]:
    """A binary file (seekable) whose content replaces ``path`` atomically when the
    ``with`` block ends without an exception; on an exception, or if the process is
    killed, ``path`` is left as it was and nothing is left behind, but for one case: a
    kill that lands between the two system calls that name the finished file and rename
    it leaves that hidden ``.NAME.PID.*.tmp`` name, which the next save of ``path``
    removes. Raises IkViewerError naming the file (for writers that need a file object,
    e.g. a video muxer)."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        mode = _existing_mode(path)
        _remove_stale_temporaries(folder, path.name)
        fd, tmp = _open_temporary(folder, path.name, unnamed)
    except OSError as exc:
        raise IkViewerError(f"{path}: cannot write: {exc.strerror or exc}") from None
    try:
        try:
            if mode is not None:
                os.fchmod(fd, mode)
            with os.fdopen(fd, "w+b", closefd=False) as f:
                yield f
            os.fsync(fd)
            if tmp is None:  # unnamed: give it a temporary name, then rename at once
                tmp = _link_unnamed(fd, folder, path.name)
            os.replace(tmp, path)
            tmp = None
        finally:
            os.close(fd)
        _sync_folder(folder)
    except OSError as exc:
        raise IkViewerError(f"{path}: cannot write: {exc.strerror or exc}") from None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def _existing_mode(path: Path) -> int | None:
    """The permission bits of the file ``path`` replaces, or None for a new file."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return None
    if stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(errno.EISDIR, "is a folder", str(path))
    return stat.S_IMODE(st.st_mode)


def _temporary_name(folder: Path, name: str) -> str:
    return str(folder / f".{name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")


def _open_temporary(folder: Path, name: str, unnamed: bool) -> tuple[int, str | None]:
    """(fd, None) for an unnamed file, or (fd, its name); mode 0o666 less the umask."""
    if unnamed and _O_TMPFILE:
        try:
            return os.open(folder, _O_TMPFILE | os.O_RDWR, 0o666), None
        except OSError as exc:
            if exc.errno not in (errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL, errno.ENOENT):
                raise
            if exc.errno == errno.ENOENT and not folder.is_dir():
                raise
    tmp = _temporary_name(folder, name)
    return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), tmp


def _link_unnamed(fd: int, folder: Path, name: str) -> str:
    """Name the unnamed file ``fd`` (linkat of /proc/self/fd/FD, the last system call
    before the rename); where that is refused, copy it to a named temporary instead."""
    tmp = _temporary_name(folder, name)
    try:
        os.link(f"/proc/self/fd/{fd}", tmp, follow_symlinks=True)
        return tmp
    except OSError:
        pass
    out = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    try:
        os.fchmod(out, stat.S_IMODE(os.fstat(fd).st_mode))
        offset = 0
        while data := os.pread(fd, 1 << 20, offset):
            _write_all(out, data)
            offset += len(data)
        os.fsync(out)
    except BaseException:
        os.close(out)
        os.unlink(tmp)
        raise
    os.close(out)
    return tmp


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def _sync_folder(folder: Path) -> None:
    try:
        dfd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(dfd)
    except OSError:
        pass
    finally:
        os.close(dfd)


def _remove_stale_temporaries(folder: Path, name: str) -> None:
    """Remove ``.NAME.PID.*.tmp`` files left by saves of ``name`` whose process is gone."""
    prefix = f".{name}."
    try:
        entries = os.listdir(folder)
    except OSError:
        return
    for entry in entries:
        if not (entry.startswith(prefix) and entry.endswith(".tmp")):
            continue
        pid = entry[len(prefix) :].split(".", 1)[0]
        if pid.isdigit() and not _alive(int(pid)):
            try:
                os.unlink(folder / entry)
            except OSError:
                pass


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True  # another thread's save in progress (this process's own leftovers
        # cannot exist: a save that fails removes its temporary)
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True
