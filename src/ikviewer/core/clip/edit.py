"""The one clip edit: foot-skate cleanup and/or constraints over time, solved together.

``ikviewer edit`` (and ``batch``), the viewer's "clean up feet", its solve and its bake all
call :func:`edit_clip`, so the same skeleton, source values, frame rate, constraints and
:class:`~ikviewer.core.options.SolverOptions` give bit-identical values in the window and
on the command line.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...errors import InputError
from ..defaults import DEFAULT_FRAME_RATE
from ..fk import forward_kinematics
from ..options import SolverOptions
from ..skeleton import Skeleton
from .cleanup import BLEND_SECONDS, MOVE_ROOT, Cleanup, contact_constraints
from .constraints import Constraint
from .contacts import ContactThresholds, contact_slide, default_feet, detect_contacts
from .solve import solve_clip


def edit_clip(
    skeleton: Skeleton,
    source,
    frame_rate: float,
    constraints: Sequence[Constraint] = (),
    *,
    cleanup: bool = False,
    feet: Sequence[str] | None = None,
    thresholds: ContactThresholds | None = None,
    blend: float = BLEND_SECONDS,
    options: SolverOptions | None = None,
    progress=None,
) -> Cleanup:
    """Edit ``source`` (F, D) (radians, file length units) at ``frame_rate`` frames per
    second: with ``cleanup``, every contact of ``feet`` (default :func:`default_feet`;
    detected with ``thresholds``) becomes a pin (:func:`contact_constraints`, blends of
    ``blend`` seconds) solved together with ``constraints``. Returns a :class:`Cleanup`:
    the edit, the contacts, every constraint used (the contact pins first) and each
    contact's slide before and after (file length units). Contacts are detected whenever
    there are feet, so a constraints-only edit still reports their slide.

    ``progress(fraction) -> bool | None`` as in :func:`solve_clip` (False cancels)."""
    src = np.ascontiguousarray(skeleton.check_pose(source)).reshape(-1, skeleton.n_dofs)
    if feet is None:
        feet = default_feet(skeleton)
        if cleanup and not feet:
            raise InputError(
                "this skeleton has none of the bones lfoot, ltoes, rfoot, rtoes: name the feet"
            )
    fk = forward_kinematics(skeleton, src)
    contacts = detect_contacts(skeleton, fk.ends, feet, frame_rate, thresholds) if feet else []
    cons = list(constraints)
    if cleanup:
        cons = contact_constraints(skeleton, src, contacts, frame_rate, blend, fk) + cons
    edit = solve_clip(skeleton, src, cons, options, move_root=MOVE_ROOT, progress=progress, fk=fk)
    after = forward_kinematics(skeleton, edit.values) if contacts else fk
    return Cleanup(
        edit,
        contacts,
        cons,
        contact_slide(fk.ends, skeleton, contacts),
        contact_slide(after.ends, skeleton, contacts),
    )


def cleanup_feet(
    skeleton: Skeleton,
    source,
    frame_rate: float = DEFAULT_FRAME_RATE,
    feet: Sequence[str] | None = None,
    thresholds: ContactThresholds | None = None,
    blend: float = BLEND_SECONDS,
    options: SolverOptions | None = None,
    progress=None,
) -> Cleanup:
    """Detect the contacts of ``feet`` (default :func:`default_feet`) in ``source`` (F, D)
    and pin each one: :func:`edit_clip` with ``cleanup`` and no other constraints."""
    return edit_clip(
        skeleton,
        source,
        frame_rate,
        cleanup=True,
        feet=feet,
        thresholds=thresholds,
        blend=blend,
        options=options,
        progress=progress,
    )
