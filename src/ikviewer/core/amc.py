"""Reading and writing Acclaim AMC motion files (conventions: ``docs/conventions.md``)."""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import AmcError, InputError
from . import _aot
from .amc_bulk import PAD, header_lines, pose_columns, read_frames
from .defaults import DEFAULT_FRAME_RATE
from .files import write_atomic
from .floattext import fallback_texts, texts
from .lexer import decode_text, parse_float, read_padded
from .skeleton import Motion, Skeleton

#: once a process has read this many characters of AMC (this file included), regular
#: files go to the compiled scanner: loading numba and the cached kernel costs ~0.3-0.5 s,
#: the bulk numpy reader (``amc_bulk``) 2-7 ms per MB more than the scanner (01_01, 2.2
#: MB: 23-36 against 20-22 ms), so files are read without numba until a process has read
#: ~200 MB. Once numba is imported (the
#: process runs kernels: the viewer, ``batch``) the scanner is used at once: only its
#: cached code is left to load (~10 ms).
SCANNER_MIN_CHARS = 200_000_000
_careful_chars = 0

#: a frame-number line: ASCII digits only (``int()`` would also take "²" or "١")
_FRAME_NUMBER = re.compile(r"[+-]?[0-9]+")
_MAX_FRAME = 10**18 - 1


def parse_amc(
    text: str,
    skeleton: Skeleton,
    path: str | Path | None = None,
    frame_rate: float = DEFAULT_FRAME_RATE,
    progress: Callable[[float], None] | None = None,
    *,
    fast: bool | None = None,
) -> Motion:
    """Parse AMC text for ``skeleton``. ``path`` only names the source in messages;
    ``progress`` (optional) is called with the fraction of lines read so far.

    ``fast``: whether the compiled scanner may read a regular file (True), never (False),
    or, by default, once numba is imported or the process has read ``SCANNER_MIN_CHARS``
    of AMC text: a one-shot read of a usual file is quicker without loading it. The result
    (frames or error) is the same either way."""
    return _parse(text, None, skeleton, path, frame_rate, progress, fast)


def _parse(text, padded, skeleton, path, frame_rate, progress, fast) -> Motion:
    """:func:`parse_amc` of ``text``, or (``text`` None) of the ASCII file between
    :data:`~.amc_bulk.PAD` s in ``padded`` (the bulk reader reads it as it is)."""
    where = str(path) if path is not None else None

    def error(line: int, msg: str) -> AmcError:
        return AmcError(msg, where, line)

    def warn(line: int, msg: str) -> None:
        warnings.append(f"{where or '<input>'}:{line}: {msg}")

    warnings: list[str] = []
    fast = _use_scanner(fast, len(text) if text is not None else len(padded) - 2 * len(PAD))
    bulk = None if fast else _read_bulk(text, padded, skeleton, warn)
    if bulk is not None:
        header, angle_unit, values, nums = bulk
    else:
        if text is None:
            text = padded[len(PAD) : len(padded) - len(PAD)].decode("ascii")
        header, angle_unit, values, nums = _read_lines(text, skeleton, fast, error, warn, progress)
    if angle_unit == "deg":  # (x * 1.0 is x: the other columns keep their values)
        values *= np.where(skeleton.rotation_mask, math.pi / 180.0, 1.0)
    if values.shape[0] > 1 and not np.all(np.diff(nums) == 1):
        warnings.append(f"{where or '<input>'}: frame numbers are not consecutive")
    if progress is not None:
        progress(1.0)
    return Motion(
        skeleton=skeleton,
        values=values,
        frame_numbers=nums,
        frame_rate=frame_rate,
        angle_unit=angle_unit,
        header=header,
        warnings=warnings,
        path=where,
    )


def _read_bulk(text: str | None, padded: bytearray | None, skeleton: Skeleton, warn):
    """(header lines, angle unit, values (F, D) in file units, frame numbers) of a usual
    file read in bulk (:mod:`.amc_bulk`), or None. ``padded``: the file's bytes (ASCII)
    between :data:`~.amc_bulk.PAD` s, read from there; else ``text``'s."""
    if padded is not None:
        head = header_lines(_ascii_head(padded))
        if head is None:
            return None
        lines, start = head
        start += len(PAD)
    else:
        head = header_lines(text)
        if head is None:
            return None
        lines, start = head
        try:
            padded = "".join((PAD.decode(), text[start:], PAD.decode())).encode("ascii")
        except UnicodeEncodeError:
            return None
        start = len(PAD)
    frames = read_frames(padded, start, skeleton)
    if frames is None:
        return None
    _, header, angle_unit = _read_header(lines, skeleton.angle_unit, warn)
    return header, angle_unit, *frames


