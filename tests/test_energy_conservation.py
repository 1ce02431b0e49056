"""Undamped, dragless free motion conserves energy with average-acceleration Newmark.

A three-element bilateral bar chain (smooth: no slack kink) pinned at the origin, released
horizontal and stretched 0.5 % in vacuum, swings through large rotations while its elements
oscillate axially. The total energy (kinetic with the consistent mass + strain + gravity,
computed here from the states) is not exactly conserved by Newmark on a nonlinear system:
it changes by the trapezoidal rule's error on the work of the forces, which is O(dt^2).
"""

import numpy as np

from towopt import Newmark, Simulator, build_system, build_tow_path

from .conftest import make

N, LE, MU, EA, G, D, RHO = 3, 10.0, 1.0, 1.0e5, 9.81, 0.01, 1e-9
W = (MU - RHO * np.pi * D**2 / 4) * G  # wet weight per length [N/m]
# consistent mass (docs/model.md §2.2) of the free nodes 1..3, MU LE / 6 [[2, 1], [1, 2]] per
# element, node 0 pinned
MASS = MU * LE / 6 * np.kron([[4, 1, 0], [1, 4, 1], [0, 1, 2]], np.eye(3))


def pendulum():
    section = {
        "length": N * LE,
        "elements": N,
        "diameter": D,
        "mass_per_length": MU,
        "axial_stiffness": EA,
        "added_mass_coefficient": 0.0,
        "drag": {"law": "crossflow", "normal": 0.0, "tangential": 0.0},
    }
    sc = make(
        environment={"water_density": RHO},
        cable={"sections": [section], "compression": "bilateral"},
        body={"type": "free"},
        tow={"type": "fixed"},
    )
    return build_system(sc)


def potential(q):
    """Strain + gravity energy [J] of the chain, and its gradient [N], per sample of q."""
    X = np.concatenate([np.zeros((len(q), 1, 3)), q.reshape(len(q), N, 3)], axis=1)
    d = np.diff(X, axis=1)
    length = np.linalg.norm(d, axis=2)
    eps = length / LE - 1
    U = 0.5 * EA * LE * (eps**2).sum(axis=1) - W * LE / 2 * (X[:, :-1, 2] + X[:, 1:, 2]).sum(axis=1)
    pull = (EA * eps / length)[..., None] * d  # each element's tension along it
    grad = np.zeros_like(X)
    grad[:, :-1] -= pull
    grad[:, 1:] += pull
    grad[:, :, 2] -= W * LE / 2 * np.array([1, 2, 2, 1])
    return U, grad[:, 1:].reshape(len(q), -1)


def energy_history(dt, duration=20.0, every=10):
    system = pendulum()
    sim = Simulator(
        system, build_tow_path(system.scenario.tow), integrator=Newmark(), output_every=every
    )
    x = np.arange(1, N + 1) * LE * 1.005
    q0 = np.column_stack([x, np.zeros(N), np.zeros(N)]).ravel()
    res = sim.run(duration, dt, initial=(q0, np.zeros(3 * N)))
    U, grad = potential(res.q)
    kinetic = 0.5 * np.einsum("ti,ij,tj->t", res.v, MASS, res.v)
    return res, kinetic + U, kinetic, grad


def test_energy_is_conserved_over_a_long_free_swing():
    res, energy, kinetic, grad = energy_history(0.001, every=1)  # 20,000 steps
    assert np.max(res.nodes[:, -1, 2]) > 25.0  # it did swing down through large rotations
    # Average-acceleration Newmark is the trapezoidal rule for q and v alike, so a step's
    # kinetic energy changes by exactly -dq . (f_n + f_n+1) / 2 (f = grad U) plus the work
    # of the step's residual (|r| <= its Newton tolerance, per entry) on dq: the energy
    # changes only by the trapezoidal rule's error on the work, summed over the steps.
    dq = np.diff(res.q, axis=0)
    U = energy - kinetic
    work_error = np.diff(U) - np.einsum("ti,ti->t", dq, (grad[:-1] + grad[1:]) / 2)
    newton = res.attrs["max_step_residual"] * np.cumsum(np.abs(dq).sum(axis=1))
    assert np.all(np.abs(energy[1:] - energy[0] - np.cumsum(work_error)) <= newton)
    # That error is the method's O(dt^2) (next test); its size at this dt is the accuracy
    # docs/model.md §12 states, 1e-3 of the peak kinetic energy (no closed form bounds it
    # for a chaotic swing: 4.4e-4 here)
    drift = np.max(np.abs(energy - energy[0])) / np.max(kinetic)
    assert drift < 1e-3, drift


def test_energy_error_shrinks_at_second_order_in_dt():
    errors = []
    for dt in (0.002, 0.001):
        _, energy, kinetic, _ = energy_history(dt, duration=5.0)
        errors.append(np.max(np.abs(energy - energy[0])) / np.max(kinetic))
    order = np.log2(errors[0] / errors[1])
    assert abs(order - 2) < 0.2, errors  # the suite's margin for a fitted order
