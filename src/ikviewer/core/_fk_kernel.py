"""FK of one pose into one output buffer: the entry point of ``forward_kinematics`` for a
single pose (four arguments to cross into compiled code instead of six, no reshape in
Python). The FK itself is ``_kernels.fk_frames``, so the numbers are the same."""

from __future__ import annotations

import numba as nb
import numpy as np

from ._kernels import fk_frames


@nb.njit(cache=True)
def fk_one(q, iw, fp, buf):
    """FK of the pose q (D,) into buf (15 B,): the world rotations (B, 3, 3), then each
    bone's start and end (B, 2, 3). ``iw`` = [B, D, ip (B x 3), kind (D)] and ``fp``
    (B, 16) as for ``fk_frames`` (see ``pack_ints``). Returns False (nothing written) if
    q holds a NaN or infinite value."""
    b = iw[0]
    d = iw[1]
    ip = iw[2 : 2 + 3 * b].reshape(b, 3)
    kind = iw[2 + 3 * b : 2 + 3 * b + d]
    rot = buf[: 9 * b].reshape(1, b, 3, 3)
    pos = buf[9 * b : 15 * b].reshape(1, b, 2, 3)
    return fk_frames(q.reshape(1, d), ip, fp, kind, rot, pos)


def pack_ints(ip: np.ndarray, kind: np.ndarray) -> np.ndarray:
    """``iw`` of :func:`fk_one` from the skeleton's packed ``ip`` (B, 3) and ``kind`` (D,)."""
    return np.concatenate([[ip.shape[0], kind.size], ip.ravel(), kind]).astype(np.int64)