def _ascii_head(padded: bytearray, size: int = 1 << 16) -> str:
    """The text of the first ``size`` bytes of an ASCII file between pads (all of it when
    the first frame line may not be in them)."""
    text = padded[len(PAD) : len(PAD) + size].decode("ascii")
    if len(padded) - 2 * len(PAD) > size and header_lines(text) is None:
        return padded[len(PAD) : len(padded) - len(PAD)].decode("ascii")
    return text


def _read_lines(text: str, skeleton: Skeleton, fast: bool, error, warn, progress):
    """(header lines, angle unit, values (F, D) in file units, frame numbers) read line
    by line: the compiled scanner when ``fast`` and the file is regular, else the careful
    reader."""
    lines = text.splitlines()
    i, header, angle_unit = _read_header(lines, skeleton.angle_unit, warn)
    if i >= len(lines):
        if not any(line.strip() for line in lines):
            raise error(1, "empty file: expected an AMC header and frames")
        raise error(len(lines), "expected a frame number after the header, found end of file")
    layout = _regular_layout(text, lines, i, skeleton) if fast else None
    regular = _parse_regular(layout, skeleton) if layout is not None else None
    if regular is not None:
        return header, angle_unit, *regular
    return header, angle_unit, *_parse_careful(lines, i, skeleton, error, warn, progress)


def _use_scanner(fast: bool | None, n_chars: int) -> bool:
    """Whether parse_amc may use the compiled scanner (see its ``fast``) for a text of
    ``n_chars`` characters; counts the characters read without it."""
    global _careful_chars
    if fast is None:
        fast = "numba" in sys.modules or _careful_chars + n_chars >= SCANNER_MIN_CHARS
    if not fast:
        _careful_chars += n_chars
    return fast


def _read_header(lines: list[str], angle_unit: str, warn) -> tuple[int, list[str], str]:
    """Comment and ':' keyword lines, in any number: (index of the first other line, the
    header lines kept, the angle unit they set)."""
    header: list[str] = []
    i = 0
    while i < len(lines):
        s = lines[i].strip()
        if s.startswith(":"):
            key = s.split()[0].upper()
            if key == ":DEGREES":
                angle_unit = "deg"
            elif key == ":RADIANS":
                angle_unit = "rad"
            elif key != ":FULLY-SPECIFIED":
                warn(i + 1, f"unknown header keyword {s.split()[0]!r} ignored")
        elif s and not s.startswith("#"):
            break
        if s:
            header.append(s)
        i += 1
    return i, header, angle_unit


