"""Reading BVH (Biovision hierarchy) files into the Skeleton/Motion model.

Conventions (``docs/conventions.md``, section BVH): a joint's rotation channels listed
``A B C`` give ``R = R_A(a) @ R_B(b) @ R_C(c)`` (intrinsic, in the listed order, degrees in
the file); ``p_child = p_parent + R_parent_world @ (OFFSET + position channels)``.

Mapping onto the Acclaim model (all axis frames are the identity): the root joint becomes
the root (``root_position`` = its OFFSET, dofs = its channels); every other joint becomes a
bone starting at the joint, pointing at its children (or its End Site), carrying the joint's
channels as dofs. The rotation channels are stored in reverse order as dofs, because an ASF
``dof rx ry rz`` means ``Rz @ Ry @ Rx``. A joint whose children sit at different offsets gets
length 0, and each child at a non-zero offset hangs from a dof-less connector bone named
``parent_child`` (as CMU's ``lhipjoint`` joins the root to ``lfemur``).
"""

from __future__ import annotations

import math
import re
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import BvhError
from .defaults import DEFAULT_FRAME_RATE
from .lexer import finite_float as _finite
from .lexer import read_text
from .skeleton import FRAME_RATE_RANGE, Motion, Skeleton

_CHANNELS = {
    f"{axis}{kind}": f"{'r' if kind == 'rotation' else 't'}{axis.lower()}"
    for axis in "XYZ"
    for kind in ("rotation", "position")
}
_MAX_EMPTY_FRAMES = 100_000
_MOTION = re.compile(r"^[ \t]*MOTION\b", re.MULTILINE | re.IGNORECASE)
#: the largest OFFSET coordinate read (the IK bound on coordinates): a skeleton within it
#: has finite lengths, heights and positions
MAX_OFFSET = 1e12
#: the most frames a BVH may declare (10 hours at 2,778 Hz)
MAX_FRAMES = 100_000_000
_CHANNEL_LIST = "Xposition Yposition Zposition Xrotation Yrotation Zrotation"


@dataclass
class _Joint:
    name: str
    line: int
    parent: int
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    channels: list[str] = field(default_factory=list)
    children: list[int] = field(default_factory=list)
    end_site: np.ndarray | None = None
    seen: set[str] = field(default_factory=set)  # OFFSET, CHANNELS: each at most once


