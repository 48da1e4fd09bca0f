"""Reading and writing Acclaim ASF skeleton files (conventions: ``docs/conventions.md``)."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import AsfError, InputError
from .floattext import number_text, texts
from .lexer import parse_float, read_text, token_lines
from .skeleton import DOF_CODE, Skeleton

_ANGLE_UNITS = {
    "deg": "deg",
    "degree": "deg",
    "degrees": "deg",
    "rad": "rad",
    "radian": "rad",
    "radians": "rad",
}
_ROOT_TOKENS = {"tx", "ty", "tz", "rx", "ry", "rz"}


@dataclass
class _Bone:
    line: int
    id: str | None = None
    name: str | None = None
    name_line: int = 0
    direction: list[float] | None = None
    length: float | None = None
    axis: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    axis_order: str = "XYZ"
    dofs: list[str] = field(default_factory=list)
    dof_line: int = 0
    limits: list[float] = field(default_factory=list)
    limits_line: int = 0


class _Reader:
    def __init__(self, path: str | Path | None, text: str):
        self.path = str(path) if path is not None else None
        self.lines = token_lines(text)
        self.raw = text.splitlines()
        self.pos = 0
        self.warnings: list[str] = []

    # helpers ---------------------------------------------------------------------------
    def error(self, line: int | None, msg: str) -> AsfError:
        return AsfError(msg, self.path, line)

    def warn(self, line: int, msg: str) -> None:
        self.warnings.append(f"{self.path or '<input>'}:{line}: {msg}")

    def numbers(
        self, line: int, toks: list[str], count: int, what: str, finite: bool = True
    ) -> list[float]:
        if len(toks) != count:
            raise self.error(
                line,
                f"{what}: expected {count} numbers, found {len(toks)}"
                + (f" ({' '.join(toks)})" if toks else ""),
            )
        out = []
        for t in toks:
            v = parse_float(t)
            if v is None:
                raise self.error(line, f"{what}: expected a number, found {t[:40]!r}")
            if finite and not math.isfinite(v):
                raise self.error(line, f"{what}: expected a finite number, found {t[:40]!r}")
            out.append(v)
        return out

    def last_line(self) -> int:
        return max(len(self.raw), 1)

    # sections --------------------------------------------------------------------------
    def parse(self) -> Skeleton:
        if not self.lines:
            raise self.error(
                1,
                "empty file: expected an ASF skeleton "
                "(:version, :units, :root, :bonedata, :hierarchy)",
            )
        self.units = {"mass": 1.0, "length": 1.0, "angle": "deg"}
        self.version = "1.10"
        self.name = ""
        self.doc: list[str] = []
        self.root: dict = {}
        self.root_line = 0
        self.bones: list[_Bone] = []
        self.hier: list[tuple[int, list[str]]] | None = None
        self.hier_line = 0
        seen_any = False
        while self.pos < len(self.lines):
            n, toks = self.lines[self.pos]
            key = toks[0].lower()
            if not key.startswith(":"):
                if not seen_any:
                    raise self.error(
                        n,
                        f"expected an ASF keyword such as ':version' or ':root', found {toks[0]!r}",
                    )
                raise self.error(n, f"expected a ':' section keyword, found {toks[0]!r}")
            seen_any = True
            self.pos += 1
            if key == ":version":
                self.version = " ".join(toks[1:])
            elif key == ":name":
                self.name = " ".join(toks[1:])
            elif key == ":units":
                self.parse_units(n, toks[1:])
            elif key == ":documentation":
                self.parse_documentation(n, toks[1:])
            elif key == ":root":
                self.root_line = n
                self.parse_root(toks[1:])
            elif key == ":bonedata":
                self.parse_bonedata(n)
            elif key == ":hierarchy":
                self.hier_line = n
                self.parse_hierarchy(n)
            else:
                self.warn(n, f"unknown section {toks[0]!r} ignored")
                self.skip_section()
        return _build(self)

    def section_lines(self):
        """Yield the lines up to the next ':' keyword line (and consume them)."""
        while self.pos < len(self.lines) and not self.lines[self.pos][1][0].startswith(":"):
            yield self.lines[self.pos]
            self.pos += 1

    def skip_section(self) -> None:
        for _ in self.section_lines():
            pass

    def parse_units(self, n: int, rest: list[str]) -> None:
        items = [(n, rest)] if rest else []
        items += [(ln, toks) for ln, toks in self.section_lines()]
        for ln, toks in items:
            i = 0
            while i < len(toks):
                key = toks[i].lower()
                if i + 1 >= len(toks):
                    raise self.error(ln, f":units: expected a value after {toks[i]!r}")
                val = toks[i + 1]
                if key == "angle":
                    unit = _ANGLE_UNITS.get(val.lower())
                    if unit is None:
                        raise self.error(
                            ln, f":units angle: expected 'deg' or 'rad', found {val!r}"
                        )
                    self.units["angle"] = unit
                elif key in ("mass", "length"):
                    v = parse_float(val)
                    if v is None or not math.isfinite(v) or v <= 0:
                        raise self.error(
                            ln, f":units {key}: expected a positive number, found {val!r}"
                        )
                    self.units[key] = v
                else:
                    self.warn(ln, f":units: unknown unit {toks[i]!r} ignored")
                i += 2

    def parse_documentation(self, n: int, rest: list[str]) -> None:
        # raw text until the next line starting with a ':' keyword
        start = n  # 1-based line of ':documentation'
        lines = []
        first = self.raw[start - 1].split(":documentation", 1)
        if len(first) == 2 and first[1].strip():
            lines.append(first[1].strip())
        self.skip_section()
        end = self.lines[self.pos][0] if self.pos < len(self.lines) else len(self.raw) + 1
        for raw in self.raw[start : end - 1]:
            if raw.strip():
                lines.append(raw.strip())
        self.doc = lines

    def parse_root(self, rest: list[str]) -> None:
        for ln, toks in self.section_lines():
            key = toks[0].lower()
            if key == "order":
                order = [t.lower() for t in toks[1:]]
                for t in order:
                    if t not in _ROOT_TOKENS:
                        raise self.error(ln, f"root order: expected TX TY TZ RX RY RZ, found {t!r}")
                if len(set(order)) != len(order):
                    raise self.error(ln, "root order: a dof is listed twice")
                self.root["order"] = order
            elif key == "axis":
                if len(toks) != 2 or not _is_axis_order(toks[1]):
                    raise self.error(
                        ln,
                        "root axis: expected an order such as XYZ, found "
                        f"{' '.join(toks[1:]) or 'nothing'!r}",
                    )
                self.root["axis"] = toks[1].upper()
            elif key == "position":
                self.root["position"] = self.numbers(ln, toks[1:], 3, "root position")
            elif key == "orientation":
                self.root["orientation"] = self.numbers(ln, toks[1:], 3, "root orientation")
            else:
                self.warn(ln, f"root: unknown keyword {toks[0]!r} ignored")

    def parse_bonedata(self, n: int) -> None:
        bone: _Bone | None = None
        last_key = ""
        for ln, toks in self.section_lines():
            key = toks[0].lower()
            if bone is None:
                if key != "begin":
                    raise self.error(ln, f":bonedata: expected 'begin', found {toks[0]!r}")
                bone = _Bone(line=ln)
                last_key = ""
                continue
            if key == "end":
                self.bones.append(_check_bone(self, bone, ln))
                bone = None
                continue
            if key == "begin":
                raise self.error(
                    ln, f"expected 'end' for the bone begun at line {bone.line}, found 'begin'"
                )
            if last_key == "limits" and parse_float(toks[0]) is not None:
                bone.limits += self.limit_values(ln, toks, bone.name)
                continue
            last_key = key
            self.bone_keyword(bone, ln, key, toks)
        if bone is not None:
            raise self.error(
                self.last_line(),
                f"expected 'end' for the bone begun at line "
                f"{bone.line}, found end of file (truncated?)",
            )

    def bone_keyword(self, bone: _Bone, ln: int, key: str, toks: list[str]) -> None:
        """One ``KEY values...`` line inside a bone's begin..end."""
        if key == "id":
            bone.id = " ".join(toks[1:]) or None
        elif key == "name":
            if len(toks) != 2:
                raise self.error(ln, f"name: expected one bone name, found {len(toks) - 1}")
            bone.name, bone.name_line = toks[1], ln
        elif key == "direction":
            bone.direction = self.numbers(ln, toks[1:], 3, "direction")
        elif key == "length":
            v = self.numbers(ln, toks[1:], 1, "length")[0]
            if v < 0:
                raise self.error(ln, f"length: expected a finite number >= 0, found {v}")
            bone.length = v
        elif key == "axis":
            if len(toks) != 5 or not _is_axis_order(toks[4]):
                raise self.error(
                    ln,
                    "axis: expected three angles and an order such as "
                    f"XYZ, found {' '.join(toks[1:])!r}",
                )
            bone.axis = self.numbers(ln, toks[1:4], 3, "axis")
            bone.axis_order = toks[4].upper()
        elif key == "dof":
            dofs = [t.lower() for t in toks[1:]]
            for t in dofs:
                if t not in DOF_CODE:
                    raise self.error(ln, f"dof: expected rx ry rz tx ty tz or l, found {t!r}")
            if len(set(dofs)) != len(dofs):
                raise self.error(ln, "dof: a dof is listed twice")
            bone.dofs, bone.dof_line = dofs, ln
        elif key == "limits":
            bone.limits_line = ln
            bone.limits += self.limit_values(ln, toks[1:], bone.name)
        else:
            self.warn(ln, f"bone {bone.name or '?'}: unknown keyword {toks[0]!r} ignored")

    def limit_values(self, ln: int, toks: list[str], name: str | None) -> list[float]:
        out = []
        for t in toks:
            v = parse_float(t)
            if v is None:
                raise self.error(
                    ln, f"limits of bone {name or '?'}: expected a number or inf, found {t!r}"
                )
            out.append(v)
        return out

    def parse_hierarchy(self, n: int) -> None:
        rows: list[tuple[int, list[str]]] = []
        started = False
        for ln, toks in self.section_lines():
            key = toks[0].lower()
            if not started:
                if key != "begin":
                    raise self.error(ln, f":hierarchy: expected 'begin', found {toks[0]!r}")
                started = True
                continue
            if key == "end" and len(toks) == 1:
                self.hier = rows
                self.pos += 1  # the generator has not moved past 'end' yet
                return
            rows.append((ln, toks))
        if not started:
            raise self.error(
                n,
                ":hierarchy: expected 'begin', found "
                + ("the next section" if self.pos < len(self.lines) else "end of file"),
            )
        raise self.error(
            self.last_line(),
            "expected 'end' closing :hierarchy, found "
            + ("the next section" if self.pos < len(self.lines) else "end of file (truncated?)"),
        )


