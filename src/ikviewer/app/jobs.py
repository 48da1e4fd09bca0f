"""Background work: a function run in a thread, with progress and cancel."""

from __future__ import annotations

import threading
from collections.abc import Callable


class JobCancelled(Exception):
    """Raised inside a job's function by its progress callback once it is cancelled."""


class Job:
    """``fn(progress)`` run in a daemon thread; ``progress(f)`` reports f in [0, 1] and
    raises :class:`JobCancelled` once :meth:`cancel` was called, so the work stops at its
    next report. ``on_done(result)`` is applied on the GUI thread by whoever polls the
    job (``AppState.poll_jobs``), never for a cancelled or failed job."""

    def __init__(
        self,
        label: str,
        fn: Callable[[Callable[[float], None]], object],
        on_done: Callable[[object], None],
        path: str | None = None,
    ) -> None:
        self.label = label
        self.path = path
        self.progress = 0.0
        #: what the work is doing now, for the progress window ("solving frame 120 of
        #: 4917", "writing walk.bvh"), or None
        self.step: str | None = None
        self.result: object = None
        self.exception: BaseException | None = None
        self.done = False
        self.cancelled = False
        self.on_done = on_done
        self._fn = fn
        self._thread = threading.Thread(target=self._run, name=f"ikviewer-{label}", daemon=True)

    def start(self) -> Job:
        self._thread.start()
        return self

    def cancel(self) -> None:
        """Ask the work to stop at its next progress report; its result is dropped."""
        self.cancelled = True

    def report(self, f: float, step: str | None = None) -> None:
        """The progress callback handed to the function (``step``: what it does now)."""
        if self.cancelled:
            raise JobCancelled(self.label)
        self.progress = float(min(1.0, max(0.0, f)))
        if step is not None:
            self.step = step

    def _run(self) -> None:
        try:
            self.result = self._fn(self.report)
        except JobCancelled:
            pass
        except BaseException as exc:  # noqa: BLE001 - reported in the window
            self.exception = exc
        self.done = True

    def wait(self, timeout: float | None = None) -> bool:
        self._thread.join(timeout)
        return self.done


def frames_progress(progress, n_frames: int, what: str = "solving"):
    """A ``progress(f)`` for a bake of ``n_frames`` that also says which frame it is at
    (``progress(f, "solving frame 120 of 4917")``, :meth:`Job.report`)."""

    def report(f: float) -> None:
        progress(f, f"{what} frame {min(n_frames, int(f * n_frames) + 1)} of {n_frames}")

    return report


def writing(progress, path) -> None:
    """Say that the work writes ``path`` now (the bar full: the bake is done)."""
    from pathlib import Path

    progress(1.0, f"writing {Path(path).name}")


class JobQueue(list):
    """The background jobs of a state, oldest first."""

    def add(self, job: Job) -> Job:
        self.append(job.start())
        return job

    @property
    def busy(self) -> Job | None:
        """The job a progress window shows (the oldest), None when idle."""
        return self[0] if self else None

    def poll(self, report_error: Callable[[BaseException, str | None], None]) -> None:
        """Apply finished jobs (``on_done`` on this thread); failures go to
        ``report_error(exception, path)``; cancelled jobs are dropped."""
        for job in [j for j in self if j.done]:
            self.remove(job)
            if job.cancelled:
                continue
            if job.exception is not None:
                report_error(job.exception, job.path)
                continue
            try:
                job.on_done(job.result)
            except Exception as exc:  # noqa: BLE001
                report_error(exc, job.path)
