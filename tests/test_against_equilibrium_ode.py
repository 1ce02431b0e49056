"""Steady straight tow converges to the continuous cable equilibrium at second order.

The continuous reference integrates, along the unstretched arc length s from the body up,
  dF/ds = -(w e_z + (1 + eps) f(t)),  dx/ds = (1 + eps) t,  t = F/|F|,  eps = |F|/EA,
with F the force the cable above exerts on everything below and f the drag per stretched
length (crossflow law, total-speed convention), F(0) = -(body wet weight + body drag).
"""

import numpy as np
from scipy.integrate import solve_ivp

from towopt import build_system, solve_steady

from .conftest import make

RHO, G = 1025.0, 9.81
L, D, MU, EA, CN, CT = 300.0, 0.0411, 5.2, 2.625e7, 1.2, 0.03
BODY = {"type": "point", "mass": 1500.0, "volume": 0.2, "drag_area": 0.5}
U = 3.0


def continuous_body_position():
    w = (MU - RHO * np.pi * D**2 / 4) * G
    flow = np.array([U, 0.0, 0.0])  # cable velocity through still water

    def rhs(_, y):
        F = y[3:]
        T = np.linalg.norm(F)
        t = F / T
        vt = flow @ t
        vn = flow - vt * t
        f = -0.5 * RHO * D * (CN * np.linalg.norm(vn) * vn + CT * abs(vt) * vt * t)
        stretch = 1 + T / EA
        return np.concatenate([stretch * t, -(w * np.array([0, 0, 1.0]) + stretch * f)])

    wb = (BODY["mass"] - RHO * BODY["volume"]) * G
    F0 = -(wb * np.array([0, 0, 1.0]) - 0.5 * RHO * BODY["drag_area"] * U * flow)
    sol = solve_ivp(rhs, (0, L), np.concatenate([np.zeros(3), F0]), rtol=1e-12, atol=1e-10)
    return -sol.y[:3, -1]  # body relative to the tow point


def test_steady_tow_converges_to_the_continuous_equilibrium_at_second_order():
    exact = continuous_body_position()
    errors, positions = [], []
    ns = (4, 8, 16, 32)
    for n in ns:
        section = {
            "length": L,
            "elements": n,
            "diameter": D,
            "mass_per_length": MU,
            "axial_stiffness": EA,
            "drag": {"law": "crossflow", "normal": CN, "tangential": CT},
        }
        sc = make(
            cable={"sections": [section]},
            body=BODY,
            tow={"type": "straight", "speed_knots": U / 0.514444},
        )
        res = solve_steady(build_system(sc))
        assert res.converged
        positions.append(res.body_position)
        errors.append(np.linalg.norm(res.body_position - exact))
    # second order, with a margin of 0.3 for the h^4 term that still bends the n = 4 point
    slope = np.polyfit(np.log(ns), np.log(errors), 1)[0]
    assert -2.3 < slope < -1.7, (errors, slope)
    # The element loads are symmetric about each element's middle (half the weight on each
    # node, Gauss points placed symmetrically), so the error runs in even powers,
    # C h^2 + D h^4: Richardson's (4 x_32 - x_16) / 3 removes the h^2 term and leaves
    # 4 D h_32^4, under a quarter of the error C h_32^2 of x_32 while the h^4 term is under
    # a quarter of the h^2 term at n = 16 (the asymptotic range). A discrete limit off the
    # continuous one by more than that fails.
    richardson = (4 * positions[-1] - positions[-2]) / 3
    assert np.linalg.norm(richardson - exact) < errors[-1] / 4, (richardson - exact, errors)
