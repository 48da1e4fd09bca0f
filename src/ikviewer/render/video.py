"""Video files of rendered frames: H.264 MP4 and GIF, encoded in this process by PyAV
(FFmpeg's libraries, shipped in PyAV's wheel: no system ffmpeg).

A :class:`VideoWriter` takes (H, W, 3) uint8 frames and writes the file atomically
(``core.files.open_atomic``): a failed or killed export leaves no half-written video.
"""

from __future__ import annotations

import math
from contextlib import ExitStack
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..errors import InputError

#: the kinds of video file written, by suffix
VIDEO_SUFFIXES = (".mp4", ".gif")
#: GIF stores frame delays in 1/100 s and players slow down anything under 2/100 s
GIF_MAX_FPS = 50.0
#: the frame rate of a GIF when none is asked for
GIF_DEFAULT_FPS = 25.0


def video_kind(path: str | Path) -> str:
    """``"mp4"`` or ``"gif"`` from the file name; InputError for anything else."""
    suffix = Path(path).suffix.lower()
    if suffix not in VIDEO_SUFFIXES:
        raise InputError(f"{path}: expected a video file name ending in .mp4 or .gif")
    return suffix[1:]


def default_fps(kind: str, motion_rate: float) -> float:
    """The frame rate of a video when none is asked for: the motion's for MP4 (every
    frame), at most :data:`GIF_DEFAULT_FPS` for GIF."""
    return min(motion_rate, GIF_DEFAULT_FPS) if kind == "gif" else motion_rate


def check_video(path: str | Path, size: tuple[int, int], fps: float) -> str:
    """Check a video's name, size (W, H) and frame rate before any work; returns its kind."""
    kind = video_kind(path)
    if not (isinstance(fps, int | float) and math.isfinite(fps) and 0 < fps <= 1000):
        raise InputError(f"--fps must be a number in (0, 1000], got {fps!r}")
    if kind == "gif" and fps > GIF_MAX_FPS:
        raise InputError(f"--fps {fps:g}: a GIF plays at most {GIF_MAX_FPS:g} frames/s")
    if kind == "mp4" and (size[0] % 2 or size[1] % 2):
        raise InputError(f"--size {size[0]}x{size[1]}: H.264 needs an even width and height")
    return kind


def sample_frames(first: int, last: int, motion_rate: float, fps: float) -> list[int]:
    """The motion frames (indices ``first``..``last``) a video at ``fps`` shows so that it
    plays in real time at the motion's ``motion_rate``: every frame when the rates are
    equal, every 4th for 30 frames/s of a 120 Hz take; the nearest frame otherwise."""
    step = motion_rate / fps
    count = int(math.floor((last - first) / step + 1e-9)) + 1
    return [min(last, first + int(round(k * step))) for k in range(count)]


class VideoWriter:
    """Write frames of ``size`` = (W, H) pixels at ``fps`` to ``path`` (.mp4: H.264,
    yuv420p, CRF 20; .gif: one 256-colour palette taken from the first frame).
    ``threads``: encoder threads (0: FFmpeg's choice). Use as a context manager; the
    file appears when the block ends without an exception."""

    def __init__(
        self, path: str | Path, size: tuple[int, int], fps: float, *, threads: int = 0
    ) -> None:
        import av

        from ..core.files import open_atomic

        self.path, self.size = Path(path), (int(size[0]), int(size[1]))
        self.kind = check_video(path, self.size, fps)
        self.frames = 0
        self._palette = None
        self._stack = ExitStack()
        f = self._stack.enter_context(open_atomic(self.path))
        self._container = av.open(f, mode="w", format=self.kind)
        rate = Fraction(fps).limit_denominator(1001)
        codec = "libx264" if self.kind == "mp4" else "gif"
        self._stream = self._container.add_stream(codec, rate=rate)
        self._stream.width, self._stream.height = self.size
        self._stream.pix_fmt = "yuv420p" if self.kind == "mp4" else "pal8"
        if self.kind == "mp4":
            self._stream.options = {"crf": "20", "preset": "veryfast"}
        self._stream.codec_context.thread_count = int(threads)

    def write(self, image: np.ndarray) -> None:
        """Add one (H, W, 3) uint8 frame."""
        import av

        arr = np.ascontiguousarray(image)
        w, h = self.size
        if arr.shape != (h, w, 3) or arr.dtype != np.uint8:
            raise InputError(f"a frame must be ({h}, {w}, 3) uint8, got {arr.shape} {arr.dtype}")
        if self.kind == "gif":
            frame = av.VideoFrame.from_ndarray(self._indexed(arr), format="pal8")
        else:
            frame = av.VideoFrame.from_ndarray(arr, format="rgb24")
        for packet in self._stream.encode(frame):
            self._container.mux(packet)
        self.frames += 1

    def _indexed(self, arr: np.ndarray):
        """(indices (H, W) uint8, palette (256, 4) ARGB) of a frame for a GIF."""
        from PIL import Image

        img = Image.fromarray(arr)
        if self._palette is None:
            self._palette = img.quantize(256, method=Image.Quantize.MEDIANCUT)
            rgb = np.array(self._palette.getpalette()[: 3 * 256], dtype=np.uint8).reshape(-1, 3)
            self._argb = np.zeros((256, 4), dtype=np.uint8)
            self._argb[:, 0] = 255
            self._argb[: len(rgb), 1:] = rgb
        idx = img.quantize(palette=self._palette, dither=Image.Dither.NONE)
        return np.asarray(idx, dtype=np.uint8), self._argb

    def close(self) -> None:
        """Flush the encoder and put the file in place (once; then a no-op)."""
        if self._stack is None:
            return
        try:
            for packet in self._stream.encode():
                self._container.mux(packet)
            self._container.close()
        except BaseException:
            self.abort()
            raise
        stack, self._stack = self._stack, None
        stack.close()

    def abort(self) -> None:
        """Drop the video: no file is written (the old one, if any, stays)."""
        if self._stack is None:
            return
        try:
            self._container.close()
        except Exception:  # noqa: BLE001 - the file is dropped anyway
            pass
        stack, self._stack = self._stack, None
        stack.__exit__(InputError, InputError("aborted"), None)

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def count_frames(path: str | Path) -> int:
    """The number of frames in a video file, by decoding it (the tests' check)."""
    import av

    with av.open(str(path)) as container:
        return sum(1 for _ in container.decode(video=0))