def _check_bone(r: _Reader, b: _Bone, end_line: int) -> _Bone:
    """``b`` once its ``end`` is read: complete and consistent, or AsfError."""
    if b.name is None:
        raise r.error(end_line, f"bone begun at line {b.line} has no 'name'")
    if b.direction is None:
        raise r.error(end_line, f"bone {b.name!r} has no 'direction'")
    if b.length is None:
        raise r.error(end_line, f"bone {b.name!r} has no 'length'")
    if b.limits:
        if not b.dofs:
            raise r.error(b.limits_line, f"bone {b.name!r} has limits but no 'dof'")
        if len(b.limits) != 2 * len(b.dofs):
            raise r.error(
                b.limits_line,
                f"limits of bone {b.name!r}: expected {len(b.dofs)} (min max) "
                f"pairs for dof {' '.join(b.dofs)}, found {len(b.limits)} "
                "numbers",
            )
        for k in range(len(b.dofs)):
            lo, hi = b.limits[2 * k], b.limits[2 * k + 1]
            if lo == math.inf or hi == -math.inf:
                raise r.error(
                    b.limits_line,
                    f"limits of bone {b.name!r}: ({_num(lo)} {_num(hi)}) for {b.dofs[k]} "
                    "is empty (only the min may be -inf and only the max inf)",
                )
            if lo > hi:
                raise r.error(
                    b.limits_line,
                    f"limits of bone {b.name!r}: min {lo} is greater than max {hi} for {b.dofs[k]}",
                )
    return b


