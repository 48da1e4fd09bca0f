"""Shared lexing of Acclaim files: bytes -> numbered token lines.

``#`` starts a comment; commas and parentheses are whitespace; LF or CRLF line ends;
UTF-8 with a Latin-1 fallback.
"""

from __future__ import annotations

import errno
import math
import os
import stat
from contextlib import contextmanager
from pathlib import Path

#: the largest file the readers take (512 MiB; the biggest real AMC files are ~50 MB)
MAX_FILE_BYTES = 512 * 1024 * 1024

_SEPARATORS = str.maketrans({",": " ", "(": " ", ")": " "})


def read_bytes(path: str | Path, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes: the one reader of every file
    the package reads (skeletons, motions, BVH, constraints, effector sets, settings). A
    FIFO, a device, a folder or a larger file raises OSError saying so, at once, without
    blocking or reading it (FileNotFoundError for a missing file)."""
    with _opened(path, limit) as (fd, _):
        return b"".join(_chunks(fd, [], limit))


def read_padded(path: str | Path, pad: int, limit: int = MAX_FILE_BYTES) -> bytearray:
    """:func:`read_bytes` with ``pad`` spaces before and after the file's bytes, read in
    place (a reader that looks a few bytes around each token then needs no copy)."""
    with _opened(path, limit) as (fd, size):
        buf = bytearray(size + 2 * pad)
        buf[:pad] = buf[size + pad :] = b" " * pad
        with memoryview(buf) as view:
            total = 0
            while total < size and (got := os.readv(fd, [view[pad + total : pad + size]])):
                total += got
            if total == size and not (more := os.read(fd, 1)):
                return buf
            head = [bytes(view[pad : pad + total])] + ([more] if total == size else [])
        data = b"".join(_chunks(fd, head, limit))  # the file changed while read
        return bytearray(b" " * pad + data + b" " * pad)


@contextmanager
def _opened(path: str | Path, limit: int):
    """(file descriptor, size) of a regular file of at most ``limit`` bytes, opened for
    reading without blocking; closed afterwards."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except IsADirectoryError:
        raise OSError(errno.EISDIR, "is a folder, not a file") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise OSError(errno.EISDIR, "is a folder, not a file")
        if not stat.S_ISREG(st.st_mode):
            raise OSError(errno.EINVAL, "not a regular file (a FIFO, socket or device)")
        if st.st_size > limit:
            raise OSError(errno.EFBIG, f"larger than {size_text(limit)}, the limit for it")
        yield fd, st.st_size
    finally:
        os.close(fd)


def _chunks(fd: int, chunks: list[bytes], limit: int) -> list[bytes]:
    """``chunks`` and the rest of the file, refusing more than ``limit`` bytes in all (a
    file that grew while read)."""
    total = sum(map(len, chunks))
    while chunk := os.read(fd, min(1 << 22, limit + 1)):
        total += len(chunk)
        if total > limit:
            raise OSError(errno.EFBIG, f"larger than {size_text(limit)}, the limit for it")
        chunks.append(chunk)
    if total > limit:
        raise OSError(errno.EFBIG, f"larger than {size_text(limit)}, the limit for it")
    return chunks


def size_text(n: int) -> str:
    """``n`` bytes as ``512 MiB`` or ``64 kB`` (for messages)."""
    return f"{n >> 20} MiB" if n >= 1 << 20 else f"{n >> 10} kB"


def read_text(path: str | Path) -> str:
    """The file's text: UTF-8, or Latin-1 where it is not valid UTF-8. Raises OSError for
    what is not a regular file of at most :data:`MAX_FILE_BYTES` (see :func:`read_bytes`)."""
    return decode_text(read_bytes(path))


def decode_text(data: bytes) -> str:
    """The text of a file's bytes: UTF-8 (a byte-order mark dropped), or Latin-1 where it
    is not valid UTF-8."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def token_lines(text: str) -> list[tuple[int, list[str]]]:
    """(1-based line number, tokens) for each non-blank line, comments removed."""
    out = []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0]
        toks = line.translate(_SEPARATORS).split()
        if toks:
            out.append((n, toks))
    return out


def parse_float(token: str) -> float | None:
    """A finite or infinite float from a token (``inf``, ``-inf`` allowed), None if it is
    not a number or is NaN."""
    try:
        v = float(token)
    except ValueError:
        return None
    if math.isnan(v):
        return None
    return v


def finite_float(token: str) -> float | None:
    """The finite float of an ASCII decimal token, None for anything else (``float`` also
    takes ``1_000``, other scripts' digits, ``inf`` and ``nan``: refused here)."""
    if not token.isascii() or "_" in token:
        return None
    try:
        v = float(token)
    except ValueError:
        return None
    return v if math.isfinite(v) else None
