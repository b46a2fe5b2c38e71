"""The closing's force balance (physics/closing_forces.py) on contact sets whose answer is known."""

from __future__ import annotations

import numpy as np
import pytest

from cotograsp_sdk.physics.closing_forces import BALANCE_MAX_SHARE, BALANCE_MIN_SHARE, balanced_forces

F = 5.0  # newtons, the hand's contact force
CENTRE = np.zeros(3)


def _balance(points, inward, pressing=None, friction=0.6):
    points, inward = np.asarray(points, float), np.asarray(inward, float)
    pressing = np.ones(len(points), bool) if pressing is None else np.asarray(pressing)
    return balanced_forces(points, inward, pressing, CENTRE, 0.03, friction, F)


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
