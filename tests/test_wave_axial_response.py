"""A regular wave heaving a taut vertical cable: the axial transfer function (docs/model.md §2).

A fixed fairlead at the sea surface follows the ship's heave in one regular wave (heave RAO
1, z-up axes: towopt's Z = -eta = -U0 cos(w t), U0 = height / 2). The cable hangs vertically
with a point mass at its end. With s the unstretched arc length and Z(s, t) = Z_static(s) +
u(s, t), the strain is dZ/ds - 1 (§2.1), the mass mu and the wet weight are per unstretched
length (§2.2, §2.4), and axial motion has no added mass (the projector I - t t^T, §2.2) and
no drag (zero coefficients): the axial motion is exactly linear, the bar equation

  mu u_tt = EA u_ss,   u(0, t) = U0 cos(w t),   -EA u_s(L, t) = M u_tt(L, t),

M = mass + added mass of the point body (§3.6; its buoyancy and the cable's change only the
static tension). With u = U(s) cos(w t), U = U0 cos(k s) + B sin(k s), k = w sqrt(mu / EA),
the end condition gives B (cos kL - a sin kL) = U0 (sin kL + a cos kL), a = M w^2 / (EA k),
and so the undamped transfer, real:

  H = U(L) / U0 = 1 / (cos kL - a sin kL),

resonant where kL tan kL = mu L / M. The body depth is then Z_body = const - U0 H cos(w t).
(A massless cable would give 1 / (1 - M w^2 L / EA), rejected here below resonance.)

Errors, converted into ln H through S = d ln H / d ln k (numerically, from H):
- space: the consistent mass (§2.2) raises a bar's frequency at wavenumber k by (k h)^2 / 24
  relatively (h the unstretched element length; test_against_string_frequencies.py);
- time: average-acceleration Newmark is the trapezoidal rule, which answers a forcing at w as
  if at (2 / dt) tan(w dt / 2), (w dt)^2 / 12 higher relatively;
- the build-up (`free_vibration`): the ramp r(t) = C2 smoothstep over Tr leaves, undamped,
  a free vibration in the first mode (w1). Its modal equation is driven through the spring,
  G1 w1^2 x0(t) with x0 = U0 r cos(w t); integrating the Duhamel integral by parts leaves,
  after the ramp, the steady response and a free one smaller by at most B((w1 - w) Tr) +
  B((w1 + w) Tr), where B bounds the Fourier transform of the ramp's rate 30 x^2 (1 - x)^2
  on [0, 1] (by parts again): 120 / s^3 + 720 / s^4 + 1440 / s^5. At the body this is
  G1 phi1(L) w1^2 / (w1^2 - w^2) U0 times that. The fit over n uniform samples of whole
  periods, tau apart, is (b, c) = (2 / n) sum z (cos, sin)(w t) and passes at most
  1 / (n sin(|w1 - w| tau / 2)) + 1 / (n sin((w1 + w) tau / 2)) of a unit vibration at w1.
  The build-up is long compared with 1 / (w1 - w): this is 1e-5 to 5e-5 of H.
The tolerance is MARGIN times their sum (the two discretization errors have opposite signs;
the sum bounds them without relying on that). Within that, the run must also be the steady
state of its own discretization (`discrete_transfer`: the consistent-mass chain, Newmark's
trapezoidal frequency) to MARGIN times the free-vibration bound alone.
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from towopt import Newmark, build_system, parse_scenario, simulate
from towopt.towpath import scenario_tow_path

from .test_waves import rao_csv

L, MU, EA, N = 100.0, 4.0, 5.0e5, 10  # [m], [kg/m], [N], elements
MASS, ADDED_MASS, VOLUME = 300.0, 100.0, 0.1  # point body [kg], [kg], [m^3]
M = MASS + ADDED_MASS  # = mu L: the cable's mass matters as much as the body's
D = 0.03  # [m] cable diameter: static buoyancy only
U0 = 0.02  # [m] heave amplitude (wave height 0.04 m)
STEPS_PER_PERIOD, OUTPUT_EVERY = 256, 8
SPEED = np.sqrt(EA / MU)  # axial wave speed [m/s]
MARGIN = 3.0


def transfer(omega):
    """H = u(L) / u(0) of the continuous bar with the end mass (module docstring)."""
    k = omega / SPEED
    return 1.0 / (np.cos(k * L) - M * omega**2 / (EA * k) * np.sin(k * L))


def first_natural_frequency():
    """w1 [rad/s]: the first root of kL tan kL = mu L / M."""
    x = brentq(lambda x: x * np.tan(x) - MU * L / M, 1e-9, np.pi / 2 - 1e-9, xtol=1e-14)
    return x * SPEED / L


def sensitivity(omega, rel=1e-6):
    """S = d ln H / d ln k at fixed mu, EA, M (k and omega in proportion)."""
    up, down = transfer(omega * (1 + rel)), transfer(omega * (1 - rel))
    return (np.log(abs(up)) - np.log(abs(down))) / (2 * rel)


def first_mode_participation(omega1):
    """G1 phi1(L): the first mode's share of a unit rigid translation, at the body (mode
    shape sin(k1 s), mass mu per length plus M at s = L)."""
    k = omega1 / SPEED
    phi_l = np.sin(k * L)
    moment = MU * (1 - np.cos(k * L)) / k + M * phi_l
    norm = MU * (L / 2 - np.sin(2 * k * L) / (4 * k)) + M * phi_l**2
    return phi_l * moment / norm


def ramp_spectrum_bound(s):
    """|int_0^1 30 x^2 (1 - x)^2 exp(i s x) dx| <= this (integration by parts, s > 0)."""
    return 120 / s**3 + 720 / s**4 + 1440 / s**5


def harmonic_fit(t, z, omega):
    """(mean, cos, sin) coefficients of the least-squares fit of a + b cos + c sin."""
    basis = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    return np.linalg.lstsq(basis, z, rcond=None)[0]


def free_vibration(omega, omega1, ramp_time, tau, n):
    """Bound on the build-up's free vibration passed into the fitted amplitude at the
    body, relative to U0 (module docstring): n samples tau apart."""
    left = ramp_spectrum_bound((omega1 - omega) * ramp_time)
    left += ramp_spectrum_bound((omega1 + omega) * ramp_time)
    amplitude = left * first_mode_participation(omega1) * omega1**2 / (omega1**2 - omega**2)
    fit = 1 / (n * np.sin(abs(omega1 - omega) * tau / 2))
    fit += 1 / (n * np.sin((omega1 + omega) * tau / 2))
    return amplitude * fit


def discrete_transfer(omega, dt):
    """H of the model as discretized: N consistent-mass bar elements (§2.2) with M at the
    end, driven at node 0 by U0 cos(w t) (exact acceleration), steady state of the
    trapezoidal rule (the free nodes answer as if at (2 / dt) tan(w dt / 2))."""
    h = L / N
    stiffness, mass = np.zeros((N + 1, N + 1)), np.zeros((N + 1, N + 1))
    for e in range(N):
        stiffness[e : e + 2, e : e + 2] += EA / h * np.array([[1, -1], [-1, 1]])
        mass[e : e + 2, e : e + 2] += MU * h / 6 * np.array([[2, 1], [1, 2]])
    mass[N, N] += M
    trapezoidal = 2 / dt * np.tan(omega * dt / 2)
    lhs = stiffness[1:, 1:] - trapezoidal**2 * mass[1:, 1:]
    rhs = -(stiffness[1:, 0] - omega**2 * mass[1:, 0])
    return np.linalg.solve(lhs, rhs)[-1]


def hanging_cable(tmp_path, period, ramp_time):
    data = {
        "name": "heaved vertical cable",
        "environment": {
            "waves": {
                "spectrum": "regular",
                "height": 2 * U0,
                "period": period,
                "direction_deg": 180.0,
            }
        },
        "cable": {
            "sections": [
                {
                    "length": L,
                    "elements": N,
                    "diameter": D,
                    "mass_per_length": MU,
                    "axial_stiffness": EA,
                    "added_mass_coefficient": 1.0,  # normal only: no axial added mass
                    "drag": {"law": "crossflow", "normal": 0.0, "tangential": 0.0},
                }
            ]
        },
        "body": {
            "type": "point",
            "mass": MASS,
            "volume": VOLUME,
            "drag_area": 0.0,
            "added_mass": ADDED_MASS,
        },
        "tow": {"type": "fixed", "position": [0.0, 0.0, 0.0]},
        "ship": {"raos": rao_csv(tmp_path / "heave.csv", heave=(1.0, 0.0)), "ramp_time": ramp_time},
    }
    return parse_scenario(data, "heave.toml", str(tmp_path))


@pytest.mark.parametrize("fraction", [0.3, 0.6, 0.85])
def test_heaved_cable_follows_the_axial_transfer_function(tmp_path, fraction):
    omega1 = first_natural_frequency()  # 3.04 rad/s, period 2.07 s
    omega = fraction * omega1
    period = 2 * np.pi / omega
    dt = period / STEPS_PER_PERIOD
    # build-up: whole periods, at least 60 / (w1 - w) (free vibration ~ B(60) = 6e-4)
    ramp_periods = int(np.ceil(60.0 / ((omega1 - omega) * period)))
    fit_periods = int(np.ceil(55.0 / period))  # about a minute of response
    ramp_time = ramp_periods * period
    steps = (ramp_periods + fit_periods) * STEPS_PER_PERIOD

    sc = hanging_cable(tmp_path, period, ramp_time)
    path = scenario_tow_path(sc)
    res = simulate(
        build_system(sc),
        path,
        duration=steps * dt,
        dt=dt,
        integrator=Newmark(),
        output_every=OUTPUT_EVERY,
        backend="vm",
    )
    window = np.arange(len(res.time)) >= ramp_periods * STEPS_PER_PERIOD // OUTPUT_EVERY
    window[-1] = False  # whole periods: [Tr, Tr + n T)
    t = res.time[window]
    assert len(t) == fit_periods * STEPS_PER_PERIOD // OUTPUT_EVERY

    # the wave drives the fairlead as stated: Z = -U0 cos(w t), nothing sideways
    np.testing.assert_allclose(res.tow_point[window, 2], -U0 * np.cos(omega * t), atol=1e-12)
    np.testing.assert_allclose(res.tow_point[:, :2], 0.0, atol=1e-12)
    assert np.max(np.abs(res.nodes[:, :, :2])) < 1e-9  # the cable stays vertical
    # taut throughout (Hooke's law, far from the slack blend): the dynamic tension is a
    # fraction of the static one at the body
    assert np.min(res.element_tension) > 0.5 * res.element_tension[0, -1]

    _, b, c = harmonic_fit(t, res.body_depth[window], omega)
    measured = -b / U0  # Z_body = const - U0 H cos(w t)
    expected = transfer(omega)

    k, h, s = omega / SPEED, L / N, abs(sensitivity(omega))
    space = s * (k * h) ** 2 / 24
    time = s * (omega * dt) ** 2 / 12
    free = free_vibration(omega, omega1, ramp_time, OUTPUT_EVERY * dt, len(t)) / expected
    tolerance = MARGIN * (space + time + free)
    error = measured / expected - 1
    assert abs(error) < tolerance, (fraction, measured, expected, error, tolerance)
    assert abs(c / b) < MARGIN * free  # undamped: in phase with the heave, no quadrature
    # the tolerance separates H from a rigid cable (H = 1) and from a massless one
    rigid, massless = 1.0, 1 / (1 - M * omega**2 * L / EA)
    assert abs(np.log(expected / rigid)) > 10 * tolerance
    assert abs(np.log(expected / massless)) > 10 * tolerance
    # and the run is the steady state of its own discretization, within the build-up's
    # free vibration alone
    discrete = discrete_transfer(omega, dt)
    assert abs(measured / discrete - 1) < MARGIN * free, (measured, discrete, free)
