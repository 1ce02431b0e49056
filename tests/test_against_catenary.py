"""Static hanging cable between two fixed points against Irvine's elastic catenary: the
shape, the element tensions and the end forces (docs/model.md §8.3).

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

RHO, G = 1025.0, 9.81
L, EA, SPAN, DROP = 100.0, 2.0e6, 80.0, 10.0
MU, D = 5.2, 0.0411
W = (MU - RHO * np.pi * D**2 / 4) * G
# a heavy mooring-size line: 1000 m of 300 kg/m chain-like cable, EA 1 GN
HEAVY = {"length": 1000.0, "axial_stiffness": 1.0e9, "mass_per_length": 300.0, "diameter": 0.2}
HEAVY_ENDS = (800.0, 500.0)


def irvine(s, H, V, w=W, ea=EA):
    x = H * s / ea + H / w * (np.arcsinh(V / H) - np.arcsinh((V - w * s) / H))
    z = w * s / ea * (V / w - s / 2) + H / w * (
        np.sqrt(1 + (V / H) ** 2) - np.sqrt(1 + ((V - w * s) / H) ** 2)
    )
    return x, z


def irvine_solution(length=L, span=SPAN, drop=DROP, w=W, ea=EA):
    """(H, V): the horizontal tension and the upper support's vertical reaction [N]."""

    def ends(u):
        x, z = irvine(length, *u, w=w, ea=ea)
        return [x / span - 1, z / drop - 1]

    return fsolve(ends, [w * length, w * length / 2], xtol=1e-13)


def hanging(n, compression="none", section=None, ends=(SPAN, DROP)):
    section = {
        "length": L,
        "diameter": D,
        "mass_per_length": MU,
        "axial_stiffness": EA,
        **(section or {}),
        "elements": n,
        "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0.0},
    }
    sc = make(
        cable={"sections": [section], "compression": compression},
        body={"type": "fixed", "position": [ends[0], 0.0, ends[1]]},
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
        np.testing.assert_allclose(res.element_tension, np.hypot(H, V - W * mid), rtol=0.3 / n**2)
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 0.02  # [m] on a 100 m cable with 32 elements
    assert np.all(rates > 1.8), (errors, rates)


def test_end_forces_match_the_catenary_end_tensions_at_second_order():
    # The end force gathers the end element's tension with half its weight, so it converges
    # at second order (the end element's own tension, a midpoint value, only at first). The
    # leading error is set by the angle the cable turns over one element, w h / T <= w h / H:
    # the bound (w h / H)^2 on the relative error is derived from that, not from a run.
    w = (HEAVY["mass_per_length"] - RHO * np.pi * HEAVY["diameter"] ** 2 / 4) * G
    length, ea = HEAVY["length"], HEAVY["axial_stiffness"]
    H, V = irvine_solution(length, *HEAVY_ENDS, w=w, ea=ea)
    top, bottom = np.array([H, 0.0, V]), np.array([-H, 0.0, w * length - V])  # on the supports
    counts, errors = (25, 50, 100, 200), []
    for n in counts:
        res = hanging(n, section=HEAVY, ends=HEAVY_ENDS)
        bound = (w * length / n / H) ** 2
        error = max(
            abs(res.tension_tow_point / np.linalg.norm(top) - 1),
            abs(res.tension_body / np.linalg.norm(bottom) - 1),
        )
        assert error < bound, (n, error)
        for force, exact in ((res.tow_point_force, top), (res.body_force, bottom)):
            assert np.linalg.norm(force - exact) < bound * np.linalg.norm(exact)  # directions too
        errors.append(error)
        if n == 100:
            assert error < 0.2e-2  # the bar: well inside 0.2 % at 100 elements
    rate = -np.polyfit(np.log(counts), np.log(errors), 1)[0]
    assert 1.9 < rate < 2.1, (errors, rate)