class _Hierarchy:
    """The recursive-descent reader of the HIERARCHY section (token stream with lines)."""

    def __init__(self, path: str | None, lines: list[str]):
        self.path = path
        self.lines = lines
        self.tokens: list[tuple[int, str]] = []
        self.pos = 0
        self.joints: list[_Joint] = []
        self.warnings: list[str] = []

    def error(self, line: int, msg: str) -> BvhError:
        return BvhError(msg, self.path, line)

    def tokenize(self, first: int) -> int:
        """Tokens of lines ``first``.. up to the MOTION line; returns MOTION's index."""
        for i in range(first, len(self.lines)):
            raw = self.lines[i].replace("{", " { ").replace("}", " } ")
            toks = raw.split()
            if toks and toks[0].upper() == "MOTION":
                self.tokens.extend((i + 1, t) for t in toks[:1])
                return i
            self.tokens.extend((i + 1, t) for t in toks)
        return len(self.lines)

    def peek(self) -> tuple[int, str]:
        if self.pos < len(self.tokens):
            return self.tokens[self.pos]
        return max(len(self.lines), 1), ""

    def take(self, what: str) -> tuple[int, str]:
        line, tok = self.peek()
        if not tok:
            raise self.error(line, f"expected {what}, found end of file (truncated?)")
        self.pos += 1
        return line, tok

    def expect(self, word: str, what: str | None = None) -> int:
        line, tok = self.take(what or f"'{word}'")
        if tok.upper() != word.upper():
            raise self.error(line, f"expected {what or repr(word)}, found {tok!r}")
        return line

    def numbers(self, count: int, what: str) -> np.ndarray:
        out = np.empty(count)
        for k in range(count):
            line, tok = self.take(f"{count} numbers after {what}")
            v = _finite(tok)
            if v is None:
                raise self.error(line, f"{what}: expected a finite number, found {tok[:40]!r}")
            if abs(v) > MAX_OFFSET:
                raise self.error(
                    line, f"{what}: expected a number within +-{MAX_OFFSET:g}, found {tok!r}"
                )
            out[k] = v
        return out

    def joint_name(self, line: int) -> str:
        parts = []
        while True:
            ln, tok = self.peek()
            if ln != line or not tok or tok == "{":
                break
            if tok == "}":  # a name with a brace would not read back as written
                raise self.error(line, "expected a joint name without braces, found '}'")
            parts.append(tok)
            self.pos += 1
        if not parts:
            raise self.error(line, "expected a joint name, found " + (repr(tok) if tok else "none"))
        if len(parts) > 1:
            self.warnings.append(
                f"{self.path or '<input>'}:{line}: joint name {' '.join(parts)!r} has spaces; "
                "read with '_'"
            )
        return "_".join(parts)

    def begin_joint(self, line: int, parent: int) -> int:
        """Read a joint's name and its ``{``; returns its index."""
        name = self.joint_name(line)
        self.joints.append(_Joint(name=name, line=line, parent=parent))
        self.expect("{", f"'{{' after joint {name!r}")
        return len(self.joints) - 1

    def parse_root(self, line: int) -> None:
        """The root joint and every joint below it, without recursion (any depth)."""
        open_joints = [self.begin_joint(line, -1)]
        while open_joints:
            index = open_joints[-1]
            j = self.joints[index]
            ln, tok = self.take(f"'}}' closing joint {j.name!r} (begun at line {j.line})")
            key = tok.upper()
            if key == "}":
                if "OFFSET" not in j.seen:
                    raise self.error(j.line, f"joint {j.name!r}: expected an OFFSET, found none")
                open_joints.pop()
            elif key == "OFFSET" and key not in j.seen:
                j.offset = self.numbers(3, "OFFSET")
                j.seen.add(key)
            elif key == "CHANNELS" and key not in j.seen:
                j.channels = self.parse_channels(ln)
                j.seen.add(key)
            elif key == "JOINT":
                child = self.begin_joint(ln, index)
                j.children.append(child)
                open_joints.append(child)
            elif key == "END":
                self.expect("Site", "'Site' after 'End'")
                self.parse_end_site(ln, j)
            else:
                raise self.error(
                    ln,
                    f"joint {j.name!r}: expected OFFSET, CHANNELS, JOINT, End Site or '}}', "
                    f"found {tok!r}" + (" (given twice)" if key in ("OFFSET", "CHANNELS") else ""),
                )

    def parse_channels(self, line: int) -> list[str]:
        ln, tok = self.take("a channel count after CHANNELS")
        if not (tok.isascii() and tok.isdigit()) or len(tok) > 2 or int(tok) > 6:
            raise self.error(ln, f"CHANNELS: expected a count from 0 to 6, found {tok[:40]!r}")
        out: list[str] = []
        for _ in range(int(tok)):
            ln, tok = self.take(f"{_CHANNEL_LIST.replace(' ', ', ')}")
            dof = _CHANNELS.get(tok[:1].upper() + tok[1:].lower())
            if dof is None:
                raise self.error(ln, f"CHANNELS: expected one of {_CHANNEL_LIST}, found {tok!r}")
            if dof in out:
                raise self.error(ln, f"CHANNELS: channel {tok!r} is listed twice")
            out.append(dof)
        return out

    def parse_end_site(self, line: int, j: _Joint) -> None:
        self.expect("{", "'{' after End Site")
        self.expect("OFFSET", "OFFSET in End Site")
        site = self.numbers(3, "OFFSET")
        self.expect("}", "'}' closing End Site")
        if j.end_site is not None:
            raise self.error(line, f"joint {j.name!r}: expected one End Site, found two")
        j.end_site = site


# ----- building the skeleton ------------------------------------------------------------
@dataclass
class _Bone:
    name: str
    parent: int  # index into the bone list, -1 for the root
    vector: np.ndarray  # rest vector (direction * length)
    joint: int  # index of the BVH joint whose channels it carries, -1 for a connector


def _unique(name: str, taken: set[str]) -> str:
    out, k = name, 1
    while out.lower() in taken:
        k += 1
        out = f"{name}_{k}"
    taken.add(out.lower())
    return out


