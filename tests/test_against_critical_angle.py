"""A long cable with normal drag only lies at the critical angle far from its ends (docs/model.md §12):
w cos(phi_c) = R sin^2(phi_c), R = 1/2 rho D Cn U^2, phi_c measured from the flow."""

import numpy as np
from scipy.optimize import brentq

from towopt import build_system, solve_steady

from .conftest import make

RHO, G, D, MU, CN, U = 1025.0, 9.81, 0.0411, 5.2, 1.5, 2.0


def test_long_cable_with_normal_drag_reaches_the_critical_angle():
    section = {
        "length": 1000.0,
        "elements": 80,
        "diameter": D,
        "mass_per_length": MU,
        "axial_stiffness": 2.625e7,
        "drag": {"law": "crossflow", "normal": CN, "tangential": 0.0},
    }
    sc = make(
        cable={"sections": [section]},
        body={"type": "free"},
        tow={"type": "straight", "speed_knots": U / 0.514444},
    )
    res = solve_steady(build_system(sc))
    assert res.converged, res.message
    w = (MU - RHO * np.pi * D**2 / 4) * G
    R = 0.5 * RHO * D * CN * U**2
    phi_c = brentq(lambda f: w * np.cos(f) - R * np.sin(f) ** 2, 1e-6, np.pi / 2)
    d = np.diff(res.nodes, axis=0)
    phi = np.arctan2(d[:, 2], -d[:, 0])
    # phi_c is the inextensible angle. Drag acts on the stretched length, so an element at
    # strain eps lies at the root of w cos(phi) = (1 + eps) R sin^2(phi): lower by
    # R sin(phi_c) / (w + 2 R cos(phi_c)) per unit strain, and the strain is largest at the
    # top, eps <= w L sin(phi_c) / EA (the tension gathers the tangential weight only). A
    # disturbance from the discrete free end decays up the cable as
    # (h / s)^(1 + 2 R cos(phi_c) / w), (1/10)^6.8 ten elements in: negligible.
    stretch = R * np.sin(phi_c) / (w + 2 * R * np.cos(phi_c))
    stretch *= w * section["length"] * np.sin(phi_c) / section["axial_stiffness"]
    middle = phi[10:-10]
    assert np.all((phi_c - stretch <= middle) & (middle <= phi_c)), np.degrees(middle - phi_c)
    assert np.all(np.abs(res.nodes[:, 1]) < 1e-9)
