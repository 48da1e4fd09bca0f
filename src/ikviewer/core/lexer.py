"""Shared lexing of Acclaim files: bytes -> numbered token lines.

``#`` starts a comment; commas and parentheses are whitespace; LF or CRLF line ends;
UTF-8 with a Latin-1 fallback.
"""

from __future__ import annotations

import math
from pathlib import Path

_SEPARATORS = str.maketrans({",": " ", "(": " ", ")": " "})


def read_text(path: str | Path) -> str:
    """The file's text: UTF-8, or Latin-1 where it is not valid UTF-8 (never fails)."""
    data = Path(path).read_bytes()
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
