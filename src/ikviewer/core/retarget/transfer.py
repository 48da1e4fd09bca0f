"""The transfer: a source take's rotations and root path put onto the target, every frame
at once (numpy over frames, one bone at a time from the root outward).

Rotations follow :mod:`.rest`. The root's path is scaled by ``scale`` (the ratio of hip
heights): horizontally about its place in the first frame, vertically about the floor;
``in_place`` holds it horizontally where the first frame has it. The floor (the lowest
point of the feet in their contacts) is put where the source's is by
:func:`keep_floor`.
"""

from __future__ import annotations

import numpy as np

from ..fk import FKResult
from ..skeleton import Skeleton
from .rest import Pair, rest_rotations


def _rotation_axes(sk: Skeleton, bone: int) -> tuple[tuple[int, ...], np.ndarray]:
    """The bone's rotation axes in dof order and their pose indices."""
    sl = sk.dof_slice(bone)
    kinds = sk.dof_kind[sl]
    idx = np.arange(sl.start, sl.stop)[kinds < 3]
    return tuple(int(k) for k in kinds[kinds < 3]), idx


def transfer_rotations(
    source: Skeleton, src_values: np.ndarray, src_fk: FKResult, target: Skeleton, pairs: list[Pair]
) -> np.ndarray:
    """(F, Dt) target values with every rotation dof set (see :mod:`.rest`), the other
    dofs zero. ``src_values``: (F, Ds); ``src_fk``: its FK (rotations (F, Bs, 3, 3))."""
    from . import _kernel

    nf, bt = src_values.shape[0], target.n_bones
    g0s, g0t = rest_rotations(source), rest_rotations(target)
    driver = np.full(bt, -1, dtype=np.int64)
    left = np.zeros((bt, 3, 3))
    for p in pairs:
        driver[p.target] = p.source
        left[p.target] = g0s[p.source].T @ p.align @ g0t[p.target]
    cpc = np.stack([np.eye(3)] + [
        target.frames[int(target.parents[b])].T @ target.frames[b] for b in range(1, bt)
    ])  # fmt: skip
    naxes = np.zeros(bt, dtype=np.int64)
    axes = np.zeros((bt, 3), dtype=np.int64)
    didx = np.zeros((bt, 3), dtype=np.int64)
    refidx = np.full((bt, 3), -1, dtype=np.int64)
    for b in range(bt):
        ax, idx = _rotation_axes(target, b)
        ax, idx = ax[:3], idx[:3]
        naxes[b] = len(ax)
        axes[b, : len(ax)] = ax
        didx[b, : len(ax)] = idx
        if driver[b] >= 0:
            sa, si = _rotation_axes(source, int(driver[b]))
            if sa[:3] == ax:
                refidx[b, : len(ax)] = si[:3]
    out = np.zeros((nf, target.n_dofs))
    _kernel.transfer_frames(
        np.ascontiguousarray(src_fk.rotations), np.ascontiguousarray(src_values), driver, left,
        np.maximum(target.parents, 0), cpc, target.root_frame, naxes, axes, didx, refidx, out,
    )  # fmt: skip
    return out


def root_path(
    src_root: np.ndarray, scale: float, floor: float, in_place: bool = False
) -> np.ndarray:
    """(F, 3) the target root's world position from the source's (F, 3): scaled about the
    first frame horizontally (held there with ``in_place``) and about ``floor``
    vertically."""
    out = np.empty_like(src_root)
    first = src_root[0]
    for c in (0, 2):
        out[:, c] = first[c] if in_place else first[c] + scale * (src_root[:, c] - first[c])
    out[:, 1] = floor + scale * (src_root[:, 1] - floor)
    return out


def set_root_position(target: Skeleton, values: np.ndarray, world: np.ndarray) -> None:
    """Write the root translation dofs of ``values`` (F, Dt) so the root sits at
    ``world`` (F, 3) (root translations are in world axes, added to ``root_position``)."""
    sl = target.dof_slice(0)
    for d in range(sl.start, sl.stop):
        k = int(target.dof_kind[d])
        if 3 <= k <= 5:
            values[:, d] = world[:, k - 3] - target.root_position[k - 3]


def lowest_point(ends: np.ndarray, sk: Skeleton, contacts) -> float | None:
    """The lowest height of a contact bone's end point over its contact's frames, or None
    without contacts. ``ends``: (F, B, 3)."""
    lows = [float(ends[c.start : c.end + 1, sk.bone_index(c.bone), 1].min()) for c in contacts]
    return min(lows) if lows else None
