"""Forward kinematics: world rotation, start and end point of every bone.

Formulas (``docs/conventions.md``): the root has ``G = M_root @ O`` and start = end =
``position + t``; bone i with parent p has ``G_i = G_p @ C_p^-1 @ C_i @ M_i``, start
``s_i = e_p`` (plus ``G_p @ C_p^-1 @ C_i @ t`` for translation dofs) and end
``e_i = s_i + G_i @ (C_i^-1 @ d_i) * length_i``.
"""

from __future__ import annotations

import sys

import numpy as np

from ..errors import InputError
from . import _aot
from .skeleton import Skeleton


class FKResult:
    """Result of :func:`forward_kinematics`, for one pose or a batch.

    - ``rotations``: (B, 3, 3) or (F, B, 3, 3) float64 world rotation ``G`` of each bone
    - ``starts``: (B, 3) or (F, B, 3) float64, file length units
    - ``ends``: (B, 3) or (F, B, 3) float64, file length units
    """

    __slots__ = ("rotations", "starts", "ends", "_layout")

    def __init__(self, rotations: np.ndarray, starts: np.ndarray, ends: np.ndarray):
        self.rotations = rotations
        self.starts = starts
        self.ends = ends
        #: one-pose results: (skeleton, the pose's shape, the kernel's entry point, its
        #: packed skeleton iw and fp, the buffer the arrays view), checked once, for
        #: ``out=``; else None
        self._layout = None

    def __repr__(self) -> str:
        return f"FKResult(rotations={self.rotations.shape}, ends={self.ends.shape})"


