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


AMPLITUDE = 0.01  # [m], mode 1, sideways


def measured_frequency(n, periods=4, steps_per_period=400):
    """(omega [rad/s] from the middle node's zero crossings, T, m, dt)."""
    system = taut(n)
    sim = Simulator(
        system, build_tow_path(system.scenario.tow), integrator=Newmark(), output_every=1
    )
    q, v, _ = sim.initial_state()
    x = q.reshape(-1, 3)[:, 0]
    q = q.reshape(-1, 3).copy()
    q[:, 1] = AMPLITUDE * np.sin(np.pi * x / (L * (1 + STRAIN)))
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
    return 2 * np.pi / period, T, m, dt


def observed(omega, dt):
    """What a run shows of a mode omega: average-acceleration Newmark (the trapezoidal rule)
    turns omega into (2/dt) atan(omega dt / 2), and the 1 cm amplitude stiffens the string
    (Kirchhoff-Carrier: its stretch adds EA k^2 a^2 / 4 to the tension, a Duffing term) by
    3/32 (k a)^2 / eps relatively, k = pi / L_stretched: 9e-7 here."""
    k = np.pi / (L * (1 + STRAIN))
    return 2 / dt * np.arctan(omega * dt / 2) * (1 + 3 / 32 * (k * AMPLITUDE) ** 2 / STRAIN)


# What the two corrections leave: the chain's Duffing term is the string's times
# (2 sin(th/2) / th)^2, 2 % less at n = 6 (2e-8); the crossings' linear interpolation errs
# by O((omega dt)^2) of a step, ~1e-7 of a period, and cancels in their differences.
REL = 1e-7


@pytest.mark.parametrize("n", [6, 10])
def test_taut_cable_vibrates_at_the_discrete_consistent_mass_frequency(n):
    omega, T, m, dt = measured_frequency(n)
    h = L / n  # unstretched element length: tension and mass are per unstretched length
    h_s = h * (1 + STRAIN)
    th = np.pi / n
    exact = np.sqrt((T / h_s) * (2 - 2 * np.cos(th)) / ((m * h / 6) * (4 + 2 * np.cos(th))))
    assert omega == pytest.approx(observed(exact, dt), rel=REL)


def test_refined_cable_approaches_the_string_frequency():
    # the consistent mass overestimates the string's frequency by th^2/24 (+ th^4/1920,
    # 2e-8 at n = 40), th = pi / n: the gap closes at second order
    n = 40
    omega, T, m, dt = measured_frequency(n)
    string = np.pi / (L * (1 + STRAIN)) * np.sqrt(T * (1 + STRAIN) / m)
    gap = omega / observed(string, dt) - 1
    assert gap == pytest.approx((np.pi / n) ** 2 / 24, abs=REL)
