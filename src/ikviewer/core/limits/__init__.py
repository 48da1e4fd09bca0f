"""The limits a solve keeps, one limit each (the tasks it reaches are in
:mod:`ikviewer.core.tasks`); the policy in plain numpy, the part inside the engine in a
numba ``_*_kernel.py`` beside it:

- joint limits, ``joint.py`` and ``_joint_kernel.py``: each dof within its range. The
  policy (:func:`take_limits`): the ASF limits, each widened to the range the source or
  start pose itself goes through, or the ASF limits alone (``strict_limits``); inside a
  step, a dof the step would push past a limit is set onto it and leaves the problem.
- the velocity limit, ``velocity.py`` and ``_velocity_kernel.py``: over time, each dof
  moves at most ``vmax`` from one solved frame to the next (:func:`velocity_limits`), a
  hard bound that narrows the joint range per frame.
"""

from .joint import take_limits
from .velocity import velocity_limits

__all__ = ["take_limits", "velocity_limits"]