# assembling the skeleton from what the reader parsed -------------------------------------
def _build(r: _Reader) -> Skeleton:
    last = r.last_line()
    if r.root_line == 0:
        raise r.error(last, "expected a :root section, found end of file")
    if r.hier is None:
        raise r.error(last, "expected a :hierarchy section, found end of file")
    by_name: dict[str, int] = {}
    for i, b in enumerate(r.bones):
        k = b.name.lower()
        if k == "root" or k in by_name:
            first = r.root_line if k == "root" else r.bones[by_name[k]].name_line
            raise r.error(
                b.name_line, f"duplicate bone name {b.name!r} (first defined at line {first})"
            )
        by_name[k] = i
    parent, kids = _links(r, by_name)
    for i, b in enumerate(r.bones):
        if i not in parent:
            raise r.error(
                b.name_line,
                f"bone {b.name!r} has no parent in :hierarchy (line {r.hier_line})",
            )
    return _assemble(r, _breadth_first(r, kids), parent)


def _links(r: _Reader, by_name: dict[str, int]) -> tuple[dict[int, int], dict[int, list[int]]]:
    """(child -> parent, parent -> children) of the :hierarchy lines; -1 is the root."""
    parent: dict[int, int] = {}
    kids: dict[int, list[int]] = {-1: []}
    for ln, toks in r.hier:
        names = []
        for t in toks:
            k = t.lower()
            if k == "root":
                names.append(-1)
            elif k in by_name:
                names.append(by_name[k])
            else:
                raise r.error(ln, f":hierarchy: unknown bone {t!r} (not in :bonedata)")
        p = names[0]
        for c in names[1:]:
            if c == -1:
                raise r.error(ln, ":hierarchy: the root cannot be a child")
            if c in parent:
                old = "root" if parent[c] < 0 else r.bones[parent[c]].name
                raise r.error(
                    ln, f":hierarchy: bone {r.bones[c].name!r} already has parent {old!r}"
                )
            if c == p:
                raise r.error(ln, f":hierarchy: bone {r.bones[c].name!r} is its own parent")
            parent[c] = p
            kids.setdefault(p, []).append(c)
    return parent, kids


