"""How hard each finger presses in the physics check's closing: forces that balance.

Every finger pressing with the same force pushes the object out of the hand when those pushes
do not cancel: three fingertips against one thumb push with three times the thumb's force (the
failure funnel's "lost contact while closing", three quarters of strict's physics failures on
the dev cells). A hand's grasp controller shares the squeeze out instead (grasp force
optimisation): per pressing finger a normal force such that, with friction inside each
contact's cone, the contact forces sum to no force and no torque on the object.

    min  sum_i |f_i - F|              the squeeze stays as even as it can be
    s.t. sum_c w_c(lambda_c) = 0      force and torque balance (6 rows)
         lambda >= 0                  each contact's force inside its friction pyramid
         BALANCE_MIN_SHARE F <= f_i <= BALANCE_MAX_SHARE F

f_i is finger i's normal force, F the hand's `squeeze.contact_force_n`; the palm's contacts
push back as much as they need (no bound, no cost). A linear programme (HiGHS); None when no
such forces exist (then the "balanced" closing presses every finger with F, as before).

Where no balance exists (contacts all on one side of the object, or slanted past their friction
cones: most grasps the closing loses), `least_push_forces` relaxes the balance rows, adding
their residual (net force, and net torque over the radius, in newtons) to the cost with weight
LEAST_PUSH_RESIDUAL_WEIGHT: the forces that push the object least, which a grasp controller
would press with rather than an even F that throws the object out. Where a balance exists it
is the same answer as `balanced_forces`.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from cotograsp_sdk.synthesis.force_closure import contact_wrenches

#: Edges of each contact's friction pyramid in the programme.
BALANCE_CONE_EDGES = 8
#: Bounds of a finger's force as multiples of the hand's contact force (unitless): every finger
#: still presses (a finger at 0 would leave its contact), none with more than 3x (the URDF's
#: effort caps it too).
BALANCE_MIN_SHARE, BALANCE_MAX_SHARE = 0.2, 3.0
#: Cost of one newton of net force (or net torque over the radius) against one newton of a
#: finger's departure from F (unitless): far above 1, so that the least push comes first and
#: evenness only among the forces that push equally little (an exact penalty: with a balance,
#: the balanced answer).
LEAST_PUSH_RESIDUAL_WEIGHT = 1000.0


def balanced_forces(points: np.ndarray, inward: np.ndarray, pressing: np.ndarray, centre: np.ndarray,
                    radius_m: float, friction: float, force_n: float) -> np.ndarray | None:
    """Normal force (newtons) of each pressing contact, or None when no balance exists.

    points (K, 3) contact points on the object and inward (K, 3) unit normals into it, any one
    frame (metres); pressing (K,) bool: a finger's contact (its force is chosen) or the palm's
    (passive); centre (3,) the object's centre of mass; radius_m scales torques to forces;
    friction the contacts' Coulomb coefficient; force_n F above. Returns (number pressing,)."""
    return _solve(points, inward, pressing, centre, radius_m, friction, force_n, residual_weight=None)


def least_push_forces(points: np.ndarray, inward: np.ndarray, pressing: np.ndarray, centre: np.ndarray,
                      radius_m: float, friction: float, force_n: float) -> np.ndarray | None:
    """As balanced_forces, but where no balance exists the forces within the same bounds whose
    net push on the object is least (module docstring); None only without a pressing contact."""
    return _solve(points, inward, pressing, centre, radius_m, friction, force_n,
                  residual_weight=LEAST_PUSH_RESIDUAL_WEIGHT)


def _solve(points, inward, pressing, centre, radius_m, friction, force_n, residual_weight: float | None):
    """The programme above; residual_weight None: the balance rows exact, else relaxed at that cost."""
    pressing = np.asarray(pressing, dtype=bool)
    k, m, e = len(points), int(pressing.sum()), BALANCE_CONE_EDGES
    if m == 0:
        return None
    W = contact_wrenches(points, inward, centre, radius_m, mu=friction, edges=e)  # (K * e, 6) unit edge forces
    normal_per_edge = 1.0 / np.sqrt(1.0 + friction * friction)  # each unit edge's component along its normal
    rows = np.zeros((m, k * e))  # finger i's normal force from the lambdas
    for i, c in enumerate(np.nonzero(pressing)[0]):
        rows[i, c * e:(c + 1) * e] = normal_per_edge
    slack = 0 if residual_weight is None else 12  # r+ and r- of the 6 balance rows
    n_var = k * e + 2 * m + slack  # lambdas, s+ and s- of |f_i - F|, then r+ and r-
    A_eq = np.zeros((6 + m, n_var))
    A_eq[:6, :k * e] = W.T
    if slack:
        A_eq[:6, k * e + 2 * m:k * e + 2 * m + 6] = np.eye(6)
        A_eq[:6, k * e + 2 * m + 6:] = -np.eye(6)
    A_eq[6:, :k * e] = rows
    A_eq[6:, k * e:k * e + m] = -np.eye(m)
    A_eq[6:, k * e + m:k * e + 2 * m] = np.eye(m)
    b_eq = np.concatenate([np.zeros(6), np.full(m, force_n)])
    A_ub = np.zeros((2 * m, n_var))
    A_ub[:m, :k * e], A_ub[m:, :k * e] = -rows, rows
    b_ub = np.concatenate([np.full(m, -BALANCE_MIN_SHARE * force_n), np.full(m, BALANCE_MAX_SHARE * force_n)])
    cost = np.concatenate([np.zeros(k * e), np.ones(2 * m), np.full(slack, residual_weight or 0.0)])
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=(0, None), method="highs")
    if res.status != 0:
        return None
    return rows @ res.x[:k * e]
