"""Exact Jacobians agree with finite differences (docs/model.md §12)."""

import casadi as ca
import numpy as np
import pytest

from towopt import SteadySolver, build_system, solve_steady

from .conftest import BARE, make


def _fd(f, x, h):
    """Central differences of f at x with step h, column by column."""
    cols = []
    for j in range(x.size):
        e = np.zeros(x.size)
        e[j] = h
        cols.append((f(x + e) - f(x - e)) / (2 * h))
    return np.array(cols).T


def _roundoff(J, x, h):
    """What central differences can resolve, per row: each entry of f is good to a few ulps
    of its terms, ~ |J| |x|, so a difference over 2 h errs by up to 10 eps (|J| |x|) / h;
    the h^2 truncation is far below that at h = 1e-6."""
    return 10 * np.finfo(float).eps * (np.abs(J) @ np.abs(x))[:, None] / h


@pytest.mark.parametrize("body", ["rigid", "point", "rigid-link"])
def test_residual_jacobians_match_finite_differences(body):
    changes = {}
    if body == "point":
        changes = {"body": {"type": "point", "mass": 3000.0, "volume": 0.5, "drag_area": 0.6}}
    if body == "rigid-link":
        changes = {"body__coupling": "rigid-link"}
    sc = make(**changes)
    system = build_system(sc)
    res = solve_steady(system)
    rng = np.random.default_rng(1)
    n = system.nq
    q = res.q + rng.normal(0, 0.05, n)
    v = system.translation_velocity(res.velocity) + rng.normal(0, 0.3, n)
    a = rng.normal(0, 0.1, n)
    tow = np.concatenate([[0, 0, 0], res.velocity, [0.01, 0.02, 0]])
    p = system.parameters
    F = system.residual
    qs, vs, as_ = (ca.MX.sym(s, n) for s in "qva")
    jac = ca.Function(
        "j", [qs, vs, as_], [ca.jacobian(F(qs, vs, as_, tow, p), ca.vertcat(qs, vs, as_))]
    )
    J = np.array(jac(q, v, a))
    x = np.concatenate([q, v, a])
    Jfd = _fd(lambda z: np.array(F(z[:n], z[n : 2 * n], z[2 * n :], tow, p)).ravel(), x, 1e-6)
    assert np.all(np.abs(J - Jfd) <= _roundoff(J, x, 1e-6))


def test_steady_jacobian_matches_finite_differences():
    sc = make(cable={"sections": [BARE]}, body={"type": "point", "mass": 500.0, "drag_area": 0.2})
    system = build_system(sc)
    solver = SteadySolver(system)
    res = solve_steady(system, solver=solver)
    args = ([0, 0, 0], res.velocity, system.parameters, [0, 0], 0.01)  # turning
    J = np.array(solver.jacobian(res.q, *args))
    Jfd = _fd(lambda z: np.array(solver.residual(z, *args)).ravel(), res.q, 1e-6)
    assert np.all(np.abs(J - Jfd) <= _roundoff(J, res.q, 1e-6))