def _bones(joints: list[_Joint], warn) -> list[_Bone]:
    """Bones in BVH file order (parent before child), connectors before their child."""
    taken = {j.name.lower() for j in joints}
    bones: list[_Bone] = []

    def segment(j: _Joint) -> tuple[np.ndarray, bool]:
        """(rest vector of joint j's bone, children attach at its end directly)."""
        points = [joints[c].offset for c in j.children]
        if j.end_site is not None:
            if points:
                warn(j.line, f"joint {j.name!r} has children and an End Site: End Site ignored")
            else:
                points = [j.end_site]
        if not points:
            return np.zeros(3), True
        if all(np.array_equal(p, points[0]) for p in points[1:]):
            return points[0].copy(), True
        return np.zeros(3), False

    # depth-first without recursion (any depth): (joint, its parent bone, via a connector)
    stack: list[tuple[int, int, bool]] = [(0, -1, False)]
    while stack:
        ji, parent_bone, connector = stack.pop()
        j = joints[ji]
        if connector:
            name = _unique(f"{joints[j.parent].name}_{j.name}", taken)
            bones.append(_Bone(name, parent_bone, j.offset.copy(), -1))
            parent_bone = len(bones) - 1
        vec, direct = segment(j) if ji else (np.zeros(3), False)
        bones.append(_Bone(j.name, parent_bone, vec, ji))
        me = len(bones) - 1
        stack.extend((c, me, not direct and joints[c].offset.any()) for c in reversed(j.children))
    return bones


def _skeleton(joints: list[_Joint], bones: list[_Bone], path, warnings) -> Skeleton:
    # breadth-first order
    kids: dict[int, list[int]] = {}
    for i, b in enumerate(bones):
        kids.setdefault(b.parent, []).append(i)
    order, queue = [], deque([0])
    while queue:
        i = queue.popleft()
        order.append(i)
        queue.extend(kids.get(i, []))
    bfs = {src: k for k, src in enumerate(order)}
    dirs, lens, dofs = [], [], []
    for src in order:
        b = bones[src]
        n = float(np.linalg.norm(b.vector))
        lens.append(n)
        dirs.append(b.vector / n if n > 0 else np.zeros(3))
        dofs.append(_dofs(joints[b.joint].channels) if b.joint >= 0 else ())
    n_dofs = sum(len(d) for d in dofs)
    return Skeleton(
        names=tuple(bones[src].name for src in order),
        parents=np.array([bfs[bones[s].parent] if bones[s].parent >= 0 else -1 for s in order]),
        directions=np.array(dirs).reshape(-1, 3),
        lengths=np.array(lens),
        axis_angles=np.zeros((len(order), 3)),
        axis_orders=("XYZ",) * len(order),
        dofs=tuple(dofs),
        limits=np.tile([-math.inf, math.inf], (n_dofs, 1)),
        root_position=joints[0].offset.copy(),
        angle_unit="deg",
        file_order=tuple(bfs[i] for i in range(len(bones))),
        warnings=warnings,
        path=path,
    )


def _dofs(channels: list[str]) -> tuple[str, ...]:
    """ASF dofs of BVH channels: translations in channel order, then the rotations
    reversed (BVH ``Z X Y`` = ``Rz Rx Ry`` = ASF ``dof ry rx rz``)."""
    return tuple(
        [c for c in channels if c[0] == "t"] + [c for c in reversed(channels) if c[0] == "r"]
    )


def _columns(joints: list[_Joint], sk: Skeleton) -> np.ndarray:
    """For each BVH channel column (file order), its column in the pose vector."""
    cols = []
    for j in joints:
        b = sk.bone_index(j.name)
        start = int(sk.dof_start[b])
        layout = sk.dofs[b]
        cols.extend(start + layout.index(c) for c in j.channels)
    return np.array(cols, dtype=np.int64)


# ----- the MOTION section ---------------------------------------------------------------
def _header_value(lines: list[str], i: int, key: str, path) -> tuple[str, int]:
    """The value after ``key:`` on the next non-blank line from ``i``; (value, index)."""
    while i < len(lines) and not lines[i].strip():
        i += 1
    if i >= len(lines):
        raise BvhError(f"expected '{key}:', found end of file (truncated?)", path, len(lines))
    raw = lines[i].strip()
    head, sep, rest = raw.partition(":")
    if not sep or " ".join(head.split()).lower() != key.lower():
        raise BvhError(f"expected '{key}:', found {raw[:40]!r}", path, i + 1)
    value = rest.split()
    if len(value) != 1:
        raise BvhError(f"'{key}:' expected one number, found {rest.strip()!r}", path, i + 1)
    return value[0], i


