"""Every constant of the IK solves, in one place, each with its unit and its reason.

Lengths are given as fractions of the skeleton's height (``Skeleton.height()``) unless
stated; angles in radians. The kernels import these as compile-time constants.
"""

from __future__ import annotations

# ----- the meaning of options and goals (the same in every solve) ------------------------
#: an orientation error of 1 radian counts like a position error of this x height (a
#: tenth of the body: a hand turned by a radian weighs like a hand 17 cm off)
ORIENTATION_LENGTH = 0.1
#: damped least squares: singular values below this x height are damped smoothly by the
#: "dls-adaptive" method (the scale of a limb's reach)
SIGMA0 = 0.1
#: pins are held to this x height (positions) and this many radians (orientations)
PIN_TOLERANCE = 1e-12
#: targets and goals must lie within +-MAX_COORDINATE file units in each coordinate: far
#: beyond any skeleton, and small enough that squared distances never overflow
MAX_COORDINATE = 1e12
#: effector weights (position_weight, orientation_weight) are in [1 / MAX_WEIGHT,
#: MAX_WEIGHT]: their squares times squared errors stay far from overflow
MAX_WEIGHT = 1e6
#: the largest iteration budget a call may ask for (buffers are sized by it)
MAX_ITERATIONS_LIMIT = 1_000_000
#: histories are filled in chunks of this many iterations (a huge budget allocates
#: nothing until it is used)
HISTORY_CHUNK = 512
#: the weight of trunk, neck and clavicle dofs in the "natural" weights preset
NATURAL_TRUNK_WEIGHT = 0.1

# ----- the chain solve (one position task, closed-form 3x3 solves) -------------------------
#: a step that lowers the error by less than this fraction counts as no progress (a chain
#: converges linearly at worst, never this slowly unless it is stuck)
CHAIN_STALL = 1e-6
#: the plain clamped loop tried when the monotone one stalls within reach: iterations and
#: its damping (x height)
PLAIN_ITERATIONS = 100
PLAIN_DAMPING = 1e-3

# ----- the full-body engine (any set of tasks, strict priorities) ------------------------
#: a step that lowers the merit by less than STALL, and every effector's own error by less
#: than EFFECTOR_STALL (fractions), counts as no progress (several tasks trade against
#: each other, so the merit alone falls slowly near a compromise)
STALL = 1e-4
EFFECTOR_STALL = 1e-3
#: weight of the pins' squared error in the merit the line search lowers
PIN_MERIT = 1e8
#: a trial whose pins drifted may be taken as it is (the next step's first level takes
#: the drift back) when its goals' squared error, predicted after that, falls by at least
#: the fraction CHEAP_GAIN and DRIFT_MERIT times its pins' squared error plus its goals'
#: still falls
CHEAP_GAIN = 0.25
DRIFT_MERIT = 100.0
#: pin-only Newton corrections that end every call at most (pins exact on return)
PIN_POLISH = 6
#: a step aims at most this far (x height) and this many radians toward each goal
CLAMP_LENGTH = 0.2
CLAMP_ANGLE = 2.0
#: the goals' smallest Levenberg-Marquardt damping, x (SIGMA0 x height)^2
LM_MIN = 1e-8
#: the goals' damping falls by this after a full step and grows by LM_UP per halving
LM_DOWN = 30.0
LM_UP = 4.0
#: the caps that bound one iteration's work (so that a solve's time is its budget at
#: about the usual cost per iteration): rounds of "a dof at its limit leaves the problem,
#: re-solve" per step; halvings per line search (the step down to 1/1024); Newton
#: corrections of drifted pins per iteration, over all its line searches (a later drifted
#: trial is judged as it is); sweeps of the Jacobi eigen decomposition of a level
LIMIT_ROUNDS = 8
SEARCH_HALVINGS = 10
PIN_CORRECTIONS = 3
JACOBI_SWEEPS = 60
#: before a solve says unreachable it is run again from the reference pose, then on from
#: the pose kept, at most this many calls, until a call returns its start or nothing better
#: (so that a result said unreachable, solved again, stays put); the retry and these calls
#: take at most one budget of iterations each (a solve: at most three budgets' work);
#: calls still improving when that budget or RETRY_CALLS runs out end "max_iterations"
RETRY_CALLS = 16
#: with a posture reference, steps taken after the goals are met that only pull the free
#: dofs toward it (each must lower the posture's error by STALL and keep the goals met)
POSTURE_STEPS = 2

# ----- the clip solve (the engine per frame) ---------------------------------------------
#: position-goal weight of a ``goal`` constraint against a ``pin`` (1)
GOAL_WEIGHT = 0.1
#: the root's translation moves this readily (x height / 2 per unit, against 1 per radian
#: for a rotation): small, so the hips move where a pin needs them and little otherwise
ROOT_WEIGHT = 0.1
#: frames solved between two calls of a progress callback
CLIP_CHUNK = 256
#: a rotation dof moves at most VELOCITY_FACTOR x the source's largest frame-to-frame step
#: of that dof plus VELOCITY_ANGLE radians (translations: plus VELOCITY_LENGTH x height)
#: from one solved frame to the next: no pops (the cleanup's promise is 1.2 x plus 0.5
#: degree; this keeps a margin below it), no winding
VELOCITY_FACTOR = 1.1
VELOCITY_ANGLE = 0.4 * 3.141592653589793 / 180.0
VELOCITY_LENGTH = 0.8e-3
