"""Fuzzing clip constraint documents: every mutant either parses (and, when ``edit``
accepts it for the motion, solves to finite values) or raises ConstraintsError naming the
file and the field. Bounded for CI by ``IKVIEWER_FUZZ_EXAMPLES`` (default 120 per test,
documents are cut to 20 frames); run long with e.g. ``IKVIEWER_FUZZ_EXAMPLES=3000 pytest
tests/test_hardening_clip.py``.
"""

from __future__ import annotations

import copy
import json
import os
import re

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from conftest import ASSETS_DIR  # noqa: E402
from hypothesis import event, given, seed  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from test_fuzz_readers import FUZZ, mutants  # noqa: E402

import ikviewer as ik  # noqa: E402
from ikviewer.core.clip import parse_constraints, solve_clip  # noqa: E402
from ikviewer.core.clip.jsonio import check_frames  # noqa: E402
from ikviewer.errors import ConstraintsError  # noqa: E402

#: the seed of the fuzz run (IKVIEWER_FUZZ_SEED; a long run may take others)
SEED = int(os.environ.get("IKVIEWER_FUZZ_SEED", "19"))

SK, MO = ik.load_files(ASSETS_DIR / "default.asf", ASSETS_DIR / "wave.amc")
VALUES = MO.values[:20]
BASE = {
    "format": "ikviewer-constraints",
    "version": 1,
    "motion": "wave.amc",
    "constraints": [
        {"bone": "lhand", "kind": "pin", "frames": [2, 8], "blend_in": 2, "blend_out": 3,
         "hold": "fixed", "position": [1.5, 18.0, -3.0], "orientation": [0, 90, 0],
         "orient": True},
        {"bone": "rhand", "kind": "goal", "frames": [10, 16], "hold": "keyframes",
         "keys": [{"frame": 10, "position": [1, 20, 5]},
                  {"frame": 16, "position": [4, 22, 5], "orientation": [0, 0, 45]}]},
        {"bone": "head", "frames": [0, 5], "hold": "follow", "offset": [0, 0.5, 0]},
    ],
}  # fmt: skip
ODD_VALUES = [
    None, True, 0, -1, 1.5, 10**250, -(10**250), 1e308, float("nan"), float("inf"), "",
    "lhand", "pin", "keyframes", "follow", "fixed", [], [0], [0, 1], [1, 0], [0, 10**30],
    [0, 0, 0], [1e300, 0, 0], [float("nan"), 0, 0], {}, {"frame": 0}, [[0, 0, 0]] * 3,
    "x" * 1000, 19, 20, 21,
]  # fmt: skip


def _paths(node, prefix=()):
    """Every (path to a value) in the document tree."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


PATHS = [p for p in _paths(BASE) if p]
#: how a message names the field it is about
FIELD = re.compile(
    r"(constraints(\[\d+\])?(\..*?)?: |format: |version: |unknown field |not valid JSON"
    r"|expected a JSON object)"
)


@st.composite
def documents(draw) -> str:
    """BASE with 1-4 values replaced, fields deleted or added; or its JSON text mutated."""
    if draw(st.booleans()):
        return draw(mutants(json.dumps(BASE, indent=1)))
    doc = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 4))):
        path = draw(st.sampled_from(PATHS))
        parent = doc
        try:
            for k in path[:-1]:
                parent = parent[k]
            kind = draw(st.sampled_from(["replace", "delete", "add"]))
            if kind == "replace":
                parent[path[-1]] = copy.deepcopy(draw(st.sampled_from(ODD_VALUES)))
            elif kind == "delete":
                del parent[path[-1]]
            elif isinstance(parent, dict):
                key = draw(st.sampled_from(["extra", "frames", "keys", "kind"]))
                parent[key] = copy.deepcopy(draw(st.sampled_from(ODD_VALUES)))
            else:
                parent.append(copy.deepcopy(draw(st.sampled_from(ODD_VALUES))))
        except (KeyError, IndexError, TypeError, AttributeError):
            continue  # the path is gone after an earlier edit
    return json.dumps(doc)


@FUZZ
@seed(SEED)
@given(text=documents())
def test_every_fuzzed_document_works_or_is_an_error_naming_the_file_and_the_field(text):
    try:
        cons = parse_constraints(text, SK, "c.json")
        check_frames(cons, VALUES.shape[0], "c.json")
    except ConstraintsError as err:
        assert err.path == "c.json" and FIELD.match(err.message), str(err)
        event("refused: ConstraintsError")
        return
    event("parsed and solved")
    edit = solve_clip(SK, VALUES, cons)
    assert np.isfinite(edit.values).all()
