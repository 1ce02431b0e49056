"""Temporal convergence (docs/model.md §12): Newmark (average acceleration) and generalized-alpha
are second order in dt; checked by the fitted slope of the error against a fine reference."""

import numpy as np
import pytest

from towopt import GeneralizedAlpha, Newmark, build_system, simulate

from .conftest import FAIRING, make

# 125 m faired cable with the paper body, the ship ramping smoothly (C2) from 8 to 12 kn
SPEED_UP = {
    "type": "legs",
    "speed_knots": 8.0,
    "ramp_time": 10.0,
    "legs": [{"type": "straight", "length": 500.0, "speed_knots": 12.0}],
}


@pytest.fixture(scope="module")
def system():
    return build_system(make(cable={"sections": [FAIRING]}, tow=SPEED_UP))


def body_at(system, integrator, dt, duration=12.0):
    res = simulate(
        system,
        duration=duration,
        dt=dt,
        integrator=integrator,
        backend="vm",
        output_every=int(round(duration / dt)),
    )
    return np.concatenate([res.q[-1], res.v[-1]])


@pytest.mark.parametrize(
    "integrator", [Newmark(), GeneralizedAlpha(0.8)], ids=["newmark", "gen-alpha"]
)
def test_second_order_convergence_in_dt(system, integrator):
    ref = 0.0125
    reference = body_at(system, integrator, ref)
    dts = np.array([0.4, 0.2, 0.1, 0.05])
    errors = [np.max(np.abs(body_at(system, integrator, dt) - reference)) for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    # Against the reference the error of a second-order method is C (dt^2 - ref^2), whose
    # fitted slope on these steps is 2.03, not 2. The margin, 0.1, is for the higher-order
    # terms at the coarsest step (a first-order method would miss by 1).
    expected = np.polyfit(np.log(dts), np.log(dts**2 - ref**2), 1)[0]
    assert abs(slope - expected) < 0.1, (errors, slope, expected)
