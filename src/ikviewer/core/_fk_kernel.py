"""The entry point of ``forward_kinematics``: FK of frames into one output buffer (four
arguments to cross into compiled code instead of six). The FK itself is
``_kernels.fk_frames``, so the numbers are the same; one pose and a whole clip enter
through the same compiled function (one cached kernel to load)."""

from __future__ import annotations

import numba as nb

from ._kernels import fk_frames


@nb.njit(cache=True)
def fk_into(values, iw, fp, buf):
    """FK of the frames ``values`` (F, D) into buf (15 F B,): the world rotations
    (F, B, 3, 3), then each bone's start and end (F, B, 2, 3). ``iw`` = [B, D, ip (B x 3),
    kind (D)] and ``fp`` (B, 16) as for ``fk_frames`` (``fk.py`` packs them). Returns
    False (nothing written) if a value is NaN or infinite."""
    b = iw[0]
    d = iw[1]
    nf = values.shape[0]
    ip = iw[2 : 2 + 3 * b].reshape(b, 3)
    kind = iw[2 + 3 * b : 2 + 3 * b + d]
    rot = buf[: 9 * b * nf].reshape(nf, b, 3, 3)
    pos = buf[9 * b * nf : 15 * b * nf].reshape(nf, b, 2, 3)
    return fk_frames(values, ip, fp, kind, rot, pos)