def _parse_careful(lines: list[str], i: int, skeleton: Skeleton, error, warn, progress):
    """The line-by-line reader: any layout the format allows, and a precise message for
    every error. Returns (values (F, D) in file units, frame numbers (F,))."""
    starts = [int(s) for s in skeleton.dof_start]
    exact = {n: k for k, n in enumerate(skeleton.names)}
    n_dofs = skeleton.n_dofs
    stamp = [-1] * skeleton.n_bones
    tokens: list[str] = []
    dest: list[int] = []
    ncount: list[int] = []
    entry_line: list[int] = []
    frame_numbers: list[int] = []
    frame_lines: list[int] = []
    in_frame = 0
    cur = -1
    total = len(lines)
    step = max(total // 50, 1)

    def close_frame(end_of_file: bool) -> None:
        if cur >= 0:
            frame = (frame_numbers[-1], frame_lines[-1], cur, in_frame)
            _check_frame(skeleton, stamp, frame, end_of_file, error)

    for ln in range(i, total):
        line = lines[ln]
        toks = (line.split("#", 1)[0] if "#" in line else line).split()
        if not toks:
            continue
        t0 = toks[0]
        if len(toks) == 1 and _FRAME_NUMBER.fullmatch(t0):
            number = _frame_number(t0, ln + 1, error)
            close_frame(False)
            cur += 1
            in_frame = 0
            frame_numbers.append(number)
            frame_lines.append(ln + 1)
            if progress is not None and ln % step == 0:
                progress(ln / total)
            continue
        b = exact.get(t0)
        if b is None and (b := _bone_by_name(skeleton, toks, ln + 1, error, warn)) is None:
            continue  # a keyword line
        if cur < 0:
            raise error(ln + 1, f"expected a frame number before bone data, found {t0!r}")
        n = len(toks) - 1
        _check_entry(skeleton, b, n, stamp[b] == cur, frame_numbers, ln + 1, error)
        stamp[b] = cur
        if n:
            in_frame += 1
            tokens.extend(toks[1:])
            dest.append(cur * n_dofs + starts[b])
            ncount.append(n)
            entry_line.append(ln + 1)
    if cur < 0:
        raise error(total, "expected at least one frame, found none")
    close_frame(True)

    values = _place_values(tokens, dest, ncount, entry_line, (cur + 1, n_dofs), error)
    return values, np.asarray(frame_numbers, dtype=np.int64)


def _check_frame(skeleton: Skeleton, stamp: list[int], frame, end_of_file: bool, error) -> None:
    """A frame that ended: every bone with dofs had its line. ``frame`` = (its number, its
    line, its index, how many bone lines with values it had); ``stamp[b]``: the index of
    the last frame bone b had a line in."""
    number, line, index, found = frame
    counts = skeleton.dof_count
    expected = int(np.count_nonzero(counts))
    if found == expected:
        return
    missing = [n for b, n in enumerate(skeleton.names) if counts[b] and stamp[b] != index]
    more = " (truncated file?)" if end_of_file else ""
    raise error(
        line,
        f"frame {number}: expected values for {expected} bones, found {found}; missing "
        f"{', '.join(missing[:6])}" + ("..." if len(missing) > 6 else "") + more,
    )


def _frame_number(t0: str, line: int, error) -> int:
    """The frame number a line of one integer token ``t0`` gives, range-checked."""
    number = int(t0) if len(t0) <= 20 else None  # int() refuses 4,300+ digits
    if number is None or abs(number) > _MAX_FRAME:
        shown = t0 if len(t0) <= 24 else t0[:20] + "..."
        raise error(line, f"frame number {shown} out of range (at most 18 digits)")
    return number


def _bone_by_name(skeleton: Skeleton, toks: list[str], line: int, error, warn) -> int | None:
    """The bone a data line names when its exact name is not a bone's: the name in any
    case, or None for a keyword line (warned of and skipped); anything else is an error."""
    t0 = toks[0]
    b = skeleton._index.get(t0.lower())
    if b is not None:
        return b
    if t0.startswith(":"):
        warn(line, f"keyword {t0!r} after the header ignored")
        return None
    if len(toks) == 1 and (parse_float(t0) is not None or t0.lstrip("+-").isdigit()):
        raise error(line, f"expected an integer frame number, found {t0[:40]!r}")
    where = " " + skeleton.path if skeleton.path else ""
    raise error(line, f"unknown bone {t0!r} (not in the skeleton{where})")


def _check_entry(skeleton: Skeleton, b: int, n: int, seen: bool, frame_numbers, line, error):
    """A bone line of ``n`` values: as many as the bone's dofs, once a frame (``seen``: the
    bone had a line in this frame already)."""
    count = int(skeleton.dof_count[b])
    if n != count:
        dofs = " ".join(skeleton.dofs[b]) or "none"
        raise error(
            line, f"bone {skeleton.names[b]!r}: expected {count} values (dof {dofs}), found {n}"
        )
    if seen:
        raise error(line, f"bone {skeleton.names[b]!r} appears twice in frame {frame_numbers[-1]}")


def _place_values(tokens, dest, ncount, entry_line, shape, error) -> np.ndarray:
    """The (F, D) array of the number tokens, entry k (``ncount[k]`` tokens from line
    ``entry_line[k]``) going to flat index ``dest[k]`` on; the first bad or non-finite
    number is an error at its line."""
    try:
        flat = np.array(tokens, dtype=np.float64)
        bad = ~np.isfinite(flat)
    except ValueError:
        bad = None
    if bad is None or bad.any():
        _raise_bad_number(tokens, ncount, entry_line, error)
    values = np.zeros(shape[0] * shape[1])
    if flat.size:
        cnt = np.asarray(ncount, dtype=np.int64)
        offsets = np.repeat(np.asarray(dest, dtype=np.int64) - np.cumsum(cnt) + cnt, cnt)
        values[offsets + np.arange(flat.size)] = flat
    return values.reshape(shape)


def _regular_layout(text: str, lines: list[str], first: int, skeleton: Skeleton):
    """The usual file's layout, when it has it: every frame lists the same bones in the
    same order, one line each, ASCII with no control characters but tab and line ends.
    Returns (the first frame's bone names, their bone indices, the body from the first
    frame line on as bytes) or None."""
    body = lines[first:]
    while body and not body[-1].strip():
        body.pop()
    if not body or not body[0].strip().isdigit():
        return None
    # the layout of the first frame
    names: list[str] = []
    for line in body[1:]:
        head = line.split(None, 1)
        if not head or head[0].isdigit():
            break
        names.append(head[0])
    index = {n: k for k, n in enumerate(skeleton.names)}
    bones = [index.get(n, -1) for n in names]
    expected = [b for b in range(skeleton.n_bones) if skeleton.dof_count[b]]
    if -1 in bones or sorted(bones) != expected:
        return None
    # the body from the first frame line on, cut where splitlines() put that line (a
    # header may hold CR, form feeds or other breaks that are not LF)
    start = 0
    for line in lines[:first]:
        start += len(line)
        start += 2 if text.startswith("\r\n", start) else 1
    try:
        buf = np.frombuffer(text[start:].encode("ascii"), dtype=np.uint8)
    except UnicodeEncodeError:
        return None
    if not _plain_lines(buf):
        return None
    return names, bones, buf


def _parse_regular(layout, skeleton: Skeleton):
    """Fast path for the usual file (:func:`_regular_layout`): a compiled scanner
    (``_amc_kernel``). Returns (values (F, D) in file units, frame numbers) or None when
    the file is not that regular (the careful line-by-line reader then handles it and
    names any error)."""
    names, bones, buf = layout
    encoded = [n.encode("ascii", "replace") for n in names]
    name_off = np.cumsum([0] + [len(n) for n in encoded]).astype(np.int64)
    counts = np.array([skeleton.dof_count[b] for b in bones], dtype=np.int64)
    max_frames = int(np.count_nonzero(buf == 10)) // (len(names) + 1) + 2
    values = np.zeros((max_frames, skeleton.n_dofs))
    nums = np.zeros(max_frames, dtype=np.int64)
    from ._amc_kernel import scan_frames
    from .warmup import announce_if_cold

    announce_if_cold()
    nf = scan_frames(
        buf,
        np.frombuffer(b"".join(encoded), dtype=np.uint8),
        name_off,
        counts,
        pose_columns(skeleton, bones),
        values,
        nums,
    )
    if nf <= 0:
        return None
    return values[:nf], nums[:nf]


def _plain_lines(buf: np.ndarray) -> bool:
    """True when the bytes hold no control character but tab, LF and the CR of CRLF:
    then the scanner's lines and tokens are exactly those of ``str.splitlines`` and
    ``str.split`` (which also break on lone CR, VT, FF and \\x1c-\\x1f)."""
    if np.any((buf < 32) & (buf != 9) & (buf != 10) & (buf != 13)):
        return False
    cr = np.flatnonzero(buf == 13)
    if cr.size == 0:
        return True
    if cr[-1] + 1 >= buf.size:
        return False
    return bool(np.all(buf[cr + 1] == 10))


def _raise_bad_number(tokens, ncount, entry_line, error) -> None:
    k = 0
    for n, ln in zip(ncount, entry_line, strict=True):
        for t in tokens[k : k + n]:
            v = parse_float(t)
            if v is None:
                raise error(ln, f"expected a number, found {t[:40]!r}")
            if not math.isfinite(v):
                raise error(ln, f"expected a finite number, found {t[:40]!r}")
        k += n
    raise error(entry_line[-1] if entry_line else 1, "bad number")  # pragma: no cover


def load_motion(
    path: str | Path,
    skeleton: Skeleton,
    frame_rate: float = DEFAULT_FRAME_RATE,
    progress: Callable[[float], None] | None = None,
    *,
    fast: bool | None = None,
) -> Motion:
    """Read an AMC file for ``skeleton``. Raises :class:`AmcError` (file:line: message)
    on bad input; odd but legal content loads, with messages in ``motion.warnings``.
    ``fast``: as for :func:`parse_amc`."""
    try:
        padded = read_padded(path, len(PAD))
    except OSError as exc:
        raise AmcError(f"cannot read file: {exc.strerror or exc}", path) from None
    if padded.isascii():
        return _parse(None, padded, skeleton, path, frame_rate, progress, fast)
    text = decode_text(padded[len(PAD) : len(padded) - len(PAD)])
    return _parse(text, None, skeleton, path, frame_rate, progress, fast)


def format_amc(motion: Motion, angle_unit: str | None = None, *, fast: bool | None = None) -> str:
    """AMC text of a motion (LF line ends), rotations in ``angle_unit`` ("deg" or "rad";
    default: the unit the motion was read in). Bones in ASF order. Every number is the
    shortest decimal that reads back to the same double (``floattext``).

    ``fast``: whether the text is made by the compiled writer (``_amc_kernel``, ~5x
    faster) or in Python; by default compiled once numba is loaded (the process runs
    kernels anyway), else in Python, which costs less than loading numba for one file.
    Both give the same text."""
    sk = motion.skeleton
    unit = angle_unit or motion.angle_unit
    if unit not in ("deg", "rad"):
        raise InputError(f"angle unit must be 'deg' or 'rad', got {unit!r}")
    head = [
        "# AMC written by ikviewer",
        ":FULLY-SPECIFIED",
        ":DEGREES" if unit == "deg" else ":RADIANS",
    ]
    deg = sk.rotation_mask if unit == "deg" else np.zeros(sk.n_dofs, dtype=bool)
    bones = [i for i in sk.file_order if sk.dof_count[i]]
    if fast is None:
        fast = "numba" in sys.modules or _aot.available("write_frames")
    if fast and motion.values.size:
        return "\n".join(head) + "\n" + _frames_compiled(motion, deg, bones)
    n = sk.n_dofs
    txt = texts(motion.values, deg)
    slices = [(sk.names[i], sk.dof_slice(i)) for i in bones]
    out = head
    for f, num in enumerate(motion.frame_numbers.tolist()):
        out.append(str(num))
        row = txt[f * n : (f + 1) * n]
        for name, sl in slices:
            out.append(name + " " + " ".join(row[sl]))
    return "\n".join(out) + "\n"


def _frames_compiled(motion: Motion, deg: np.ndarray, bones: list[int]) -> str:
    """The frame lines of :func:`format_amc` from the compiled writer (ahead-of-time
    compiled when the cache holds it: ``_aot``)."""
    sk = motion.skeleton
    values = np.ascontiguousarray(motion.values, dtype=np.float64)
    m = np.empty(values.shape, dtype=np.int64)
    k = np.empty(values.shape, dtype=np.int64)
    slot = np.zeros(values.shape, dtype=np.int64)
    extra: list[str] = []  # texts of the values outside the plain range (ASCII)
    if _kernel("decimal_parts", (values, deg, m, k)):
        rows, cols = np.nonzero(k < 0)
        slot[rows, cols] = np.arange(rows.size)
        extra = fallback_texts(values[rows, cols], deg[cols])
    names = [sk.names[i].encode() for i in bones]
    widest = max([27] + [len(e) + 1 for e in extra])
    size = values.shape[0] * (22 + sum(len(n) + 1 for n in names) + values.shape[1] * widest)
    out = np.empty(size, dtype=np.uint8)
    args = (
        values,
        m,
        k,
        slot,
        np.frombuffer("".join(extra).encode() or b" ", dtype=np.uint8),
        _offsets(extra),
        np.concatenate([np.arange(sk.n_dofs)[sk.dof_slice(i)] for i in bones]).astype(np.int64),
        np.array([sk.dof_count[i] for i in bones], dtype=np.int64),
        _bytes(names),
        _offsets(names),
        np.ascontiguousarray(motion.frame_numbers, dtype=np.int64),
        out,
    )
    end = _kernel("write_frames", args)
    return out[:end].tobytes().decode()


def _kernel(name: str, args: tuple):
    """``_amc_kernel.<name>(*args)``: ahead-of-time compiled when the cache holds it for
    these types, else numba's."""
    aot = _aot.entry(name, args)
    if aot is not None:
        return aot(*args)
    from . import _amc_kernel
    from .warmup import announce_if_cold

    announce_if_cold()
    return getattr(_amc_kernel, name)(*args)


def _bytes(parts: list[bytes]) -> np.ndarray:
    return np.frombuffer(b"".join(parts) or b" ", dtype=np.uint8)


def _offsets(parts: list[bytes] | list[str]) -> np.ndarray:
    return np.cumsum([0] + [len(p) for p in parts]).astype(np.int64)


def save_motion(motion: Motion, path: str | Path, angle_unit: str | None = None) -> None:
    """Write ``motion`` to ``path`` as AMC, atomically."""
    write_atomic(path, format_amc(motion, angle_unit))
