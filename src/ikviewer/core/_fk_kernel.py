"""The entry point of ``forward_kinematics``: FK of frames into one output buffer (four
arguments to cross into compiled code instead of six). The FK of each bone is
``_kernels.bone_step``, as in every kernel, so the numbers are the same; one pose and a
whole clip enter through the same compiled function (one cached kernel to load)."""

from __future__ import annotations

import numba as nb

from ._kernels import fk_frames


@nb.njit(cache=True, _nrt=False)
def fk_into(values, iw, fp, buf):
    """FK of the frames ``values`` (F D,: F frames of D values, one after the other) into
    buf (15 F B + 18 + 2 D,: ``fk.py`` sizes it, F follows from its size): the world
    rotations (F, B, 3, 3), then each bone's start and end (F, B, 2, 3), then scratch.
    ``iw`` = [B, D, ip (B x 3), kind (D)] and ``fp`` (B, 16) as for ``fk_frames``
    (``fk.py`` packs them). Returns False (nothing written) if a value is NaN or
    infinite. Compiled without numba's reference counting (``_nrt=False``): it allocates
    nothing, every array is a view of the caller's."""
    b = iw[0]
    d = iw[1]
    nf = (buf.shape[0] - 18 - 2 * d) // (15 * b)
    ip = iw[2 : 2 + 3 * b].reshape(b, 3)
    kind = iw[2 + 3 * b : 2 + 3 * b + d]
    o = 15 * b * nf
    rot = buf[: 9 * b * nf].reshape(nf, b, 3, 3)
    pos = buf[9 * b * nf : o].reshape(nf, b, 2, 3)
    m = buf[o : o + 9].reshape(3, 3)
    a = buf[o + 9 : o + 18].reshape(3, 3)
    cs = buf[o + 18 : o + 18 + 2 * d].reshape(d, 2)
    return fk_frames(values.reshape(nf, d), ip, fp, kind, rot, pos, m, a, cs)
