"""The limits a solve keeps, one file each (the tasks it reaches are in
:mod:`ikviewer.core.tasks`):

- ``joint.py``: each dof within its range. The policy (:func:`take_limits`): the ASF
  limits, each widened to the range the source or start pose itself goes through, or the
  ASF limits alone (``strict_limits``); inside a step, a dof the step would push past a
  limit is set onto it and leaves the problem.
- ``velocity.py``: over time, each dof moves at most ``vmax`` from one solved frame to
  the next (:func:`velocity_limits`), a hard bound that narrows the joint range per frame.
"""

from .joint import take_limits
from .velocity import velocity_limits

__all__ = ["take_limits", "velocity_limits"]