def kernel_data(skeleton: Skeleton) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The skeleton packed for the compiled kernels, cached on the skeleton."""
    if skeleton._kernel_data is None:
        from ._interpreted import kernels

        if "numba" in sys.modules:
            from .warmup import announce_if_cold

            announce_if_cold()
        # plain Python: a process without numba yet packs without importing it
        skeleton._kernel_data = kernels("_kernels").pack_skeleton(skeleton)
    return skeleton._kernel_data


def forward_kinematics(skeleton: Skeleton, pose, out: FKResult | None = None) -> FKResult:
    """FK of one pose (D,) or of many frames (F, D) in one call (the whole clip at once).

    Rotations in radians, translations in file length units; returns an :class:`FKResult`
    whose arrays have a leading frame axis exactly when ``pose`` has one. ``out``: an
    earlier result of this function for one contiguous (D,) float64 pose of the same
    skeleton, whose arrays then receive this pose's FK (no new arrays; as Pinocchio's
    kept ``data``) and which is returned; the pose must then be such an array too.
    """
    if out is not None:
        lay = out._layout if type(out) is FKResult else None
        # a kept one-pose result and a contiguous aligned float64 pose of its shape: the
        # kernel straight into the result's buffer (its layout was checked when made)
        if lay is not None and type(pose) is np.ndarray and pose.dtype is _F64:
            sk, shape, entry, iw, fp, buf = lay
            if sk is skeleton and pose.shape == shape:
                fl = pose.flags
                if fl.c_contiguous and fl.aligned:
                    if entry(pose, iw, fp, buf):
                        return out
                    raise InputError("pose holds NaN or infinite values")
        return _into_checked(skeleton, pose, out)
    iw, fp, b, shape = skeleton._fk_pack or _pack(skeleton)
    if type(pose) is np.ndarray and pose.dtype is _F64 and pose.strides == _S8:
        if pose.shape == shape and pose.flags.aligned:
            # one pose as the viewer and the solvers pass it: no conversion, and the
            # kernel entered without numba's per-call type dispatch
            buf = np.empty(15 * b + 18 + 2 * shape[0])
            entry = _entries.get(_READ_ONLY) or _pose_entry(pose, iw, fp, buf)
            if not entry(pose, iw, fp, buf):
                raise InputError("pose holds NaN or infinite values")
            se = buf[9 * b : 15 * b].reshape(b, 2, 3)
            res = FKResult(buf[: 9 * b].reshape(b, 3, 3), se[:, 0], se[:, 1])
            res._layout = (skeleton, shape, entry, iw, fp, buf)
            return res
    values = np.ascontiguousarray(skeleton.check_pose(pose))
    single = values.ndim == 1
    nf = 1 if single else values.shape[0]
    flat = values.reshape(-1)
    buf = np.empty(15 * b * nf + 18 + 2 * shape[0])
    flags = flat.flags
    if flags.aligned:  # the one entry point of an aligned pose, read-only or not
        entry = _pose_entry(flat, iw, fp, buf)
    else:
        entry = _entries.get((flags.writeable, False)) or _fk_into
    if not entry(flat, iw, fp, buf):
        raise InputError("pose holds NaN or infinite values")
    rot = buf[: 9 * b * nf].reshape(nf, b, 3, 3)
    pos = buf[9 * b * nf : 15 * b * nf].reshape(nf, b, 2, 3)
    if single:
        return FKResult(rot[0], pos[0, :, 0], pos[0, :, 1])
    return FKResult(rot, pos[:, :, 0], pos[:, :, 1])


def _into_checked(skeleton: Skeleton, pose, out) -> FKResult:
    """``forward_kinematics(skeleton, pose, out)`` when the fast path does not apply: the
    InputError that says why, or (a misaligned pose) the FK of an aligned copy."""
    lay = out._layout if type(out) is FKResult else None
    if lay is None or lay[0] is not skeleton:
        raise InputError(_OUT_ONLY)
    if not (
        type(pose) is np.ndarray
        and pose.dtype is _F64
        and pose.strides == _S8
        and pose.shape == lay[1]
    ):
        raise InputError(f"out= takes one contiguous float64 pose of shape ({skeleton.n_dofs},)")
    if not lay[2](np.array(pose), lay[3], lay[4], lay[5]):
        raise InputError("pose holds NaN or infinite values")
    return out


def _pose_entry(pose, iw, fp, buf):
    """The kernel's entry point for aligned contiguous frames, read-only or not: the one
    compiled for read-only frames (writable ones are the same memory to it; the types
    differ in typing only; one compiled variant to load), found at the first call."""
    entry = _entries.get(_READ_ONLY)
    if entry is None:
        ro = pose.view()
        ro.flags.writeable = False
        _fk_into(ro, iw, fp, buf)
        entry = _entries.get(_READ_ONLY) or _fk_into
    return entry


_F64 = np.dtype(np.float64)
_OUT_ONLY = "out must be a one-pose FKResult of forward_kinematics for this skeleton"
_S8 = (8,)
_entries: dict[tuple[bool, bool], object] = {}  # (writeable, aligned) of the frames -> entry
_READ_ONLY = (False, True)


def _pack(skeleton: Skeleton) -> tuple:
    """(iw, fp, B, (D,)) of ``_fk_kernel.fk_into`` for ``skeleton``, made once."""
    ip, fp, kind = kernel_data(skeleton)
    iw = np.concatenate([[ip.shape[0], kind.size], ip.ravel(), kind]).astype(np.int64)
    pack = skeleton._fk_pack = (iw, fp, ip.shape[0], (skeleton.n_dofs,))
    return pack


def _fk_into(*args) -> bool:
    """The compiled FK (``_fk_kernel.fk_into``) through numba's dispatcher, keeping the
    entry point it compiled for these argument types in ``_entries`` (the frames' flags
    are the only part of them that can vary; numba is loaded at the first FK, not at
    import): later calls skip the per-call type dispatch. The ahead-of-time kernel
    (``_aot``) instead when its cache holds it for these types: numba is then not loaded."""
    aot = _aot.entry("fk_into", args)
    if aot is not None:
        _entries[(args[0].flags.writeable, args[0].flags.aligned)] = aot
        return aot(*args)
    import numba

    from ._fk_kernel import fk_into
    from .warmup import announce_if_cold

    announce_if_cold()
    ok = fk_into(*args)
    compiled = fk_into.overloads.get(tuple(numba.typeof(a) for a in args))
    if compiled is not None:
        _entries[(args[0].flags.writeable, args[0].flags.aligned)] = compiled.entry_point
    return ok


def rest_positions(skeleton: Skeleton) -> tuple[np.ndarray, np.ndarray]:
    """(starts, ends), each (B, 3) file length units: FK of the rest pose without the
    compiled kernels (plain numpy, for one-shot uses such as ``ikviewer info``).

    With every dof zero, ``G_i @ C_i^-1 = G_p @ C_p^-1 = ... = O`` (the root's pre-set
    orientation), so each end is its parent's end plus ``O @ d_i * length_i``.
    """
    o = skeleton.root_frame
    step = (skeleton.directions * skeleton.lengths[:, None]) @ o.T
    ends = np.empty((skeleton.n_bones, 3))
    starts = np.empty((skeleton.n_bones, 3))
    ends[0] = starts[0] = skeleton.root_position
    for i in range(1, skeleton.n_bones):  # parents come first (breadth-first order)
        starts[i] = ends[skeleton.parents[i]]
        ends[i] = starts[i] + step[i]
    return starts, ends
