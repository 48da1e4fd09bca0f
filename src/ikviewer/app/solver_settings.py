"""The panel's solver settings on an :class:`AppState`: named presets of
``core.options.PRESETS``, the per-frame iteration budget, IK on/off. (Single options go
through ``AppState.set_options``.)"""

from __future__ import annotations

from ..core.options import PRESETS
from ..errors import InputError


def apply_preset(state, name: str) -> None:
    """Use the named preset of ``core.options.PRESETS``; solving resumes."""
    if name not in PRESETS:
        raise InputError(f"preset must be one of {', '.join(PRESETS)}, got {name!r}")
    o = PRESETS[name]
    state.set_options(**{f: getattr(o, f) for f in o.__dataclass_fields__})


def preset_name(state) -> str:
    """The name of the preset the state's options equal, else ``"custom"``."""
    return next((n for n, o in PRESETS.items() if o == state.options), "custom")


def set_iterations_per_frame(state, n: int) -> None:
    """The viewer's iteration budget per frame (>= 1): ``max_iterations`` of each frame."""
    state.iterations_per_frame = max(1, int(n))
    state.touch()


def set_ik_enabled(state, on: bool) -> None:
    state.ik_enabled = bool(on)
    state.touch()
