"""The ghost skeleton of a scene (a clip edit's source pose): drawn as thin bones in the
ghost colour, part of what a cached view compares, checked like the bones."""

from __future__ import annotations

import numpy as np
import pytest

from ikviewer.errors import InputError
from ikviewer.render.rows import GHOST_SCALE, instance_rows
from ikviewer.render.scene import DEFAULT_COLORS, Scene

STARTS = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
ENDS = np.array([[0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])


def test_a_ghost_adds_one_thin_bone_per_ghost_bone_in_the_ghost_colour():
    plain = instance_rows(Scene(STARTS, ENDS, bone_radius=0.1))
    ghost = instance_rows(Scene(STARTS, ENDS, bone_radius=0.1, ghost=(STARTS + 2, ENDS + 2)))
    assert ghost.shape[0] == plain.shape[0] + 2
    extra = ghost[plain.shape[0] :]
    assert np.allclose(extra[:, 0:3], STARTS + 2) and np.allclose(extra[:, 3:6], ENDS + 2)
    assert np.allclose(extra[:, 6:8], 0.1 * GHOST_SCALE)
    assert np.allclose(extra[:, 8:11], DEFAULT_COLORS["ghost"])


def test_the_target_stays_the_last_row_with_a_ghost():
    target = np.array([3.0, 3.0, 3.0])
    rows = instance_rows(Scene(STARTS, ENDS, target=target, ghost=(STARTS, ENDS)))
    assert np.allclose(rows[-1, 0:3], target)


def test_a_ghost_of_mismatched_shapes_is_an_input_error():
    with pytest.raises(InputError, match="ghost"):
        Scene(STARTS, ENDS, ghost=(STARTS, ENDS[:1]))
