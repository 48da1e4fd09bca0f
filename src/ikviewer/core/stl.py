"""STL triangle meshes, binary and ASCII, read with numpy.

A small reader of our own rather than a library: the format is two layouts of a flat list
of triangles (binary: an 80-byte header, a uint32 count, 50 bytes per triangle; ASCII:
``facet ... vertex x y z ... endfacet``), which numpy reads in a few lines and at memory
speed; the libraries (numpy-stl, trimesh) bring dependencies and features the viewer does
not use. Binary files may begin with the word ``solid`` too: the size decides.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import RobotError
from .lexer import read_bytes

_VERTEX = re.compile(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)")


def parse_stl(data: bytes, path: str | Path | None = None) -> np.ndarray:
    """(T, 3, 3) float32 triangle corners (file units) of STL bytes; RobotError if bad."""
    if len(data) >= 84:
        n = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
        if len(data) == 84 + 50 * n:
            rec = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
            tri = np.frombuffer(data, dtype=rec, count=n, offset=84)["v"].astype(np.float32)
            return _finite(tri, path)
    head = data[:512].lstrip()
    if not head.lower().startswith(b"solid"):
        raise RobotError(
            f"not an STL mesh: {len(data)} bytes, neither 84 + 50 x count (binary) nor "
            "text starting with 'solid'",
            path,
        )
    found = _VERTEX.findall(data)
    if len(found) % 3:
        raise RobotError(f"ASCII STL: {len(found)} vertices, not a multiple of 3", path)
    try:
        tri = np.array(found, dtype=np.float64).reshape(-1, 3, 3).astype(np.float32)
    except ValueError:
        msg = "ASCII STL: a vertex holds something other than 3 numbers"
        raise RobotError(msg, path) from None
    return _finite(tri, path)


def _finite(tri: np.ndarray, path) -> np.ndarray:
    if not np.all(np.isfinite(tri)):
        raise RobotError("the mesh holds NaN or infinite coordinates", path)
    return tri


def load_stl(path: str | Path) -> np.ndarray:
    """(T, 3, 3) float32 triangles of an STL file; RobotError naming the file if bad."""
    try:
        data = read_bytes(path)
    except OSError as e:
        raise RobotError(f"cannot read the mesh: {e.strerror or e}", path) from None
    return parse_stl(data, path)
