"""Undamped, dragless free motion conserves energy with average-acceleration Newmark.

A three-element bilateral bar chain (smooth: no slack kink) pinned at the origin, released
horizontal and stretched 0.5 % in vacuum, swings through large rotations while its elements
oscillate axially. The total
energy (kinetic with the consistent mass + strain + gravity) is not exactly conserved by
Newmark on a nonlinear system, but its error stays bounded and shrinks as dt^2.
"""

import casadi as ca
import numpy as np

from towopt import Newmark, Simulator, build_system, build_tow_path

from .conftest import make

N, LE, MU, EA, G = 3, 10.0, 1.0, 1.0e5, 9.81


def pendulum():
    section = {
        "length": N * LE,
        "elements": N,
        "diameter": 0.01,
        "mass_per_length": MU,
        "axial_stiffness": EA,
        "added_mass_coefficient": 0.0,
        "drag": {"law": "crossflow", "normal": 0.0, "tangential": 0.0},
    }
    sc = make(
        environment={"water_density": 1e-9},
        cable={"sections": [section], "compression": "bilateral"},
        body={"type": "free"},
        tow={"type": "fixed"},
    )
    return build_system(sc)


def energy_history(dt, duration=20.0):
    system = pendulum()
    sim = Simulator(
        system, build_tow_path(system.scenario.tow), integrator=Newmark(), output_every=10
    )
    x = np.arange(1, N + 1) * LE * 1.005
    q0 = np.column_stack([x, np.zeros(N), np.zeros(N)]).ravel()
    res = sim.run(duration, dt, initial=(q0, np.zeros(3 * N)))
    a = ca.MX.sym("a", system.nq)
    mass = ca.Function(
        "M", [a], [ca.jacobian(system.residual(q0, 0 * a, a, np.zeros(9), system.parameters), a)]
    )
    M = np.array(mass(np.zeros(system.nq)))
    kinetic = 0.5 * np.einsum("ti,ij,tj->t", res.v, M, res.v)
    strain = np.array(
        [
            float(system.observe(q, v, 0 * q, np.zeros(9), system.parameters)[3])
            for q, v in zip(res.q, res.v, strict=True)
        ]
    )
    z = res.nodes[:, :, 2]
    gravity = -MU * G * LE / 2 * (z[:, :-1] + z[:, 1:]).sum(axis=1)
    return res, kinetic + strain + gravity, kinetic


def test_energy_is_conserved_over_a_long_free_swing():
    res, energy, kinetic = energy_history(0.001)  # 20,000 steps
    assert np.max(res.nodes[:, -1, 2]) > 25.0  # it did swing down through large rotations
    drift = np.max(np.abs(energy - energy[0])) / np.max(kinetic)
    assert drift < 1e-3, drift  # measured 4.4e-4


def test_energy_error_shrinks_at_second_order_in_dt():
    errors = []
    for dt in (0.002, 0.001):
        _, energy, kinetic = energy_history(dt, duration=5.0)
        errors.append(np.max(np.abs(energy - energy[0])) / np.max(kinetic))
    assert 3.0 < errors[0] / errors[1] < 5.5, errors
