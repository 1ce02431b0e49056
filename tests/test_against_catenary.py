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


def slope(s, H, V, w=W, ea=EA):
    """d/ds of the catenary's integrand (1 + T/EA) (H, V - w s) / T, T = |(H, V - w s)|."""
    u = np.array([np.full_like(s, H), V - w * s])
    T = np.hypot(*u)
    return np.array([0 * s, -w * (1 / T + 1 / ea)]) + u * w * (V - w * s) / T**3


def sensitivity(s, H, V, step=1e-5):
    """d(x, z)(s) / d(H, V) of the closed form, by central differences [2, len(s), 2]."""
    cols = []
    for k, scale in enumerate((H, V)):
        e = np.eye(2)[k] * step * scale
        plus, minus = np.array(irvine(s, *(e + (H, V)))), np.array(irvine(s, *((H, V) - e)))
        cols.append((plus - minus) / (2 * step * scale))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("compression", ["none", "bilateral"])
def test_hanging_cable_matches_irvine_catenary_at_second_order(compression):
    # With straight elements and half of each element's weight on either node, an element's
    # tension is exactly sqrt(H_h^2 + (V_h - w s_mid)^2) and a node's position the midpoint
    # sum of Irvine's integrand f: the discrete cable is the catenary solved by the midpoint
    # rule. Its error is the rule's leading term (Euler-Maclaurin), predicted here from the
    # closed form alone: the sum over [0, s] falls short of the integral by
    # h^2/24 [f'(s) - f'(0)], so (H, V) shift by dHV = J^-1 h^2/24 [f'(L) - f'(0)]
    # (J = d(x, z)(L) / d(H, V)) to close the span, and the nodes move by
    # J(s) dHV - h^2/24 [f'(s) - f'(0)]. What is left is the next order, relatively
    # h^2 f''' / f' ~ (w h / H)^2 (w / H: the largest curvature): that is the tolerance.
    H, V = irvine_solution()
    errors, next_orders = [], []
    for n in (8, 16, 32):
        res = hanging(n, compression)
        h = L / n
        s = np.linspace(0, L, n + 1)
        mid = (s[:-1] + s[1:]) / 2
        shift = h**2 / 24 * (slope(L, H, V) - slope(0.0, H, V))
        d_HV = np.linalg.solve(sensitivity(L, H, V), shift)
        T = np.hypot(H, V - W * mid)
        predicted_tension = (H * d_HV[0] + (V - W * mid) * d_HV[1]) / T
        predicted_nodes = np.einsum("ikj,j->ik", sensitivity(s, H, V), d_HV)
        predicted_nodes -= h**2 / 24 * (slope(s, H, V) - slope(0.0, H, V)[:, None])
        x, z = irvine(s, H, V)
        nodes_error = np.array([res.nodes[:, 0] - x, res.nodes[:, 2] - z])
        next_order = (W * h / H) ** 2
        for error, predicted in (
            (res.element_tension - T, predicted_tension),
            (nodes_error, predicted_nodes),
        ):
            assert np.abs(error - predicted).max() < next_order * np.abs(predicted).max()
        errors.append(np.max(np.hypot(*nodes_error)))
        next_orders.append(next_order)
    # so each halving divides the error by 4 up to the same relative next order
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    slack = np.log2((1 + np.array(next_orders[:-1])) / (1 - np.array(next_orders[1:])))
    assert np.all(np.abs(rates - 2) < slack), (errors, rates, slack)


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
