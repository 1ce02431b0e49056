"""Body kinematics (docs/model.md §3): omega_dot = A h_ddot + B with B = d(A h_dot)/dh . h_dot.

The paper's printed Eq. 27 misprints two terms; the symbolic B is checked against the time
derivative of A(h(t)) h_dot(t) along a trajectory.
"""

import casadi as ca
import numpy as np

from towopt.body import angular_rate_derivative
from towopt.frames import euler_rate_matrix, global_to_body


def _h(t):
    return np.array([0.3 * np.sin(1.1 * t), 0.4 * np.cos(0.7 * t), 0.9 * t + 0.2 * np.sin(2 * t)])


def _hd(t):
    return np.array([0.33 * np.cos(1.1 * t), -0.28 * np.sin(0.7 * t), 0.9 + 0.4 * np.cos(2 * t)])


def _hdd(t):
    return np.array([-0.363 * np.sin(1.1 * t), -0.196 * np.cos(0.7 * t), -0.8 * np.sin(2 * t)])


def test_B_is_the_time_derivative_of_A_hdot_along_a_trajectory():
    h, hd = ca.SX.sym("h", 3), ca.SX.sym("hd", 3)
    A = ca.Function("A", [h], [euler_rate_matrix(h)])
    B = ca.Function("B", [h, hd], [angular_rate_derivative(h, hd)])
    for t in np.linspace(0, 5, 11):
        dt = 1e-5
        omega = lambda s: np.array(A(_h(s))).dot(_hd(s))  # noqa: E731
        numeric = (omega(t + dt) - omega(t - dt)) / (2 * dt)
        exact = np.array(A(_h(t))).dot(_hdd(t)) + np.array(B(_h(t), _hd(t))).ravel()
        # central difference: truncation dt^2/6 max|d3 omega/dt3| = 6e-11 (3.4 on this
        # trajectory) and round-off eps |omega| / dt ~ 1e-10, where a misprinted term of B
        # is O(0.1): 1e-8 leaves 50x
        np.testing.assert_allclose(exact, numeric, atol=1e-8)


def test_omega_matches_the_rotation_rate_of_T():
    # skew(omega) = -dT/dt T^T for v_b = T v_g
    h = ca.SX.sym("h", 3)
    Tf = ca.Function("T", [h], [global_to_body(h)])
    t, dt = 0.7, 1e-6
    T = np.array(Tf(_h(t)))
    dT = (np.array(Tf(_h(t + dt))) - np.array(Tf(_h(t - dt)))) / (2 * dt)
    W = -dT @ T.T
    omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
    expected = np.array(ca.Function("A", [h], [euler_rate_matrix(h)])(_h(t))).dot(_hd(t))
    # central difference: truncation ~ dt^2 = 1e-12, round-off eps / dt ~ 2e-10: 50x
    np.testing.assert_allclose(omega, expected, atol=1e-8)
    np.testing.assert_allclose(T @ T.T, np.eye(3), atol=1e-12)  # round-off: a few eps
