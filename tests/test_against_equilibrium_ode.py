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
    errors = []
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
        errors.append(np.linalg.norm(res.body_position - exact))
    slope = np.polyfit(np.log(ns), np.log(errors), 1)[0]
    assert -2.3 < slope < -1.7, (errors, slope)
    assert errors[-1] / np.linalg.norm(exact) < 2e-3
