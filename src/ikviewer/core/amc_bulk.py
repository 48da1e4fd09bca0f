"""The usual AMC file read with whole-array operations (numpy, no numba): what a
process's first read of a take uses.

The usual file is ASCII with LF or CRLF line ends; a header of ``#`` and ``:`` lines;
then frames that each list the same bones in the same order, one line a bone: a frame
number line, then ``name value...`` lines. Every check is made on the whole text at once:
the tokens' lines (from a running count of line ends), each bone line's name (its bytes
as two 64-bit words), the frame numbers (digits only) and the numbers themselves
(:mod:`.decimals`, the same doubles as ``float()``). Anything else (a comment, a blank
line, a bone out of order, a keyword, a bad number) gives None, and the line-by-line
reader reads the file and names what is wrong; so results never differ.
"""

from __future__ import annotations

import re

import numpy as np

from .decimals import BAD, Windows, codes, decimals, digits_only, tokens
from .skeleton import Skeleton

#: line breaks ``str.splitlines`` knows but the reader's header scan does not
_ODD_BREAK = re.compile("\r(?!\n)|[\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029]")
_BAD = bytes([BAD])
_U = np.uint64


def header_lines(text: str) -> tuple[list[str], int] | None:
    """(the header lines and the first other line, as ``str.splitlines`` gives them;
    where that line starts), or None when the text has no line after the header or the
    header holds line breaks other than LF and CRLF."""
    lines = []
    pos = 0
    while True:
        nl = text.find("\n", pos)
        line = text[pos : nl if nl >= 0 else len(text)]
        lines.append(line[:-1] if line.endswith("\r") else line)
        s = line.strip()
        if s and not s.startswith((":", "#")):
            break
        if nl < 0:
            return None
        pos = nl + 1
    if _ODD_BREAK.search(text, 0, pos) is not None:
        return None
    return lines, pos


#: what the text read in bulk has after it, and at least before it (the reads of 16
#: bytes before a token's end and after a name's start stay inside)
PAD = b" " * 16


def read_frames(
    padded: bytes | bytearray, start: int, skeleton: Skeleton
) -> tuple[np.ndarray, np.ndarray] | None:
    """(values (F, D) in file units, frame numbers (F,) int64) of the frames the text
    from the first frame line on holds (ASCII: ``padded[start:-16]``, with at least 16
    bytes before it and :data:`PAD` after it) when it has the usual layout; else None."""
    layout = _first_frame(padded, start, skeleton)
    if layout is None:
        return None
    coded = codes(padded)
    if coded.find(_BAD, start, len(coded) - len(PAD)) >= 0:
        return None
    padded_code = np.frombuffer(coded, dtype=np.uint8)
    code = padded_code[start : -len(PAD)]
    raw = np.frombuffer(padded, dtype=np.uint8)[start : -len(PAD)]
    starts, ends, line_ends = tokens(code)
    names, columns, per_line = layout
    per_frame = int(per_line.sum())
    nf = starts.size // per_frame
    if nf == 0 or starts.size != nf * per_frame:
        return None
    in_frame = np.arange(nf)[:, None] * per_frame
    first = np.concatenate(([0], np.cumsum(per_line)[:-1]))
    if not _on_their_lines(raw, starts[(in_frame + first[None, :]).ravel()[1:]], line_ends):
        return None
    if not _names_match(padded, start, starts[in_frame + first[None, 1:]], names):
        return None
    number = np.ones(per_frame, dtype=bool)
    number[first[1:]] = False
    at = (in_frame + np.flatnonzero(number)[None, :]).ravel()
    win = Windows(padded_code, start)
    values = decimals(win, raw, starts[at], ends[at])
    if values is None or not np.all(np.isfinite(values)):
        return None
    values = values.reshape(nf, -1)
    frame_at = in_frame[:, 0]
    if not digits_only(win, starts[frame_at], ends[frame_at]):
        return None
    out = np.zeros((nf, skeleton.n_dofs))
    out[:, columns] = values[:, 1:]
    return out, values[:, 0].astype(np.int64)


def _first_frame(padded: bytes | bytearray, start: int, skeleton: Skeleton):
    """(the bone names of the first frame in file order, the pose column of each value
    of a frame, tokens on each line of a frame (1 + bones,) int64), or None unless the
    first frame names every bone with dofs once (exactly as the skeleton spells them)
    and only those."""
    end = start - 1
    for _ in range(skeleton.n_bones + 2):
        end = padded.find(b"\n", end + 1)
        if end < 0:
            break
    lines = bytes(padded[start : end if end >= 0 else len(padded)]).split(b"\n")
    if not lines[0].strip().isdigit():
        return None
    names = []
    for line in lines[1:]:
        head = line.split(None, 1)
        if not head or head[0].isdigit():
            break
        names.append(head[0].decode())
    index = {n: k for k, n in enumerate(skeleton.names)}
    bones = [index.get(n, -1) for n in names]
    expected = [b for b in range(skeleton.n_bones) if skeleton.dof_count[b]]
    if -1 in bones or sorted(bones) != expected or max(map(len, names), default=0) > 15:
        return None
    per_line = np.array([1] + [1 + int(skeleton.dof_count[b]) for b in bones], dtype=np.int64)
    return names, pose_columns(skeleton, bones), per_line


def pose_columns(skeleton: Skeleton, bones: list[int]) -> np.ndarray:
    """The pose column of each value of a frame whose lines name ``bones`` in order."""
    return np.array(
        [skeleton.dof_start[b] + k for b in bones for k in range(skeleton.dof_count[b])],
        dtype=np.int64,
    )


def _on_their_lines(raw, line_starts, line_ends: int) -> bool:
    """Whether the tokens lie on their lines: each line's first token (``line_starts``,
    the first line's left out) right after an LF or CRLF, and no other line ends before
    the last token (``line_ends`` of them: so no blank lines, no blanks before a line's
    first token, no lone CR)."""
    if not np.all(raw[line_starts - 1] == 10):
        return False
    if line_ends == line_starts.size:
        return True
    return line_ends == 2 * line_starts.size and bool(np.all(raw[line_starts - 2] == 13))


def _names_match(padded, start: int, name_starts, names) -> bool:
    """Whether the tokens starting at ``name_starts`` (F, B) (of the bytes from ``start``
    on in ``padded``, with 16 after them) are ``names`` (B,), each followed by a space."""
    out = []
    for offset in (start, start + 8):
        size = len(padded) - offset - 7
        words = np.ndarray(buffer=padded, dtype="<u8", shape=(size,), strides=(1,), offset=offset)
        out.append(words[name_starts])
    spelled = [(n.encode() + b" ").ljust(16, b"\0") for n in names]
    masks = [(b"\xff" * (len(n) + 1)).ljust(16, b"\0") for n in names]
    want = np.frombuffer(b"".join(spelled), dtype=_U).reshape(-1, 2)
    keep = np.frombuffer(b"".join(masks), dtype=_U).reshape(-1, 2)
    return all(
        np.array_equal(out[i] & keep[:, i], np.broadcast_to(want[:, i], name_starts.shape))
        for i in range(2)
    )
