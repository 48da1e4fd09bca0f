"""The IK engine's tasks: what a solve reaches, one file each with its error and its
analytic Jacobian rows (numba, called by the engine's loop in ``core/_body_kernel.py``;
docs/ik.md has the maths). The limits a solve keeps are in :mod:`ikviewer.core.limits`.

========================  ==================  =======================================
task                      file                error rows / Jacobian rows
========================  ==================  =======================================
position goal             ``position.py``     3: w (goal - end), file length units;
                                              a rotation dof about world axis a at
                                              joint p: w s a x (end - p); a root
                                              translation along a: w s a
orientation goal          ``orientation.py``  3: w log(R_goal R^T), radians; a
                                              rotation dof about a: w s a
pin                       ``pin.py``          a position and/or orientation task in the
                                              first priority level, held to the pin
                                              tolerance (same rows)
posture                   ``posture.py``      K: (q_ref - q) / s per moving dof, the
                                              identity in scaled dofs
========================  ==================  =======================================

``w`` is the row weight, ``s`` the dof's column scale (the square root of its weight):
the engine solves in scaled dofs ``u = dq / s``. A Jacobian row is the derivative of
what the task measures (the end point, the world rotation) with respect to the scaled
dof, so that a step ``J du = e`` moves toward the goal; tests/test_tasks.py checks every
one against finite differences.
"""
