"""Small transverse vibration of a taut cable between fixed ends (docs/model.md §12).

With tension T, element length h, N elements, structural mass mu and transverse added mass
Cm rho A, the consistent-mass chain has the exact discrete frequencies
  omega_n^2 = (T/h)(2 - 2 cos th) / ((m h / 6)(4 + 2 cos th)),  th = n pi / N,  m = mu + Cm rho A,
which tend to the string's n/(2L) sqrt(T/m) as the elements are refined.
"""

import numpy as np
import pytest

from towopt import Newmark, Simulator, build_system, build_tow_path

from .conftest import make

L, EA, MU, D, STRAIN, CM, RHO = 100.0, 1.0e6, 2.0, 0.05, 0.01, 1.0, 1025.0


def taut(n):
    section = {
        "length": L,
        "elements": n,
        "diameter": D,
        "mass_per_length": MU,
        "axial_stiffness": EA,
        "added_mass_coefficient": CM,
        "drag": {"law": "crossflow", "normal": 0.0, "tangential": 0.0},
    }
    sc = make(
        environment={"gravity": 1e-9, "water_density": RHO},
        cable={"sections": [section]},
        body={"type": "fixed", "position": [L * (1 + STRAIN), 0.0, 0.0]},
        tow={"type": "fixed"},
    )
    return build_system(sc)


def measured_frequency(n, periods=4, steps_per_period=400):
    system = taut(n)
    sim = Simulator(
        system, build_tow_path(system.scenario.tow), integrator=Newmark(), output_every=1
    )
    q, v, _ = sim.initial_state()
    x = q.reshape(-1, 3)[:, 0]
    q = q.reshape(-1, 3).copy()
    q[:, 1] = 0.01 * np.sin(np.pi * x / (L * (1 + STRAIN)))  # mode 1, 1 cm, sideways
    T = EA * STRAIN
    m = MU + CM * RHO * np.pi * D**2 / 4
    f_guess = 1 / (2 * L) * np.sqrt(T / m)
    dt = 1 / f_guess / steps_per_period
    res = sim.run(periods / f_guess, dt, initial=(q.ravel(), v))
    y = res.q[:, 3 * (n // 2 - 1) + 1]  # sideways displacement of the middle node
    crossings = []
    for i in np.nonzero(np.diff(np.sign(y)) != 0)[0]:
        crossings.append(res.time[i] - y[i] * (res.time[i + 1] - res.time[i]) / (y[i + 1] - y[i]))
    period = 2 * np.mean(np.diff(crossings))
    return 2 * np.pi / period, T, m


@pytest.mark.parametrize("n", [6, 10])
def test_taut_cable_vibrates_at_the_discrete_consistent_mass_frequency(n):
    omega, T, m = measured_frequency(n)
    h = L / n  # unstretched element length: tension and mass are per unstretched length
    h_s = h * (1 + STRAIN)
    th = np.pi / n
    exact = np.sqrt((T / h_s) * (2 - 2 * np.cos(th)) / ((m * h / 6) * (4 + 2 * np.cos(th))))
    assert omega == pytest.approx(exact, rel=2e-4)


def test_refined_cable_approaches_the_string_frequency():
    omega, T, m = measured_frequency(40)
    string = np.pi / (L * (1 + STRAIN)) * np.sqrt(T * (1 + STRAIN) / m)
    assert omega == pytest.approx(string, rel=2e-3)
