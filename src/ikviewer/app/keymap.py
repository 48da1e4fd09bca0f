"""The one table of key bindings and mouse controls. It drives the key handling, the menu
shortcuts, Help > Controls and docs/controls.md (a test checks the doc against it): a new
binding is one row here plus the action it names (``ViewerApp.actions``)."""

from __future__ import annotations

import functools
from dataclasses import dataclass


@dataclass(frozen=True)
class Binding:
    """``chords``: e.g. ``("Ctrl+Shift+Z", "Ctrl+Y")``; ``action``: a name of
    ``ViewerApp.actions``; ``help``: what it does; ``repeat``: held keys repeat;
    ``always``: also while a widget has the keyboard (Ctrl chords)."""

    chords: tuple[str, ...]
    action: str
    help: str
    repeat: bool = False
    always: bool = False


KEYMAP: tuple[Binding, ...] = (
    Binding(("F",), "frame", "frame the skeleton and the ball in the free part of the view"),
    Binding(("Home", "R"), "reset_view", "reset the view (3/4 front view of the last framing)"),
    Binding(("Space",), "play", "play / pause"),
    Binding(("LeftArrow",), "prev_frame", "previous frame (pauses)", repeat=True),
    Binding(("RightArrow",), "next_frame", "next frame (pauses)", repeat=True),
    Binding(
        ("Ctrl+Z",),
        "undo",
        "undo the last target move, pose, effector or timeline edit",
        always=True,
    ),
    Binding(("Ctrl+Shift+Z", "Ctrl+Y"), "redo", "redo", always=True),
    Binding(
        ("Ctrl+O",), "open", "open a skeleton (.asf), a motion (.amc) or both (.bvh)", always=True
    ),
    Binding(
        ("Ctrl+S",), "save_pose", "save the current pose as a one-frame AMC or BVH", always=True
    ),
    Binding(
        ("Ctrl+Shift+S",), "save_motion", "save the whole motion with IK as AMC or BVH", always=True
    ),
    Binding(
        ("K",),
        "set_key",
        "keyframe the selected clip constraint here (at its effector's goal, else the ball)",
    ),
    Binding(("Shift+Delete",), "delete_constraint", "delete the selected clip constraint"),
    Binding(("F12",), "screenshot", "save a PNG screenshot of the 3D view"),
    Binding(("Ctrl+Q",), "quit", "quit", always=True),
    Binding(("Escape",), "escape", "close an open menu, else dismiss the error banner"),
    Binding(
        ("E",), "effector_mode", "add-effector mode on/off: a click on a bone adds an effector"
    ),
    Binding(("P",), "pin", "pin the bone under the mouse where it is (else the selected effector)"),
    Binding(("Delete",), "remove_effector", "remove the selected effector"),
    Binding(("T",), "gizmo_rotate", "gizmo: turn the selected effector's orientation / move it"),
    Binding(("L",), "gizmo_local", "gizmo rotation about the bone's own axes / the world's"),
)

#: the mouse in the 3D view (no table drives them but this text: input.py does)
MOUSE: tuple[tuple[str, str], ...] = (
    ("Left drag on the ball", "move the IK target in the plane facing the camera"),
    ("Shift + left drag on the ball", "move it along the line of sight (up: away)"),
    ("Hold X, Y or Z + left drag on the ball", "move it along that world axis only"),
    ("Left drag on a gizmo arrow or square", "move the target along that axis or plane"),
    ("Left drag elsewhere", "orbit the camera around its pivot"),
    ("Right or middle drag", "pan"),
    ("Wheel", "zoom toward the point under the cursor"),
    ("Hover a bone", "show its name and degrees of freedom"),
    ("Ctrl + click on a bone", "make it the chain's start bone"),
    ("Alt + click on a bone", "make it the chain's end bone (the end effector)"),
    ("Shift + click on a bone (or click, in add-effector mode)", "add an effector on it"),
    ("Left drag on an effector's ball", "select it and move its goal (all effectors re-solve)"),
    ("Left drag on a gizmo ring (rotate mode, T)", "turn the selected effector's orientation"),
    ("Drop a file on the window", "open it, as File > Open does"),
)

_MODS = ("Ctrl", "Shift", "Alt")


@functools.cache
def parse_chord(chord: str) -> tuple[frozenset[str], str]:
    """``"Ctrl+Shift+Z"`` -> ({"Ctrl", "Shift"}, "Z")."""
    *mods, key = chord.split("+")
    bad = [m for m in mods if m not in _MODS]
    if bad or not key:
        raise ValueError(f"bad chord {chord!r}")
    return frozenset(mods), key


def display(chord: str) -> str:
    """How a chord is written in menus and help: arrows and Escape spelled shortly."""
    names = {"LeftArrow": "Left", "RightArrow": "Right", "Escape": "Esc"}
    mods, key = parse_chord(chord)
    return "+".join([m for m in _MODS if m in mods] + [names.get(key, key)])


def shortcut(action: str) -> str:
    """The menu shortcut text of ``action`` (its first chord), "" when it has none."""
    for b in KEYMAP:
        if b.action == action:
            return display(b.chords[0])
    return ""


def matches(chord: str, key: str, mods: frozenset[str]) -> bool:
    """Whether pressing ``key`` with exactly ``mods`` held is ``chord``."""
    want_mods, want_key = parse_chord(chord)
    return want_key == key and want_mods == mods


def actions_for(key: str, mods: frozenset[str], typing: bool = False) -> list[Binding]:
    """The bindings a press of ``key`` with ``mods`` triggers (``typing``: a widget has
    the keyboard, only ``always`` bindings count)."""
    return [
        b
        for b in KEYMAP
        if (b.always or not typing) and any(matches(c, key, mods) for c in b.chords)
    ]


def key_rows() -> list[tuple[str, str]]:
    """(keys, what they do) for Help > Controls and the docs."""
    return [(" or ".join(display(c) for c in b.chords), b.help) for b in KEYMAP]


def mouse_table() -> str:
    """The mouse table of docs/controls.md, as Markdown."""
    rows = ["| Input | Action |", "| --- | --- |"] + [f"| {k} | {v} |" for k, v in MOUSE]
    return "\n".join(rows) + "\n"


def key_table() -> str:
    """The key table of docs/controls.md, as Markdown."""
    rows = ["| Key | Action |", "| --- | --- |"] + [f"| {k} | {v} |" for k, v in key_rows()]
    return "\n".join(rows) + "\n"
