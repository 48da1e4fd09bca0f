"""Find the runnable examples in README.md and docs/*.md.

Three forms count as examples:

- a fenced ``console`` block: lines ``$ ikviewer ...`` (continued over lines ending in a
  backslash) each followed by the output it prints; a line ``...`` in the output stands
  for any lines (doctest's ellipsis), and ``...`` inside a line for any text;
- a fenced ``python`` block: run as a script; when the next fenced block is an
  ``output`` block, what the script prints must match it (ellipsis as above);
- an inline code span that starts with ``ikviewer ``, names a file and no
  placeholder (no upper-case file names such as ``SKELETON.asf``, no ``[``): run, it
  must exit 0.

Fences without a language (synopses with placeholders) are not examples.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

_FENCE = re.compile(r"^```(\w*)\s*$")
_INLINE = re.compile(r"`(ikviewer [^`]+)`")
_FILE = re.compile(r"\S\.(asf|amc|bvh|json|png)\b", re.I)
_PLACEHOLDER = re.compile(r"\[|\b[A-Z][A-Z_]*\.[a-zA-Z]+\b|\bN\b|\.\.\.|\|")


@dataclass
class Example:
    """One example: where it is, what kind, the text to run, the output it shows."""

    path: Path
    line: int  # 1-based line of the example's first line
    kind: str  # "console", "python" or "inline"
    commands: list[tuple[str, str]] = field(default_factory=list)  # (command, shown output)
    code: str = ""
    output: str | None = None

    @property
    def id(self) -> str:
        return f"{self.path.name}:{self.line}"


def _blocks(text: str) -> list[tuple[int, str, list[str]]]:
    """(1-based line of the first content line, language, content lines) per fence."""
    out: list[tuple[int, str, list[str]]] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if m is None:
            i += 1
            continue
        lang, start, body = m.group(1), i + 2, []
        i += 1
        while i < len(lines) and not lines[i].startswith("```"):
            body.append(lines[i])
            i += 1
        out.append((start, lang, body))
        i += 1
    return out


def _console(path: Path, line: int, body: list[str]) -> Example:
    ex = Example(path, line, "console")
    joining = False
    for text in body:
        if joining:  # a command continued with a backslash
            cmd, shown = ex.commands[-1]
            ex.commands[-1] = (cmd[:-1].rstrip() + " " + text.strip(), shown)
            joining = text.rstrip().endswith("\\")
        elif text.startswith("$ "):
            ex.commands.append((text[2:].strip(), ""))
            joining = text.rstrip().endswith("\\")
        elif ex.commands:
            cmd, shown = ex.commands[-1]
            ex.commands[-1] = (cmd, shown + text + "\n")
    return ex


def _inline(path: Path, text: str) -> list[Example]:
    found = []
    fenced = [(m.start(), m.end()) for m in re.finditer(r"^```.*?^```", text, flags=re.S | re.M)]
    # a span may be wrapped over two lines: match on the text with single breaks as spaces
    flat = re.sub(r"\n(?!\n)", " ", text)
    for m in _INLINE.finditer(flat):
        if any(a <= m.start() < b for a, b in fenced):
            continue
        cmd = " ".join(m.group(1).split())
        # `ikviewer solve --preset natural` in prose names an option; an example names a file
        if not _FILE.search(cmd) or _PLACEHOLDER.search(cmd):
            continue
        line = text.count("\n", 0, m.start()) + 1
        found.append(Example(path, line, "inline", commands=[(cmd, "")]))
    return found


def examples_in(path: Path) -> list[Example]:
    """Every runnable example of one Markdown file, in the order they appear."""
    text = path.read_text(encoding="utf-8")
    found: list[Example] = []
    blocks = _blocks(text)
    for k, (line, lang, body) in enumerate(blocks):
        if lang == "console":
            found.append(_console(path, line, body))
        elif lang == "python":
            ex = Example(path, line, "python", code="\n".join(body) + "\n")
            if k + 1 < len(blocks) and blocks[k + 1][1] == "output":
                ex.output = "\n".join(blocks[k + 1][2]) + "\n"
            found.append(ex)
    found.extend(_inline(path, text))
    return found


def matches(shown: str, printed: str) -> bool:
    """Whether ``printed`` fits ``shown``: a ``...`` line stands for any lines, ``...``
    inside a line for any text; trailing spaces are ignored."""
    pattern = []
    for text in shown.rstrip("\n").splitlines():
        text = text.rstrip()
        if text == "...":
            pattern.append(r"(?:.*\n)*?")
            continue
        parts = [re.escape(p) for p in text.split("...")]
        pattern.append(".*?".join(parts) + r"[ \t]*\n")
    rx = "".join(pattern)
    body = "\n".join(t.rstrip() for t in printed.rstrip("\n").splitlines()) + "\n"
    return re.fullmatch(rx, body) is not None
