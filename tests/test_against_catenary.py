"""Static hanging cable between two fixed points against Irvine's elastic catenary.

Irvine (1981), Cable Structures, Eq. 2.29-2.30 in Lagrangian (unstretched) coordinate s:
with H the horizontal tension, V the vertical reaction at the upper support A, w the weight
per unstretched length and z measured downwards,
  x(s) = H s / EA + H/w [asinh(V/H) - asinh((V - w s)/H)]
  z(s) = w s / EA (V/w - s/2) + H/w [sqrt(1 + (V/H)^2) - sqrt(1 + ((V - w s)/H)^2)]
"""

import numpy as np
import pytest
from scipy.optimize import fsolve

from towopt import build_system, solve_steady

from .conftest import make

L, EA, SPAN, DROP = 100.0, 2.0e6, 80.0, 10.0
MU, D, RHO, G = 5.2, 0.0411, 1025.0, 9.81
W = (MU - RHO * np.pi * D**2 / 4) * G


def irvine(s, H, V):
    x = H * s / EA + H / W * (np.arcsinh(V / H) - np.arcsinh((V - W * s) / H))
    z = W * s / EA * (V / W - s / 2) + H / W * (
        np.sqrt(1 + (V / H) ** 2) - np.sqrt(1 + ((V - W * s) / H) ** 2)
    )
    return x, z


def irvine_solution():
    def ends(u):
        x, z = irvine(L, *u)
        return [x - SPAN, z - DROP]

    return fsolve(ends, [W * L, W * L / 2], xtol=1e-13)


def hanging(n, compression="none"):
    section = {
        "length": L,
        "elements": n,
        "diameter": D,
        "mass_per_length": MU,
        "axial_stiffness": EA,
        "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0.0},
    }
    sc = make(
        cable={"sections": [section], "compression": compression},
        body={"type": "fixed", "position": [SPAN, 0.0, DROP]},
        tow={"type": "fixed", "position": [0.0, 0.0, 0.0]},
    )
    res = solve_steady(build_system(sc))
    assert res.converged, res.message
    return res


@pytest.mark.parametrize("compression", ["none", "bilateral"])
def test_hanging_cable_matches_irvine_catenary_at_second_order(compression):
    H, V = irvine_solution()
    errors = []
    for n in (8, 16, 32):
        res = hanging(n, compression)
        s = np.linspace(0, L, n + 1)
        x, z = irvine(s, H, V)
        errors.append(np.max(np.hypot(res.nodes[:, 0] - x, res.nodes[:, 2] - z)))
        # element tension against the catenary's at the element's middle
        mid = (s[:-1] + s[1:]) / 2
        np.testing.assert_allclose(res.tension, np.hypot(H, V - W * mid), rtol=0.3 / n**2)
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 0.02  # [m] on a 100 m cable with 32 elements
    assert np.all(rates > 1.8), (errors, rates)
