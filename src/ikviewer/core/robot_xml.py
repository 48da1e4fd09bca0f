"""XML plumbing shared by the MJCF and URDF readers: parsing with line numbers, numbers.

Every failure becomes a :class:`~ikviewer.errors.RobotError` naming the file, the line and
the element.
"""

from __future__ import annotations

import weakref
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path
from xml.parsers import expat

import numpy as np

from ..errors import RobotError
from .lexer import read_bytes

_LINES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_PATHS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _parse_text(data: bytes, path: Path) -> ET.Element:
    builder = ET.TreeBuilder()
    parser = expat.ParserCreate()
    stack: list[ET.Element] = []

    def start(tag, attrs):
        el = builder.start(tag, attrs)
        _LINES[el] = parser.CurrentLineNumber
        _PATHS[el] = str(path)
        stack.append(el)

    def end(tag):
        builder.end(tag)
        stack.pop()

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(data, True)
    except expat.ExpatError as e:
        msg = f"not well-formed XML: {expat.ErrorString(e.code)}"
        raise RobotError(msg, path, e.lineno) from None
    return builder.close()


def parse_xml(path: Path, include: bool = False) -> ET.Element:
    """The root element of ``path``; with ``include``, MJCF ``<include file>`` elements
    are replaced by the included file's children (relative to ``path``'s folder)."""
    try:
        data = read_bytes(path)
    except OSError as e:
        raise RobotError(f"cannot read: {e.strerror or e}", path) from None
    root = _parse_text(data, path)
    if include:
        _expand(root, path.parent, [path.resolve()])
    return root


def _expand(el: ET.Element, base: Path, seen: list[Path]) -> None:
    for i, child in enumerate(list(el)):
        if child.tag != "include":
            _expand(child, base, seen)
            continue
        file = child.get("file")
        if not file:
            raise error(child, "an <include> needs a file attribute")
        p = (base / file).resolve()
        if p in seen:
            raise error(child, f"{file} includes itself")
        sub = parse_xml(p)
        _expand(sub, base, seen + [p])
        el.remove(child)
        for k, grand in enumerate(list(sub)):
            el.insert(i + k, grand)


def where(el: ET.Element) -> str:
    """``"<tag name="...">: "`` naming an element for a message."""
    name = el.get("name")
    return f"<{el.tag}{f' name={name!r}' if name else ''}>: "


def error(el: ET.Element, msg: str) -> RobotError:
    """A RobotError at ``el``'s file and line."""
    return RobotError(f"{where(el)}{msg}", _PATHS.get(el), _LINES.get(el))


def floats(text: str, n: int | None, fail: Callable[[str], Exception]) -> np.ndarray:
    """``n`` (or any number if None) finite numbers from a space-separated text."""
    try:
        v = np.array([float(t) for t in text.split()], dtype=np.float64)
    except ValueError:
        raise fail(f"expected numbers, got {text!r}") from None
    if n is not None and v.size != n:
        raise fail(f"expected {n} numbers, got {v.size} ({text!r})")
    if not np.all(np.isfinite(v)):
        raise fail(f"numbers must be finite, got {text!r}")
    return v