def _split(text: str) -> tuple[list[str], str]:
    """(the lines up to the ``Frame Time`` line, the text after it). When no line starts
    with MOTION (or line ends are bare CRs), all lines and ""."""
    m = _MOTION.search(text)
    if m is None:
        return text.splitlines(), ""
    lines = text[: m.start()].splitlines()
    pos, seen = m.start(), 0
    while seen < 3 and pos < len(text):
        end = text.find("\n", pos)
        end = len(text) if end < 0 else end + 1
        line = text[pos:end].rstrip("\r\n")
        if "\r" in line:
            return text.splitlines(), ""
        lines.append(line)
        seen += bool(line.strip())
        pos = end
    return lines, text[pos:]


def _motion_values(body: str, first_line: int, n_frames, n_ch, path, frames_line, fast=True):
    """(n_frames, n_ch) float64 from the frame lines ``body``, whose first line is line
    ``first_line + 1`` of the file: by the compiled scanner where it reads every value
    (``fast``), else by the careful reader; both take the same grammar."""
    if n_ch == 0:
        if n_frames > _MAX_EMPTY_FRAMES or body.strip():
            raise BvhError(
                f"no joint has channels, so expected at most {_MAX_EMPTY_FRAMES} frames "
                "and no data",
                path,
                frames_line,
            )
        return np.zeros((n_frames, 0))
    total = n_frames * n_ch
    if fast and total <= len(body) // 2 + 1:
        from ._bvh_kernel import scan_numbers  # numba: loaded on the first BVH with frames
        from .warmup import announce_if_cold

        announce_if_cold()
        buf = np.frombuffer(body.encode("latin-1", "replace"), dtype=np.uint8)
        out = np.empty(total)
        hard = np.empty((total, 2), dtype=np.int64)
        count, n_hard, status = scan_numbers(buf, out, hard, n_ch)
        if status == 0 and count == total:
            values = [_finite(body[start:].split(None, 1)[0]) for start in hard[:n_hard, 1]]
            if None not in values:
                out[hard[:n_hard, 0]] = values
                return out.reshape(n_frames, n_ch)
    return _careful_values(body.splitlines(), first_line, n_frames, n_ch, path, frames_line)


def _careful_values(lines, first_line, n_frames, n_ch, path, frames_line) -> np.ndarray:
    """The frame lines read one by one: the values, or an error naming the first bad line."""
    k = 0
    rows: list[list[float]] = []
    for i, line in enumerate(lines, start=first_line + 1):
        row = line.split()
        if not row:
            continue
        if k == n_frames:
            raise BvhError(
                f"expected {n_frames} frames (Frames: at line {frames_line}), found more data",
                path,
                i,
            )
        if len(row) != n_ch:
            raise BvhError(
                f"frame {k + 1}: expected {n_ch} values (one per channel), found {len(row)}",
                path,
                i,
            )
        values = [_finite(t) for t in row]
        if None in values:
            t = row[values.index(None)]
            raise BvhError(f"frame {k + 1}: expected a finite number, found {t!r}", path, i)
        rows.append(values)
        k += 1
    if k == n_frames:
        return np.array(rows, dtype=np.float64).reshape(n_frames, n_ch)
    raise BvhError(
        f"expected {n_frames} frames (Frames: at line {frames_line}), found {k} (truncated?)",
        path,
        first_line + len(lines),
    )


def rate_of_frame_time(dt: float) -> float:
    """The frame rate of a ``Frame Time`` of ``dt`` > 0 seconds: ``1 / dt``, rounded to a
    whole number when within 1e-9 of one."""
    rate = 1.0 / dt
    return float(round(rate)) if abs(rate - round(rate)) < 1e-9 * rate else rate


