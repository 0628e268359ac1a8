"""Angle wrapping, distance/bearing error and eq (1) follower targets."""

import numpy as np
import pytest

from fishmj.errors import InputError
from fishmj.geometry import follower_targets, target_error, wrap_angle


def test_wrap_angle():
    a = np.array([0.0, np.pi, -np.pi, 3 * np.pi, 7.0, -7.0])
    w = wrap_angle(a)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)
    assert wrap_angle(0.5) == pytest.approx(0.5)


def test_target_error_distance_and_sign():
    d, phi = target_error(np.array([1.0, 1.0, 0.0]), np.array([1.0, 3.0]))
    assert d == pytest.approx(2.0) and phi == pytest.approx(np.pi / 2)  # target on the left
    d, phi = target_error(np.array([1.0, 1.0, np.pi / 2]), np.array([3.0, 1.0]))
    assert phi == pytest.approx(-np.pi / 2)  # on the right
    d, phi = target_error(np.array([[0.0, 0.0, 3.0], [0.0, 0.0, -3.0]]), np.array([-1.0, 0.0]))
    np.testing.assert_allclose(np.abs(phi), np.pi - 3.0, atol=1e-12)


@pytest.mark.parametrize("phi_l", np.deg2rad([0.0, 45.0, 90.0, 180.0, -135.0]))
def test_eq1_rigid_offset_keeps_135_deg_from_heading(phi_l):
    leader = np.array([4.0, 4.0, phi_l])
    t = follower_targets(leader, [0.5, 1.0], np.deg2rad([135.0, -135.0]))
    rel = t - leader[:2]
    np.testing.assert_allclose(np.hypot(rel[:, 0], rel[:, 1]), [0.5, 1.0])
    # angle of the offset measured from the leader's heading is phi_f
    ang = wrap_angle(np.arctan2(rel[:, 1], rel[:, 0]) - phi_l)
    np.testing.assert_allclose(ang, np.deg2rad([135.0, -135.0]), atol=1e-12)


def test_eq1_printed_form():
    leader = np.array([4.0, 4.0, np.pi / 2])
    t = follower_targets(leader, 0.5, np.deg2rad(135.0), form="printed")
    ang = np.deg2rad(135.0) - np.pi / 2
    np.testing.assert_allclose(t[0], [4 + 0.5 * np.cos(ang), 4 + 0.5 * np.sin(ang)])
    # at phi_l = 0 both forms agree
    z = np.array([1.0, 2.0, 0.0])
    np.testing.assert_allclose(
        follower_targets(z, 0.5, 2.0), follower_targets(z, 0.5, 2.0, "printed")
    )


def test_eq1_bad_inputs():
    with pytest.raises(InputError, match="d_f"):
        follower_targets(np.zeros(3), [-1.0], [0.0])
    with pytest.raises(InputError, match="d_f and phi_f"):
        follower_targets(np.zeros(3), [1.0, 1.0], [0.0])
    with pytest.raises(InputError, match="form"):
        follower_targets(np.zeros(3), 1.0, 0.0, form="mirror")
    with pytest.raises(InputError, match="phi_f"):
        follower_targets(np.zeros(3), 1.0, float("nan"))
