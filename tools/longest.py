"""Print the longest classes and functions (lines, first to last line of the definition,
docstring and comments included) under the given folders.

    python tools/longest.py [FOLDER ...] [--top N]

Default folders: src/ikviewer/app and src/ikviewer/render. Exits 1 when a class is over
``--max-class`` lines or a function over ``--max-function`` (defaults 300 and 60).
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = ("src/ikviewer/app", "src/ikviewer/render")


def definitions(path: Path):
    """(kind, qualified name, lines) of every class and function in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))

    def walk(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
                kind = "class" if isinstance(child, ast.ClassDef) else "function"
                name = f"{prefix}{child.name}"
                yield kind, name, child.end_lineno - child.lineno + 1
                yield from walk(child, name + ".")

    yield from walk(tree, "")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="*", default=list(DEFAULT))
    ap.add_argument("--top", type=int, default=8)
    ap.add_argument("--max-class", type=int, default=300)
    ap.add_argument("--max-function", type=int, default=60)
    args = ap.parse_args(argv)
    found = {"class": [], "function": []}
    for folder in args.folders:
        base = Path(folder) if Path(folder).is_absolute() else ROOT / folder
        for path in sorted(base.rglob("*.py")):
            for kind, name, n in definitions(path):
                shown = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
                found[kind].append((n, f"{shown}:{name}"))
    limits = {"class": args.max_class, "function": args.max_function}
    over = 0
    for kind in ("class", "function"):
        rows = sorted(found[kind], reverse=True)
        print(f"longest {kind}es (limit {limits[kind]} lines):".replace("functiones", "functions"))
        for n, where in rows[: args.top]:
            flag = "  OVER" if n > limits[kind] else ""
            print(f"  {n:5d}  {where}{flag}")
        over += sum(1 for n, _ in rows if n > limits[kind])
    return 1 if over else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BrokenPipeError:  # piped into head
        sys.exit(0)