def _frames(lines, motion_index, path) -> tuple[int, float, int, int, list[str]]:
    """(frame count, frame rate, index after the header, line of Frames:, warnings)."""
    warnings: list[str] = []
    where = path or "<input>"
    if motion_index >= len(lines):
        raise BvhError("expected MOTION after the hierarchy, found end of file", path, len(lines))
    extra = lines[motion_index].split()[1:]
    if extra:
        raise BvhError(
            f"expected MOTION alone on its line, found {' '.join(extra)!r}", path, motion_index + 1
        )
    tok, i = _header_value(lines, motion_index + 1, "Frames", path)
    if not (tok.isascii() and tok.isdigit()) or len(tok) > 12 or int(tok) > MAX_FRAMES:
        raise BvhError(
            f"Frames: expected a whole number from 0 to {MAX_FRAMES:,}, found {tok[:40]!r}",
            path,
            i + 1,
        )
    n_frames, frames_line = int(tok), i + 1
    tok, i = _header_value(lines, i + 1, "Frame Time", path)
    dt = _finite(tok)
    lo, hi = FRAME_RATE_RANGE
    if dt == 0:
        warnings.append(f"{where}:{i + 1}: Frame Time 0: frame rate set to {DEFAULT_FRAME_RATE:g}")
        rate = DEFAULT_FRAME_RATE
    elif dt is None or not 1.0 / hi <= dt <= 1.0 / lo:
        raise BvhError(
            f"Frame Time: expected seconds from {1.0 / hi:g} to {1.0 / lo:g} (or 0), "
            f"found {tok[:40]!r}",
            path,
            i + 1,
        )
    else:
        rate = rate_of_frame_time(dt)
    return n_frames, rate, i + 1, frames_line, warnings


def parse_bvh(
    text: str, path: str | Path | None = None, fast: bool = True
) -> tuple[Skeleton, Motion | None]:
    """Parse BVH text into ``(skeleton, motion)``; motion is None when ``Frames: 0``.

    Rotations become radians; positions stay in the file's units. ``path`` only names the
    source in errors and warnings; ``fast=False`` reads the frames without the compiled
    scanner (same result, for tests). Raises :class:`BvhError` (``file:line: expected ...,
    found ...``) on bad input, and no other exception.
    """
    where = str(path) if path is not None else None
    lines, rest = _split(text)
    first = next((i for i, s in enumerate(lines) if s.strip()), None)
    if first is None:
        raise BvhError("empty file: expected HIERARCHY", where, 1)
    if lines[first].split()[0].upper() != "HIERARCHY":
        raise BvhError(f"expected HIERARCHY, found {lines[first].split()[0]!r}", where, first + 1)
    reader = _Hierarchy(where, lines)
    tail = lines[first].split()[1:]
    if tail:
        raise BvhError(f"expected HIERARCHY alone on its line, found {tail[0]!r}", where, first + 1)
    motion_index = reader.tokenize(first + 1)
    line = reader.expect("ROOT", "ROOT")
    reader.parse_root(line)
    ln, tok = reader.peek()
    if tok.upper() != "MOTION":
        raise BvhError(
            "expected MOTION after the root joint, found " + (repr(tok) or "end of file"), where, ln
        )
    joints = reader.joints

    def warn(line: int, msg: str) -> None:
        reader.warnings.append(f"{where or '<input>'}:{line}: {msg}")

    _check_names(joints, where)
    bones = _bones(joints, warn)
    sk = _skeleton(joints, bones, where, reader.warnings)
    n_frames, rate, first_data, frames_line, more = _frames(lines, motion_index, where)
    reader.warnings.extend(more)
    n_ch = sum(len(j.channels) for j in joints)
    extra = lines[first_data:]
    body = "\n".join(extra) + "\n" + rest if extra else rest
    raw = _motion_values(body, first_data, n_frames, n_ch, where, frames_line, fast)
    if n_frames == 0:
        return sk, None
    # every dof is one channel: gather the columns into pose order, degrees to radians
    order = np.argsort(_columns(joints, sk))
    values = raw[:, order]
    values *= np.where(sk.rotation_mask, math.pi / 180.0, 1.0)
    motion = Motion(skeleton=sk, values=values, frame_rate=rate, angle_unit="deg", path=where)
    return sk, motion


def _check_names(joints: list[_Joint], path) -> None:
    seen: dict[str, int] = {}
    for j in joints:
        k = j.name.lower()
        if k in seen:
            raise BvhError(
                f"expected a new joint name, found {j.name!r} again (first at line {seen[k]})",
                path,
                j.line,
            )
        seen[k] = j.line


def load_bvh(path: str | Path) -> tuple[Skeleton, Motion | None]:
    """Read a BVH file: ``(skeleton, motion)`` (see :func:`parse_bvh`)."""
    try:
        text = read_text(path)
    except OSError as exc:
        raise BvhError(f"cannot read file: {exc.strerror or exc}", path) from None
    return parse_bvh(text, path)