def _breadth_first(r: _Reader, kids: dict[int, list[int]]) -> list[int]:
    """The bones in breadth-first order from the root (-1 first)."""
    order = [-1]
    queue = deque([-1])
    while queue:
        p = queue.popleft()
        for c in kids.get(p, []):
            order.append(c)
            queue.append(c)
    if len(order) != len(r.bones) + 1:
        lost = sorted(set(range(len(r.bones))) - set(order))
        names = ", ".join(r.bones[i].name for i in lost)
        raise r.error(
            r.hier_line,
            f":hierarchy has a cycle: bones {names} are not connected to the root",
        )
    return order


def _bone_columns(r: _Reader, order: list[int], ang: float) -> dict:
    """Per bone in ``order`` (-1 the root): names, directions, lengths, axis angles
    (radians) and orders, dofs, ids; and per dof its limits (radians for rotations)."""
    root_order = r.root.get("order", ["tx", "ty", "tz", "rx", "ry", "rz"])
    if "order" not in r.root:
        r.warn(r.root_line, "root has no 'order': assuming TX TY TZ RX RY RZ")
    cols: dict[str, list] = {k: [] for k in ("names", "dirs", "lens", "axes", "orders", "dofs")}
    cols["ids"], cols["limits"] = [], []
    for src in order:
        if src < 0:
            row = ("root", [0.0, 0.0, 0.0], 0.0, [0.0, 0.0, 0.0], r.root.get("axis", "XYZ"))
            for k, v in zip(("names", "dirs", "lens", "axes", "orders"), row, strict=True):
                cols[k].append(v)
            cols["dofs"].append(tuple(root_order))
            cols["ids"].append(None)
            cols["limits"] += [[-math.inf, math.inf]] * len(root_order)
            continue
        b = r.bones[src]
        d = _unit(np.array(b.direction, dtype=np.float64))
        if not d.any() and b.length > 0:
            r.warn(b.line, f"bone {b.name!r} has a zero direction; it is drawn as a point")
        row = (b.name, d, b.length, [a * ang for a in b.axis], b.axis_order)
        for k, v in zip(("names", "dirs", "lens", "axes", "orders"), row, strict=True):
            cols[k].append(v)
        cols["dofs"].append(tuple(b.dofs))
        cols["ids"].append(b.id)
        for k, t in enumerate(b.dofs):
            lo, hi = (b.limits[2 * k], b.limits[2 * k + 1]) if b.limits else (-math.inf, math.inf)
            s = ang if t in ("rx", "ry", "rz") else 1.0
            cols["limits"].append([lo * s, hi * s])
    return cols


def _assemble(r: _Reader, order: list[int], parent_src: dict[int, int]) -> Skeleton:
    ang = math.pi / 180.0 if r.units["angle"] == "deg" else 1.0
    bfs_index = {src: i for i, src in enumerate(order)}
    cols = _bone_columns(r, order, ang)
    parents = [-1 if src < 0 else bfs_index[parent_src[src]] for src in order]
    file_order = tuple([0] + [bfs_index[i] for i in range(len(r.bones))])
    pos = r.root.get("position", [0.0, 0.0, 0.0])
    ori = [a * ang for a in r.root.get("orientation", [0.0, 0.0, 0.0])]
    return Skeleton(
        names=tuple(cols["names"]),
        parents=np.array(parents),
        directions=np.array(cols["dirs"]),
        lengths=np.array(cols["lens"]),
        axis_angles=np.array(cols["axes"]),
        axis_orders=tuple(cols["orders"]),
        dofs=tuple(cols["dofs"]),
        limits=np.array(cols["limits"], dtype=np.float64).reshape(-1, 2),
        root_position=np.array(pos),
        root_orientation=np.array(ori),
        root_axis_order=r.root.get("axis", "XYZ"),
        length_unit=r.units["length"],
        mass_unit=r.units["mass"],
        angle_unit=r.units["angle"],
        name=r.name,
        version=r.version,
        documentation="\n".join(r.doc),
        file_order=file_order,
        bone_ids=tuple(cols["ids"]),
        warnings=r.warnings,
        path=r.path,
    )


