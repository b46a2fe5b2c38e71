"""The closing's force balance (physics/closing_forces.py) on contact sets whose answer is known."""

from __future__ import annotations

import numpy as np
import pytest

from cotograsp_sdk.physics.closing_forces import (BALANCE_MAX_SHARE, BALANCE_MIN_SHARE, balanced_forces,
                                                  least_push_forces)

F = 5.0  # newtons, the hand's contact force
CENTRE = np.zeros(3)


def _balance(points, inward, pressing=None, friction=0.6, solve=balanced_forces):
    points, inward = np.asarray(points, float), np.asarray(inward, float)
    pressing = np.ones(len(points), bool) if pressing is None else np.asarray(pressing)
    return solve(points, inward, pressing, CENTRE, 0.03, friction, F)


def test_an_antipodal_pinch_presses_evenly():
    f = _balance([[0.03, 0, 0], [-0.03, 0, 0]], [[-1, 0, 0], [1, 0, 0]])
    assert f == pytest.approx([F, F], abs=1e-6)


def test_two_fingers_pushing_the_same_way_cannot_balance():
    assert _balance([[0.03, 0.01, 0], [0.03, -0.01, 0]], [[-1, 0, 0], [-1, 0, 0]]) is None


def test_a_thumb_against_three_fingers_presses_as_hard_as_they_do_together():
    fingers = [[0.03, 0.0, 0.0], [0.03, 0.0, 0.01], [0.03, 0.0, -0.01]]
    f = _balance(fingers + [[-0.03, 0.0, 0.0]], [[-1, 0, 0]] * 3 + [[1, 0, 0]])
    assert f is not None
    # The normals are along x, so friction (in the y-z plane) cannot help along x: the thumb
    # alone balances the three.
    assert f[3] == pytest.approx(f[:3].sum(), rel=1e-3)
    assert (f >= BALANCE_MIN_SHARE * F - 1e-6).all() and (f <= BALANCE_MAX_SHARE * F + 1e-6).all()


def test_friction_lets_a_slanted_pinch_balance_and_no_more():
    # Each contact 20 degrees off the line between them: friction above tan(20 deg) = 0.36 holds it.
    a = np.radians(20)
    points = [[0.03, 0, 0], [-0.03, 0, 0]]
    inward = [[-np.cos(a), np.sin(a), 0], [np.cos(a), np.sin(a), 0]]
    assert _balance(points, inward, friction=0.6) is not None
    assert _balance(points, inward, friction=0.2) is None


def test_the_palm_pushes_back_as_much_as_it_needs():
    # One finger presses the object onto the palm: the palm's contact is passive.
    points = [[0.03, 0, 0], [-0.03, 0.01, 0], [-0.03, -0.01, 0]]
    inward = [[-1, 0, 0], [1, 0, 0], [1, 0, 0]]
    f = _balance(points, inward, pressing=[True, False, False])
    assert f == pytest.approx([F], abs=1e-6)
    assert _balance(points[:1], inward[:1], pressing=[True]) is None  # without the palm it cannot


def test_where_no_balance_exists_the_least_push_presses_as_lightly_as_allowed():
    # Two fingers on the same side: any force pushes the object; the least is both at the minimum.
    points, inward = [[0.03, 0.01, 0], [0.03, -0.01, 0]], [[-1, 0, 0], [-1, 0, 0]]
    f = _balance(points, inward, solve=least_push_forces)
    assert f == pytest.approx([BALANCE_MIN_SHARE * F] * 2, abs=1e-6)


def test_the_least_push_equals_the_balance_where_one_exists():
    fingers = [[0.03, 0.0, 0.0], [0.03, 0.0, 0.01], [0.03, 0.0, -0.01]]
    points, inward = fingers + [[-0.03, 0.0, 0.0]], [[-1, 0, 0]] * 3 + [[1, 0, 0]]
    assert _balance(points, inward, solve=least_push_forces) == pytest.approx(_balance(points, inward), abs=1e-4)


def test_the_least_push_squeezes_a_pinch_hard_to_hold_an_unopposed_finger_by_friction():
    # A pinch along x and a third finger pushing along -y that nothing opposes but the pinch's
    # friction: at friction 0.01 even the hardest pinch (2 x 3 F x 0.01 = 0.3 N) cannot hold the
    # third finger's least force (0.2 F = 1 N), so there is no balance; the least push presses
    # the third finger as lightly as allowed and the pinch as hard as allowed.
    points = [[0.03, 0, 0], [-0.03, 0, 0], [0, 0.03, 0]]
    inward = [[-1, 0, 0], [1, 0, 0], [0, -1, 0]]
    assert _balance(points, inward, friction=0.01) is None
    f = _balance(points, inward, friction=0.01, solve=least_push_forces)
    assert f == pytest.approx([BALANCE_MAX_SHARE * F, BALANCE_MAX_SHARE * F, BALANCE_MIN_SHARE * F], rel=1e-3)
