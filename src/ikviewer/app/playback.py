"""The playback clock of a motion: time, frame index, speed, loop."""

from __future__ import annotations

import math

from ..core.defaults import DEFAULT_FRAME_RATE


def motion_duration(n_frames: int, frame_rate: float) -> float:
    """Seconds from the first frame to the last: ``(n_frames - 1) / frame_rate``, the
    definition of ``Motion.duration`` (and of what ``ikviewer info`` prints)."""
    return max(0, int(n_frames) - 1) / float(frame_rate)


class PlaybackClock:
    """Time and frame index of a motion's playback (``n_frames`` at ``frame_rate``).

    Frame ``i`` is shown at ``t = i / rate``, so the last frame at :attr:`duration`;
    with ``loop`` the clock wraps one frame period after the last frame, without it
    playback stops on the last frame.
    """

    def __init__(self, n_frames: int = 1, frame_rate: float = DEFAULT_FRAME_RATE) -> None:
        self.n_frames = max(1, int(n_frames))
        self.frame_rate = float(frame_rate)
        self.speed = 1.0
        self.loop = True
        self.playing = False
        self.time = 0.0

    @property
    def frame(self) -> int:
        return int(min(self.n_frames - 1, max(0, math.floor(self.time * self.frame_rate + 1e-9))))

    @property
    def duration(self) -> float:
        """Seconds from the first frame to the last (see :func:`motion_duration`)."""
        return motion_duration(self.n_frames, self.frame_rate)

    def seek(self, frame: int) -> None:
        self.time = int(min(self.n_frames - 1, max(0, frame))) / self.frame_rate

    def set_frame_rate(self, rate: float) -> None:
        """A new rate (> 0), keeping the frame shown."""
        if rate > 0:
            f = self.frame
            self.frame_rate = float(rate)
            self.seek(f)

    def step(self, frames: int) -> None:
        """Move ``frames`` frames (wrapping when looping) and pause."""
        self.playing = False
        f = self.frame + int(frames)
        if self.loop:
            f %= self.n_frames
        self.seek(f)

    def toggle(self) -> None:
        if not self.playing and not self.loop and self.frame >= self.n_frames - 1:
            self.seek(0)  # play again from the start
        self.playing = not self.playing

    def advance(self, dt: float) -> bool:
        """Advance by ``dt`` wall seconds (times ``speed``) when playing; True when the
        frame index changed."""
        if not self.playing or self.n_frames <= 1 or not dt > 0:
            return False
        before = self.frame
        self.time += dt * max(0.0, self.speed)
        period = self.n_frames / self.frame_rate  # the last frame is shown one period too
        if self.time >= period or (not self.loop and self.time >= self.duration):
            if self.loop:
                self.time %= period
            else:
                self.seek(self.n_frames - 1)
                self.playing = False
        return self.frame != before