def _unit(d: np.ndarray) -> np.ndarray:
    """``d`` (3,) scaled to length 1 without overflow or underflow (1e308 or 1e-320
    components); zero stays zero. A vector already of length 1 within rounding is kept
    bit for bit, so a written and re-read skeleton has the same directions."""
    with np.errstate(over="ignore", under="ignore"):
        norm = float(np.linalg.norm(d))
    if abs(norm - 1.0) <= 1e-14:
        return d
    if not 1e-150 < norm < 1e150:
        big = float(np.max(np.abs(d)))
        if big == 0.0:
            return d
        d = d / big
        norm = float(np.linalg.norm(d))
    return d / norm


def _is_axis_order(tok: str) -> bool:
    return sorted(tok.lower()) == ["x", "y", "z"]


def parse_asf(text: str, path: str | Path | None = None) -> Skeleton:
    """Parse ASF text. ``path`` only names the source in errors and warnings."""
    return _Reader(path, text).parse()


def load_skeleton(path: str | Path) -> Skeleton:
    """Read an ASF file. Raises :class:`AsfError` (file:line: message) on bad input;
    legal but odd content loads, with messages in ``skeleton.warnings``."""
    try:
        text = read_text(path)
    except OSError as exc:
        raise AsfError(f"cannot read file: {exc.strerror or exc}", path) from None
    return parse_asf(text, path)


# ----- writer -------------------------------------------------------------------------
def _num(v: float) -> str:
    return number_text(v)


def _deg(values, unit: str) -> list[str]:
    """Texts of angles kept in radians, written in ``unit``."""
    return texts(values, unit == "deg")


def format_asf(sk: Skeleton, angle_unit: str | None = None) -> str:
    """ASF text of a skeleton (LF line ends), in ``angle_unit`` (default: the skeleton's)."""
    unit = angle_unit or sk.angle_unit
    if unit not in ("deg", "rad"):
        raise InputError(f"angle unit must be 'deg' or 'rad', got {unit!r}")
    out = ["# ASF written by ikviewer", f":version {sk.version or '1.10'}"]
    if sk.name:
        out.append(f":name {sk.name}")
    out += [
        ":units",
        f"  mass {_num(sk.mass_unit)}",
        f"  length {_num(sk.length_unit)}",
        f"  angle {unit}",
    ]
    if sk.documentation:
        out.append(":documentation")
        out += [f"  {line}" for line in sk.documentation.splitlines()]
    out += [
        ":root",
        "  order " + " ".join(t.upper() for t in sk.dofs[0]),
        f"  axis {sk.root_axis_order}",
        "  position " + " ".join(_num(v) for v in sk.root_position),
        "  orientation " + " ".join(_deg(sk.root_orientation, unit)),
        ":bonedata",
    ]
    for n, i in enumerate(sk.file_order[1:], start=1):
        out.append("  begin")
        out.append(f"    id {sk.bone_ids[i] or n}")
        out.append(f"    name {sk.names[i]}")
        out.append("    direction " + " ".join(_num(v) for v in sk.directions[i]))
        out.append(f"    length {_num(sk.lengths[i])}")
        out.append("    axis " + " ".join(_deg(sk.axis_angles[i], unit)) + f" {sk.axis_orders[i]}")
        if sk.dofs[i]:
            out.append("    dof " + " ".join(sk.dofs[i]))
            lims = sk.limits[sk.dof_slice(i)]
            rot = np.array([[t in ("rx", "ry", "rz")] * 2 for t in sk.dofs[i]])
            txt = texts(lims, rot & (unit == "deg"))
            rows = [f"({txt[2 * k]} {txt[2 * k + 1]})" for k in range(len(sk.dofs[i]))]
            if not np.all(np.isinf(lims)):
                out.append("    limits " + rows[0])
                out += [f"           {r}" for r in rows[1:]]
        out.append("  end")
    out += [":hierarchy", "  begin"]
    for i in range(sk.n_bones):
        if sk.children[i]:
            names = [sk.names[i]] + [sk.names[c] for c in sk.children[i]]
            out.append("    " + " ".join(names))
    out.append("  end")
    return "\n".join(out) + "\n"


def save_skeleton(skeleton: Skeleton, path: str | Path, angle_unit: str | None = None) -> None:
    """Write ``skeleton`` to ``path`` as ASF, atomically."""
    from .files import write_atomic

    write_atomic(path, format_asf(skeleton, angle_unit))
